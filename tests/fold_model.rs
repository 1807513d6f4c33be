//! The fold lookup table as a forward model: its prediction of a chain against a full
//! simulation of the same chain, and its interpolation behaving as documented.
use softfold::characterize::sweep::chain;
use softfold::characterize::{FoldModel, FoldTable};
use softfold::design::{DesignConfig, LOW_MAGNET_FORCE_N};
use softfold::sim::{
    fold, measure, Backend, FoldDirection, SimConfig, Vec2, DEFAULT_MAGNET_FORCE_N,
};

/// Mean absolute turning-angle error allowed between the table's prediction and the full
/// simulation of a 6-cell chain, degrees. Measured: 2.6 deg (the table is made of isolated
/// three-cell folds; in a chain, neighbours' folds interact).
const MAX_MEAN_TURNING_ERROR_DEG: f64 = 5.0;

fn turning(centres: &[[f64; 2]]) -> Vec<f64> {
    let c: Vec<Vec2> = centres.iter().map(|p| Vec2::new(p[0], p[1])).collect();
    measure::turning_deg(&c)
}

#[test]
fn table_predicts_a_six_cell_chain() {
    let model = FoldModel::builtin().expect("the shipped table loads");
    let (lo, hi) = model.pressure_constant_range();
    let mid = (lo * hi).sqrt();
    let c = [lo, mid, hi, mid, lo, hi];
    use FoldDirection::{Down, Up};
    let dirs = [Up, Up, Down, Down, Up];
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let predicted = model
        .predict_centres(&c, &dirs, DEFAULT_MAGNET_FORCE_N, cfg.rest_pitch())
        .unwrap();
    let simulated = fold(
        &chain(&c, &dirs, DEFAULT_MAGNET_FORCE_N, &cfg).unwrap(),
        Backend::Rapier,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(simulated.settled, "the reference fold settles");
    let (p, s) = (turning(&predicted), turning(&simulated.centers));
    let mean = p.iter().zip(&s).map(|(a, b)| (a - b).abs()).sum::<f64>() / p.len() as f64;
    eprintln!("predicted {p:.1?}\nsimulated {s:.1?}\nmean |error| {mean:.2} deg");
    assert!(
        mean <= MAX_MEAN_TURNING_ERROR_DEG,
        "mean turning error {mean:.2} deg"
    );
    // Same-direction folds turn the chain hard, opposite ones leave it nearly straight.
    assert!(
        s[0] > 30.0 && s[2] < -30.0 && s[1].abs() < 20.0 && s[3].abs() < 20.0,
        "{s:?}"
    );
}

#[test]
fn interpolation_stays_between_grid_values_and_mirrors() {
    let model = FoldModel::builtin().unwrap();
    let table = model.table();
    let force = force_index(table, DEFAULT_MAGNET_FORCE_N);
    let (a, b) = (table.pressure_constants[1], table.pressure_constants[2]);
    let mid = (a * b).sqrt();
    use FoldDirection::{Down, Up};
    let up = model
        .triple(Up, Up, [mid, mid, mid], DEFAULT_MAGNET_FORCE_N)
        .unwrap()
        .turning_deg;
    let corners: Vec<f64> = (0..8_usize)
        .map(|bits| {
            table.same[table.index(
                force,
                [1 + (bits & 1), 1 + ((bits >> 1) & 1), 1 + ((bits >> 2) & 1)],
            )]
            .turning_deg
        })
        .collect();
    let (lo, hi) = corners
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    assert!(
        up >= lo - 1e-9 && up <= hi + 1e-9,
        "{up} within the grid cell's values [{lo}, {hi}]"
    );
    for c in [[mid, mid, mid], [a, mid, b]] {
        let up = model
            .triple(Up, Down, c, DEFAULT_MAGNET_FORCE_N)
            .unwrap()
            .turning_deg;
        let down = model
            .triple(Down, Up, c, DEFAULT_MAGNET_FORCE_N)
            .unwrap()
            .turning_deg;
        assert_eq!(up, -down, "mirror symmetry");
    }
    let below = table.pressure_constants[0] * 0.5;
    assert!(
        model
            .triple(Up, Up, [below, a, a], DEFAULT_MAGNET_FORCE_N)
            .is_err(),
        "outside the calibrated range is an error"
    );
}

fn force_index(table: &FoldTable, force_n: f64) -> usize {
    table
        .magnet_forces_n
        .iter()
        .position(|f| *f == force_n)
        .unwrap_or_else(|| panic!("the table has {force_n} N"))
}

#[test]
fn the_design_chooses_among_the_tables_forces() {
    let table = FoldModel::builtin().unwrap().table();
    assert_eq!(
        DesignConfig::default().magnet_forces_n,
        table.magnet_forces_n,
        "the design's default forces are the shipped table's"
    );
}

/// Weaker magnets pull the membranes together less: at every grid point of the table both joints
/// folding the same way turn the chain less at 1 N than at 2.5 N, and the cells stay farther
/// apart.
#[test]
fn weaker_magnets_fold_every_cell_less() {
    let table = FoldModel::builtin().unwrap().table();
    let (weak, strong) = (
        force_index(table, LOW_MAGNET_FORCE_N),
        force_index(table, DEFAULT_MAGNET_FORCE_N),
    );
    let k = table.pressure_constants.len();
    for c in (0..k * k * k).map(|i| [i / (k * k), (i / k) % k, i % k]) {
        let (w, s) = (
            table.same[table.index(weak, c)],
            table.same[table.index(strong, c)],
        );
        assert!(
            w.turning_deg + 5.0 < s.turning_deg,
            "{c:?}: {w:?} at 1 N against {s:?}"
        );
        assert!(
            w.pitch_before_m > s.pitch_before_m && w.pitch_after_m > s.pitch_after_m,
            "{c:?}: {w:?} against {s:?}"
        );
    }
}
