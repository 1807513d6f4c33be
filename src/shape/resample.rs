//! Resampling paths into cell centres one pitch apart, measured as chord length: each next
//! centre is where a circle of radius `pitch` around the current one first cuts the path.
use super::error::ShapeError;

/// Bisection steps for [`resample_n`]: enough to pin the pitch to ~1e-15 of the path length.
const PITCH_BISECTION_STEPS: usize = 60;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Arc length of a polyline (including the closing segment when `closed`).
pub fn path_length(points: &[[f64; 2]], closed: bool) -> f64 {
    // A fold from +0, since an empty f64 sum is -0, which prints as "-0.00".
    let open = points.windows(2).fold(0.0, |sum, w| sum + dist(w[0], w[1]));
    match (closed, points.first(), points.last()) {
        (true, Some(&a), Some(&b)) => open + dist(b, a),
        _ => open,
    }
}

/// The polyline as an explicit open walk: a closed path ends back at its first point.
fn as_walk(points: &[[f64; 2]], closed: bool) -> Vec<[f64; 2]> {
    let mut walk = points.to_vec();
    if closed && !points.is_empty() {
        walk.push(points[0]);
    }
    walk
}

/// The point at arc length `s` along an open polyline (clamped to its ends).
fn point_at(points: &[[f64; 2]], s: f64) -> [f64; 2] {
    let mut walked = 0.0;
    for w in points.windows(2) {
        let len = dist(w[0], w[1]);
        if walked + len >= s && len > 0.0 {
            let u = ((s - walked) / len).clamp(0.0, 1.0);
            return [
                w[0][0] + u * (w[1][0] - w[0][0]),
                w[0][1] + u * (w[1][1] - w[0][1]),
            ];
        }
        walked += len;
    }
    points.last().copied().unwrap_or([0.0, 0.0])
}

/// The open polyline with arc length `start` cut off its beginning and `end` off its end; a
/// single point when nothing is left.
pub fn trim_ends(points: &[[f64; 2]], start: f64, end: f64) -> Vec<[f64; 2]> {
    let total = path_length(points, false);
    let (a, b) = (start.clamp(0.0, total), (total - end).clamp(0.0, total));
    if b <= a {
        return vec![point_at(points, a)];
    }
    let mut out = vec![point_at(points, a)];
    let mut walked = 0.0;
    for w in points.windows(2) {
        walked += dist(w[0], w[1]);
        if walked > a && walked < b {
            out.push(w[1]);
        }
    }
    out.push(point_at(points, b));
    out
}

/// Chord walk along an open polyline from its first point, stopping after `max_points`
/// points or when the circle around the last point no longer cuts the rest of the path.
fn chord_walk(walk: &[[f64; 2]], pitch: f64, max_points: usize) -> Vec<[f64; 2]> {
    let Some(&start) = walk.first() else {
        return Vec::new();
    };
    let mut out = vec![start];
    let (mut seg, mut t) = (0usize, 0.0f64);
    while out.len() < max_points {
        let centre = *out.last().expect("non-empty");
        let mut hit = None;
        for s in seg..walk.len().saturating_sub(1) {
            let t_min = if s == seg { t } else { 0.0 };
            if let Some(u) = circle_cut(walk[s], walk[s + 1], centre, pitch, t_min) {
                hit = Some((s, u));
                break;
            }
        }
        let Some((s, u)) = hit else {
            break;
        };
        let (a, b) = (walk[s], walk[s + 1]);
        out.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
        (seg, t) = (s, u);
    }
    out
}

/// Smallest parameter u in [t_min, 1] where segment a-b is at distance `radius` from `centre`,
/// strictly after t_min so that the walk always moves on.
fn circle_cut(a: [f64; 2], b: [f64; 2], centre: [f64; 2], radius: f64, t_min: f64) -> Option<f64> {
    let (d, f) = (
        [b[0] - a[0], b[1] - a[1]],
        [a[0] - centre[0], a[1] - centre[1]],
    );
    // The discriminant is a fourth power of lengths, which overflows beyond 1e77 and underflows
    // below 1e-77: lengths are taken in a power-of-two unit near the longest, which changes no
    // bit of the result where nothing overflows (u is a ratio of lengths).
    let unit = power_of_two_near([d[0], d[1], f[0], f[1], radius]);
    let (d, f, radius) = (d.map(|v| v * unit), f.map(|v| v * unit), radius * unit);
    let qa = d[0] * d[0] + d[1] * d[1];
    if qa == 0.0 {
        return None;
    }
    let qb = 2.0 * (f[0] * d[0] + f[1] * d[1]);
    let qc = f[0] * f[0] + f[1] * f[1] - radius * radius;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)]
        .into_iter()
        .find(|&u| u > t_min && u <= 1.0)
}

/// 2^-k for the 2^k nearest the largest magnitude of `lengths` (1 when they are all zero or one
/// is not finite): a factor that brings them near 1 exactly, without rounding.
fn power_of_two_near(lengths: [f64; 5]) -> f64 {
    let largest = lengths.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(largest.is_finite() && largest > 0.0) {
        return 1.0;
    }
    // Within f64's normal exponents, so that 2^-k is itself a normal number.
    let k = largest.log2().round().clamp(-1000.0, 1000.0) as i64;
    // The bits of 2^-k: exponent field 1023 - k, no mantissa.
    f64::from_bits(((1023 - k) as u64) << 52)
}

/// Points one chord `pitch` apart along the path, starting at its first point. For a closed
/// path the walk goes once round; the last gap to the first point is whatever is left over
/// (use [`resample_n`] for an exact closure).
pub fn resample_chord(points: &[[f64; 2]], closed: bool, pitch: f64) -> Vec<[f64; 2]> {
    if pitch.is_nan() || pitch <= 0.0 {
        return points.first().copied().into_iter().collect();
    }
    let walk = as_walk(points, closed);
    let mut out = chord_walk(&walk, pitch, usize::MAX);
    if closed && out.len() > 1 && dist(out[out.len() - 1], out[0]) < 1e-9 * pitch {
        out.pop();
    }
    out
}

/// Exactly `n` points with equal chords spanning the whole path (first to last point; for a
/// closed path the n-th chord returns to the start). Returns the points and their pitch.
pub fn resample_n(
    points: &[[f64; 2]],
    closed: bool,
    n: usize,
) -> Result<(Vec<[f64; 2]>, f64), ShapeError> {
    let min_n = if closed { 3 } else { 2 };
    if n < min_n {
        return Err(ShapeError::InvalidInput(format!(
            "resampling needs at least {min_n} points, got {n}"
        )));
    }
    let walk = as_walk(points, closed);
    let chords = if closed { n } else { n - 1 };
    let length = path_length(&walk, false);
    if length <= 0.0 {
        return Err(ShapeError::InvalidInput(
            "cannot resample a path of zero length".into(),
        ));
    }
    // Chords never exceed the arc they span, so length/chords is an upper bound on the pitch;
    // the largest pitch that still fits `chords` chords puts the last point on the path end.
    let fits = |pitch: f64| chord_walk(&walk, pitch, chords + 1).len() == chords + 1;
    let (mut lo, mut hi) = (0.0, length / chords as f64 * (1.0 + 1e-12));
    for _ in 0..PITCH_BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut out = chord_walk(&walk, lo, chords + 1);
    out.pop();
    if !closed {
        out.push(*walk.last().expect("non-empty walk"));
    }
    Ok((out, lo))
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: [[f64; 2]; 3] = [[0.0, 3.0], [0.0, 0.0], [2.0, 0.0]];

    fn scaled(points: &[[f64; 2]], factor: f64) -> Vec<[f64; 2]> {
        points
            .iter()
            .map(|p| [p[0] * factor, p[1] * factor])
            .collect()
    }

    /// Scaling by a power of two changes no bit of the chord walk; any other scale, down to
    /// 1e-100 and up to 1e100 (where the discriminant's fourth powers would under- or overflow),
    /// changes it only by rounding.
    #[test]
    fn the_chord_walk_does_not_depend_on_the_scale() {
        let (unit, pitch) = resample_n(&L, false, 7).unwrap();
        let (doubled, doubled_pitch) = resample_n(&scaled(&L, 1024.0), false, 7).unwrap();
        assert_eq!(doubled, scaled(&unit, 1024.0));
        assert_eq!(doubled_pitch, pitch * 1024.0);
        for factor in [1e-100, 1e-80, 1e80, 1e100] {
            let (points, p) = resample_n(&scaled(&L, factor), false, 7).unwrap();
            assert!((p / factor - pitch).abs() < 1e-12 * pitch, "{factor:e}");
            for (a, b) in points.iter().zip(&unit) {
                let d = dist([a[0] / factor, a[1] / factor], *b);
                assert!(d < 1e-12, "{factor:e}: {a:?} against {b:?}");
            }
        }
    }
}
