//! The hardware twin's cells (paper section 2 and Supp. 2.1): an Ecoflex 0030 ring, 55 mm across
//! the outside and 48 mm inside, with a PDMS ring inside it whose thickness sets the softness, 32
//! magnets cast into the wall, and Velcro pads on a bench. [`HardwareConfig`] holds every physical
//! parameter, in SI units or the units its names say; [`HardwareCell`] is one fabricated cell:
//! its ring's bending stiffness, its mass and its PDMS ring.
//!
//! The ring is an inextensible elastic membrane: the hinges of the chain machinery keep its
//! length, bending stiffness `EI` at every hinge resists changes of its curvature
//! ([`super::bending`]), and nothing resists a change of the area it encloses (the cell is
//! empty). Such a ring is a linear spring: pressed between two plates it deflects by
//! `(pi/4 - 2/pi) F R^3 / EI` (Timoshenko), so a cell's softness `s` maps to
//! `EI = RING_COMPLIANCE_COEFFICIENT R^3 / s`, with the coefficient measured by the deflection
//! test ([`super::deflection`]).
use serde::{Deserialize, Serialize};

use super::cell::SoftnessPreset;
use super::config::SimConfig;
use super::SimError;
use crate::numeric::log_log_extrapolate;

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

/// The small-load law of a thin ring between two plates, `s EI / R^3 = pi/4 - 2/pi`.
pub const THIN_RING_COMPLIANCE: f64 = std::f64::consts::FRAC_PI_4 - std::f64::consts::FRAC_2_PI;

/// Softness range of the twin's cells, m/N (stiffest, softest): the five rings of Table S1
/// (2.5e-3 to 8.3e-2) and a margin either side for designs and their perturbed copies.
pub const HARDWARE_SOFTNESS_RANGE_M_PER_N: (f64, f64) = (1.0e-3, 0.2);

/// Young's modulus of PDMS Sylgard 184, Pa.
pub const PDMS_YOUNGS_MODULUS_PA: f64 = 1.8e6;
/// Outer radius of the PDMS ring, m: the Ecoflex cell's inner radius.
pub const PDMS_RING_OUTER_RADIUS_M: f64 = 0.024;

/// Physical parameters of the fabricated cells, their magnets and the ground. Lengths in mm,
/// masses in g, unless the name says otherwise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HardwareConfig {
    /// Outer diameter of the Ecoflex 0030 ring, mm (default 55, the paper's 5.5 cm).
    pub ecoflex_outer_diameter_mm: f64,
    /// Inner diameter of the Ecoflex ring, mm (default 48): a 3.5 mm wall.
    pub ecoflex_inner_diameter_mm: f64,
    /// Height of the Ecoflex and PDMS rings, mm (default 10; the paper gives none). It sets the
    /// cells' masses only.
    pub ring_height_mm: f64,
    /// Density of Ecoflex 0030, kg/m^3 (default 1070, its specific gravity 1.07).
    pub ecoflex_density_kg_m3: f64,
    /// Density of PDMS Sylgard 184, kg/m^3 (default 1030).
    pub pdms_density_kg_m3: f64,
    /// Magnets on each quadrant section of a cell, evenly spaced along it (default 8: the
    /// paper's 32 per cell).
    pub magnets_per_quadrant: usize,
    /// Length of a magnet along its axis, mm (default 2, the 2x2 mm magnets): the distance of
    /// two magnets' centres when they touch end to end, where they pull with the holding force
    /// (the sequence's `magnet_force_n`; 150 g is 1.47 N, the paper's 1.5 N).
    pub magnet_length_mm: f64,
    /// Mass of one magnet, g (default 0.047: 2x2 mm of NdFeB at 7.5 g/cm^3).
    pub magnet_mass_g: f64,
    /// Depth of a magnet's centre below the cell's outer surface, mm (default 1.75, the middle
    /// of the 3.5 mm wall; calibrated, docs/reproducing-the-paper.md): magnets of two touching
    /// cells are twice this apart, so the force at contact is
    /// `holding force * (magnet_length / (2 depth))^4`. At least half a magnet length.
    pub magnet_depth_mm: f64,
    /// Gap the acrylic link holds between two neighbouring cells' walls at their pivot, mm
    /// (default 1.5; calibrated): the link is pinned halfway across it, so the cells turn about
    /// a point outside both walls.
    pub pivot_gap_mm: f64,
    /// Young's modulus of the Ecoflex 0030 wall, kPa (default 15; calibrated, against the data
    /// sheet's 69 kPa 100 % modulus): touching walls give way like a layer of it, two walls of 3.5 mm in
    /// series, until the magnets inside meet ([`super::twin`]).
    pub ecoflex_modulus_kpa: f64,
    /// Coulomb friction coefficient between the cells' Velcro pads and the bench (default 0.02;
    /// calibrated, the twin's one free parameter of the ground): the paper's chains of up to 16
    /// cells fold on its "low-friction ground" (Fig. 5c), and from 0.03 the middle joint of an
    /// arc of eight like-folding cells stays open (docs/reproducing-the-paper.md).
    /// Each membrane body carries its share of the cell's weight.
    pub friction_coefficient: f64,
    /// Speed below which the friction is regularised, m/s (default 1e-5): below it the friction
    /// force falls smoothly to zero, as viscous drag of `mu m g / speed`, so that it is a
    /// continuous function of velocity; a fold held by friction creeps at about this speed.
    pub friction_regularisation_m_per_s: f64,
    /// Gravity, m/s^2 (default 9.80665): the friction's normal force is the cell's weight.
    pub gravity_m_per_s2: f64,
    /// The rings' calibration: `[softness m/N, s EI / R^3]` pairs, softness increasing, such
    /// that a cell whose ring has bending stiffness `EI = c R^3 / s` (`R` the `cell_radius`)
    /// measures softness `s` in the deflection test with these parameters' walls (default: as
    /// `softfold characterize deflection --model hardware` measured them at the defaults;
    /// interpolated log-log, extended along the end segments). A thin ring alone would have
    /// `c = pi/4 - 2/pi = 0.149` throughout.
    pub ring_calibration: Vec<[f64; 2]>,
}

impl Default for HardwareConfig {
    fn default() -> Self {
        Self {
            ecoflex_outer_diameter_mm: 55.0,
            ecoflex_inner_diameter_mm: 48.0,
            ring_height_mm: 10.0,
            ecoflex_density_kg_m3: 1070.0,
            pdms_density_kg_m3: 1030.0,
            magnets_per_quadrant: 8,
            magnet_length_mm: 2.0,
            magnet_mass_g: 0.047,
            magnet_depth_mm: 1.75,
            pivot_gap_mm: 1.5,
            ecoflex_modulus_kpa: 15.0,
            friction_coefficient: 0.02,
            friction_regularisation_m_per_s: 1e-5,
            gravity_m_per_s2: STANDARD_GRAVITY_M_PER_S2,
            ring_calibration: vec![
                [2.5e-3, 0.22482],
                [5.9e-3, 0.22225],
                [1.2e-2, 0.21826],
                [2.8e-2, 0.20987],
                [8.3e-2, 0.19785],
            ],
        }
    }
}

impl HardwareConfig {
    /// Checks that every parameter is usable; the message names the field, the value and the
    /// bound.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("ecoflex_outer_diameter_mm", self.ecoflex_outer_diameter_mm),
            ("ecoflex_inner_diameter_mm", self.ecoflex_inner_diameter_mm),
            ("ring_height_mm", self.ring_height_mm),
            ("ecoflex_density_kg_m3", self.ecoflex_density_kg_m3),
            ("pdms_density_kg_m3", self.pdms_density_kg_m3),
            ("magnet_length_mm", self.magnet_length_mm),
            ("ecoflex_modulus_kpa", self.ecoflex_modulus_kpa),
            (
                "friction_regularisation_m_per_s",
                self.friction_regularisation_m_per_s,
            ),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "hardware.{name} must be a positive number, got {value}"
                ));
            }
        }
        for (name, value) in [
            ("pivot_gap_mm", self.pivot_gap_mm),
            ("magnet_mass_g", self.magnet_mass_g),
            ("friction_coefficient", self.friction_coefficient),
            ("gravity_m_per_s2", self.gravity_m_per_s2),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!(
                    "hardware.{name} must be a non-negative number, got {value}"
                ));
            }
        }
        if self.ecoflex_inner_diameter_mm >= self.ecoflex_outer_diameter_mm {
            return Err(format!(
                "hardware.ecoflex_inner_diameter_mm ({}) must be less than ecoflex_outer_diameter_mm ({})",
                self.ecoflex_inner_diameter_mm, self.ecoflex_outer_diameter_mm
            ));
        }
        if 2.0 * PDMS_RING_OUTER_RADIUS_M * 1e3 > self.ecoflex_inner_diameter_mm + 1e-9 {
            return Err(format!(
                "hardware.ecoflex_inner_diameter_mm must hold the {} mm PDMS ring, got {}",
                2.0 * PDMS_RING_OUTER_RADIUS_M * 1e3,
                self.ecoflex_inner_diameter_mm
            ));
        }
        let c = &self.ring_calibration;
        if c.len() < 2
            || c.iter().flatten().any(|v| !(v.is_finite() && *v > 0.0))
            || c.windows(2).any(|w| w[0][0] >= w[1][0])
        {
            return Err(
                "hardware.ring_calibration must be at least two [softness, coefficient] pairs of positive numbers, softness increasing"
                    .into(),
            );
        }
        if !(1..=64).contains(&self.magnets_per_quadrant) {
            return Err(format!(
                "hardware.magnets_per_quadrant must be from 1 to 64, got {}",
                self.magnets_per_quadrant
            ));
        }
        let depth = self.magnet_depth_mm;
        if !(depth.is_finite() && depth >= 0.5 * self.magnet_length_mm) {
            return Err(format!(
                "hardware.magnet_depth_mm must be at least half the magnet length ({} mm), got {depth}",
                0.5 * self.magnet_length_mm
            ));
        }
        Ok(())
    }

    /// Mass of the Ecoflex ring, kg.
    fn ecoflex_mass_kg(&self) -> f64 {
        let (outer, inner) = (
            0.5e-3 * self.ecoflex_outer_diameter_mm,
            0.5e-3 * self.ecoflex_inner_diameter_mm,
        );
        self.ecoflex_density_kg_m3
            * std::f64::consts::PI
            * (outer * outer - inner * inner)
            * self.ring_height_mm
            * 1e-3
    }

    /// The fabricated cell of softness `softness_m_per_n` in a chain simulated with `cfg`.
    pub fn cell(&self, softness_m_per_n: f64, cfg: &SimConfig) -> HardwareCell {
        let ring = pdms_ring_for_softness(softness_m_per_n);
        let (r_o, r_i) = (ring.outer_radius_m, ring.inner_radius_m);
        let pdms_mass_kg = self.pdms_density_kg_m3
            * std::f64::consts::PI
            * (r_o * r_o - r_i * r_i)
            * self.ring_height_mm
            * 1e-3;
        let magnets_kg = 4.0 * self.magnets_per_quadrant as f64 * self.magnet_mass_g * 1e-3;
        HardwareCell {
            softness_m_per_n,
            bending_stiffness_n_m2: self.ring_coefficient(softness_m_per_n)
                * cfg.cell_radius.powi(3)
                / softness_m_per_n,
            mass_kg: self.ecoflex_mass_kg() + pdms_mass_kg + magnets_kg,
            pdms_ring: ring,
        }
    }

    /// How far two touching walls give way before their magnets meet, m: twice the Ecoflex
    /// over a magnet's end.
    pub fn wall_give_m(&self) -> f64 {
        (2e-3 * self.magnet_depth_mm - 1e-3 * self.magnet_length_mm).max(0.0)
    }

    /// Stiffness of one Ecoflex wall pressed over a length `length` m, N/m: a layer of the wall's
    /// thickness and the rings' height.
    pub fn wall_stiffness_n_per_m(&self, length: f64) -> f64 {
        let thickness = 0.5e-3 * (self.ecoflex_outer_diameter_mm - self.ecoflex_inner_diameter_mm);
        1e3 * self.ecoflex_modulus_kpa * 1e-3 * self.ring_height_mm * length / thickness
    }

    /// `s EI / R^3` of a ring measuring softness `softness_m_per_n` ([`Self::ring_calibration`]).
    pub fn ring_coefficient(&self, softness_m_per_n: f64) -> f64 {
        log_log_extrapolate(&self.ring_calibration, |p| (p[0], p[1]), softness_m_per_n)
    }
}

/// One fabricated cell of the twin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HardwareCell {
    /// Its softness, m/N (the deflection test's).
    pub softness_m_per_n: f64,
    /// Bending stiffness `EI` of its ring, N m^2.
    pub bending_stiffness_n_m2: f64,
    /// Mass of the cell (Ecoflex ring, PDMS ring and magnets), kg.
    pub mass_kg: f64,
    /// The PDMS ring that gives it its softness.
    pub pdms_ring: Ring,
}

/// A PDMS ring, its radii in m and its wall in mm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ring {
    pub outer_radius_m: f64,
    pub inner_radius_m: f64,
    pub wall_thickness_mm: f64,
}

/// The PDMS ring whose stiffness by the paper's Eq. 6-7 is `1 / softness_m_per_n`, by bisection
/// on the inner radius (stiffness falls monotonically as the wall thins).
///
/// Eq. 6 gives `S_ring = E I / D_m^3` with Eq. 7's `I = pi/4 (r_o^4 - r_i^4)`, `D_m` the mean
/// diameter; Eq. 8 (`F = S_ring h / d`) is not dimensionally consistent as printed, so the ring is
/// taken as the linear spring `F = S_ring d`. Sylgard 184 is taken at E = 1.8 MPa and the ring
/// fills the Ecoflex cell (outer radius 24 mm).
pub fn pdms_ring_for_softness(softness_m_per_n: f64) -> Ring {
    let r_o = PDMS_RING_OUTER_RADIUS_M;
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

/// The hardware softness (m/N) of a cell of the paper model's softness `paper_m_per_n`: Table
/// S1's two columns, each preset's software softness to its hardware softness, interpolated
/// log-log (extrapolated along the end segments). The paper's own correspondence between its
/// simulator and its hardware.
pub fn hardware_softness_for_paper(paper_m_per_n: f64) -> f64 {
    log_log_extrapolate(
        &table_s1_increasing(),
        |&(paper, hw)| (paper, hw),
        paper_m_per_n,
    )
}

/// The inverse of [`hardware_softness_for_paper`].
pub fn paper_softness_for_hardware(hardware_m_per_n: f64) -> f64 {
    log_log_extrapolate(
        &table_s1_increasing(),
        |&(paper, hw)| (hw, paper),
        hardware_m_per_n,
    )
}

/// Table S1, (software, hardware) softness in m/N, stiffest first.
fn table_s1_increasing() -> Vec<(f64, f64)> {
    SoftnessPreset::ALL
        .iter()
        .rev()
        .map(|p| (p.paper_softness_m_per_n(), p.hardware_softness_m_per_n()))
        .collect()
}

/// Checks a twin's cell softness, m/N; the message names the bound.
pub fn check_hardware_softness(softness_m_per_n: f64) -> Result<(), SimError> {
    let (lo, hi) = HARDWARE_SOFTNESS_RANGE_M_PER_N;
    if softness_m_per_n >= lo && softness_m_per_n <= hi {
        Ok(())
    } else {
        Err(SimError::InvalidSequence(format!(
            "softness {softness_m_per_n} m/N is outside the hardware twin's range [{lo}, {hi}] m/N"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table S1's presets map onto each other, and softer paper cells onto softer hardware ones.
    #[test]
    fn table_s1_maps_the_presets_onto_each_other() {
        for p in SoftnessPreset::ALL {
            let hw = hardware_softness_for_paper(p.paper_softness_m_per_n());
            assert!((hw / p.hardware_softness_m_per_n() - 1.0).abs() < 1e-12);
            let back = paper_softness_for_hardware(hw);
            assert!((back / p.paper_softness_m_per_n() - 1.0).abs() < 1e-12);
        }
        assert!(hardware_softness_for_paper(0.05) < hardware_softness_for_paper(0.06));
    }

    /// Stiffer cells are heavier: their PDMS ring is thicker.
    #[test]
    fn stiffer_cells_are_heavier() {
        let (hw, cfg) = (HardwareConfig::default(), SimConfig::hardware_twin());
        let soft = hw.cell(SoftnessPreset::MaxSoft.hardware_softness_m_per_n(), &cfg);
        let stiff = hw.cell(SoftnessPreset::MaxStiff.hardware_softness_m_per_n(), &cfg);
        assert!(stiff.mass_kg > soft.mass_kg);
        assert!(stiff.pdms_ring.wall_thickness_mm > soft.pdms_ring.wall_thickness_mm);
        assert!(stiff.bending_stiffness_n_m2 > soft.bending_stiffness_n_m2);
        // Eq. 6-7 give the softest ring a wall of 17 micrometres and the stiffest 0.57 mm.
        assert!((soft.pdms_ring.wall_thickness_mm - 0.017).abs() < 0.001);
        assert!((stiff.pdms_ring.wall_thickness_mm - 0.566).abs() < 0.001);
    }
}
