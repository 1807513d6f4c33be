//! Hard cases for the forward simulator: cells far stiffer than the presets, and a setting at which
//! the rapier reference is known to blow up. A stable run must keep its physics (finite state, cell
//! areas, closed hinges); an unstable one must stop with a diagnosis, not a panic or NaN.
use softfold::design::layout::Layout;
use softfold::design::placement::Placement;
use softfold::design::verify::verify;
use softfold::shape::Target;
use softfold::sim::measure::{interpenetrations, widest_hinge_gap};
use softfold::sim::{
    fold, with_safe_settings, Backend, CellSpec, CellType, ChainModel, Sequence, SimConfig,
    SimError, SoftnessPreset,
};

/// Ten times the stiffest preset's pressure constant: far outside the calibrated range.
fn ten_times_max_stiff() -> f64 {
    10.0 * SoftnessPreset::MaxStiff.pressure_constant().unwrap()
}

fn chain(
    types: &[CellType],
    pressure_constant: f64,
    magnet_force_n: f64,
    cfg: SimConfig,
) -> ChainModel {
    let cells = types
        .iter()
        .enumerate()
        .map(|(i, &cell_type)| {
            CellSpec {
                cell_type,
                softness: None,
                pressure_constant: Some(pressure_constant),
            }
            .resolve(i)
            .unwrap()
        })
        .collect();
    ChainModel::new(cells, magnet_force_n, cfg).unwrap()
}

/// The fast backend folds a pair of cells 10x stiffer than max_stiff: every output is a number,
/// both cells keep their area and no hinge opens by a body radius.
#[test]
fn fast_backend_folds_a_very_stiff_pair() {
    let cfg = SimConfig {
        membrane_bodies: 48,
        ..SimConfig::default()
    };
    let model = chain(&[CellType::A, CellType::B], ten_times_max_stiff(), 2.5, cfg);
    let outcome =
        fold(&model, Backend::Fast, &mut |_, _| {}).expect("the fast backend stays stable");
    let numbers = outcome
        .centers
        .iter()
        .flatten()
        .chain(&outcome.contact_fraction)
        .chain(&outcome.area_ratio);
    for x in numbers {
        assert!(x.is_finite(), "non-finite output {x}");
    }
    for (cell, ratio) in outcome.area_ratio.iter().enumerate() {
        assert!(
            (0.95..=1.05).contains(ratio),
            "cell {cell}: area ratio {ratio}"
        );
    }
    let (gap, cell) = widest_hinge_gap(&model, &outcome.final_positions);
    assert!(
        gap < model.body_radius,
        "cell {cell}: hinge open by {gap} m"
    );
    assert!(interpenetrations(&model, &outcome.final_positions).is_empty());
    assert!(
        outcome.contact_fraction[0] > 0.1,
        "the pair has not folded: {:?}",
        outcome.contact_fraction
    );
}

/// Three cells 10x stiffer than max_stiff at the reference resolution fold until settled in the
/// fast backend, keep their areas and never interpenetrate.
#[test]
fn fast_backend_settles_a_very_stiff_triple() {
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let types = [CellType::A, CellType::B, CellType::B];
    let model = chain(&types, ten_times_max_stiff(), 1.5, cfg);
    let fast = fold(&model, Backend::Fast, &mut |_, _| {}).unwrap();
    assert!(
        fast.settled && fast.contact_fraction.iter().all(|&c| c > 0.2),
        "no fold: {fast:?}"
    );
    for (cell, ratio) in fast.area_ratio.iter().enumerate() {
        assert!(
            (0.95..=1.05).contains(ratio),
            "cell {cell}: area ratio {ratio}"
        );
    }
    assert!(interpenetrations(&model, &fast.final_positions).is_empty());
}

/// rapier with one substep at 10x max_stiff: forces held over a whole step make the stiff membrane
/// blow up. The run must stop with `SimError::Unstable` naming the step and a cell of the chain.
#[test]
fn rapier_at_an_unstable_setting_stops_with_a_diagnosis() {
    let cfg = SimConfig {
        membrane_bodies: 48,
        substeps: 1,
        ..SimConfig::default()
    };
    let model = chain(&[CellType::A, CellType::B], ten_times_max_stiff(), 2.5, cfg);
    let result = fold(&model, Backend::Rapier, &mut |_, _| {});
    println!("{result:?}");
    match result {
        Err(err @ SimError::Unstable { step, cell, .. }) => {
            assert!(cell < 2, "cell {cell} is not in the chain");
            assert!((1..=100).contains(&step), "blew up only at step {step}");
            let message = err.to_string();
            assert!(
                message.contains(&format!("step {step}"))
                    && message.contains(&format!("cell {cell}")),
                "{message}"
            );
        }
        other => panic!(
            "expected SimError::Unstable, got {:?}",
            other.map(|o| o.steps)
        ),
    }
}

/// A lone cell never moves: its kinetic energy is rounding noise (about 1e-25 J on the fast
/// backend), which must not count as energy growing after the fold. Before the energy floor these
/// two runs stopped as "unstable" at steps 2036 and 2026.
#[test]
fn a_lone_cell_at_rest_is_stable() {
    for (membrane_bodies, preset) in [(64, SoftnessPreset::MaxSoft), (48, SoftnessPreset::Soft)] {
        let cfg = SimConfig {
            membrane_bodies,
            ..SimConfig::default()
        };
        let model = chain(
            &[CellType::A],
            preset.pressure_constant().unwrap(),
            2.5,
            cfg,
        );
        let outcome = fold(&model, Backend::Fast, &mut |_, _| {})
            .unwrap_or_else(|e| panic!("N = {membrane_bodies}, {preset:?}: {e}"));
        assert!(
            outcome.settled,
            "N = {membrane_bodies}: a lone cell has not settled"
        );
        assert!(
            (outcome.area_ratio[0] - 1.0).abs() < 0.05,
            "N = {membrane_bodies}: area ratio {:?}",
            outcome.area_ratio
        );
    }
}

/// A short fold of the paper's protocol at 2 substeps: enough steps for rapier to blow up.
fn short_fold() -> SimConfig {
    SimConfig {
        fold_steps: 300,
        measure_steps: 100,
        substeps: 2,
        ..SimConfig::default()
    }
}

/// rapier blows up at 2 substeps with three cells 10x stiffer than max_stiff; the
/// library repeats the fold with more substeps, returns the model it used and says why.
#[test]
fn an_unstable_stiff_chain_gets_safe_settings() {
    let types = [CellType::A, CellType::B, CellType::B];
    let model = chain(&types, ten_times_max_stiff(), 2.5, short_fold());
    let run = with_safe_settings(model, |m| fold(m, Backend::Rapier, &mut |_, _| {}))
        .expect("more substeps make the chain stable");
    let safe = run
        .safe_settings
        .expect("the default settings went unstable");
    println!("{safe:?}");
    assert!(safe.substeps > 2, "{safe:?}");
    assert_eq!(run.model.cfg.substeps, safe.substeps);
    assert!(
        safe.reason.starts_with("unstable with 2 substeps (step "),
        "{}",
        safe.reason
    );
    for (cell, ratio) in run.result.area_ratio.iter().enumerate() {
        assert!(
            (0.95..=1.05).contains(ratio),
            "cell {cell}: area ratio {ratio}"
        );
    }
    let (gap, cell) = widest_hinge_gap(&run.model, &run.result.final_positions);
    assert!(
        gap < run.model.body_radius,
        "cell {cell}: hinge open by {gap} m"
    );
}

/// A stable fold keeps its settings and reports none.
#[test]
fn a_stable_chain_keeps_its_settings() {
    let cfg = SimConfig {
        membrane_bodies: 48,
        ..short_fold()
    };
    let preset = SoftnessPreset::Mid.pressure_constant().unwrap();
    let model = chain(&[CellType::A, CellType::B], preset, 2.5, cfg);
    let substeps = model.cfg.substeps;
    let run = with_safe_settings(model, |m| fold(m, Backend::Rapier, &mut |_, _| {})).unwrap();
    assert!(run.safe_settings.is_none(), "{:?}", run.safe_settings);
    assert_eq!(run.model.cfg.substeps, substeps);
}

/// The design's verification repeats an unstable fold with more substeps, records the safe
/// settings and returns a sequence that carries the substeps used, so that `softfold simulate
/// design.json` reproduces the verification.
#[test]
fn verification_of_an_unstable_sequence_records_safe_settings() {
    let cells = [CellType::A, CellType::B, CellType::B]
        .into_iter()
        .map(|cell_type| CellSpec {
            cell_type,
            softness: None,
            pressure_constant: Some(ten_times_max_stiff()),
        })
        .collect();
    let sequence = Sequence {
        cells,
        magnet_force_n: 2.5,
        sim: short_fold(),
        initial_joint_angles_deg: Vec::new(),
    };
    let target =
        Target::from_polyline("bend", vec![[0.0, 0.0], [2.0, 0.0], [3.0, 1.0]], false).unwrap();
    let layout = Layout::new(&target, 3, [0.0, 0.0], sequence.magnet_force_n).unwrap();
    let scale = layout.pitch / sequence.sim.rest_pitch();
    let verified = verify(
        sequence,
        (
            scale,
            Placement {
                scale_range: (0.5, 2.0),
                goal: None,
            },
        ),
        &layout,
        &target,
        Backend::Rapier,
        None,
        &mut |_| std::ops::ControlFlow::Continue(()),
    )
    .expect("more substeps make the chain stable");
    let safe = verified
        .safe_settings
        .expect("the default settings went unstable");
    assert!(safe.substeps > 2, "{safe:?}");
    assert_eq!(verified.sequence.sim.substeps, safe.substeps);
    assert!(verified.score.hausdorff_pitch.is_finite());
}
