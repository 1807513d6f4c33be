//! Shape error between a folded chain (cell centres, cell radius) and a target.
use std::ops::RangeInclusive;

use super::error::ShapeError;
use super::mask::{Frame, Mask, RowCounts};
use super::target::{Region, Target};

/// Samples per cell radius when a polyline target's region (the band a chain of that radius
/// covers) has to be rasterized for IoU.
const POLYLINE_IOU_SAMPLES_PER_RADIUS: f64 = 8.0;

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm2(a: [f64; 2]) -> f64 {
    a[0] * a[0] + a[1] * a[1]
}

pub(crate) fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len() as f64;
    points
        .iter()
        .fold([0.0, 0.0], |acc, p| [acc[0] + p[0] / n, acc[1] + p[1] / n])
}

/// A rotation about `from` followed by a move of `from` onto `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMotion {
    pub angle: f64,
    pub from: [f64; 2],
    pub to: [f64; 2],
}

impl RigidMotion {
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        let p = sub(p, self.from);
        [
            c * p[0] - s * p[1] + self.to[0],
            s * p[0] + c * p[1] + self.to[1],
        ]
    }
}

/// The rigid motion (rotation and translation, no scaling, no mirroring) that brings `a`
/// closest to `b` index by index, in the least-squares sense (Kabsch in 2-D, where the optimal
/// angle has a closed form).
pub fn kabsch(a: &[[f64; 2]], b: &[[f64; 2]]) -> Result<RigidMotion, ShapeError> {
    if a.len() != b.len() || a.is_empty() {
        return Err(ShapeError::InvalidInput(format!(
            "alignment needs two equally long, non-empty point lists (got {} and {})",
            a.len(),
            b.len()
        )));
    }
    let (ca, cb) = (centroid(a), centroid(b));
    let (mut dot, mut cross) = (0.0, 0.0);
    for (&p, &q) in a.iter().zip(b) {
        let (p, q) = (sub(p, ca), sub(q, cb));
        dot += p[0] * q[0] + p[1] * q[1];
        cross += p[0] * q[1] - p[1] * q[0];
    }
    Ok(RigidMotion {
        angle: cross.atan2(dot),
        from: ca,
        to: cb,
    })
}

/// `a` moved by [`kabsch`]`(a, b)`.
pub fn kabsch_align(a: &[[f64; 2]], b: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, ShapeError> {
    let motion = kabsch(a, b)?;
    Ok(a.iter().map(|&p| motion.apply(p)).collect())
}

/// `a` scaled about its centroid and moved by [`kabsch`]`(a, b)` to lie closest to `b` index by
/// index (Umeyama's similarity fit; the optimal rotation does not depend on the scale), with the
/// scale clamped to `scale_range`. Returns the aligned points and the scale.
pub fn similarity_align(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    scale_range: (f64, f64),
) -> Result<(Vec<[f64; 2]>, f64), ShapeError> {
    let motion = kabsch(a, b)?;
    let turned = RigidMotion {
        to: [0.0, 0.0],
        ..motion
    };
    let cb = centroid(b);
    let (mut along, mut spread) = (0.0, 0.0);
    for (&p, &q) in a.iter().zip(b) {
        let (p, q) = (turned.apply(p), sub(q, cb));
        along += p[0] * q[0] + p[1] * q[1];
        spread += norm2(p);
    }
    let scale = if spread > 0.0 { along / spread } else { 1.0 }.clamp(scale_range.0, scale_range.1);
    let aligned = a
        .iter()
        .map(|&p| {
            let p = turned.apply(p);
            [cb[0] + scale * p[0], cb[1] + scale * p[1]]
        })
        .collect();
    Ok((aligned, scale))
}

/// Root-mean-square distance between `a[i]` and `b[i]` after the rigid motion of `a` that
/// minimizes it ([`kabsch_align`]). Same units as the input; divide by the pitch to report it in
/// pitches.
pub fn procrustes_rmsd(a: &[[f64; 2]], b: &[[f64; 2]]) -> Result<f64, ShapeError> {
    let aligned = kabsch_align(a, b)?;
    let sum: f64 = aligned.iter().zip(b).map(|(&p, &q)| norm2(sub(p, q))).sum();
    Ok((sum / a.len() as f64).sqrt())
}

/// Distance from point p to segment a-b.
fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = sub(b, a);
    let len2 = norm2(d);
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    };
    norm2(sub(p, [a[0] + t * d[0], a[1] + t * d[1]])).sqrt()
}

fn segments(curves: &[Vec<[f64; 2]>]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    curves.iter().flat_map(|c| {
        let single = (c.len() == 1).then(|| (c[0], c[0]));
        c.windows(2).map(|w| (w[0], w[1])).chain(single)
    })
}

/// Distance from a point to the nearest point of the curves.
fn to_curves(p: [f64; 2], curves: &[Vec<[f64; 2]>]) -> f64 {
    segments(curves)
        .map(|(a, b)| point_segment(p, a, b))
        .fold(f64::INFINITY, f64::min)
}

/// Farthest any point of segment a-b is from its nearest point in `points`, and that point of
/// the segment. The distance to one fixed point is convex along the segment, so the maximum
/// sits at an end or where the nearest point changes; walk the segment from one change to the
/// next.
fn segment_to_points(a: [f64; 2], b: [f64; 2], points: &[[f64; 2]]) -> (f64, [f64; 2]) {
    let d = sub(b, a);
    let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1]];
    let nearest = |p: [f64; 2]| {
        (0..points.len())
            .min_by(|&i, &j| norm2(sub(p, points[i])).total_cmp(&norm2(sub(p, points[j]))))
            .expect("non-empty points")
    };
    let (mut t, mut best) = (0.0f64, (0.0f64, a));
    let mut current = nearest(a);
    let apart = |p: [f64; 2], q: [f64; 2]| (norm2(sub(p, q)).sqrt(), p);
    // Each step moves to a point strictly closer along the segment, so at most n steps.
    for _ in 0..=points.len() {
        best = farther(best, apart(at(t), points[current]));
        let c = points[current];
        let switch = points
            .iter()
            .enumerate()
            .filter_map(|(j, &q)| {
                let toward = 2.0 * (d[0] * (q[0] - c[0]) + d[1] * (q[1] - c[1]));
                if toward <= 0.0 {
                    return None;
                }
                // |P(s) - c|^2 = |P(s) - q|^2 is linear in s.
                let s = (norm2(q) - norm2(c) - 2.0 * (a[0] * (q[0] - c[0]) + a[1] * (q[1] - c[1])))
                    / toward;
                (s > t && s < 1.0).then_some((s, j))
            })
            .min_by(|x, y| x.0.total_cmp(&y.0));
        match switch {
            Some((s, j)) => (t, current) = (s, j),
            None => break,
        }
    }
    farther(best, apart(b, points[nearest(b)]))
}

/// The larger of two (distance, point) pairs; the first on a tie.
fn farther(a: (f64, [f64; 2]), b: (f64, [f64; 2])) -> (f64, [f64; 2]) {
    if b.0 > a.0 {
        b
    } else {
        a
    }
}

/// Symmetric Hausdorff distance between a point set (cell centres) and curves (a target
/// centreline: polylines; a single-point polyline is a point). Exact, not sampled. Same units
/// as the input. Returns infinity if either side is empty.
pub fn hausdorff(points: &[[f64; 2]], curves: &[Vec<[f64; 2]>]) -> f64 {
    hausdorff_farthest(points, curves).0
}

/// [`hausdorff`], with the point where the distance is attained: a point of the curves that far
/// from every point of the set, or a point of the set that far from the curves. With either side
/// empty, the distance is infinite and the point is the first of the other side (or the origin).
pub fn hausdorff_farthest(points: &[[f64; 2]], curves: &[Vec<[f64; 2]>]) -> (f64, [f64; 2]) {
    let Some((first, _)) = segments(curves).next() else {
        return (f64::INFINITY, points.first().copied().unwrap_or([0.0; 2]));
    };
    if points.is_empty() {
        return (f64::INFINITY, first);
    }
    let forward = points.iter().map(|&p| (to_curves(p, curves), p));
    let backward = segments(curves).map(|(a, b)| segment_to_points(a, b, points));
    forward.chain(backward).fold((0.0, points[0]), farther)
}

/// Intersection over union of the union of discs (centres, common radius) with the target
/// region, measured on a grid: the target's own pixels for a raster target; for a polyline
/// target, whose region is the band of half-width `radius` around it, a grid of radius/8.
pub fn iou_discs(centres: &[[f64; 2]], radius: f64, target: &Target) -> f64 {
    disc_coverage(centres, radius, target, false).iou
}

/// How a union of discs covers a target region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscCoverage {
    /// Intersection over union of the discs with the region ([`iou_discs`]).
    pub iou: f64,
    /// The point of the region farthest from every disc, and how far it lies outside the
    /// nearest disc (same units as the input); `None` when the discs cover the whole region.
    pub deepest_uncovered: Option<([f64; 2], f64)>,
}

/// [`iou_discs`], with (when `find_uncovered`) the region's point that the discs miss by most:
/// where a chain of these cells leaves the target most visibly uncovered. Without it the walk
/// stops at the first disc covering a point (the search measures IoU many thousand times).
pub fn disc_coverage(
    centres: &[[f64; 2]],
    radius: f64,
    target: &Target,
    find_uncovered: bool,
) -> DiscCoverage {
    let r = radius.max(0.0);
    let grid = SampleGrid::new(centres, r, target);
    if let (SampledRegion::Mask { frame, .. }, Some(counts), false) =
        (&grid.region, target.row_counts(), find_uncovered)
    {
        return DiscCoverage {
            iou: grid.raster_iou(centres, r, (frame, counts)),
            deepest_uncovered: None,
        };
    }
    let width = (grid.columns.end() - grid.columns.start() + 1) as usize;
    let (mut in_discs, mut candidates) = (vec![false; width], vec![false; width]);
    let mut near = Vec::new();
    let (mut both, mut in_target_count, mut in_discs_count) = (0u64, 0u64, 0u64);
    let mut deepest: Option<([f64; 2], f64)> = None;
    for j in grid.rows.clone() {
        let y = grid.origin[1] + j as f64 * grid.step;
        in_discs_count += grid.mark_discs(y, centres, r, &mut in_discs);
        grid.mark_region_candidates(y, r, &mut candidates, &mut near);
        for (k, i) in grid.columns.clone().enumerate() {
            if !candidates[k] {
                continue;
            }
            let p = [grid.origin[0] + i as f64 * grid.step, y];
            let in_target = grid.region.contains(p, r, &near);
            in_target_count += u64::from(in_target);
            both += u64::from(in_target && in_discs[k]);
            if find_uncovered && in_target && !in_discs[k] {
                let nearest2 = centres
                    .iter()
                    .map(|&c| norm2(sub(p, c)))
                    .fold(f64::INFINITY, f64::min);
                let depth = nearest2.sqrt() - r;
                if deepest.is_none_or(|(_, d)| depth > d) {
                    deepest = Some((p, depth));
                }
            }
        }
    }
    let either = in_target_count + in_discs_count - both;
    DiscCoverage {
        iou: if either == 0 {
            0.0
        } else {
            both as f64 / either as f64
        },
        deepest_uncovered: deepest,
    }
}

/// The region of a target as [`disc_coverage`] samples it.
enum SampledRegion<'a> {
    Mask {
        mask: &'a Mask,
        frame: &'a Frame,
    },
    /// The band of half-width `radius` around the curve's segments.
    Band {
        segments: Vec<([f64; 2], [f64; 2])>,
    },
}

impl SampledRegion<'_> {
    /// Whether `p` is in the region; for a band, `near` lists the segments that can reach the
    /// row of `p` ([`SampleGrid::mark_region_candidates`]).
    fn contains(&self, p: [f64; 2], radius: f64, near: &[usize]) -> bool {
        match self {
            SampledRegion::Mask { mask, frame } => {
                let (c, r) = frame.pixel_of(p);
                mask.get_signed(c, r)
            }
            SampledRegion::Band { segments } => near.iter().any(|&s| {
                let (a, b) = segments[s];
                point_segment(p, a, b) <= radius
            }),
        }
    }
}

/// The sample points of [`disc_coverage`]: raster targets at their pixels' centres, polyline
/// targets on a grid of radius / 8 anchored at their first point; rows and columns cover the
/// target and every disc with a sample to spare.
struct SampleGrid<'a> {
    origin: [f64; 2],
    step: f64,
    rows: RangeInclusive<i64>,
    columns: RangeInclusive<i64>,
    region: SampledRegion<'a>,
}

impl<'a> SampleGrid<'a> {
    fn new(centres: &[[f64; 2]], r: f64, target: &'a Target) -> Self {
        let (origin, step, region) = match target.region() {
            Region::Mask { mask, frame } => (
                frame.pixel_centre(0.0, 0.0),
                frame.pixel_size,
                SampledRegion::Mask { mask, frame },
            ),
            Region::Polyline { points, closed } => {
                let mut curve = points.clone();
                if *closed {
                    curve.push(points[0]);
                }
                let curves = [curve];
                (
                    points[0],
                    r / POLYLINE_IOU_SAMPLES_PER_RADIUS,
                    SampledRegion::Band {
                        segments: segments(&curves).collect(),
                    },
                )
            }
        };
        let [[tx0, ty0], [tx1, ty1]] = target.bbox();
        let (x0, y0, x1, y1) = centres
            .iter()
            .fold((tx0, ty0, tx1, ty1), |(a, b, c, d), p| {
                (
                    a.min(p[0] - r),
                    b.min(p[1] - r),
                    c.max(p[0] + r),
                    d.max(p[1] + r),
                )
            });
        let mut grid = Self {
            origin,
            step,
            rows: 0..=0,
            columns: 0..=0,
            region,
        };
        grid.columns = grid.column(x0) - 1..=grid.column(x1) + 1;
        grid.rows = grid.row(y0) - 1..=grid.row(y1) + 1;
        grid
    }

    fn column(&self, x: f64) -> i64 {
        ((x - self.origin[0]) / self.step).floor() as i64
    }

    fn row(&self, y: f64) -> i64 {
        ((y - self.origin[1]) / self.step).floor() as i64
    }

    /// [`disc_coverage`]'s IoU on a raster: the samples of every row within `r` of a centre are
    /// runs, one per disc (by the same test at every sample), whose union's target pixels the
    /// raster's `counts` give at once; every target pixel lies inside the grid.
    fn raster_iou(
        &self,
        centres: &[[f64; 2]],
        r: f64,
        (frame, counts): (&Frame, &RowCounts),
    ) -> f64 {
        let (mut both, mut in_discs) = (0u64, 0u64);
        let mut runs = Vec::with_capacity(centres.len());
        for j in self.rows.clone() {
            let y = self.origin[1] + j as f64 * self.step;
            runs.clear();
            runs.extend(centres.iter().filter_map(|&c| self.disc_run(y, c, r)));
            runs.sort_unstable();
            let mut merged: Option<(i64, i64)> = None;
            let row = frame.pixel_of([self.origin[0], y]).1;
            let mut close = |(lo, hi): (i64, i64)| {
                in_discs += (hi - lo + 1) as u64;
                let pixel = |i: i64| frame.pixel_of([self.origin[0] + i as f64 * self.step, y]).0;
                both += counts.count(row, (pixel(lo), pixel(hi)));
            };
            for &(lo, hi) in &runs {
                merged = match merged {
                    Some((a, b)) if lo <= b + 1 => Some((a, b.max(hi))),
                    Some(run) => {
                        close(run);
                        Some((lo, hi))
                    }
                    None => Some((lo, hi)),
                };
            }
            if let Some(run) = merged {
                close(run);
            }
        }
        let either = counts.total() + in_discs - both;
        if either == 0 {
            0.0
        } else {
            both as f64 / either as f64
        }
    }

    /// The first and last column of row `y` within `r` of `c`, if any: every sample between is
    /// within `r` too (a disc meets a row in one interval, and the test is monotone along it).
    /// Only the columns near the disc are tried: the rest of the row is far from it.
    fn disc_run(&self, y: f64, c: [f64; 2], r: f64) -> Option<(i64, i64)> {
        let dy = y - c[1];
        if dy * dy > r * r {
            return None;
        }
        let half = (r * r - dy * dy).sqrt();
        let inside = |i: &i64| {
            let p = [self.origin[0] + *i as f64 * self.step, y];
            norm2(sub(p, c)) <= r * r
        };
        let mut span = self.columns_near(c[0] - half, c[0] + half);
        let lo = span.find(inside)?;
        let hi = span.rev().find(inside).unwrap_or(lo);
        Some((lo, hi))
    }

    /// Marks the samples of row `y` that lie within `r` of a centre, each disc's run
    /// ([`Self::disc_run`]), and counts them.
    fn mark_discs(&self, y: f64, centres: &[[f64; 2]], r: f64, marks: &mut [bool]) -> u64 {
        marks.fill(false);
        let mut count = 0;
        for (lo, hi) in centres.iter().filter_map(|&c| self.disc_run(y, c, r)) {
            for i in lo..=hi {
                let k = (i - self.columns.start()) as usize;
                count += u64::from(!marks[k]);
                marks[k] = true;
            }
        }
        count
    }

    /// Marks the samples of row `y` where the region may be: every sample of a raster; for a
    /// band, the samples within `r` of a segment's box, whose segments go to `near`.
    fn mark_region_candidates(&self, y: f64, r: f64, marks: &mut [bool], near: &mut Vec<usize>) {
        let SampledRegion::Band { segments } = &self.region else {
            marks.fill(true);
            return;
        };
        marks.fill(false);
        near.clear();
        let reach = r + self.step;
        for (s, (a, b)) in segments.iter().enumerate() {
            if y < a[1].min(b[1]) - reach || y > a[1].max(b[1]) + reach {
                continue;
            }
            near.push(s);
            for i in self.columns_near(a[0].min(b[0]) - r, a[0].max(b[0]) + r) {
                marks[(i - self.columns.start()) as usize] = true;
            }
        }
    }

    /// The grid's columns from a sample before `x0` to one after `x1`.
    fn columns_near(&self, x0: f64, x1: f64) -> RangeInclusive<i64> {
        let lo = (self.column(x0) - 1).max(*self.columns.start());
        let hi = (self.column(x1) + 1).min(*self.columns.end());
        lo..=hi
    }
}
