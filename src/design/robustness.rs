//! Robustness of a design: the final sequence re-simulated in full under fabrication-like
//! perturbations, and the fraction of perturbed copies that still fold within the error tolerance.
//!
//! Every copy multiplies each cell's softness by its own factor drawn from U(1 - s, 1 + s) and the
//! magnet force by one factor from U(1 - m, 1 + m) (s = m = 0.1 by default), and releases the
//! chain with every joint bent by U(-j, j) degrees (j = 2 by default). A perturbed softness
//! outside the simulator's calibrated range is clamped to the range's end, and the clamped cells
//! are recorded.
//!
//! All factors are drawn in one sequential stream (ChaCha8 seeded from the design seed, stream 1,
//! so it does not repeat the search's draws) before any copy is simulated; the copies are then
//! folded in parallel and collected in order, so the result does not depend on the number of
//! threads.
use std::ops::ControlFlow;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::shape::Target;
use crate::sim::cell::calibrated_softness_range;
use crate::sim::chain::MAX_INITIAL_JOINT_ANGLE_DEG;
use crate::sim::{Backend, CellSpec, Sequence, Softness};

use super::layout::Layout;
use super::placement::Placement;
use super::verify::verify;
use super::DesignError;

/// The ChaCha8 stream of the robustness draws (the search uses stream 0 of the same seed).
const RNG_STREAM: u64 = 1;

/// Most perturbed copies (`--robustness K`): each is a full simulation of the design.
pub const MAX_COPIES: usize = 256;

/// What to perturb and how much.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessConfig {
    /// Perturbed copies to simulate.
    pub copies: usize,
    /// Seed of the perturbations (the design seed).
    pub seed: u64,
    /// Half-width of the uniform softness factor: each cell's softness is multiplied by a factor
    /// from U(1 - s, 1 + s) (default 0.1).
    pub softness_spread: f64,
    /// Half-width of the uniform magnet force factor, one per copy (default 0.1).
    pub magnet_force_spread: f64,
    /// Half-width of the uniform initial bend of every joint, degrees (default 2.0): the copy is
    /// released from a slightly crooked chain.
    pub joint_noise_deg: f64,
    /// Verified Hausdorff distance up to which a copy counts as within tolerance, pitches.
    pub hausdorff_tolerance_pitch: f64,
    /// Verified IoU from which a copy counts as within tolerance.
    pub iou_tolerance: f64,
}

impl RobustnessConfig {
    /// `copies` copies drawn with `seed`, each within tolerance when its verified Hausdorff
    /// distance (pitches) and IoU are within `(hausdorff_tolerance_pitch, iou_tolerance)`, the
    /// design's own.
    pub fn new(
        copies: usize,
        seed: u64,
        (hausdorff_tolerance_pitch, iou_tolerance): (f64, f64),
    ) -> Self {
        Self {
            copies,
            seed,
            softness_spread: 0.1,
            magnet_force_spread: 0.1,
            joint_noise_deg: 2.0,
            hausdorff_tolerance_pitch,
            iou_tolerance,
        }
    }

    /// Whether a copy verified at Hausdorff distance `hausdorff_pitch` and `iou` is within both
    /// tolerances.
    fn within_tolerance(&self, hausdorff_pitch: f64, iou: f64) -> bool {
        super::within_tolerances(
            (hausdorff_pitch, iou),
            (self.hausdorff_tolerance_pitch, self.iou_tolerance),
        )
    }

    /// Checks the configuration; the design command calls it before the design's search, so a
    /// bad one fails at once.
    pub fn validate(&self) -> Result<(), DesignError> {
        if self.copies > MAX_COPIES {
            return Err(DesignError::TooManyCopies {
                copies: self.copies,
                allowed: MAX_COPIES,
            });
        }
        let spread_ok = |s: f64| s.is_finite() && (0.0..1.0).contains(&s);
        if !(spread_ok(self.softness_spread) && spread_ok(self.magnet_force_spread)) {
            return Err(DesignError::InvalidConfig(
                "robustness spreads must be in [0, 1)".into(),
            ));
        }
        if !(self.joint_noise_deg.is_finite()
            && (0.0..=MAX_INITIAL_JOINT_ANGLE_DEG).contains(&self.joint_noise_deg))
        {
            return Err(DesignError::InvalidConfig(format!(
                "the joint noise must be in [0, {MAX_INITIAL_JOINT_ANGLE_DEG}] deg"
            )));
        }
        if !(self.hausdorff_tolerance_pitch.is_finite() && self.hausdorff_tolerance_pitch >= 0.0) {
            return Err(DesignError::InvalidConfig(
                "the Hausdorff tolerance must be a non-negative number of pitches".into(),
            ));
        }
        if !(0.0..=1.0).contains(&self.iou_tolerance) {
            return Err(DesignError::InvalidConfig(
                "the IoU tolerance must be a number from 0 to 1".into(),
            ));
        }
        Ok(())
    }
}

/// How the copies were perturbed, in words (recorded in `design.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Perturbation {
    pub softness: String,
    pub magnet_force: String,
    pub joint_noise: String,
    /// The simulator's calibrated softness range, m/N, that perturbed softness is clamped to.
    pub softness_range_m_per_n: [f64; 2],
}

/// One perturbed copy and how it folded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PerturbedCopy {
    /// Softness of every cell after perturbation (and clamping), m/N.
    pub softness_m_per_n: Vec<f64>,
    pub magnet_force_n: f64,
    /// Initial bend of every joint, degrees.
    pub initial_joint_angles_deg: Vec<f64>,
    /// Cells whose perturbed softness left the calibrated range and was clamped.
    pub clamped_cells: Vec<usize>,
    /// Verified shape error, pitches; `None` when the simulation failed.
    pub hausdorff_pitch: Option<f64>,
    pub rmsd_pitch: Option<f64>,
    pub iou: Option<f64>,
    pub settled: bool,
    pub within_tolerance: bool,
    /// Why the simulation failed, when it did (a failed copy counts as outside the tolerance).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The robustness of a design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robustness {
    pub copies: usize,
    pub seed: u64,
    pub hausdorff_tolerance_pitch: f64,
    pub iou_tolerance: f64,
    /// Copies whose verified Hausdorff distance and IoU are both within their tolerances, over
    /// all copies.
    pub within_tolerance_fraction: f64,
    /// Verified Hausdorff distance of every copy, pitches (null where the simulation failed).
    pub hausdorff_pitch: Vec<Option<f64>>,
    pub perturbation: Perturbation,
    /// Perturbed softness values clamped to the calibrated range, over all copies.
    pub clamped_softness_values: usize,
    pub per_copy: Vec<PerturbedCopy>,
}

impl Robustness {
    /// Copies within the tolerance.
    pub fn within(&self) -> usize {
        self.per_copy.iter().filter(|c| c.within_tolerance).count()
    }

    /// Largest Hausdorff distance among the copies that simulated, pitches.
    pub fn worst_hausdorff_pitch(&self) -> Option<f64> {
        self.hausdorff_pitch
            .iter()
            .flatten()
            .copied()
            .reduce(f64::max)
    }

    /// Median Hausdorff distance among the copies that simulated, pitches.
    pub fn median_hausdorff_pitch(&self) -> Option<f64> {
        let mut h: Vec<f64> = self.hausdorff_pitch.iter().flatten().copied().collect();
        if h.is_empty() {
            return None;
        }
        h.sort_by(f64::total_cmp);
        let m = h.len() / 2;
        Some(if h.len() % 2 == 1 {
            h[m]
        } else {
            0.5 * (h[m - 1] + h[m])
        })
    }
}

/// The perturbed copies of `sequence`, drawn in order from the seed; no simulation.
pub fn perturbed_copies(
    sequence: &Sequence,
    cfg: &RobustnessConfig,
) -> Result<Vec<(Sequence, Vec<usize>)>, DesignError> {
    cfg.validate()?;
    let cells = sequence.resolve()?;
    let (lo, hi) = calibrated_softness_range();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(RNG_STREAM);
    let symmetric = |rng: &mut ChaCha8Rng, spread: f64| {
        if spread > 0.0 {
            rng.random_range(-spread..spread)
        } else {
            0.0
        }
    };
    let factor = |rng: &mut ChaCha8Rng, spread: f64| 1.0 + symmetric(rng, spread);
    let mut copies = Vec::with_capacity(cfg.copies);
    for _ in 0..cfg.copies {
        let mut clamped = Vec::new();
        let specs = cells
            .iter()
            .enumerate()
            .map(|(i, cell)| {
                let wanted = cell.softness_m_per_n * factor(&mut rng, cfg.softness_spread);
                let softness = wanted.clamp(lo, hi);
                if softness != wanted {
                    clamped.push(i);
                }
                CellSpec {
                    cell_type: cell.cell_type,
                    softness: Some(Softness::MetresPerNewton(softness)),
                    pressure_constant: None,
                }
            })
            .collect();
        let magnet_force_n = sequence.magnet_force_n * factor(&mut rng, cfg.magnet_force_spread);
        let initial_joint_angles_deg = (1..cells.len())
            .map(|_| symmetric(&mut rng, cfg.joint_noise_deg))
            .collect();
        copies.push((
            Sequence {
                cells: specs,
                magnet_force_n,
                sim: sequence.sim.clone(),
                initial_joint_angles_deg,
            },
            clamped,
        ));
    }
    Ok(copies)
}

/// Folds `cfg.copies` perturbed copies of `sequence` in full (in parallel, on the current rayon
/// pool) and scores them like the design's own verification: at `scale` target units per
/// simulation metre against `layout` and `target`, placed as the design's `placement` says but
/// at that scale. `on_copy` ticks once per copy folded.
pub fn robustness(
    sequence: &Sequence,
    (scale, placement): (f64, Placement),
    layout: &Layout,
    target: &Target,
    backend: Backend,
    cfg: &RobustnessConfig,
    on_copy: &(dyn Fn() + Sync),
) -> Result<Robustness, DesignError> {
    let copies = perturbed_copies(sequence, cfg)?;
    let per_copy: Vec<PerturbedCopy> = copies
        .into_par_iter()
        .map(|(copy, clamped_cells)| {
            let softness_m_per_n = copy
                .cells
                .iter()
                .map(|c| c.softness.map_or(f64::NAN, Softness::metres_per_newton))
                .collect();
            let magnet_force_n = copy.magnet_force_n;
            let initial_joint_angles_deg = copy.initial_joint_angles_deg.clone();
            // At the design's own scale: a perturbed chain is the same chain, not redrawn to fit.
            let placement = Placement {
                scale_range: (1.0, 1.0),
                ..placement
            };
            let result = verify(
                copy,
                (scale, placement),
                layout,
                target,
                backend,
                None,
                &mut |_| ControlFlow::Continue(()),
            );
            on_copy();
            match result {
                Ok(v) => PerturbedCopy {
                    softness_m_per_n,
                    magnet_force_n,
                    initial_joint_angles_deg,
                    clamped_cells,
                    hausdorff_pitch: Some(v.score.hausdorff_pitch),
                    rmsd_pitch: Some(v.score.rmsd_pitch),
                    iou: Some(v.score.iou),
                    settled: v.outcome.settled,
                    within_tolerance: cfg.within_tolerance(v.score.hausdorff_pitch, v.score.iou),
                    error: None,
                },
                Err(e) => PerturbedCopy {
                    softness_m_per_n,
                    magnet_force_n,
                    initial_joint_angles_deg,
                    clamped_cells,
                    hausdorff_pitch: None,
                    rmsd_pitch: None,
                    iou: None,
                    settled: false,
                    within_tolerance: false,
                    error: Some(e.to_string()),
                },
            }
        })
        .collect();
    let (lo, hi) = calibrated_softness_range();
    let pct = |s: f64| 100.0 * s;
    let within = per_copy.iter().filter(|c| c.within_tolerance).count();
    Ok(Robustness {
        copies: cfg.copies,
        seed: cfg.seed,
        hausdorff_tolerance_pitch: cfg.hausdorff_tolerance_pitch,
        iou_tolerance: cfg.iou_tolerance,
        within_tolerance_fraction: if cfg.copies == 0 {
            0.0
        } else {
            within as f64 / cfg.copies as f64
        },
        hausdorff_pitch: per_copy.iter().map(|c| c.hausdorff_pitch).collect(),
        perturbation: Perturbation {
            softness: format!(
                "each cell's softness x U({}, {}) (+-{:.0}%), independently per cell; clamped to the calibrated range",
                1.0 - cfg.softness_spread,
                1.0 + cfg.softness_spread,
                pct(cfg.softness_spread)
            ),
            magnet_force: format!(
                "magnet force x U({}, {}) (+-{:.0}%), one factor per copy",
                1.0 - cfg.magnet_force_spread,
                1.0 + cfg.magnet_force_spread,
                pct(cfg.magnet_force_spread)
            ),
            joint_noise: format!(
                "every joint released bent by U(-{0}, {0}) deg (initial_joint_angles_deg)",
                cfg.joint_noise_deg
            ),
            softness_range_m_per_n: [lo, hi],
        },
        clamped_softness_values: per_copy.iter().map(|c| c.clamped_cells.len()).sum(),
        per_copy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{CellType, SimConfig};

    fn sequence(softness: &[f64]) -> Sequence {
        Sequence {
            cells: softness
                .iter()
                .map(|&s| CellSpec {
                    cell_type: CellType::A,
                    softness: Some(Softness::MetresPerNewton(s)),
                    pressure_constant: None,
                })
                .collect(),
            magnet_force_n: 2.0,
            sim: SimConfig::default(),
            initial_joint_angles_deg: Vec::new(),
        }
    }

    #[test]
    fn perturbations_are_seeded_bounded_and_clamped() {
        let (lo, hi) = calibrated_softness_range();
        let seq = sequence(&[lo, 0.02, hi]);
        let cfg = RobustnessConfig::new(50, 7, (0.75, 0.7));
        let a = perturbed_copies(&seq, &cfg).unwrap();
        let b = perturbed_copies(&seq, &cfg).unwrap();
        assert_eq!(a, b, "same seed, same copies");
        let c = perturbed_copies(&seq, &RobustnessConfig::new(50, 8, (0.75, 0.7))).unwrap();
        assert_ne!(a, c, "another seed, other copies");
        let mut clamped = [0; 3];
        for (copy, cl) in &a {
            assert!((1.8..2.2).contains(&copy.magnet_force_n));
            let bends = &copy.initial_joint_angles_deg;
            assert_eq!(bends.len(), 2, "one bend per joint");
            assert!(bends.iter().all(|b| b.abs() <= 2.0), "{bends:?}");
            for (i, cell) in copy.cells.iter().enumerate() {
                let s = cell.softness.unwrap().metres_per_newton();
                let s0 = seq.cells[i].softness.unwrap().metres_per_newton();
                assert!(s >= lo && s <= hi, "inside the calibrated range");
                assert!(s >= 0.9 * s0 && s <= 1.1 * s0, "within 10%");
            }
            copy.resolve().unwrap();
            for &i in cl {
                clamped[i] += 1;
            }
        }
        assert_eq!(clamped[1], 0, "a mid-range cell is never clamped");
        assert!(
            clamped[0] > 10 && clamped[2] > 10,
            "end cells are clamped about half the time: {clamped:?}"
        );
    }
}
