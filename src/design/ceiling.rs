//! A layout's ceiling: its points taken as a chain folded exactly onto them and placed as folds
//! are, which no fold of the layout beats by much; and where its cells leave the target
//! uncovered.
use serde::Serialize;

use crate::characterize::FoldModel;
use crate::shape::{disc_coverage, hausdorff, DiscCoverage, Target};

use super::layout::Layout;
use super::placement::{best_pose, Placement};
use super::DesignError;

impl Layout {
    /// The layout's points taken as a chain folded exactly onto them, with cells `radius_pitch`
    /// pitches in radius (the best of the range's ends and middle), placed on the target as
    /// `placement` places folds: what the search and the verification fit every fold against,
    /// so no fold of this layout scores much better.
    pub fn ceiling(
        &self,
        target: &Target,
        centreline: &[Vec<[f64; 2]>],
        radius_pitch: (f64, f64),
        placement: Placement,
    ) -> LayoutCeiling {
        let (lo, hi) = radius_pitch;
        let radii = [lo, 0.5 * (lo + hi), hi].map(|r| {
            (
                r,
                disc_coverage(&self.points, r * self.pitch, target, false).iou,
            )
        });
        let (radius_pitch, _) = most_covering(radii, |&(_, iou)| iou).expect("three radii");
        let radius = radius_pitch * self.pitch;
        let (points, scale) = match &placement.goal {
            Some(goal) => {
                let context = (self.pitch, centreline, target);
                best_pose(&self.points, radius, placement.scale_range, goal, context)
            }
            None => (self.points.clone(), 1.0),
        };
        let coverage = disc_coverage(&points, radius * scale, target, true);
        LayoutCeiling {
            cells: self.cells(),
            trim_pitches: self.trim_pitches,
            radius_pitch,
            iou: coverage.iou,
            hausdorff_pitch: hausdorff(&points, centreline) / self.pitch,
            deepest_uncovered: Uncovered::of(&coverage, self.pitch, target),
        }
    }
}

/// The ceiling of every layout ([`Layout::ceiling`]), its cells as large against their pitch as
/// the fold table's folds at the layout's magnet force pack them, and as small; placed as
/// `placement` says.
pub fn layout_ceilings(
    layouts: &[Layout],
    model: &FoldModel,
    (target, centreline): (&Target, &[Vec<[f64; 2]>]),
    placement: Placement,
) -> Result<Vec<LayoutCeiling>, DesignError> {
    let cell_radius_m = model.table().generated_with.sim.cell_outer_radius();
    layouts
        .iter()
        .map(|l| {
            let (shortest_m, longest_m) = model.pitch_range_m(l.magnet_force_n)?;
            let radius_pitch = (cell_radius_m / longest_m, cell_radius_m / shortest_m);
            Ok(l.ceiling(target, centreline, radius_pitch, placement))
        })
        .collect()
}

/// For every cell count, the ceiling of its layouts (every path trim and magnet force of
/// `layouts`) that covers the target most, with that layout's magnet force (N); by count.
pub fn best_ceiling_per_count(
    layouts: &[Layout],
    ceilings: &[LayoutCeiling],
) -> Vec<(f64, LayoutCeiling)> {
    let mut counts: Vec<usize> = ceilings.iter().map(|c| c.cells).collect();
    counts.sort_unstable();
    counts.dedup();
    counts
        .into_iter()
        .filter_map(|n| {
            let of_count = layouts.iter().zip(ceilings).filter(|(_, c)| c.cells == n);
            let (layout, ceiling) = most_covering(of_count, |(_, c)| c.iou)?;
            Some((layout.magnet_force_n, ceiling.clone()))
        })
        .collect()
}

/// The item of largest IoU, `iou` of it (the first of equals); `None` for none.
pub(crate) fn most_covering<T>(
    items: impl IntoIterator<Item = T>,
    iou: impl Fn(&T) -> f64,
) -> Option<T> {
    items
        .into_iter()
        .reduce(|best, item| if iou(&item) > iou(&best) { item } else { best })
}

/// How well a layout's points would fit the target if a chain folded exactly onto them
/// ([`Layout::ceiling`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LayoutCeiling {
    pub cells: usize,
    /// The layout's path trims (start, end), pitches.
    pub trim_pitches: [f64; 2],
    /// Cell radius of the best coverage, pitches (of the chain's own, whatever the placement's
    /// scale).
    pub radius_pitch: f64,
    /// IoU of the cells' discs with the target region.
    pub iou: f64,
    /// Hausdorff distance of the points to the target's centreline, pitches.
    pub hausdorff_pitch: f64,
    /// Where the target lies farthest outside every cell; absent when the cells cover it all.
    pub deepest_uncovered: Option<Uncovered>,
}

/// A point of the target that a chain leaves uncovered.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Uncovered {
    /// Source coordinates (PNG pixels or SVG units, y down; polyline units as given).
    pub at_source: [f64; 2],
    /// Distance from the nearest cell's edge, pitches.
    pub depth_pitch: f64,
}

impl Uncovered {
    /// The point of `target` that the discs of `coverage`, cells of a chain of `pitch` (world
    /// units), miss by most; `None` when they cover it all.
    pub fn of(coverage: &DiscCoverage, pitch: f64, target: &Target) -> Option<Self> {
        coverage.deepest_uncovered.map(|(at, depth)| Self {
            at_source: target.to_source(at),
            depth_pitch: depth / pitch,
        })
    }
}
