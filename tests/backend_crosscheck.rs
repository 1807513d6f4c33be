//! The fast backend against the rapier reference: the same chains folded by both must settle to
//! the same fold angles and contacts, and the fast backend must keep cell areas and never let
//! cells interpenetrate.
use softfold::sim::measure::interpenetrations;
use softfold::sim::{
    fold, Backend, CellSpec, CellType, ChainModel, FoldOutcome, SimConfig, Softness, SoftnessPreset,
};

use CellType::{A, B, C, D};
use SoftnessPreset::{MaxSoft, MaxStiff, Mid, Soft, Stiff};

/// Tolerances on fold angle alpha (per interior cell) and contact fraction (per joint) against
/// the reference, for states at rest. Measured (default SimConfig, N = 100): mean |d alpha| 3.3
/// deg (3 cells), 2.5 deg with max 3.8 (6 cells), 3.8 deg with max 7.8 (16 cells); |d contact| at
/// most 0.02 (pairs) and 0.06 (6 and 16 cells); after the softness calibration (presets C = 39.5
/// to 2310 N) at 2.5 N, 16 cells: 3.8 deg mean, 7.7 max, contact 0.10 at one joint (five membrane
/// bodies). The fast backend folds slightly tighter.
const MEAN_ALPHA_DEG: f64 = 5.0;
const MAX_ALPHA_DEG: f64 = 10.0;
const MAX_CONTACT: f64 = 0.12;
/// Area ratio every cell of the fast backend must keep.
const AREA_BAND: (f64, f64) = (0.95, 1.05);

fn chain(cells: &[(CellType, SoftnessPreset)], cfg: SimConfig) -> ChainModel {
    let cells = cells
        .iter()
        .enumerate()
        .map(|(i, &(cell_type, p))| {
            CellSpec {
                cell_type,
                softness: Some(Softness::Preset(p)),
                pressure_constant: None,
            }
            .resolve(i)
            .unwrap()
        })
        .collect();
    ChainModel::new(cells, 1.5, cfg).unwrap()
}

/// Folds `model` with both backends and checks the fast one against the settled reference.
fn cross_check(name: &str, model: &ChainModel) {
    let run = |backend| {
        fold(model, backend, &mut |_, _| {}).unwrap_or_else(|e| panic!("{name}, {backend:?}: {e}"))
    };
    let (reference, fast): (FoldOutcome, FoldOutcome) = (run(Backend::Rapier), run(Backend::Fast));
    for (outcome, backend) in [(&reference, "reference"), (&fast, "fast backend")] {
        assert!(
            outcome.settled,
            "{name}: the {backend} has not settled after {} steps",
            outcome.steps
        );
    }
    let d_alpha: Vec<f64> = reference
        .alpha_deg
        .iter()
        .zip(&fast.alpha_deg)
        .map(|(r, f)| (r - f).abs())
        .collect();
    let d_contact: Vec<f64> = reference
        .contact_fraction
        .iter()
        .zip(&fast.contact_fraction)
        .map(|(r, f)| (r - f).abs())
        .collect();
    let mean_alpha = d_alpha.iter().sum::<f64>() / d_alpha.len().max(1) as f64;
    let max_alpha = d_alpha.iter().copied().fold(0.0, f64::max);
    let max_contact = d_contact.iter().copied().fold(0.0, f64::max);
    println!("{name}: |d alpha| mean {mean_alpha:.2} max {max_alpha:.2} deg, |d contact| max {max_contact:.3}");
    println!(
        "  alpha   reference {:?}\n          fast      {:?}",
        rounded(&reference.alpha_deg, 1.0),
        rounded(&fast.alpha_deg, 1.0)
    );
    println!(
        "  contact reference {:?}\n          fast      {:?}",
        rounded(&reference.contact_fraction, 0.01),
        rounded(&fast.contact_fraction, 0.01)
    );
    assert!(
        mean_alpha <= MEAN_ALPHA_DEG && max_alpha <= MAX_ALPHA_DEG,
        "{name}: alpha differs by {d_alpha:?} deg"
    );
    assert!(
        max_contact <= MAX_CONTACT,
        "{name}: contact fraction differs by {d_contact:?}"
    );
    assert!(
        fast.area_ratio
            .iter()
            .all(|a| (AREA_BAND.0..=AREA_BAND.1).contains(a)),
        "{name}: area ratios {:?}",
        fast.area_ratio
    );
    let overlaps = interpenetrations(model, &fast.final_positions);
    assert!(
        overlaps.is_empty(),
        "{name}: cells interpenetrate: {overlaps:?}"
    );
}

/// The default configuration, folding until the chain has settled, so that both backends are
/// compared at rest rather than mid-swing.
fn settled() -> SimConfig {
    SimConfig {
        until_settled: true,
        ..SimConfig::default()
    }
}

fn rounded(values: &[f64], step: f64) -> Vec<f64> {
    values.iter().map(|v| (v / step).round() * step).collect()
}

#[test]
fn pairs() {
    let cfg = settled();
    cross_check(
        "A-B max_soft",
        &chain(&[(A, MaxSoft), (B, MaxSoft)], cfg.clone()),
    );
    cross_check(
        "B-A max_stiff/soft",
        &chain(&[(B, MaxStiff), (A, Soft)], cfg),
    );
}

#[test]
fn triple() {
    let cfg = settled();
    cross_check(
        "A-B-B soft/stiff/soft",
        &chain(&[(A, Soft), (B, Stiff), (B, Soft)], cfg),
    );
}

#[test]
fn six_cells() {
    let cells = [
        (A, MaxSoft),
        (B, Soft),
        (B, Mid),
        (A, Stiff),
        (C, MaxStiff),
        (D, MaxSoft),
    ];
    cross_check("6 cells", &chain(&cells, settled()));
}

/// A 16-cell chain folds from its ends inwards and needs several thousand steps to settle.
#[test]
fn sixteen_cells() {
    let types = [A, B, B, A, C, D, D, C];
    let cells: Vec<_> = (0..16)
        .map(|i| (types[i % 8], SoftnessPreset::ALL[i % 5]))
        .collect();
    cross_check("16 cells", &chain(&cells, settled()));
}
