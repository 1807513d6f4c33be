//! The fold lookup table as a forward model: its prediction of a chain against a full
//! simulation of the same chain, and its interpolation behaving as documented.
use softfold::characterize::sweep::chain;
use softfold::characterize::{FoldModel, FoldTable, STRONG_MAGNET_FORCE_N, TABLE_SPREAD_FORCES_N};
use softfold::design::{DesignConfig, LOW_MAGNET_FORCE_N};
use softfold::sim::{
    fold, measure, Backend, FoldDirection, SimConfig, Vec2, DEFAULT_MAGNET_FORCE_N,
};

/// Mean absolute turning-angle error allowed between the table's prediction and the full
/// simulation of a 6-cell chain, degrees. Measured: 2.6 deg (the table is made of isolated
/// three-cell folds; in a chain, neighbours' folds interact).
const MAX_MEAN_TURNING_ERROR_DEG: f64 = 5.0;

/// How far a table entry folded again may lie from the stored one: turning, deg, and centre
/// distances, simulation m (a pitch is about 3.6).
const REGENERATED_TURNING_DEG: f64 = 0.01;
const REGENERATED_PITCH_M: f64 = 1e-4;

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

/// The shipped table holds the forces the design chooses among, the stronger magnets a design may
/// be asked for, and 10 % either side of each: the fabrication spread's magnets, which the success
/// estimate predicts.
#[test]
fn the_table_holds_the_designs_forces_and_their_spread() {
    let table = FoldModel::builtin().unwrap().table();
    assert_eq!(table.magnet_forces_n, TABLE_SPREAD_FORCES_N);
    let spread = DesignConfig::default().spread.magnet_force_rel;
    let forces = DesignConfig::default().forces_searched().to_vec();
    assert!(forces.contains(&STRONG_MAGNET_FORCE_N), "{forces:?}");
    for f in forces {
        for g in [f * (1.0 - spread), f, f * (1.0 + spread)] {
            assert!(
                table.magnet_forces_n.iter().any(|t| (t - g).abs() < 1e-9),
                "{g} N"
            );
        }
    }
}

/// Between a force and 10 % more, every like fold of the table turns further (by 0.1 to 2.5 deg)
/// and packs its cells closer on average (by 0.2 to 0.4 %; within 1.4 % at every grid point):
/// the spread's forces continue the table's smoothly.
#[test]
fn ten_percent_stronger_magnets_fold_a_little_further() {
    let table = FoldModel::builtin().unwrap().table();
    let k = table.pressure_constants.len();
    for (weak, strong) in [(0.45, 0.5), (0.5, 0.55), (1.35, 1.5), (1.5, 1.65)] {
        let (w, s) = (force_index(table, weak), force_index(table, strong));
        let mut closer = 0.0;
        for c in (0..k * k * k).map(|i| [i / (k * k), (i / k) % k, i % k]) {
            let (a, b) = (table.same[table.index(w, c)], table.same[table.index(s, c)]);
            let more = b.turning_deg - a.turning_deg;
            assert!(
                (0.05..3.0).contains(&more),
                "{c:?} at {weak} and {strong} N: {more}"
            );
            let shorter = a.pitch_before_m - b.pitch_before_m;
            assert!(
                shorter.abs() < 0.015 * a.pitch_before_m,
                "{c:?}: {a:?} {b:?}"
            );
            closer += shorter;
        }
        assert!(closer > 0.0, "{weak} to {strong} N: {closer}");
    }
}

/// Weaker magnets pull the membranes together less: at every grid point of the table both joints
/// folding the same way turn the chain less at 0.5 N than at 1.5 N (by 5 deg at least), and less
/// at 1.5 N than at 3 N (by 2.9 deg at least, measured; the softest cells gain least, their
/// contact already flat), and the cells stay farther apart.
#[test]
fn weaker_magnets_fold_every_cell_less() {
    let table = FoldModel::builtin().unwrap().table();
    let pairs = [
        (LOW_MAGNET_FORCE_N, DEFAULT_MAGNET_FORCE_N, 5.0),
        (DEFAULT_MAGNET_FORCE_N, STRONG_MAGNET_FORCE_N, 2.5),
    ];
    let k = table.pressure_constants.len();
    for (weak_n, strong_n, least_deg) in pairs {
        let (weak, strong) = (force_index(table, weak_n), force_index(table, strong_n));
        for c in (0..k * k * k).map(|i| [i / (k * k), (i / k) % k, i % k]) {
            let (w, s) = (
                table.same[table.index(weak, c)],
                table.same[table.index(strong, c)],
            );
            assert!(
                w.turning_deg + least_deg < s.turning_deg,
                "{c:?}: {w:?} at {weak_n} N against {s:?} at {strong_n} N"
            );
            assert!(
                w.pitch_before_m > s.pitch_before_m && w.pitch_after_m > s.pitch_after_m,
                "{c:?}: {w:?} against {s:?}"
            );
        }
    }
}

/// One entry of data/fold_table.json folded again now, with the parameters and backend the file
/// records, gives the stored fold: the shipped table still matches the model. The entry is an
/// opposite fold at the default force of a soft, a middling and a stiff cell, where the
/// membrane, the magnets and the pressure all shape the fold. Measured: 6e-5 deg and 2e-7 m
/// from the stored fold (not to the bit); a change to the model that moves a fold shows as
/// degrees and hundredths of a metre.
#[test]
fn a_regenerated_table_entry_matches_the_shipped_one() {
    use softfold::characterize::generate::{table_fold, TableGrid};
    let table = FoldModel::builtin()
        .expect("the shipped table loads")
        .table();
    let grid = TableGrid {
        magnet_forces_n: table.magnet_forces_n.clone(),
        pressure_constants: table.pressure_constants.clone(),
    };
    let force = force_index(table, DEFAULT_MAGNET_FORCE_N);
    let k = table.pressure_constants.len();
    let cells = [1, k / 2, k - 2];
    let entry = table.index(force, cells);
    // The opposite folds follow the same ones in the grid's order.
    let model = grid
        .model(grid.runs() / 2 + entry, &table.generated_with.sim)
        .unwrap();
    let outcome = fold(&model, table.generated_with.backend, &mut |_, _| {}).unwrap();
    assert!(outcome.settled);
    let (now, stored) = (table_fold(&outcome), table.opposite[entry]);
    let near = (now.turning_deg - stored.turning_deg).abs() <= REGENERATED_TURNING_DEG
        && (now.pitch_before_m - stored.pitch_before_m).abs() <= REGENERATED_PITCH_M
        && (now.pitch_after_m - stored.pitch_after_m).abs() <= REGENERATED_PITCH_M;
    assert!(near, "{cells:?}: folded {now:?}, stored {stored:?}");
}
