//! Layouts: the target resampled into a given number of cells, and chains of centres fitted onto
//! them. Shared by the search, which fits the fold table's predictions, and the verification,
//! which fits simulated folds.
use serde::Serialize;

use crate::shape::{
    disc_coverage, hausdorff, hausdorff_farthest, similarity_align, turning_angles, DiscCoverage,
    Target,
};

use super::DesignError;
use crate::characterize::FoldModel;

/// The target resampled into a given number of cells, for chains of a given magnet force.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Target cell centres, target units.
    pub points: Vec<[f64; 2]>,
    /// Distance between consecutive target centres, target units.
    pub pitch: f64,
    /// Turning wanted at every cell, degrees (0 at the two ends).
    pub required_deg: Vec<f64>,
    /// How much of the chain path was left uncovered at its start and end, pitches.
    pub trim_pitches: [f64; 2],
    /// Force between two connectors in contact of the chains designed on it, N.
    pub magnet_force_n: f64,
}

/// Path trims (start, end; pitches) tried for every number of cells: they shift the cells along
/// the path, so that each corner falls once on a cell and once between two. A cell turns the
/// chain either by about 0 deg or by 45 to 80 deg, so which of the two a corner needs matters.
pub const LAYOUT_TRIMS: [[f64; 2]; 4] = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.5], [0.25, 0.25]];

impl Layout {
    pub fn new(
        target: &Target,
        cells: usize,
        trim_pitches: [f64; 2],
        magnet_force_n: f64,
    ) -> Result<Self, DesignError> {
        let (mut points, pitch) = target.chain_points_n_trimmed(cells, trim_pitches)?;
        trim_revisited_ends(&mut points, pitch);
        let mut required_deg = vec![0.0; points.len()];
        for (slot, t) in required_deg[1..]
            .iter_mut()
            .zip(turning_angles(&points, false))
        {
            *slot = t.to_degrees();
        }
        Ok(Self {
            points,
            pitch,
            required_deg,
            trim_pitches,
            magnet_force_n,
        })
    }

    pub fn cells(&self) -> usize {
        self.points.len()
    }

    /// The layout's points taken as a chain folded exactly onto them, with cells `radius_pitch`
    /// pitches in radius (the best of the range's ends and middle): what the search and the
    /// verification fit every fold against, so no fold of this layout scores much better.
    pub fn ceiling(
        &self,
        target: &Target,
        centreline: &[Vec<[f64; 2]>],
        radius_pitch: (f64, f64),
    ) -> LayoutCeiling {
        let (lo, hi) = radius_pitch;
        let radii = [lo, 0.5 * (lo + hi), hi]
            .map(|r| (r, disc_coverage(&self.points, r * self.pitch, target, true)));
        let (radius_pitch, coverage) = most_covering(radii, |(_, c)| c.iou).expect("three radii");
        LayoutCeiling {
            cells: self.cells(),
            trim_pitches: self.trim_pitches,
            radius_pitch,
            iou: coverage.iou,
            hausdorff_pitch: hausdorff(&self.points, centreline) / self.pitch,
            deepest_uncovered: Uncovered::of(&coverage, self.pitch, target),
        }
    }
}

/// The ceiling of every layout ([`Layout::ceiling`]), its cells as large against their pitch as
/// the fold table's folds at the layout's magnet force pack them, and as small.
pub fn layout_ceilings(
    layouts: &[Layout],
    model: &FoldModel,
    target: &Target,
    centreline: &[Vec<[f64; 2]>],
) -> Result<Vec<LayoutCeiling>, DesignError> {
    let cell_radius_m = model.table().generated_with.sim.cell_outer_radius();
    layouts
        .iter()
        .map(|l| {
            let (shortest_m, longest_m) = model.pitch_range_m(l.magnet_force_n)?;
            let radius_pitch = (cell_radius_m / longest_m, cell_radius_m / shortest_m);
            Ok(l.ceiling(target, centreline, radius_pitch))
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
    /// Cell radius of the best coverage, pitches.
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

/// Drops chain ends that come back onto the chain (a path that ends, or starts, at a junction it
/// passes again, like the P's bowl closing on its stem): two cells cannot share a place.
fn trim_revisited_ends(points: &mut Vec<[f64; 2]>, pitch: f64) {
    let crowded = |points: &[[f64; 2]], i: usize| {
        points.iter().enumerate().any(|(j, q)| {
            i.abs_diff(j) > 1
                && ((points[i][0] - q[0]).powi(2) + (points[i][1] - q[1]).powi(2)).sqrt()
                    < 0.75 * pitch
        })
    };
    while points.len() > 3 && crowded(points, points.len() - 1) {
        points.pop();
    }
    while points.len() > 3 && crowded(points, 0) {
        points.remove(0);
    }
}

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

/// Moves and scales centres (in target units, y up; by a factor within `scale_range`) onto the
/// layout's points and measures them: index-wise RMSD to the layout, Hausdorff distance to the
/// target's `centreline`, IoU of their discs with the target region, and with `find_uncovered`
/// the target's point farthest outside them.
pub fn fit_to_layout(
    world: &[[f64; 2]],
    cell_radius_world: f64,
    scale_range: (f64, f64),
    layout: &Layout,
    (centreline, target): (&[Vec<[f64; 2]>], &Target),
    find_uncovered: bool,
) -> Result<LayoutFit, DesignError> {
    let (aligned, scale_factor) = similarity_align(world, &layout.points, scale_range)?;
    let cell_radius = cell_radius_world * scale_factor;
    let (hausdorff, hausdorff_farthest) = hausdorff_farthest(&aligned, centreline);
    let sq: f64 = aligned
        .iter()
        .zip(&layout.points)
        .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
        .sum();
    let coverage = disc_coverage(&aligned, cell_radius, target, find_uncovered);
    Ok(LayoutFit {
        rmsd_pitch: (sq / aligned.len() as f64).sqrt() / layout.pitch,
        hausdorff_pitch: hausdorff / layout.pitch,
        hausdorff_farthest,
        iou: coverage.iou,
        deepest_uncovered: Uncovered::of(&coverage, layout.pitch, target),
        aligned,
        scale_factor,
        cell_radius,
    })
}
