//! Chains of centres placed on a layout and measured against the target: the least-squares
//! alignment onto the layout's points, then, for folds, the search for the pose that covers the
//! target best. Shared by the search, which places the fold table's predictions, and the
//! screening and verification, which place simulated folds.
use crate::shape::{
    centroid, disc_coverage, hausdorff, hausdorff_farthest, similarity_align, Target,
};

use super::ceiling::Uncovered;
use super::layout::Layout;
use super::DesignError;

/// Centres moved and scaled onto a layout's points, with their errors against it.
pub struct LayoutFit {
    /// The centres after the alignment, target units (y up).
    pub aligned: Vec<[f64; 2]>,
    /// Scale the alignment applied to the centres and the cell radius.
    pub scale_factor: f64,
    pub cell_radius: f64,
    pub rmsd_pitch: f64,
    pub hausdorff_pitch: f64,
    /// Where the Hausdorff distance is attained, target units (y up).
    pub hausdorff_farthest: [f64; 2],
    pub iou: f64,
    /// Where the target lies farthest outside every cell, when asked for.
    pub deepest_uncovered: Option<Uncovered>,
}

/// How a chain of centres is placed on the target.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    /// Scale factors the placement may apply to the chain (centres and cell radius).
    pub scale_range: (f64, f64),
    /// When present, the least-squares alignment onto the layout is only the start of a search
    /// for the pose that covers the target best ([`PlacementGoal`]).
    pub goal: Option<PlacementGoal>,
}

/// What the placement search of a fold ([`Placement::goal`]) looks for: the pose (a shift,
/// turn and scale within [`Placement::scale_range`]) of least Hausdorff distance plus
/// `iou_weight` x (1 - IoU), with every pitch or IoU by which a tolerance is missed counted
/// [`TOLERANCE_MISS_WEIGHT`] times more.
#[derive(Clone, Copy, Debug)]
pub struct PlacementGoal {
    /// Hausdorff distance (pitches) and IoU a fold must meet.
    pub tolerances: (f64, f64),
    pub iou_weight: f64,
}

/// How much more a pitch of Hausdorff distance, or an IoU point, beyond a tolerance weighs in the
/// placement search than within it: a pose inside both tolerances beats one outside.
pub const TOLERANCE_MISS_WEIGHT: f64 = 10.0;

impl PlacementGoal {
    fn cost(&self, hausdorff_pitch: f64, iou: f64) -> f64 {
        let (h_tol, iou_tol) = self.tolerances;
        let miss = (hausdorff_pitch - h_tol).max(0.0) + (iou_tol - iou).max(0.0);
        hausdorff_pitch + self.iou_weight * (1.0 - iou) + TOLERANCE_MISS_WEIGHT * miss
    }
}

/// Initial steps of the placement search: shift (pitches, in x and y), turn (rad), scale
/// (fraction); each round halves them.
const PLACEMENT_STEPS: [f64; 4] = [0.1, 0.1, 0.05, 0.03];

/// Rounds of the placement search: its finest shift is 0.1 / 2^3 pitch.
pub(super) const PLACEMENT_ROUNDS: usize = 4;

/// A pose of a chain about its centroid: shift (target units), turn (rad) and scale factor.
type Pose = [f64; 4];

/// `points` turned by `pose[2]` and scaled by `pose[3]` about `centre`, then shifted.
fn posed(points: &[[f64; 2]], centre: [f64; 2], pose: &Pose) -> Vec<[f64; 2]> {
    let (sin, cos) = pose[2].sin_cos();
    points
        .iter()
        .map(|p| {
            let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
            [
                centre[0] + pose[0] + pose[3] * (cos * dx - sin * dy),
                centre[1] + pose[1] + pose[3] * (sin * dx + cos * dy),
            ]
        })
        .collect()
}

/// The pose of `aligned` (cells of `radius`) that `goal` ranks best, by a coordinate search
/// from the pose as given, with its scale factor kept within `scale_range`; returns the posed
/// centres and the scale factor of the pose.
pub(super) fn best_pose(
    aligned: &[[f64; 2]],
    radius: f64,
    scale_range: (f64, f64),
    goal: &PlacementGoal,
    context: (f64, &[Vec<[f64; 2]>], &Target),
) -> (Vec<[f64; 2]>, f64) {
    search_pose(
        aligned,
        radius,
        scale_range,
        goal,
        context,
        PLACEMENT_ROUNDS,
    )
}

/// The last `rounds` rounds of [`best_pose`]'s search at its own scale (its finest steps): a
/// chain already placed near its best pose, as a fabricated copy of a placed fold is, moved to
/// it in a fraction of the full search's IoU measurements.
pub(super) fn refine_pose(
    placed: &[[f64; 2]],
    radius: f64,
    goal: &PlacementGoal,
    context: (f64, &[Vec<[f64; 2]>], &Target),
    rounds: usize,
) -> Vec<[f64; 2]> {
    search_pose(placed, radius, (1.0, 1.0), goal, context, rounds).0
}

/// [`best_pose`]'s coordinate search, its last `rounds` rounds.
fn search_pose(
    aligned: &[[f64; 2]],
    radius: f64,
    scale_range: (f64, f64),
    goal: &PlacementGoal,
    (pitch, centreline, target): (f64, &[Vec<[f64; 2]>], &Target),
    rounds: usize,
) -> (Vec<[f64; 2]>, f64) {
    let centre = centroid(aligned);
    let cost = |pose: &Pose| {
        let points = posed(aligned, centre, pose);
        let iou = disc_coverage(&points, radius * pose[3], target, false).iou;
        goal.cost(hausdorff(&points, centreline) / pitch, iou)
    };
    let mut pose: Pose = [0.0, 0.0, 0.0, 1.0];
    let mut best = cost(&pose);
    let skipped = 0.5f64.powi(PLACEMENT_ROUNDS.saturating_sub(rounds) as i32);
    let mut steps = PLACEMENT_STEPS.map(|s| s * skipped);
    steps[0] *= pitch;
    steps[1] *= pitch;
    // A scale held fixed has nothing to search: its trials would leave the pose as it is.
    let dims = if scale_range.0 < scale_range.1 { 4 } else { 3 };
    for _ in 0..rounds {
        let mut moved = true;
        while moved {
            moved = false;
            for (k, &step) in steps.iter().enumerate().take(dims) {
                for sign in [-1.0, 1.0] {
                    let mut trial = pose;
                    trial[k] += sign * step;
                    trial[3] = trial[3].clamp(scale_range.0, scale_range.1);
                    let c = cost(&trial);
                    if c < best {
                        (best, pose, moved) = (c, trial, true);
                    }
                }
            }
        }
        steps = steps.map(|s| 0.5 * s);
    }
    (posed(aligned, centre, &pose), pose[3])
}

/// Moves and scales centres (in target units, y up; by a factor within `scale_range`) onto the
/// layout's points, placed as `placement` says, and measures them: index-wise RMSD to the
/// layout, Hausdorff distance to the target's `centreline`, IoU of their discs with the target
/// region, and with `find_uncovered` the target's point farthest outside them.
pub fn fit_to_layout(
    world: &[[f64; 2]],
    cell_radius_world: f64,
    placement: Placement,
    layout: &Layout,
    (centreline, target): (&[Vec<[f64; 2]>], &Target),
    find_uncovered: bool,
) -> Result<LayoutFit, DesignError> {
    let range = placement.scale_range;
    let (mut aligned, mut scale_factor) = similarity_align(world, &layout.points, range)?;
    if let Some(goal) = &placement.goal {
        let posed_range = (range.0 / scale_factor, range.1 / scale_factor);
        let radius = cell_radius_world * scale_factor;
        let context = (layout.pitch, centreline, target);
        let (posed, pose_scale) = best_pose(&aligned, radius, posed_range, goal, context);
        aligned = posed;
        scale_factor *= pose_scale;
    }
    let cell_radius = cell_radius_world * scale_factor;
    let (hausdorff, hausdorff_farthest) = hausdorff_farthest(&aligned, centreline);
    let coverage = disc_coverage(&aligned, cell_radius, target, find_uncovered);
    Ok(LayoutFit {
        rmsd_pitch: rmsd_pitch(&aligned, &layout.points, layout.pitch),
        hausdorff_pitch: hausdorff / layout.pitch,
        hausdorff_farthest,
        iou: coverage.iou,
        deepest_uncovered: Uncovered::of(&coverage, layout.pitch, target),
        aligned,
        scale_factor,
        cell_radius,
    })
}

/// Index-wise RMSD of `centres` to a layout's `points`, in its `pitch`.
pub fn rmsd_pitch(centres: &[[f64; 2]], points: &[[f64; 2]], pitch: f64) -> f64 {
    let sq: f64 = centres
        .iter()
        .zip(points)
        .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
        .sum();
    (sq / centres.len().max(1) as f64).sqrt() / pitch
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{Frame, Mask, SourceKind};

    /// A bar 10 long and 1 wide along the x axis, rastered at 0.02 per pixel, and its
    /// centreline.
    fn bar() -> (Target, Vec<Vec<[f64; 2]>>) {
        let frame = Frame {
            origin: [-1.0, 2.0],
            pixel_size: 0.02,
        };
        let mask = Mask::from_fn(600, 200, |c, r| {
            let p = frame.pixel_centre(c as f64, r as f64);
            (0.0..=10.0).contains(&p[0]) && (-0.5..=0.5).contains(&p[1])
        });
        let target = Target::from_mask("bar", SourceKind::Mask, mask, frame).unwrap();
        (target, vec![vec![[0.5, 0.0], [9.5, 0.0]]])
    }

    const GOAL: PlacementGoal = PlacementGoal {
        tolerances: (0.75, 0.7),
        iou_weight: 1.0,
    };

    /// A chain along the bar but shifted off it and turned is placed back onto it: its cost
    /// falls, it covers the bar more, and its scale stays within the range.
    #[test]
    fn the_placement_search_moves_a_chain_back_onto_its_target() {
        let (target, centreline) = bar();
        let (sin, cos) = 4f64.to_radians().sin_cos();
        let off: Vec<[f64; 2]> = (0..10)
            .map(|i| {
                let x = 0.5 + i as f64 - 5.0;
                [5.0 + cos * x, 0.4 + sin * x]
            })
            .collect();
        let (radius, range) = (0.55, (0.9, 1.1));
        let score = |points: &[[f64; 2]], scale: f64| {
            let iou = disc_coverage(points, radius * scale, &target, false).iou;
            (hausdorff(points, &centreline), iou)
        };
        let before = score(&off, 1.0);
        let (placed, scale) = best_pose(&off, radius, range, &GOAL, (1.0, &centreline, &target));
        let after = score(&placed, scale);
        assert!(GOAL.cost(after.0, after.1) < GOAL.cost(before.0, before.1));
        assert!(after.1 > before.1 + 0.05, "IoU {before:?} -> {after:?}");
        let mean_y = placed.iter().map(|p| p[1]).sum::<f64>() / placed.len() as f64;
        assert!(mean_y.abs() < 0.1, "still {mean_y} off the bar");
        assert!((range.0..=range.1).contains(&scale), "scale {scale}");
    }

    /// A chain already in the best place stays there.
    #[test]
    fn a_chain_in_place_is_left_alone() {
        let (target, centreline) = bar();
        let on: Vec<[f64; 2]> = (0..10).map(|i| [0.5 + i as f64, 0.0]).collect();
        let context = (1.0, centreline.as_slice(), &target);
        let (placed, scale) = best_pose(&on, 0.55, (1.0, 1.0), &GOAL, context);
        assert_eq!(scale, 1.0);
        for (p, q) in placed.iter().zip(&on) {
            assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 0.05, "{p:?} from {q:?}");
        }
    }
}
