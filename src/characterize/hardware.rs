//! Characterization of the hardware twin (paper Fig. S1d, Fig. 4d, Fig. S3c): the rings'
//! force-deflection test and their calibration to Table S1's hardware column, and pairs and
//! triples folded over the noise model's runs ([`HardwareSpread`]).
//!
//! The test presses a cell between a wall and a plate ([`crate::sim::deflection`]), in six
//! geometric loads from 5 % up to the load that deflects the cell by half its radius at its
//! nominal softness, the same window as the paper model's; the softness is the least-squares
//! slope through the origin. Its shape is reported as the nonlinearity: the largest distance of
//! a reading from that line, as a fraction of the largest deflection (0 for a linear spring;
//! about 0.3 for the paper model's ideal gas, `F ~ d^3`).
use rayon::prelude::*;
use serde::Serialize;

use crate::sim::deflection::{deflection_curve, linearized_softness, DeflectionPoint};
use crate::sim::spread::mean_and_sd;
use crate::sim::{
    fold, Backend, CellSpec, CellType, FoldOutcome, HardwareSpread, Model, Sequence, SimConfig,
    SimError, Softness,
};

use super::calibration::{FIRST_LOAD_FRACTION, LOADS};

/// Substeps of the twin's deflection test: a stiff ring pressed hard needs them to settle.
const TEST_SUBSTEPS: usize = 16;
/// Rounds of the rings' calibration: each moves the measured softness by about the ratio still
/// missing, so three bring all five rings within 1 % (the ring's own law is nearly a power law).
const CALIBRATION_ROUNDS: usize = 3;

/// One ring's force-deflection curve.
#[derive(Clone, Debug, Serialize)]
pub struct RingCurve {
    /// The softness the ring is built for, m/N.
    pub nominal_softness_m_per_n: f64,
    /// The softness the test measures, m/N.
    pub softness_m_per_n: f64,
    /// Largest distance of a reading from the fitted line, over the largest deflection.
    pub nonlinearity: f64,
    pub points: Vec<DeflectionPoint>,
}

/// The twin's test configuration: `cfg` at the test's substeps.
pub fn test_config(cfg: &SimConfig) -> SimConfig {
    SimConfig {
        substeps: TEST_SUBSTEPS,
        coarse_start: None,
        ..cfg.clone()
    }
}

/// The loads of the test of a cell of nominal softness `softness_m_per_n` with `cfg`, N.
pub fn loads(softness_m_per_n: f64, cfg: &SimConfig) -> Vec<f64> {
    let last = 0.5 * cfg.cell_radius / softness_m_per_n;
    let ratio = (1.0 / FIRST_LOAD_FRACTION).powf(1.0 / (LOADS - 1) as f64);
    (0..LOADS)
        .map(|k| last * FIRST_LOAD_FRACTION * ratio.powi(k as i32))
        .collect()
}

/// The curve of a ring built for `softness_m_per_n` with `cfg` (a hardware configuration).
pub fn measure_ring(softness_m_per_n: f64, cfg: &SimConfig) -> Result<RingCurve, SimError> {
    let cell = CellSpec {
        cell_type: CellType::A,
        softness: Some(Softness::MetresPerNewton(softness_m_per_n)),
        pressure_constant: None,
    }
    .resolve_for(0, Model::Hardware)?;
    let points = deflection_curve(cell, &loads(softness_m_per_n, cfg), &test_config(cfg))?;
    let softness = linearized_softness(&points);
    Ok(RingCurve {
        nominal_softness_m_per_n: softness_m_per_n,
        softness_m_per_n: softness,
        nonlinearity: nonlinearity(&points, softness),
        points,
    })
}

/// The largest distance of a reading from `d = softness F`, over the largest deflection.
pub fn nonlinearity(points: &[DeflectionPoint], softness: f64) -> f64 {
    let largest = points.iter().map(|p| p.deflection_m).fold(0.0, f64::max);
    points
        .iter()
        .map(|p| (p.deflection_m - softness * p.force_n).abs())
        .fold(0.0, f64::max)
        / largest
}

/// The ring calibration ([`crate::sim::HardwareConfig::ring_calibration`]) that makes rings built
/// for each softness of `softness_m_per_n` (increasing) measure it with `cfg`'s other parameters:
/// each ring's coefficient scaled by the ratio its test still misses, [`CALIBRATION_ROUNDS`]
/// times; the curves of the last round are returned with it.
pub fn calibrate_rings(
    softness_m_per_n: &[f64],
    cfg: &SimConfig,
    tick: &(dyn Fn() + Sync),
) -> Result<(Vec<[f64; 2]>, Vec<RingCurve>), SimError> {
    let mut cfg = cfg.clone();
    let hw = cfg
        .hardware
        .as_mut()
        .ok_or_else(|| SimError::InvalidConfig("the rings are the hardware model's".into()))?;
    let mut table: Vec<[f64; 2]> = softness_m_per_n
        .iter()
        .map(|&s| [s, hw.ring_coefficient(s)])
        .collect();
    let mut curves = Vec::new();
    for _ in 0..CALIBRATION_ROUNDS {
        if let Some(hw) = cfg.hardware.as_mut() {
            hw.ring_calibration = table.clone();
        }
        curves = softness_m_per_n
            .par_iter()
            .map(|&s| {
                let curve = measure_ring(s, &cfg);
                tick();
                curve
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        for (entry, curve) in table.iter_mut().zip(&curves) {
            entry[1] *= curve.softness_m_per_n / curve.nominal_softness_m_per_n;
        }
    }
    Ok((table, curves))
}

/// A fold measured over the runs of the noise model: every run's contact fraction per joint and
/// alpha per interior cell, and their means and standard deviations.
#[derive(Clone, Debug, Serialize)]
pub struct RunStats {
    pub contact_fraction: Vec<Vec<f64>>,
    pub alpha_deg: Vec<Vec<f64>>,
    pub contact_mean: Vec<f64>,
    pub contact_sd: Vec<f64>,
    pub alpha_mean_deg: Vec<f64>,
    pub alpha_sd_deg: Vec<f64>,
}

impl RunStats {
    fn of(outcomes: &[FoldOutcome]) -> Self {
        let contact: Vec<Vec<f64>> = outcomes
            .iter()
            .map(|o| o.contact_fraction.clone())
            .collect();
        let alpha: Vec<Vec<f64>> = outcomes.iter().map(|o| o.alpha_deg.clone()).collect();
        let stats = |runs: &[Vec<f64>]| -> (Vec<f64>, Vec<f64>) {
            let width = runs.first().map_or(0, Vec::len);
            (0..width)
                .map(|k| mean_and_sd(&runs.iter().map(|r| r[k]).collect::<Vec<_>>()))
                .unzip()
        };
        let (contact_mean, contact_sd) = stats(&contact);
        let (alpha_mean_deg, alpha_sd_deg) = stats(&alpha);
        Self {
            contact_fraction: contact,
            alpha_deg: alpha,
            contact_mean,
            contact_sd,
            alpha_mean_deg,
            alpha_sd_deg,
        }
    }
}

/// Folds `spread.runs` perturbed copies of every sequence (hardware sequences; copy `r` of
/// sequence `i` drawn from `seed + i` and run `r`), in parallel, on `backend`; `tick` once per
/// fold. The result does not depend on the number of threads.
pub fn fold_runs(
    sequences: &[Sequence],
    spread: &HardwareSpread,
    seed: u64,
    backend: Backend,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<RunStats>, SimError> {
    let jobs: Vec<(usize, usize)> = (0..sequences.len())
        .flat_map(|i| (0..spread.runs).map(move |r| (i, r)))
        .collect();
    let outcomes = jobs
        .par_iter()
        .map(|&(i, r)| {
            let copy = spread.perturbed(&sequences[i], seed.wrapping_add(i as u64), r)?;
            let outcome = fold(&copy.model()?, backend, &mut |_, _| {});
            tick();
            outcome
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok(outcomes.chunks(spread.runs).map(RunStats::of).collect())
}
