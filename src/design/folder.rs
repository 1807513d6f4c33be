//! The screening and verification stages: folding the search's candidates by simulation,
//! correcting them by what they folded, and ranking the folds.
use std::cmp::Ordering;

use rayon::prelude::*;

use super::evolve::{Candidate, Scored, Search};
use super::screening::{ScreenPick, ScreeningCheck};
use super::verify::{verify, CoarseRest, Verified};
use super::{best_per_layout, DesignConfig, DesignError, ForceScreened, Reporter, Stage};
use crate::sim::{Backend, SimConfig, SimSetting};

/// A candidate to fold, its scale, and the screening fold it may continue from.
pub(super) type Pick<'a> = (Candidate, f64, Option<CoarseRest<'a>>);

/// A simulator setting candidates are folded by.
#[derive(Clone, Copy)]
pub(super) struct Simulator<'a> {
    pub(super) backend: Backend,
    pub(super) sim: &'a SimConfig,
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
        simulator: Simulator,
    ) -> Result<Vec<Folded>, DesignError> {
        let picks = picks.into_iter().map(|(c, scale)| (c, scale, None));
        self.fold_picks(picks.collect(), simulator)
    }

    /// [`Self::fold_all`], each pick with a screening fold it may continue from
    /// ([`verify`](verify::verify)); [`DesignError::Cancelled`] once the design is cancelled.
    pub(super) fn fold_picks(
        &mut self,
        picks: Vec<Pick>,
        simulator: Simulator,
    ) -> Result<Vec<Folded>, DesignError> {
        let (search, cfg, progress) = (self.search, self.search.cfg, self.progress);
        let results: Vec<_> = picks
            .into_par_iter()
            .map(|(candidate, scale, coarse_rest)| {
                let layout = &search.layouts[candidate.layout];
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
                result.map(|verified| Folded {
                    candidate,
                    scale,
                    verified,
                })
            })
            .collect();
        // The folds it stopped are failures of no candidate's.
        progress.check()?;
        let mut ok: Vec<Folded> = results
            .into_iter()
            .filter_map(|r| r.map_err(|e| self.failures.push(e.to_string())).ok())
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
        simulator: Simulator,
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
            folded.extend(self.fold_all(picks, simulator)?);
            folded.sort_by(|a, b| a.rank(cfg, b));
        }
        Ok(())
    }
}

/// Folds of a stage that folds `first` picks and corrects them for `rounds` rounds of `breadth`
/// candidates each ([`Folder::refine`]), if none fails.
fn planned_folds(first: usize, rounds: usize, breadth: usize) -> usize {
    (0..rounds).fold(first, |folds, _| {
        folds + breadth.min(folds) * CORRECTION_GAINS.len()
    })
}

/// The verification's simulation parameters: the design's, started from the screening setting's
/// rest state when [`DesignConfig::verify_from_screening`] asks for it and it applies.
pub(super) fn verification_config(
    cfg: &DesignConfig,
    screening: &ScreenPick,
    backend: Backend,
) -> SimConfig {
    let mut sim = cfg.sim.clone();
    let applies = cfg.verify_from_screening
        && backend == Backend::Fast
        && sim.until_settled
        && sim.coarse_start.is_none()
        && screening.model != SimSetting::of(backend, &sim);
    if applies {
        sim.coarse_start = Some(screening.model);
    }
    sim
}

/// The screening and correction stage: each force's best candidates folded on the screening
/// setting and corrected by what they folded; returns every force's screened designs, best
/// first, and a summary of each.
///
/// Each force is screened on its own, and only the force of the best screened design is verified
/// (near-ties: see [`verification_picks`]): the fold table misjudges chains of one force against
/// another's (it ranked P better at 1 N, whose folds then missed the targets by more). A force
/// the table puts far behind is not screened at all.
pub(super) fn screen_and_correct(
    folder: &mut Folder,
    ranked_per_force: &[Vec<Scored>],
    screen_model: Simulator,
) -> Result<(Vec<Vec<Folded>>, Vec<ForceScreened>), DesignError> {
    let cfg = folder.search.cfg;
    let table_misfits: Vec<f64> = ranked_per_force.iter().map(|r| r[0].misfit).collect();
    let table_best = table_misfits.iter().copied().fold(f64::INFINITY, f64::min);
    // Each force's picks, if it is worth screening.
    let picks_per_force: Vec<Option<Vec<(Candidate, f64)>>> = ranked_per_force
        .iter()
        .zip(&table_misfits)
        .map(|(ranked, &table_misfit)| {
            (table_misfit <= table_best * (1.0 + cfg.force_screen_margin))
                .then(|| best_per_layout(ranked, cfg.screen_candidates))
        })
        .collect();
    let rounds = (cfg.refine_rounds, cfg.refine_breadth);
    let planned = picks_per_force
        .iter()
        .flatten()
        .map(|picks| planned_folds(picks.len(), rounds.0, rounds.1))
        .sum();
    let forces = cfg.magnet_forces_n.len();
    (folder.progress).begin(Stage::Screening, planned, forces, screen_model.sim);
    let mut per_force = Vec::new();
    let mut forces_screened = Vec::new();
    for (index, ((picks, &table_misfit), &magnet_force_n)) in picks_per_force
        .into_iter()
        .zip(&table_misfits)
        .zip(&cfg.magnet_forces_n)
        .enumerate()
    {
        let worth_screening = picks.is_some();
        let folded = if let Some(picks) = picks {
            folder.progress.at_force(index, magnet_force_n);
            let attempted = picks.len();
            let mut folded = folder.fold_all(picks, screen_model)?;
            folder.refine(&mut folded, attempted, screen_model, rounds)?;
            folded.dedup_by(|a, b| a.candidate == b.candidate);
            folded
        } else {
            Vec::new()
        };
        let best = folded.first();
        forces_screened.push(ForceScreened {
            magnet_force_n,
            table_misfit,
            screened: worth_screening,
            cells: best.map(|f| f.candidate.log_c.len()),
            misfit: best.map(|f| f.misfit(cfg)),
            hausdorff_pitch: best.map(|f| f.verified.score.hausdorff_pitch),
            iou: best.map(|f| f.verified.score.iou),
        });
        per_force.push(folded);
    }
    Ok((per_force, forces_screened))
}

/// The verification stage: the screened designs of [`verification_picks`] folded in full and
/// corrected; returns the best of all, the Hausdorff distance (pitches) of every design
/// verified, best first, and each screened pick's Hausdorff distance screened and verified.
pub(super) fn verify_best(
    folder: &mut Folder,
    per_force: &[Vec<Folded>],
    (screen_model, verification_model): (Simulator, Simulator),
) -> Result<(Folded, Vec<f64>, Vec<ScreeningCheck>), DesignError> {
    let cfg = folder.search.cfg;
    let screened = verification_picks(per_force, cfg);
    let planned = planned_folds(screened.len(), cfg.verify_refine_rounds, 1);
    let forces = cfg.magnet_forces_n.len();
    (folder.progress).begin(Stage::Verification, planned, forces, verification_model.sim);
    let picks = screened
        .iter()
        .map(|f| {
            let coarse_rest = CoarseRest {
                backend: screen_model.backend,
                screened: &f.verified,
            };
            (f.candidate.clone(), f.scale, Some(coarse_rest))
        })
        .collect();
    let attempted = screened.len();
    let mut verified = folder.fold_picks(picks, verification_model)?;
    let checks = screened
        .iter()
        .filter_map(|s| {
            let v = verified.iter().find(|v| v.candidate == s.candidate)?;
            Some(ScreeningCheck {
                screened_hausdorff_pitch: s.verified.score.hausdorff_pitch,
                verified_hausdorff_pitch: v.verified.score.hausdorff_pitch,
            })
        })
        .collect();
    folder.refine(
        &mut verified,
        attempted,
        verification_model,
        (cfg.verify_refine_rounds, 1),
    )?;
    let hausdorff_pitch = verified
        .iter()
        .map(|f| f.verified.score.hausdorff_pitch)
        .collect();
    let chosen = verified
        .into_iter()
        .next()
        .ok_or_else(|| match folder.failures.first() {
            Some(first) => DesignError::NothingFolded {
                first_failure: first.clone(),
            },
            None => DesignError::NothingToVerify,
        })?;
    Ok((chosen, hausdorff_pitch, checks))
}

/// The screened designs to verify: the best `verify_candidates` of the force whose best screened
/// design ranks best ([`FoldRank`]), except that the best design of a force within
/// `force_tie_margin` of its misfit takes the place of its last: a near-tie between forces is
/// left to the verification.
fn verification_picks<'a>(per_force: &'a [Vec<Folded>], cfg: &DesignConfig) -> Vec<&'a Folded> {
    // The first on ties.
    let Some((winner, best)) = per_force
        .iter()
        .enumerate()
        .filter_map(|(g, l)| Some((g, l.first()?)))
        .reduce(|a, b| if b.1.rank(cfg, a.1).is_lt() { b } else { a })
        .map(|(g, f)| (g, f.misfit(cfg)))
    else {
        return Vec::new();
    };
    let mut picks: Vec<&Folded> = per_force[winner]
        .iter()
        .take(cfg.verify_candidates)
        .collect();
    let rivals = per_force.iter().enumerate().filter_map(|(g, l)| {
        let rival = l.first()?;
        (g != winner && rival.misfit(cfg) <= best * (1.0 + cfg.force_tie_margin)).then_some(rival)
    });
    for (slot, rival) in (1..picks.len()).rev().zip(rivals) {
        picks[slot] = rival;
    }
    picks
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
}
