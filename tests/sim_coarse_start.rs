//! A fold with a coarse start (`SimConfig::coarse_start`) is the coarse fold to rest continued at
//! the fold's own setting: it comes to rest where the fold from straight at that setting does, in
//! fewer steps at that setting, holding each cell's volume as that fold does.
use softfold::benchmark::{accuracy_chains, mixed_chain};
use softfold::sim::chain::resample_membranes;
use softfold::sim::{
    continue_fold, fold, with_safe_settings, Backend, ChainModel, FoldOutcome, SimConfig,
    SimSetting, Vec2, DEFAULT_MAGNET_FORCE_N,
};

/// The design's screening setting, the coarse start of its verification.
const SCREENING: SimSetting = SimSetting {
    backend: Backend::Fast,
    membrane_bodies: 64,
    substeps: 1,
};

/// The default setting (fast, N = 100, 4 substeps) folded until settled, from `coarse_start`'s
/// rest state if given.
fn settled(coarse_start: Option<SimSetting>) -> SimConfig {
    SimConfig {
        until_settled: true,
        coarse_start,
        ..SimConfig::default()
    }
}

fn fold_chain(cells: usize, cfg: &SimConfig) -> (ChainModel, FoldOutcome) {
    let model = mixed_chain(cells, DEFAULT_MAGNET_FORCE_N)
        .model(cfg)
        .unwrap();
    let outcome = fold(&model, Backend::Fast, &mut |_, _| {}).unwrap();
    (model, outcome)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_coarse_start_is_the_coarse_fold_to_rest_continued() {
    let (model, staged) = fold_chain(3, &settled(Some(SCREENING)));
    let (_, coarse) = fold_chain(3, &SCREENING.apply(&settled(None)));
    let continued = continue_fold(&model, Backend::Fast, &coarse, &mut |_, _| {}).unwrap();
    assert_eq!(
        staged, continued,
        "the staged fold is not the coarse fold continued"
    );
    assert_eq!(staged.coarse_start_steps, coarse.steps);
    assert!(staged.steps > coarse.steps && staged.settled);
    assert_eq!(staged.final_positions.len(), model.num_bodies());
    assert!(staged.peak_kinetic_energy_j >= coarse.peak_kinetic_energy_j);
}

#[test]
fn a_coarse_start_rests_where_the_fold_from_straight_does_in_fewer_steps() {
    let ((_, direct), (_, staged)) = std::thread::scope(|s| {
        let direct = s.spawn(|| fold_chain(6, &settled(None)));
        let staged = fold_chain(6, &settled(Some(SCREENING)));
        (direct.join().unwrap(), staged)
    });
    let d_alpha = max_abs_diff(&direct.alpha_deg, &staged.alpha_deg);
    let d_contact = max_abs_diff(&direct.contact_fraction, &staged.contact_fraction);
    let d_area = max_abs_diff(&direct.area_ratio, &staged.area_ratio);
    let own_steps = staged.steps - staged.coarse_start_steps;
    eprintln!(
        "6 cells: |d alpha| <= {d_alpha:.3} deg, |d contact| <= {d_contact:.4}, |d area| <= {d_area:.4}; \
         {own_steps} steps at N = 100 after {} at N = 64, against {} from straight",
        staged.coarse_start_steps, direct.steps
    );
    assert!(staged.settled && direct.settled);
    // Measured: 0.66 deg, 0.029 contact (the contacts keep some of their length at N = 64),
    // 0.005 area ratio, against the converged reference 0.59 deg and 0.028 where the fold from
    // straight is within 0.16 deg and 0.001 (docs/experiments/2026-12-coarse-start.md).
    assert!(d_alpha < 1.0, "alpha moved {d_alpha} deg");
    assert!(d_contact < 0.05, "contact moved {d_contact}");
    assert!(d_area < 0.01, "area ratio moved {d_area}");
    assert!(
        own_steps < direct.steps,
        "{own_steps} steps at the fold's own setting, {} from straight",
        direct.steps
    );
}

#[test]
fn resampled_membranes_stay_on_their_rings_and_keep_the_pivot_bodies() {
    let cfg = |n| SimConfig {
        membrane_bodies: n,
        ..SimConfig::default()
    };
    let chain = mixed_chain(3, DEFAULT_MAGNET_FORCE_N);
    let coarse = chain.model(&cfg(64)).unwrap();
    let fine = chain.model(&cfg(100)).unwrap();
    let straight = coarse.straight_chain();
    let resampled = resample_membranes(&straight, 64, 100);
    assert_eq!(resampled.len(), fine.num_bodies());
    // A chord of the 64-gon lies inside the circle by at most r (1 - cos(pi / 64)).
    let r = coarse.cfg.cell_radius;
    let sag = r * (1.0 - (std::f64::consts::PI / 64.0).cos());
    for cell in 0..3 {
        let ring = &straight[cell * 64..(cell + 1) * 64];
        let centre = ring.iter().sum::<Vec2>() / 64.0;
        for k in 0..100 {
            let distance = (resampled[cell * 100 + k] - centre).norm();
            assert!(
                distance <= r + 1e-12 && distance >= r - sag - 1e-12,
                "cell {cell} body {k} at {distance} m from the centre"
            );
        }
        // The pivots hold the front (body 0) and the back (body n / 2).
        for (from, to) in [(0, 0), (32, 50)] {
            let moved = (resampled[cell * 100 + to] - ring[from]).norm();
            assert!(moved < 1e-12, "cell {cell}: body {to} moved {moved} m");
        }
    }
    let exact = fine.straight_chain();
    assert_eq!(resample_membranes(&exact, 100, 100), exact);
}

#[test]
fn a_coarse_start_needs_a_fold_to_rest_and_a_valid_setting() {
    let fixed = SimConfig {
        coarse_start: Some(SCREENING),
        ..SimConfig::default()
    };
    let err = fixed.validate().unwrap_err().to_string();
    assert!(err.contains("coarse_start needs until_settled"), "{err}");
    let odd = settled(Some(SimSetting {
        membrane_bodies: 30,
        ..SCREENING
    }));
    let err = odd.validate().unwrap_err().to_string();
    assert!(
        err.contains("coarse_start: membrane_bodies must be a multiple of 4"),
        "{err}"
    );
}

/// A coarse start that goes unstable names itself, and the retry with more substeps gives both
/// stages more (1 substep at N = 100 is too few for the 3-cell chain, `bench convergence`).
#[test]
fn an_unstable_coarse_start_is_retried_with_more_substeps_in_both_stages() {
    let too_few = SimSetting {
        backend: Backend::Fast,
        membrane_bodies: 100,
        substeps: 1,
    };
    let three_cells = &accuracy_chains(DEFAULT_MAGNET_FORCE_N)[0];
    let model = three_cells.model(&settled(Some(too_few))).unwrap();
    let run = with_safe_settings(model, |m| fold(m, Backend::Fast, &mut |_, _| {})).unwrap();
    let safe = run.safe_settings.expect("the coarse start went unstable");
    assert!(
        safe.reason
            .contains("(in the coarse start, fast backend, N = 100, 1 substep)"),
        "{}",
        safe.reason
    );
    assert_eq!(run.model.cfg.substeps, 8);
    assert_eq!(run.model.cfg.coarse_start.map(|c| c.substeps), Some(2));
    assert!(run.result.settled && run.result.coarse_start_steps > 0);
}
