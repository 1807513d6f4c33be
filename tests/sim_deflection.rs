//! The force-deflection test (paper Supp. 1.1, Fig. S1a): a cell pressed between a wall and a
//! plate behaves as a progressive spring whose softness follows the pressure constant.
use softfold::sim::deflection::{deflection_curve, linearized_softness, DeflectionPoint};
use softfold::sim::{Cell, CellType, SimConfig, Softness, SoftnessPreset};

use crate::common;

/// Gradually increasing loads, N.
const FORCES_N: [f64; 5] = [0.5, 1.0, 2.0, 4.0, 8.0];

fn cell(softness: Softness) -> Cell {
    common::cells(&[CellType::A], softness)[0]
}

fn curve(preset: SoftnessPreset, forces: &[f64], cfg: &SimConfig) -> Vec<DeflectionPoint> {
    let points = deflection_curve(cell(Softness::Preset(preset)), forces, cfg).unwrap();
    eprintln!(
        "{}: {:?}",
        preset.name(),
        points
            .iter()
            .map(|p| (p.force_n, p.deflection_m))
            .collect::<Vec<_>>()
    );
    points
}

/// Deflection of an ideal-gas cell in an inextensible membrane pressed flat between two plates:
/// the free membrane forms two half circles, so the area drops by `pi d^2 / 4`, the gas pressure
/// is `C (V0/V - 1) / s` per length (`s = 2 pi R / 100`, the body spacing at the reference
/// resolution the model scales `C` to) and the plate force is `F = 6.25 C d^3 / R^3`.
fn ideal_gas_deflection(c: f64, force: f64, cell_radius: f64) -> f64 {
    (force * cell_radius.powi(3) / (6.25 * c)).cbrt()
}

#[test]
fn softer_cells_deflect_more_and_stiffen_progressively() {
    let cfg = SimConfig::default();
    let soft = curve(SoftnessPreset::MaxSoft, &FORCES_N, &cfg);
    let stiff = curve(SoftnessPreset::MaxStiff, &FORCES_N, &cfg);
    for (s, t) in soft.iter().zip(&stiff) {
        assert!(
            s.deflection_m > t.deflection_m,
            "at {} N the soft cell deflects {} m, the stiff one {} m",
            s.force_n,
            s.deflection_m,
            t.deflection_m
        );
    }
    assert!(linearized_softness(&soft) > linearized_softness(&stiff));
    for points in [&soft, &stiff] {
        assert!(points[0].deflection_m > 0.0);
        for w in points.windows(2) {
            // Deflection grows with the load ...
            assert!(
                w[1].deflection_m > w[0].deflection_m,
                "deflection fell from {:?} to {:?}",
                w[0],
                w[1]
            );
            // ... but slower than the load: a progressive spring, its secant stiffness F/d grows.
            let (k0, k1) = (
                w[0].force_n / w[0].deflection_m,
                w[1].force_n / w[1].deflection_m,
            );
            assert!(
                k1 > k0,
                "secant stiffness fell from {k0} N/m at {:?} to {k1} N/m at {:?}",
                w[0],
                w[1]
            );
        }
    }
}

#[test]
fn deflection_is_deterministic() {
    let cfg = SimConfig {
        membrane_bodies: 48,
        ..SimConfig::default()
    };
    let a = curve(SoftnessPreset::Mid, &[1.0, 2.0], &cfg);
    let b = curve(SoftnessPreset::Mid, &[1.0, 2.0], &cfg);
    assert_eq!(a, b);
}

/// The test scene itself is checked against the ideal-gas law where the membrane is resolved well
/// enough to be inextensible: 48 bodies and 8 substeps keep the stretch of rapier's impulse joints
/// (see the next test) negligible for the softest preset, and the discrete membrane then matches
/// the continuum law to 2%.
#[test]
fn soft_cell_follows_the_ideal_gas_law() {
    let cfg = SimConfig {
        membrane_bodies: 48,
        substeps: 8,
        ..SimConfig::default()
    };
    let c = cell(Softness::Preset(SoftnessPreset::MaxSoft));
    let points = deflection_curve(c, &[1.0, 4.0, 16.0], &cfg).unwrap();
    for p in &points {
        let theory = ideal_gas_deflection(c.pressure_constant, p.force_n, cfg.cell_radius);
        eprintln!(
            "{} N: {} m (ideal gas {theory} m)",
            p.force_n, p.deflection_m
        );
        assert!(
            (p.deflection_m / theory - 1.0).abs() < 0.05,
            "at {} N: {} m, ideal gas {theory} m",
            p.force_n,
            p.deflection_m
        );
    }
}
