//! Theoretical maximum shape complexity (curvature entropy) of a chain of n parts, for
//! non-uniform and uniform softness (paper Fig. 6).
//!
//! Fold model: each joint between neighbouring cells folds up (+1, left) or down (-1, right),
//! and it bends the chain at both cells it joins by a wedge that depends on those cells'
//! softness. A cell's turning angle is the sum of the wedges of its joints, so with one sample
//! per part (paper, Supp. 3: "the number of parts is equal to the number of samples"):
//! an end cell has one joint and turns by +-a, an interior cell turns by
//! a (d_left + d_right) in {+2a, 0, -2a}. With uniform softness the wedge `a` is one constant,
//! so at most five distinct turning angles exist, and only the two ends can produce +-a.
//! With non-uniform softness (more softness states than parts) every part can get its own
//! angle, so the maximum is log2 n.
use std::collections::BTreeSet;

use serde::Serialize;

use super::entropy::shannon_nats;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComplexityPoint {
    pub parts: usize,
    /// Maximum entropy with non-uniform softness, bits: log2 n.
    pub non_uniform_bits: f64,
    /// Maximum entropy with uniform softness over all up/down joint patterns, bits.
    pub uniform_bits: f64,
    /// Most distinct turning angles one uniform chain of this length shows.
    pub uniform_distinct: usize,
}

/// A uniform chain's turning-angle histogram, in units of the wedge a: the signs of the first
/// and last joints (the end cells' angles +-a) and the interior counts at +2a, 0 and -2a.
type Histogram = (i8, i8, usize, usize, usize);

/// Every histogram a uniform chain with `parts` parts can produce (parts >= 2), built joint by
/// joint: adding a joint of sign d after one of sign `last` creates an interior cell turning by
/// a (last + d). Distinct histograms are few (O(parts^2)), unlike the 2^(parts-1) patterns.
fn uniform_histograms(parts: usize) -> BTreeSet<Histogram> {
    let mut states: BTreeSet<Histogram> = [(1, 1, 0, 0, 0), (-1, -1, 0, 0, 0)].into();
    for _ in 2..parts {
        states = states
            .iter()
            .flat_map(|&(first, last, p, z, m)| {
                [1i8, -1].map(|d| match last + d {
                    2 => (first, d, p + 1, z, m),
                    0 => (first, d, p, z + 1, m),
                    _ => (first, d, p, z, m + 1),
                })
            })
            .collect();
    }
    states
}

/// Bin counts of a histogram over the five angles -2a, -a, 0, +a, +2a.
fn bin_counts(&(first, last, p, z, m): &Histogram) -> [usize; 5] {
    let mut bins = [m, 0, z, 0, p];
    for end in [first, last] {
        bins[if end > 0 { 3 } else { 1 }] += 1;
    }
    bins
}

/// Most distinct turning angles a uniform chain of `parts` parts can show at once.
pub fn uniform_distinct_angles(parts: usize) -> usize {
    if parts < 2 {
        return parts;
    }
    uniform_histograms(parts)
        .iter()
        .map(|h| bin_counts(h).iter().filter(|&&b| b > 0).count())
        .max()
        .unwrap_or(0)
}

fn uniform_max_bits(parts: usize) -> f64 {
    if parts < 2 {
        // A lone cell has no joint: one sample, one angle.
        return 0.0;
    }
    uniform_histograms(parts)
        .iter()
        .map(|h| shannon_nats(bin_counts(h).into_iter()))
        .fold(0.0, f64::max)
        / std::f64::consts::LN_2
}

/// Both Fig. 6 curves for 1..=max_parts parts.
pub fn max_entropy_curves(max_parts: usize) -> Vec<ComplexityPoint> {
    (1..=max_parts)
        .map(|n| ComplexityPoint {
            parts: n,
            non_uniform_bits: (n as f64).log2(),
            uniform_bits: uniform_max_bits(n),
            uniform_distinct: uniform_distinct_angles(n),
        })
        .collect()
}
