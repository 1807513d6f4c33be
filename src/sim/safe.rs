//! Safe settings: a fold that goes unstable at the given settings is repeated with twice the
//! substeps (stiff cells need a shorter substep to resolve their pressure forces), up to
//! [`MAX_RETRY_SUBSTEPS`], and the caller is told which settings were used and why.
use serde::{Deserialize, Serialize};

use super::{ChainModel, SimError};

/// Most substeps the automatic retry of an unstable fold goes to.
pub const MAX_RETRY_SUBSTEPS: usize = 16;

/// Settings chosen because the given ones went unstable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SafeSettings {
    /// Substeps per step of the run that was kept.
    pub substeps: usize,
    /// Every attempt that went unstable, e.g. "unstable with 2 substeps (step 2, cell 0: ...)".
    pub reason: String,
}

/// The result of the first stable attempt, and the model it ran on.
#[derive(Clone, Debug)]
pub struct SafeRun<T> {
    pub result: T,
    /// `model` as given, or with the substeps that made it stable.
    pub model: ChainModel,
    /// `None` when the given settings were stable.
    pub safe_settings: Option<SafeSettings>,
}

/// Runs `attempt` on `model`; while it fails with [`SimError::Unstable`] and doubling the
/// substeps stays within [`MAX_RETRY_SUBSTEPS`] (and a step's work within
/// [`super::config::MAX_STEP_WORK`]), runs it again on the model with twice the substeps.
/// Whatever an attempt collects (frames, progress) lives in its closure call, so a failed
/// attempt leaves nothing behind. When every attempt fails, the last error is returned, naming
/// the earlier failures too.
pub fn with_safe_settings<T>(
    mut model: ChainModel,
    mut attempt: impl FnMut(&ChainModel) -> Result<T, SimError>,
) -> Result<SafeRun<T>, SimError> {
    let mut failures: Vec<String> = Vec::new();
    loop {
        let substeps = model.cfg.substeps;
        match attempt(&model) {
            Ok(result) => {
                let safe_settings = (!failures.is_empty()).then(|| SafeSettings {
                    substeps,
                    reason: failures.join("; "),
                });
                return Ok(SafeRun {
                    result,
                    model,
                    safe_settings,
                });
            }
            Err(SimError::Unstable { step, cell, reason })
                if substeps * 2 <= MAX_RETRY_SUBSTEPS && within_step_work(&model, substeps * 2) =>
            {
                failures.push(format!(
                    "unstable with {substeps} substeps (step {step}, cell {cell}: {reason})"
                ));
                model = with_substeps(&model, substeps * 2);
            }
            Err(SimError::Unstable { step, cell, reason }) if !failures.is_empty() => {
                return Err(SimError::Unstable {
                    step,
                    cell,
                    reason: format!(
                        "{reason} (with {substeps} substeps, the most tried; earlier: {})",
                        failures.join("; ")
                    ),
                });
            }
            Err(e) => return Err(e),
        }
    }
}

/// Whether `model` can be stepped with `substeps` substeps within the work a step may take.
fn within_step_work(model: &ChainModel, substeps: usize) -> bool {
    let cfg = super::SimConfig {
        substeps,
        ..model.cfg.clone()
    };
    cfg.validate_step_work(model.num_cells()).is_ok()
}

/// `model` with `substeps` substeps per step, and its coarse start (if any) with as many more,
/// everything else (the initial joint bends too) as it was; nothing of the model depends on the
/// substeps.
fn with_substeps(model: &ChainModel, substeps: usize) -> ChainModel {
    let mut model = model.clone();
    let factor = substeps / model.cfg.substeps;
    model.cfg.substeps = substeps;
    if let Some(coarse) = &mut model.cfg.coarse_start {
        coarse.substeps = (coarse.substeps * factor).min(MAX_RETRY_SUBSTEPS);
    }
    model
}
