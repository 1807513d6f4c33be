//! The fold table's verdict on a target, without simulating: the layouts and the search of
//! [`design`](super::design), then the best candidate of each of the `screen_candidates` best
//! layouts of every magnet force placed on the target as verified folds are, and the best of
//! them (within both tolerances first, then by misfit) reported with its turning and its
//! layouts' ceilings. It takes about a second where a design takes 10 to 45; on the corpus its
//! verdict agrees with the full design's verification on 76 of 80 targets (docs/corpus.md), and
//! it says when it lies so near a tolerance that the verdict is unsure ([`near_tolerance`]).
use crate::characterize::FoldModel;
use crate::shape::Target;
use crate::sim::Sequence;

use super::ceiling::LayoutCeiling;
use super::estimate::{estimate, ranking_success, Judged, SuccessEstimate};
use super::evolve::Candidate;
use super::folder::FoldRank;
use super::layout::Layout;
use super::searched::{best_per_layout, layout_report, placed_prediction, searched, Searched};
use super::shortfall::success_warning;
use super::turning::CellTurning;
use super::verify::ShapeScore;
use super::warnings::{beyond_range_warning, softer_than_hardware, tolerance_warning};
use super::{DesignConfig, DesignError, DesignWarning, Reporter};

/// How far (IoU) a prediction may lie from the IoU tolerance, either side, for its verdict to
/// count as unsure. Over the corpus and two held-out sets (138 designed targets,
/// docs/experiments/2026-12-held-out-face.md) the verdict disagreed with the verification on 8 of
/// the 54 predictions this near a tolerance and on 2 of the 84 farther away.
pub const UNSURE_IOU_MARGIN: f64 = 0.05;
/// The same for the Hausdorff tolerance, pitches (the verified Hausdorff distance lies 0.02 +-
/// 0.05 pitch from the predicted one).
pub const UNSURE_HAUSDORFF_MARGIN_PITCH: f64 = 0.1;

/// Whether a prediction's `(hausdorff_pitch, iou)` lies within the unsure margins
/// ([`UNSURE_IOU_MARGIN`], [`UNSURE_HAUSDORFF_MARGIN_PITCH`]) of `cfg`'s tolerances, where the fold
/// table's verdict is least sure.
pub fn near_tolerance(cfg: &DesignConfig, (hausdorff_pitch, iou): (f64, f64)) -> bool {
    (iou - cfg.iou_tolerance).abs() <= UNSURE_IOU_MARGIN
        || (hausdorff_pitch - cfg.hausdorff_tolerance_pitch).abs() <= UNSURE_HAUSDORFF_MARGIN_PITCH
}

/// What the fold table expects a target's best design to fold to.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// The predicted design's layout.
    pub layout: Layout,
    /// The predicted design, in the `SEQ.json` schema: `softfold simulate` folds it.
    pub sequence: Sequence,
    /// Target units per simulation metre.
    pub scale: f64,
    /// The fold table's prediction, placed on the target as verified folds are.
    pub score: ShapeScore,
    /// The fold table's estimate of how often the design survives the fabrication spread, its
    /// copies laid onto the prediction itself.
    pub estimate: SuccessEstimate,
    /// Whether it meets both tolerances of the configuration.
    pub within_tolerances: bool,
    /// Whether it lies so near a tolerance that the verdict is unsure ([`near_tolerance`]).
    pub near_tolerance: bool,
    /// Every interior cell's turning: asked by the layout, reachable by its folds, predicted
    /// (`folded_deg`).
    pub turning: Vec<CellTurning>,
    /// The predicted design's layout folded exactly onto it.
    pub layout_ceiling: LayoutCeiling,
    /// The planned layout covering the target most, folded exactly.
    pub best_layout_ceiling: LayoutCeiling,
    pub warnings: Vec<DesignWarning>,
    pub timing: PredictionTiming,
}

/// Seconds spent per stage of a prediction.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PredictionTiming {
    pub plan_s: f64,
    pub search_s: f64,
    /// Placing the best candidates on the target and the report.
    pub placement_s: f64,
}

/// Predicts the best design of `target` by the fold table alone ([module docs](self)).
/// `progress` is told of every search generation, and stops the search once cancelled.
pub fn predict(
    target: &Target,
    cfg: &DesignConfig,
    model: &FoldModel,
    progress: &Reporter,
) -> Result<Prediction, DesignError> {
    let Searched {
        search,
        ranked_per_force,
        mut clock,
        plan_s,
        search_s,
    } = searched(target, cfg, model, progress)?;
    // The best so far, with whether it falls short.
    let mut best: Option<(FoldRank, bool, Candidate, f64, ShapeScore)> = None;
    for (index, ranked) in ranked_per_force.iter().enumerate() {
        // A fallback force only where the others' best falls short, as the design screens it.
        let fallback = index >= cfg.base_forces().len();
        if fallback && best.as_ref().is_some_and(|(_, short, ..)| !short) {
            continue;
        }
        for (candidate, _) in best_per_layout(ranked, cfg.screen_candidates) {
            let (scale, score) = placed_prediction(&search, &candidate)?;
            let judged = Judged {
                candidate: &candidate,
                placed: &score,
                scale,
            };
            let success = ranking_success(&search, judged)?.map(|e| e.fraction);
            // Ranked as simulated folds are; the first of equals.
            let rank = FoldRank::of(cfg, &score, success.unwrap_or(0.0));
            if best.as_ref().is_none_or(|(b, ..)| rank.cmp(b).is_lt()) {
                let short = cfg.falls_short((score.hausdorff_pitch, score.iou), success);
                best = Some((rank, short, candidate, scale, score));
            }
        }
    }
    let (rank, _, candidate, scale, score) =
        best.expect("every force's search ranks at least its seeds");
    let judged = Judged {
        candidate: &candidate,
        placed: &score,
        scale,
    };
    let estimate = estimate(&search, judged, cfg.estimate_samples, true)?;
    let layout = search.layouts[candidate.layout].clone();
    let sequence = candidate.sequence(cfg.softness, layout.magnet_force_n, &cfg.sim);
    let turning_deg = search.predicted_turning(&candidate)?;
    // The interior cells' (none in a chain of fewer than three).
    let interior = turning_deg
        .get(1..turning_deg.len().saturating_sub(1))
        .unwrap_or_default();
    let report = layout_report(&search, &candidate, interior)?;
    let warnings = softer_than_hardware(&sequence.resolve()?)
        .into_iter()
        .chain(tolerance_warning(cfg, &score))
        .chain(beyond_range_warning(&report.turning, layout.magnet_force_n))
        .chain(success_warning(cfg, &estimate, &score, &report.turning))
        .chain(report.ceiling_warning)
        .collect();
    let near_tolerance = near_tolerance(cfg, (score.hausdorff_pitch, score.iou));
    Ok(Prediction {
        layout,
        sequence,
        scale,
        score,
        estimate,
        within_tolerances: !rank.misses_tolerance,
        near_tolerance,
        turning: report.turning,
        layout_ceiling: report.layout_ceiling,
        best_layout_ceiling: report.best_layout_ceiling,
        warnings,
        timing: PredictionTiming {
            plan_s,
            search_s,
            placement_s: clock.lap(),
        },
    })
}
