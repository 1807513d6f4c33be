//! The warning that a design falls short of the success asked under the fabrication spread
//! ([`DesignConfig::target_success`]): by how much, which tolerance its copies miss, and the
//! cells (and the magnet force) whose variation spreads that score most, with their turning.
use std::fmt;

use serde::Serialize;

use super::estimate::{mattering_most, CellSensitivity, SuccessEstimate, Tolerance};
use super::turning::CellTurning;
use super::verify::ShapeScore;
use super::{DesignConfig, DesignWarning};

/// A design the fold table expects to survive fabrication less often than asked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuccessShortfall {
    /// The estimated success and the success asked, fractions.
    pub estimated: f64,
    pub target_success: f64,
    /// Fractions of the copies below the IoU tolerance, and beyond the Hausdorff one.
    pub below_iou: f64,
    pub above_hausdorff: f64,
    /// The design's own margins: its IoU above the tolerance, and its Hausdorff distance below
    /// the tolerance (pitches); negative where it misses.
    pub iou_margin: f64,
    pub hausdorff_margin_pitch: f64,
    /// The tolerance the copies miss more often.
    pub limiting_tolerance: Tolerance,
    /// The cells (and the force) whose variation spreads that score most, most first.
    pub limiting: Vec<LimitingSpread>,
}

/// A cell (or the magnet force) whose variation spreads a design's copies.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitingSpread {
    #[serde(flatten)]
    pub sensitivity: CellSensitivity,
    /// The cell's turning: asked, reachable, folded (absent for an end cell or the force).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turning: Option<CellTurning>,
}

/// Cells (or the force) a shortfall names at most.
const LIMITING_NAMED: usize = 3;

/// The warning that the fold table expects fewer copies than `cfg.target_success` to succeed
/// (`estimate` of a fold scored `score`, whose interior cells turn as `turning` says), if so.
pub(super) fn success_warning(
    cfg: &DesignConfig,
    estimate: &SuccessEstimate,
    score: &ShapeScore,
    turning: &[CellTurning],
) -> Option<DesignWarning> {
    if estimate.fraction >= cfg.target_success {
        return None;
    }
    let limiting_tolerance = estimate.limiting();
    let limiting = estimate.sensitivity.as_ref().map_or(Vec::new(), |s| {
        mattering_most(s, limiting_tolerance, LIMITING_NAMED)
            .into_iter()
            .map(|c| LimitingSpread {
                sensitivity: c.clone(),
                turning: c
                    .cell
                    .and_then(|i| turning.iter().find(|t| t.cell == i).cloned()),
            })
            .collect()
    });
    let samples = estimate.samples.max(1) as f64;
    Some(DesignWarning::BelowTargetSuccess(SuccessShortfall {
        estimated: estimate.fraction,
        target_success: cfg.target_success,
        below_iou: estimate.below_iou as f64 / samples,
        above_hausdorff: estimate.above_hausdorff as f64 / samples,
        iou_margin: score.iou - cfg.iou_tolerance,
        hausdorff_margin_pitch: cfg.hausdorff_tolerance_pitch - score.hausdorff_pitch,
        limiting_tolerance,
        limiting,
    }))
}

impl fmt::Display for SuccessShortfall {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let pct = |x: f64| 100.0 * x;
        write!(
            f,
            "the fold table expects {:.0} % of fabricated copies to fold within both tolerances, \
             fewer than the {:.0} % asked: {:.0} % of them cover too little (IoU), {:.0} % stray \
             too far (Hausdorff); the design's own margins are {:+.3} IoU and {:+.3} pitch",
            pct(self.estimated),
            pct(self.target_success),
            pct(self.below_iou),
            pct(self.above_hausdorff),
            self.iou_margin,
            self.hausdorff_margin_pitch
        )?;
        let score = match self.limiting_tolerance {
            Tolerance::Iou => "IoU",
            Tolerance::Hausdorff => "Hausdorff distance",
        };
        if self.limiting.is_empty() {
            write!(f, "; no cell's spread moves their {score}")
        } else {
            let named: Vec<String> = self.limiting.iter().map(|l| l.to_string()).collect();
            write!(f, "; their {score} varies most with {}", named.join("; "))
        }
    }
}

impl fmt::Display for LimitingSpread {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let s = &self.sensitivity;
        let change = format!(
            "IoU {:+.3}, Hausdorff {:+.3} pitch from the low end of its spread to the high",
            s.iou_change, s.hausdorff_change_pitch
        );
        match (s.cell, &self.turning) {
            (None, _) => write!(f, "the magnet force ({change})"),
            (Some(i), None) => write!(f, "end cell {i} ({change})"),
            (Some(i), Some(t)) => {
                let [lo, hi] = t.reachable_deg;
                write!(
                    f,
                    "cell {i}, asked to turn {:.0} deg, folds {lo:.0} to {hi:.0}, folded {:.0} \
                     ({change})",
                    t.required_deg, t.folded_deg
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::estimate::{CellSensitivity, Sensitivity};

    fn sensitivity(cell: Option<usize>, iou_sd: f64) -> CellSensitivity {
        CellSensitivity {
            cell,
            iou_change: -2.0 * iou_sd,
            hausdorff_change_pitch: 0.001,
            iou_sd,
            hausdorff_sd_pitch: 0.0005,
        }
    }

    fn estimate(within: usize, with_sensitivity: bool) -> SuccessEstimate {
        SuccessEstimate {
            samples: 100,
            within,
            fraction: within as f64 / 100.0,
            interval_95: [0.0, 1.0],
            below_iou: 100 - within,
            above_hausdorff: 10,
            median_hausdorff_pitch: 0.7,
            worst_hausdorff_pitch: 0.76,
            median_iou: 0.69,
            worst_iou: 0.66,
            magnet_force_varied: true,
            clamped_values: 0,
            sensitivity: with_sensitivity.then(|| Sensitivity {
                samples: 100,
                cells: (0..5)
                    .map(|i| sensitivity(Some(i), [0.0, 0.002, 0.0001, 0.004, 0.0][i]))
                    .collect(),
                magnet_force: sensitivity(None, 0.003),
            }),
        }
    }

    fn score(hausdorff_pitch: f64, iou: f64) -> ShapeScore {
        ShapeScore {
            centers_target: Vec::new(),
            cell_radius_target: 1.0,
            rmsd_pitch: 0.1,
            hausdorff_pitch,
            hausdorff_farthest_target: [0.0; 2],
            iou,
            membrane_iou: None,
            deepest_uncovered: None,
            entropy_bits: 0.0,
            scale_factor: 1.0,
        }
    }

    fn turning(cell: usize) -> CellTurning {
        CellTurning {
            cell,
            required_deg: 93.0,
            reachable_deg: [31.0, 82.0],
            folded_deg: 70.0,
        }
    }

    /// Below the target success the warning names the tolerance the copies miss and the cells
    /// (and the force) whose variation spreads their IoU most, most first, with the turning of
    /// the interior ones; at or above it, nothing.
    #[test]
    fn a_shortfall_names_the_cells_that_spread_the_missed_score() {
        let cfg = DesignConfig::default();
        let turnings = [turning(1), turning(3)];
        assert_eq!(
            success_warning(&cfg, &estimate(90, true), &score(0.7, 0.71), &turnings),
            None
        );
        let Some(DesignWarning::BelowTargetSuccess(s)) =
            success_warning(&cfg, &estimate(40, true), &score(0.74, 0.701), &turnings)
        else {
            panic!("a shortfall")
        };
        assert_eq!(s.limiting_tolerance, Tolerance::Iou);
        let cells: Vec<Option<usize>> = s.limiting.iter().map(|l| l.sensitivity.cell).collect();
        assert_eq!(cells, [Some(3), None, Some(1)]);
        assert_eq!(s.limiting[0].turning, Some(turning(3)));
        assert!((s.iou_margin - 0.001).abs() < 1e-12 && (s.below_iou - 0.6).abs() < 1e-12);
        let words = s.to_string();
        assert!(
            words.contains("expects 40 % of fabricated copies"),
            "{words}"
        );
        assert!(
            words.contains("cell 3, asked to turn 93 deg, folds 31 to 82"),
            "{words}"
        );
        let written = serde_json::to_value(DesignWarning::BelowTargetSuccess(s)).unwrap();
        assert_eq!(written["kind"], "below_target_success");
        assert_eq!(written["limiting"][1]["cell"], serde_json::Value::Null);
        let plain = success_warning(&cfg, &estimate(40, false), &score(0.7, 0.7), &[]);
        assert!(plain
            .unwrap()
            .to_string()
            .contains("no cell's spread moves"));
    }
}
