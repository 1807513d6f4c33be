//! What a design's report warns of: each warning built from the run's results, worded for the
//! report (`softfold design` adds the flag that avoids one, see `cmd::design::with_remedy`).
use std::fmt;

use crate::sim::{Cell, SoftnessPreset};

use super::layout::{most_covering, LayoutCeiling};
use super::screening::{screening_disagreement, ScreeningCheck};
use super::turning::{self, CellTurning};
use super::verify::{ShapeScore, Verified};
use super::{DesignConfig, DesignError};

/// Something a design's report warns of.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignWarning {
    /// Cells (by index) softer than the hardware's softest preset: fabrication builds them as
    /// max_soft, which folds less than designed.
    SofterThanHardware { cells: Vec<usize> },
    /// Cells asked to turn more than [`turning::BEYOND_RANGE_WARNING_DEG`] beyond what their
    /// folds reach at the design's magnet force (N): the target cannot be folded there.
    BeyondFoldRange {
        cells: Vec<CellTurning>,
        magnet_force_n: f64,
    },
    /// No layout of the cell counts tried meets the tolerances even folded exactly onto it:
    /// `best` is the one covering the target most.
    LayoutCeiling {
        best: LayoutCeiling,
        cells: (usize, usize),
        hausdorff_tolerance_pitch: f64,
        iou_tolerance: f64,
    },
    /// Any other warning, as its text.
    Note(String),
}

impl fmt::Display for DesignWarning {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            DesignWarning::SofterThanHardware { cells } => {
                let cells: Vec<String> = cells.iter().map(usize::to_string).collect();
                write!(
                    f,
                    "softer than the hardware's softest preset (max_soft, {} m/N) at cell(s) {}: \
                     built as max_soft they fold less than simulated",
                    SoftnessPreset::MaxSoft.paper_softness_m_per_n(),
                    cells.join(", ")
                )
            }
            DesignWarning::BeyondFoldRange {
                cells,
                magnet_force_n,
            } => {
                let cells: Vec<String> = cells
                    .iter()
                    .map(|t| {
                        let [lo, hi] = t.reachable_deg;
                        format!(
                            "cell {} needs {:.0} deg, its folds reach {lo:.0} to {hi:.0}",
                            t.cell, t.required_deg
                        )
                    })
                    .collect();
                write!(
                    f,
                    "turning beyond what the cells can fold at {magnet_force_n} N ({}): \
                     the target cannot be folded there with this layout",
                    cells.join("; ")
                )
            }
            DesignWarning::LayoutCeiling {
                best,
                cells: (fewest, most),
                hausdorff_tolerance_pitch,
                iou_tolerance,
            } => {
                write!(
                    f,
                    "no layout of {fewest} to {most} cells meets the tolerances even if folded exactly: \
                     the best ({} cells) reaches IoU {:.3} (tolerance {iou_tolerance:.2}) and \
                     Hausdorff {:.3} pitches (tolerance {hausdorff_tolerance_pitch:.2})",
                    best.cells, best.iou, best.hausdorff_pitch
                )?;
                if let Some(u) = best.deepest_uncovered {
                    let [x, y] = u.at_source;
                    write!(
                        f,
                        "; its cells, one size along the whole chain, miss the target most at \
                         ({x:.1}, {y:.1}) in the target's units, {:.2} pitches outside every cell",
                        u.depth_pitch
                    )?;
                }
                Ok(())
            }
            DesignWarning::Note(text) => f.write_str(text),
        }
    }
}

/// What the report must warn of: the candidates that failed to fold (`failures`), cells softer
/// than the hardware, a verification fold that needed safer settings or did not settle, a fit
/// outside the tolerances, screened candidates that verified far worse (`checks`), and cells
/// asked to turn beyond their folds' range (`turning`).
pub(super) fn design_warnings(
    cfg: &DesignConfig,
    verified: &Verified,
    failures: Vec<String>,
    checks: &[ScreeningCheck],
    turning: &[CellTurning],
) -> Result<Vec<DesignWarning>, DesignError> {
    let mut warnings: Vec<DesignWarning> = failures.into_iter().map(DesignWarning::Note).collect();
    warnings.extend(softer_than_hardware(&verified.sequence.model()?.cells));
    if let Some(safe) = &verified.safe_settings {
        warnings.push(DesignWarning::Note(format!(
            "the verification fold was {}; verified with {} substeps instead (sim.substeps)",
            safe.reason, safe.substeps
        )));
    }
    if !verified.outcome.settled {
        warnings.push(DesignWarning::Note(format!(
            "the verification fold had not settled after {} steps",
            verified.outcome.steps
        )));
    }
    warnings.extend(tolerance_warning(cfg, &verified.score));
    warnings.extend(screening_disagreement(checks));
    warnings.extend(beyond_range_warning(
        turning,
        verified.sequence.magnet_force_n,
    ));
    Ok(warnings)
}

/// The warning naming the cells asked to turn beyond what their folds reach at
/// `magnet_force_n` (N), if any.
pub(super) fn beyond_range_warning(
    turning: &[CellTurning],
    magnet_force_n: f64,
) -> Option<DesignWarning> {
    let beyond = turning::beyond_range(turning);
    (!beyond.is_empty()).then_some(DesignWarning::BeyondFoldRange {
        cells: beyond,
        magnet_force_n,
    })
}

/// The warning that `score` misses a tolerance: the Hausdorff distance, where it is largest, or
/// the IoU, where the target lies farthest outside every cell; `None` within both.
pub(super) fn tolerance_warning(cfg: &DesignConfig, score: &ShapeScore) -> Option<DesignWarning> {
    if cfg.within_tolerance(score.hausdorff_pitch, score.iou) {
        return None;
    }
    let text = if score.hausdorff_pitch > cfg.hausdorff_tolerance_pitch {
        let [x, y] = score.hausdorff_farthest_target;
        format!(
            "the design fits the target only poorly: Hausdorff {:.3} pitches (tolerance {:.2}), farthest at ({x:.1}, {y:.1}) in the target's units; IoU {:.3}",
            score.hausdorff_pitch, cfg.hausdorff_tolerance_pitch, score.iou
        )
    } else {
        let least = score.deepest_uncovered.map_or(String::new(), |u| {
            let [x, y] = u.at_source;
            format!(
                ", least at ({x:.1}, {y:.1}) in the target's units, {:.2} pitches outside every cell",
                u.depth_pitch
            )
        });
        format!(
            "the design covers the target region only partly: IoU {:.3} (tolerance {:.2}){least}",
            score.iou, cfg.iou_tolerance
        )
    };
    Some(DesignWarning::Note(text))
}

/// The ceiling covering the target most (the first of equals).
pub(super) fn best_ceiling(ceilings: &[LayoutCeiling]) -> LayoutCeiling {
    most_covering(ceilings, |c| c.iou)
        .expect("a design has layouts")
        .clone()
}

/// The warning that no layout could meet the tolerances, however well it folded.
pub(super) fn ceiling_warning(
    cfg: &DesignConfig,
    ceilings: &[LayoutCeiling],
    best: &LayoutCeiling,
) -> Option<DesignWarning> {
    if ceilings
        .iter()
        .any(|c| cfg.within_tolerance(c.hausdorff_pitch, c.iou))
    {
        return None;
    }
    let counts = ceilings.iter().map(|c| c.cells);
    Some(DesignWarning::LayoutCeiling {
        best: best.clone(),
        cells: (counts.clone().min()?, counts.max()?),
        hausdorff_tolerance_pitch: cfg.hausdorff_tolerance_pitch,
        iou_tolerance: cfg.iou_tolerance,
    })
}

/// The cells softer than the hardware's softest preset, if any.
pub(super) fn softer_than_hardware(cells: &[Cell]) -> Option<DesignWarning> {
    let softest = SoftnessPreset::MaxSoft.paper_softness_m_per_n();
    let soft: Vec<usize> = cells
        .iter()
        .enumerate()
        .filter(|(_, c)| c.softness_m_per_n > softest * (1.0 + 1e-9))
        .map(|(i, _)| i)
        .collect();
    (!soft.is_empty()).then_some(DesignWarning::SofterThanHardware { cells: soft })
}
