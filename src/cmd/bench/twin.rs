//! `softfold bench twin`: what a fold costs on the hardware twin against the paper model. Three
//! like-folding cells of each of three presets at 1.5 N, folded on the fast backend (a) for a
//! fixed number of steps at one setting for both models (N = 48, the twin's 16 substeps), the
//! cost of the twin's rings, magnets and friction per step; and (b) until settled at each model's
//! own defaults, the cost of a fold as a design verifies it.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use crate::cmd::output::{check_outputs, write_json};
use softfold::sim::{
    fold, Backend, CellSpec, CellType, Model, Sequence, SimConfig, Softness, SoftnessPreset,
};

#[derive(clap::Args)]
pub struct TwinArgs {
    /// Steps of the fixed-length runs.
    #[arg(long, default_value_t = 1000)]
    steps: usize,
    /// Repetitions of each run; the table shows the median.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Also write the table as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// One preset's folds on both models.
#[derive(Serialize)]
struct TwinRow {
    preset: &'static str,
    /// Median wall time of `steps` steps at the shared setting, s: paper, twin.
    same_setting_wall_s: [f64; 2],
    /// Steps to settle and median wall time at each model's defaults: paper, twin.
    settled_steps: [usize; 2],
    settled_wall_s: [f64; 2],
}

#[derive(Serialize)]
struct TwinReport {
    softfold_version: &'static str,
    backend: Backend,
    magnet_force_n: f64,
    steps: usize,
    repeats: usize,
    /// The shared setting of the fixed-length runs, and each model's defaults.
    same_setting: SimConfig,
    paper: SimConfig,
    twin: SimConfig,
    rows: Vec<TwinRow>,
}

const MAGNET_FORCE_N: f64 = 1.5;
const PRESETS: [SoftnessPreset; 3] = [
    SoftnessPreset::MaxStiff,
    SoftnessPreset::Mid,
    SoftnessPreset::MaxSoft,
];

/// Three like-folding cells of `preset` with `sim`.
fn triple(preset: SoftnessPreset, sim: &SimConfig) -> Sequence {
    Sequence {
        cells: [CellType::A, CellType::B, CellType::B]
            .map(|cell_type| CellSpec {
                cell_type,
                softness: Some(Softness::Preset(preset)),
                pressure_constant: None,
            })
            .to_vec(),
        magnet_force_n: MAGNET_FORCE_N,
        sim: sim.clone(),
        initial_joint_angles_deg: Vec::new(),
    }
}

/// Median wall time of `repeats` folds of `sequence`, s, and the steps of the last.
fn timed(sequence: &Sequence, repeats: usize) -> Result<(f64, usize)> {
    let model = sequence.model()?;
    let mut times = Vec::with_capacity(repeats);
    let mut steps = 0;
    for _ in 0..repeats {
        let started = Instant::now();
        steps = fold(&model, Backend::Fast, &mut |_, _| {})?.steps;
        times.push(started.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], steps))
}

pub fn run(args: TwinArgs) -> Result<()> {
    anyhow::ensure!(args.repeats >= 1, "--repeats must be at least 1");
    anyhow::ensure!(args.steps >= 1, "--steps must be at least 1");
    if let Some(out) = &args.out {
        check_outputs([out.as_path()], [])?;
    }
    let defaults = |model| SimConfig {
        until_settled: true,
        ..SimConfig::for_model(model)
    };
    let (paper, twin) = (defaults(Model::Paper), defaults(Model::Hardware));
    let fixed = |sim: &SimConfig| SimConfig {
        membrane_bodies: twin.membrane_bodies,
        substeps: twin.substeps,
        fold_steps: args.steps,
        until_settled: false,
        ..sim.clone()
    };
    let mut rows = Vec::new();
    eprintln!(
        "| preset | {} steps, paper / twin (s) | ratio | settled at defaults, paper / twin (steps, s) | ratio |",
        args.steps
    );
    eprintln!("|---|---|---|---|---|");
    for preset in PRESETS {
        let (same_p, _) = timed(&triple(preset, &fixed(&paper)), args.repeats)?;
        let (same_t, _) = timed(&triple(preset, &fixed(&twin)), args.repeats)?;
        let (s_p, n_p) = timed(&triple(preset, &paper), args.repeats)?;
        let (s_t, n_t) = timed(&triple(preset, &twin), args.repeats)?;
        eprintln!(
            "| {} | {same_p:.2} / {same_t:.2} | {:.2} | {n_p}, {s_p:.2} / {n_t}, {s_t:.2} | {:.2} |",
            preset.name(),
            same_t / same_p,
            s_t / s_p
        );
        rows.push(TwinRow {
            preset: preset.name(),
            same_setting_wall_s: [same_p, same_t],
            settled_steps: [n_p, n_t],
            settled_wall_s: [s_p, s_t],
        });
    }
    if let Some(out) = &args.out {
        write_json(
            out,
            &TwinReport {
                softfold_version: env!("CARGO_PKG_VERSION"),
                backend: Backend::Fast,
                magnet_force_n: MAGNET_FORCE_N,
                steps: args.steps,
                repeats: args.repeats,
                same_setting: fixed(&paper),
                paper,
                twin,
                rows,
            },
        )?;
    }
    Ok(())
}
