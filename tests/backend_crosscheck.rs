//! The fast backend against the rapier reference, each at a setting where it has converged on the
//! chain (`softfold bench convergence`, docs/benchmarks.md): the same benchmark chains must come
//! to rest with the same fold angles and contacts, within 1 deg mean and 3 deg max of alpha and
//! 0.03 of contact, and the fast backend must keep cell areas and never let cells
//! interpenetrate. The V chain is the design on which the two once disagreed by 20 to 25 deg
//! per cell; the 16-cell chain and the chain folding onto itself take rapier 8 to 15 minutes at
//! its converged setting and are checked by the benchmark only.
use softfold::benchmark::{accuracy_chains, convergence_chains, v_chain, BenchChain};
use softfold::sim::measure::interpenetrations;
use softfold::sim::{fold, Backend, FoldOutcome, SimConfig};

const MEAN_ALPHA_DEG: f64 = 1.0;
const MAX_ALPHA_DEG: f64 = 3.0;
const MAX_CONTACT: f64 = 0.03;
/// Area ratio every cell of the fast backend must keep.
const AREA_BAND: (f64, f64) = (0.85, 1.02);

/// Folds `chain` on the fast backend with `fast_substeps` and on rapier with `rapier_substeps`,
/// both until settled, and checks that they agree. Returns the reference's fold and the fast
/// backend's configuration.
fn cross_check(
    chain: &BenchChain,
    fast_substeps: usize,
    rapier_substeps: usize,
) -> (FoldOutcome, SimConfig) {
    let name = &chain.name;
    let settled = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let reference_cfg = SimConfig {
        substeps: rapier_substeps,
        ..settled.clone()
    };
    let run = |backend, cfg: &SimConfig| {
        let model = chain.model(cfg).unwrap();
        let outcome = fold(&model, backend, &mut |_, _| {})
            .unwrap_or_else(|e| panic!("{name}, {backend:?}: {e}"));
        (model, outcome)
    };
    let (_, reference) = run(Backend::Rapier, &reference_cfg);
    let fast_cfg = SimConfig {
        substeps: fast_substeps,
        ..settled.clone()
    };
    let (model, fast) = run(Backend::Fast, &fast_cfg);
    for (outcome, backend) in [(&reference, "reference"), (&fast, "fast backend")] {
        assert!(
            outcome.settled,
            "{name}: the {backend} has not settled after {} steps",
            outcome.steps
        );
    }
    assert_alike(name, &reference, &fast);
    check_sound(name, &model, &fast);
    (reference, fast_cfg)
}

/// Alpha and contact of two folds of one chain within the bounds.
fn assert_alike(name: &str, reference: &FoldOutcome, fast: &FoldOutcome) {
    let d_alpha = differences(&reference.alpha_deg, &fast.alpha_deg);
    let d_contact = differences(&reference.contact_fraction, &fast.contact_fraction);
    let mean_alpha = d_alpha.iter().sum::<f64>() / d_alpha.len().max(1) as f64;
    let max_alpha = d_alpha.iter().copied().fold(0.0, f64::max);
    let max_contact = d_contact.iter().copied().fold(0.0, f64::max);
    println!("{name}: |d alpha| mean {mean_alpha:.2} max {max_alpha:.2} deg, |d contact| max {max_contact:.3}");
    print_both("alpha", &reference.alpha_deg, &fast.alpha_deg, 0.1);
    print_both(
        "contact",
        &reference.contact_fraction,
        &fast.contact_fraction,
        0.01,
    );
    assert!(
        mean_alpha <= MEAN_ALPHA_DEG && max_alpha <= MAX_ALPHA_DEG,
        "{name}: alpha differs by {d_alpha:?} deg"
    );
    assert!(
        max_contact <= MAX_CONTACT,
        "{name}: contact fraction differs by {d_contact:?}"
    );
}

fn differences(a: &[f64], b: &[f64]) -> Vec<f64> {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).collect()
}

fn print_both(what: &str, reference: &[f64], fast: &[f64], step: f64) {
    let rounded = |v: &[f64]| {
        v.iter()
            .map(|x| (x / step).round() * step)
            .collect::<Vec<_>>()
    };
    println!(
        "  {what:8} reference {:?}\n           fast      {:?}",
        rounded(reference),
        rounded(fast)
    );
}

/// Cells keep their area within the band and never overlap.
fn check_sound(name: &str, model: &softfold::sim::ChainModel, outcome: &FoldOutcome) {
    assert!(
        outcome
            .area_ratio
            .iter()
            .all(|a| (AREA_BAND.0..=AREA_BAND.1).contains(a)),
        "{name}: area ratios {:?}",
        outcome.area_ratio
    );
    let overlaps = interpenetrations(model, &outcome.final_positions);
    assert!(
        overlaps.is_empty(),
        "{name}: cells interpenetrate: {overlaps:?}"
    );
}

fn benchmark(name: &str) -> BenchChain {
    convergence_chains()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no benchmark chain {name}"))
}

#[test]
fn soft_pair() {
    cross_check(
        &benchmark("max_soft pair"),
        SimConfig::default().substeps,
        8,
    );
}

/// Stiff cells are where rapier's iterative joints converge last: 32 substeps.
#[test]
fn stiff_pair() {
    cross_check(
        &benchmark("max_stiff pair"),
        SimConfig::default().substeps,
        32,
    );
}

#[test]
fn three_cells() {
    cross_check(&accuracy_chains(1.5)[0], SimConfig::default().substeps, 16);
}

#[test]
fn six_cells() {
    cross_check(&accuracy_chains(1.5)[1], SimConfig::default().substeps, 16);
}

/// The design on which rapier's recycled contacts once held two corner cells 25 deg short. Its
/// last cells are four times softer than max_soft, and the fast backend needs 16 substeps to
/// settle their nearly straight end joint as rapier does (at 4 it rests 1.5 deg straighter, with
/// 0.05 less contact).
///
/// Started at rest from rapier's rest state (whose soft contacts let bodies overlap a little),
/// the fast backend must stay there: its joints' quasi-Newton passes once diverged from it.
#[test]
fn v_chain_folds_alike() {
    let chain = v_chain();
    let (reference, fast_cfg) = cross_check(&chain, 16, 2);
    let model = chain
        .model(&fast_cfg)
        .unwrap()
        .with_start_positions(reference.final_positions.clone())
        .unwrap();
    let swapped = fold(&model, Backend::Fast, &mut |_, _| {})
        .unwrap_or_else(|e| panic!("fast backend from rapier's rest state: {e}"));
    assert_alike("fast from rapier's rest state", &reference, &swapped);
    check_sound("fast from rapier's rest state", &model, &swapped);
}
