//! Folding until settled stops a run as soon as the chain has come to rest, and what it then
//! measures is what a much longer fixed run measures; a chain still moving is not called settled.
use softfold::characterize::sweep::chain;
use softfold::sim::{
    fold, measure, Backend, FoldDirection, FoldOutcome, SimConfig, SoftnessPreset, Vec2,
    DEFAULT_MAGNET_FORCE_N,
};

use FoldDirection::Up;
use SoftnessPreset::{MaxSoft, MaxStiff, Mid};

/// The paper's fixed protocol, folding this long: long enough for short chains to be at rest
/// (measured: their contact and alpha hardly change after 2000 steps, and not at all after 3000).
const LONG_FOLD_STEPS: usize = 6000;
/// Tolerances of an early-stopped fold against the long run: one membrane body of contact
/// (0.02), and alpha. Measured with the default settle criterion: no difference at all for these
/// chains (contact 0.000, alpha within 0.01 deg).
const CONTACT_TOLERANCE: f64 = 0.02;
const ALPHA_TOLERANCE_DEG: f64 = 1.0;

fn fold_chain(
    backend: Backend,
    presets: &[SoftnessPreset],
    directions: &[FoldDirection],
    magnet_force_n: f64,
    cfg: &SimConfig,
) -> FoldOutcome {
    let pressure_constants: Vec<f64> = presets
        .iter()
        .map(|p| p.pressure_constant().unwrap())
        .collect();
    let model = chain(&pressure_constants, directions, magnet_force_n, cfg).unwrap();
    fold(&model, backend, &mut |_, _| {}).unwrap()
}

fn until_settled() -> SimConfig {
    SimConfig {
        until_settled: true,
        ..SimConfig::default()
    }
}

fn long_fixed_run() -> SimConfig {
    SimConfig {
        fold_steps: LONG_FOLD_STEPS,
        ..SimConfig::default()
    }
}

/// Folds the chain both ways (in parallel) and checks the early stop against the long run.
fn early_stop_matches_long_run(
    name: &str,
    backend: Backend,
    presets: &[SoftnessPreset],
    directions: &[FoldDirection],
    magnet_force_n: f64,
) -> (FoldOutcome, FoldOutcome) {
    let (early, long) = std::thread::scope(|s| {
        let long = s.spawn(|| {
            fold_chain(
                backend,
                presets,
                directions,
                magnet_force_n,
                &long_fixed_run(),
            )
        });
        let early = fold_chain(
            backend,
            presets,
            directions,
            magnet_force_n,
            &until_settled(),
        );
        (early, long.join().unwrap())
    });
    eprintln!(
        "{name}, {backend:?}: until settled {} steps, contact {:?}, alpha {:?}; fixed {} steps, contact {:?}, alpha {:?}",
        early.steps,
        early.contact_fraction,
        early.alpha_deg,
        long.steps,
        long.contact_fraction,
        long.alpha_deg
    );
    assert!(early.settled && long.settled, "{name}: both runs settle");
    let cfg = SimConfig::default();
    assert_eq!(
        long.steps,
        LONG_FOLD_STEPS + cfg.measure_steps,
        "{name}: the fixed protocol runs exactly fold_steps + measure_steps"
    );
    assert!(
        early.steps < long.steps,
        "{name}: stopping when settled takes {} steps, the long run {}",
        early.steps,
        long.steps
    );
    for (e, l) in early.contact_fraction.iter().zip(&long.contact_fraction) {
        assert!(
            (e - l).abs() <= CONTACT_TOLERANCE,
            "{name}: contact {e} when stopped early, {l} after the long run"
        );
    }
    for (e, l) in early.alpha_deg.iter().zip(&long.alpha_deg) {
        assert!(
            (e - l).abs() <= ALPHA_TOLERANCE_DEG,
            "{name}: alpha {e} deg when stopped early, {l} deg after the long run"
        );
    }
    (early, long)
}

/// Two max_soft cells at the default 1.5 N first snap half closed, bounce back (a moment at rest)
/// and then creep into contact for another thousand steps at cell speeds near `settle_speed`: the
/// settle window must outlast the bounce (a criterion on speed alone was reverted for stopping
/// this pair too early). Measured: stopping after 200 steps below `settle_speed` alone, the fast
/// backend measures a contact 0.19 short (0.05 for rapier); a 300-step window with a 0.03 m
/// bound, 0.15 short.
#[test]
fn a_soft_pair_stops_early_with_the_contact_of_a_long_run_not_at_its_bounce() {
    for backend in [Backend::Fast, Backend::Rapier] {
        let (early, _) = early_stop_matches_long_run(
            "soft pair",
            backend,
            &[MaxSoft, MaxSoft],
            &[Up],
            DEFAULT_MAGNET_FORCE_N,
        );
        // Measured (rapier): 1296 steps, fewer than the paper's 2200.
        assert!(early.steps < 2200, "{backend:?}: {} steps", early.steps);
    }
}

#[test]
fn three_cells_stop_early_with_the_alpha_of_a_long_run() {
    let (early, _) = early_stop_matches_long_run(
        "3 cells",
        Backend::Rapier,
        &[MaxSoft, Mid, MaxStiff],
        &[Up, Up],
        DEFAULT_MAGNET_FORCE_N,
    );
    assert!(early.alpha_deg[0] < 170.0, "the chain folded");
}

/// Cut off while it still creeps into contact (it settles after 1865 steps), the pair at
/// 1.5 N is reported as not settled, after exactly `max_steps`.
#[test]
fn a_chain_that_runs_out_of_steps_is_not_settled() {
    let cfg = SimConfig {
        max_steps: 1000,
        ..until_settled()
    };
    let o = fold_chain(Backend::Rapier, &[MaxSoft, MaxSoft], &[Up], 1.5, &cfg);
    assert!(!o.settled, "still creeping at step {}", o.steps);
    assert_eq!(o.steps, 1000);
}

/// Without magnets nothing moves: the chain has settled as soon as one settle window has passed.
#[test]
fn a_chain_at_rest_settles_after_one_window() {
    let cfg = until_settled();
    let o = fold_chain(Backend::Rapier, &[Mid, Mid, Mid], &[Up, Up], 0.0, &cfg);
    assert!(o.settled);
    assert_eq!(o.steps, cfg.settle_window_steps + cfg.measure_steps);
}

/// A chain that turns and drifts as a whole has not changed shape and has no shape speed; one
/// that bends has.
#[test]
fn shape_change_and_speed_ignore_rigid_motion() {
    let before: Vec<Vec2> = [[0.0, 0.0], [3.6, 0.0], [5.4, 3.1], [9.0, 3.1]]
        .iter()
        .map(|p| Vec2::new(p[0], p[1]))
        .collect();
    let turn = nalgebra::Rotation2::new(0.7);
    let moved: Vec<Vec2> = before
        .iter()
        .map(|p| turn * p + Vec2::new(-4.0, 12.5))
        .collect();
    assert!(measure::max_shape_change(&before, &moved) < 1e-12);
    let mut bent = moved.clone();
    bent[3] += turn * Vec2::new(0.0, 0.1);
    let change = measure::max_shape_change(&before, &bent);
    assert!(
        change > 0.02 && change < 0.1,
        "the end cell moved 0.1 m sideways: shape change {change}"
    );

    // Turning at 0.3 rad/s about the origin while drifting: the velocity of each centre.
    let rigid: Vec<Vec2> = before
        .iter()
        .map(|p| Vec2::new(0.5, -0.2) + 0.3 * Vec2::new(-p.y, p.x))
        .collect();
    assert!(measure::max_shape_speed(&before, &rigid) < 1e-12);
    let mut bending = rigid.clone();
    bending[3] += Vec2::new(0.0, 0.05);
    let speed = measure::max_shape_speed(&before, &bending);
    assert!(
        speed > 0.01 && speed < 0.05,
        "the end cell bends away at 0.05 m/s: shape speed {speed}"
    );
}
