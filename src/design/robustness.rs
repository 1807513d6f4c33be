//! Robustness of a design by simulation: the final sequence folded in full as `K` fabricated
//! copies drawn from the [`FabricationSpread`] (softness per cell, magnet force, release bends,
//! damping), and the fraction that still fold within both tolerances, with its Wilson interval,
//! the copies' spread of scores, where the misses lie and what each cell's variation does.
//!
//! All copies are drawn in one sequential stream (ChaCha8 seeded from the design seed, stream
//! [`COPIES_STREAM`], so it repeats neither the search's draws nor the fold table's estimate's)
//! before any is simulated; the copies are then folded in parallel and collected in order, so
//! the result does not depend on the number of threads.
use rayon::prelude::*;
use serde::Serialize;

use crate::shape::Target;
use crate::sim::{Backend, Sequence, Softness};

use super::estimate::median;
use super::layout::Layout;
use super::placement::Placement;
use super::spread::{
    draws, fabricated, wilson_interval, FabricationSpread, SpreadDraw, COPIES_STREAM,
};
use super::verify::{verify, SimulatedFold};
use super::{DesignConfig, DesignError, Reporter, Stage};

/// Most perturbed copies (`--robustness K`): each is a full simulation of the design.
pub const MAX_COPIES: usize = 256;

/// How many copies to fold, drawn how.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustnessConfig {
    /// Copies to simulate.
    pub copies: usize,
    /// Seed of the draws (the design seed).
    pub seed: u64,
    pub spread: FabricationSpread,
    /// Hausdorff distance (pitches) and IoU a copy must meet, the design's.
    pub tolerances: (f64, f64),
}

impl RobustnessConfig {
    /// `copies` copies of a design made with `cfg`: its seed, spread and tolerances.
    pub fn new(copies: usize, cfg: &DesignConfig) -> Self {
        Self {
            copies,
            seed: cfg.seed,
            spread: cfg.spread.clone(),
            tolerances: (cfg.hausdorff_tolerance_pitch, cfg.iou_tolerance),
        }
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
        self.spread.validate()
    }

    fn within_tolerance(&self, hausdorff_pitch: f64, iou: f64) -> bool {
        super::within_tolerances((hausdorff_pitch, iou), self.tolerances)
    }
}

/// One fabricated copy and how it folded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PerturbedCopy {
    /// What the copy drew: every factor, bend and damping rate.
    pub draw: SpreadDraw,
    /// Softness of every cell after perturbation (and clamping), m/N.
    pub softness_m_per_n: Vec<f64>,
    pub magnet_force_n: f64,
    /// Cells whose perturbed softness left the calibrated range and was clamped.
    pub clamped_cells: Vec<usize>,
    /// Verified shape error, pitches; `None` when the simulation failed.
    pub hausdorff_pitch: Option<f64>,
    pub rmsd_pitch: Option<f64>,
    pub iou: Option<f64>,
    /// Turning at every interior cell, deg.
    pub turning_deg: Vec<f64>,
    /// Cell centres where the copy was scored, in the target's own frame (as
    /// `verification.centers_target`): the overlay's clouds.
    pub centers_target: Vec<[f64; 2]>,
    /// The cell nearest to where a copy outside the tolerances misses most: the target's point
    /// farthest outside every cell when it covers too little, else the point where its
    /// Hausdorff distance is attained.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_at_cell: Option<usize>,
    pub settled: bool,
    pub within_tolerance: bool,
    /// Why the simulation failed, when it did (a failed copy counts as outside the tolerance).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// One cell's (or the magnet force's) part in the copies' spread: how its draw went with their
/// scores.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CopySensitivity {
    /// The cell (`null`: the magnet force).
    pub cell: Option<usize>,
    /// Pearson correlation, over the copies that simulated, of this cell's softness factor (or
    /// the force's) with the copy's IoU and with its Hausdorff distance; about +-2 / sqrt(K) is
    /// noise.
    pub iou_correlation: f64,
    pub hausdorff_correlation: f64,
}

/// What a design's fabricated copies scored, whatever was copied: one chain, or an assembly of
/// several.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CopyScores {
    pub copies: usize,
    /// Copies within both tolerances.
    pub within: usize,
    pub within_fraction: f64,
    /// Wilson 95 % interval of `within_fraction`.
    pub interval_95: [f64; 2],
    pub below_iou: usize,
    pub above_hausdorff: usize,
    /// Over the copies that simulated, pitches and IoU; `null` when none did.
    pub median_hausdorff_pitch: Option<f64>,
    pub worst_hausdorff_pitch: Option<f64>,
    pub median_iou: Option<f64>,
    pub worst_iou: Option<f64>,
    /// Copies whose simulation failed.
    pub failed: usize,
}

impl CopyScores {
    /// The summary of every copy's (Hausdorff distance in pitches, IoU), `None` for a copy whose
    /// simulation failed (outside the tolerances).
    pub fn of(scores: &[Option<(f64, f64)>], tolerances: (f64, f64)) -> Self {
        let copies = scores.len();
        let (h_tol, iou_tol) = tolerances;
        let simulated = scores.iter().flatten();
        let within = simulated
            .clone()
            .filter(|&&s| super::within_tolerances(s, tolerances))
            .count();
        let mut h: Vec<f64> = simulated.clone().map(|s| s.0).collect();
        let mut iou: Vec<f64> = simulated.map(|s| s.1).collect();
        let finite = |v: f64| v.is_finite().then_some(v);
        Self {
            copies,
            within,
            within_fraction: within as f64 / copies.max(1) as f64,
            interval_95: wilson_interval(within, copies),
            below_iou: iou.iter().filter(|&&v| v < iou_tol).count(),
            above_hausdorff: h.iter().filter(|&&v| v > h_tol).count(),
            median_hausdorff_pitch: finite(median(&mut h)),
            worst_hausdorff_pitch: h.iter().copied().reduce(f64::max),
            median_iou: finite(median(&mut iou)),
            worst_iou: iou.iter().copied().reduce(f64::min),
            failed: scores.iter().filter(|s| s.is_none()).count(),
        }
    }
}

/// The robustness of a design, by simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robustness {
    #[serde(flatten)]
    pub scores: CopyScores,
    pub seed: u64,
    /// Whether the fold table's estimate of the design's success lies inside `interval_95`.
    pub estimate_inside_interval: bool,
    /// For every cell, how many copies outside the tolerances miss most next to it.
    pub misses_at_cell: Vec<usize>,
    /// Every cell's correlation with the scores, then the magnet force's.
    pub sensitivity: Vec<CopySensitivity>,
    /// Perturbed softness values clamped to the calibrated range, over all copies.
    pub clamped_softness_values: usize,
    pub per_copy: Vec<PerturbedCopy>,
}

/// Folds `cfg.copies` fabricated copies of `sequence` in full (in parallel, on the current rayon
/// pool) and scores them like the design's own verification: at `scale` target units per
/// simulation metre against `layout` and `target`, placed as `placement` says but at that scale
/// (a fabricated chain is the same chain, not redrawn to fit). `estimate` is the fold table's
/// expected success, checked against the copies' interval. `progress` is told of every copy,
/// step by step, as [`Stage::Robustness`]; once it is cancelled, [`DesignError::Cancelled`].
#[allow(clippy::too_many_arguments)]
pub fn robustness(
    sequence: &Sequence,
    (scale, placement): (f64, Placement),
    layout: &Layout,
    target: &Target,
    backend: Backend,
    cfg: &RobustnessConfig,
    estimate: f64,
    progress: &Reporter,
) -> Result<Robustness, DesignError> {
    cfg.validate()?;
    progress.begin(Stage::Robustness, cfg.copies, 1, &sequence.sim);
    let cells = sequence.cells.len();
    let drawn = draws(&cfg.spread, cells, cfg.copies, (cfg.seed, COPIES_STREAM));
    let copies = drawn
        .into_iter()
        .map(|d| fabricated(sequence, &d).map(|(seq, clamped)| (d, seq, clamped)))
        .collect::<Result<Vec<_>, _>>()?;
    let placement = Placement {
        scale_range: (1.0, 1.0),
        ..placement
    };
    let per_copy: Vec<PerturbedCopy> = copies
        .into_par_iter()
        .map(|(draw, copy, clamped_cells)| {
            let softness_m_per_n = copy
                .cells
                .iter()
                .map(|c| c.softness.map_or(f64::NAN, Softness::metres_per_newton))
                .collect();
            let magnet_force_n = copy.magnet_force_n;
            let mut watch = progress.watch();
            let result = verify(
                copy,
                (scale, placement),
                layout,
                target,
                backend,
                None,
                &mut |_| watch.step(),
            );
            watch.finish();
            let mut copy = PerturbedCopy {
                draw,
                softness_m_per_n,
                magnet_force_n,
                clamped_cells,
                hausdorff_pitch: None,
                rmsd_pitch: None,
                iou: None,
                turning_deg: Vec::new(),
                centers_target: Vec::new(),
                missing_at_cell: None,
                settled: false,
                within_tolerance: false,
                error: None,
            };
            match result {
                Ok(v) => copy.scored(&v, cfg),
                Err(e) => copy.error = Some(e.to_string()),
            }
            copy
        })
        .collect();
    // The copies it stopped are failures of no copy's.
    progress.check()?;
    Ok(summarize(cfg, per_copy, cells, estimate))
}

impl PerturbedCopy {
    /// Records how the copy folded (`verified`).
    fn scored(&mut self, verified: &SimulatedFold, cfg: &RobustnessConfig) {
        let s = &verified.score;
        self.hausdorff_pitch = Some(s.hausdorff_pitch);
        self.rmsd_pitch = Some(s.rmsd_pitch);
        self.iou = Some(s.iou);
        self.turning_deg = verified.outcome.turning_deg.clone();
        self.centers_target = s.centers_target.clone();
        self.settled = verified.outcome.settled;
        self.within_tolerance = cfg.within_tolerance(s.hausdorff_pitch, s.iou);
        if !self.within_tolerance {
            let at = match s.deepest_uncovered {
                Some(u) if s.iou < cfg.tolerances.1 => u.at_source,
                _ => s.hausdorff_farthest_target,
            };
            self.missing_at_cell = nearest(&s.centers_target, at);
        }
    }
}

/// The index of the point of `points` nearest to `at`.
fn nearest(points: &[[f64; 2]], at: [f64; 2]) -> Option<usize> {
    let d2 = |p: &[f64; 2]| (p[0] - at[0]).powi(2) + (p[1] - at[1]).powi(2);
    (0..points.len()).min_by(|&a, &b| d2(&points[a]).total_cmp(&d2(&points[b])))
}

/// The copies' summary.
fn summarize(
    cfg: &RobustnessConfig,
    per_copy: Vec<PerturbedCopy>,
    cells: usize,
    estimate: f64,
) -> Robustness {
    let score = |c: &PerturbedCopy| Some((c.hausdorff_pitch?, c.iou?));
    let scores = CopyScores::of(
        &per_copy.iter().map(score).collect::<Vec<_>>(),
        cfg.tolerances,
    );
    let mut misses_at_cell = vec![0; cells];
    for i in per_copy.iter().filter_map(|c| c.missing_at_cell) {
        misses_at_cell[i] += 1;
    }
    let simulated = || per_copy.iter().filter(|c| c.iou.is_some());
    let (ious, hs): (Vec<f64>, Vec<f64>) = simulated()
        .map(|c| (c.iou.unwrap_or(0.0), c.hausdorff_pitch.unwrap_or(0.0)))
        .unzip();
    let sensitivity_of = |cell: Option<usize>| {
        let factor: Vec<f64> = simulated()
            .map(|c| match cell {
                Some(i) => c.draw.softness_factor[i],
                None => c.draw.magnet_force_factor,
            })
            .collect();
        CopySensitivity {
            cell,
            iou_correlation: correlation(&factor, &ious),
            hausdorff_correlation: correlation(&factor, &hs),
        }
    };
    let [lo, hi] = scores.interval_95;
    Robustness {
        scores,
        seed: cfg.seed,
        estimate_inside_interval: (lo..=hi).contains(&estimate),
        misses_at_cell,
        sensitivity: (0..cells)
            .map(Some)
            .chain([None])
            .map(sensitivity_of)
            .collect(),
        clamped_softness_values: per_copy.iter().map(|c| c.clamped_cells.len()).sum(),
        per_copy,
    }
}

/// Pearson's correlation of `x` and `y`; 0 when either does not vary.
fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len()) as f64;
    if n < 2.0 {
        return 0.0;
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    if sxx == 0.0 || syy == 0.0 {
        0.0
    } else {
        sxy / (sxx * syy).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correlation_is_pearsons() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert!((correlation(&x, &[2.0, 4.0, 6.0, 8.0]) - 1.0).abs() < 1e-12);
        assert!((correlation(&x, &[8.0, 6.0, 4.0, 2.0]) + 1.0).abs() < 1e-12);
        assert_eq!(correlation(&x, &[1.0; 4]), 0.0, "a constant does not vary");
        let r = correlation(&x, &[1.0, 3.0, 2.0, 4.0]);
        assert!((r - 0.8).abs() < 1e-12, "{r}");
    }

    #[test]
    fn the_cell_nearest_a_miss_is_named() {
        let points = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(nearest(&points, [1.2, 0.4]), Some(1));
        assert_eq!(nearest(&points, [5.0, 0.0]), Some(2));
        assert_eq!(nearest(&[], [0.0, 0.0]), None);
    }
}
