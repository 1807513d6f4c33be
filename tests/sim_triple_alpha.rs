//! Three cells folding the same way at both joints (paper Fig. S3): the angle alpha at the middle
//! cell closes as the cells get softer, since soft cells flatten into a longer contact.
use softfold::sim::{
    fold, Backend, CellType, FoldDirection, FoldOutcome, SimConfig, Softness, SoftnessPreset,
};

mod common;

const MAGNET_FORCE_N: f64 = 1.5;

fn triple(preset: SoftnessPreset) -> FoldOutcome {
    let model = common::chain(
        &[CellType::A; 3],
        Softness::Preset(preset),
        MAGNET_FORCE_N,
        SimConfig::default(),
    );
    let outcome = fold(&model, Backend::Rapier, &mut |_, _| {}).unwrap();
    eprintln!(
        "{}: alpha {:?}, turning {:?}, contact {:?}, settled {}",
        preset.name(),
        outcome.alpha_deg,
        outcome.turning_deg,
        outcome.contact_fraction,
        outcome.settled
    );
    outcome
}

#[test]
fn alpha_closes_with_softness() {
    assert_eq!(CellType::A.fold_towards(CellType::A), FoldDirection::Down);
    let presets = [
        SoftnessPreset::MaxSoft,
        SoftnessPreset::Mid,
        SoftnessPreset::MaxStiff,
    ];
    let outcomes: Vec<FoldOutcome> = std::thread::scope(|s| {
        let handles: Vec<_> = presets
            .iter()
            .map(|&p| s.spawn(move || triple(p)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (p, o) in presets.iter().zip(&outcomes) {
        assert!(o.settled, "{}: not settled", p.name());
        let alpha = o.alpha_deg[0];
        assert!(
            alpha < 180.0 - 10.0,
            "{}: alpha {alpha} deg, the chain did not fold",
            p.name()
        );
        // A, A, A folds down at both joints: the chain turns right.
        assert!(
            o.turning_deg[0] < -10.0,
            "{}: turning {} deg, expected a right turn",
            p.name(),
            o.turning_deg[0]
        );
    }
    for (w, p) in outcomes.windows(2).zip(presets.windows(2)) {
        assert!(
            w[0].alpha_deg[0] < w[1].alpha_deg[0],
            "alpha {} deg for {} is not below {} deg for {}",
            w[0].alpha_deg[0],
            p[0].name(),
            w[1].alpha_deg[0],
            p[1].name()
        );
    }
}
