//! A design run for the page: the library's design, its progress as events, and the result the
//! page shows (design.json, its warnings in words, SEQ.json, the overlay and the fold's frames).
use std::time::Instant;

use serde::Deserialize;
use softfold::characterize::FoldModel;
use softfold::design::{
    cell_counts, design, CancelFlag, DesignConfig, DesignError, DesignRun, Progress, Reporter,
};
use softfold::sim::{Backend, MAX_CELLS};

use super::error::ApiError;
use super::legend::legend;
use super::report::design_json;
use super::target_input::{NamedTarget, TargetInput};
use super::warnings::page_warnings;
use softfold::design::overlay::{fold_frame_svgs, overlay_svg};

/// The verification's integrator: the CLI's default.
const BACKEND: Backend = Backend::Fast;

/// `POST /api/designs`: the target and the design parameters (any field of design.json's
/// `parameters`, the rest default).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignRequest {
    pub target: TargetInput,
    #[serde(default, deserialize_with = "softfold::input::object")]
    pub parameters: DesignConfig,
}

/// A design checked as far as it can be before the search.
pub struct DesignJob {
    target: NamedTarget,
    cfg: DesignConfig,
}

impl DesignRequest {
    /// Loads the target and refuses what the design would refuse, so that bad input is an
    /// answer of its own rather than an error after the search.
    pub fn prepare(self) -> Result<DesignJob, ApiError> {
        let target = self.target.load()?;
        let cfg = self.parameters;
        cfg.validate()
            .and_then(|()| cell_counts(&target.target, cfg.max_cells).map(drop))
            .map_err(|e| ApiError::Unprocessable(target.message(with_fields(e))))?;
        Ok(DesignJob { target, cfg })
    }
}

pub enum DesignEvent {
    Progress(Progress),
    Result(Box<serde_json::Value>),
    Error(String),
}

impl DesignJob {
    /// Runs the design, telling `send` its progress and then its result or error; returns early,
    /// sending nothing more, once `cancel` is set.
    pub fn run(
        self,
        pool: &rayon::ThreadPool,
        cancel: &CancelFlag,
        send: &(dyn Fn(DesignEvent) + Sync),
    ) {
        let started = Instant::now();
        let reporter = Reporter::new(|p| send(DesignEvent::Progress(p.clone())), cancel.clone());
        let outcome = FoldModel::builtin_for(self.cfg.sim.model)
            .map_err(|e| ApiError::Internal(e.to_string()))
            .and_then(|model| {
                pool.install(|| design(&self.target.target, &self.cfg, model, BACKEND, &reporter))
                    .map_err(|e| ApiError::Unprocessable(self.target.message(e)))
            });
        // A cancelled design ends with its own error, or with a result nobody waits for.
        if cancel.is_cancelled() {
            return;
        }
        let total_s = started.elapsed().as_secs_f64();
        let event = match outcome.and_then(|run| self.result(&run, total_s)) {
            Ok(result) => DesignEvent::Result(Box::new(result)),
            Err(e) => DesignEvent::Error(e.to_string()),
        };
        send(event);
    }

    fn result(&self, run: &DesignRun, total_s: f64) -> Result<serde_json::Value, ApiError> {
        let internal = |e: &dyn std::fmt::Display| ApiError::Internal(e.to_string());
        let target = &self.target;
        let report = design_json(
            run,
            &target.target,
            &target.name,
            &self.cfg,
            BACKEND,
            total_s,
        )?;
        let warnings = page_warnings(run, &target.target, &self.cfg);
        let marked = warnings.iter().any(|w| !w.marks.is_empty());
        Ok(serde_json::json!({
            "design": report,
            "warnings": warnings,
            "sequence": run.verified.sequence,
            "overlay_svg": overlay_svg(run, &target.target).map_err(|e| internal(&e))?,
            "legend": legend(run, marked),
            "frames_svg": fold_frame_svgs(run, &target.target, FRAME_WIDTH_PX)
                .map_err(|e| internal(&e))?,
        }))
    }
}

/// Width of a fold frame, px.
const FRAME_WIDTH_PX: u32 = 480;

/// A design error in the page's words: with the field that fixes it.
fn with_fields(e: DesignError) -> String {
    match e {
        DesignError::TooManyCells {
            name,
            needed,
            allowed,
        } => format!(
            "{name} needs about {needed} cells at its stroke width, more than the {allowed} of \
             Cells (most): raise Cells (most) (at most {MAX_CELLS}), or make the stroke about \
             {:.1} times thicker (a larger stroke-width in an SVG, bolder lines in a PNG): a \
             chain has about one cell per stroke width along its path",
            (10.0 * needed as f64 / allowed as f64).ceil() / 10.0
        ),
        e => e.to_string(),
    }
}
