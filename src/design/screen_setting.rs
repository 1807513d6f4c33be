//! The simulator setting of the design's screening folds at each of its magnet forces, chosen
//! from the error and the work of every setting as measured by `softfold bench accuracy`
//! (`data/accuracy.json`): the cheapest one by a cost model, of those whose fold angles agree with
//! the verification's within a tolerance at that force.
//!
//! The cost model counts work, not seconds: a fold costs its membrane bodies times its substeps
//! times the steps it took (rapier's counted [`RAPIER_COST_FACTOR`] times), all of which the
//! benchmark's folds give the same on every machine. The seconds it recorded are not read, so a
//! benchmark run again elsewhere, whose times differ, picks the same setting.
use serde::{Deserialize, Serialize};

use crate::sim::{Backend, SimConfig, SimSetting};

use super::DesignError;

/// How the screening setting is chosen: `"auto"`, or `{"fixed": {"backend": "fast",
/// "membrane_bodies": 64, "substeps": 2}}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ScreenChoice {
    /// The cheapest measured setting, by the cost model, within the tolerance of the
    /// verification.
    Auto,
    Fixed(SimSetting),
}

/// The screening setting used at one magnet force, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScreenPick {
    /// The magnet force whose candidates it screens, N.
    pub magnet_force_n: f64,
    pub model: SimSetting,
    /// Measured mean |d alpha| against the verification setting at this force, degrees (`null`
    /// when the setting was not measured at it).
    pub alpha_error_vs_verification_deg: Option<f64>,
    /// Its cost per fold by the cost model ([`MeasuredModel::cost_per_fold`]; `null` when not
    /// measured).
    pub cost_per_fold: Option<f64>,
    pub reason: String,
}

/// Rapier's seconds per membrane-body substep against the fast backend's: `bench accuracy`
/// measured 6.7 to 7.4 times at N = 100 and 4, 8 and 16 substeps (data/accuracy.json). A
/// constant of the code, so that no machine's times move a design.
pub const RAPIER_COST_FACTOR: f64 = 7.0;

/// One measured simulator setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredModel {
    pub model: SimSetting,
    /// Membrane bodies x substeps x steps of its folds, mean over the benchmark's chains at the
    /// forces asked for (x [`RAPIER_COST_FACTOR`] for rapier): the work of a fold, which tracks
    /// its seconds within about 30 % on the fast backend.
    pub cost_per_fold: f64,
    /// Mean |d alpha| against the verification at the worst of the forces asked for, degrees.
    pub alpha_error_vs_verification_deg: f64,
}

/// What the design reads of `softfold bench accuracy`'s report (`data/accuracy.json`, whose full
/// schema is `benchmark::accuracy::AccuracyReport`): every setting's fold-angle error against the
/// verification at each force and the steps its folds took, not the seconds they took.
#[derive(Clone, Debug, Deserialize)]
pub struct MeasuredSettings {
    /// The setting the errors are measured against.
    pub verification: SimSetting,
    /// Every setting ran this configuration with its own resolution and substeps.
    pub sim: SimConfig,
    rows: Vec<MeasuredRow>,
}

#[derive(Clone, Debug, Deserialize)]
struct MeasuredRow {
    /// `null` for the fold table.
    setting: Option<SimSetting>,
    per_force: Vec<MeasuredForce>,
    chains: Vec<MeasuredFold>,
}

#[derive(Clone, Debug, Deserialize)]
struct MeasuredForce {
    magnet_force_n: f64,
    mean_abs_d_alpha_vs_verification_deg: Option<f64>,
}

/// One fold of a benchmark chain.
#[derive(Clone, Debug, Deserialize)]
struct MeasuredFold {
    magnet_force_n: f64,
    /// `null` when it failed.
    steps: Option<usize>,
}

impl MeasuredSettings {
    /// The measurements embedded from `data/accuracy.json`.
    pub fn builtin() -> Result<Self, DesignError> {
        Self::from_json(include_str!("../../data/accuracy.json"))
            .map_err(|e| DesignError::BuiltinData(format!("data/accuracy.json: {e}")))
    }

    fn from_json(text: &str) -> serde_json::Result<Self> {
        serde_json::from_str(text)
    }

    /// The settings measured at every force of `magnet_forces_n`. A setting is only as good as
    /// at its worst force: a design screens every force it may choose with the same setting.
    pub fn models(&self, magnet_forces_n: &[f64]) -> Vec<MeasuredModel> {
        self.rows
            .iter()
            .filter_map(|r| {
                let model = r.setting?;
                let errors = magnet_forces_n
                    .iter()
                    .map(|&f| {
                        let m = r.per_force.iter().find(|m| m.magnet_force_n == f)?;
                        m.mean_abs_d_alpha_vs_verification_deg
                    })
                    .collect::<Option<Vec<f64>>>()
                    .filter(|e| !e.is_empty())?;
                Some(MeasuredModel {
                    model,
                    cost_per_fold: r.cost_per_fold(model, magnet_forces_n)?,
                    alpha_error_vs_verification_deg: errors.into_iter().fold(0.0, f64::max),
                })
            })
            .collect()
    }
}

impl MeasuredRow {
    /// The mean work of `model`'s folds at `magnet_forces_n` ([`MeasuredModel::cost_per_fold`]);
    /// `None` when one of them failed or none was made.
    fn cost_per_fold(&self, model: SimSetting, magnet_forces_n: &[f64]) -> Option<f64> {
        let steps = self
            .chains
            .iter()
            .filter(|c| magnet_forces_n.contains(&c.magnet_force_n))
            .map(|c| c.steps)
            .collect::<Option<Vec<usize>>>()
            .filter(|s| !s.is_empty())?;
        let mean_steps = steps.iter().sum::<usize>() as f64 / steps.len() as f64;
        let per_step = (model.membrane_bodies * model.substeps) as f64;
        let factor = match model.backend {
            Backend::Fast => 1.0,
            Backend::Rapier => RAPIER_COST_FACTOR,
        };
        Some(per_step * mean_steps * factor)
    }
}

/// The screening setting of each of a design's magnet forces `magnet_forces_n`, in their order,
/// verified by `verification_backend` at `verification`. Each force is screened on its own
/// (a design's forces compete only in the verification), so each takes the cheapest setting
/// within the tolerance at that force: a setting that goes unstable at one force (the fast
/// backend at N = 64 and 1 substep, at 3 N) leaves the others their own.
pub fn choose_screening(
    choice: ScreenChoice,
    tolerance_deg: f64,
    magnet_forces_n: &[f64],
    verification_backend: Backend,
    verification: &SimConfig,
) -> Result<Vec<ScreenPick>, DesignError> {
    let measured = MeasuredSettings::builtin()?;
    Ok(magnet_forces_n
        .iter()
        .map(|&force| {
            measured.choose(
                choice,
                tolerance_deg,
                force,
                (verification_backend, verification),
            )
        })
        .collect())
}

impl MeasuredSettings {
    /// [`choose_screening`] by these measurements, at the magnet force `magnet_force_n`.
    fn choose(
        &self,
        choice: ScreenChoice,
        tolerance_deg: f64,
        magnet_force_n: f64,
        (verification_backend, verification): (Backend, &SimConfig),
    ) -> ScreenPick {
        let models = self.models(&[magnet_force_n]);
        let comparable = SimSetting::of(verification_backend, verification) == self.verification
            && same_physics(verification, &self.sim);
        let forces = format!("{magnet_force_n:?}");
        let lookup = |model: SimSetting| models.iter().find(|m| m.model == model);
        let pick = |m: &MeasuredModel, reason: String| ScreenPick {
            magnet_force_n,
            model: m.model,
            alpha_error_vs_verification_deg: Some(m.alpha_error_vs_verification_deg),
            cost_per_fold: Some(m.cost_per_fold),
            reason,
        };
        let unmeasured = |model: SimSetting, reason: String| ScreenPick {
            magnet_force_n,
            model,
            alpha_error_vs_verification_deg: None,
            cost_per_fold: None,
            reason,
        };
        if let ScreenChoice::Fixed(model) = choice {
            let reason = "given in the design parameters".to_string();
            return match lookup(model).filter(|_| comparable) {
                Some(m) => pick(m, reason),
                None => unmeasured(model, reason),
            };
        }
        let own_setting = SimSetting::of(Backend::Fast, verification);
        if !comparable {
            return unmeasured(
                own_setting,
                format!(
                    "bench accuracy measured the settings against {} with other simulation \
                     parameters than this verification's ({}): the fast backend at the \
                     verification's resolution and substeps",
                    self.verification.describe(),
                    SimSetting::of(verification_backend, verification).describe()
                ),
            );
        }
        let cheapest = models
            .iter()
            .filter(|m| m.alpha_error_vs_verification_deg <= tolerance_deg)
            .min_by(|a, b| a.cost_per_fold.total_cmp(&b.cost_per_fold));
        match cheapest {
            Some(m) => pick(
                m,
                format!(
                    "the cheapest setting by membrane bodies x substeps x steps per fold of \
                     those measured within {tolerance_deg} deg of the verification at {forces} N"
                ),
            ),
            None => unmeasured(
                own_setting,
                format!(
                    "no setting measured at {forces} N is within {tolerance_deg} deg of the \
                     verification: the fast backend at the verification's resolution and substeps"
                ),
            ),
        }
    }
}

/// Whether two configurations fold alike: equal but for when a fold stops and where it starts
/// (a coarse start reaches the rest state of the fold from straight).
fn same_physics(a: &SimConfig, b: &SimConfig) -> bool {
    let stop_free = |c: &SimConfig| SimConfig {
        until_settled: false,
        fold_steps: 0,
        max_steps: 0,
        coarse_start: None,
        ..c.clone()
    };
    stop_free(a) == stop_free(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    const ACCURACY_JSON: &str = include_str!("../../data/accuracy.json");

    /// Every recorded time of a report row (any field named `wall_s` or `*_wall_s_*`), in
    /// document order.
    fn times_of(value: &mut Value) -> Vec<&mut Value> {
        match value {
            Value::Object(fields) => fields
                .iter_mut()
                .flat_map(|(key, v)| {
                    if key.contains("wall_s") && v.is_number() {
                        vec![v]
                    } else {
                        times_of(v)
                    }
                })
                .collect(),
            Value::Array(items) => items.iter_mut().flat_map(times_of).collect(),
            _ => Vec::new(),
        }
    }

    /// data/accuracy.json with every row's times taken from the row at the other end of the
    /// list: the slowest settings timed as the quickest.
    fn times_swapped() -> Value {
        let mut report: Value = serde_json::from_str(ACCURACY_JSON).unwrap();
        let rows = report["rows"].as_array_mut().unwrap();
        let original: Vec<Vec<Value>> = rows
            .iter_mut()
            .map(|r| times_of(r).into_iter().map(|t| t.clone()).collect())
            .collect();
        for (row, times) in rows.iter_mut().zip(original.iter().rev()) {
            for (t, new) in times_of(row).into_iter().zip(times.iter().cycle()) {
                *t = new.clone();
            }
        }
        report
    }

    /// What the rule before the cost model picked: the least mean seconds per fold at
    /// `forces` among the settings within `tolerance_deg` at all of them.
    fn quickest_by_the_clock(report: &Value, forces: &[f64], tolerance_deg: f64) -> Value {
        let at = |row: &Value, f: f64, key: &str| {
            row["per_force"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["magnet_force_n"] == f)?[key]
                .as_f64()
        };
        let measured = report["rows"].as_array().unwrap().iter().filter_map(|row| {
            let errors: Vec<f64> = forces
                .iter()
                .map(|&f| at(row, f, "mean_abs_d_alpha_vs_verification_deg"))
                .collect::<Option<_>>()?;
            let seconds: f64 = forces
                .iter()
                .map(|&f| at(row, f, "mean_wall_s_per_fold"))
                .sum::<Option<f64>>()?;
            let within = errors.iter().all(|&e| e <= tolerance_deg) && !row["setting"].is_null();
            within.then(|| (seconds, row["setting"].clone()))
        });
        measured
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("a setting within the tolerance")
            .1
    }

    fn auto(measured: &MeasuredSettings, force: f64, tolerance_deg: f64) -> ScreenPick {
        let sim = crate::design::DesignConfig::default().sim;
        measured.choose(
            ScreenChoice::Auto,
            tolerance_deg,
            force,
            (Backend::Fast, &sim),
        )
    }

    /// The screening pick is all a design takes from data/accuracy.json: with every time in it
    /// swapped, each pick, and so each design, is the same, while the seconds alone would have
    /// picked another setting.
    #[test]
    fn the_screening_setting_does_not_depend_on_the_measured_times() {
        let original: Value = serde_json::from_str(ACCURACY_JSON).unwrap();
        let swapped = times_swapped();
        assert_ne!(original, swapped);
        let (a, b) = (
            MeasuredSettings::from_json(ACCURACY_JSON).unwrap(),
            MeasuredSettings::from_json(&swapped.to_string()).unwrap(),
        );
        let mut clock_moved = false;
        for force in [0.5, 1.5, 3.0] {
            for tolerance in [0.5, 1.0, 1.5, 2.5, 3.5, 5.0, 50.0] {
                assert_eq!(auto(&a, force, tolerance), auto(&b, force, tolerance));
                clock_moved |= quickest_by_the_clock(&original, &[force], tolerance)
                    != quickest_by_the_clock(&swapped, &[force], tolerance);
            }
        }
        assert!(
            clock_moved,
            "the swap moves no pick by seconds: it tests nothing"
        );
    }

    /// More substeps cost more at every resolution, and more bodies at like steps; at the
    /// design's tolerance each force's pick is the one the seconds picked too: N = 64 and 1
    /// substep where it folds stably, 2 substeps at 3 N, where 1 goes unstable.
    #[test]
    fn the_cost_of_a_fold_grows_with_its_bodies_and_substeps() {
        let measured = MeasuredSettings::builtin().unwrap();
        let models = measured.models(&[0.5, 1.5]);
        let cost = |bodies, substeps| {
            models
                .iter()
                .find(|m| {
                    m.model
                        == SimSetting {
                            backend: Backend::Fast,
                            membrane_bodies: bodies,
                            substeps,
                        }
                })
                .map(|m| m.cost_per_fold)
                .unwrap()
        };
        for bodies in [32, 48, 64] {
            assert!(cost(bodies, 1) < cost(bodies, 2) && cost(bodies, 2) < cost(bodies, 4));
        }
        assert!(cost(32, 2) < cost(64, 2) && cost(64, 2) < cost(100, 2));
        let tolerance = crate::design::DesignConfig::default().screen_tolerance_deg;
        let original: Value = serde_json::from_str(ACCURACY_JSON).unwrap();
        for (force, substeps) in [(0.5, 1), (1.5, 1), (3.0, 2)] {
            let pick = auto(&measured, force, tolerance);
            assert_eq!(
                (pick.model.membrane_bodies, pick.model.substeps),
                (64, substeps),
                "{pick:?}"
            );
            let by_the_clock = quickest_by_the_clock(&original, &[force], tolerance);
            assert_eq!(serde_json::to_value(pick.model).unwrap(), by_the_clock);
        }
    }
}
