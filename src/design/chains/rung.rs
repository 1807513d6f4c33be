//! A count of chains tried for a shape, as the ladder ranks it: their union against the shape,
//! and the fold table's estimate of how often its fabricated copies meet both tolerances.
use crate::characterize::FoldModel;
use crate::shape::Target;

use super::super::{DesignConfig, DesignError};
use super::estimate::assembly_estimate;
use super::score::{at_best_common_scale, AssemblyScore, Placed};
use super::{Chain, OVERLAP_WARNING_PITCH};

/// The union of a shape's chains against it, and for several chains their best common scale and
/// every chain placed at it (the placement its success is estimated at).
pub(super) struct RungUnion {
    pub score: AssemblyScore,
    placed: Option<(f64, Vec<Placed>)>,
}

/// The union of a shape's chains against it: a single chain's own score, or several placed at
/// their best common scale.
pub(super) fn rung_union(
    cfg: &DesignConfig,
    chains: &[Chain],
    target: &Target,
) -> Result<RungUnion, DesignError> {
    if let [chain] = chains {
        let s = chain.fold.score();
        let score = AssemblyScore {
            cells: s.centers_target.len(),
            pitch_target: chain.fold.layout().pitch,
            hausdorff_pitch: s.hausdorff_pitch,
            hausdorff_farthest_target: s.hausdorff_farthest_target,
            iou: s.iou,
            deepest_uncovered: s.deepest_uncovered,
            overlap: None,
            within_tolerances: cfg.within_tolerance(s.hausdorff_pitch, s.iou),
        };
        return Ok(RungUnion {
            score,
            placed: None,
        });
    }
    let refs: Vec<(&Chain, [f64; 2])> = chains.iter().map(|c| (c, [0.0, 0.0])).collect();
    let (scale, placed, score) = at_best_common_scale(&refs, target, cfg)?;
    Ok(RungUnion {
        score,
        placed: Some((scale, placed)),
    })
}

/// The fold table's estimate of the fraction of fabricated copies of a shape's `chains` (whose
/// union is `union`) that meet both tolerances against it: a single chain's own design's
/// estimate, or the chains where `union` places them estimated as an assembly is. None where the
/// union misses a tolerance: no copy's success can make it meet them.
pub(super) fn rung_success(
    (cfg, model): (&DesignConfig, &FoldModel),
    chains: &[Chain],
    target: &Target,
    union: &RungUnion,
) -> Result<Option<f64>, DesignError> {
    if !union.score.within_tolerances {
        return Ok(None);
    }
    if let [chain] = chains {
        if let Some(estimate) = chain.fold.estimate() {
            return Ok(Some(estimate.fraction));
        }
    }
    // A single chain laid without folding is placed as several are.
    let placed_here;
    let (scale, placed, pitch) = match &union.placed {
        Some((scale, placed)) => (*scale, placed, union.score.pitch_target),
        None => {
            let refs: Vec<(&Chain, [f64; 2])> = chains.iter().map(|c| (c, [0.0, 0.0])).collect();
            let (scale, placed, score) = at_best_common_scale(&refs, target, cfg)?;
            placed_here = placed;
            (scale, &placed_here, score.pitch_target)
        }
    };
    let laid: Vec<(&Chain, &Placed)> = chains.iter().zip(placed).collect();
    let estimate = assembly_estimate(&laid, (scale, pitch), (target, cfg), model)?;
    Ok(Some(estimate.within_fraction))
}

/// Whether a count's union, of which the fold table expects the fraction `success` of copies
/// within both tolerances, meets both at the target success ([`ranked_success`]).
pub(super) fn meets(cfg: &DesignConfig, score: &AssemblyScore, success: Option<f64>) -> bool {
    !cfg.falls_short(
        (score.hausdorff_pitch, score.iou),
        ranked_success(score, success),
    )
}

/// The expected success a count is ranked by: its own, but none at all where its chains overlap
/// deeper than [`OVERLAP_WARNING_PITCH`], since laid side by side they would push each other
/// and no copy would lie where its success was estimated.
pub(super) fn ranked_success(score: &AssemblyScore, success: Option<f64>) -> Option<f64> {
    let overlapping = score
        .overlap
        .is_some_and(|o| o.depth_pitch > OVERLAP_WARNING_PITCH);
    success.map(|s| if overlapping { 0.0 } else { s })
}
