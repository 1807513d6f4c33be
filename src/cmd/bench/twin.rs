//! `softfold bench twin`: what a fold costs on the hardware twin against the paper model. Three
//! like-folding cells of each of three presets at 1.5 N, folded on the fast backend (a) for a
//! fixed number of steps at one setting for both models (N = 48, the twin's 16 substeps), the
//! cost of the twin's rings, magnets and friction per step; and (b) until settled at each model's
//! own defaults, the cost of a fold as a design verifies it. Each is timed by the wall clock and
//! by the folding thread's CPU time, the ratios from the CPU time where it is known: on a shared
//! machine the wall times vary with the other jobs, the CPU times much less. The two models' folds
//! run in turn and each ratio is the median over such pairs: a shared machine's speed drifts by
//! a third within minutes, and runs next to each other share it.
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
    /// Pairs of runs (paper, then twin) of each fold; the table shows the medians.
    #[arg(long, default_value_t = 5)]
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
    /// Median over the pairs of runs of the twin's time over the paper model's, CPU time where
    /// known, else wall time.
    same_setting_ratio: f64,
    /// Steps to settle and median wall time at each model's defaults: paper, twin.
    settled_steps: [usize; 2],
    settled_wall_s: [f64; 2],
    /// Median CPU time of the folding thread over the same runs, s (absent off Linux).
    settled_cpu_s: Option<[f64; 2]>,
    /// The same ratio as `same_setting_ratio`, of the folds to rest.
    settled_ratio: f64,
}

/// One fold's cost: wall and CPU time, s, and its steps; of one run, or the medians of its
/// repeats and the steps of the last.
struct Timed {
    wall_s: f64,
    cpu_s: Option<f64>,
    steps: usize,
}

/// Both models' folds of one kind, timed in pairs.
struct Paired {
    paper: Timed,
    twin: Timed,
    /// Medians over the pairs of the twin's time over the paper model's: CPU time (where every
    /// run's is known) and wall time.
    cpu_ratio: Option<f64>,
    wall_ratio: f64,
}

impl Paired {
    /// The ratio the table leads with: of CPU times where known.
    fn ratio(&self) -> f64 {
        self.cpu_ratio.unwrap_or(self.wall_ratio)
    }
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

/// One fold of `model` on this thread, timed.
fn run_once(model: &softfold::sim::ChainModel) -> Result<Timed> {
    let (started, cpu_started) = (Instant::now(), thread_cpu_s());
    let steps = fold(model, Backend::Fast, &mut |_, _| {})?.steps;
    let wall_s = started.elapsed().as_secs_f64();
    let cpu_s = match (cpu_started, thread_cpu_s()) {
        (Some(start), Some(end)) => Some(end - start),
        _ => None,
    };
    Ok(Timed {
        wall_s,
        cpu_s,
        steps,
    })
}

/// The medians of `runs` and the steps of the last.
fn medians(runs: &[Timed]) -> Timed {
    let cpu: Option<Vec<f64>> = runs.iter().map(|r| r.cpu_s).collect();
    Timed {
        wall_s: median(runs.iter().map(|r| r.wall_s).collect()),
        cpu_s: cpu.map(median),
        steps: runs.last().map_or(0, |r| r.steps),
    }
}

/// `repeats` pairs of folds, `paper` then `twin`, each on this thread.
fn timed_pairs(paper: &Sequence, twin: &Sequence, repeats: usize) -> Result<Paired> {
    let (paper_model, twin_model) = (paper.model()?, twin.model()?);
    let (mut papers, mut twins) = (Vec::with_capacity(repeats), Vec::with_capacity(repeats));
    for _ in 0..repeats {
        papers.push(run_once(&paper_model)?);
        twins.push(run_once(&twin_model)?);
    }
    let pairs = || papers.iter().zip(&twins);
    let cpu_ratios: Option<Vec<f64>> = pairs().map(|(p, t)| Some(t.cpu_s? / p.cpu_s?)).collect();
    Ok(Paired {
        paper: medians(&papers),
        twin: medians(&twins),
        cpu_ratio: cpu_ratios.map(median),
        wall_ratio: median(pairs().map(|(p, t)| t.wall_s / p.wall_s).collect()),
    })
}

/// The pair's CPU times when both were measured.
fn both(paper: &Timed, twin: &Timed) -> Option<[f64; 2]> {
    Some([paper.cpu_s?, twin.cpu_s?])
}

/// A table cell: paper / twin CPU seconds, or wall seconds where CPU time is not known, and
/// the median ratio of the pairs.
fn cost_cells(pair: &Paired) -> String {
    match (both(&pair.paper, &pair.twin), pair.cpu_ratio) {
        (Some([p, t]), Some(ratio)) => format!("{p:.3} / {t:.3} | {ratio:.2}"),
        _ => format!(
            "{:.3} / {:.3} (wall) | {:.2}",
            pair.paper.wall_s, pair.twin.wall_s, pair.wall_ratio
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
    // Both models' settings are checked before the table starts (the twin's shorter steps
    // need more of them for a fold).
    for sim in [fixed(&paper), fixed(&twin)] {
        triple(PRESETS[0], &sim).model()?;
    }
    let mut rows = Vec::new();
    eprintln!(
        "| preset | {} steps, paper / twin (CPU s) | ratio | (wall s) | ratio | settled at defaults, paper / twin (steps) | paper / twin (CPU s) | ratio |",
        args.steps
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for preset in PRESETS {
        let same = timed_pairs(
            &triple(preset, &fixed(&paper)),
            &triple(preset, &fixed(&twin)),
            args.repeats,
        )?;
        let settled = timed_pairs(
            &triple(preset, &paper),
            &triple(preset, &twin),
            args.repeats,
        )?;
        eprintln!(
            "| {} | {} | {:.2} / {:.2} | {:.2} | {} / {} | {} |",
            preset.name(),
            cost_cells(&same),
            same.paper.wall_s,
            same.twin.wall_s,
            same.wall_ratio,
            settled.paper.steps,
            settled.twin.steps,
            cost_cells(&settled),
        );
        rows.push(TwinRow {
            preset: preset.name(),
            same_setting_wall_s: [same.paper.wall_s, same.twin.wall_s],
            same_setting_cpu_s: both(&same.paper, &same.twin),
            same_setting_ratio: same.ratio(),
            settled_steps: [settled.paper.steps, settled.twin.steps],
            settled_wall_s: [settled.paper.wall_s, settled.twin.wall_s],
            settled_cpu_s: both(&settled.paper, &settled.twin),
            settled_ratio: settled.ratio(),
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
