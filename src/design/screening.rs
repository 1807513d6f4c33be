//! The simulator setting of the design's screening folds, chosen from the speed and error of
//! every setting as measured by `softfold bench accuracy` (`data/accuracy.json`): the cheapest
//! one whose fold angles agree with the verification's within a tolerance.
use serde::{Deserialize, Serialize};

use crate::sim::{Backend, SimConfig};

use super::{list_forces, DesignError};

/// A simulator setting: integrator, membrane resolution and substeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimModel {
    pub backend: Backend,
    /// Membrane bodies per cell.
    pub membrane_bodies: usize,
    /// Substeps per step.
    pub substeps: usize,
}

impl SimModel {
    /// `sim` with this setting's resolution and substeps.
    pub fn apply(&self, sim: &SimConfig) -> SimConfig {
        SimConfig {
            membrane_bodies: self.membrane_bodies,
            substeps: self.substeps,
            ..sim.clone()
        }
    }

    /// "fast backend, N = 64, 2 substeps".
    pub fn describe(&self) -> String {
        format!(
            "{} backend, N = {}, {} substeps",
            self.backend.name(),
            self.membrane_bodies,
            self.substeps
        )
    }
}

/// How the screening setting is chosen: `"auto"`, or `{"fixed": {"backend": "fast",
/// "membrane_bodies": 64, "substeps": 2}}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ScreenChoice {
    /// The cheapest measured setting within the tolerance of the verification.
    Auto,
    Fixed(SimModel),
}

/// The screening setting used, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScreenPick {
    pub model: SimModel,
    /// Measured mean |d alpha| against the verification setting at the worst of the design's
    /// magnet forces, degrees (`null` when the setting was not measured at all of them).
    pub alpha_error_vs_verification_deg: Option<f64>,
    /// Measured seconds per fold (`null` when not measured).
    pub wall_s_per_fold: Option<f64>,
    pub reason: String,
}

/// A row of `data/accuracy.json` (the `bench accuracy` report); the fold table's row has no
/// backend.
#[derive(Deserialize)]
struct MeasuredRow {
    backend: Option<Backend>,
    membrane_bodies: Option<usize>,
    substeps: Option<usize>,
    per_force: Vec<MeasuredAtForce>,
}

/// A row's means at one magnet force.
#[derive(Deserialize)]
struct MeasuredAtForce {
    magnet_force_n: f64,
    mean_wall_s_per_fold: Option<f64>,
    mean_abs_d_alpha_vs_verification_deg: Option<f64>,
}

#[derive(Deserialize)]
struct Measured {
    /// The verification setting the errors were measured against: rapier with this
    /// configuration.
    variant_sim: SimConfig,
    rows: Vec<MeasuredRow>,
}

/// One measured simulator setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredModel {
    pub model: SimModel,
    /// Mean seconds per fold over the chains at the forces asked for.
    pub wall_s_per_fold: f64,
    /// Mean |d alpha| against the verification at the worst of the forces asked for, degrees.
    pub alpha_error_vs_verification_deg: f64,
}

/// The settings that `softfold bench accuracy` measured at every force of `magnet_forces_n`
/// (embedded from `data/accuracy.json`), and the simulation configuration they were measured
/// at. A setting is only as good as at its worst force: a design screens every force it may
/// choose with the same setting.
pub fn measured_models(
    magnet_forces_n: &[f64],
) -> Result<(Vec<MeasuredModel>, SimConfig), DesignError> {
    let measured: Measured = serde_json::from_str(include_str!("../../data/accuracy.json"))
        .map_err(|e| DesignError::InvalidConfig(format!("data/accuracy.json: {e}")))?;
    let models = measured
        .rows
        .iter()
        .filter_map(|r| {
            let at_forces = magnet_forces_n
                .iter()
                .map(|&f| {
                    let m = r.per_force.iter().find(|m| m.magnet_force_n == f)?;
                    Some((
                        m.mean_wall_s_per_fold?,
                        m.mean_abs_d_alpha_vs_verification_deg?,
                    ))
                })
                .collect::<Option<Vec<_>>>()
                .filter(|v| !v.is_empty())?;
            Some(MeasuredModel {
                model: SimModel {
                    backend: r.backend?,
                    membrane_bodies: r.membrane_bodies?,
                    substeps: r.substeps?,
                },
                wall_s_per_fold: at_forces.iter().map(|m| m.0).sum::<f64>()
                    / at_forces.len() as f64,
                alpha_error_vs_verification_deg: at_forces.iter().map(|m| m.1).fold(0.0, f64::max),
            })
        })
        .collect();
    Ok((models, measured.variant_sim))
}

/// The screening setting for a design at the magnet forces `magnet_forces_n`, verified by
/// `verification_backend` at `verification`.
pub fn choose_screening(
    choice: ScreenChoice,
    tolerance_deg: f64,
    magnet_forces_n: &[f64],
    verification_backend: Backend,
    verification: &SimConfig,
) -> Result<ScreenPick, DesignError> {
    let (models, measured_at) = measured_models(magnet_forces_n)?;
    let forces = list_forces(magnet_forces_n, " and ");
    let lookup = |model: SimModel| models.iter().find(|m| m.model == model);
    let pick = |m: &MeasuredModel, reason: String| ScreenPick {
        model: m.model,
        alpha_error_vs_verification_deg: Some(m.alpha_error_vs_verification_deg),
        wall_s_per_fold: Some(m.wall_s_per_fold),
        reason,
    };
    let unmeasured = |model: SimModel, reason: String| ScreenPick {
        model,
        alpha_error_vs_verification_deg: None,
        wall_s_per_fold: None,
        reason,
    };
    if let ScreenChoice::Fixed(model) = choice {
        let reason = "given in the design parameters".to_string();
        let comparable =
            verification_backend == Backend::Rapier && same_physics(verification, &measured_at);
        return Ok(match lookup(model).filter(|_| comparable) {
            Some(m) => pick(m, reason),
            None => unmeasured(model, reason),
        });
    }
    let own_setting = SimModel {
        backend: Backend::Fast,
        membrane_bodies: verification.membrane_bodies,
        substeps: verification.substeps,
    };
    if verification_backend != Backend::Rapier {
        return Ok(unmeasured(
            SimModel {
                backend: verification_backend,
                ..own_setting
            },
            "the settings were measured against rapier, not this verification's backend: \
             screening with the verification's own setting"
                .into(),
        ));
    }
    if !same_physics(verification, &measured_at) {
        return Ok(unmeasured(
            own_setting,
            "the verification's simulation parameters differ from those bench accuracy \
             measured: the fast backend at the verification's resolution and substeps"
                .into(),
        ));
    }
    let cheapest = models
        .iter()
        .filter(|m| m.alpha_error_vs_verification_deg <= tolerance_deg)
        .min_by(|a, b| a.wall_s_per_fold.total_cmp(&b.wall_s_per_fold));
    Ok(match cheapest {
        Some(m) => pick(
            m,
            format!(
                "the cheapest setting measured within {tolerance_deg} deg of the verification \
                 at {forces} N"
            ),
        ),
        None => unmeasured(
            own_setting,
            format!(
                "no setting measured at {forces} N is within {tolerance_deg} deg of the \
                 verification: the fast backend at the verification's resolution and substeps"
            ),
        ),
    })
}

/// Whether two configurations fold alike: equal but for when a fold stops.
fn same_physics(a: &SimConfig, b: &SimConfig) -> bool {
    let stop_free = |c: &SimConfig| SimConfig {
        until_settled: false,
        fold_steps: 0,
        max_steps: 0,
        ..c.clone()
    };
    stop_free(a) == stop_free(b)
}
