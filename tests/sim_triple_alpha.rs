//! Three cells folding the same way at both joints (paper Fig. S3): the angle alpha at the middle
//! cell closes as the cells get softer, since soft cells flatten into a longer contact.
use softfold::sim::{
    fold, Backend, CellType, FoldDirection, FoldOutcome, SimConfig, Softness, SoftnessPreset,
};

use crate::common;

const MAGNET_FORCE_N: f64 = 1.5;
/// Alpha of three cells at max and min softness in the paper's simulator (Fig. S3b), deg.
const PAPER_ALPHA_MAX_SOFT_DEG: f64 = 87.0;
const PAPER_ALPHA_MAX_STIFF_DEG: f64 = 148.0;
/// How far this model's alpha may lie from the paper's, deg (measured here: +10.7 at max_soft,
/// -11.7 at max_stiff).
const ALPHA_RESIDUAL_DEG: f64 = 15.0;
/// The least closing from max_stiff to max_soft, deg: half the paper's 61 (measured here 38.6).
const MIN_ALPHA_RANGE_DEG: f64 = 30.0;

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
    // The paper's simulator (Fig. S3b) spans 87 deg at max softness to 148 deg at min softness;
    // this model, at 1.5 N and the default fold protocol, 98 to 136 deg.
    let (softest, stiffest) = (outcomes[0].alpha_deg[0], outcomes[2].alpha_deg[0]);
    assert!(
        (softest - PAPER_ALPHA_MAX_SOFT_DEG).abs() <= ALPHA_RESIDUAL_DEG,
        "max_soft alpha {softest} deg, the paper's {PAPER_ALPHA_MAX_SOFT_DEG}"
    );
    assert!(
        (stiffest - PAPER_ALPHA_MAX_STIFF_DEG).abs() <= ALPHA_RESIDUAL_DEG,
        "max_stiff alpha {stiffest} deg, the paper's {PAPER_ALPHA_MAX_STIFF_DEG}"
    );
    assert!(
        stiffest - softest >= MIN_ALPHA_RANGE_DEG,
        "softness closes alpha by only {} deg",
        stiffest - softest
    );
}
