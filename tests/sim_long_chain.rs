//! A 16-cell chain of mixed types and softness folds until it settles, without going unstable,
//! without crushing or inflating any cell and without cells passing through each other.
use softfold::sim::{
    fold, measure, Backend, CellSpec, CellType, ChainModel, SimConfig, Softness, SoftnessPreset,
};

const TYPES: &str = "ABBACDDCABBACDDC";

#[test]
fn mixed_sixteen_cell_chain_settles_cleanly() {
    let presets = [
        SoftnessPreset::MaxSoft,
        SoftnessPreset::Mid,
        SoftnessPreset::MaxStiff,
        SoftnessPreset::Soft,
        SoftnessPreset::Stiff,
    ];
    let cells = TYPES
        .chars()
        .enumerate()
        .map(|(i, c)| {
            let cell_type = match c {
                'A' => CellType::A,
                'B' => CellType::B,
                'C' => CellType::C,
                _ => CellType::D,
            };
            CellSpec {
                cell_type,
                softness: Some(Softness::Preset(presets[i % presets.len()])),
                pressure_constant: None,
            }
            .resolve(i)
            .unwrap()
        })
        .collect();
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let model = ChainModel::new(cells, 1.5, cfg).unwrap();
    let mut checked = 0;
    let outcome = fold(&model, Backend::Rapier, &mut |step, positions| {
        if step % 100 == 0 {
            let found = measure::interpenetrations(&model, positions);
            assert!(
                found.is_empty(),
                "step {step}: membrane bodies inside other cells: {found:?}"
            );
            checked += 1;
        }
    })
    .unwrap_or_else(|e| panic!("the fold failed: {e}"));
    eprintln!(
        "{} steps, settled {}, turning {:?}, contact {:?}, area {:?}",
        outcome.steps,
        outcome.settled,
        outcome
            .turning_deg
            .iter()
            .map(|t| t.round())
            .collect::<Vec<_>>(),
        outcome.contact_fraction,
        outcome.area_ratio
    );
    assert!(checked >= 20);
    assert!(outcome.settled, "not settled after {} steps", outcome.steps);
    for (i, a) in outcome.area_ratio.iter().enumerate() {
        assert!((0.95..=1.05).contains(a), "cell {i}: area ratio {a}");
    }
    let found = measure::interpenetrations(&model, &outcome.final_positions);
    assert!(
        found.is_empty(),
        "after the fold: membrane bodies inside other cells: {found:?}"
    );
}
