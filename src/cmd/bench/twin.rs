//! `softfold bench twin`: what a fold costs on the hardware twin against the paper model. Three
//! like-folding cells of each of three presets at 1.5 N, folded on the fast backend (a) for a
//! fixed number of steps at one setting for both models (N = 48, the twin's 16 substeps), the
//! cost of the twin's rings, magnets and friction per step; and (b) until settled at each model's
//! own defaults, the cost of a fold as a design verifies it. Each is timed by the wall clock and
//! by the folding thread's CPU time, the ratios from the CPU time where it is known: on a shared
//! machine the wall times vary with the other jobs, the CPU times much less.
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
    /// Median CPU time of the folding thread over the same runs, s (absent off Linux).
    same_setting_cpu_s: Option<[f64; 2]>,
    /// Steps to settle and median wall time at each model's defaults: paper, twin.
    settled_steps: [usize; 2],
    settled_wall_s: [f64; 2],
    /// Median CPU time of the folding thread over the same runs, s (absent off Linux).
    settled_cpu_s: Option<[f64; 2]>,
}

/// One fold's cost: the medians of its repeats and the steps of the last.
struct Timed {
    wall_s: f64,
    cpu_s: Option<f64>,
    steps: usize,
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

/// The CPU time the calling thread has run, s: what a fold costs on a shared machine, whose
/// wall times vary with the other jobs (Linux's `/proc/thread-self/schedstat`; `None` elsewhere).
fn thread_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The median of `values`.
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Median wall and CPU time of `repeats` folds of `sequence` (each folded on this thread), s,
/// and the steps of the last.
fn timed(sequence: &Sequence, repeats: usize) -> Result<Timed> {
    let model = sequence.model()?;
    let (mut wall, mut cpu) = (Vec::with_capacity(repeats), Vec::with_capacity(repeats));
    let mut steps = 0;
    for _ in 0..repeats {
        let (started, cpu_started) = (Instant::now(), thread_cpu_s());
        steps = fold(&model, Backend::Fast, &mut |_, _| {})?.steps;
        wall.push(started.elapsed().as_secs_f64());
        if let (Some(start), Some(end)) = (cpu_started, thread_cpu_s()) {
            cpu.push(end - start);
        }
    }
    Ok(Timed {
        wall_s: median(wall),
        cpu_s: (cpu.len() == repeats).then(|| median(cpu)),
        steps,
    })
}

/// The pair's CPU times when both were measured.
fn both(paper: &Timed, twin: &Timed) -> Option<[f64; 2]> {
    Some([paper.cpu_s?, twin.cpu_s?])
}

/// A table cell: paper / twin CPU seconds, or wall seconds where CPU time is not known, and
/// their ratio.
fn cost_cells(paper: &Timed, twin: &Timed) -> String {
    match both(paper, twin) {
        Some([p, t]) => format!("{p:.3} / {t:.3} | {:.2}", t / p),
        None => format!(
            "{:.3} / {:.3} (wall) | {:.2}",
            paper.wall_s,
            twin.wall_s,
            twin.wall_s / paper.wall_s
        ),
    }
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
        "| preset | {} steps, paper / twin (CPU s) | ratio | (wall s) | ratio | settled at defaults, paper / twin (steps) | paper / twin (CPU s) | ratio |",
        args.steps
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for preset in PRESETS {
        let same_p = timed(&triple(preset, &fixed(&paper)), args.repeats)?;
        let same_t = timed(&triple(preset, &fixed(&twin)), args.repeats)?;
        let settled_p = timed(&triple(preset, &paper), args.repeats)?;
        let settled_t = timed(&triple(preset, &twin), args.repeats)?;
        eprintln!(
            "| {} | {} | {:.2} / {:.2} | {:.2} | {} / {} | {} |",
            preset.name(),
            cost_cells(&same_p, &same_t),
            same_p.wall_s,
            same_t.wall_s,
            same_t.wall_s / same_p.wall_s,
            settled_p.steps,
            settled_t.steps,
            cost_cells(&settled_p, &settled_t),
        );
        rows.push(TwinRow {
            preset: preset.name(),
            same_setting_wall_s: [same_p.wall_s, same_t.wall_s],
            same_setting_cpu_s: both(&same_p, &same_t),
            settled_steps: [settled_p.steps, settled_t.steps],
            settled_wall_s: [settled_p.wall_s, settled_t.wall_s],
            settled_cpu_s: both(&settled_p, &settled_t),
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
