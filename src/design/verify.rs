//! A candidate as a cell sequence, folded by simulation from the straight chain (through its
//! coarse start's rest state, if it has one) at the setting of its stage (screening,
//! verification, a perturbed copy), aligned to the target and measured.
use std::ops::ControlFlow;

use serde::Serialize;

use crate::shape::{curvature_entropy, kabsch, membrane_iou, turning_angles, RigidMotion, Target};
use crate::sim::measure::cell_centres;
use crate::sim::{
    continue_fold_with_frames, fold_with_frames, with_safe_settings, Backend, ChainModel,
    FoldOutcome, SafeSettings, Sequence, SimConfig, Vec2,
};

use super::ceiling::Uncovered;
use super::layout::Layout;
use super::placement::{fit_to_layout, Placement};
use super::DesignError;

/// Bin width of the reported curvature entropy, degrees (the `softfold entropy` default).
pub const ENTROPY_BIN_DEG: f64 = 5.0;

/// Shape errors of a chain of centres against the target, and its curvature entropy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShapeScore {
    /// Cell centres in the target's own frame (PNG pixels x right y down, SVG user units,
    /// polyline units).
    pub centers_target: Vec<[f64; 2]>,
    /// Cell radius in the same frame.
    pub cell_radius_target: f64,
    pub rmsd_pitch: f64,
    pub hausdorff_pitch: f64,
    /// Where the Hausdorff distance is attained, in the same frame as `centers_target`: the point
    /// of the target's centreline farthest from every cell centre, or the cell centre farthest
    /// from the centreline.
    pub hausdorff_farthest_target: [f64; 2],
    /// IoU of the cells' discs (their outer radius at rest) with the target region: what the
    /// fold table's predictions and the layouts' ceilings can be scored by too.
    pub iou: f64,
    /// IoU of a simulated fold's membranes, where it was scored, with the target region: the
    /// check that the discs measure what the cells cover (absent for a prediction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub membrane_iou: Option<f64>,
    /// Where the target lies farthest outside every cell; absent when the cells cover it all.
    pub deepest_uncovered: Option<Uncovered>,
    pub entropy_bits: f64,
    /// Scale applied to the input centres (and the cell radius) by the alignment.
    #[serde(skip)]
    pub scale_factor: f64,
}

/// [`shape_score`] of a fold of a chain simulated with `cfg`, its centres brought to the
/// target's units by `scale` (target units per simulation m).
pub fn fold_score(
    outcome: &FoldOutcome,
    cfg: &SimConfig,
    scale: f64,
    (placement, layout, target): (Placement, &Layout, &Target),
) -> Result<ShapeScore, DesignError> {
    let world: Vec<[f64; 2]> = outcome
        .centers
        .iter()
        .map(|c| [c[0] * scale, c[1] * scale])
        .collect();
    shape_score(
        &world,
        cfg.cell_outer_radius() * scale,
        placement,
        layout,
        target,
    )
}

/// Scores centres (in target units, y up) against the layout and target, after moving and
/// scaling them onto the layout's points and placing them as `placement` says.
pub fn shape_score(
    world: &[[f64; 2]],
    cell_radius_world: f64,
    placement: Placement,
    layout: &Layout,
    target: &Target,
) -> Result<ShapeScore, DesignError> {
    let centreline = target.centreline_polylines();
    let fit = fit_to_layout(
        world,
        cell_radius_world,
        placement,
        layout,
        (&centreline, target),
        true,
    )?;
    let entropy = curvature_entropy(
        &turning_angles(&fit.aligned, false),
        ENTROPY_BIN_DEG.to_radians(),
    );
    Ok(ShapeScore {
        centers_target: fit.aligned.iter().map(|p| target.to_source(*p)).collect(),
        cell_radius_target: fit.cell_radius,
        rmsd_pitch: fit.rmsd_pitch,
        hausdorff_pitch: fit.hausdorff_pitch,
        hausdorff_farthest_target: target.to_source(fit.hausdorff_farthest),
        iou: fit.iou,
        membrane_iou: None,
        deepest_uncovered: fit.deepest_uncovered,
        entropy_bits: entropy.bits,
        scale_factor: fit.scale_factor,
    })
}

/// A cell sequence folded by simulation (a screening, verification or perturbed copy's fold) and
/// scored against the target.
#[derive(Clone, Debug)]
pub struct SimulatedFold {
    pub sequence: Sequence,
    pub outcome: FoldOutcome,
    pub score: ShapeScore,
    /// Target units per simulation metre, after the alignment's scaling.
    pub scale: f64,
    /// Body positions along the fold, for the animation (simulation m).
    pub frames: Vec<Vec<Vec2>>,
    /// Present when the sequence's settings went unstable and the fold was repeated with more
    /// substeps; `sequence.sim.substeps` then holds the substeps used.
    pub safe_settings: Option<SafeSettings>,
}

/// The screening fold of a chain, which its verification may continue from instead of folding
/// the chain at the coarse start's setting again ([`crate::sim::SimConfig::coarse_start`]).
#[derive(Clone, Copy)]
pub struct CoarseRest<'a> {
    /// The screening's backend.
    pub backend: Backend,
    pub screened: &'a SimulatedFold,
}

impl CoarseRest<'_> {
    /// Whether the screening fold is the coarse start `model` would fold for `sequence`: the
    /// same chain and parameters at the coarse start's setting, folded stably at it.
    fn is_coarse_start_of(&self, sequence: &Sequence, model: &ChainModel) -> bool {
        let Some(coarse) = model.cfg.coarse_start else {
            return false;
        };
        let as_coarse_start = Sequence {
            sim: coarse.apply(&model.cfg),
            ..sequence.clone()
        };
        coarse.backend == self.backend
            && self.screened.safe_settings.is_none()
            && self.screened.sequence == as_coarse_start
    }
}

/// Frames kept of a verification fold.
const FRAMES: usize = 40;

/// Folds `sequence` in full and scores it at `scale` target units per simulation metre, placed as
/// `placement` says (times a factor within its scale range). A fold that goes unstable is
/// repeated with more substeps, which the returned sequence then carries, so that simulating it
/// reproduces this fold.
/// A fold with a coarse start continues `coarse_rest` when that is its coarse start: the same
/// fold, without folding the coarse start again. `on_step` sees every step simulated, and stops
/// the fold with [`SimError::Cancelled`](crate::sim::SimError::Cancelled) when it breaks.
pub fn verify(
    mut sequence: Sequence,
    (scale, placement): (f64, Placement),
    layout: &Layout,
    target: &Target,
    backend: Backend,
    coarse_rest: Option<CoarseRest>,
    on_step: &mut dyn FnMut(usize) -> ControlFlow<()>,
) -> Result<SimulatedFold, DesignError> {
    let run = with_safe_settings(sequence.model()?, |model| {
        let every = Some(((model.cfg.max_steps.max(model.cfg.fold_steps)) / FRAMES).max(1));
        match coarse_rest.filter(|c| c.is_coarse_start_of(&sequence, model)) {
            Some(c) => {
                let coarse = (&c.screened.outcome, c.screened.frames.as_slice());
                continue_fold_with_frames(model, backend, coarse, every, on_step)
            }
            None => fold_with_frames(model, backend, every, on_step),
        }
    })?;
    let (model, (outcome, frames)) = (run.model, run.result);
    sequence.sim = model.cfg.clone();
    let score = fold_score(&outcome, &model.cfg, scale, (placement, layout, target))?;
    let mut verified = SimulatedFold {
        sequence,
        outcome,
        scale: scale * score.scale_factor,
        score,
        frames,
        safe_settings: run.safe_settings,
    };
    let membranes = verified.placed_membranes(&model, target)?;
    verified.score.membrane_iou = Some(membrane_iou(
        &membranes,
        verified.score.cell_radius_target,
        target,
    ));
    Ok(verified)
}

impl SimulatedFold {
    /// The rigid motion that takes the fold's simulated positions, scaled by `scale`, to where
    /// it was scored on `target` (y up): where its pictures draw it.
    pub fn placement_motion(&self, target: &Target) -> Result<RigidMotion, DesignError> {
        let scaled: Vec<[f64; 2]> = self
            .outcome
            .centers
            .iter()
            .map(|c| [c[0] * self.scale, c[1] * self.scale])
            .collect();
        let scored: Vec<[f64; 2]> = self
            .score
            .centers_target
            .iter()
            .map(|&p| target.from_source(p))
            .collect();
        Ok(kabsch(&scaled, &scored)?)
    }

    /// Every cell's membrane where the fold was scored (target units, y up): the outer edge of
    /// its ring of bodies, each body pushed out from the cell's centre by its radius.
    fn placed_membranes(
        &self,
        model: &ChainModel,
        target: &Target,
    ) -> Result<Vec<Vec<[f64; 2]>>, DesignError> {
        let motion = self.placement_motion(target)?;
        let positions = &self.outcome.final_positions;
        let centres = cell_centres(model, positions);
        Ok(centres
            .iter()
            .enumerate()
            .map(|(i, c)| {
                model
                    .cell_bodies(positions, i)
                    .iter()
                    .map(|p| {
                        let outward = (p - c).normalize() * model.body_radius;
                        let edge = (p + outward) * self.scale;
                        motion.apply([edge.x, edge.y])
                    })
                    .collect()
            })
            .collect())
    }
}
