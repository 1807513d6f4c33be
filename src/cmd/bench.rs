//! `softfold bench`: the forward simulator measured. `speed` (the default) prints steps per
//! second and how long a 16-cell chain takes to settle; `accuracy` compares backends and
//! resolutions against a fine reference (and the fold table), with a Pareto plot of time against
//! error; `stability` runs hard cases on each backend.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::Serialize;

use super::output::{write_figure, write_json};
use softfold::characterize::sweep::chain;
use softfold::characterize::FoldModel;
use softfold::render::figure::{ramp, Plot};
use softfold::shape::procrustes_rmsd;
use softfold::sim::measure::{interpenetrations, widest_hinge_gap};
use softfold::sim::{
    fold, with_safe_settings, Backend, CellSpec, CellType, ChainModel, FoldDirection, FoldOutcome,
    SafeSettings, SimConfig, SimError, Softness, SoftnessPreset, DEFAULT_MAGNET_FORCE_N,
};

/// `softfold bench [speed|accuracy|stability]`; without a subcommand, `speed` with the flags given.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<BenchCommand>,
    #[command(flatten)]
    speed: SpeedArgs,
}

#[derive(clap::Subcommand)]
enum BenchCommand {
    /// Steps per second, 2 and 16 cells at N = 100 and 48, and the steps and time for 16 cells
    /// at N = 100 to settle (the default).
    Speed(SpeedArgs),
    /// Time against error of both backends at several resolutions, and of the fold table.
    Accuracy(AccuracyArgs),
    /// Hard cases (very stiff or soft cells, long chains, large steps) on each backend.
    Stability(StabilityArgs),
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        None => run_speed(args.speed),
        Some(BenchCommand::Speed(speed)) => run_speed(speed),
        Some(BenchCommand::Accuracy(a)) => run_accuracy(a),
        Some(BenchCommand::Stability(a)) => run_stability(a),
    }
}

#[derive(clap::Args)]
struct SpeedArgs {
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

/// Types of the benchmark chains, cycled: folds come in runs of both directions.
const MIXED_TYPES: [CellType; 8] = [
    CellType::A,
    CellType::B,
    CellType::B,
    CellType::A,
    CellType::C,
    CellType::D,
    CellType::D,
    CellType::C,
];

/// Cells of the chain folded until settled by the speed benchmark (at N = 100).
const SETTLE_CELLS: usize = 16;

/// A mixed chain: types cycling through [`MIXED_TYPES`], softness cycling the presets.
fn mixed_chain(cells: usize, cfg: SimConfig) -> Result<ChainModel> {
    let types = MIXED_TYPES;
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
    Ok(ChainModel::new(specs, DEFAULT_MAGNET_FORCE_N, cfg)?)
}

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

fn run_speed(args: SpeedArgs) -> Result<()> {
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
        let cfg = SimConfig {
            membrane_bodies,
            fold_steps: args.steps - 1,
            measure_steps: 1,
            ..SimConfig::default()
        };
        let model = mixed_chain(cells, cfg)?;
        let (median_wall_s, _) = median_fold(&model, args.backend, args.repeats)?;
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
            backend: args.backend,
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
    let model = mixed_chain(cells, SimConfig::default())?;
    let table = FoldModel::builtin()?;
    let c: Vec<f64> = model.cells.iter().map(|c| c.pressure_constant).collect();
    let directions: Vec<_> = model
        .cells
        .windows(2)
        .map(|w| w[0].cell_type.fold_towards(w[1].cell_type))
        .collect();
    let pitch = model.cfg.rest_pitch();
    let (evaluations, wall_s) =
        time_surrogate(|| table.predict_centres(&c, &directions, model.magnet_force_n, pitch))?;
    Ok(evaluations as f64 / wall_s)
}

/// Calls `predict` in batches of 100 for at least [`SURROGATE_TIMING_S`]; returns the calls
/// made and the seconds they took.
fn time_surrogate<T, E>(mut predict: impl FnMut() -> Result<T, E>) -> Result<(usize, f64), E> {
    let timer = Instant::now();
    let mut evaluations = 0usize;
    while timer.elapsed().as_secs_f64() < SURROGATE_TIMING_S {
        for _ in 0..100 {
            std::hint::black_box(predict()?);
        }
        evaluations += 100;
    }
    Ok((evaluations, timer.elapsed().as_secs_f64()))
}

/// Folds the 16-cell chain at N = 100 until settled: how many steps, and how long, a full fold
/// really takes (rather than the paper's fixed 2200 steps).
fn settle_row(args: &SpeedArgs) -> Result<SettleRow> {
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let membrane_bodies = cfg.membrane_bodies;
    let model = mixed_chain(SETTLE_CELLS, cfg)?;
    let (median_wall_s, outcome) = median_fold(&model, args.backend, args.repeats)?;
    Ok(SettleRow {
        cells: SETTLE_CELLS,
        membrane_bodies,
        steps: outcome.steps,
        settled: outcome.settled,
        median_wall_s,
    })
}

// ---------------------------------------------------------------------------------------------
// accuracy

#[derive(clap::Args)]
struct AccuracyArgs {
    /// Write every variant's time and errors, with all parameters, as JSON here.
    #[arg(long, default_value = "bench.json")]
    out: PathBuf,
    /// The Pareto plot (time against error); an SVG is written beside it.
    #[arg(long, default_value = "pareto.png")]
    png: PathBuf,
    /// Magnet forces every chain is folded at, N, comma-separated (default: the fold table's,
    /// the forces a design may choose and screen at).
    #[arg(long, value_delimiter = ',')]
    forces: Vec<f64>,
}

/// Membrane resolutions and substeps of the variants.
const ACCURACY_BODIES: [usize; 4] = [100, 64, 48, 32];
const ACCURACY_SUBSTEPS: [usize; 3] = [2, 4, 8];
/// Substeps of the reference (rapier, N = 100, until settled): half the default time step.
const REFERENCE_SUBSTEPS: usize = 4;
/// The fold table is timed over at least this long.
const SURROGATE_TIMING_S: f64 = 0.5;

/// A fixed mixed chain of the accuracy benchmark.
#[derive(Clone, Serialize)]
struct BenchChain {
    name: &'static str,
    softness: Vec<SoftnessPreset>,
    pressure_constants: Vec<f64>,
    directions: Vec<FoldDirection>,
}

/// A chain of the accuracy benchmark at one magnet force: what every variant folds.
struct BenchCase<'a> {
    chain: &'a BenchChain,
    magnet_force_n: f64,
}

fn bench_chains() -> Result<Vec<BenchChain>> {
    use FoldDirection::{Down, Up};
    use SoftnessPreset::{MaxSoft, MaxStiff, Mid, Soft, Stiff};
    let make = |name, softness: Vec<SoftnessPreset>, directions| -> Result<BenchChain> {
        let pressure_constants = softness
            .iter()
            .map(|p| p.pressure_constant())
            .collect::<Result<_, _>>()?;
        Ok(BenchChain {
            name,
            softness,
            pressure_constants,
            directions,
        })
    };
    Ok(vec![
        make("3 cells", vec![MaxSoft, Mid, MaxStiff], vec![Up, Up])?,
        make(
            "6 cells",
            vec![Soft, MaxStiff, MaxSoft, Stiff, Mid, Soft],
            vec![Up, Down, Down, Up, Up],
        )?,
        // As long as a letter's chain, with runs of folds both ways as in a letter.
        make(
            "12 cells",
            vec![
                MaxSoft, Mid, MaxSoft, Soft, MaxStiff, Stiff, MaxSoft, MaxSoft, Mid, Soft,
                MaxStiff, Soft,
            ],
            vec![Up, Up, Down, Up, Down, Down, Up, Up, Up, Down, Down],
        )?,
    ])
}

fn fold_config(membrane_bodies: usize, substeps: usize) -> SimConfig {
    SimConfig {
        membrane_bodies,
        substeps,
        until_settled: true,
        ..SimConfig::default()
    }
}

/// One simulator setting of the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
struct Variant {
    backend: Backend,
    membrane_bodies: usize,
    substeps: usize,
}

impl Variant {
    const REFERENCE: Variant = Variant {
        backend: Backend::Rapier,
        membrane_bodies: 100,
        substeps: REFERENCE_SUBSTEPS,
    };

    /// The design's verification setting: rapier at the simulator's defaults.
    fn verification() -> Variant {
        let d = SimConfig::default();
        Variant {
            backend: Backend::Rapier,
            membrane_bodies: d.membrane_bodies,
            substeps: d.substeps,
        }
    }

    fn label(&self) -> String {
        format!(
            "{} N={} sub={}",
            self.backend.name(),
            self.membrane_bodies,
            self.substeps
        )
    }

    /// The default settings of a backend (N = 100, 2 substeps), marked in the plot.
    fn is_default(&self) -> bool {
        let d = SimConfig::default();
        self.membrane_bodies == d.membrane_bodies && self.substeps == d.substeps
    }
}

/// A fold and its wall time, or the diagnosis of its failure.
struct Timed {
    wall_s: f64,
    outcome: Result<FoldOutcome, SimError>,
}

fn timed_fold(model: &ChainModel, backend: Backend) -> Timed {
    let started = Instant::now();
    let outcome = fold(model, backend, &mut |_, _| {});
    Timed {
        wall_s: started.elapsed().as_secs_f64(),
        outcome,
    }
}

/// Errors of one fold against the reference fold of the same chain at the same force.
#[derive(Clone, Serialize)]
struct ChainError {
    chain: &'static str,
    magnet_force_n: f64,
    wall_s: Option<f64>,
    steps: Option<usize>,
    settled: Option<bool>,
    mean_abs_d_alpha_deg: Option<f64>,
    /// Mean |d alpha| against the design's verification setting (rapier at the simulator's
    /// defaults) instead of the reference, degrees: what a screening model must match.
    mean_abs_d_alpha_vs_verification_deg: Option<f64>,
    /// `null` for the fold table, which does not model contact.
    max_abs_d_contact: Option<f64>,
    rmsd_pitch: Option<f64>,
    error: Option<String>,
}

impl ChainError {
    /// The entry of a case that gave no fold to compare, with why.
    fn failed(case: &BenchCase, error: String) -> ChainError {
        ChainError {
            chain: case.chain.name,
            magnet_force_n: case.magnet_force_n,
            wall_s: None,
            steps: None,
            settled: None,
            mean_abs_d_alpha_deg: None,
            mean_abs_d_alpha_vs_verification_deg: None,
            max_abs_d_contact: None,
            rmsd_pitch: None,
            error: Some(error),
        }
    }
}

/// A variant's errors at one magnet force, means over the chains.
#[derive(Serialize)]
struct ForceErrors {
    magnet_force_n: f64,
    mean_wall_s_per_fold: Option<f64>,
    mean_abs_d_alpha_deg: Option<f64>,
    /// See [`ChainError::mean_abs_d_alpha_vs_verification_deg`].
    mean_abs_d_alpha_vs_verification_deg: Option<f64>,
}

/// A variant's results over all chains and forces; the means are over them all.
#[derive(Serialize)]
struct AccuracyRow {
    variant: String,
    backend: Option<Backend>,
    membrane_bodies: Option<usize>,
    substeps: Option<usize>,
    is_default: bool,
    mean_wall_s_per_fold: Option<f64>,
    mean_steps: Option<f64>,
    mean_abs_d_alpha_deg: Option<f64>,
    /// See [`ChainError::mean_abs_d_alpha_vs_verification_deg`].
    mean_abs_d_alpha_vs_verification_deg: Option<f64>,
    max_abs_d_contact: Option<f64>,
    mean_rmsd_pitch: Option<f64>,
    /// The same means at each force (what the design's choice of screening setting reads).
    per_force: Vec<ForceErrors>,
    chains: Vec<ChainError>,
}

#[derive(Serialize)]
struct AccuracyReport {
    softfold_version: &'static str,
    magnet_forces_n: Vec<f64>,
    reference: Variant,
    reference_sim: SimConfig,
    /// Every variant runs this configuration with its own `membrane_bodies` and `substeps`.
    variant_sim: SimConfig,
    rest_pitch_m: f64,
    chains: Vec<BenchChain>,
    /// One per chain and force, chain-major as in each row's `chains`.
    reference_steps: Vec<usize>,
    reference_wall_s: Vec<f64>,
    threads: usize,
    surrogate_evaluations: usize,
    total_wall_s: f64,
    rows: Vec<AccuracyRow>,
}

fn alpha_of(centres: &[[f64; 2]]) -> Vec<f64> {
    let c: Vec<softfold::sim::Vec2> = centres
        .iter()
        .map(|p| softfold::sim::Vec2::new(p[0], p[1]))
        .collect();
    softfold::sim::measure::alpha_deg(&c)
}

fn mean(xs: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (sum, n) = xs
        .into_iter()
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| sum / n as f64)
}

fn max_of(xs: impl IntoIterator<Item = f64>) -> Option<f64> {
    xs.into_iter().reduce(f64::max)
}

/// The folds of one variant, one per case; an error names the first that failed.
fn outcomes<'a>(row: &'a [Timed], cases: &[BenchCase], what: &str) -> Result<Vec<&'a FoldOutcome>> {
    row.iter()
        .zip(cases)
        .map(|(t, c)| {
            t.outcome.as_ref().map_err(|e| {
                anyhow::anyhow!(
                    "the {what} fold of the {} chain at {} N: {e}",
                    c.chain.name,
                    c.magnet_force_n
                )
            })
        })
        .collect()
}

/// Mean |d alpha| of `centres` against `reference` centres, degrees.
fn mean_abs_d_alpha(reference: &[[f64; 2]], centres: &[[f64; 2]]) -> Result<f64> {
    mean(
        alpha_of(reference)
            .iter()
            .zip(alpha_of(centres))
            .map(|(r, a)| (r - a).abs()),
    )
    .context("a chain without interior cells")
}

/// Compares centres (and contacts, when given) with the reference outcome.
fn compare(
    reference: &FoldOutcome,
    centres: &[[f64; 2]],
    contact: Option<&[f64]>,
    pitch: f64,
) -> Result<(f64, Option<f64>, f64)> {
    let d_alpha = mean_abs_d_alpha(&reference.centers, centres)?;
    let d_contact = contact.and_then(|c| {
        max_of(
            reference
                .contact_fraction
                .iter()
                .zip(c)
                .map(|(r, x)| (r - x).abs()),
        )
    });
    let rmsd = procrustes_rmsd(centres, &reference.centers)? / pitch;
    Ok((d_alpha, d_contact, rmsd))
}

fn summarise(
    variant: String,
    setting: Option<Variant>,
    forces: &[f64],
    chains: Vec<ChainError>,
) -> AccuracyRow {
    let ok = || chains.iter().filter(|c| c.error.is_none());
    let all_ok = chains.iter().all(|c| c.error.is_none());
    let when_ok = |x: Option<f64>| if all_ok { x } else { None };
    let per_force = forces
        .iter()
        .map(|&f| {
            let at = || chains.iter().filter(move |c| c.magnet_force_n == f);
            let all_ok_at = at().all(|c| c.error.is_none());
            let when_ok = |x: Option<f64>| if all_ok_at { x } else { None };
            ForceErrors {
                magnet_force_n: f,
                mean_wall_s_per_fold: when_ok(mean(at().filter_map(|c| c.wall_s))),
                mean_abs_d_alpha_deg: when_ok(mean(at().filter_map(|c| c.mean_abs_d_alpha_deg))),
                mean_abs_d_alpha_vs_verification_deg: when_ok(mean(
                    at().filter_map(|c| c.mean_abs_d_alpha_vs_verification_deg),
                )),
            }
        })
        .collect();
    AccuracyRow {
        variant,
        backend: setting.map(|v| v.backend),
        membrane_bodies: setting.map(|v| v.membrane_bodies),
        substeps: setting.map(|v| v.substeps),
        is_default: setting.is_none_or(|v| v.is_default()),
        mean_wall_s_per_fold: when_ok(mean(ok().filter_map(|c| c.wall_s))),
        mean_steps: when_ok(mean(ok().filter_map(|c| c.steps.map(|s| s as f64)))),
        mean_abs_d_alpha_deg: when_ok(mean(ok().filter_map(|c| c.mean_abs_d_alpha_deg))),
        mean_abs_d_alpha_vs_verification_deg: when_ok(mean(
            ok().filter_map(|c| c.mean_abs_d_alpha_vs_verification_deg),
        )),
        max_abs_d_contact: when_ok(max_of(ok().filter_map(|c| c.max_abs_d_contact))),
        mean_rmsd_pitch: when_ok(mean(ok().filter_map(|c| c.rmsd_pitch))),
        per_force,
        chains,
    }
}

fn run_accuracy(args: AccuracyArgs) -> Result<()> {
    let started = Instant::now();
    let chains = bench_chains()?;
    let table = FoldModel::builtin()?;
    let forces = if args.forces.is_empty() {
        table.table().magnet_forces_n.clone()
    } else {
        args.forces.clone()
    };
    if let Some(f) = forces.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        anyhow::bail!("--forces: {f} is not a positive number of N");
    }
    let cases: Vec<BenchCase> = chains
        .iter()
        .flat_map(|chain| {
            forces.iter().map(move |&magnet_force_n| BenchCase {
                chain,
                magnet_force_n,
            })
        })
        .collect();
    let reference_cfg = fold_config(100, REFERENCE_SUBSTEPS);
    let pitch = reference_cfg.rest_pitch();
    let mut variants = vec![Variant::REFERENCE];
    for backend in [Backend::Rapier, Backend::Fast] {
        for membrane_bodies in ACCURACY_BODIES {
            for substeps in ACCURACY_SUBSTEPS {
                let v = Variant {
                    backend,
                    membrane_bodies,
                    substeps,
                };
                if v != Variant::REFERENCE {
                    variants.push(v);
                }
            }
        }
    }
    // Every (variant, case) fold in parallel, the slowest (finest rapier) first.
    let mut jobs: Vec<(usize, usize)> = (0..variants.len())
        .flat_map(|v| (0..cases.len()).map(move |c| (v, c)))
        .collect();
    let cost = |&(v, c): &(usize, usize)| {
        let var = variants[v];
        let per_step = if var.backend == Backend::Rapier { 5 } else { 1 };
        per_step * var.membrane_bodies * var.substeps * cases[c].chain.directions.len()
    };
    jobs.sort_by_key(|j| std::cmp::Reverse(cost(j)));
    eprintln!(
        "folding {} variants x {} chains x {} magnet forces on {} threads ...",
        variants.len(),
        chains.len(),
        forces.len(),
        rayon::current_num_threads()
    );
    let results: Vec<((usize, usize), Result<Timed>)> = jobs
        .par_iter()
        .map(|&(v, c)| {
            let var = variants[v];
            let cfg = fold_config(var.membrane_bodies, var.substeps);
            let case = &cases[c];
            let timed = chain(
                &case.chain.pressure_constants,
                &case.chain.directions,
                case.magnet_force_n,
                &cfg,
            )
            .map(|model| timed_fold(&model, var.backend))
            .map_err(anyhow::Error::from);
            ((v, c), timed)
        })
        .collect();
    let mut folds: Vec<Vec<Option<Timed>>> = (0..variants.len())
        .map(|_| (0..cases.len()).map(|_| None).collect())
        .collect();
    for ((v, c), timed) in results {
        folds[v][c] = Some(timed?);
    }
    let folds: Vec<Vec<Timed>> = folds
        .into_iter()
        .map(|row| row.into_iter().map(|t| t.expect("every job ran")).collect())
        .collect();
    let references = outcomes(&folds[0], &cases, "reference")?;
    let verification_index = variants
        .iter()
        .position(|v| *v == Variant::verification())
        .context("the verification setting is one of the variants")?;
    let verifications = outcomes(&folds[verification_index], &cases, "verification-setting")?;

    let mut rows = Vec::new();
    for (variant, row) in variants.iter().zip(&folds) {
        let per_chain = row
            .iter()
            .zip(&cases)
            .zip(references.iter().zip(&verifications))
            .map(
                |((t, c), (reference, verification))| -> Result<ChainError> {
                    Ok(match &t.outcome {
                        Ok(o) => {
                            let (a, k, r) =
                                compare(reference, &o.centers, Some(&o.contact_fraction), pitch)?;
                            ChainError {
                                chain: c.chain.name,
                                magnet_force_n: c.magnet_force_n,
                                wall_s: Some(t.wall_s),
                                steps: Some(o.steps),
                                settled: Some(o.settled),
                                mean_abs_d_alpha_deg: Some(a),
                                mean_abs_d_alpha_vs_verification_deg: Some(mean_abs_d_alpha(
                                    &verification.centers,
                                    &o.centers,
                                )?),
                                max_abs_d_contact: k,
                                rmsd_pitch: Some(r),
                                error: None,
                            }
                        }
                        Err(e) => ChainError {
                            wall_s: Some(t.wall_s),
                            ..ChainError::failed(c, e.to_string())
                        },
                    })
                },
            )
            .collect::<Result<Vec<_>>>()?;
        let name = if *variant == Variant::REFERENCE {
            format!("{} (reference)", variant.label())
        } else {
            variant.label()
        };
        rows.push(summarise(name, Some(*variant), &forces, per_chain));
    }

    // The fold table: time per chain evaluation over many evaluations.
    let mut surrogate_evaluations = 0usize;
    let mut per_chain = Vec::new();
    for ((c, reference), verification) in cases.iter().zip(&references).zip(&verifications) {
        let unmodelled = ChainError::failed(
            c,
            format!("the fold table has no slice at {} N", c.magnet_force_n),
        );
        if !table.table().magnet_forces_n.contains(&c.magnet_force_n) {
            per_chain.push(unmodelled);
            continue;
        }
        let predict = || {
            table.predict_centres(
                &c.chain.pressure_constants,
                &c.chain.directions,
                c.magnet_force_n,
                pitch,
            )
        };
        let centres = predict()?;
        let (evaluations, elapsed_s) = time_surrogate(predict)?;
        surrogate_evaluations += evaluations;
        let (a, _, r) = compare(reference, &centres, None, pitch)?;
        per_chain.push(ChainError {
            wall_s: Some(elapsed_s / evaluations as f64),
            mean_abs_d_alpha_deg: Some(a),
            mean_abs_d_alpha_vs_verification_deg: Some(mean_abs_d_alpha(
                &verification.centers,
                &centres,
            )?),
            rmsd_pitch: Some(r),
            error: None,
            ..unmodelled
        });
    }
    rows.push(summarise("fold table".into(), None, &forces, per_chain));

    print_accuracy(&rows);
    for row in &rows {
        for c in &row.chains {
            if let Some(e) = &c.error {
                eprintln!(
                    "{}, {} at {} N: {e}",
                    row.variant, c.chain, c.magnet_force_n
                );
            }
        }
    }
    write_figure(&args.png, &pareto_svg(&rows))?;
    let total_wall_s = started.elapsed().as_secs_f64();
    let report = AccuracyReport {
        softfold_version: env!("CARGO_PKG_VERSION"),
        magnet_forces_n: forces.clone(),
        reference: Variant::REFERENCE,
        reference_sim: reference_cfg,
        variant_sim: fold_config(100, SimConfig::default().substeps),
        rest_pitch_m: pitch,
        chains: chains.clone(),
        reference_steps: references.iter().map(|r| r.steps).collect(),
        reference_wall_s: folds[0].iter().map(|t| t.wall_s).collect(),
        threads: rayon::current_num_threads(),
        surrogate_evaluations,
        total_wall_s,
        rows,
    };
    write_json(&args.out, &report)?;
    eprintln!(
        "{:.1} s in all; wrote {} and {}",
        total_wall_s,
        args.out.display(),
        args.png.display()
    );
    Ok(())
}

fn opt(x: Option<f64>, precision: usize) -> String {
    x.map_or("-".into(), |x| format!("{x:.precision$}"))
}

fn print_accuracy(rows: &[AccuracyRow]) {
    let forces: Vec<f64> = rows
        .first()
        .map(|r| r.per_force.iter().map(|f| f.magnet_force_n).collect())
        .unwrap_or_default();
    let force_heads: String = forces
        .iter()
        .map(|_| format!(" {:>10}", "|d alpha|"))
        .collect();
    let force_units: String = forces
        .iter()
        .map(|f| format!(" {:>10}", format!("at {f} N")))
        .collect();
    eprintln!(
        "{:<30} {:>10} {:>8} {:>8} {:>10} {:>11} {:>8} {:>10}{force_heads}",
        "variant",
        "s per fold",
        "steps",
        "settled",
        "|d alpha|",
        "|d contact|",
        "RMSD",
        "|d alpha|"
    );
    eprintln!(
        "{:<30} {:>10} {:>8} {:>8} {:>10} {:>11} {:>8} {:>10}{force_units}",
        "", "(mean)", "(mean)", "", "mean, deg", "max", "pitches", "vs verif."
    );
    for r in rows {
        let wall = r.mean_wall_s_per_fold.map_or("-".into(), |w| {
            if w < 1e-3 {
                format!("{w:.2e}")
            } else {
                format!("{w:.3}")
            }
        });
        let settled = if r.backend.is_some() {
            let n = r.chains.iter().filter(|c| c.settled == Some(true)).count();
            format!("{n}/{}", r.chains.len())
        } else {
            "-".into()
        };
        let at_forces: String = r
            .per_force
            .iter()
            .map(|f| format!(" {:>10}", opt(f.mean_abs_d_alpha_vs_verification_deg, 2)))
            .collect();
        eprintln!(
            "{:<30} {:>10} {:>8} {:>8} {:>10} {:>11} {:>8} {:>10}{at_forces}",
            r.variant,
            wall,
            opt(r.mean_steps, 0),
            settled,
            opt(r.mean_abs_d_alpha_deg, 2),
            opt(r.max_abs_d_contact, 3),
            opt(r.mean_rmsd_pitch, 4),
            opt(r.mean_abs_d_alpha_vs_verification_deg, 2)
        );
    }
}

/// Time (log x) against centre RMSD: one line per backend and substeps through the resolutions,
/// the fold table as a point, the default choices as stars.
fn pareto_svg(rows: &[AccuracyRow]) -> String {
    let points: Vec<(&AccuracyRow, [f64; 2])> = rows
        .iter()
        .filter_map(|r| Some((r, [r.mean_wall_s_per_fold?, r.mean_rmsd_pitch?])))
        .collect();
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, 0.0_f64, 0.0_f64);
    for (_, p) in &points {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let mut plot = Plot::new(
        "Time against error (reference: rapier, N = 100, 4 substeps, until settled)",
        "wall time per fold (s); each line: N = 100, 64, 48, 32",
        "centre RMSD to the reference (pitches)",
        (x0 / 2.0, x1 * 2.0),
        (0.0, (y1 * 1.15).max(1e-3)),
    )
    .log_x();
    let series = [
        (Backend::Rapier, 2usize),
        (Backend::Rapier, 4),
        (Backend::Fast, 2),
        (Backend::Fast, 4),
    ];
    for (k, (backend, substeps)) in series.into_iter().enumerate() {
        let line: Vec<[f64; 2]> = points
            .iter()
            .filter(|(r, _)| r.backend == Some(backend) && r.substeps == Some(substeps))
            .map(|(_, p)| *p)
            .collect();
        let label = format!("{}, {substeps} substeps", backend.name());
        plot.line(&line, ramp(k as f64 / 3.0), &label, true);
    }
    for (r, p) in &points {
        if r.is_default {
            let label = match r.backend {
                Some(b) => format!("{} default", b.name()),
                None => "fold table".into(),
            };
            plot.star(*p, [200, 30, 30], &label);
        }
    }
    plot.to_svg()
}

// ---------------------------------------------------------------------------------------------
// stability

#[derive(clap::Args)]
struct StabilityArgs {
    /// Write the table, with every case's parameters, as JSON here.
    #[arg(long, default_value = "stability.json")]
    out: PathBuf,
}

/// Longest run of a stability case, steps (folding and measuring).
const STABILITY_MAX_STEPS: usize = 8000;
/// Area ratios a converged fold keeps.
const CONVERGED_AREA_BAND: (f64, f64) = (0.95, 1.05);

/// A hard case: cells (type, pressure constant), magnet force and simulation parameters.
#[derive(Clone, Serialize)]
struct HardCase {
    name: &'static str,
    cells: Vec<(CellType, f64)>,
    magnet_force_n: f64,
    sim: SimConfig,
}

fn hard_cases() -> Result<Vec<HardCase>> {
    let c = |p: SoftnessPreset| p.pressure_constant();
    let stiff = c(SoftnessPreset::MaxStiff)?;
    let soft = c(SoftnessPreset::MaxSoft)?;
    let types = |n: usize| -> Vec<CellType> {
        (0..n).map(|i| MIXED_TYPES[i % MIXED_TYPES.len()]).collect()
    };
    let mixed: Vec<CellType> = types(6);
    let presets = |n: usize| -> Result<Vec<f64>> {
        (0..n)
            .map(|i| Ok(c(SoftnessPreset::ALL[i % SoftnessPreset::ALL.len()])?))
            .collect()
    };
    let uniform = |ts: &[CellType], pc: f64| ts.iter().map(|&t| (t, pc)).collect::<Vec<_>>();
    let sim = SimConfig {
        until_settled: true,
        max_steps: STABILITY_MAX_STEPS,
        ..SimConfig::default()
    };
    Ok(vec![
        HardCase {
            name: "6 x max_stiff",
            cells: uniform(&mixed, stiff),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: sim.clone(),
        },
        HardCase {
            name: "6 x 10 max_stiff",
            cells: uniform(&mixed, 10.0 * stiff),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: sim.clone(),
        },
        HardCase {
            name: "6 x max_soft, 3 N",
            cells: uniform(&mixed, soft),
            magnet_force_n: 3.0,
            sim: sim.clone(),
        },
        HardCase {
            name: "32 cells, N = 48",
            cells: types(32).into_iter().zip(presets(32)?).collect(),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: SimConfig {
                membrane_bodies: 48,
                ..sim.clone()
            },
        },
        HardCase {
            name: "12 x A (folds onto itself)",
            cells: uniform(&[CellType::A; 12], c(SoftnessPreset::Mid)?),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: sim.clone(),
        },
        HardCase {
            name: "6 mixed, dt = 1/30",
            cells: mixed.iter().copied().zip(presets(6)?).collect(),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: SimConfig {
                dt: 1.0 / 30.0,
                ..sim
            },
        },
    ])
}

impl HardCase {
    fn model(&self) -> Result<ChainModel, SimError> {
        let cells = self
            .cells
            .iter()
            .enumerate()
            .map(|(i, &(cell_type, pc))| {
                CellSpec {
                    cell_type,
                    softness: None,
                    pressure_constant: Some(pc),
                }
                .resolve(i)
            })
            .collect::<Result<_, _>>()?;
        ChainModel::new(cells, self.magnet_force_n, self.sim.clone())
    }
}

#[derive(Serialize)]
struct StabilityRow {
    case: &'static str,
    backend: Backend,
    converged: bool,
    /// All attempts, the unstable ones included.
    wall_s: f64,
    /// Substeps of the run measured: the case's own, or the safe settings'; `null` when every
    /// attempt went unstable.
    substeps: Option<usize>,
    /// Present when the case went unstable at its own settings and was re-run with more substeps.
    safe_settings: Option<SafeSettings>,
    steps: Option<usize>,
    settled: Option<bool>,
    area_ratio_min: Option<f64>,
    area_ratio_max: Option<f64>,
    interpenetrating_pairs: Option<usize>,
    widest_hinge_gap_body_radii: Option<f64>,
    /// Every number of the outcome (centres, contacts, angles, areas, settling samples) is finite.
    all_finite: Option<bool>,
    /// Why the run did not converge: the simulator's diagnosis, or which check failed.
    diagnosis: Option<String>,
}

#[derive(Serialize)]
struct StabilityReport {
    softfold_version: &'static str,
    converged_area_band: (f64, f64),
    threads: usize,
    total_wall_s: f64,
    cases: Vec<HardCase>,
    rows: Vec<StabilityRow>,
}

fn all_finite(o: &FoldOutcome) -> bool {
    let settling = o
        .settling
        .iter()
        .flat_map(|s| [s.kinetic_energy_j, s.max_speed, s.max_cell_speed]);
    o.centers
        .iter()
        .flatten()
        .chain(&o.contact_fraction)
        .chain(&o.alpha_deg)
        .chain(&o.turning_deg)
        .chain(&o.area_ratio)
        .copied()
        .chain(settling)
        .chain(o.final_positions.iter().flat_map(|p| [p.x, p.y]))
        .all(f64::is_finite)
}

/// Folds a hard case, with more substeps if it goes unstable at its own, and checks the result.
fn stability_row(case: &HardCase, backend: Backend) -> Result<StabilityRow> {
    let started = Instant::now();
    let run = with_safe_settings(case.model()?, |model| fold(model, backend, &mut |_, _| {}));
    let mut row = StabilityRow {
        case: case.name,
        backend,
        converged: false,
        wall_s: started.elapsed().as_secs_f64(),
        substeps: None,
        safe_settings: None,
        steps: None,
        settled: None,
        area_ratio_min: None,
        area_ratio_max: None,
        interpenetrating_pairs: None,
        widest_hinge_gap_body_radii: None,
        all_finite: None,
        diagnosis: None,
    };
    let (model, o) = match run {
        Ok(run) => {
            row.substeps = Some(run.model.cfg.substeps);
            row.safe_settings = run.safe_settings;
            (run.model, run.result)
        }
        Err(e) => {
            row.diagnosis = Some(e.to_string());
            return Ok(row);
        }
    };
    let finite = all_finite(&o);
    let lo = o.area_ratio.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = o
        .area_ratio
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let overlaps = interpenetrations(&model, &o.final_positions).len();
    let (gap, _) = widest_hinge_gap(&model, &o.final_positions);
    let mut failed = Vec::new();
    if !finite {
        failed.push("a non-finite number in the outcome".to_string());
    }
    if !o.settled {
        failed.push(format!(
            "not settled: in the last {} of {} steps a cell centre moved, rigid motion taken out, \
             faster than {} m/s or farther than {} m",
            case.sim.settle_window_steps, o.steps, case.sim.settle_speed, case.sim.settle_distance
        ));
    }
    if !(lo >= CONVERGED_AREA_BAND.0 && hi <= CONVERGED_AREA_BAND.1) {
        failed.push(format!(
            "area ratio {lo:.3} to {hi:.3} outside [{}, {}]",
            CONVERGED_AREA_BAND.0, CONVERGED_AREA_BAND.1
        ));
    }
    if overlaps > 0 {
        failed.push(format!("{overlaps} interpenetrating cell pairs"));
    }
    row.converged = failed.is_empty();
    row.diagnosis = (!failed.is_empty()).then(|| failed.join("; "));
    row.steps = Some(o.steps);
    row.settled = Some(o.settled);
    row.area_ratio_min = Some(lo);
    row.area_ratio_max = Some(hi);
    row.interpenetrating_pairs = Some(overlaps);
    row.widest_hinge_gap_body_radii = Some(gap / model.body_radius);
    row.all_finite = Some(finite);
    Ok(row)
}

/// The table's last column: the diagnosis, after what made the case re-run with safe settings.
fn stability_note(r: &StabilityRow) -> String {
    let diagnosis = r.diagnosis.as_deref().unwrap_or("");
    let (Some(safe), Some(steps)) = (&r.safe_settings, r.steps) else {
        return diagnosis.to_string();
    };
    let run = format!("{} substeps ({steps} steps)", safe.substeps);
    if r.converged {
        format!("{}; converged with {run}", safe.reason)
    } else {
        format!("{}; with {run}: {diagnosis}", safe.reason)
    }
}

fn run_stability(args: StabilityArgs) -> Result<()> {
    let started = Instant::now();
    let cases = hard_cases()?;
    let jobs: Vec<(usize, Backend)> = (0..cases.len())
        .flat_map(|c| [Backend::Rapier, Backend::Fast].map(|b| (c, b)))
        .collect();
    eprintln!(
        "folding {} hard cases x 2 backends on {} threads ...",
        cases.len(),
        rayon::current_num_threads()
    );
    let rows = jobs
        .par_iter()
        .map(|&(c, b)| stability_row(&cases[c], b))
        .collect::<Result<Vec<_>>>()?;
    eprintln!(
        "{:<28} {:>7} {:>9} {:>8} {:>7} {:>7} {:>13} {:>6} {:>5}  diagnosis",
        "case", "backend", "converged", "substeps", "steps", "wall s", "area ratio", "gap/r", "NaN"
    );
    for r in &rows {
        let area = match (r.area_ratio_min, r.area_ratio_max) {
            (Some(lo), Some(hi)) => format!("{lo:.3}-{hi:.3}"),
            _ => "-".into(),
        };
        eprintln!(
            "{:<28} {:>7} {:>9} {:>8} {:>7} {:>7.1} {:>13} {:>6} {:>5}  {}",
            r.case,
            r.backend.name(),
            if r.converged { "yes" } else { "no" },
            r.substeps.map_or("-".into(), |s| s.to_string()),
            r.steps.map_or("-".into(), |s| s.to_string()),
            r.wall_s,
            area,
            opt(r.widest_hinge_gap_body_radii, 2),
            r.all_finite.map_or("-", |f| if f { "no" } else { "YES" }),
            stability_note(r)
        );
    }
    let total_wall_s = started.elapsed().as_secs_f64();
    let report = StabilityReport {
        softfold_version: env!("CARGO_PKG_VERSION"),
        converged_area_band: CONVERGED_AREA_BAND,
        threads: rayon::current_num_threads(),
        total_wall_s,
        cases,
        rows,
    };
    write_json(&args.out, &report)?;
    eprintln!("{total_wall_s:.1} s in all; wrote {}", args.out.display());
    Ok(())
}
