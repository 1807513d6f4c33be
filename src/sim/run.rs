//! A sequence folded as `softfold simulate` folds it and result.json records it: the command
//! line's overrides, the fold repeated with more substeps if it goes unstable, and the report.
//! The CLI and the Python package share it, so that both write the same result.json.
use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::protocol::{fold_with_frames, FoldOutcome, FoldReport};
use super::safe::{with_safe_settings, SafeSettings};
use super::{Backend, ChainModel, Sequence, SimError, Vec2};

/// What `softfold simulate` may change in a sequence's `sim` before folding it.
#[derive(Clone, Debug, Default)]
pub struct SimOverrides {
    /// Fold steps before measuring (`sim.fold_steps`; not used with `until_settled`).
    pub fold_steps: Option<usize>,
    /// Membrane bodies per cell (`sim.membrane_bodies`; a multiple of 4).
    pub membrane_bodies: Option<usize>,
    /// Substeps per step (`sim.substeps`).
    pub substeps: Option<usize>,
    /// Fold until settled (at most `sim.max_steps`) instead of the fixed protocol; `false`
    /// keeps the sequence's own `sim.until_settled`.
    pub until_settled: bool,
}

impl SimOverrides {
    /// `sequence` with these overrides applied.
    pub fn apply(&self, mut sequence: Sequence) -> Sequence {
        let sim = &mut sequence.sim;
        sim.fold_steps = self.fold_steps.unwrap_or(sim.fold_steps);
        sim.membrane_bodies = self.membrane_bodies.unwrap_or(sim.membrane_bodies);
        sim.substeps = self.substeps.unwrap_or(sim.substeps);
        sim.until_settled |= self.until_settled;
        sequence
    }
}

/// Steps a fold of `model` may take: what its progress counts up to (a fold until settled may
/// stop sooner).
pub fn planned_steps(model: &ChainModel) -> usize {
    let total = model.cfg.fold_steps + model.cfg.measure_steps;
    // A coarse start is a second fold to rest, of at most `max_steps` too.
    let stages = 1 + usize::from(model.cfg.coarse_start.is_some());
    if model.cfg.until_settled {
        stages * model.cfg.max_steps.max(total)
    } else {
        total
    }
}

/// A folded sequence.
#[derive(Clone, Debug)]
pub struct Simulated {
    /// The sequence as folded.
    pub sequence: Sequence,
    /// Its chain, with the substeps that made it stable.
    pub model: ChainModel,
    pub outcome: FoldOutcome,
    /// Membrane body positions at the start and every `frame_every`-th step.
    pub frames: Vec<Vec<Vec2>>,
    /// Present when the sequence's settings went unstable and the fold was repeated.
    pub safe_settings: Option<SafeSettings>,
    pub backend: Backend,
    pub wall_s: f64,
}

/// result.json: the input's name, the measurements and every parameter; for a design folded
/// again, how it lands on the design's target (`design_score`).
#[derive(Serialize)]
struct SimulationReport<'a, S: Serialize> {
    input: &'a Path,
    #[serde(skip_serializing_if = "Option::is_none")]
    design_score: Option<S>,
    #[serde(flatten)]
    fold: FoldReport<'a>,
}

/// Folds `sequence` from the straight chain on `backend`, repeating the fold with more substeps
/// while it goes unstable; keeps frames every `frame_every` steps when given, and `on_step` sees
/// every step and may break the fold ([`SimError::Cancelled`]).
pub fn simulate(
    sequence: Sequence,
    backend: Backend,
    frame_every: Option<usize>,
    on_step: &mut dyn FnMut(usize) -> ControlFlow<()>,
) -> Result<Simulated, SimError> {
    let started = Instant::now();
    let run = with_safe_settings(sequence.model()?, |model| {
        fold_with_frames(model, backend, frame_every, on_step)
    })?;
    let (outcome, frames) = run.result;
    Ok(Simulated {
        sequence,
        model: run.model,
        outcome,
        frames,
        safe_settings: run.safe_settings,
        backend,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

impl Simulated {
    /// result.json of this fold, read from `input`: pretty JSON, newline-terminated.
    pub fn report_json(&self, input: &Path) -> Result<String, serde_json::Error> {
        self.report_json_scored(input, None::<()>)
    }

    /// [`Self::report_json`] with a design's `design_score` when given.
    pub fn report_json_scored<S: Serialize>(
        &self,
        input: &Path,
        design_score: Option<S>,
    ) -> Result<String, serde_json::Error> {
        crate::output::pretty_json(&SimulationReport {
            input,
            design_score,
            fold: self.fold_report(),
        })
    }

    /// The measurements and every parameter of this fold, as result.json records them.
    pub fn fold_report(&self) -> FoldReport<'_> {
        FoldReport::new(
            self.backend,
            &self.sequence,
            self.safe_settings.clone(),
            &self.model.cells,
            &self.outcome,
            self.wall_s,
        )
    }
}
