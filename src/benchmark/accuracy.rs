//! Speed against error of every simulator setting and of the fold table, on the mixed chains of
//! [`accuracy_chains`] at the fold table's magnet forces. Errors are measured against a
//! converged reference and against the design's verification setting (what a screening setting
//! must match). The design's choice of screening setting reads the errors and steps of the report
//! committed as `data/accuracy.json` (`design::screen_setting::MeasuredSettings`), not its times.
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{accuracy_chains, BenchChain};
use crate::characterize::{FoldModel, TableError};
use crate::shape::{procrustes_rmsd, ShapeError};
use crate::sim::{fold, measure, Backend, FoldOutcome, SimConfig, SimError, SimSetting, Vec2};

/// Errors of the accuracy benchmark and of reading its report.
#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Shape(#[from] ShapeError),
    #[error("{0}")]
    Invalid(String),
}

/// Membrane resolutions of the fast backend's settings.
pub const FAST_BODIES: [usize; 4] = [100, 64, 48, 32];
/// Substeps of the fast backend's settings.
pub const FAST_SUBSTEPS: [usize; 4] = [1, 2, 4, 8];
/// Substeps of rapier's settings (at N = 100; coarser resolutions are not converged either).
pub const RAPIER_SUBSTEPS: [usize; 3] = [4, 8, 16];

/// The converged reference: the fast backend at N = 100 and 16 substeps, which `bench
/// convergence` finds within 0.4 deg of rapier's most refined folds of these chains.
pub const REFERENCE: SimSetting = SimSetting {
    backend: Backend::Fast,
    membrane_bodies: 100,
    substeps: 16,
};

/// The design's verification setting: the fast backend at the simulator's defaults.
pub fn verification() -> SimSetting {
    SimSetting::of(Backend::Fast, &SimConfig::default())
}

/// Every setting the benchmark folds, the reference first.
pub fn settings() -> Vec<SimSetting> {
    let mut settings = vec![REFERENCE];
    for membrane_bodies in FAST_BODIES {
        for substeps in FAST_SUBSTEPS {
            settings.push(SimSetting {
                backend: Backend::Fast,
                membrane_bodies,
                substeps,
            });
        }
    }
    for substeps in RAPIER_SUBSTEPS {
        settings.push(SimSetting {
            backend: Backend::Rapier,
            membrane_bodies: 100,
            substeps,
        });
    }
    settings
}

/// Errors of one fold against the reference fold of the same chain at the same force.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainError {
    pub chain: String,
    pub magnet_force_n: f64,
    pub wall_s: Option<f64>,
    pub steps: Option<usize>,
    pub settled: Option<bool>,
    pub mean_abs_d_alpha_deg: Option<f64>,
    /// Mean |d alpha| against the design's verification setting instead of the reference,
    /// degrees: what a screening setting must match.
    pub mean_abs_d_alpha_vs_verification_deg: Option<f64>,
    /// `null` for the fold table, which does not model contact.
    pub max_abs_d_contact: Option<f64>,
    pub rmsd_pitch: Option<f64>,
    pub error: Option<String>,
}

impl ChainError {
    /// The entry of a case that gave no fold to compare, with why.
    fn failed(chain: &BenchChain, error: String) -> ChainError {
        ChainError {
            chain: chain.name.clone(),
            magnet_force_n: chain.magnet_force_n,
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

/// A setting's errors at one magnet force, means over the chains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceErrors {
    pub magnet_force_n: f64,
    pub mean_wall_s_per_fold: Option<f64>,
    pub mean_abs_d_alpha_deg: Option<f64>,
    /// See [`ChainError::mean_abs_d_alpha_vs_verification_deg`].
    pub mean_abs_d_alpha_vs_verification_deg: Option<f64>,
}

/// A setting's results over all chains and forces; the means are over them all.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AccuracyRow {
    pub variant: String,
    /// `null` for the fold table.
    pub setting: Option<SimSetting>,
    /// The setting is its backend's default (marked in the plot).
    pub is_default: bool,
    pub mean_wall_s_per_fold: Option<f64>,
    pub mean_steps: Option<f64>,
    pub mean_abs_d_alpha_deg: Option<f64>,
    /// See [`ChainError::mean_abs_d_alpha_vs_verification_deg`].
    pub mean_abs_d_alpha_vs_verification_deg: Option<f64>,
    pub max_abs_d_contact: Option<f64>,
    pub mean_rmsd_pitch: Option<f64>,
    /// The same means at each force (what the design's choice of screening setting reads).
    pub per_force: Vec<ForceErrors>,
    pub chains: Vec<ChainError>,
}

/// The report of `softfold bench accuracy` (`data/accuracy.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccuracyReport {
    pub softfold_version: String,
    pub magnet_forces_n: Vec<f64>,
    pub reference: SimSetting,
    /// The setting whose folds `mean_abs_d_alpha_vs_verification_deg` compares with.
    pub verification: SimSetting,
    /// Every setting runs this configuration with its own resolution and substeps.
    pub sim: SimConfig,
    pub rest_pitch_m: f64,
    /// One per chain and force, in the order of each row's `chains`.
    pub chains: Vec<BenchChain>,
    pub threads: usize,
    pub surrogate_evaluations: usize,
    pub total_wall_s: f64,
    pub rows: Vec<AccuracyRow>,
}

/// Folds every chain at every force with every setting (in parallel, the slowest first; `tick`
/// once per fold), and predicts each with `table`.
pub fn run(
    forces: &[f64],
    table: &FoldModel,
    tick: &(dyn Fn() + Sync),
) -> Result<AccuracyReport, AccuracyError> {
    let started = Instant::now();
    if let Some(f) = forces.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(AccuracyError::Invalid(format!(
            "magnet force {f} is not a positive number of N"
        )));
    }
    let cases: Vec<BenchChain> = forces.iter().flat_map(|&f| accuracy_chains(f)).collect();
    let sim = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let pitch = sim.rest_pitch();
    let settings = settings();
    let mut jobs: Vec<(usize, usize)> = (0..settings.len())
        .flat_map(|s| (0..cases.len()).map(move |c| (s, c)))
        .collect();
    let cost = |&(s, c): &(usize, usize)| {
        let setting = settings[s];
        let per_step = if setting.backend == Backend::Rapier {
            5
        } else {
            1
        };
        per_step * setting.membrane_bodies * setting.substeps * cases[c].cells.len()
    };
    jobs.sort_by_key(|j| std::cmp::Reverse(cost(j)));
    let mut results: Vec<((usize, usize), Timed)> = jobs
        .par_iter()
        .map(|&(s, c)| {
            let timed = timed_fold(&cases[c], &settings[s].apply(&sim), settings[s].backend);
            tick();
            ((s, c), timed)
        })
        .collect();
    results.sort_by_key(|(job, _)| *job);
    let folds: Vec<Vec<Timed>> = settings
        .iter()
        .enumerate()
        .map(|(s, _)| {
            results
                .iter()
                .filter(|((rs, _), _)| *rs == s)
                .map(|(_, t)| t.clone())
                .collect()
        })
        .collect();
    let references = outcomes(&folds[0], &cases, "reference")?;
    let verification_index = settings
        .iter()
        .position(|s| *s == verification())
        .ok_or_else(|| AccuracyError::Invalid("the verification is not a setting".into()))?;
    let verifications = outcomes(&folds[verification_index], &cases, "verification")?;
    let mut rows = Vec::with_capacity(settings.len() + 1);
    for (s, (setting, row)) in settings.iter().zip(&folds).enumerate() {
        let per_chain = row
            .iter()
            .zip(&cases)
            .zip(references.iter().zip(&verifications))
            .map(|((t, chain), (reference, verification))| match &t.outcome {
                Ok(o) => Ok(ChainError {
                    chain: chain.name.clone(),
                    magnet_force_n: chain.magnet_force_n,
                    wall_s: Some(t.wall_s),
                    steps: Some(o.steps),
                    settled: Some(o.settled),
                    mean_abs_d_alpha_deg: Some(mean_abs_d_alpha(&reference.centers, &o.centers)?),
                    mean_abs_d_alpha_vs_verification_deg: Some(mean_abs_d_alpha(
                        &verification.centers,
                        &o.centers,
                    )?),
                    max_abs_d_contact: max_of(
                        reference
                            .contact_fraction
                            .iter()
                            .zip(&o.contact_fraction)
                            .map(|(r, x)| (r - x).abs()),
                    ),
                    rmsd_pitch: Some(procrustes_rmsd(&o.centers, &reference.centers)? / pitch),
                    error: None,
                }),
                Err(e) => Ok(ChainError {
                    wall_s: Some(t.wall_s),
                    ..ChainError::failed(chain, e.clone())
                }),
            })
            .collect::<Result<Vec<_>, AccuracyError>>()?;
        let mut name = setting.label();
        if s == 0 {
            name.push_str(" (reference)");
        }
        let is_default = *setting == SimSetting::of(setting.backend, &SimConfig::default());
        rows.push(summarise(
            name,
            Some(*setting),
            is_default,
            forces,
            per_chain,
        ));
    }
    let (table_row, surrogate_evaluations) =
        table_row(table, &cases, &references, &verifications, pitch, forces)?;
    rows.push(table_row);
    Ok(AccuracyReport {
        softfold_version: env!("CARGO_PKG_VERSION").into(),
        magnet_forces_n: forces.to_vec(),
        reference: REFERENCE,
        verification: verification(),
        sim,
        rest_pitch_m: pitch,
        chains: cases,
        threads: rayon::current_num_threads(),
        surrogate_evaluations,
        total_wall_s: started.elapsed().as_secs_f64(),
        rows,
    })
}

/// The fold table's row: each chain predicted, timed over many predictions.
fn table_row(
    table: &FoldModel,
    cases: &[BenchChain],
    references: &[&FoldOutcome],
    verifications: &[&FoldOutcome],
    pitch: f64,
    forces: &[f64],
) -> Result<(AccuracyRow, usize), AccuracyError> {
    let mut evaluations = 0usize;
    let mut per_chain = Vec::with_capacity(cases.len());
    for ((chain, reference), verification) in cases.iter().zip(references).zip(verifications) {
        let unmodelled = ChainError::failed(
            chain,
            format!("the fold table has no slice at {} N", chain.magnet_force_n),
        );
        if !table
            .table()
            .magnet_forces_n
            .contains(&chain.magnet_force_n)
        {
            per_chain.push(unmodelled);
            continue;
        }
        let model = chain.model(&SimConfig::default())?;
        let pressure_constants: Vec<f64> =
            model.cells.iter().map(|c| c.pressure_constant).collect();
        let directions = model.fold_directions();
        let predict = || {
            table.predict_centres(
                &pressure_constants,
                &directions,
                chain.magnet_force_n,
                pitch,
            )
        };
        let centres = predict()?;
        let (n, elapsed_s) = time_calls(predict)?;
        evaluations += n;
        per_chain.push(ChainError {
            wall_s: Some(elapsed_s / n as f64),
            mean_abs_d_alpha_deg: Some(mean_abs_d_alpha(&reference.centers, &centres)?),
            mean_abs_d_alpha_vs_verification_deg: Some(mean_abs_d_alpha(
                &verification.centers,
                &centres,
            )?),
            rmsd_pitch: Some(procrustes_rmsd(&centres, &reference.centers)? / pitch),
            error: None,
            ..unmodelled
        });
    }
    Ok((
        summarise("fold table".into(), None, true, forces, per_chain),
        evaluations,
    ))
}

/// The fold table is timed over at least this long, s.
pub const SURROGATE_TIMING_S: f64 = 0.5;

/// Calls `predict` in batches of 100 for at least [`SURROGATE_TIMING_S`]; returns the calls
/// made and the seconds they took.
pub fn time_calls<T, E>(mut predict: impl FnMut() -> Result<T, E>) -> Result<(usize, f64), E> {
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

/// A fold and its wall time, or the diagnosis of its failure.
#[derive(Clone)]
struct Timed {
    wall_s: f64,
    outcome: Result<FoldOutcome, String>,
}

fn timed_fold(chain: &BenchChain, cfg: &SimConfig, backend: Backend) -> Timed {
    let started = Instant::now();
    let outcome = chain
        .model(cfg)
        .and_then(|model| fold(&model, backend, &mut |_, _| {}))
        .map_err(|e| e.to_string());
    Timed {
        wall_s: started.elapsed().as_secs_f64(),
        outcome,
    }
}

/// The folds of one setting, one per case; an error names the first that failed.
fn outcomes<'a>(
    row: &'a [Timed],
    cases: &[BenchChain],
    what: &str,
) -> Result<Vec<&'a FoldOutcome>, AccuracyError> {
    row.iter()
        .zip(cases)
        .map(|(t, c)| {
            t.outcome.as_ref().map_err(|e| {
                AccuracyError::Invalid(format!(
                    "the {what} fold of the {} chain at {} N: {e}",
                    c.name, c.magnet_force_n
                ))
            })
        })
        .collect()
}

fn alpha_of(centres: &[[f64; 2]]) -> Vec<f64> {
    let c: Vec<Vec2> = centres.iter().map(|p| Vec2::new(p[0], p[1])).collect();
    measure::alpha_deg(&c)
}

/// Mean |d alpha| of `centres` against `reference` centres, degrees.
fn mean_abs_d_alpha(reference: &[[f64; 2]], centres: &[[f64; 2]]) -> Result<f64, AccuracyError> {
    mean(
        alpha_of(reference)
            .iter()
            .zip(alpha_of(centres))
            .map(|(r, a)| (r - a).abs()),
    )
    .ok_or_else(|| AccuracyError::Invalid("a chain without interior cells".into()))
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

fn summarise(
    variant: String,
    setting: Option<SimSetting>,
    is_default: bool,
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
        setting,
        is_default,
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
