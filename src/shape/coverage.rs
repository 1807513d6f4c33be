//! How the cells of a folded chain cover a target region: the IoU of their discs (what the fold
//! table's predictions and the layouts' ceilings have) or of their membranes (what a simulated
//! fold has), counted on the target's pixels.
use std::ops::RangeInclusive;

use super::mask::{Frame, Mask, RowCounts};
use super::metrics::{norm2, point_segment, segments, sub, Capsule};
use super::target::{Region, Target};

/// Samples per cell radius when a polyline target's region (the band a chain of that radius
/// covers) has to be rasterized for IoU.
const POLYLINE_IOU_SAMPLES_PER_RADIUS: f64 = 8.0;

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
    let discs = Discs { centres, radius: r };
    if find_uncovered {
        return grid.sampled_coverage(&discs, r, Some(&discs));
    }
    DiscCoverage {
        iou: grid.iou(&discs, r, target),
        deepest_uncovered: None,
    }
}

/// Intersection over union of the union of cell membranes (closed polygons of their bodies'
/// outer edges, target units) with the target region, sampled as [`iou_discs`] samples it; a
/// polyline target's region is the band of half-width `band_radius` around it.
pub fn membrane_iou(membranes: &[Vec<[f64; 2]>], band_radius: f64, target: &Target) -> f64 {
    let vertices: Vec<[f64; 2]> = membranes.iter().flatten().copied().collect();
    let r = band_radius.max(0.0);
    let grid = SampleGrid::new(&vertices, r, target);
    grid.iou(&Membranes(membranes), r, target)
}

/// The cells of a chain as a coverage counts them: row by row of its sample grid.
trait CellRows {
    /// Appends to `runs` the grid's runs of samples (first and last column) of row `y` that lie
    /// in a cell, one or more per cell the row crosses, in any order.
    fn runs(&self, grid: &SampleGrid, y: f64, runs: &mut Vec<(i64, i64)>);
}

/// Discs of a common radius.
struct Discs<'a> {
    centres: &'a [[f64; 2]],
    radius: f64,
}

impl CellRows for Discs<'_> {
    fn runs(&self, grid: &SampleGrid, y: f64, runs: &mut Vec<(i64, i64)>) {
        runs.extend(
            self.centres
                .iter()
                .filter_map(|&c| grid.disc_run(y, c, self.radius)),
        );
    }
}

impl Discs<'_> {
    /// How far `p` lies outside the nearest disc.
    fn distance_outside(&self, p: [f64; 2]) -> f64 {
        let nearest2 = self
            .centres
            .iter()
            .map(|&c| norm2(sub(p, c)))
            .fold(f64::INFINITY, f64::min);
        nearest2.sqrt() - self.radius
    }
}

/// Closed polygons, each filled by the even-odd rule.
struct Membranes<'a>(&'a [Vec<[f64; 2]>]);

impl CellRows for Membranes<'_> {
    fn runs(&self, grid: &SampleGrid, y: f64, runs: &mut Vec<(i64, i64)>) {
        let mut crossings = Vec::new();
        for polygon in self.0 {
            crossings.clear();
            let edges = polygon.iter().zip(polygon.iter().cycle().skip(1));
            for (a, b) in edges {
                if (a[1] <= y) != (b[1] <= y) {
                    crossings.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
                }
            }
            crossings.sort_unstable_by(f64::total_cmp);
            runs.extend(
                crossings
                    .chunks_exact(2)
                    .filter_map(|span| grid.span_run(span[0], span[1])),
            );
        }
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
        segments: Vec<Capsule>,
    },
}

/// The segments of a band that can reach each row, rows taken in increasing `y`: those whose
/// y range, widened by `reach`, holds the row (an active list over segments sorted by their
/// lowest point, so that a row costs its own segments, not all of them).
struct BandRows {
    reach: f64,
    /// Segment indices by increasing lowest y.
    by_low: Vec<usize>,
    next: usize,
    active: Vec<usize>,
}

impl BandRows {
    fn new(region: &SampledRegion, reach: f64) -> BandRows {
        let mut by_low: Vec<usize> = Vec::new();
        if let SampledRegion::Band { segments } = region {
            by_low = (0..segments.len()).collect();
            by_low.sort_by(|&s, &t| low(&segments[s]).total_cmp(&low(&segments[t])));
        }
        BandRows {
            reach,
            by_low,
            next: 0,
            active: Vec::new(),
        }
    }

    /// The segments that can reach row `y`.
    fn at(&mut self, y: f64, segments: &[Capsule]) -> &[usize] {
        while let Some(&s) = self.by_low.get(self.next) {
            if low(&segments[s]) - self.reach > y {
                break;
            }
            self.active.push(s);
            self.next += 1;
        }
        let reach = self.reach;
        self.active
            .retain(|&s| segments[s].a[1].max(segments[s].b[1]) + reach >= y);
        &self.active
    }
}

/// A segment's lowest y.
fn low(segment: &Capsule) -> f64 {
    segment.a[1].min(segment.b[1])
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
                        segments: segments(&curves).map(|(a, b)| Capsule::new(a, b)).collect(),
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

    /// The IoU of `cells`, the region's band (of a polyline target) of half-width `r`: counted by
    /// runs on a raster target's row counts, sample by sample otherwise.
    fn iou(&self, cells: &impl CellRows, r: f64, target: &Target) -> f64 {
        match (&self.region, target.row_counts()) {
            (SampledRegion::Mask { frame, .. }, Some(counts)) => {
                self.raster_iou(cells, (frame, counts))
            }
            _ => self.sampled_coverage(cells, r, None).iou,
        }
    }

    /// The IoU of `cells` on a raster: the samples of every row inside a cell are runs, whose
    /// union's target pixels the raster's `counts` give at once; every target pixel lies inside
    /// the grid.
    fn raster_iou(&self, cells: &impl CellRows, (frame, counts): (&Frame, &RowCounts)) -> f64 {
        let (mut both, mut in_discs) = (0u64, 0u64);
        let mut runs = Vec::new();
        for j in self.rows.clone() {
            let y = self.origin[1] + j as f64 * self.step;
            runs.clear();
            cells.runs(self, y, &mut runs);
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

    /// The columns of the samples of row `y` from `x0` to `x1`, if any.
    fn span_run(&self, x0: f64, x1: f64) -> Option<(i64, i64)> {
        let lo = ((x0 - self.origin[0]) / self.step).ceil() as i64;
        let hi = ((x1 - self.origin[0]) / self.step).floor() as i64;
        let (lo, hi) = (lo.max(*self.columns.start()), hi.min(*self.columns.end()));
        (lo <= hi).then_some((lo, hi))
    }

    /// Marks the samples of row `y` that lie in a cell, and counts them.
    fn mark_cells(
        &self,
        y: f64,
        cells: &impl CellRows,
        runs: &mut Vec<(i64, i64)>,
        marks: &mut [bool],
    ) -> u64 {
        marks.fill(false);
        runs.clear();
        cells.runs(self, y, runs);
        let mut count = 0;
        for &(lo, hi) in runs.iter() {
            for i in lo..=hi {
                let k = (i - self.columns.start()) as usize;
                count += u64::from(!marks[k]);
                marks[k] = true;
            }
        }
        count
    }

    /// The coverage of `cells` sample by sample, the region's band (of a polyline target) of
    /// half-width `r`; with `deepest_of`, the region's sample farthest outside those discs.
    fn sampled_coverage(
        &self,
        cells: &impl CellRows,
        r: f64,
        deepest_of: Option<&Discs>,
    ) -> DiscCoverage {
        let width = (self.columns.end() - self.columns.start() + 1) as usize;
        let (mut in_cells, mut in_region) = (vec![false; width], vec![false; width]);
        let mut runs = Vec::new();
        let mut band = BandRows::new(&self.region, r + self.step);
        let (mut both, mut in_target_count, mut in_cells_count) = (0u64, 0u64, 0u64);
        let mut deepest: Option<([f64; 2], f64)> = None;
        for j in self.rows.clone() {
            let y = self.origin[1] + j as f64 * self.step;
            in_cells_count += self.mark_cells(y, cells, &mut runs, &mut in_cells);
            self.mark_region(y, r, &mut band, &mut in_region);
            for (k, i) in self.columns.clone().enumerate() {
                if !in_region[k] {
                    continue;
                }
                let p = [self.origin[0] + i as f64 * self.step, y];
                in_target_count += 1;
                both += u64::from(in_cells[k]);
                if let Some(discs) = deepest_of.filter(|_| !in_cells[k]) {
                    let depth = discs.distance_outside(p);
                    if deepest.is_none_or(|(_, d)| depth > d) {
                        deepest = Some((p, depth));
                    }
                }
            }
        }
        let either = in_target_count + in_cells_count - both;
        DiscCoverage {
            iou: if either == 0 {
                0.0
            } else {
                both as f64 / either as f64
            },
            deepest_uncovered: deepest,
        }
    }

    /// Marks the samples of row `y` (rows taken in increasing `y`) that lie in the region: a
    /// raster's pixels; for a band of half-width `r`, the samples within `r` of a segment.
    /// Each segment is tried only on the samples around its own span of the row.
    fn mark_region(&self, y: f64, r: f64, band: &mut BandRows, marks: &mut [bool]) {
        let segments = match &self.region {
            SampledRegion::Mask { mask, frame } => {
                for (k, i) in self.columns.clone().enumerate() {
                    let (c, row) = frame.pixel_of([self.origin[0] + i as f64 * self.step, y]);
                    marks[k] = mask.get_signed(c, row);
                }
                return;
            }
            SampledRegion::Band { segments } => segments,
        };
        marks.fill(false);
        for &s in band.at(y, segments) {
            let capsule = &segments[s];
            let (a, b) = (capsule.a, capsule.b);
            // The spans are computed, the distance test is what counts: samples well inside
            // the capsule shrunk by more than the test's rounding are in, samples near the
            // capsule's edge are tested.
            let magnitude = [a[0], a[1], b[0], b[1], y]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let rounding = 1e-6 * r + 1e-12 * magnitude;
            let Some(outer) = capsule.row_span(y, r + rounding) else {
                continue;
            };
            let mut sure = None;
            for i in self.columns_near(outer.0 - self.step, outer.1 + self.step) {
                let k = (i - self.columns.start()) as usize;
                if marks[k] {
                    continue;
                }
                let (lo, hi) = *sure.get_or_insert_with(|| {
                    capsule
                        .row_span(y, r - rounding)
                        .map_or((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi)| {
                            (lo + self.step, hi - self.step)
                        })
                });
                let x = self.origin[0] + i as f64 * self.step;
                marks[k] = (lo..=hi).contains(&x) || point_segment([x, y], a, b) <= r;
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
