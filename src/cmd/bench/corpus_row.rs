//! A row of `softfold bench corpus`: what became of one target (designed, predicted, assembled
//! of several chains, or refused), its chain path, and its line of the markdown table.
use serde::Serialize;

use softfold::design::ceiling::LayoutCeiling;
use softfold::design::predict::Prediction;
use softfold::design::{DesignConfig, DesignRun, DesignWarning};
use softfold::shape::ChainPath;

use super::corpus_chains::Assembled;

/// The chain path a design folds along: whether it closes on itself, and where it doubles back.
#[derive(Serialize)]
pub(super) struct PathSummary {
    closed: bool,
    /// Strokes the path walks a second time (a glyph's branches and the strokes between them).
    retraced_strokes: usize,
    /// Points where it turns back at a stroke's free end.
    hairpins: usize,
}

impl PathSummary {
    pub(super) fn new(path: &ChainPath) -> Self {
        Self {
            closed: path.closed,
            retraced_strokes: path.retraced().len(),
            hairpins: path.reversals.len(),
        }
    }

    /// "open", "closed", or "doubles back Nx" (N strokes walked twice), for the table.
    pub(super) fn describe(&self) -> String {
        match (self.closed, self.retraced_strokes) {
            (true, _) => "closed".into(),
            (false, 0) => "open".into(),
            (false, n) => format!("doubles back {n}x"),
        }
    }
}

/// The verified design of a target.
#[derive(Serialize)]
pub(super) struct Designed {
    cells: usize,
    /// Force between two connectors in contact, N.
    magnet_force_n: f64,
    rmsd_pitch: f64,
    hausdorff_pitch: f64,
    /// IoU of the cells' discs, which the tolerance judges.
    iou: f64,
    /// IoU of the simulated membranes where the fold was scored (the check on the discs).
    membrane_iou: Option<f64>,
    /// The fold table's prediction of the design, placed as the search placed it: what the
    /// search expected the chain to fold to, before any simulation.
    predicted_hausdorff_pitch: f64,
    predicted_iou: f64,
    /// Curvature entropy of the verified fold, bits.
    entropy_bits: f64,
    settled: bool,
    /// Within both tolerances of the parameters (Hausdorff and IoU).
    success: bool,
    /// The fold table's estimate of how often fabricated copies fold within both tolerances.
    success_under_spread: f64,
    /// The chosen layout folded exactly ([`LayoutCeiling`]).
    layout_ceiling: LayoutCeiling,
    /// The planned layout covering the target most, folded exactly.
    best_layout_ceiling: LayoutCeiling,
    /// Whether some planned layout, folded exactly, would meet both tolerances: when not, the
    /// target cannot be designed within them by any fold of the layouts tried.
    layout_can_succeed: bool,
    /// The design's warnings, as design.json writes them.
    warnings: Vec<DesignWarning>,
}

/// The fold table's prediction of a target's best design (`--predict-only`), placed as verified
/// folds are; nothing simulated.
#[derive(Serialize)]
pub(super) struct Predicted {
    cells: usize,
    /// Force between two connectors in contact, N.
    magnet_force_n: f64,
    rmsd_pitch: f64,
    hausdorff_pitch: f64,
    /// IoU of the cells' discs.
    iou: f64,
    /// Curvature entropy of the predicted chain, bits.
    entropy_bits: f64,
    /// Predicted within both tolerances of the parameters.
    success: bool,
    /// The same estimate, of copies of the prediction.
    success_under_spread: f64,
    /// The prediction lies so near a tolerance that its verdict is unsure
    /// ([`softfold::design::predict::near_tolerance`]).
    near_tolerance: bool,
    layout_ceiling: LayoutCeiling,
    best_layout_ceiling: LayoutCeiling,
    layout_can_succeed: bool,
    /// The prediction's warnings, as prediction.json writes them.
    warnings: Vec<DesignWarning>,
}

/// What became of a target.
#[derive(Serialize)]
#[serde(tag = "outcome", rename_all = "lowercase")]
pub(super) enum Outcome {
    Designed(Box<Designed>),
    Predicted(Box<Predicted>),
    /// Designed (or predicted) as several chains, or as one with `--chains` above 1.
    Assembled(Box<Assembled>),
    /// The target did not load or the design refused it: the error, as `softfold design`
    /// prints it.
    Refused {
        reason: String,
    },
}

#[derive(Serialize)]
pub(super) struct CorpusRow {
    pub(super) target: String,
    /// Absent when the target did not load or has no chain path, or is several shapes.
    pub(super) path: Option<PathSummary>,
    /// Chains used; absent when the target was refused.
    pub(super) chains: Option<usize>,
    #[serde(flatten)]
    pub(super) outcome: Outcome,
}

impl CorpusRow {
    /// Whether the target was designed (or predicted), and if so whether within both
    /// tolerances and whether some planned layout, folded exactly, was.
    pub(super) fn verdict(&self) -> Option<(bool, bool)> {
        match &self.outcome {
            Outcome::Designed(d) => Some((d.success, d.layout_can_succeed)),
            Outcome::Predicted(p) => Some((p.success, p.layout_can_succeed)),
            // Several chains have no layout ceiling: a miss counts as the folds'.
            Outcome::Assembled(a) => Some((a.success, true)),
            Outcome::Refused { .. } => None,
        }
    }

    pub(super) fn success(&self) -> bool {
        self.verdict().is_some_and(|(success, _)| success)
    }

    /// Within both tolerances, and expected to stay so under the spread at least `target` of the
    /// time.
    pub(super) fn robust_success(&self, target: f64) -> bool {
        self.success()
            && match &self.outcome {
                Outcome::Designed(d) => d.success_under_spread >= target,
                Outcome::Predicted(p) => p.success_under_spread >= target,
                Outcome::Assembled(a) => a.success_under_spread >= target,
                Outcome::Refused { .. } => false,
            }
    }

    /// A designed target that missed although one of its layouts could have met both tolerances.
    pub(super) fn fold_missed(&self) -> bool {
        self.verdict()
            .is_some_and(|(success, layout_can)| !success && layout_can)
    }

    /// A prediction so near a tolerance that its verdict is unsure.
    pub(super) fn predicted_near_tolerance(&self) -> bool {
        match &self.outcome {
            Outcome::Predicted(p) => p.near_tolerance,
            Outcome::Assembled(a) => a.near_tolerance == Some(true),
            _ => false,
        }
    }
}

pub(super) fn designed(run: &DesignRun, cfg: &DesignConfig) -> Designed {
    let s = &run.verified.score;
    Designed {
        cells: run.verified.sequence.cells.len(),
        magnet_force_n: run.verified.sequence.magnet_force_n,
        rmsd_pitch: s.rmsd_pitch,
        hausdorff_pitch: s.hausdorff_pitch,
        iou: s.iou,
        membrane_iou: s.membrane_iou,
        predicted_hausdorff_pitch: run.predicted.hausdorff_pitch,
        predicted_iou: run.predicted.iou,
        entropy_bits: s.entropy_bits,
        settled: run.verified.outcome.settled,
        success: cfg.within_tolerance(s.hausdorff_pitch, s.iou),
        success_under_spread: run.estimate.fraction,
        layout_ceiling: run.layout_ceiling.clone(),
        best_layout_ceiling: run.best_layout_ceiling.clone(),
        layout_can_succeed: layout_can_succeed(&run.warnings),
        warnings: run.warnings.clone(),
    }
}

pub(super) fn predicted(prediction: &Prediction) -> Predicted {
    let s = &prediction.score;
    Predicted {
        cells: prediction.sequence.cells.len(),
        magnet_force_n: prediction.sequence.magnet_force_n,
        rmsd_pitch: s.rmsd_pitch,
        hausdorff_pitch: s.hausdorff_pitch,
        iou: s.iou,
        entropy_bits: s.entropy_bits,
        success: prediction.within_tolerances,
        success_under_spread: prediction.estimate.fraction,
        near_tolerance: prediction.near_tolerance,
        layout_ceiling: prediction.layout_ceiling.clone(),
        best_layout_ceiling: prediction.best_layout_ceiling.clone(),
        layout_can_succeed: layout_can_succeed(&prediction.warnings),
        warnings: prediction.warnings.clone(),
    }
}

/// Whether some planned layout, folded exactly, meets both tolerances: the design warns when
/// none does.
fn layout_can_succeed(warnings: &[DesignWarning]) -> bool {
    !warnings
        .iter()
        .any(|w| matches!(w, DesignWarning::LayoutCeiling { .. }))
}

/// "yes", "no (fold)" or "no (layout)", for the table.
fn verdict_word(success: bool, layout_can_succeed: bool) -> &'static str {
    match (success, layout_can_succeed) {
        (true, _) => "yes",
        (false, true) => "no (fold)",
        (false, false) => "no (layout)",
    }
}

/// A row of the markdown table (of predictions when `predict_only`); `wall_s` is the seconds the
/// target took.
pub(super) fn table_row(row: &CorpusRow, wall_s: f64, predict_only: bool) -> String {
    let path = row.path.as_ref().map_or("-".into(), PathSummary::describe);
    match &row.outcome {
        Outcome::Assembled(a) => format!("| {} | {path} | {}", row.target, a.table_cells(wall_s)),
        Outcome::Designed(d) => format!(
            "| {} | {path} | 1 | {} | {:.3} | {:.3} | {:.2} | {:.3} | {:.3} | {wall_s:.1} | {} | {:.2} |",
            row.target,
            d.cells,
            d.hausdorff_pitch,
            d.iou,
            d.entropy_bits,
            d.predicted_iou,
            d.best_layout_ceiling.iou,
            verdict_word(d.success, d.layout_can_succeed),
            d.success_under_spread
        ),
        Outcome::Predicted(p) => format!(
            "| {} | {path} | 1 | {} | {:.3} | {:.3} | {:.2} | {:.3} | {wall_s:.1} | {} | {:.2} |",
            row.target,
            p.cells,
            p.hausdorff_pitch,
            p.iou,
            p.entropy_bits,
            p.best_layout_ceiling.iou,
            verdict_word(p.success, p.layout_can_succeed),
            p.success_under_spread
        ),
        Outcome::Refused { reason } => format!(
            "| {} | {path} | {} {wall_s:.1} | refused: {} | - |",
            row.target,
            // A prediction's table has no column for the verified IoU.
            if predict_only {
                "- | - | - | - | - | - |"
            } else {
                "- | - | - | - | - | - | - |"
            },
            reason.replace('|', "\\|")
        ),
    }
}
