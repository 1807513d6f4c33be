//! The simulator setting of the design's screening folds, chosen from the speed and error of
//! every setting as measured by `softfold bench accuracy` (`data/accuracy.json`): the cheapest
//! one whose fold angles agree with the verification's within a tolerance; and the check that
//! the screened candidates verified fit as they screened.
use serde::{Deserialize, Serialize};

use crate::benchmark::accuracy::AccuracyReport;
use crate::sim::{Backend, SimConfig, SimSetting};

use super::{list_forces, DesignError};

/// How the screening setting is chosen: `"auto"`, or `{"fixed": {"backend": "fast",
/// "membrane_bodies": 64, "substeps": 2}}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ScreenChoice {
    /// The cheapest measured setting within the tolerance of the verification.
    Auto,
    Fixed(SimSetting),
}

/// The screening setting used, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScreenPick {
    pub model: SimSetting,
    /// Measured mean |d alpha| against the verification setting at the worst of the design's
    /// magnet forces, degrees (`null` when the setting was not measured at all of them).
    pub alpha_error_vs_verification_deg: Option<f64>,
    /// Measured seconds per fold (`null` when not measured).
    pub wall_s_per_fold: Option<f64>,
    pub reason: String,
}

/// One measured simulator setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredModel {
    pub model: SimSetting,
    /// Mean seconds per fold over the chains at the forces asked for.
    pub wall_s_per_fold: f64,
    /// Mean |d alpha| against the verification at the worst of the forces asked for, degrees.
    pub alpha_error_vs_verification_deg: f64,
}

/// The settings that `softfold bench accuracy` measured at every force of `magnet_forces_n`
/// (embedded from `data/accuracy.json`), with the verification setting and the simulation
/// configuration they were measured against. A setting is only as good as at its worst force: a
/// design screens every force it may choose with the same setting.
pub fn measured_models(
    magnet_forces_n: &[f64],
) -> Result<(Vec<MeasuredModel>, SimSetting, SimConfig), DesignError> {
    let report =
        AccuracyReport::builtin().map_err(|e| DesignError::InvalidConfig(e.to_string()))?;
    let models = report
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
                model: r.setting?,
                wall_s_per_fold: at_forces.iter().map(|m| m.0).sum::<f64>()
                    / at_forces.len() as f64,
                alpha_error_vs_verification_deg: at_forces.iter().map(|m| m.1).fold(0.0, f64::max),
            })
        })
        .collect();
    Ok((models, report.verification, report.sim))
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
    let (models, measured_verification, measured_at) = measured_models(magnet_forces_n)?;
    let comparable = SimSetting::of(verification_backend, verification) == measured_verification
        && same_physics(verification, &measured_at);
    let forces = list_forces(magnet_forces_n, " and ");
    let lookup = |model: SimSetting| models.iter().find(|m| m.model == model);
    let pick = |m: &MeasuredModel, reason: String| ScreenPick {
        model: m.model,
        alpha_error_vs_verification_deg: Some(m.alpha_error_vs_verification_deg),
        wall_s_per_fold: Some(m.wall_s_per_fold),
        reason,
    };
    let unmeasured = |model: SimSetting, reason: String| ScreenPick {
        model,
        alpha_error_vs_verification_deg: None,
        wall_s_per_fold: None,
        reason,
    };
    if let ScreenChoice::Fixed(model) = choice {
        let reason = "given in the design parameters".to_string();
        return Ok(match lookup(model).filter(|_| comparable) {
            Some(m) => pick(m, reason),
            None => unmeasured(model, reason),
        });
    }
    let own_setting = SimSetting::of(Backend::Fast, verification);
    if !comparable {
        return Ok(unmeasured(
            own_setting,
            format!(
                "bench accuracy measured the settings against {} with other simulation \
                 parameters than this verification's ({}): the fast backend at the \
                 verification's resolution and substeps",
                measured_verification.describe(),
                SimSetting::of(verification_backend, verification).describe()
            ),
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

/// Hausdorff distance (pitches) by which a screened candidate may verify worse than it screened
/// before the report warns that screening and verification disagree: beyond the screening's
/// measured error, which moves a fit by a tenth of a pitch or two.
pub const SCREENING_DISAGREEMENT_PITCH: f64 = 0.5;

/// A screened candidate's fit on the screening setting and in the verification.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScreeningCheck {
    pub screened_hausdorff_pitch: f64,
    pub verified_hausdorff_pitch: f64,
}
