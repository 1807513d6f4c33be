//! What the screening and verification stages fold with: the search's candidates folded by
//! simulation in parallel, corrected by what they folded, and the folds ranked.
use std::cmp::Ordering;

use rayon::prelude::*;

use super::estimate::{ranking_success, Judged, SuccessEstimate};
use super::evolve::{Candidate, Search};
use super::verify::{verify, CoarseRest, ShapeScore, SimulatedFold};
use super::{DesignConfig, DesignError, Reporter};
use crate::sim::{Backend, SimConfig};

/// A candidate to fold, its scale, and the screening fold it may continue from.
pub(super) type Pick<'a> = (Candidate, f64, Option<CoarseRest<'a>>);

/// A simulator setting candidates at one magnet force are folded by.
#[derive(Clone, Copy)]
pub(super) struct Simulator<'a> {
    pub(super) magnet_force_n: f64,
    pub(super) backend: Backend,
    pub(super) sim: &'a SimConfig,
}

/// The simulator of a stage at each magnet force the design searches: a candidate is folded by
/// its force's.
#[derive(Clone, Copy)]
pub(super) struct Simulators<'a>(pub(super) &'a [Simulator<'a>]);

impl<'a> Simulators<'a> {
    /// The simulator of candidates at the magnet force `magnet_force_n`.
    pub(super) fn at(&self, magnet_force_n: f64) -> Simulator<'a> {
        let at_force = self.0.iter().find(|s| s.magnet_force_n == magnet_force_n);
        // Every layout is planned at one of the design's forces.
        *at_force.unwrap_or(&self.0[0])
    }
}

/// Folds candidates of the search by simulation, collecting the failures for the warnings and
/// telling `progress` of every fold.
pub(super) struct Folder<'a> {
    pub(super) search: &'a Search<'a>,
    /// The diagnosis of every fold that failed.
    pub(super) failures: Vec<String>,
    pub(super) progress: &'a Reporter<'a>,
}

impl Folder<'_> {
    /// Folds every pick (a candidate and its scale) in parallel; those that fold, best first.
    pub(super) fn fold_all(
        &mut self,
        picks: Vec<(Candidate, f64)>,
        simulators: Simulators,
    ) -> Result<Vec<Folded>, DesignError> {
        let picks = picks.into_iter().map(|(c, scale)| (c, scale, None));
        self.fold_picks(picks.collect(), simulators)
    }

    /// [`Self::fold_all`], each pick with a screening fold it may continue from
    /// ([`verify`](verify::verify)); [`DesignError::Cancelled`] once the design is cancelled.
    pub(super) fn fold_picks(
        &mut self,
        picks: Vec<Pick>,
        simulators: Simulators,
    ) -> Result<Vec<Folded>, DesignError> {
        let (search, cfg, progress) = (self.search, self.search.cfg, self.progress);
        let results: Vec<_> = picks
            .into_par_iter()
            .map(|(candidate, scale, coarse_rest)| {
                let layout = &search.layouts[candidate.layout];
                let simulator = simulators.at(layout.magnet_force_n);
                let sequence =
                    candidate.sequence(cfg.softness, layout.magnet_force_n, simulator.sim);
                let mut watch = progress.watch();
                let result = verify(
                    sequence,
                    (scale, cfg.placement()),
                    layout,
                    search.target,
                    simulator.backend,
                    coarse_rest,
                    &mut |_| watch.step(),
                );
                watch.finish();
                let verified = result?;
                let judged = Judged {
                    candidate: &candidate,
                    placed: &verified.score,
                    scale: verified.scale,
                };
                let success = ranking_success(search, judged)?;
                Ok(Folded {
                    candidate,
                    scale,
                    verified,
                    success,
                })
            })
            .collect();
        // The folds it stopped are failures of no candidate's.
        progress.check()?;
        let mut ok: Vec<Folded> = results
            .into_iter()
            .filter_map(|r: Result<Folded, DesignError>| {
                r.map_err(|e| self.failures.push(e.to_string())).ok()
            })
            .collect();
        ok.sort_by(|a, b| a.rank(cfg, b));
        Ok(ok)
    }

    /// Each round corrects the `breadth` best designs so far by what their simulations folded
    /// and folds the corrections on the same simulator, at every gain of [`CORRECTION_GAINS`]
    /// in parallel. `attempted` folds made `folded` (some may have failed): the rounds are
    /// planned as [`planned_folds`] plans them, and the progress is told of what is not folded.
    pub(super) fn refine(
        &mut self,
        folded: &mut Vec<Folded>,
        attempted: usize,
        simulators: Simulators,
        (rounds, breadth): (usize, usize),
    ) -> Result<(), DesignError> {
        let (search, cfg) = (self.search, self.search.cfg);
        let mut attempted = attempted;
        for _ in 0..rounds {
            let planned = breadth.min(attempted) * CORRECTION_GAINS.len();
            attempted += planned;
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
            self.progress.drop_planned(planned - picks.len());
            folded.extend(self.fold_all(picks, simulators)?);
            folded.sort_by(|a, b| a.rank(cfg, b));
        }
        Ok(())
    }
}

/// Folds of a stage that folds `first` picks and corrects them for `rounds` rounds of `breadth`
/// candidates each ([`Folder::refine`]), if none fails.
pub(super) fn planned_folds(first: usize, rounds: usize, breadth: usize) -> usize {
    (0..rounds).fold(first, |folds, _| {
        folds + breadth.min(folds) * CORRECTION_GAINS.len()
    })
}

/// Fractions of the measured model error a correction round takes out, folded side by side (two,
/// for the two cores the corrections would otherwise leave one of idle): the full correction
/// can overshoot where cells interact.
const CORRECTION_GAINS: [f64; 2] = [1.0, 0.5];

/// A candidate folded by a simulator.
pub(super) struct Folded {
    pub(super) candidate: Candidate,
    pub(super) scale: f64,
    pub(super) verified: SimulatedFold,
    /// The fold table's estimate of its success under the spread ([`ranking_success`]).
    pub(super) success: Option<SuccessEstimate>,
}

impl Folded {
    pub(super) fn misfit(&self, cfg: &DesignConfig) -> f64 {
        self.fold_rank(cfg).misfit
    }

    /// What ranks it among folds.
    pub(super) fn fold_rank(&self, cfg: &DesignConfig) -> FoldRank {
        let success = self.success.as_ref().map_or(0.0, |e| e.fraction);
        FoldRank::of(cfg, &self.verified.score, success)
    }

    /// Its order against `other` in every ranking of folds, better first ([`FoldRank`]).
    pub(super) fn rank(&self, cfg: &DesignConfig, other: &Folded) -> Ordering {
        self.fold_rank(cfg).cmp(&other.fold_rank(cfg))
    }
}

/// What ranks a fold, simulated or predicted by the fold table: whether it misses a tolerance,
/// then its expected success under the fabrication spread, then its misfit. A fold that meets
/// both tolerances ranks before one that does not, whatever their misfits: a design within what
/// the user accepts beats a closer fit that is not. Among those alike in that, the one more of
/// whose copies the fold table expects to survive fabrication ranks first, and the nominal fit
/// breaks ties (as between folds that every copy survives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FoldRank {
    pub(super) misses_tolerance: bool,
    /// The fold table's expected success, a fraction (0 for every fold when not estimated,
    /// `rank_samples` 0).
    pub(super) success: f64,
    /// [`DesignConfig::misfit`].
    pub(super) misfit: f64,
}

impl FoldRank {
    /// The rank of a fold scored `score` by `cfg`, with the expected success `success`.
    pub(super) fn of(cfg: &DesignConfig, score: &ShapeScore, success: f64) -> Self {
        Self {
            misses_tolerance: !cfg.within_tolerance(score.hausdorff_pitch, score.iou),
            success,
            misfit: cfg.misfit(score.rmsd_pitch, score.hausdorff_pitch, score.iou),
        }
    }

    pub(super) fn cmp(&self, other: &Self) -> Ordering {
        self.misses_tolerance
            .cmp(&other.misses_tolerance)
            .then(other.success.total_cmp(&self.success))
            .then(self.misfit.total_cmp(&other.misfit))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rank(misses_tolerance: bool, misfit: f64) -> FoldRank {
        ranked(misses_tolerance, 0.0, misfit)
    }

    fn ranked(misses_tolerance: bool, success: f64, misfit: f64) -> FoldRank {
        FoldRank {
            misses_tolerance,
            success,
            misfit,
        }
    }

    /// Each correction round folds the best `breadth` so far at both gains.
    #[test]
    fn the_planned_folds_count_every_correction_round() {
        assert_eq!(planned_folds(3, 0, 2), 3);
        assert_eq!(planned_folds(3, 2, 2), 3 + 4 + 4);
        assert_eq!(planned_folds(1, 2, 2), 1 + 2 + 4);
        assert_eq!(planned_folds(2, 1, 1), 2 + 2);
        assert_eq!(planned_folds(0, 3, 2), 0);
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

    /// Among folds within both tolerances, the one more copies survive ranks first, however
    /// much closer the other fits; equal success falls back on the fit; and a fold that misses
    /// a tolerance ranks after one within, however robust.
    #[test]
    fn expected_success_ranks_before_the_nominal_fit() {
        assert_eq!(
            ranked(false, 0.9, 1.6).cmp(&ranked(false, 0.5, 1.2)),
            Ordering::Less
        );
        assert_eq!(
            ranked(false, 0.9, 1.2).cmp(&ranked(false, 0.9, 1.6)),
            Ordering::Less
        );
        assert_eq!(
            ranked(true, 1.0, 1.2).cmp(&ranked(false, 0.1, 1.6)),
            Ordering::Greater
        );
    }
}
