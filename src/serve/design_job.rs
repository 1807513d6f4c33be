//! A design run for the page: the library's design, its progress as events, and the result the
//! page shows (design.json, its warnings in words, SEQ.json, the overlay and the fold's frames).
//! A target of several shapes, or a request for more than one chain, is designed as
//! `softfold design --chains K` designs it ([`super::chains_result`]).
use std::time::Instant;

use serde::Deserialize;
use softfold::characterize::FoldModel;
use softfold::design::chains::{self, design_chains};
use softfold::design::{
    cell_counts, design, CancelFlag, DesignConfig, DesignError, DesignRun, Progress, Reporter,
};
use softfold::sim::{Backend, MAX_CELLS};

use super::chains_result::chains_result;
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
    /// The most chains (`softfold design --chains`): 1, the default, designs one chain unless
    /// the target is of several shapes, which get one chain each at least.
    #[serde(default = "one_chain")]
    pub chains: usize,
}

fn one_chain() -> usize {
    1
}

/// A design checked as far as it can be before the search.
pub struct DesignJob {
    target: NamedTarget,
    cfg: DesignConfig,
    chains: usize,
}

impl DesignRequest {
    /// Loads the target and refuses what the design would refuse, so that bad input is an
    /// answer of its own rather than an error after the search.
    pub fn prepare(self) -> Result<DesignJob, ApiError> {
        let target = self.target.load()?;
        let cfg = self.parameters.resolved();
        let checked = match several(&target, self.chains) {
            false => cfg
                .validate()
                .and_then(|()| cell_counts(target.target(), cfg.max_cells).map(drop)),
            true => chains::check(&cfg, self.chains, &target.shapes).map(drop),
        };
        checked.map_err(|e| ApiError::Unprocessable(target.message(with_fields(e))))?;
        Ok(DesignJob {
            target,
            cfg,
            chains: self.chains,
        })
    }
}

/// Whether the design is of several chains: a target of several shapes, or more than one chain
/// asked for (as `softfold design` decides).
fn several(target: &NamedTarget, chains: usize) -> bool {
    !target.shapes.is_single() || chains != 1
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
        let reporter = Reporter::new(
            |p| send(DesignEvent::Progress(self.named_progress(p))),
            cancel.clone(),
        );
        let refused = |e: DesignError| ApiError::Unprocessable(self.target.message(e));
        let outcome = FoldModel::builtin_for(self.cfg.sim.model)
            .map_err(|e| ApiError::Internal(e.to_string()))
            .and_then(|model| {
                let (target, cfg) = (&self.target, &self.cfg);
                if several(target, self.chains) {
                    let assembly = pool.install(|| {
                        design_chains(&target.shapes, cfg, self.chains, model, BACKEND, &reporter)
                    });
                    return chains_result(&assembly.map_err(refused)?, target, cfg, BACKEND);
                }
                let run = pool
                    .install(|| design(target.target(), cfg, model, BACKEND, &reporter))
                    .map_err(refused)?;
                self.result(&run, started.elapsed().as_secs_f64())
            });
        // A cancelled design ends with its own error, or with a result nobody waits for.
        if cancel.is_cancelled() {
            return;
        }
        let event = match outcome {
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
            target.target(),
            &target.name,
            &self.cfg,
            BACKEND,
            total_s,
        )?;
        let warnings = page_warnings(run, target.target(), &self.cfg);
        let marked = warnings.iter().any(|w| !w.marks.is_empty());
        Ok(serde_json::json!({
            "design": report,
            "warnings": warnings,
            "sequence": run.verified.sequence,
            "overlay_svg": overlay_svg(run, target.target()).map_err(|e| internal(&e))?,
            "legend": legend(run, marked),
            "frames_svg": fold_frame_svgs(run, target.target(), FRAME_WIDTH_PX)
                .map_err(|e| internal(&e))?,
        }))
    }

    /// `progress` naming the chain's piece as the user knows the target.
    fn named_progress(&self, progress: &Progress) -> Progress {
        let mut progress = progress.clone();
        if let Some(chain) = &mut progress.chain {
            chain.piece = self.target.renamed(&chain.piece);
        }
        progress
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
