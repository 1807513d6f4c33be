//! `softfold bench speed`: steps per second of the mixed chains, the time a 16-cell chain takes
//! to settle, and the fold table's chains per second.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;

use crate::cmd::choice::BackendArg;
use crate::cmd::output::{check_outputs, write_json};
use softfold::characterize::FoldModel;
use softfold::sim::{fold, Backend, ChainModel, FoldOutcome, SimConfig, DEFAULT_MAGNET_FORCE_N};

use softfold::benchmark::{accuracy, mixed_chain};

#[derive(clap::Args)]
pub struct SpeedArgs {
    /// Steps per run (the paper's protocol is 2000 fold + 200 measurement steps).
    #[arg(long, default_value_t = 2200)]
    steps: usize,
    /// Repetitions of each run; the table shows the median.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rapier")]
    backend: BackendArg,
    /// Also write the table as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// One row of the table.
#[derive(Serialize)]
struct SpeedRow {
    cells: usize,
    membrane_bodies: usize,
    steps: usize,
    median_wall_s: f64,
    steps_per_s: f64,
}

/// A chain folded until settled: the steps the settle criterion takes, and the time to get there.
#[derive(Serialize)]
struct SettleRow {
    cells: usize,
    membrane_bodies: usize,
    steps: usize,
    settled: bool,
    median_wall_s: f64,
}

#[derive(Serialize)]
struct SpeedReport {
    softfold_version: &'static str,
    backend: Backend,
    repeats: usize,
    sim: SimConfig,
    rows: Vec<SpeedRow>,
    /// The 16-cell chain at N = 100 with `until_settled` (and otherwise the `sim` above).
    until_settled: SettleRow,
    /// The same 16-cell chain predicted by the fold table, chains per second on one thread.
    surrogate_chains_per_s: f64,
}

/// Cells of the chain folded until settled (at N = 100).
const SETTLE_CELLS: usize = 16;

/// Folds `model` `repeats` times; the median wall time and the outcome (the same every time).
fn median_fold(model: &ChainModel, backend: Backend, repeats: usize) -> Result<(f64, FoldOutcome)> {
    let mut walls = Vec::with_capacity(repeats);
    let mut outcome = None;
    for _ in 0..repeats {
        let started = Instant::now();
        outcome = Some(fold(model, backend, &mut |_, _| {})?);
        walls.push(started.elapsed().as_secs_f64());
    }
    walls.sort_by(f64::total_cmp);
    let outcome = outcome.context("at least one repeat")?;
    Ok((walls[walls.len() / 2], outcome))
}

pub fn run(args: SpeedArgs) -> Result<()> {
    anyhow::ensure!(
        args.steps >= 2 && args.repeats >= 1,
        "--steps must be at least 2 and --repeats at least 1"
    );
    check_outputs(args.out.as_deref(), [])?;
    let mut rows = Vec::new();
    eprintln!(
        "{:>6} {:>10} {:>7} {:>12} {:>10}",
        "cells", "membrane N", "steps", "median s", "steps/s"
    );
    for (cells, membrane_bodies) in [(2, 100), (16, 100), (2, 48), (16, 48)] {
        let cfg = SimConfig {
            membrane_bodies,
            fold_steps: args.steps - 1,
            measure_steps: 1,
            ..SimConfig::default()
        };
        let model = mixed_chain(cells, DEFAULT_MAGNET_FORCE_N).model(&cfg)?;
        let (median_wall_s, _) = median_fold(&model, args.backend.into(), args.repeats)?;
        let row = SpeedRow {
            cells,
            membrane_bodies,
            steps: args.steps,
            median_wall_s,
            steps_per_s: args.steps as f64 / median_wall_s,
        };
        eprintln!(
            "{:>6} {:>10} {:>7} {:>12.3} {:>10.0}",
            row.cells, row.membrane_bodies, row.steps, row.median_wall_s, row.steps_per_s
        );
        rows.push(row);
    }
    let until_settled = settle_row(&args)?;
    eprintln!(
        "{} cells, N = {}, fold until settled: {} steps ({}), median {:.2} s",
        until_settled.cells,
        until_settled.membrane_bodies,
        until_settled.steps,
        if until_settled.settled {
            "settled"
        } else {
            "NOT settled within max_steps"
        },
        until_settled.median_wall_s
    );
    let surrogate_chains_per_s = surrogate_speed(SETTLE_CELLS)?;
    eprintln!(
        "{SETTLE_CELLS} cells predicted by the fold table: {surrogate_chains_per_s:.0} chains/s on one thread"
    );
    if let Some(path) = &args.out {
        let report = SpeedReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            backend: args.backend.into(),
            repeats: args.repeats,
            sim: SimConfig::default(),
            rows,
            until_settled,
            surrogate_chains_per_s,
        };
        write_json(path, &report)?;
    }
    Ok(())
}

/// Chains per second the fold table predicts the mixed chain of `cells` cells at, on this thread,
/// over [`SURROGATE_TIMING_S`].
fn surrogate_speed(cells: usize) -> Result<f64> {
    let model = mixed_chain(cells, DEFAULT_MAGNET_FORCE_N).model(&SimConfig::default())?;
    let table = FoldModel::builtin()?;
    let c: Vec<f64> = model.cells.iter().map(|c| c.pressure_constant).collect();
    let directions = model.fold_directions();
    let pitch = model.cfg.rest_pitch();
    let (evaluations, wall_s) = accuracy::time_calls(|| {
        table.predict_centres(&c, &directions, model.magnet_force_n, pitch)
    })?;
    Ok(evaluations as f64 / wall_s)
}

/// Folds the 16-cell chain at N = 100 until settled: how many steps, and how long, a full fold
/// really takes (rather than the paper's fixed 2200 steps).
fn settle_row(args: &SpeedArgs) -> Result<SettleRow> {
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let membrane_bodies = cfg.membrane_bodies;
    let model = mixed_chain(SETTLE_CELLS, DEFAULT_MAGNET_FORCE_N).model(&cfg)?;
    let (median_wall_s, outcome) = median_fold(&model, args.backend.into(), args.repeats)?;
    Ok(SettleRow {
        cells: SETTLE_CELLS,
        membrane_bodies,
        steps: outcome.steps,
        settled: outcome.settled,
        median_wall_s,
    })
}
