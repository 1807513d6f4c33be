//! Fabrication output: per cell the magnet pattern and the hardware softness preset, with the PDMS
//! ring that gives it (paper Supp. 2.1, Eq. 6-8).
//!
//! Assumptions, stated because the paper leaves them open: the PDMS ring fits inside the Ecoflex
//! cell (outer radius 24 mm, the cell's inner radius); Sylgard 184 has E = 1.8 MPa; the ring
//! alone sets the cell's hardware softness; Eq. 8 (F = S_ring h / d) is not dimensionally
//! consistent as printed, so the ring is taken as the linear spring F = S_ring d of Eq. 6
//! (S_ring = E I / D_m^3, D_m the mean diameter) with Eq. 7's I = pi/4 (r_o^4 - r_i^4).
use serde::Serialize;

use crate::sim::{CellType, QuadrantPoles, SoftnessPreset};

/// Young's modulus of PDMS Sylgard 184, Pa.
pub const PDMS_YOUNGS_MODULUS_PA: f64 = 1.8e6;
/// Outer radius of the PDMS ring, m.
pub const RING_OUTER_RADIUS_M: f64 = 0.024;

/// The paper's hardware softness of a preset (Table S1), m/N.
pub fn hardware_softness_m_per_n(preset: SoftnessPreset) -> f64 {
    match preset {
        SoftnessPreset::MaxSoft => 8.3e-2,
        SoftnessPreset::Soft => 2.8e-2,
        SoftnessPreset::Mid => 1.2e-2,
        SoftnessPreset::Stiff => 5.9e-3,
        SoftnessPreset::MaxStiff => 2.5e-3,
    }
}

/// A PDMS ring, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ring {
    pub outer_radius_m: f64,
    pub inner_radius_m: f64,
    pub wall_thickness_mm: f64,
}

/// The ring whose Eq. 6-7 stiffness is 1 / `softness_m_per_n`, by bisection on the inner radius
/// (stiffness falls monotonically as the wall thins).
pub fn ring_for_softness(softness_m_per_n: f64) -> Ring {
    let r_o = RING_OUTER_RADIUS_M;
    let stiffness = |r_i: f64| {
        let i = std::f64::consts::FRAC_PI_4 * (r_o.powi(4) - r_i.powi(4));
        PDMS_YOUNGS_MODULUS_PA * i / (r_o + r_i).powi(3)
    };
    let wanted = 1.0 / softness_m_per_n;
    let (mut lo, mut hi) = (0.0, r_o);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if stiffness(mid) > wanted {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let r_i = 0.5 * (lo + hi);
    Ring {
        outer_radius_m: r_o,
        inner_radius_m: r_i,
        wall_thickness_mm: (r_o - r_i) * 1e3,
    }
}

/// What to build for one cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellFabrication {
    #[serde(rename = "type")]
    pub cell_type: CellType,
    pub poles: QuadrantPoles,
    /// The hardware preset nearest (in log softness) to the designed softness.
    pub preset: SoftnessPreset,
    pub hardware_softness_m_per_n: f64,
    pub ring: Ring,
}

/// The preset nearest to `softness_m_per_n` in log softness.
pub fn nearest_preset(softness_m_per_n: f64) -> SoftnessPreset {
    let x = softness_m_per_n.ln();
    SoftnessPreset::ALL
        .into_iter()
        .min_by(|a, b| {
            (a.paper_softness_m_per_n().ln() - x)
                .abs()
                .total_cmp(&(b.paper_softness_m_per_n().ln() - x).abs())
        })
        .expect("five presets")
}

pub fn fabricate(cell_type: CellType, softness_m_per_n: f64) -> CellFabrication {
    let preset = nearest_preset(softness_m_per_n);
    let hw = hardware_softness_m_per_n(preset);
    CellFabrication {
        cell_type,
        poles: cell_type.quadrants(),
        preset,
        hardware_softness_m_per_n: hw,
        ring: ring_for_softness(hw),
    }
}
