//! Softness calibration (paper Supp. 1.1, Fig. S1b, Table S1): the force-deflection test on single
//! cells, and the softness it gives each pressure constant.
//!
//! The paper linearizes each curve "for the plotted range" of its Fig. S1b, whose axes end at some
//! deflection and some force ([`Window`]). Here every curve is loaded in six geometric steps up
//! to the end of that window: the force that deflects an ideal-gas cell by half its radius (`F =
//! 6.25 C (d/R)^3`, the law the test reproduces; the paper's hardware test went to a normalized
//! deflection of 0.5), or 200 N if that is less. Soft cells leave the window at its
//! deflection end, stiff ones at its force end. The softness is the least-squares slope of
//! deflection over force through the origin. The force end is fitted to the paper's fold angles
//! (docs/reproducing-the-paper.md): with deflection alone, softness is inversely proportional to
//! C over the whole range, and the stiffest preset folds to alpha 139 deg instead of the paper's
//! 148. The test runs on a membrane fine and stiff enough to be inextensible (48 bodies, 16
//! substeps): softness is a property of the cell, not of the solver.
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::numeric::{log_log_interpolate, log_spaced};
use crate::sim::deflection::{deflection_curve, linearized_softness, DeflectionPoint};
use crate::sim::{CellSpec, CellType, SimConfig, SimError, SoftnessPreset};

/// Errors of the calibration; one line each.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("preset {preset} ({softness_m_per_n} m/N) is outside the measured softness range")]
    PresetOutside {
        preset: &'static str,
        softness_m_per_n: f64,
    },
}

/// The plotted range of Fig. S1b that each curve is linearized over.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Window {
    /// Deflection at the end of the range, in cell radii (default 0.5, the hardware test's
    /// normalized deflection).
    pub range_end_radii: f64,
    /// Force at the end of the range, N (default 200, fitted to the paper's fold angles;
    /// infinite: the deflection alone ends every curve).
    pub load_range_end_n: f64,
}

impl Default for Window {
    fn default() -> Self {
        Self {
            range_end_radii: 0.5,
            load_range_end_n: 200.0,
        }
    }
}

/// Loads per curve.
pub const LOADS: usize = 6;
/// The first load as a fraction of the last.
pub const FIRST_LOAD_FRACTION: f64 = 0.05;

/// Simulation parameters of the calibration test.
pub fn calibration_config() -> SimConfig {
    SimConfig {
        membrane_bodies: 48,
        substeps: 16,
        ..SimConfig::default()
    }
}

/// The loads of a curve for pressure constant `c` (N) inside `window`, N, increasing.
pub fn loads(c: f64, window: &Window) -> Vec<f64> {
    let last = (6.25 * c * window.range_end_radii.powi(3)).min(window.load_range_end_n);
    let ratio = (1.0 / FIRST_LOAD_FRACTION).powf(1.0 / (LOADS - 1) as f64);
    (0..LOADS)
        .map(|k| last * FIRST_LOAD_FRACTION * ratio.powi(k as i32))
        .collect()
}

/// The force-deflection curve of a cell of pressure constant `c` (N) inside `window`, and its
/// softness, m/N.
pub fn measure_softness(c: f64, window: &Window) -> Result<(f64, Vec<DeflectionPoint>), SimError> {
    let cell = CellSpec {
        cell_type: CellType::A,
        softness: None,
        pressure_constant: Some(c),
    }
    .resolve(0)?;
    let curve = deflection_curve(cell, &loads(c, window), &calibration_config())?;
    Ok((linearized_softness(&curve), curve))
}

/// The pressure constant (N) whose cell measures `softness` (m/N) inside `window`, found by
/// secant steps on log softness against log C from the ideal-gas law's guess; within 0.1 %.
pub fn pressure_constant_for(softness: f64, window: &Window) -> Result<f64, SimError> {
    // The law F = 6.25 C (d/R)^3 linearized over a deflection range: softness ~ 1.6 / C for
    // R = 2 m at half a radius; the force end only makes C larger.
    let mut x0 = (1.613 / softness).ln();
    let mut y0 = measure_softness(x0.exp(), window)?.0.ln() - softness.ln();
    let mut x1 = x0 + if y0 > 0.0 { 0.3 } else { -0.3 };
    for _ in 0..12 {
        let y1 = measure_softness(x1.exp(), window)?.0.ln() - softness.ln();
        if y1.abs() < 1e-3 {
            return Ok(x1.exp());
        }
        let slope = if x1 != x0 {
            (y1 - y0) / (x1 - x0)
        } else {
            -1.0
        };
        let next = x1 - y1 / slope.min(-0.05);
        (x0, y0, x1) = (x1, y1, next);
    }
    Err(SimError::InvalidConfig(format!(
        "no pressure constant found for softness {softness} m/N in the calibration window"
    )))
}

/// Curves of the deflection sweep: Fig. S1b has 12; 16 keep the log-log interpolation of the
/// presets within 1 % across the kink where curves leave the plotted range at its force end
/// instead of its deflection end (12 left the stiff preset 5 % off).
pub const DEFLECTION_CURVES: usize = 16;

/// Pressure constants of the deflection sweep, N, log-spaced over the calibrated range.
pub fn sweep_pressure_constants() -> Vec<f64> {
    log_spaced(2.0, 5000.0, DEFLECTION_CURVES)
}

/// One curve of the deflection sweep.
#[derive(Clone, Debug, Serialize)]
pub struct DeflectionCurve {
    pub pressure_constant: f64,
    pub softness_m_per_n: f64,
    pub points: Vec<DeflectionPoint>,
}

/// A preset's pressure constant, interpolated on the sweep's curves.
#[derive(Clone, Debug, Serialize)]
pub struct PresetCalibration {
    pub pressure_constant: f64,
    /// Table S1's software softness, m/N.
    pub softness_m_per_n: f64,
    /// The softness the test measures again at the interpolated pressure constant, m/N.
    pub measured_softness_m_per_n: f64,
    pub points: Vec<DeflectionPoint>,
}

/// The deflection curve and softness of every pressure constant of `constants`, in parallel;
/// `on_curve` ticks once per curve.
pub fn measure_curves(
    constants: &[f64],
    window: &Window,
    on_curve: &(dyn Fn() + Sync),
) -> Result<Vec<DeflectionCurve>, SimError> {
    constants
        .par_iter()
        .map(|&c| {
            let (softness, points) = measure_softness(c, window)?;
            on_curve();
            Ok(DeflectionCurve {
                pressure_constant: c,
                softness_m_per_n: softness,
                points,
            })
        })
        .collect()
}

/// The pressure constant giving every preset its Table S1 softness, interpolated log-log on
/// `curves`, and measured again there: the check of the calibration. In the order of
/// [`SoftnessPreset::ALL`].
pub fn calibrate_presets(
    curves: &[DeflectionCurve],
    window: &Window,
) -> Result<Vec<(SoftnessPreset, PresetCalibration)>, CalibrationError> {
    let constants = SoftnessPreset::ALL
        .into_iter()
        .map(|p| {
            let s = p.paper_softness_m_per_n();
            log_log_interpolate(curves, |c| (c.softness_m_per_n, c.pressure_constant), s)
                .map(|c| (p, c))
                .ok_or(CalibrationError::PresetOutside {
                    preset: p.name(),
                    softness_m_per_n: s,
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let measured = constants
        .par_iter()
        .map(|(_, c)| measure_softness(*c, window))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(constants
        .into_iter()
        .zip(measured)
        .map(|((p, c), (measured, points))| {
            let calibration = PresetCalibration {
                pressure_constant: c,
                softness_m_per_n: p.paper_softness_m_per_n(),
                measured_softness_m_per_n: measured,
                points,
            };
            (p, calibration)
        })
        .collect())
}
