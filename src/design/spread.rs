//! The fabrication spread: how far a fabricated chain may differ from its design, in numbers
//! (docs/design-method.md#the-fabrication-spread justifies the defaults from the paper's Eq. 5-7),
//! and the seeded draws of copies within it that the fold table's success estimate
//! ([`estimate`](super::estimate)) and the simulated copies ([`robustness`](super::robustness))
//! share.
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::sim::cell::calibrated_softness_range;
use crate::sim::chain::MAX_INITIAL_JOINT_ANGLE_DEG;
use crate::sim::{CellSpec, Sequence, Softness};

use super::DesignError;

/// How far a fabricated chain may differ from its design. Every copy draws each quantity
/// independently and uniformly from its range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FabricationSpread {
    /// Half-width of every cell's softness factor, a fraction: each cell's softness is
    /// multiplied by its own factor from U(1 - s, 1 + s) (default 0.1: a ring whose inner radius
    /// is off by 0.35 mm, Eq. 6-7 on the 5.5 / 4.8 cm Ecoflex ring).
    pub softness_rel: f64,
    /// Half-width of the magnet force factor, a fraction, one factor per chain (default 0.1: the
    /// force of two magnets in contact falls as 1 / r^2, Eq. 5, so a 5 % error in their
    /// separation, a PDMS casting layer, is 10 % of force).
    pub magnet_force_rel: f64,
    /// Half-width of the bend every joint is released with, deg (default 3.0: a chain
    /// straightened by hand, Supp. 2.2; 3 deg moves the next cell 2.9 mm across).
    pub release_deg: f64,
    /// Range of the membrane drag (`sim.drag_rate`), 1/s, one value per chain (default [0.0,
    /// 0.1]: none to twice the model's 0.05, the range over which the 16-cell bench chain changes
    /// rest state, docs/experiments/2026-12-two-rest-states.md). The fold table knows one damping
    /// only, so only simulated copies feel it.
    pub drag_rate_per_s: [f64; 2],
    /// Range of the rotational damping at the pivots (`sim.pivot_damping_rate`), 1/s, one value
    /// per chain (default [1.0, 4.0]: half to twice the model's 2.0; at 0.5 the bench chain's
    /// alpha moves by 5 deg on average). Simulated copies only, as the drag.
    pub pivot_damping_rate_per_s: [f64; 2],
}

impl Default for FabricationSpread {
    fn default() -> Self {
        Self {
            softness_rel: 0.1,
            magnet_force_rel: 0.1,
            release_deg: 3.0,
            drag_rate_per_s: [0.0, 0.1],
            pivot_damping_rate_per_s: [1.0, 4.0],
        }
    }
}

impl FabricationSpread {
    /// Checks every field: fractions in [0, 1), a release within what the simulator takes, and
    /// damping ranges of non-negative rates, low end first.
    pub fn validate(&self) -> Result<(), DesignError> {
        let bad = |why: String| Err(DesignError::InvalidConfig(format!("spread: {why}")));
        for (name, value) in [
            ("softness_rel", self.softness_rel),
            ("magnet_force_rel", self.magnet_force_rel),
        ] {
            if !(value.is_finite() && (0.0..1.0).contains(&value)) {
                return bad(format!("{name} must be a fraction in [0, 1), got {value}"));
            }
        }
        if !(self.release_deg.is_finite()
            && (0.0..=MAX_INITIAL_JOINT_ANGLE_DEG).contains(&self.release_deg))
        {
            return bad(format!(
                "release_deg must be in [0, {MAX_INITIAL_JOINT_ANGLE_DEG}] deg, got {}",
                self.release_deg
            ));
        }
        for (name, [lo, hi]) in [
            ("drag_rate_per_s", self.drag_rate_per_s),
            ("pivot_damping_rate_per_s", self.pivot_damping_rate_per_s),
        ] {
            if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
                return bad(format!(
                    "{name} must be a range [low, high] of non-negative rates, got [{lo}, {hi}]"
                ));
            }
        }
        Ok(())
    }

    /// The spread in words, for a summary line.
    pub fn describe(&self) -> String {
        let pct = |f: f64| 100.0 * f;
        let [d0, d1] = self.drag_rate_per_s;
        let [p0, p1] = self.pivot_damping_rate_per_s;
        format!(
            "+-{:.0} % softness per cell, +-{:.0} % magnet force, joints released bent by up to \
             {} deg, drag {d0} to {d1} /s, pivot damping {p0} to {p1} /s",
            pct(self.softness_rel),
            pct(self.magnet_force_rel),
            self.release_deg
        )
    }
}

/// One copy's draw from a [`FabricationSpread`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpreadDraw {
    /// Every cell's softness factor.
    pub softness_factor: Vec<f64>,
    pub magnet_force_factor: f64,
    /// Every joint's bend at release, deg.
    pub release_deg: Vec<f64>,
    pub drag_rate_per_s: f64,
    pub pivot_damping_rate_per_s: f64,
}

impl SpreadDraw {
    /// The design itself: every factor 1, released straight, at `sim`'s damping.
    pub fn nominal(cells: usize, sim: &crate::sim::SimConfig) -> Self {
        Self {
            softness_factor: vec![1.0; cells],
            magnet_force_factor: 1.0,
            release_deg: vec![0.0; cells.saturating_sub(1)],
            drag_rate_per_s: sim.drag_rate,
            pivot_damping_rate_per_s: sim.pivot_damping_rate,
        }
    }
}

/// The ChaCha8 streams of the draws (the search uses stream 0 of the same seed): the simulated
/// copies, and the fold table's estimates.
pub const COPIES_STREAM: u64 = 1;
pub const ESTIMATE_STREAM: u64 = 2;
/// The streams of the simulated copies of an assembly's chains after the first: chain `k` draws
/// from this plus `k`, so each chain of a copy is fabricated on its own
/// ([`assembly_chain_stream`]).
pub const ASSEMBLY_COPIES_STREAM: u64 = 16;
/// The same for the fold table's estimate (at most [`MAX_CHAINS`](super::chains::MAX_CHAINS)
/// chains, so no stream is shared).
pub const ASSEMBLY_ESTIMATE_STREAM: u64 = ASSEMBLY_COPIES_STREAM + 64;

/// The stream chain `k` (from 0) of an assembly draws from, for the one-chain design's stream
/// `one_chain` ([`COPIES_STREAM`] or [`ESTIMATE_STREAM`]) and the assembly's `assembly`: the
/// first chain draws as a design of one chain does, so that an assembly of one chain is fabricated
/// as its chain's own design is; chain `k` from `assembly` plus `k`.
pub fn assembly_chain_stream((one_chain, assembly): (u64, u64), k: usize) -> u64 {
    match k {
        0 => one_chain,
        k => assembly + k as u64,
    }
}

/// `count` draws for a chain of `cells` cells, in order from `seed` and `stream`: the same
/// arguments give the same draws, so every candidate of one length is judged on the same copies.
pub fn draws(
    spread: &FabricationSpread,
    cells: usize,
    count: usize,
    (seed, stream): (u64, u64),
) -> Vec<SpreadDraw> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let mut uniform = |[lo, hi]: [f64; 2]| {
        if hi > lo {
            rng.random_range(lo..hi)
        } else {
            lo
        }
    };
    (0..count)
        .map(|_| {
            let s = spread.softness_rel;
            let softness_factor = (0..cells).map(|_| uniform([1.0 - s, 1.0 + s])).collect();
            let m = spread.magnet_force_rel;
            let magnet_force_factor = uniform([1.0 - m, 1.0 + m]);
            let r = spread.release_deg;
            let release_deg = (1..cells).map(|_| uniform([-r, r])).collect();
            let drag_rate_per_s = uniform(spread.drag_rate_per_s);
            // Log-uniform: the damping's effect scales with its ratio to the model's.
            let [p0, p1] = spread.pivot_damping_rate_per_s;
            let pivot_damping_rate_per_s = if p0 > 0.0 {
                uniform([p0.ln(), p1.ln()]).exp()
            } else {
                uniform([p0, p1])
            };
            SpreadDraw {
                softness_factor,
                magnet_force_factor,
                release_deg,
                drag_rate_per_s,
                pivot_damping_rate_per_s,
            }
        })
        .collect()
}

/// `sequence` as fabricated by `draw`, and the cells whose softness left the simulator's
/// calibrated range and was clamped to its end.
pub fn fabricated(
    sequence: &Sequence,
    draw: &SpreadDraw,
) -> Result<(Sequence, Vec<usize>), DesignError> {
    let (lo, hi) = calibrated_softness_range();
    let mut clamped = Vec::new();
    let cells = sequence
        .resolve()?
        .iter()
        .zip(&draw.softness_factor)
        .enumerate()
        .map(|(i, (cell, factor))| {
            let wanted = cell.softness_m_per_n * factor;
            let softness = wanted.clamp(lo, hi);
            if softness != wanted {
                clamped.push(i);
            }
            CellSpec {
                cell_type: cell.cell_type,
                softness: Some(Softness::MetresPerNewton(softness)),
                pressure_constant: None,
            }
        })
        .collect();
    let mut sim = sequence.sim.clone();
    sim.drag_rate = draw.drag_rate_per_s;
    sim.pivot_damping_rate = draw.pivot_damping_rate_per_s;
    Ok((
        Sequence {
            cells,
            magnet_force_n: sequence.magnet_force_n * draw.magnet_force_factor,
            sim,
            initial_joint_angles_deg: draw.release_deg.clone(),
        },
        clamped,
    ))
}

/// The Wilson score interval of `successes` in `trials` at 95 % (z = 1.96): the interval a
/// fraction measured on few copies carries, which, unlike the normal one, stays inside [0, 1]
/// and is not empty at 0 or all. `[0, 1]` for no trials.
pub fn wilson_interval(successes: usize, trials: usize) -> [f64; 2] {
    const Z: f64 = 1.96;
    if trials == 0 {
        return [0.0, 1.0];
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    // At none or all the interval reaches its end exactly, not a rounding short of it.
    let lo = if successes == 0 { 0.0 } else { centre - half };
    let hi = if successes == trials {
        1.0
    } else {
        centre + half
    };
    [lo.max(0.0), hi.min(1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{CellType, SimConfig};

    fn sequence(softness: &[f64]) -> Sequence {
        Sequence {
            cells: softness
                .iter()
                .map(|&s| CellSpec {
                    cell_type: CellType::A,
                    softness: Some(Softness::MetresPerNewton(s)),
                    pressure_constant: None,
                })
                .collect(),
            magnet_force_n: 2.0,
            sim: SimConfig::default(),
            initial_joint_angles_deg: Vec::new(),
        }
    }

    #[test]
    fn draws_are_seeded_and_within_the_spread() {
        let spread = FabricationSpread::default();
        let a = draws(&spread, 3, 200, (7, COPIES_STREAM));
        assert_eq!(a, draws(&spread, 3, 200, (7, COPIES_STREAM)), "same seed");
        assert_ne!(
            a,
            draws(&spread, 3, 200, (8, COPIES_STREAM)),
            "another seed"
        );
        assert_ne!(
            a,
            draws(&spread, 3, 200, (7, ESTIMATE_STREAM)),
            "another stream"
        );
        for d in &a {
            assert_eq!((d.softness_factor.len(), d.release_deg.len()), (3, 2));
            assert!(d.softness_factor.iter().all(|f| (0.9..1.1).contains(f)));
            assert!((0.9..1.1).contains(&d.magnet_force_factor));
            assert!(d.release_deg.iter().all(|r| r.abs() <= 3.0));
            assert!((0.0..0.1).contains(&d.drag_rate_per_s));
            assert!((1.0..4.0).contains(&d.pivot_damping_rate_per_s));
        }
        // Log-uniform pivot damping: half the draws below the geometric mean, 2 /s.
        let below = a
            .iter()
            .filter(|d| d.pivot_damping_rate_per_s < 2.0)
            .count();
        assert!((70..130).contains(&below), "{below} of 200 below 2 /s");
        // Release bends of both signs, reaching near the bound.
        let largest = a
            .iter()
            .flat_map(|d| d.release_deg.iter().copied())
            .fold(0.0, |m: f64, r| m.max(r.abs()));
        assert!(largest > 2.8, "{largest}");
    }

    #[test]
    fn a_fabricated_copy_carries_its_draw_and_is_clamped_to_the_calibration() {
        let (lo, hi) = calibrated_softness_range();
        let seq = sequence(&[lo, 0.02, hi]);
        let spread = FabricationSpread::default();
        let mut clamped = [0; 3];
        for draw in draws(&spread, 3, 60, (1, COPIES_STREAM)) {
            let (copy, cl) = fabricated(&seq, &draw).unwrap();
            copy.resolve().unwrap();
            assert_eq!(copy.magnet_force_n, 2.0 * draw.magnet_force_factor);
            assert_eq!(copy.initial_joint_angles_deg, draw.release_deg);
            assert_eq!(copy.sim.drag_rate, draw.drag_rate_per_s);
            assert_eq!(copy.sim.pivot_damping_rate, draw.pivot_damping_rate_per_s);
            let s = copy.cells[1].softness.unwrap().metres_per_newton();
            assert!((s - 0.02 * draw.softness_factor[1]).abs() < 1e-15);
            for i in cl {
                clamped[i] += 1;
            }
        }
        assert_eq!(clamped[1], 0, "a mid-range cell is never clamped");
        assert!(clamped[0] > 15 && clamped[2] > 15, "{clamped:?}");
    }

    #[test]
    fn a_bad_spread_is_refused() {
        let ok = FabricationSpread::default();
        ok.validate().unwrap();
        for bad in [
            FabricationSpread {
                softness_rel: 1.0,
                ..ok.clone()
            },
            FabricationSpread {
                magnet_force_rel: f64::NAN,
                ..ok.clone()
            },
            FabricationSpread {
                release_deg: 11.0,
                ..ok.clone()
            },
            FabricationSpread {
                drag_rate_per_s: [0.2, 0.1],
                ..ok.clone()
            },
            FabricationSpread {
                pivot_damping_rate_per_s: [-1.0, 1.0],
                ..ok.clone()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    /// Wilson's interval: known values, inside [0, 1], never empty at the ends.
    #[test]
    fn the_wilson_interval_matches_its_formula() {
        let [lo, hi] = wilson_interval(11, 32);
        assert!(
            (lo - 0.2041).abs() < 1e-3 && (hi - 0.5169).abs() < 1e-3,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson_interval(32, 32);
        assert!(hi == 1.0 && (lo - 0.8928).abs() < 1e-3, "{lo}");
        let [lo, hi] = wilson_interval(0, 10);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 1e-3, "{hi}");
        assert_eq!(wilson_interval(0, 0), [0.0, 1.0]);
    }
}
