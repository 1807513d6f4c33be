//! Grids and interpolation on logarithmic scales, where softness, pressure constants and the
//! calibration between them live: they span three decades.

/// `n` (at least 2) values from `lo` to `hi`, both positive and both included, evenly spaced in
/// ln.
pub fn log_spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (lo, hi) = (lo.ln(), hi.ln());
    (0..n)
        .map(|i| (lo + (hi - lo) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// The piecewise-linear interpolation in (ln x, ln y) through `points`, whose x (of `xy`) runs
/// monotonically either way: y at `x`, or `None` beyond the points.
pub fn log_log_interpolate<T>(points: &[T], xy: impl Fn(&T) -> (f64, f64), x: f64) -> Option<f64> {
    let lx = x.ln();
    points.windows(2).find_map(|w| {
        let (a, b) = (xy(&w[0]), xy(&w[1]));
        let (la, lb) = (a.0.ln(), b.0.ln());
        ((lx <= la && lx >= lb) || (lx >= la && lx <= lb)).then(|| on_log_log_line(a, b, lx))
    })
}

/// [`log_log_interpolate`] through `points` of increasing x, extended beyond them along their
/// end segments.
pub fn log_log_extrapolate<T>(points: &[T], xy: impl Fn(&T) -> (f64, f64), x: f64) -> f64 {
    let lx = x.ln();
    let k = points
        .windows(2)
        .position(|w| lx <= xy(&w[1]).0.ln())
        .unwrap_or(points.len() - 2);
    on_log_log_line(xy(&points[k]), xy(&points[k + 1]), lx)
}

/// y at ln x = `lx` on the line through `a` and `b` (x, y) in (ln x, ln y); `a`'s y when the two
/// share their x.
fn on_log_log_line(a: (f64, f64), b: (f64, f64), lx: f64) -> f64 {
    let (la, lb) = (a.0.ln(), b.0.ln());
    let t = if la == lb { 0.0 } else { (lx - la) / (lb - la) };
    (a.1.ln() + t * (b.1.ln() - a.1.ln())).exp()
}

/// `x` with `decimals` digits after the point, as `{:.decimals$}` prints it, for magnitudes from
/// 10^-decimals to 1e6; in exponent notation beyond them, so that a number from an input at the
/// ends of f64 (1e300, 1e-100) prints in a few characters, not as hundreds of digits or as 0.00.
pub fn fixed(x: f64, decimals: usize) -> String {
    let plain = x == 0.0 || !x.is_finite() || {
        let size = x.abs();
        size < 1e6 && size >= 10f64.powi(-(decimals as i32))
    };
    if plain {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.decimals$e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_switches_to_exponents_beyond_plain_magnitudes() {
        assert_eq!(fixed(12.345, 2), "12.35");
        assert_eq!(fixed(0.0, 3), "0.000");
        assert_eq!(fixed(1e300, 2), "1.00e300");
        assert_eq!(fixed(-3e-100, 2), "-3.00e-100");
        assert_eq!(fixed(0.004, 2), "4.00e-3");
        assert_eq!(fixed(999_999.0, 0), "999999");
    }
}
