//! The fold table's estimate of how often a fold survives fabrication: copies drawn from the
//! [`FabricationSpread`], each predicted by the table, their difference from the table's nominal
//! prediction laid onto the fold being judged, and scored as that fold was. Thousands of copies
//! a second, so the design ranks every simulated fold by it and reports it for every design.
//!
//! A copy's cells lie where the judged fold's cells lie (a simulated fold, or the table's own
//! placed prediction), each moved by what the table says the copy's softness and magnet force
//! change: its predicted centres, rigidly aligned onto the nominal prediction, minus the nominal
//! prediction, scaled and turned into the judged fold's frame. What a factor changes is the
//! table's secant across the spread: its prediction at the factor's two ends of the spread, less
//! each other, over their distance, so a copy's centres are the nominal prediction plus every
//! factor's secant times its offset. The table interpolates linearly between grid points, so its
//! own slope jumps at every grid point, and a cell whose spread straddles one (as cells the
//! search leaves on or near them do) would lose the jump's half on average, which the folds the
//! table samples do not. Where the table ends inside the spread (a cell at its softest pressure
//! constant) the secant is one-sided and continued beyond it, as the simulated cells fold on;
//! those values are counted. The table predicts rest states from a straight release at one
//! damping, so the release bends and the damping range of the spread are left to the simulated
//! copies ([`robustness`](super::robustness)).
use rayon::prelude::*;
use serde::Serialize;

use crate::shape::{disc_coverage, hausdorff, kabsch};
use crate::sim::cell::{
    calibrated_softness_range, pressure_constant_for_softness, softness_for_pressure_constant,
};

use super::evolve::{Candidate, Search};
use super::placement::refine_pose;
use super::secant::Secant;
use super::spread::{draws, wilson_interval, SpreadDraw, ESTIMATE_STREAM};
use super::verify::ShapeScore;
use super::{DesignConfig, DesignError};

/// How one estimate's copies fared.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuccessEstimate {
    /// Copies predicted.
    pub samples: usize,
    /// Copies within both tolerances.
    pub within: usize,
    pub fraction: f64,
    /// Wilson 95 % interval of `fraction` over `samples` (the estimate's own sampling error, not
    /// the table's).
    pub interval_95: [f64; 2],
    /// Copies below the IoU tolerance, and above the Hausdorff one (a copy may miss both).
    pub below_iou: usize,
    pub above_hausdorff: usize,
    pub median_hausdorff_pitch: f64,
    pub worst_hausdorff_pitch: f64,
    pub median_iou: f64,
    pub worst_iou: f64,
    /// Whether the copies' magnet force varied: only when the table holds forces within the
    /// spread on both sides of the design's.
    pub magnet_force_varied: bool,
    /// Softness and force values beyond the table's range, continued by its one-sided secant,
    /// over all copies.
    pub clamped_values: usize,
    /// Every cell's sensitivity, and the magnet force's (present in a design's reported
    /// estimate, absent where folds are ranked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<Sensitivity>,
}

/// What each cell's variation does to the copies' scores, by the table: each score fitted by a
/// parabola in each factor over the copies (the factors are drawn independently, so each fit is
/// that factor's own share; a parabola, since a fold placed at its best loses to a change of
/// either sign).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    /// Copies the fits are made on (all of the estimate's).
    pub samples: usize,
    /// Every cell, in chain order.
    pub cells: Vec<CellSensitivity>,
    /// The same for the magnet force (its `cell` is `null`).
    pub magnet_force: CellSensitivity,
}

/// One cell's (or the magnet force's) part in the copies' spread.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellSensitivity {
    pub cell: Option<usize>,
    /// Change of IoU, and of the Hausdorff distance (pitches), from this softness (or force) at
    /// the low end of the spread to the high end.
    pub iou_change: f64,
    pub hausdorff_change_pitch: f64,
    /// Standard deviation of this factor's share of the copies' IoU, and of their Hausdorff
    /// distance (pitches): its part in their spread.
    pub iou_sd: f64,
    pub hausdorff_sd_pitch: f64,
}

/// Which tolerance the copies of an estimate miss more often.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Tolerance {
    Iou,
    Hausdorff,
}

impl SuccessEstimate {
    /// The tolerance its copies miss more often (the IoU on a tie).
    pub fn limiting(&self) -> Tolerance {
        if self.above_hausdorff > self.below_iou {
            Tolerance::Hausdorff
        } else {
            Tolerance::Iou
        }
    }
}

/// The `count` cells (and the force) whose variation spreads the score of `limiting` most, most
/// first; none that do not vary it.
pub fn mattering_most(
    sensitivity: &Sensitivity,
    limiting: Tolerance,
    count: usize,
) -> Vec<&CellSensitivity> {
    let sd = |c: &CellSensitivity| match limiting {
        Tolerance::Iou => c.iou_sd,
        Tolerance::Hausdorff => c.hausdorff_sd_pitch,
    };
    let mut all: Vec<&CellSensitivity> = sensitivity
        .cells
        .iter()
        .chain([&sensitivity.magnet_force])
        .filter(|c| sd(c) > 0.0)
        .collect();
    all.sort_by(|a, b| sd(b).total_cmp(&sd(a)));
    all.truncate(count);
    all
}

/// A judged fold: its candidate (the table's inputs), where it lies on the target, and its
/// scale (target units per simulation m).
#[derive(Clone, Copy)]
pub struct Judged<'a> {
    pub candidate: &'a Candidate,
    pub placed: &'a ShapeScore,
    pub scale: f64,
}

/// The fold table's estimate of how often `judged` meets both tolerances under the search's
/// spread, over `samples` copies (and with every cell's [`Sensitivity`] when
/// `with_sensitivity`).
pub fn estimate(
    search: &Search,
    judged: Judged,
    samples: usize,
    with_sensitivity: bool,
) -> Result<SuccessEstimate, DesignError> {
    let copies = CopyModel::new(search, judged)?;
    let draws = draws(
        &search.cfg.spread,
        judged.candidate.log_c.len(),
        samples,
        (search.cfg.seed, ESTIMATE_STREAM),
    );
    let scores = copies.score_all(&draws)?;
    let mut estimate = summarize(search.cfg, &scores, copies.force_varied);
    if with_sensitivity {
        estimate.sensitivity = Some(sensitivity(
            search.cfg,
            &draws,
            &scores,
            copies.force_varied,
        ));
    }
    Ok(estimate)
}

/// The fold table's estimate that ranks `judged` among folds, simulated or predicted, over
/// [`DesignConfig::rank_samples`] copies, without the sensitivity; `None` when folds are ranked
/// by their nominal fit alone (`rank_samples` 0).
pub fn ranking_success(
    search: &Search,
    judged: Judged,
) -> Result<Option<SuccessEstimate>, DesignError> {
    match search.cfg.rank_samples {
        0 => Ok(None),
        samples => estimate(search, judged, samples, false).map(Some),
    }
}

/// The (Hausdorff distance in pitches, IoU) the fold table predicts for each of `draws`'s copies
/// of `judged` (only their softness and force factors count), as [`estimate`] scores them.
pub fn predicted_scores(
    search: &Search,
    judged: Judged,
    draws: &[SpreadDraw],
) -> Result<Vec<(f64, f64)>, DesignError> {
    let copies = CopyModel::new(search, judged)?;
    Ok(copies
        .score_all(draws)?
        .into_iter()
        .map(|(s, _)| s)
        .collect())
}

/// Where the fold table predicts each of `draws`'s copies of `judged` (only their softness and
/// force factors count), laid onto the judged fold as [`estimate`] lays them before it scores
/// them: cell centres in target units, y up.
pub fn predicted_copies(
    search: &Search,
    judged: Judged,
    draws: &[SpreadDraw],
) -> Result<Vec<Vec<[f64; 2]>>, DesignError> {
    let copies = CopyModel::new(search, judged)?;
    draws
        .par_iter()
        .map(|d| Ok(copies.laid_copy(d)?.0))
        .collect()
}

/// Rounds of the placement search a copy outside a tolerance is placed anew by: its finest
/// alone. On E's design, one round, two and the full search from the least-squares pose
/// estimate 42, 42 and 43 % of 300 copies within both tolerances, none 19 %
/// (docs/design-method.md#the-fold-tables-estimate).
pub(super) const REPLACEMENT_ROUNDS: usize = 1;

/// One copy's score: (Hausdorff distance in pitches, IoU), and the values clamped.
type CopyScore = ((f64, f64), usize);

/// How the copies of one judged fold are predicted and scored.
struct CopyModel<'a> {
    search: &'a Search<'a>,
    judged: Judged<'a>,
    /// The softness of every cell, m/N.
    softness: Vec<f64>,
    /// Every cell's softness secant, then the magnet force's (when the force varies).
    secants: Vec<Secant>,
    /// The table's nominal prediction, simulation m.
    nominal: Vec<[f64; 2]>,
    /// The judged fold's centres, target units, y up.
    centres: Vec<[f64; 2]>,
    /// The turn from the table's frame into the judged fold's, rad.
    angle: f64,
    force_varied: bool,
}

impl<'a> CopyModel<'a> {
    fn new(search: &'a Search<'a>, judged: Judged<'a>) -> Result<Self, DesignError> {
        let candidate = judged.candidate;
        let layout = &search.layouts[candidate.layout];
        let c: Vec<f64> = candidate.log_c.iter().map(|x| x.exp()).collect();
        let nominal = search.model.predict_centres(
            &c,
            &candidate.directions,
            layout.magnet_force_n,
            search.rest_pitch_m,
        )?;
        let centres: Vec<[f64; 2]> = judged
            .placed
            .centers_target
            .iter()
            .map(|&p| search.target.from_source(p))
            .collect();
        let scaled: Vec<[f64; 2]> = nominal
            .iter()
            .map(|p| [p[0] * judged.scale, p[1] * judged.scale])
            .collect();
        let angle = kabsch(&scaled, &centres)?.angle;
        let forces = &search.model.table().magnet_forces_n;
        let (f, m) = (layout.magnet_force_n, search.cfg.spread.magnet_force_rel);
        let slack = 1e-9 * f;
        let force_varied = m > 0.0
            && forces.iter().any(|&g| g < f && g >= f * (1.0 - m) - slack)
            && forces.iter().any(|&g| g > f && g <= f * (1.0 + m) + slack);
        let softness: Vec<f64> = c
            .iter()
            .map(|&c| softness_for_pressure_constant(c))
            .collect();
        let (c_lo, c_hi) = search.model.pressure_constant_range();
        let held_softness = (
            softness_for_pressure_constant(c_hi),
            softness_for_pressure_constant(c_lo),
        );
        let predict = |c: &[f64], force: f64| {
            search
                .model
                .predict_centres(c, &candidate.directions, force, search.rest_pitch_m)
                .map_err(DesignError::from)
        };
        let r = search.cfg.spread.softness_rel;
        let mut secants = Vec::with_capacity(c.len() + 1);
        for (k, &s) in softness.iter().enumerate() {
            let held = (held_softness.0 / s, held_softness.1 / s);
            let at = |factor: f64| {
                let mut copy = c.clone();
                copy[k] = held_pressure_constant(s * factor, (c_lo, c_hi))?;
                predict(&copy, f)
            };
            secants.push(Secant::new((1.0 - r, 1.0 + r), held, &nominal, at)?);
        }
        if force_varied {
            let held = (forces[0] / f, forces[forces.len() - 1] / f);
            let at =
                |factor: f64| predict(&c, (f * factor).clamp(forces[0], forces[forces.len() - 1]));
            secants.push(Secant::new((1.0 - m, 1.0 + m), held, &nominal, at)?);
        }
        Ok(Self {
            search,
            judged,
            softness,
            secants,
            nominal,
            centres,
            angle,
            force_varied,
        })
    }

    /// Every draw's copy scored, in order (in parallel).
    fn score_all(&self, draws: &[SpreadDraw]) -> Result<Vec<CopyScore>, DesignError> {
        draws.par_iter().map(|d| self.score(d)).collect()
    }

    /// The copy of `draw`, predicted, laid onto the judged fold and scored.
    fn score(&self, draw: &SpreadDraw) -> Result<CopyScore, DesignError> {
        let (moved, clamped) = self.laid_copy(draw)?;
        Ok((self.placed_score(&moved), clamped))
    }

    /// The copy of `draw` as the table's secants predict it, laid onto the judged fold (target
    /// units, y up), and the softness and force values beyond the table's range.
    fn laid_copy(&self, draw: &SpreadDraw) -> Result<(Vec<[f64; 2]>, usize), DesignError> {
        let (s_lo, s_hi) = calibrated_softness_range();
        // A fabricated cell's softness is clamped to the calibrated range, as a simulated one is.
        let factors = self
            .softness
            .iter()
            .zip(&draw.softness_factor)
            .map(|(s, f)| (s * f).clamp(s_lo, s_hi) / s)
            .chain(self.force_varied.then_some(draw.magnet_force_factor));
        let mut copy = self.nominal.clone();
        let mut beyond = 0;
        for (factor, secant) in factors.zip(&self.secants) {
            beyond += usize::from(secant.add(factor, &mut copy));
        }
        let onto_nominal = kabsch(&copy, &self.nominal)?;
        let (sin, cos) = self.angle.sin_cos();
        let scale = self.judged.scale;
        let moved: Vec<[f64; 2]> = copy
            .iter()
            .zip(&self.nominal)
            .zip(&self.centres)
            .map(|((&p, n), v)| {
                let q = onto_nominal.apply(p);
                let (dx, dy) = (scale * (q[0] - n[0]), scale * (q[1] - n[1]));
                [v[0] + cos * dx - sin * dy, v[1] + sin * dx + cos * dy]
            })
            .collect();
        Ok((moved, beyond))
    }

    /// The (Hausdorff distance, IoU) of a laid copy, placed anew when it misses a tolerance.
    fn placed_score(&self, moved: &[[f64; 2]]) -> (f64, f64) {
        let search = self.search;
        let layout = &search.layouts[self.judged.candidate.layout];
        let radius = self.judged.placed.cell_radius_target;
        let measure = |centres: &[[f64; 2]]| {
            let h = hausdorff(centres, &search.centreline) / layout.pitch;
            (h, disc_coverage(centres, radius, search.target, false).iou)
        };
        let (h, iou) = measure(moved);
        match &search.cfg.placement().goal {
            // A copy outside a tolerance is placed anew, as a simulated copy would be: from
            // where the judged fold lies, the placement search's finest round trades one
            // tolerance's margin for the other's (a tenth of a millisecond per IoU measured).
            Some(goal) if !search.cfg.within_tolerance(h, iou) => {
                let context = (layout.pitch, search.centreline.as_slice(), search.target);
                measure(&refine_pose(
                    moved,
                    radius,
                    goal,
                    context,
                    REPLACEMENT_ROUNDS,
                ))
            }
            _ => (h, iou),
        }
    }
}

/// The pressure constant of `softness` (m/N), within the calibrated range and then within the
/// table's `range` (N).
fn held_pressure_constant(softness: f64, range: (f64, f64)) -> Result<f64, DesignError> {
    let (s_lo, s_hi) = calibrated_softness_range();
    let c = pressure_constant_for_softness(softness.clamp(s_lo, s_hi))?;
    Ok(c.clamp(range.0, range.1))
}

/// Every cell's (and the force's) [`Sensitivity`], from the copies' `draws` and `scores`.
fn sensitivity(
    cfg: &DesignConfig,
    draws: &[SpreadDraw],
    scores: &[CopyScore],
    force_varied: bool,
) -> Sensitivity {
    let h: Vec<f64> = scores.iter().map(|((h, _), _)| *h).collect();
    let iou: Vec<f64> = scores.iter().map(|((_, iou), _)| *iou).collect();
    let entry = |cell: Option<usize>, rel: f64| {
        let offsets: Vec<f64> = draws
            .iter()
            .map(|d| match cell {
                Some(i) => d.softness_factor[i] - 1.0,
                None if force_varied => d.magnet_force_factor - 1.0,
                None => 0.0,
            })
            .collect();
        let (h_fit, iou_fit) = (parabola(&offsets, &h), parabola(&offsets, &iou));
        let share_sd = |[b, c]: [f64; 2]| {
            let share: Vec<f64> = offsets.iter().map(|x| b * x + c * x * x).collect();
            standard_deviation(&share)
        };
        CellSensitivity {
            cell,
            iou_change: 2.0 * rel * iou_fit[0],
            hausdorff_change_pitch: 2.0 * rel * h_fit[0],
            iou_sd: share_sd(iou_fit),
            hausdorff_sd_pitch: share_sd(h_fit),
        }
    };
    let spread = &cfg.spread;
    Sensitivity {
        samples: scores.len(),
        cells: (0..draws.first().map_or(0, |d| d.softness_factor.len()))
            .map(|i| entry(Some(i), spread.softness_rel))
            .collect(),
        magnet_force: entry(None, spread.magnet_force_rel),
    }
}

/// The (population) standard deviation of `values`; 0 for none.
fn standard_deviation(values: &[f64]) -> f64 {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// The least-squares parabola y = a + b x + c x^2 through (`x`, `y`): [b, c]; [0, 0] when `x`
/// does not vary enough to fit it.
fn parabola(x: &[f64], y: &[f64]) -> [f64; 2] {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut r = nalgebra::Vector3::<f64>::zeros();
    for (&x, &y) in x.iter().zip(y) {
        let v = nalgebra::Vector3::new(1.0, x, x * x);
        m += v * v.transpose();
        r += v * y;
    }
    match m.lu().solve(&r) {
        Some(c) if c.iter().all(|v| v.is_finite()) => [c[1], c[2]],
        _ => [0.0, 0.0],
    }
}

/// The estimate of a set of scored copies.
fn summarize(cfg: &DesignConfig, scores: &[CopyScore], force_varied: bool) -> SuccessEstimate {
    let within = scores
        .iter()
        .filter(|((h, iou), _)| cfg.within_tolerance(*h, *iou))
        .count();
    let mut h: Vec<f64> = scores.iter().map(|((h, _), _)| *h).collect();
    let mut iou: Vec<f64> = scores.iter().map(|((_, iou), _)| *iou).collect();
    let samples = scores.len();
    SuccessEstimate {
        samples,
        within,
        fraction: within as f64 / samples.max(1) as f64,
        interval_95: wilson_interval(within, samples),
        below_iou: iou.iter().filter(|&&v| v < cfg.iou_tolerance).count(),
        above_hausdorff: h
            .iter()
            .filter(|&&v| v > cfg.hausdorff_tolerance_pitch)
            .count(),
        median_hausdorff_pitch: median(&mut h),
        worst_hausdorff_pitch: h.iter().copied().fold(f64::NAN, f64::max),
        median_iou: median(&mut iou),
        worst_iou: iou.iter().copied().fold(f64::NAN, f64::min),
        magnet_force_varied: force_varied,
        clamped_values: scores.iter().map(|(_, c)| c).sum(),
        sensitivity: None,
    }
}

/// The median of `values` (sorted in place); NaN for none.
pub(crate) fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    if values.len() % 2 == 1 {
        values[m]
    } else {
        0.5 * (values[m - 1] + values[m])
    }
}
