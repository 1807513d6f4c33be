//! Folding the search's candidates by simulation, correcting them by what they folded, and
//! ranking the folds: the machinery of the screening and verification stages.
use std::cmp::Ordering;

use rayon::prelude::*;

use super::evolve::{Candidate, Search};
use super::verify::{verify, CoarseRest, Verified};
use super::{DesignConfig, DesignError};
use crate::sim::{Backend, SimConfig};

/// A candidate to fold, its scale, and the screening fold it may continue from.
pub(super) type Pick<'a> = (Candidate, f64, Option<CoarseRest<'a>>);

/// A simulator setting candidates are folded by.
#[derive(Clone, Copy)]
pub(super) struct Simulator<'a> {
    pub(super) backend: Backend,
    pub(super) sim: &'a SimConfig,
}

/// Folds candidates of the search by simulation, collecting the failures for the warnings.
pub(super) struct Folder<'a> {
    pub(super) search: &'a Search<'a>,
    pub(super) failures: Vec<String>,
}

impl Folder<'_> {
    /// Folds every pick (a candidate and its scale) in parallel; those that fold, best first.
    pub(super) fn fold_all(
        &mut self,
        picks: Vec<(Candidate, f64)>,
        simulator: Simulator,
    ) -> Vec<Folded> {
        let picks = picks.into_iter().map(|(c, scale)| (c, scale, None));
        self.fold_picks(picks.collect(), simulator)
    }

    /// [`Self::fold_all`], each pick with a screening fold it may continue from
    /// ([`verify`](verify::verify)).
    pub(super) fn fold_picks(&mut self, picks: Vec<Pick>, simulator: Simulator) -> Vec<Folded> {
        let (search, cfg) = (self.search, self.search.cfg);
        let results: Vec<_> = picks
            .into_par_iter()
            .map(|(candidate, scale, coarse_rest)| {
                let layout = &search.layouts[candidate.layout];
                let sequence =
                    candidate.sequence(cfg.softness, layout.magnet_force_n, simulator.sim);
                verify(
                    sequence,
                    (scale, cfg.placement()),
                    layout,
                    search.target,
                    simulator.backend,
                    coarse_rest,
                )
                .map(|verified| Folded {
                    candidate,
                    scale,
                    verified,
                })
            })
            .collect();
        let mut ok: Vec<Folded> = results
            .into_iter()
            .filter_map(|r| {
                r.map_err(|e| {
                    self.failures
                        .push(format!("a candidate failed to fold: {e}"))
                })
                .ok()
            })
            .collect();
        ok.sort_by(|a, b| a.rank(cfg, b));
        ok
    }

    /// Each round corrects the `breadth` best designs so far by what their simulations folded
    /// and folds the corrections on the same simulator, at every gain of [`CORRECTION_GAINS`]
    /// in parallel.
    pub(super) fn refine(
        &mut self,
        folded: &mut Vec<Folded>,
        simulator: Simulator,
        (rounds, breadth): (usize, usize),
    ) -> Result<(), DesignError> {
        let (search, cfg) = (self.search, self.search.cfg);
        for _ in 0..rounds {
            let picks = folded
                .iter()
                .take(breadth)
                .flat_map(|best| {
                    let turning = &best.verified.outcome.turning_deg;
                    CORRECTION_GAINS.iter().map(move |&gain| {
                        let refined = search.corrected(&best.candidate, turning, gain)?;
                        let scale = search.score(refined.clone())?.scale;
                        Ok((refined, scale))
                    })
                })
                .collect::<Result<Vec<_>, DesignError>>()?;
            folded.extend(self.fold_all(picks, simulator));
            folded.sort_by(|a, b| a.rank(cfg, b));
        }
        Ok(())
    }
}

/// Fractions of the measured model error a correction round takes out, folded side by side (two,
/// for the two cores the corrections would otherwise leave one of idle): the full correction
/// can overshoot where cells interact.
const CORRECTION_GAINS: [f64; 2] = [1.0, 0.5];

/// A candidate folded by a simulator.
pub(super) struct Folded {
    pub(super) candidate: Candidate,
    pub(super) scale: f64,
    pub(super) verified: Verified,
}

impl Folded {
    pub(super) fn misfit(&self, cfg: &DesignConfig) -> f64 {
        let s = &self.verified.score;
        cfg.misfit(s.rmsd_pitch, s.hausdorff_pitch, s.iou)
    }

    /// Its order against `other` in every ranking of folds, better first ([`FoldRank`]).
    pub(super) fn rank(&self, cfg: &DesignConfig, other: &Folded) -> Ordering {
        FoldRank::of(self, cfg).cmp(&FoldRank::of(other, cfg))
    }
}

/// What ranks a fold: whether it misses a tolerance, then its misfit. A fold that meets both
/// tolerances ranks before one that does not, whatever their misfits: a design within what the
/// user accepts beats a closer fit that is not.
#[derive(Clone, Copy, Debug)]
struct FoldRank {
    misses_tolerance: bool,
    misfit: f64,
}

impl FoldRank {
    fn of(folded: &Folded, cfg: &DesignConfig) -> Self {
        let s = &folded.verified.score;
        Self {
            misses_tolerance: !cfg.within_tolerance(s.hausdorff_pitch, s.iou),
            misfit: folded.misfit(cfg),
        }
    }

    fn cmp(&self, other: &Self) -> Ordering {
        self.misses_tolerance
            .cmp(&other.misses_tolerance)
            .then(self.misfit.total_cmp(&other.misfit))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rank(misses_tolerance: bool, misfit: f64) -> FoldRank {
        FoldRank {
            misses_tolerance,
            misfit,
        }
    }

    /// A fold within both tolerances ranks before any that misses one, however much closer the
    /// other fits; among folds alike in that, the smaller misfit first.
    #[test]
    fn a_fold_within_tolerance_ranks_before_a_closer_fit_that_misses() {
        assert_eq!(rank(false, 1.6).cmp(&rank(true, 1.2)), Ordering::Less);
        assert_eq!(rank(true, 1.2).cmp(&rank(false, 1.6)), Ordering::Greater);
        assert_eq!(rank(false, 1.2).cmp(&rank(false, 1.6)), Ordering::Less);
        assert_eq!(rank(true, 1.6).cmp(&rank(true, 1.2)), Ordering::Greater);
        assert_eq!(rank(true, 1.2).cmp(&rank(true, 1.2)), Ordering::Equal);
    }
}
