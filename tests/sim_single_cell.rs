//! A single free cell at rest stays at rest: no force of the model (pressure, damping) may make
//! it drift, shrink, swell or tear, for the stiffest and the softest preset.
use softfold::sim::{measure, Backend, CellType, SimConfig, Softness, SoftnessPreset};

use crate::common;

/// Long enough to expose a slow leak or drift (83 s of simulated time at 60 Hz).
const STEPS: usize = 5000;

fn rest(preset: SoftnessPreset) {
    let model = common::chain(
        &[CellType::A],
        Softness::Preset(preset),
        1.5,
        SimConfig::default(),
    );
    let start = measure::cell_centres(&model, &model.straight_chain())[0];
    let mut sim = Backend::Rapier.start(&model);
    for step in 1..=STEPS {
        sim.step();
        let positions = sim.positions();
        assert!(
            positions.iter().all(|p| p.x.is_finite() && p.y.is_finite()),
            "{}: non-finite position at step {step}",
            preset.name()
        );
        let area = measure::area_ratios(&model, positions)[0];
        assert!(
            (area - 1.0).abs() < 0.02,
            "{}: area ratio {area} at step {step}",
            preset.name()
        );
        let (gap, _) = measure::widest_hinge_gap(&model, positions);
        assert!(
            gap < model.body_radius,
            "{}: hinge open by {gap} m at step {step}",
            preset.name()
        );
    }
    let positions = sim.positions();
    let drift = (measure::cell_centres(&model, positions)[0] - start).norm();
    assert!(
        drift < 1e-3 * model.cfg.cell_radius,
        "{}: the resting cell drifted by {drift} m",
        preset.name()
    );
    let (_, vmax) = measure::kinetic_energy_and_max_speed(&model, sim.velocities());
    assert!(
        vmax < 1e-3,
        "{}: a membrane body of the resting cell moves at {vmax} m/s",
        preset.name()
    );
}

#[test]
fn stiffest_cell_at_rest_keeps_its_shape() {
    rest(SoftnessPreset::MaxStiff);
}

#[test]
fn softest_cell_at_rest_keeps_its_shape() {
    rest(SoftnessPreset::MaxSoft);
}
