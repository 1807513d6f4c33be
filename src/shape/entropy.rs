//! Turning angles of polylines and the curvature entropy of the paper (Supp. 3, Eq. 9-11).
use std::collections::BTreeMap;

use serde::Serialize;

/// Narrowest bin of [`curvature_entropy`], degrees: turning angles are not known better than
/// this (a chain's cell centres are measured to about 1e-9 of a pitch), and the bin index of
/// any angle stays an exact integer.
pub const MIN_BIN_WIDTH_DEG: f64 = 1e-6;

/// Signed turning angle (radians, counter-clockwise positive, in (-pi, pi]) at every interior
/// point of an open polyline, or at every point of a closed one (starting with point 0).
/// A repeated point has no direction; its turn counts as 0. The angles do not depend on the
/// coordinates' scale: they are computed on the points scaled exactly (by a power of two) to
/// about unit size, so that neither tiny nor huge coordinates underflow or overflow.
pub fn turning_angles(points: &[[f64; 2]], closed: bool) -> Vec<f64> {
    let n = points.len();
    let points = unit_scaled(points);
    let points = points.as_slice();
    let turn = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1])
    };
    if closed {
        if n < 3 {
            return Vec::new();
        }
        (0..n)
            .map(|i| turn(points[(i + n - 1) % n], points[i], points[(i + 1) % n]))
            .collect()
    } else {
        points.windows(3).map(|w| turn(w[0], w[1], w[2])).collect()
    }
}

/// `points` multiplied by the power of two that brings the largest coordinate to [0.25, 0.5), so
/// that differences stay finite and their products neither overflow nor underflow. Multiplying
/// by a power of two is exact.
fn unit_scaled(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let largest = points.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
    if !(largest.is_finite() && largest > 0.0) {
        return points.to_vec();
    }
    let exponent = largest.log2().floor() as i32 + 2;
    // Two factors, since 2^-exponent alone can be out of range at the ends of f64.
    let half = 2.0_f64.powi(-exponent / 2);
    let rest = 2.0_f64.powi(-exponent - (-exponent / 2));
    points
        .iter()
        .map(|p| [p[0] * half * rest, p[1] * half * rest])
        .collect()
}

/// Curvature entropy of a set of turning angles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Entropy {
    /// H = -sum p_i log2 p_i.
    pub bits: f64,
    /// The same in nats (natural logarithm).
    pub nats: f64,
    /// Bin width, radians.
    pub bin_width: f64,
    /// Number of samples N (turning angles).
    pub samples: usize,
    /// Non-empty bins: (bin index k, count B_k); bin k holds angles in
    /// [(k - 1/2) w, (k + 1/2) w).
    pub bins: Vec<(i64, usize)>,
}

/// Bins the angles into bins of width `bin_width` centred on multiples of it (so a straight
/// joint, 0, sits mid-bin and sign noise around 0 cannot split it) and returns Shannon's
/// entropy of the bin frequencies p_i = B_i / N. No samples give H = 0.
pub fn curvature_entropy(angles: &[f64], bin_width: f64) -> Entropy {
    let mut counts: BTreeMap<i64, usize> = BTreeMap::new();
    for &a in angles {
        *counts
            .entry((a / bin_width + 0.5).floor() as i64)
            .or_default() += 1;
    }
    let nats = shannon_nats(counts.values().copied());
    Entropy {
        bits: nats / std::f64::consts::LN_2,
        nats,
        bin_width,
        samples: angles.len(),
        bins: counts.into_iter().collect(),
    }
}

/// Shannon entropy (nats) of the frequencies of a histogram given by its bin counts.
pub(crate) fn shannon_nats(counts: impl Iterator<Item = usize> + Clone) -> f64 {
    let n: usize = counts.clone().sum();
    let h = -counts
        .filter(|&b| b > 0)
        .map(|b| {
            let p = b as f64 / n as f64;
            p * p.ln()
        })
        .sum::<f64>();
    // -0.0 from an empty sum or a single bin would print as "-0".
    h.max(0.0)
}
