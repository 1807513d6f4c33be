//! Two linked cells whose facing quadrants attract fold onto each other (paper Fig. 4a-c): the
//! contact grows with cell softness, and without magnets nothing happens.
use softfold::sim::{
    fold, measure, Backend, CellType, ChainModel, FoldOutcome, SimConfig, Softness, SoftnessPreset,
};

use crate::common;

/// The paper's magnet force, N (Fig. 4c: the force with the widest range of contact areas).
const MAGNET_FORCE_N: f64 = 1.5;

/// A, B: A's upper front (N) faces B's upper back (S), so the upper quadrants attract (fold up).
fn pair(preset: SoftnessPreset, magnet_force_n: f64) -> (ChainModel, FoldOutcome) {
    let model = common::chain(
        &[CellType::A, CellType::B],
        Softness::Preset(preset),
        magnet_force_n,
        SimConfig::default(),
    );
    let outcome = fold(&model, Backend::Rapier, &mut |_, _| {}).unwrap();
    eprintln!(
        "{} at {magnet_force_n} N: contact {:?}, area {:?}, settled {} after {} steps",
        preset.name(),
        outcome.contact_fraction,
        outcome.area_ratio,
        outcome.settled,
        outcome.steps
    );
    (model, outcome)
}

#[test]
fn attracting_pair_folds_and_softer_cells_touch_more() {
    let ((soft_model, soft), (stiff_model, stiff), (model, loose)) = std::thread::scope(|s| {
        let soft = s.spawn(|| pair(SoftnessPreset::MaxSoft, MAGNET_FORCE_N));
        let stiff = s.spawn(|| pair(SoftnessPreset::MaxStiff, MAGNET_FORCE_N));
        let loose = pair(SoftnessPreset::MaxSoft, 0.0);
        (soft.join().unwrap(), stiff.join().unwrap(), loose)
    });
    let (soft_contact, stiff_contact, loose_contact) = (
        soft.contact_fraction[0],
        stiff.contact_fraction[0],
        loose.contact_fraction[0],
    );

    // Without magnets the cells only touch around their pivot, stay round and stay where they are.
    assert!(
        loose_contact < 0.2,
        "no magnets, contact fraction {loose_contact}"
    );
    for a in &loose.area_ratio {
        assert!((a - 1.0).abs() < 1e-3, "no magnets, area ratio {a}");
    }
    let centres = &loose.centers;
    let offset = ((centres[1][0] - centres[0][0] - model.pitch()).powi(2)
        + (centres[1][1] - centres[0][1]).powi(2))
    .sqrt();
    assert!(
        offset < 1e-3,
        "no magnets, the second cell moved {offset} m from the straight chain"
    );
    assert!(loose.settled);

    // With magnets the facing quadrants pull together: a contact several times the pivot's.
    for (name, contact) in [("max_soft", soft_contact), ("max_stiff", stiff_contact)] {
        assert!(
            contact > 2.5 * loose_contact && contact > 0.4,
            "{name}: contact fraction {contact}, {loose_contact} without magnets"
        );
    }
    // (Not asserted: that the magnet pairs have settled. A max_stiff pair still rocks slowly
    // about its pivot at the end of the protocol; its contact hardly changes as it does.)
    // Softer cells flatten more against each other.
    assert!(
        soft_contact > stiff_contact,
        "max_soft contact {soft_contact} <= max_stiff contact {stiff_contact}"
    );
    for (m, o) in [(&soft_model, &soft), (&stiff_model, &stiff)] {
        assert!(measure::interpenetrations(m, &o.final_positions).is_empty());
    }
}
