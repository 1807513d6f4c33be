//! `softfold bench`: speed of the forward simulator, as a table of steps per second.
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use super::output::write_json;
use softfold::sim::{
    fold, Backend, CellSpec, CellType, ChainModel, SimConfig, Softness, SoftnessPreset,
    DEFAULT_MAGNET_FORCE_N,
};

#[derive(clap::Args)]
pub struct Args {
    /// Steps per run (the paper's protocol is 2000 fold + 200 measurement steps).
    #[arg(long, default_value_t = 2200)]
    steps: usize,
    /// Repetitions of each run; the table shows the median.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rapier")]
    backend: Backend,
    /// Also write the table as JSON here.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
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

#[derive(Serialize)]
struct SpeedReport {
    softfold_version: &'static str,
    backend: Backend,
    repeats: usize,
    sim: SimConfig,
    rows: Vec<SpeedRow>,
}

/// A mixed chain: types cycling so that folds alternate in runs, softness cycling the presets.
fn mixed_chain(cells: usize, membrane_bodies: usize, steps: usize) -> Result<ChainModel> {
    let types = [
        CellType::A,
        CellType::B,
        CellType::B,
        CellType::A,
        CellType::C,
        CellType::D,
        CellType::D,
        CellType::C,
    ];
    let specs: Vec<_> = (0..cells)
        .map(|i| {
            let softness = Some(Softness::Preset(
                SoftnessPreset::ALL[i % SoftnessPreset::ALL.len()],
            ));
            CellSpec {
                cell_type: types[i % types.len()],
                softness,
                pressure_constant: None,
            }
            .resolve(i)
        })
        .collect::<Result<_, _>>()?;
    let cfg = SimConfig {
        membrane_bodies,
        fold_steps: steps.saturating_sub(1),
        measure_steps: 1,
        ..SimConfig::default()
    };
    Ok(ChainModel::new(specs, DEFAULT_MAGNET_FORCE_N, cfg)?)
}

pub fn run(args: Args) -> Result<()> {
    anyhow::ensure!(
        args.steps >= 2 && args.repeats >= 1,
        "--steps must be at least 2 and --repeats at least 1"
    );
    let mut rows = Vec::new();
    eprintln!(
        "{:>6} {:>10} {:>7} {:>12} {:>10}",
        "cells", "membrane N", "steps", "median s", "steps/s"
    );
    for (cells, membrane_bodies) in [(2, 100), (16, 100), (2, 48), (16, 48)] {
        let model = mixed_chain(cells, membrane_bodies, args.steps)?;
        let mut walls: Vec<f64> = (0..args.repeats)
            .map(|_| {
                let started = Instant::now();
                fold(&model, args.backend, &mut |_, _| {}).map(|_| started.elapsed().as_secs_f64())
            })
            .collect::<Result<_, _>>()?;
        walls.sort_by(f64::total_cmp);
        let median_wall_s = walls[walls.len() / 2];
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
    if let Some(path) = &args.out {
        let report = SpeedReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            backend: args.backend,
            repeats: args.repeats,
            sim: SimConfig::default(),
            rows,
        };
        write_json(path, &report)?;
    }
    Ok(())
}
