//! Shape error between a folded chain (cell centres, cell radius) and a target.
use super::error::ShapeError;

pub(super) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

pub(super) fn norm2(a: [f64; 2]) -> f64 {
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
pub(super) fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    point_segment_squared(p, a, b).sqrt()
}

/// The square of [`point_segment`]: what a nearest segment is found by, one root for all.
fn point_segment_squared(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = sub(b, a);
    let len2 = norm2(d);
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    };
    norm2(sub(p, [a[0] + t * d[0], a[1] + t * d[1]]))
}

/// A segment with its direction and length, for the rows of its capsule (the points within a
/// distance of it) again and again.
#[derive(Clone, Copy, Debug)]
pub(super) struct Capsule {
    pub a: [f64; 2],
    pub b: [f64; 2],
    /// Unit vector from a to b (zero when they coincide).
    u: [f64; 2],
    length: f64,
}

impl Capsule {
    pub fn new(a: [f64; 2], b: [f64; 2]) -> Capsule {
        let d = sub(b, a);
        let length = d[0].hypot(d[1]);
        let u = if length > 0.0 {
            [d[0] / length, d[1] / length]
        } else {
            [0.0, 0.0]
        };
        Capsule { a, b, u, length }
    }

    /// The x interval of the row at height `y` within `r` of the segment (the capsule, convex,
    /// meets a row in one interval: the union of the end discs' and the side strip's pieces),
    /// or `None` when the row passes beyond it.
    pub fn row_span(&self, y: f64, r: f64) -> Option<(f64, f64)> {
        let disc = |c: [f64; 2]| {
            let dy = y - c[1];
            (dy.abs() <= r).then(|| {
                let half = (r * r - dy * dy).max(0.0).sqrt();
                (c[0] - half, c[0] + half)
            })
        };
        let strip = (self.length > 0.0).then(|| {
            let (u, dy) = (self.u, y - self.a[1]);
            // |(x - ax) n.x + dy n.y| <= r for the normal n = (-u.y, u.x), and
            // 0 <= (x - ax) u.x + dy u.y <= length, as x ranges.
            let across = linear_range(-u[1], dy * u[0], (-r, r));
            let along = linear_range(u[0], dy * u[1], (0.0, self.length));
            let (lo, hi) = (across.0.max(along.0), across.1.min(along.1));
            (lo <= hi).then_some((self.a[0] + lo, self.a[0] + hi))
        });
        [disc(self.a), disc(self.b), strip.flatten()]
            .into_iter()
            .flatten()
            .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h)))
    }
}

/// The values of t for which `slope * t + offset` lies in `[lo, hi]`: an interval, all of the
/// line or none of it.
fn linear_range(slope: f64, offset: f64, (lo, hi): (f64, f64)) -> (f64, f64) {
    if slope == 0.0 {
        return if (lo..=hi).contains(&offset) {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
    }
    let (t0, t1) = ((lo - offset) / slope, (hi - offset) / slope);
    (t0.min(t1), t0.max(t1))
}

pub(super) fn segments(
    curves: &[Vec<[f64; 2]>],
) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    curves.iter().flat_map(|c| {
        let single = (c.len() == 1).then(|| (c[0], c[0]));
        c.windows(2).map(|w| (w[0], w[1])).chain(single)
    })
}

/// Distance from a point to the nearest point of the curves (the root of the least square:
/// the same number as the least root, since a correctly rounded root is monotone).
fn to_curves(p: [f64; 2], curves: &[Vec<[f64; 2]>]) -> f64 {
    segments(curves)
        .map(|(a, b)| point_segment_squared(p, a, b))
        .fold(f64::INFINITY, f64::min)
        .sqrt()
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
    let mut farthest = forward.fold((0.0, points[0]), farther);
    for (a, b) in segments(curves) {
        // No point of the segment is farther from the set than both its ends are from any one
        // point of it (that distance is convex along the segment): a segment this bound puts
        // nearer than the farthest so far cannot be farther, and is not walked.
        let bound = points
            .iter()
            .map(|&c| norm2(sub(a, c)).max(norm2(sub(b, c))))
            .fold(f64::INFINITY, f64::min)
            .sqrt();
        if bound < farthest.0 * (1.0 - HAUSDORFF_BOUND_SLACK) {
            continue;
        }
        farthest = farther(farthest, segment_to_points(a, b, points));
    }
    farthest
}

/// Relative slack on the bound that skips a segment in [`hausdorff_farthest`]: far above the
/// rounding of the walk's distances, so that a skipped segment could never have won.
const HAUSDORFF_BOUND_SLACK: f64 = 1e-12;

#[cfg(test)]
mod tests {
    use super::*;

    /// A capsule's row span holds every point of the row within its radius of the segment, and
    /// reaches no farther than rounding: checked densely along rows through segments of every
    /// direction, points included.
    #[test]
    fn a_capsule_row_span_is_its_points_within_reach() {
        let r = 0.7;
        let segments = [
            ([0.0, 0.0], [3.0, 0.0]),
            ([0.0, 0.0], [0.0, 2.0]),
            ([1.0, -1.0], [2.5, 1.7]),
            ([2.0, 1.0], [-1.0, 0.5]),
            ([0.5, 0.5], [0.5, 0.5]),
        ];
        for (a, b) in segments {
            let capsule = Capsule::new(a, b);
            for j in -40..=60 {
                let y = j as f64 * 0.05;
                let span = capsule.row_span(y, r);
                for i in -200..=300 {
                    let x = i as f64 * 0.02;
                    let d = point_segment([x, y], a, b);
                    match span {
                        Some((lo, hi)) if d <= r - 1e-9 => {
                            assert!(lo <= x && x <= hi, "{a:?}-{b:?} at ({x}, {y})")
                        }
                        Some((lo, hi)) if d > r + 1e-9 => {
                            assert!(x < lo || x > hi, "{a:?}-{b:?} at ({x}, {y})")
                        }
                        None => assert!(d > r - 1e-9, "{a:?}-{b:?} at ({x}, {y})"),
                        _ => {}
                    }
                }
            }
        }
    }
}
