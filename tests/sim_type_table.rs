//! Every ordered pair of cell types folds to the side `fold_towards` names: the contact between
//! the two cells forms on the side of their pivot where the facing quadrants attract.
use rayon::prelude::*;
use softfold::sim::{
    fold, measure, Backend, CellType, ChainModel, FoldDirection, SimConfig, Softness,
    SoftnessPreset, Vec2,
};

use crate::common;

/// The side of the pivot on which cell 0 touches cell 1 in `positions`, as the signed distance
/// (simulation m) of the mean touching body of cell 0 from the chain axis through the pivot:
/// positive on the left of the chain direction (a fold up).
fn contact_side(model: &ChainModel, positions: &[Vec2]) -> f64 {
    let n = model.n;
    let reach = model.body_radius * (2.0 + model.cfg.contact_tolerance_body_radii);
    let (a, b) = (
        model.cell_bodies(positions, 0),
        model.cell_bodies(positions, 1),
    );
    let touching: Vec<Vec2> = a
        .iter()
        .filter(|p| b.iter().any(|q| (*p - q).norm() <= reach))
        .copied()
        .collect();
    assert!(!touching.is_empty(), "the two cells do not touch");
    let m = touching.iter().sum::<Vec2>() / touching.len() as f64;
    let pivot = 0.5 * (positions[0] + positions[n + n / 2]);
    let centres = measure::cell_centres(model, positions);
    let d = (centres[1] - centres[0]).normalize();
    d.perp(&(m - pivot))
}

#[test]
fn every_type_pair_folds_to_its_side() {
    let pairs: Vec<(CellType, CellType)> = CellType::ALL
        .iter()
        .flat_map(|&a| CellType::ALL.iter().map(move |&b| (a, b)))
        .collect();
    // The paper's protocol, 2000 steps of folding and 200 of measurement.
    let cfg = SimConfig::default();
    let sides: Vec<f64> = pairs
        .par_iter()
        .map(|&(a, b)| {
            let model = common::chain(
                &[a, b],
                Softness::Preset(SoftnessPreset::Mid),
                1.5,
                cfg.clone(),
            );
            let outcome = fold(&model, Backend::Rapier, &mut |_, _| {}).unwrap();
            let side = contact_side(&model, &outcome.final_positions);
            eprintln!(
                "{a:?}{b:?}: side {side:+.3} m, contact {:?}, expected {:?}",
                outcome.contact_fraction,
                a.fold_towards(b)
            );
            side
        })
        .collect();
    let r = SimConfig::default().cell_radius;
    let mut ups = 0;
    for (&(a, b), &side) in pairs.iter().zip(&sides) {
        let expected = a.fold_towards(b);
        // Clearly off the axis: a tenth of the cell radius.
        assert!(
            side.abs() > 0.1 * r,
            "{a:?}{b:?}: the contact is centred on the pivot ({side} m)"
        );
        let found = if side > 0.0 {
            FoldDirection::Up
        } else {
            FoldDirection::Down
        };
        assert_eq!(
            found, expected,
            "{a:?}{b:?}: contact on the {found:?} side ({side} m), fold_towards says {expected:?}"
        );
        ups += usize::from(expected == FoldDirection::Up);
    }
    assert_eq!(ups, 8, "{ups} of the 16 pairs fold up");
}
