//! A 16-cell chain of mixed types and softness folds until it settles, without going unstable,
//! without crushing or inflating any cell and without cells passing through each other.
use softfold::benchmark::mixed_chain;
use softfold::sim::{fold, measure, Backend, SimConfig};

/// Area ratios a settled cell keeps: an inextensible ring holds at most its round area; the
/// softest cells, pressed by two neighbours, lose up to 8 % (measured).
const AREA_BAND: (f64, f64) = (0.88, 1.0 + 1e-9);

#[test]
fn mixed_sixteen_cell_chain_settles_cleanly() {
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let model = mixed_chain(16, 1.5).model(&cfg).unwrap();
    let mut checked = 0;
    let outcome = fold(&model, Backend::Fast, &mut |step, positions| {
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
        assert!(
            (AREA_BAND.0..=AREA_BAND.1).contains(a),
            "cell {i}: area ratio {a}"
        );
    }
    let found = measure::interpenetrations(&model, &outcome.final_positions);
    assert!(
        found.is_empty(),
        "after the fold: membrane bodies inside other cells: {found:?}"
    );
}
