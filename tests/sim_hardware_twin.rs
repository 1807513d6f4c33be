//! The hardware twin (`--model hardware`): its rings are linear springs of Table S1's hardware
//! softness, its folds follow the fabricated cells' trends at 1.5 N (Fig. 4d, Fig. S3c), its
//! ground friction is Coulomb's and takes energy out, its walls do not pass through each other,
//! and its runs do not depend on the number of threads.
use softfold::characterize::hardware::{fold_runs, measure_ring};
use softfold::sim::bending;
use softfold::sim::friction::kept;
use softfold::sim::{
    fold, Backend, CellSpec, CellType, FoldOutcome, HardwareSpread, Sequence, SimConfig, Softness,
    SoftnessPreset, Vec2,
};

/// The hardware's magnets: 150 g of holding force.
const MAGNET_FORCE_N: f64 = 1.5;

/// A chain of like-folding (upward) twin's cells of one preset, folded until settled.
fn chain(cells: usize, preset: SoftnessPreset) -> Sequence {
    Sequence {
        cells: (0..cells)
            .map(|i| CellSpec {
                cell_type: if i == 0 { CellType::A } else { CellType::B },
                softness: Some(Softness::Preset(preset)),
                pressure_constant: None,
            })
            .collect(),
        magnet_force_n: MAGNET_FORCE_N,
        sim: SimConfig {
            until_settled: true,
            ..SimConfig::hardware_twin()
        },
        initial_joint_angles_deg: Vec::new(),
    }
}

fn folded(sequence: &Sequence) -> FoldOutcome {
    let outcome = fold(&sequence.model().unwrap(), Backend::Fast, &mut |_, _| {}).unwrap();
    assert!(outcome.settled, "{outcome:?}");
    outcome
}

/// Pressed between two plates up to half its radius of deflection (the paper's range), each
/// extreme ring measures Table S1's hardware softness within 15 % and stays a linear spring: no
/// reading farther from the fitted line than 12 % of the largest deflection (an ideal-gas cell,
/// `F ~ d^3`, is about 30 % off it).
#[test]
fn rings_are_linear_springs_of_table_s1_softness() {
    let cfg = SimConfig::hardware_twin();
    for preset in [SoftnessPreset::MaxStiff, SoftnessPreset::MaxSoft] {
        let table_s1 = preset.hardware_softness_m_per_n();
        let ring = measure_ring(table_s1, &cfg).unwrap();
        eprintln!(
            "{}: softness {:.4e} m/N (Table S1 {table_s1:.1e}), nonlinearity {:.3}",
            preset.name(),
            ring.softness_m_per_n,
            ring.nonlinearity
        );
        assert!((ring.softness_m_per_n / table_s1 - 1.0).abs() < 0.15);
        assert!(ring.nonlinearity < 0.12, "{}", ring.nonlinearity);
        let largest = ring.points.last().unwrap();
        assert!(largest.deflection_m > 0.4 * cfg.cell_radius);
    }
}

/// At 1.5 N two max_stiff cells touch over 0.35 +- 0.07 of a quarter circumference (Fig. 4d) and
/// two max_soft cells over more; alpha of three cells falls with softness, from 140 +- 6 deg at
/// max_stiff (Fig. S3c). The walls of touching cells give way, but their cores never pass
/// through each other.
#[test]
fn softer_cells_fold_further_and_walls_do_not_interpenetrate() {
    let presets = [
        SoftnessPreset::MaxStiff,
        SoftnessPreset::Soft,
        SoftnessPreset::MaxSoft,
    ];
    let (pairs, triples): (Vec<_>, Vec<_>) = std::thread::scope(|s| {
        let pairs = s.spawn(|| {
            [SoftnessPreset::MaxStiff, SoftnessPreset::MaxSoft].map(|p| folded(&chain(2, p)))
        });
        let triples: Vec<_> = presets
            .iter()
            .map(|&p| {
                let sequence = chain(3, p);
                let model = sequence.model().unwrap();
                (model, folded(&sequence))
            })
            .collect();
        (pairs.join().unwrap().to_vec(), triples)
    });
    let contact: Vec<f64> = pairs.iter().map(|o| o.contact_fraction[0]).collect();
    let alpha: Vec<f64> = triples.iter().map(|(_, o)| o.alpha_deg[0]).collect();
    eprintln!("contact max_stiff, max_soft {contact:?}; alpha max_stiff, soft, max_soft {alpha:?}");
    assert!((contact[0] - 0.35).abs() <= 0.07);
    assert!(contact[1] > contact[0] + 0.1);
    assert!((alpha[0] - 140.0).abs() <= 6.0);
    assert!(alpha.windows(2).all(|w| w[1] < w[0] - 2.0), "{alpha:?}");
    for (model, outcome) in &triples {
        let x = &outcome.final_positions;
        let core = model.contact_diameter();
        let n = model.n;
        let closest = (0..x.len())
            .flat_map(|a| (a + 1..x.len()).map(move |b| (a, b)))
            .filter(|(a, b)| a / n != b / n)
            .map(|(a, b)| (x[a] - x[b]).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest > 0.95 * core,
            "{closest} m against a core of {core} m"
        );
    }
}

/// The paper's fabricated chains of up to 16 cells fold into its letters on a "low-friction
/// ground" with the final configurations of its frictionless simulator (Fig. 5b, c): on the
/// twin's bench every joint of an arc of eight like-folding max_stiff cells closes as a pair's
/// does, the middle one swinging four cells either side. (At a friction of 0.1 the three middle
/// joints stay open.)
#[test]
fn every_joint_of_a_long_arc_closes_on_the_bench() {
    let outcome = folded(&chain(8, SoftnessPreset::MaxStiff));
    eprintln!("arc of 8: contact {:?}", outcome.contact_fraction);
    assert!(
        outcome
            .contact_fraction
            .iter()
            .all(|&c| (c - 0.35).abs() <= 0.07),
        "{:?}",
        outcome.contact_fraction
    );
}

/// Coulomb friction: a body sliding at `v0` on the bench stops after `v0^2 / (2 mu g)`, its
/// kinetic energy falling at every step and never rising; friction above what the magnets can
/// pull holds a chain where it was released (but for the regularisation's creep).
#[test]
fn ground_friction_dissipates_and_holds() {
    let (mu, g, h, v0) = (0.1, 9.80665, 1e-4, 0.05);
    let (mut v, mut travelled, mut steps) = (v0, 0.0, 0);
    while v > 1e-4 && steps < 100_000 {
        let next = kept(Vec2::new(v * h, 0.0), mu * g * h * h, 1e-5 * h).x / h;
        assert!(
            next < v && next >= 0.0,
            "friction gave energy: {v} -> {next}"
        );
        travelled += 0.5 * (v + next) * h;
        v = next;
        steps += 1;
    }
    let coulomb = v0 * v0 / (2.0 * mu * g);
    assert!(
        (travelled / coulomb - 1.0).abs() < 0.01,
        "{travelled} m, Coulomb {coulomb} m"
    );

    let mut held = chain(2, SoftnessPreset::MaxSoft);
    held.sim.hardware.as_mut().unwrap().friction_coefficient = 1.0;
    let model = held.model().unwrap();
    let n = model.n;
    let start: Vec<Vec2> = model
        .initial_positions()
        .chunks(n)
        .map(|ring| ring.iter().sum::<Vec2>() / n as f64)
        .collect();
    let outcome = fold(&model, Backend::Fast, &mut |_, _| {}).unwrap();
    let moved = outcome
        .centers
        .iter()
        .zip(&start)
        .map(|(c, s)| (Vec2::new(c[0], c[1]) - s).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "held pair: cells moved {moved} m, alpha {:?}",
        outcome.alpha_deg
    );
    // The rings flex under the magnets, but the cells do not slide: a released pair's cells
    // travel tens of millimetres towards each other.
    assert!(moved < 1e-3, "a cell moved {moved} m");
    assert_eq!(outcome.contact_fraction, vec![0.0]);
}

/// Energy and angular momentum: two max_soft cells pressed together at 2 N, with friction and
/// damping off, keep what energy they have (kinetic, the rings' bending, the magnets' and the
/// walls' potential) but for what their walls' inelastic collisions take, and, released at
/// rest, never start to spin. (The fast backend's projections once took their directions at
/// the predicted positions: such a pair spun up to 8 turns a second within 2 s and gained
/// 0.03 J, more than its magnets hold.)
#[test]
fn pressed_cells_neither_gain_energy_nor_spin() {
    let mut pair = chain(2, SoftnessPreset::MaxSoft);
    pair.magnet_force_n = 2.0;
    pair.sim.relative_damping_rate = 0.0;
    pair.sim.hardware.as_mut().unwrap().friction_coefficient = 0.0;
    let model = pair.model().unwrap();
    let twin = model.hardware.as_ref().unwrap();
    let law = (
        model.magnet_force_n,
        model.cfg.interaction_radius,
        model.cfg.same_poles_repel,
    );
    let mass = |b: usize| model.body_mass(b);
    let energy = |x: &[Vec2], v: &[Vec2]| {
        let kinetic: f64 = (0..x.len())
            .map(|b| 0.5 * mass(b) * v[b].norm_squared())
            .sum();
        kinetic + bending::energy(&model, x) + twin.potential_energy(x, model.n, law)
    };
    let spin = |x: &[Vec2], v: &[Vec2]| {
        let total: f64 = (0..x.len()).map(mass).sum();
        let centre = (0..x.len()).map(|b| x[b] * mass(b)).sum::<Vec2>() / total;
        let (mut momentum, mut inertia) = (0.0, 0.0);
        for b in 0..x.len() {
            momentum += mass(b) * (x[b] - centre).perp(&v[b]);
            inertia += mass(b) * (x[b] - centre).norm_squared();
        }
        momentum / inertia
    };
    let mut sim = Backend::Fast.start(&model);
    for _ in 0..200 {
        sim.step();
    }
    let (x, v) = (sim.positions(), sim.velocities());
    let pressed = energy(x, v);
    assert!(pressed < 0.0, "the magnets hold the pair: {pressed} J");
    let (mut highest, mut fastest_spin) = (f64::NEG_INFINITY, 0.0_f64);
    for _ in 0..400 {
        sim.step();
        let (x, v) = (sim.positions(), sim.velocities());
        highest = highest.max(energy(x, v));
        fastest_spin = fastest_spin.max(spin(x, v).abs());
    }
    eprintln!("pressed {pressed} J, highest after {highest} J, fastest spin {fastest_spin} rad/s");
    assert!(
        highest <= pressed + 1e-3 * pressed.abs(),
        "energy rose from {pressed} J to {highest} J"
    );
    assert!(
        fastest_spin < 1e-3,
        "the pair spins at {fastest_spin} rad/s"
    );
}

/// Three max_soft cells pulled hard (2 N, beyond the hardware's 1.5) fold and come to rest on
/// the bench's friction, as a chain does: their kinetic energy once stayed at 0.01 J.
#[test]
fn a_soft_triple_pulled_hard_comes_to_rest() {
    let mut triple = chain(3, SoftnessPreset::MaxSoft);
    triple.magnet_force_n = 2.0;
    let outcome = folded(&triple);
    eprintln!(
        "max_soft triple at 2 N: alpha {:?} deg after {} steps",
        outcome.alpha_deg, outcome.steps
    );
    assert!(outcome.alpha_deg[0] < 150.0, "{:?}", outcome.alpha_deg);
}

/// The noise model's runs (fabrication and release spread) come out bit-identical on one
/// thread and on two.
#[test]
fn twin_runs_are_the_same_for_any_number_of_threads() {
    let spread = HardwareSpread {
        runs: 2,
        ..HardwareSpread::default()
    };
    let sequences = [chain(2, SoftnessPreset::Mid)];
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let stats = pool
            .install(|| fold_runs(&sequences, &spread, 7, Backend::Fast, &|| {}))
            .unwrap();
        serde_json::to_string(&stats).unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    let stats: serde_json::Value = serde_json::from_str(&one).unwrap();
    let runs = &stats[0]["contact_fraction"];
    assert_ne!(runs[0], runs[1], "the runs are perturbed copies: {runs}");
}
