//! Convergence of the forward model: each backend folds the benchmark chains at successively
//! refined settings (each rung halves the integration step), until the folds stop changing; the
//! model is the limit the rungs approach. Where both backends have converged, their folds are
//! compared, and each backend is started from the other's settled state to see whether it stays.
use rayon::prelude::*;
use serde::Serialize;

use super::BenchChain;
use crate::sim::equilibrium::{residual, Residual};
use crate::sim::{fold, Backend, FoldOutcome, SimConfig, SimError, SimSetting as Setting};

/// A fold and its wall time, s.
type TimedFold = Result<(FoldOutcome, f64), SimError>;

/// Change of alpha (deg, largest over the interior cells) below which a refinement counts as
/// converged.
pub const CONVERGED_ALPHA_DEG: f64 = 0.5;
/// Change of contact fraction (largest over the joints) below which a refinement counts as
/// converged.
pub const CONVERGED_CONTACT: f64 = 0.01;

/// The refinement ladder of a backend at the paper's resolution: substeps doubling from the
/// coarsest usable to 16 (fast) or 32 (rapier, whose iterative joints converge more slowly);
/// solver passes (`constraint_passes`, `pgs_iterations`) as in the base configuration.
pub fn ladder(backend: Backend) -> Vec<Setting> {
    let substeps: &[usize] = match backend {
        Backend::Fast => &[1, 2, 4, 8, 16],
        Backend::Rapier => &[2, 4, 8, 16, 32],
    };
    substeps
        .iter()
        .map(|&substeps| Setting {
            backend,
            membrane_bodies: SimConfig::default().membrane_bodies,
            substeps,
        })
        .collect()
}

/// One fold of one chain at one setting.
#[derive(Clone, Debug, Serialize)]
pub struct FoldRecord {
    pub chain: String,
    pub setting: Setting,
    pub alpha_deg: Vec<f64>,
    pub contact_fraction: Vec<f64>,
    pub steps: usize,
    pub settled: bool,
    pub wall_s: f64,
    /// How far the settled state is from the model's equilibrium (absent when unstable).
    pub residual: Option<Residual>,
    /// The diagnosis of a fold that went unstable at this setting: the rung then has no
    /// measurements, and the ladder has not converged below it.
    pub unstable: Option<String>,
}

impl FoldRecord {
    /// The record of a fold that went unstable: its diagnosis and no measurements.
    fn unstable(chain: String, setting: Setting, diagnosis: String) -> Self {
        Self {
            chain,
            setting,
            alpha_deg: Vec::new(),
            contact_fraction: Vec::new(),
            steps: 0,
            settled: false,
            wall_s: 0.0,
            residual: None,
            unstable: Some(diagnosis),
        }
    }
}

/// A chain's ladder on one backend: the change from each rung to the next, and the first rung
/// from which every further refinement changes less than the bounds.
#[derive(Clone, Debug, Serialize)]
pub struct LadderSummary {
    pub chain: String,
    pub backend: Backend,
    /// `(largest |d alpha| deg, largest |d contact|)` from rung k to rung k + 1.
    pub changes: Vec<(f64, f64)>,
    /// Index into the ladder of the converged rung, if one is.
    pub converged_at: Option<usize>,
}

/// The two backends on one chain: their converged (or finest) folds compared, and each started
/// from the other's settled state.
#[derive(Clone, Debug, Serialize)]
pub struct Agreement {
    pub chain: String,
    pub fast: Setting,
    pub rapier: Setting,
    pub mean_d_alpha_deg: f64,
    pub max_d_alpha_deg: f64,
    pub max_d_contact: f64,
    /// How far the fast backend, started at rest from rapier's settled state, moved before it came
    /// to rest again: `(largest |d alpha| deg, largest |d contact|)`; absent when it went unstable.
    pub fast_from_rapier_moves: Option<(f64, f64)>,
    /// The same for rapier started from the fast backend's settled state.
    pub rapier_from_fast_moves: Option<(f64, f64)>,
    /// The diagnosis of every swap that went unstable.
    pub swap_diagnoses: Vec<String>,
}

/// Everything `bench convergence` measured.
#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceReport {
    pub softfold_version: &'static str,
    /// The simulation parameters every fold shares, but for each setting's own.
    pub base: SimConfig,
    pub converged_alpha_deg: f64,
    pub converged_contact: f64,
    pub chains: Vec<BenchChain>,
    pub ladders: Vec<Vec<Setting>>,
    pub folds: Vec<FoldRecord>,
    pub summaries: Vec<LadderSummary>,
    pub agreement: Vec<Agreement>,
}

/// Folds every chain at every rung of both ladders (in parallel, `tick` once per fold), then the
/// state swaps at each backend's converged rung.
pub fn run(
    chains: &[BenchChain],
    base: &SimConfig,
    tick: &(dyn Fn() + Sync),
) -> Result<ConvergenceReport, SimError> {
    let ladders = vec![ladder(Backend::Fast), ladder(Backend::Rapier)];
    let jobs: Vec<(usize, Setting)> = (0..chains.len())
        .flat_map(|c| ladders.iter().flatten().map(move |s| (c, *s)))
        .collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    // The slowest folds first, so that the last ones to finish are short.
    order.sort_by_key(|&j| std::cmp::Reverse(cost(&chains[jobs[j].0], &jobs[j].1)));
    let mut outcomes: Vec<(usize, TimedFold)> = order
        .par_iter()
        .map(|&j| {
            let (c, setting) = jobs[j];
            let result = timed_fold(&chains[c], &setting, base, None);
            tick();
            (j, result)
        })
        .collect();
    outcomes.sort_by_key(|(j, _)| *j);
    let mut folds = Vec::with_capacity(jobs.len());
    let mut finals = Vec::with_capacity(jobs.len());
    for ((c, setting), (_, outcome)) in jobs.iter().zip(outcomes) {
        let chain = chains[*c].name.clone();
        match outcome {
            Ok((outcome, wall_s)) => {
                let model = chains[*c].model(&setting.apply(base))?;
                folds.push(FoldRecord {
                    chain,
                    setting: *setting,
                    residual: Some(residual(&model, &outcome.final_positions)),
                    alpha_deg: outcome.alpha_deg,
                    contact_fraction: outcome.contact_fraction,
                    steps: outcome.steps,
                    settled: outcome.settled,
                    wall_s,
                    unstable: None,
                });
                finals.push(outcome.final_positions);
            }
            Err(unstable @ SimError::Unstable { .. }) => {
                folds.push(FoldRecord::unstable(chain, *setting, unstable.to_string()));
                finals.push(Vec::new());
            }
            Err(e) => return Err(e),
        }
    }
    let summaries: Vec<LadderSummary> = chains
        .iter()
        .flat_map(|chain| {
            let folds = &folds;
            ladders.iter().map(move |ladder| {
                let rungs: Vec<&FoldRecord> =
                    ladder.iter().map(|s| find(folds, &chain.name, s)).collect();
                summarise(&chain.name, ladder[0].backend, &rungs)
            })
        })
        .collect();
    let mut agreement = Vec::with_capacity(chains.len());
    for chain in chains {
        let pick = |backend: Backend| {
            let summary = summaries
                .iter()
                .find(|s| s.chain == chain.name && s.backend == backend)
                .expect("every chain has a ladder per backend");
            let ladder = &ladders[if backend == Backend::Fast { 0 } else { 1 }];
            ladder[summary.converged_at.unwrap_or(ladder.len() - 1)]
        };
        let (fast, rapier) = (pick(Backend::Fast), pick(Backend::Rapier));
        let index = |s: &Setting| {
            jobs.iter()
                .position(|(c, j)| chains[*c].name == chain.name && j == s)
                .expect("every rung was folded")
        };
        let (f, r) = (&folds[index(&fast)], &folds[index(&rapier)]);
        // A ladder unstable up to its finest rung has no fold to compare.
        if f.unstable.is_some() || r.unstable.is_some() {
            tick();
            continue;
        }
        let mut swap_diagnoses = Vec::new();
        let mut moves =
            |setting: &Setting, from: &[crate::sim::Vec2], settled: &FoldRecord| match timed_fold(
                chain,
                setting,
                base,
                Some(from.to_vec()),
            ) {
                Ok((outcome, _)) => Ok(Some((
                    max_abs_diff(&settled.alpha_deg, &outcome.alpha_deg),
                    max_abs_diff(&settled.contact_fraction, &outcome.contact_fraction),
                ))),
                Err(unstable @ SimError::Unstable { .. }) => {
                    swap_diagnoses.push(format!("{}: {unstable}", setting.label()));
                    Ok(None)
                }
                Err(e) => Err(e),
            };
        let fast_from_rapier_moves = moves(&fast, &finals[index(&rapier)], r)?;
        let rapier_from_fast_moves = moves(&rapier, &finals[index(&fast)], f)?;
        agreement.push(Agreement {
            chain: chain.name.clone(),
            fast,
            rapier,
            mean_d_alpha_deg: mean_abs_diff(&f.alpha_deg, &r.alpha_deg),
            max_d_alpha_deg: max_abs_diff(&f.alpha_deg, &r.alpha_deg),
            max_d_contact: max_abs_diff(&f.contact_fraction, &r.contact_fraction),
            fast_from_rapier_moves,
            rapier_from_fast_moves,
            swap_diagnoses,
        });
        tick();
    }
    Ok(ConvergenceReport {
        softfold_version: env!("CARGO_PKG_VERSION"),
        base: base.clone(),
        converged_alpha_deg: CONVERGED_ALPHA_DEG,
        converged_contact: CONVERGED_CONTACT,
        chains: chains.to_vec(),
        ladders,
        folds,
        summaries,
        agreement,
    })
}

/// Progress ticks of `run`: one per rung of both ladders, and one per chain for its swaps.
pub fn tick_count(chains: &[BenchChain]) -> usize {
    chains.len() * (ladder(Backend::Fast).len() + ladder(Backend::Rapier).len() + 1)
}

/// Relative cost of a fold, to start the slowest first.
fn cost(chain: &BenchChain, setting: &Setting) -> usize {
    let per_substep = match setting.backend {
        Backend::Rapier => 8,
        Backend::Fast => 1,
    };
    per_substep * setting.substeps * chain.cells.len().pow(2)
}

fn timed_fold(
    chain: &BenchChain,
    setting: &Setting,
    base: &SimConfig,
    start: Option<Vec<crate::sim::Vec2>>,
) -> TimedFold {
    let mut model = chain.model(&setting.apply(base))?;
    if let Some(positions) = start {
        model = model.with_start_positions(positions)?;
    }
    let started = std::time::Instant::now();
    let outcome = fold(&model, setting.backend, &mut |_, _| {})?;
    Ok((outcome, started.elapsed().as_secs_f64()))
}

fn find<'a>(folds: &'a [FoldRecord], chain: &str, setting: &Setting) -> &'a FoldRecord {
    folds
        .iter()
        .find(|f| f.chain == chain && f.setting == *setting)
        .expect("every rung was folded")
}

fn summarise(chain: &str, backend: Backend, rungs: &[&FoldRecord]) -> LadderSummary {
    // An unstable rung changes by an unbounded amount (written as null).
    let changes: Vec<(f64, f64)> = rungs
        .windows(2)
        .map(|w| match (&w[0].unstable, &w[1].unstable) {
            (None, None) => (
                max_abs_diff(&w[0].alpha_deg, &w[1].alpha_deg),
                max_abs_diff(&w[0].contact_fraction, &w[1].contact_fraction),
            ),
            _ => (f64::INFINITY, f64::INFINITY),
        })
        .collect();
    let small = |&(a, c): &(f64, f64)| a < CONVERGED_ALPHA_DEG && c < CONVERGED_CONTACT;
    // The first rung after which every change is small (the finest rung has nothing to compare
    // with, so it never counts as converged on its own).
    let converged_at = (0..changes.len()).find(|&k| changes[k..].iter().all(small));
    LadderSummary {
        chain: chain.into(),
        backend,
        changes,
        converged_at,
    }
}

/// Largest |a_i - b_i| over the pairs (0 for none).
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Mean |a_i - b_i| over the pairs (0 for none).
pub fn mean_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    let pairs = a.len().min(b.len());
    if pairs == 0 {
        return 0.0;
    }
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / pairs as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rung(substeps: usize, alpha: f64, unstable: bool) -> FoldRecord {
        let setting = Setting {
            backend: Backend::Fast,
            membrane_bodies: 100,
            substeps,
        };
        if unstable {
            return FoldRecord::unstable("chain".into(), setting, "simulation unstable".into());
        }
        FoldRecord {
            chain: "chain".into(),
            setting,
            alpha_deg: vec![alpha],
            contact_fraction: vec![0.5],
            steps: 1000,
            settled: true,
            wall_s: 1.0,
            residual: None,
            unstable: None,
        }
    }

    #[test]
    fn a_ladder_converges_only_above_its_unstable_and_its_moving_rungs() {
        let rungs = [
            rung(1, 0.0, true),
            rung(2, 120.0, false),
            rung(4, 121.0, false),
            rung(8, 121.2, false),
            rung(16, 121.3, false),
        ];
        let refs: Vec<&FoldRecord> = rungs.iter().collect();
        let summary = summarise("chain", Backend::Fast, &refs);
        assert!(summary.changes[0].0.is_infinite());
        assert!((summary.changes[1].0 - 1.0).abs() < 1e-9);
        assert_eq!(summary.converged_at, Some(2));
        let unstable_at_the_top = [rung(2, 120.0, false), rung(4, 0.0, true)];
        let refs: Vec<&FoldRecord> = unstable_at_the_top.iter().collect();
        assert_eq!(summarise("chain", Backend::Fast, &refs).converged_at, None);
    }
}
