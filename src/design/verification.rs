//! The verification stage: the best screened designs folded in full by the verification setting,
//! on from their screening folds' rest states, and corrected; the best verified one is the
//! design.
use super::folder::{planned_folds, FoldRank, Folded, Folder, Simulators};
use super::screen_setting::ScreenPick;
use super::screening::ScreeningCheck;
use super::verify::CoarseRest;
use super::{DesignConfig, DesignError, Stage};
use crate::sim::{Backend, SimConfig, SimSetting};

/// The verification's simulation parameters at one magnet force: the design's, started from the
/// rest state of that force's screening setting when [`DesignConfig::verify_from_screening`] asks
/// for it and it applies.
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

/// The verification stage: the screened designs of [`verification_picks`] folded in full and
/// corrected; returns the best of all, the Hausdorff distance (pitches) of every design
/// verified, best first, and each screened pick's Hausdorff distance screened and verified.
pub(super) fn verify_best(
    folder: &mut Folder,
    per_force: &[Vec<Folded>],
    (screen_models, verification_models): (Simulators, Simulators),
) -> Result<(Folded, Vec<f64>, Vec<ScreeningCheck>), DesignError> {
    let (search, cfg) = (folder.search, folder.search.cfg);
    let screened = verification_picks(per_force, cfg);
    let planned = planned_folds(screened.len(), cfg.verify_refine_rounds, 1);
    let forces = cfg.forces_searched().len();
    // Every force's verification folds for as many steps.
    let nominal_sim = verification_models.0[0].sim;
    (folder.progress).begin(Stage::Verification, planned, forces, nominal_sim);
    let picks = screened
        .iter()
        .map(|f| {
            let force = search.layouts[f.candidate.layout].magnet_force_n;
            let coarse_rest = CoarseRest {
                backend: screen_models.at(force).backend,
                screened: &f.verified,
            };
            (f.candidate.clone(), f.scale, Some(coarse_rest))
        })
        .collect();
    let attempted = screened.len();
    let mut verified = folder.fold_picks(picks, verification_models)?;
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
        verification_models,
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
/// design ranks best ([`FoldRank`]), except that the best design of every other force within
/// `force_tie_margin` of its misfit takes the place of one of its picks after its best, the
/// last first, or is verified besides when there are fewer: a near-tie between forces is left
/// to the verification.
pub(super) fn verification_picks<'a>(
    per_force: &'a [Vec<Folded>],
    cfg: &DesignConfig,
) -> Vec<&'a Folded> {
    let screened: Vec<(usize, Option<FoldRank>)> = per_force
        .iter()
        .map(|folds| (folds.len(), folds.first().map(|f| f.fold_rank(cfg))))
        .collect();
    picks_by_rank(&screened, cfg)
        .into_iter()
        .map(|(force, k)| &per_force[force][k])
        .collect()
}

/// [`verification_picks`] of forces that screened `(folds, the best one's rank)` each: the picks
/// as (force, index into its screened folds, best first).
fn picks_by_rank(
    screened: &[(usize, Option<FoldRank>)],
    cfg: &DesignConfig,
) -> Vec<(usize, usize)> {
    // The first on ties.
    let Some((winner, best)) = screened
        .iter()
        .enumerate()
        .filter_map(|(force, (_, rank))| Some((force, (*rank)?)))
        .reduce(|a, b| if b.1.cmp(&a.1).is_lt() { b } else { a })
    else {
        return Vec::new();
    };
    let mut picks: Vec<(usize, usize)> = (0..screened[winner].0.min(cfg.verify_candidates))
        .map(|k| (winner, k))
        .collect();
    let rivals: Vec<(usize, usize)> = screened
        .iter()
        .enumerate()
        .filter_map(|(force, (_, rank))| {
            let tied = (*rank)?.misfit <= best.misfit * (1.0 + cfg.force_tie_margin);
            (force != winner && tied).then_some((force, 0))
        })
        .collect();
    picks.truncate(picks.len().saturating_sub(rivals.len()).max(1));
    picks.extend(rivals.into_iter().rev());
    picks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screened(folds: usize, misses_tolerance: bool, misfit: f64) -> (usize, Option<FoldRank>) {
        let rank = FoldRank {
            misses_tolerance,
            success: 0.0,
            misfit,
        };
        (folds, Some(rank))
    }

    fn cfg(verify_candidates: usize) -> DesignConfig {
        DesignConfig {
            verify_candidates,
            force_tie_margin: 0.05,
            ..DesignConfig::default()
        }
    }

    /// The best force's best designs are verified; a force that screened nothing, or one far
    /// behind, is not.
    #[test]
    fn the_best_forces_designs_are_verified() {
        let forces = [(0, None), screened(5, false, 1.0), screened(4, false, 2.0)];
        assert_eq!(picks_by_rank(&forces, &cfg(3)), [(1, 0), (1, 1), (1, 2)]);
        assert_eq!(picks_by_rank(&forces, &cfg(9)).len(), 5);
        assert_eq!(picks_by_rank(&[(0, None)], &cfg(2)), []);
    }

    /// A fold within both tolerances wins over a closer fit that misses one; the closer fit, by
    /// its misfit within the margin, is still verified in the winner's last slot.
    #[test]
    fn the_winner_is_the_best_ranked_not_the_closest_fit() {
        let forces = [screened(3, true, 0.5), screened(3, false, 1.0)];
        assert_eq!(picks_by_rank(&forces, &cfg(2)), [(1, 0), (0, 0)]);
        let far = [screened(3, true, 2.0), screened(3, false, 1.0)];
        assert_eq!(picks_by_rank(&far, &cfg(2)), [(1, 0), (1, 1)]);
    }

    /// A rival force within the tie margin takes the winner's last slot; with one slot it is
    /// verified besides the winner's best, not dropped; the first of equal forces wins.
    #[test]
    fn a_tied_force_is_verified_whatever_the_slots() {
        let forces = [screened(3, false, 1.0), screened(3, false, 1.04)];
        assert_eq!(picks_by_rank(&forces, &cfg(2)), [(0, 0), (1, 0)]);
        assert_eq!(picks_by_rank(&forces, &cfg(3)), [(0, 0), (0, 1), (1, 0)]);
        assert_eq!(picks_by_rank(&forces, &cfg(1)), [(0, 0), (1, 0)]);
        let equal = [screened(3, false, 1.0), screened(3, false, 1.0)];
        assert_eq!(picks_by_rank(&equal, &cfg(1)), [(0, 0), (1, 0)]);
        let beyond = [screened(3, false, 1.0), screened(3, false, 1.06)];
        assert_eq!(picks_by_rank(&beyond, &cfg(1)), [(0, 0)]);
    }

    /// Two rivals take the winner's last two slots, the nearer the last; beyond the slots they
    /// are verified besides.
    #[test]
    fn every_tied_force_is_verified() {
        let forces = [
            screened(4, false, 1.03),
            screened(4, false, 1.0),
            screened(4, false, 1.01),
        ];
        assert_eq!(
            picks_by_rank(&forces, &cfg(4)),
            [(1, 0), (1, 1), (2, 0), (0, 0)]
        );
        assert_eq!(picks_by_rank(&forces, &cfg(2)), [(1, 0), (2, 0), (0, 0)]);
    }
}
