//! A design's chain folded anew, on another cell model or setting (`softfold simulate design.json
//! --model hardware`: a paper-model design built as hardware cells), and scored against its
//! target as designs are: on the design's own layout, placed by the design's parameters, its
//! lengths brought to the design's by the two models' rest pitches.
use serde::Serialize;
use serde_json::Value;

use crate::shape::Target;
use crate::sim::{ChainModel, FoldOutcome, Model, SimConfig};

use super::layout::Layout;
use super::verify::fold_score;
use super::{DesignConfig, DesignError};

/// How far a refolded design lands from its target, beside how it was designed to land.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Refold {
    /// The model it was folded on now, and the one it was designed on.
    pub model: Model,
    pub designed_model: Model,
    pub hausdorff_pitch: f64,
    pub iou: f64,
    pub rmsd_pitch: f64,
    /// Whether it meets both of the design's tolerances.
    pub within_tolerance: bool,
    /// The design's own verified Hausdorff distance (pitches) and IoU.
    pub designed_hausdorff_pitch: f64,
    pub designed_iou: f64,
}

/// Scores `outcome`, a fold of `model` (the chain of `design`, a design.json), against the
/// design's target; `None` when `design` is not a design.json.
pub fn score_refold(
    design: &Value,
    model: &ChainModel,
    outcome: &FoldOutcome,
) -> Result<Option<Refold>, DesignError> {
    if design.get("softfold_design").is_none() {
        return Ok(None);
    }
    let invalid = |what: &str| DesignError::InvalidConfig(format!("design.json: {what}"));
    let field = |path: &[&str]| {
        path.iter()
            .try_fold(design, |v, k| v.get(k))
            .ok_or_else(|| invalid(&format!("no {}", path.join("."))))
    };
    let number = |path: &[&str]| {
        field(path)?
            .as_f64()
            .ok_or_else(|| invalid(&path.join(".")))
    };
    let name = field(&["target", "name"])?
        .as_str()
        .ok_or_else(|| invalid("target.name"))?;
    let target = Target::load(name)?;
    let cfg: DesignConfig = serde_json::from_value(field(&["parameters"])?.clone())
        .map_err(|e| invalid(&format!("parameters: {e}")))?;
    let designed_sim: SimConfig = serde_json::from_value(field(&["sim"])?.clone())
        .map_err(|e| invalid(&format!("sim: {e}")))?;
    let trims: [f64; 2] = serde_json::from_value(field(&["target", "path_trim_pitches"])?.clone())
        .map_err(|e| invalid(&format!("target.path_trim_pitches: {e}")))?;
    let layout = Layout::new(&target, model.num_cells(), trims, model.magnet_force_n)?;
    // Target units per metre of this fold: the design's scale, its rest pitch made this model's.
    let scale = number(&["target", "scale_target_per_m"])? * designed_sim.rest_pitch()
        / model.cfg.rest_pitch();
    let score = fold_score(
        outcome,
        &model.cfg,
        scale,
        (cfg.placement(), &layout, &target),
    )?;
    Ok(Some(Refold {
        model: model.cfg.model,
        designed_model: designed_sim.model,
        hausdorff_pitch: score.hausdorff_pitch,
        iou: score.iou,
        rmsd_pitch: score.rmsd_pitch,
        within_tolerance: cfg.within_tolerance(score.hausdorff_pitch, score.iou),
        designed_hausdorff_pitch: number(&["verification", "hausdorff_pitch"])?,
        designed_iou: number(&["verification", "iou"])?,
    }))
}
