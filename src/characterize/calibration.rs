//! Softness calibration (paper Supp. 1.1, Fig. S1b, Table S1): the force-deflection test on single
//! cells, and the softness it gives each pressure constant.
//!
//! The paper linearizes each curve "for the plotted range". Here every curve is loaded in six
//! geometric steps up to the force that deflects an ideal-gas cell by a quarter of its radius
//! (`F = 6.25 C (d/R)^3`, the law the test reproduces), and the softness is the least-squares
//! slope of deflection over force through the origin. The test runs on a membrane fine and stiff
//! enough to be inextensible (48 bodies, 16 substeps): softness is a property of the cell, not of
//! the solver.
use crate::sim::deflection::{deflection_curve, linearized_softness, DeflectionPoint};
use crate::sim::{CellSpec, CellType, SimConfig, SimError};

/// Deflection at the end of the plotted range, in cell radii.
pub const RANGE_END_RADII: f64 = 0.25;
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

/// The loads of a curve for pressure constant `c` (N), N, increasing.
pub fn loads(c: f64) -> Vec<f64> {
    let last = 6.25 * c * RANGE_END_RADII.powi(3);
    let ratio = (1.0 / FIRST_LOAD_FRACTION).powf(1.0 / (LOADS - 1) as f64);
    (0..LOADS)
        .map(|k| last * FIRST_LOAD_FRACTION * ratio.powi(k as i32))
        .collect()
}

/// The force-deflection curve of a cell of pressure constant `c` (N) and its softness, m/N.
pub fn measure_softness(c: f64) -> Result<(f64, Vec<DeflectionPoint>), SimError> {
    let cell = CellSpec {
        cell_type: CellType::A,
        softness: None,
        pressure_constant: Some(c),
    }
    .resolve(0)?;
    let curve = deflection_curve(cell, &loads(c), &calibration_config())?;
    Ok((linearized_softness(&curve), curve))
}
