//! What a design's report warns of: each warning an object of what was found, its numbers and
//! where, built from the run's results. design.json and prediction.json write the objects (their
//! `kind` names the warning, docs/formats.md); [`Display`](fmt::Display) words them, and each
//! front end adds its own remedy (`softfold design` a flag, the page a control).
use std::fmt;

use serde::Serialize;

use crate::numeric::fixed;
use crate::sim::{Cell, SoftnessPreset};

use super::ceiling::{most_covering, LayoutCeiling, Uncovered};
use super::screening::{ScreeningCheck, SCREENING_DISAGREEMENT_PITCH};
use super::shortfall::SuccessShortfall;
use super::turning::{self, CellTurning};
use super::verify::{ShapeScore, SimulatedFold};
use super::{DesignConfig, DesignError};

/// Something a design's report warns of, written as an object whose `kind` is the variant's name
/// in snake case.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DesignWarning {
    /// A candidate of the screening or the verification failed to fold (`error`, the
    /// simulator's diagnosis); the design is the best of those that folded.
    CandidateFailed { error: String },
    /// Cells (by index) softer than the hardware's softest preset (`softest_m_per_n`, m/N):
    /// fabrication builds them as max_soft, which folds less than designed.
    SofterThanHardware {
        cells: Vec<usize>,
        softest_m_per_n: f64,
    },
    /// The verification fold went unstable on the design's settings (`reason`) and was repeated
    /// with `substeps` substeps, now the design's `sim.substeps`.
    VerificationUnstable { reason: String, substeps: usize },
    /// The verification fold had not settled after `steps` steps.
    NotSettled { steps: usize },
    /// The verified (or predicted) fold is farther from the target than the Hausdorff tolerance,
    /// pitches; `farthest_at` is where, in the target's units.
    HausdorffBeyondTolerance {
        hausdorff_pitch: f64,
        hausdorff_tolerance_pitch: f64,
        farthest_at: [f64; 2],
        iou: f64,
    },
    /// The fold's cells cover the target region less than the IoU tolerance; `deepest_uncovered`
    /// is where the target lies farthest outside every cell.
    IouBelowTolerance {
        iou: f64,
        iou_tolerance: f64,
        deepest_uncovered: Option<Uncovered>,
    },
    /// Screened candidates (`misjudged`) verified more than [`SCREENING_DISAGREEMENT_PITCH`]
    /// worse than they screened; the design is the best of the `verified` candidates.
    ScreeningDisagreement {
        misjudged: Vec<MisjudgedCandidate>,
        verified: usize,
    },
    /// Cells asked to turn more than [`turning::BEYOND_RANGE_WARNING_DEG`] beyond what their
    /// folds reach at the design's magnet force (N): the target cannot be folded there.
    BeyondFoldRange {
        cells: Vec<TurningBeyondRange>,
        magnet_force_n: f64,
    },
    /// The cells of two chains of an assembly (numbered from 1) overlap by `depth_pitch` pitches
    /// where the assembly lays them, more than two neighbours' flattened contact: folded apart
    /// each fits, side by side they would push each other.
    ChainsOverlap {
        chains: [usize; 2],
        depth_pitch: f64,
    },
    /// No layout of `cell_counts` (fewest, most) cells meets the tolerances even folded exactly
    /// onto it: `best` is the one covering the target most.
    LayoutCeiling {
        best: LayoutCeiling,
        cell_counts: [usize; 2],
        hausdorff_tolerance_pitch: f64,
        iou_tolerance: f64,
    },
    /// The fold table expects fewer fabricated copies than the target success to fold within
    /// both tolerances under the fabrication spread, and says where they miss.
    BelowTargetSuccess(SuccessShortfall),
    /// The fold table expects fewer fabricated copies of an assembly than `target_success` to
    /// fold within both tolerances as a union (`estimated`; `below_iou` and `above_hausdorff`
    /// are fractions of the copies); each chain's own design names its limiting cells.
    AssemblyBelowTargetSuccess {
        estimated: f64,
        target_success: f64,
        below_iou: f64,
        above_hausdorff: f64,
    },
}

/// A screened candidate that verified far worse than it screened.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MisjudgedCandidate {
    /// Its place among the screened candidates verified, from 1 (the best screened).
    pub candidate: usize,
    pub screened_hausdorff_pitch: f64,
    pub verified_hausdorff_pitch: f64,
}

/// A cell asked to turn beyond what its two joints' folds reach, deg.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TurningBeyondRange {
    pub cell: usize,
    pub required_deg: f64,
    pub reachable_deg: [f64; 2],
}

impl fmt::Display for DesignWarning {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            DesignWarning::CandidateFailed { error } => {
                write!(f, "a candidate failed to fold: {error}")
            }
            DesignWarning::SofterThanHardware {
                cells,
                softest_m_per_n,
            } => {
                let cells: Vec<String> = cells.iter().map(usize::to_string).collect();
                write!(
                    f,
                    "softer than the hardware's softest preset (max_soft, {softest_m_per_n} m/N) \
                     at cell(s) {}: built as max_soft they fold less than simulated",
                    cells.join(", ")
                )
            }
            DesignWarning::VerificationUnstable { reason, substeps } => write!(
                f,
                "the verification fold was {reason}; verified with {substeps} substeps instead \
                 (sim.substeps)"
            ),
            DesignWarning::ChainsOverlap {
                chains: [a, b],
                depth_pitch,
            } => write!(
                f,
                "cells of chains {a} and {b} overlap by {depth_pitch:.2} pitches where the \
                 assembly lays them: folded apart each fits, side by side they would push each \
                 other"
            ),
            DesignWarning::NotSettled { steps } => {
                write!(
                    f,
                    "the verification fold had not settled after {steps} steps"
                )
            }
            DesignWarning::HausdorffBeyondTolerance {
                hausdorff_pitch,
                hausdorff_tolerance_pitch,
                farthest_at: [x, y],
                iou,
            } => write!(
                f,
                "the design fits the target only poorly: Hausdorff {hausdorff_pitch:.3} pitches \
                 (tolerance {hausdorff_tolerance_pitch:.2}), farthest at {} in the target's \
                 units; IoU {iou:.3}",
                place(*x, *y)
            ),
            DesignWarning::IouBelowTolerance {
                iou,
                iou_tolerance,
                deepest_uncovered,
            } => {
                write!(
                    f,
                    "the design covers the target region only partly: IoU {iou:.3} (tolerance \
                     {iou_tolerance:.2})"
                )?;
                if let Some(u) = deepest_uncovered {
                    let [x, y] = u.at_source;
                    write!(
                        f,
                        ", least at {} in the target's units, {:.2} pitches outside every \
                         cell",
                        place(x, y),
                        u.depth_pitch
                    )?;
                }
                Ok(())
            }
            DesignWarning::ScreeningDisagreement {
                misjudged,
                verified,
            } => {
                let misjudged: Vec<String> = misjudged
                    .iter()
                    .map(|m| {
                        format!(
                            "screened candidate {} fits within {:.2} pitches screened, {:.2} \
                             verified",
                            m.candidate, m.screened_hausdorff_pitch, m.verified_hausdorff_pitch
                        )
                    })
                    .collect();
                write!(
                    f,
                    "screening and verification disagree ({}): the design is the best of the \
                     {verified} candidates verified",
                    misjudged.join("; ")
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
                cell_counts: [fewest, most],
                hausdorff_tolerance_pitch,
                iou_tolerance,
            } => {
                write!(
                    f,
                    "no layout of {fewest} to {most} cells meets the tolerances even if folded \
                     exactly: the best ({} cells) reaches IoU {:.3} (tolerance \
                     {iou_tolerance:.2}) and Hausdorff {:.3} pitches (tolerance \
                     {hausdorff_tolerance_pitch:.2})",
                    best.cells, best.iou, best.hausdorff_pitch
                )?;
                if let Some(u) = best.deepest_uncovered {
                    let [x, y] = u.at_source;
                    write!(
                        f,
                        "; its cells, one size along the whole chain, miss the target most at \
                         {} in the target's units, {:.2} pitches outside every cell",
                        place(x, y),
                        u.depth_pitch
                    )?;
                }
                Ok(())
            }
            DesignWarning::BelowTargetSuccess(shortfall) => shortfall.fmt(f),
            DesignWarning::AssemblyBelowTargetSuccess {
                estimated,
                target_success,
                below_iou,
                above_hausdorff,
            } => write!(
                f,
                "the fold table expects {:.0} % of the assembly's fabricated copies to fold within \
                 both tolerances as a union, fewer than the {:.0} % asked: {:.0} % of them cover \
                 too little (IoU), {:.0} % stray too far (Hausdorff); each chain's own warning \
                 names the cells that matter most",
                100.0 * estimated,
                100.0 * target_success,
                100.0 * below_iou,
                100.0 * above_hausdorff
            ),
        }
    }
}

/// What the report must warn of: the candidates that failed to fold (`failures`, each the
/// simulator's diagnosis), cells softer than the hardware, a verification fold that needed
/// safer settings or did not settle, a fit outside the tolerances, screened candidates that
/// verified far worse (`checks`), and cells asked to turn beyond their folds' range (`turning`).
pub(super) fn design_warnings(
    cfg: &DesignConfig,
    verified: &SimulatedFold,
    failures: Vec<String>,
    checks: &[ScreeningCheck],
    turning: &[CellTurning],
) -> Result<Vec<DesignWarning>, DesignError> {
    let mut warnings: Vec<DesignWarning> = failures
        .into_iter()
        .map(|error| DesignWarning::CandidateFailed { error })
        .collect();
    warnings.extend(softer_than_hardware(&verified.sequence.model()?.cells));
    if let Some(safe) = &verified.safe_settings {
        warnings.push(DesignWarning::VerificationUnstable {
            reason: safe.reason.clone(),
            substeps: safe.substeps,
        });
    }
    if !verified.outcome.settled {
        warnings.push(DesignWarning::NotSettled {
            steps: verified.outcome.steps,
        });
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
    let beyond: Vec<TurningBeyondRange> = turning::beyond_range(turning)
        .into_iter()
        .map(|t| TurningBeyondRange {
            cell: t.cell,
            required_deg: t.required_deg,
            reachable_deg: t.reachable_deg,
        })
        .collect();
    (!beyond.is_empty()).then_some(DesignWarning::BeyondFoldRange {
        cells: beyond,
        magnet_force_n,
    })
}

/// The warning that `score` misses a tolerance: the Hausdorff distance, where it is largest, or
/// the IoU, where the target lies farthest outside every cell; `None` within both.
pub(super) fn tolerance_warning(cfg: &DesignConfig, score: &ShapeScore) -> Option<DesignWarning> {
    if cfg.within_tolerance(score.hausdorff_pitch, score.iou) {
        None
    } else if score.hausdorff_pitch > cfg.hausdorff_tolerance_pitch {
        Some(DesignWarning::HausdorffBeyondTolerance {
            hausdorff_pitch: score.hausdorff_pitch,
            hausdorff_tolerance_pitch: cfg.hausdorff_tolerance_pitch,
            farthest_at: score.hausdorff_farthest_target,
            iou: score.iou,
        })
    } else {
        Some(DesignWarning::IouBelowTolerance {
            iou: score.iou,
            iou_tolerance: cfg.iou_tolerance,
            deepest_uncovered: score.deepest_uncovered,
        })
    }
}

/// The warning that two chains' cells overlap by `depth_pitch` pitches.
pub(super) fn overlap_warning(chains: [usize; 2], depth_pitch: f64) -> DesignWarning {
    DesignWarning::ChainsOverlap {
        chains,
        depth_pitch,
    }
}

/// The warning that screening misjudged candidates, naming them, if it did.
pub(super) fn screening_disagreement(checks: &[ScreeningCheck]) -> Option<DesignWarning> {
    let misjudged: Vec<MisjudgedCandidate> = checks
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            c.verified_hausdorff_pitch - c.screened_hausdorff_pitch > SCREENING_DISAGREEMENT_PITCH
        })
        .map(|(k, c)| MisjudgedCandidate {
            candidate: k + 1,
            screened_hausdorff_pitch: c.screened_hausdorff_pitch,
            verified_hausdorff_pitch: c.verified_hausdorff_pitch,
        })
        .collect();
    (!misjudged.is_empty()).then_some(DesignWarning::ScreeningDisagreement {
        misjudged,
        verified: checks.len(),
    })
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
        cell_counts: [counts.clone().min()?, counts.max()?],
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
    (!soft.is_empty()).then_some(DesignWarning::SofterThanHardware {
        cells: soft,
        softest_m_per_n: softest,
    })
}

/// A point in a target's units, as a message gives it: one decimal, in exponent notation where
/// the target's scale is far from a picture's (a polyline 1e100 across).
fn place(x: f64, y: f64) -> String {
    format!("({}, {})", fixed(x, 1), fixed(y, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(screened: f64, verified: f64) -> ScreeningCheck {
        ScreeningCheck {
            screened_hausdorff_pitch: screened,
            verified_hausdorff_pitch: verified,
        }
    }

    #[test]
    fn a_candidate_that_verifies_far_worse_than_it_screened_is_reported() {
        assert_eq!(
            screening_disagreement(&[check(0.6, 0.7), check(0.8, 0.5)]),
            None
        );
        let warning =
            screening_disagreement(&[check(0.6, 0.7), check(0.9, 2.9)]).expect("a disagreement");
        assert_eq!(
            warning,
            DesignWarning::ScreeningDisagreement {
                misjudged: vec![MisjudgedCandidate {
                    candidate: 2,
                    screened_hausdorff_pitch: 0.9,
                    verified_hausdorff_pitch: 2.9,
                }],
                verified: 2,
            }
        );
        let words = warning.to_string();
        assert!(
            words.contains("candidate 2 fits within 0.90 pitches screened, 2.90 verified"),
            "{words}"
        );
        assert!(
            words.contains("best of the 2 candidates verified"),
            "{words}"
        );
    }

    /// The object names its kind and carries its numbers, as design.json writes it.
    #[test]
    fn a_warning_is_written_as_an_object_of_its_kind() {
        let warning = DesignWarning::NotSettled { steps: 4000 };
        assert_eq!(
            serde_json::to_value(&warning).unwrap(),
            serde_json::json!({"kind": "not_settled", "steps": 4000})
        );
    }
}
