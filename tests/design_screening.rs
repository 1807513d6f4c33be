//! The design's screening setting, chosen by the error measured by `bench accuracy` and the cost
//! model (membrane bodies x substeps x steps per fold).
use softfold::benchmark::accuracy::AccuracyReport;
use softfold::characterize::FoldModel;
use softfold::design::screen_setting::{
    choose_screening, MeasuredModel, MeasuredSettings, ScreenChoice, ScreenPick,
};
use softfold::design::{design, CancelFlag, DesignConfig, Reporter, ScreenSkip};
use softfold::shape::Target;
use softfold::sim::{Backend, SimConfig, SimSetting};

fn verification_sim() -> SimConfig {
    DesignConfig::default().sim
}

fn design_forces() -> Vec<f64> {
    DesignConfig::default().forces_searched().to_vec()
}

/// The screening setting of each force of `forces`.
fn auto_at(tolerance_deg: f64, forces: &[f64]) -> Vec<ScreenPick> {
    let picks = choose_screening(
        ScreenChoice::Auto,
        tolerance_deg,
        forces,
        Backend::Fast,
        &verification_sim(),
    )
    .unwrap();
    let picked: Vec<f64> = picks.iter().map(|p| p.magnet_force_n).collect();
    assert_eq!(picked, forces);
    picks
}

fn auto(tolerance_deg: f64) -> Vec<ScreenPick> {
    auto_at(tolerance_deg, &design_forces())
}

fn measured_models(forces: &[f64]) -> Vec<MeasuredModel> {
    MeasuredSettings::builtin().unwrap().models(forces)
}

#[test]
fn the_measurements_are_of_the_design_verification_setting() {
    // A change of the simulator's defaults that is not measured again leaves the design without
    // measured settings: the pick would carry no error.
    let measured = MeasuredSettings::builtin().unwrap();
    assert_eq!(
        measured.verification,
        SimSetting::of(Backend::Fast, &verification_sim())
    );
    for pick in auto(DesignConfig::default().screen_tolerance_deg) {
        let model = measured_models(&[pick.magnet_force_n])
            .into_iter()
            .find(|m| m.model == pick.model)
            .unwrap_or_else(|| panic!("{pick:?} was not measured"));
        assert_eq!(
            pick.alpha_error_vs_verification_deg,
            Some(model.alpha_error_vs_verification_deg)
        );
        assert_eq!(pick.cost_per_fold, Some(model.cost_per_fold));
        assert!(model.alpha_error_vs_verification_deg > 0.0, "{model:?}");
    }
}

/// At every force, the pick is the cheapest setting measured within the tolerance there, and a
/// looser tolerance never costs more.
#[test]
fn auto_picks_the_cheapest_setting_within_the_tolerance() {
    for (index, &force) in design_forces().iter().enumerate() {
        let models = measured_models(&[force]);
        assert!(models.len() >= 8, "only {} settings measured", models.len());
        let at = |tolerance: f64| auto(tolerance).swap_remove(index);
        for tolerance in [1.0, 1.5, 2.5, 3.5, 5.0, 10.0] {
            let pick = at(tolerance);
            let error = pick.alpha_error_vs_verification_deg.unwrap();
            let cost = pick.cost_per_fold.unwrap();
            assert!(error <= tolerance, "{tolerance}: {pick:?}");
            let cheaper = models
                .iter()
                .find(|m| m.alpha_error_vs_verification_deg <= tolerance && m.cost_per_fold < cost);
            assert!(cheaper.is_none(), "{tolerance}: {cheaper:?} beats {pick:?}");
        }
        let costs: Vec<f64> = [1.0, 3.5, 10.0]
            .iter()
            .map(|&t| at(t).cost_per_fold.unwrap())
            .collect();
        assert!(
            costs.windows(2).all(|w| w[1] <= w[0]),
            "{force} N: {costs:?}"
        );
    }
}

/// Each force takes its own setting: the 3 N magnets, at which the fast backend at N = 64 and 1
/// substep went unstable on the 12-cell chain, screen with 2 substeps, and the weaker forces keep
/// the cheaper setting.
#[test]
fn a_setting_unstable_at_one_force_leaves_the_others_their_own() {
    let picks = auto(DesignConfig::default().screen_tolerance_deg);
    let at = |force: f64| picks.iter().find(|p| p.magnet_force_n == force).unwrap();
    let (strong, default) = (at(3.0), at(1.5));
    assert!(
        measured_models(&[3.0])
            .iter()
            .all(|m| m.model != default.model),
        "{default:?} measured at 3 N"
    );
    assert_ne!(strong.model, default.model);
    assert!(
        strong.cost_per_fold.unwrap() > default.cost_per_fold.unwrap(),
        "{strong:?} {default:?}"
    );
}

#[test]
fn zero_tolerance_screens_with_the_verification_itself() {
    let sim = verification_sim();
    for pick in auto(0.0) {
        assert_eq!(
            pick.model,
            SimSetting {
                backend: Backend::Fast,
                membrane_bodies: sim.membrane_bodies,
                substeps: sim.substeps,
            }
        );
        assert_eq!(pick.alpha_error_vs_verification_deg, Some(0.0));
    }
}

#[test]
fn an_unmeasured_verification_screens_on_its_own_setting() {
    let sim = SimConfig {
        membrane_bodies: 48,
        ..verification_sim()
    };
    let picks = choose_screening(
        ScreenChoice::Auto,
        3.5,
        &design_forces(),
        Backend::Fast,
        &sim,
    )
    .unwrap();
    for pick in picks {
        assert_eq!(
            pick.model,
            SimSetting {
                backend: Backend::Fast,
                membrane_bodies: 48,
                substeps: sim.substeps,
            }
        );
        assert_eq!(pick.alpha_error_vs_verification_deg, None);
    }

    // Measured against the fast verification, the errors say nothing of a rapier one.
    let picks = choose_screening(
        ScreenChoice::Auto,
        3.5,
        &design_forces(),
        Backend::Rapier,
        &verification_sim(),
    )
    .unwrap();
    for pick in picks {
        assert_eq!(pick.model.backend, Backend::Fast);
        assert_eq!(
            pick.model.membrane_bodies,
            verification_sim().membrane_bodies
        );
        assert_eq!(pick.alpha_error_vs_verification_deg, None);
    }
}

#[test]
fn every_design_force_is_measured_and_a_setting_counts_at_its_worst() {
    let forces = design_forces();
    assert!(forces.len() >= 2, "{forces:?}");
    let both = measured_models(&forces);
    let alone: Vec<_> = forces.iter().map(|f| measured_models(&[*f])).collect();
    assert!(
        both.len() >= 8,
        "only {} settings measured at {forces:?}",
        both.len()
    );
    for m in &both {
        let each: Vec<f64> = alone
            .iter()
            .map(|models| {
                models
                    .iter()
                    .find(|a| a.model == m.model)
                    .expect("measured at each force")
                    .alpha_error_vs_verification_deg
            })
            .collect();
        assert_eq!(
            m.alpha_error_vs_verification_deg,
            each.iter().copied().fold(0.0, f64::max)
        );
    }
    // The forces differ in what they measure: one setting's errors are not copies.
    assert!(both.iter().any(|m| {
        let at = |models: &Vec<MeasuredModel>| {
            models
                .iter()
                .find(|a| a.model == m.model)
                .unwrap()
                .alpha_error_vs_verification_deg
        };
        (at(&alone[0]) - at(&alone[1])).abs() > 0.1
    }));
    // A force bench accuracy did not fold has no measured settings: its pick says so, and the
    // measured force beside it keeps its own.
    let picks = auto_at(3.5, &[forces[0], 1.75]);
    assert!(
        picks[0].alpha_error_vs_verification_deg.is_some(),
        "{picks:?}"
    );
    assert_eq!(picks[1].alpha_error_vs_verification_deg, None, "{picks:?}");
    assert!(picks[1].reason.contains("1.75"), "{}", picks[1].reason);
}

#[test]
fn a_fixed_setting_is_used_with_its_measurement() {
    let model = SimSetting {
        backend: Backend::Fast,
        membrane_bodies: 64,
        substeps: 2,
    };
    let picks = choose_screening(
        ScreenChoice::Fixed(model),
        0.0,
        &design_forces(),
        Backend::Fast,
        &verification_sim(),
    )
    .unwrap();
    assert_eq!(picks.len(), design_forces().len());
    for pick in picks {
        assert_eq!(pick.model, model);
        assert!(pick.alpha_error_vs_verification_deg.unwrap() > 0.0);
    }
}

#[test]
fn the_screening_parameters_read_from_json() {
    let cfg: DesignConfig = serde_json::from_str(
        r#"{"screening": {"fixed": {"backend": "fast", "membrane_bodies": 64, "substeps": 4}}}"#,
    )
    .unwrap();
    assert_eq!(
        cfg.screening,
        ScreenChoice::Fixed(SimSetting {
            backend: Backend::Fast,
            membrane_bodies: 64,
            substeps: 4,
        })
    );
    let cfg: DesignConfig = serde_json::from_str(r#"{"screening": "auto"}"#).unwrap();
    assert_eq!(cfg.screening, ScreenChoice::Auto);
    let unknown = r#"{"screening": {"fixed": {"backend": "fast", "membrane_bodies": 64, "substeps": 4, "dt": 1}}}"#;
    assert!(serde_json::from_str::<DesignConfig>(unknown).is_err());

    let bad_resolution = DesignConfig {
        screening: ScreenChoice::Fixed(SimSetting {
            backend: Backend::Fast,
            membrane_bodies: 30,
            substeps: 2,
        }),
        ..DesignConfig::default()
    };
    let err = bad_resolution.validate().unwrap_err().to_string();
    assert!(err.contains("screening"), "{err}");
    let negative = DesignConfig {
        screen_tolerance_deg: -1.0,
        ..DesignConfig::default()
    };
    assert!(negative.validate().is_err());
}

/// The committed measurements are a report of `softfold bench accuracy` as it writes them today,
/// which the screening reads in part.
#[test]
fn the_committed_measurements_read_as_bench_accuracy_writes_them() {
    let text = std::fs::read_to_string("data/accuracy.json").unwrap();
    let report: AccuracyReport = serde_json::from_str(&text).unwrap();
    let measured = MeasuredSettings::builtin().unwrap();
    assert_eq!(report.verification, measured.verification);
    let settings = report.rows.iter().filter(|r| r.setting.is_some()).count();
    assert!(measured_models(&report.magnet_forces_n).len() <= settings);
    assert!(measured_models(&report.magnet_forces_n).len() >= 8);
}

/// A fallback force is searched beside the others but screened only when the best design
/// screened at them falls short: not when the tolerances take any fold and no success is asked,
/// and always when no fold can meet the Hausdorff tolerance.
#[test]
fn a_fallback_force_is_screened_only_when_the_others_fall_short() {
    let small = DesignConfig {
        max_cells: 10,
        population: 8,
        generations: 3,
        screen_candidates: 1,
        refine_rounds: 0,
        verify_candidates: 1,
        verify_refine_rounds: 0,
        force_screen_margin: 1e6,
        magnet_forces_n: Some(vec![1.5]),
        fallback_magnet_forces_n: Some(vec![3.0]),
        ..DesignConfig::default()
    };
    let met = DesignConfig {
        target_success: 0.0,
        hausdorff_tolerance_pitch: 10.0,
        iou_tolerance: 0.0,
        ..small.clone()
    };
    let short = DesignConfig {
        hausdorff_tolerance_pitch: 0.0,
        ..small
    };
    let target = Target::load("arc").unwrap();
    let model = FoldModel::builtin().unwrap();
    let reporter = Reporter::new(|_| {}, CancelFlag::default());
    for (cfg, needed) in [(met, false), (short, true)] {
        let run = design(&target, &cfg, model, Backend::Fast, &reporter).unwrap();
        let forces: Vec<(f64, bool)> = run
            .forces_screened
            .iter()
            .map(|f| (f.magnet_force_n, f.fallback))
            .collect();
        assert_eq!(forces, [(1.5, false), (3.0, true)]);
        let fallback = &run.forces_screened[1];
        assert_eq!(fallback.screened, needed, "{fallback:?}");
        assert_eq!(
            fallback.skipped,
            (!needed).then_some(ScreenSkip::NotNeeded),
            "{fallback:?}"
        );
        assert_eq!(fallback.misfit.is_some(), needed, "{fallback:?}");
        assert!(run.forces_screened[0].screened);
        // Every force searched has its own screening setting, the fallback's too.
        let picked: Vec<f64> = run.screening.iter().map(|p| p.magnet_force_n).collect();
        assert_eq!(picked, [1.5, 3.0]);
        if !needed {
            assert_eq!(run.verified.sequence.magnet_force_n, 1.5);
        }
    }
}
