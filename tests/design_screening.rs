//! The design's screening setting, chosen by the error measured by `bench accuracy` and the cost
//! model (membrane bodies x substeps x steps per fold).
use softfold::benchmark::accuracy::AccuracyReport;
use softfold::design::screen_setting::{
    choose_screening, MeasuredModel, MeasuredSettings, ScreenChoice, ScreenPick,
};
use softfold::design::DesignConfig;
use softfold::sim::{Backend, SimConfig, SimSetting};

fn verification_sim() -> SimConfig {
    DesignConfig::default().sim
}

fn design_forces() -> Vec<f64> {
    DesignConfig::default().magnet_forces_n
}

fn auto_at(tolerance_deg: f64, forces: &[f64]) -> ScreenPick {
    choose_screening(
        ScreenChoice::Auto,
        tolerance_deg,
        forces,
        Backend::Fast,
        &verification_sim(),
    )
    .unwrap()
}

fn auto(tolerance_deg: f64) -> ScreenPick {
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
    let pick = auto(DesignConfig::default().screen_tolerance_deg);
    let model = measured_models(&design_forces())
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

#[test]
fn auto_picks_the_cheapest_setting_within_the_tolerance() {
    let models = measured_models(&design_forces());
    assert!(models.len() >= 8, "only {} settings measured", models.len());
    for tolerance in [1.0, 2.5, 3.5, 5.0, 10.0] {
        let pick = auto(tolerance);
        let error = pick.alpha_error_vs_verification_deg.unwrap();
        let cost = pick.cost_per_fold.unwrap();
        assert!(error <= tolerance, "{tolerance}: {pick:?}");
        let cheaper = models
            .iter()
            .find(|m| m.alpha_error_vs_verification_deg <= tolerance && m.cost_per_fold < cost);
        assert!(cheaper.is_none(), "{tolerance}: {cheaper:?} beats {pick:?}");
    }
    // A looser tolerance never costs more.
    let costs: Vec<f64> = [1.0, 3.5, 10.0]
        .iter()
        .map(|&t| auto(t).cost_per_fold.unwrap())
        .collect();
    assert!(costs.windows(2).all(|w| w[1] <= w[0]), "{costs:?}");
}

#[test]
fn zero_tolerance_screens_with_the_verification_itself() {
    let sim = verification_sim();
    let pick = auto(0.0);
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

#[test]
fn an_unmeasured_verification_screens_on_its_own_setting() {
    let sim = SimConfig {
        membrane_bodies: 48,
        ..verification_sim()
    };
    let pick = choose_screening(
        ScreenChoice::Auto,
        3.5,
        &design_forces(),
        Backend::Fast,
        &sim,
    )
    .unwrap();
    assert_eq!(
        pick.model,
        SimSetting {
            backend: Backend::Fast,
            membrane_bodies: 48,
            substeps: sim.substeps,
        }
    );
    assert_eq!(pick.alpha_error_vs_verification_deg, None);

    // Measured against the fast verification, the errors say nothing of a rapier one.
    let pick = choose_screening(
        ScreenChoice::Auto,
        3.5,
        &design_forces(),
        Backend::Rapier,
        &verification_sim(),
    )
    .unwrap();
    assert_eq!(pick.model.backend, Backend::Fast);
    assert_eq!(
        pick.model.membrane_bodies,
        verification_sim().membrane_bodies
    );
    assert_eq!(pick.alpha_error_vs_verification_deg, None);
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
    // A force bench accuracy did not fold has no measured settings: the pick says so.
    let pick = auto_at(3.5, &[forces[0], 1.75]);
    assert_eq!(pick.alpha_error_vs_verification_deg, None, "{pick:?}");
    assert!(pick.reason.contains("1.75"), "{}", pick.reason);
}

#[test]
fn a_fixed_setting_is_used_with_its_measurement() {
    let model = SimSetting {
        backend: Backend::Fast,
        membrane_bodies: 64,
        substeps: 2,
    };
    let pick = choose_screening(
        ScreenChoice::Fixed(model),
        0.0,
        &design_forces(),
        Backend::Fast,
        &verification_sim(),
    )
    .unwrap();
    assert_eq!(pick.model, model);
    assert!(pick.alpha_error_vs_verification_deg.unwrap() > 0.0);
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
