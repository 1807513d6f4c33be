//! The simulator is deterministic: the same chain folds to bit-identical results.
use softfold::sim::{
    fold, Backend, CellSpec, CellType, ChainModel, FoldOutcome, SimConfig, Softness, SoftnessPreset,
};

fn run() -> (String, Vec<[u64; 2]>) {
    let specs = [
        (CellType::A, SoftnessPreset::MaxSoft),
        (CellType::B, SoftnessPreset::Mid),
        (CellType::D, SoftnessPreset::MaxStiff),
    ];
    let cells = specs
        .iter()
        .enumerate()
        .map(|(i, &(t, p))| {
            CellSpec {
                cell_type: t,
                softness: Some(Softness::Preset(p)),
                pressure_constant: None,
            }
            .resolve(i)
            .unwrap()
        })
        .collect();
    let model = ChainModel::new(cells, 1.5, SimConfig::default()).unwrap();
    let outcome: FoldOutcome = fold(&model, Backend::Rapier, &mut |_, _| {}).unwrap();
    // `final_positions` is not serialised: compare its bits separately.
    let bits = outcome
        .final_positions
        .iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits()])
        .collect();
    (serde_json::to_string(&outcome).unwrap(), bits)
}

#[test]
fn same_chain_folds_bit_identically() {
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(run);
        let b = run();
        (a.join().unwrap(), b)
    });
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    assert!(!a.1.is_empty());
}
