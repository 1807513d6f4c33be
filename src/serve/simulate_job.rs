//! A fold of a sequence for the page: the measurements of `softfold simulate --out`, its picture
//! and the fold's frames.
use std::ops::ControlFlow;
use std::time::Instant;

use serde::Serialize;
use softfold::design::CancelFlag;
use softfold::render;
use softfold::sim::{
    with_safe_settings, Backend, ChainModel, FoldOutcome, FoldReport, Sequence, SimError, Vec2,
};

use super::error::ApiError;
use super::pictures::frame_svgs;

/// The CLI's default integrator.
const BACKEND: Backend = Backend::Fast;
/// Frames kept for the page's slider (as the CLI's animation).
const FRAMES: usize = 48;
/// Width of the folded chain's picture, px (as the CLI's).
const PICTURE_WIDTH_PX: u32 = 1000;

/// The answer of `POST /api/simulations`: `softfold simulate --out`'s report without the input
/// path, plus the pictures.
#[derive(Serialize)]
struct Simulation<'a> {
    #[serde(flatten)]
    fold: FoldReport<'a>,
    picture_svg: String,
    frames_svg: Vec<String>,
}

/// A sequence checked before it is folded.
pub struct FoldJob {
    sequence: Sequence,
    model: ChainModel,
}

impl FoldJob {
    /// Parses SEQ.json (or a design.json) text; the library's message says what is wrong, a
    /// cell numbered from 1 as the page's rows.
    pub fn parse(text: &str) -> Result<FoldJob, ApiError> {
        let unprocessable = |e: SimError| ApiError::Unprocessable(e.to_string());
        let sequence = Sequence::from_json(text).map_err(unprocessable)?;
        for (i, cell) in sequence.cells.iter().enumerate() {
            cell.resolve(i + 1).map_err(unprocessable)?;
        }
        let model = sequence.model().map_err(unprocessable)?;
        Ok(FoldJob { sequence, model })
    }

    /// Folds the chain (with more substeps if it goes unstable, as the CLI), stopping at the
    /// next step once `cancel` is set.
    pub fn run(self, cancel: &CancelFlag) -> Result<serde_json::Value, ApiError> {
        let started = Instant::now();
        let run = with_safe_settings(self.model, |model| fold_with_frames(model, cancel))
            .map_err(|e| ApiError::Unprocessable(page_words(e)))?;
        let (model, (outcome, frames)) = (run.model, run.result);
        let wall_s = started.elapsed().as_secs_f64();
        let picture = render::chain_picture(&model, &outcome.final_positions);
        let bounds = picture.bounds(model.cfg.cell_radius * 0.5);
        let report = Simulation {
            fold: FoldReport::new(
                BACKEND,
                &self.sequence,
                run.safe_settings,
                &model.cells,
                &outcome,
                wall_s,
            ),
            picture_svg: render::to_svg(&picture, bounds, PICTURE_WIDTH_PX),
            frames_svg: frame_svgs(&model, &frames),
        };
        serde_json::to_value(&report).map_err(|e| ApiError::Internal(e.to_string()))
    }
}

fn fold_with_frames(
    model: &ChainModel,
    cancel: &CancelFlag,
) -> Result<(FoldOutcome, Vec<Vec<Vec2>>), SimError> {
    let cfg = &model.cfg;
    let planned = if cfg.until_settled {
        cfg.max_steps.max(cfg.fold_steps + cfg.measure_steps)
    } else {
        cfg.fold_steps + cfg.measure_steps
    };
    let frame_every = (planned / FRAMES).max(1);
    let (outcome, mut frames) =
        softfold::sim::fold_with_frames(model, BACKEND, Some(frame_every), &mut |_| match cancel
            .is_cancelled()
        {
            true => ControlFlow::Break(()),
            false => ControlFlow::Continue(()),
        })?;
    // Frames are kept every few steps: the last one may be short of the end.
    frames.push(outcome.final_positions.clone());
    Ok((outcome, frames))
}

/// A fold's error with its cell numbered from 1, as the page's rows.
fn page_words(e: SimError) -> String {
    match e {
        SimError::Unstable { step, cell, reason } => format!(
            "the fold went unstable at step {step}, at cell {}: {reason}",
            cell + 1
        ),
        e => e.to_string(),
    }
}
