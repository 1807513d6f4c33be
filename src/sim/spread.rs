//! The twin's run-to-run spread ([`HardwareSpread`]): a seeded noise model standing for what makes
//! the paper's five hardware runs of one setting differ, fabrication (each cell's ring and its
//! magnets) and release (the chain stretched by hand and let go). Each run is a perturbed copy of
//! the sequence: every cell's softness, the magnets' holding force and the friction coefficient
//! scaled by log-normal factors, every joint released bent by a normal angle. The seed gives no
//! spread of its own; the defaults are assumptions, stated.
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::chain::MAX_INITIAL_JOINT_ANGLE_DEG;
use super::{CellSpec, Model, Sequence, SimError, Softness};

/// The noise model of the twin's runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HardwareSpread {
    /// Runs per setting (default 5, the paper's).
    pub runs: usize,
    /// Standard deviation of the log of each cell's softness (default 0.1: rings cast to 10 %).
    pub softness_sd: f64,
    /// Standard deviation of the log of the magnets' holding force, per run (default 0.05).
    pub magnet_force_sd: f64,
    /// Standard deviation of the log of the friction coefficient, per run (default 0.2: Velcro
    /// pads on a bench wiped or not).
    pub friction_sd: f64,
    /// Standard deviation of each joint's bend at release, deg (default 2, clipped at 10: a chain
    /// stretched straight by hand).
    pub release_angle_sd_deg: f64,
}

impl Default for HardwareSpread {
    fn default() -> Self {
        Self {
            runs: 5,
            softness_sd: 0.1,
            magnet_force_sd: 0.05,
            friction_sd: 0.2,
            release_angle_sd_deg: 2.0,
        }
    }
}

/// Most runs per setting.
pub const MAX_RUNS: usize = 100;

impl HardwareSpread {
    pub fn validate(&self) -> Result<(), String> {
        if !(1..=MAX_RUNS).contains(&self.runs) {
            return Err(format!(
                "runs must be from 1 to {MAX_RUNS}, got {}",
                self.runs
            ));
        }
        for (name, value) in [
            ("softness_sd", self.softness_sd),
            ("magnet_force_sd", self.magnet_force_sd),
            ("friction_sd", self.friction_sd),
            ("release_angle_sd_deg", self.release_angle_sd_deg),
        ] {
            if !(value.is_finite() && (0.0..=1.0e3).contains(&value)) {
                return Err(format!("{name} must be a non-negative number, got {value}"));
            }
        }
        Ok(())
    }

    /// Run `run` of `sequence` (a hardware sequence), drawn from `seed`: the same seed and run
    /// give the same copy. A perturbed softness is kept within the twin's range.
    pub fn perturbed(
        &self,
        sequence: &Sequence,
        seed: u64,
        run: usize,
    ) -> Result<Sequence, SimError> {
        if sequence.sim.model != Model::Hardware {
            return Err(SimError::InvalidSequence(
                "the hardware spread perturbs hardware sequences".into(),
            ));
        }
        let mut rng =
            ChaCha8Rng::seed_from_u64(seed ^ (run as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let (lo, hi) = Model::Hardware.softness_range();
        let resolved = sequence.resolve()?;
        let cells = sequence
            .cells
            .iter()
            .zip(&resolved)
            .map(|(spec, cell)| {
                let s = cell.softness_m_per_n * (self.softness_sd * normal(&mut rng)).exp();
                CellSpec {
                    softness: Some(Softness::MetresPerNewton(s.clamp(lo, hi))),
                    ..spec.clone()
                }
            })
            .collect();
        let mut sim = sequence.sim.clone();
        let magnet_force_n =
            sequence.magnet_force_n * (self.magnet_force_sd * normal(&mut rng)).exp();
        if let Some(hw) = &mut sim.hardware {
            hw.friction_coefficient *= (self.friction_sd * normal(&mut rng)).exp();
        }
        let bend = MAX_INITIAL_JOINT_ANGLE_DEG;
        let initial_joint_angles_deg = (1..sequence.cells.len())
            .map(|_| (self.release_angle_sd_deg * normal(&mut rng)).clamp(-bend, bend))
            .collect();
        Ok(Sequence {
            cells,
            magnet_force_n,
            sim,
            initial_joint_angles_deg,
        })
    }
}

/// A standard normal number (Box-Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Mean and sample standard deviation of some values (the standard deviation 0 for one).
pub fn mean_and_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{CellType, SimConfig, SoftnessPreset};

    fn sequence() -> Sequence {
        Sequence {
            cells: [CellType::A, CellType::B, CellType::B]
                .into_iter()
                .map(|cell_type| CellSpec {
                    cell_type,
                    softness: Some(Softness::Preset(SoftnessPreset::Mid)),
                    pressure_constant: None,
                })
                .collect(),
            magnet_force_n: 1.5,
            sim: SimConfig::hardware_twin(),
            initial_joint_angles_deg: Vec::new(),
        }
    }

    /// Seeded: a run is the same copy every time, another run or seed another copy; the copies
    /// keep the types and spread about the nominal values.
    #[test]
    fn runs_are_seeded_perturbed_copies() {
        let spread = HardwareSpread::default();
        let seq = sequence();
        let a = spread.perturbed(&seq, 7, 0).unwrap();
        assert_eq!(a, spread.perturbed(&seq, 7, 0).unwrap());
        assert_ne!(a, spread.perturbed(&seq, 7, 1).unwrap());
        assert_ne!(a, spread.perturbed(&seq, 8, 0).unwrap());
        let forces: Vec<f64> = (0..200)
            .map(|run| spread.perturbed(&seq, 1, run).unwrap().magnet_force_n.ln() - 1.5f64.ln())
            .collect();
        let (mean, sd) = mean_and_sd(&forces);
        assert!(mean.abs() < 0.02 && (sd - 0.05).abs() < 0.01, "{mean} {sd}");
        assert!(a.initial_joint_angles_deg.len() == 2);
        assert!(a
            .cells
            .iter()
            .zip(&seq.cells)
            .all(|(p, s)| p.cell_type == s.cell_type));
    }
}
