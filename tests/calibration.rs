//! The softness calibration written into the code reproduces the paper's Table S1: re-measuring
//! the extreme presets with the force-deflection test gives their software softness.
use softfold::characterize::calibration::{measure_softness, Window};
use softfold::sim::SoftnessPreset;

/// Allowed relative difference from Table S1 (the bound).
const TOLERANCE: f64 = 0.15;

#[test]
fn extreme_presets_measure_their_table_s1_softness() {
    for preset in [SoftnessPreset::MaxSoft, SoftnessPreset::MaxStiff] {
        let c = preset.pressure_constant().unwrap();
        let (measured, curve) = measure_softness(c, &Window::default()).unwrap();
        let paper = preset.paper_softness_m_per_n();
        eprintln!(
            "{}: C = {c:.1} N, measured {measured:.4e} m/N, paper {paper:.1e}",
            preset.name()
        );
        assert!(
            (measured / paper - 1.0).abs() <= TOLERANCE,
            "{}: {measured:.4e} vs {paper:.1e}",
            preset.name()
        );
        // A progressive spring: the secant stiffness grows with the load.
        let secant: Vec<f64> = curve.iter().map(|p| p.force_n / p.deflection_m).collect();
        assert!(secant.windows(2).all(|w| w[1] > w[0]), "{secant:?}");
    }
}

#[test]
fn softness_maps_to_pressure_constants_monotonically_and_rejects_the_uncalibrated() {
    let c: Vec<f64> = SoftnessPreset::ALL
        .iter()
        .map(|p| p.pressure_constant().unwrap())
        .collect();
    assert!(
        c.windows(2).all(|w| w[1] > w[0]),
        "softer presets have lower pressure constants: {c:?}"
    );
    use softfold::sim::cell::{calibrated_softness_range, pressure_constant_for_softness};
    let (lo, hi) = calibrated_softness_range();
    assert!(
        pressure_constant_for_softness(lo).is_ok() && pressure_constant_for_softness(hi).is_ok()
    );
    assert!(
        pressure_constant_for_softness(lo * (1.0 - 1e-6)).is_err(),
        "stiffer than calibrated"
    );
    assert!(
        pressure_constant_for_softness(hi * (1.0 + 1e-6)).is_err(),
        "softer than calibrated"
    );
}
