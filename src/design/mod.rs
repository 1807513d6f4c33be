//! Inverse design: from a target shape to a cell sequence (magnet types + softness), searched on
//! the fold lookup table and verified by full simulation. [`design`] runs the stages of
//! docs/design-method.md, one function each:
//!
//! 1. [`plan_layouts`]: the target's chain path resampled into n cells, whose turning angles are
//!    what each cell must produce.
//! 2. [`Search::directions`](evolve::Search::directions): every layout's fold directions
//!    ([`directions`]).
//! 3. [`Search::seed_softness`](evolve::Search::seed_softness): their softness by QP ([`qp`]).
//! 4. [`Search::run`](evolve::Search::run): the evolutionary search ([`evolve`]) refines
//!    directions, softness and the number of cells, scored by the table's forward model.
//! 5. [`screening`]: the best candidates folded on a cheap simulator setting
//!    ([`screen_setting`]) and corrected by what they folded.
//! 6. `verification`: the best screened ones simulated in full, on from their screening folds'
//!    rest states ([`DesignConfig::verify_from_screening`]); the best verified one is kept.
//!    Both stages fold through `folder`, each fold by [`verify`](verify::verify).
//! 7. `searched::layout_report`, the cells' turning against their folds' range ([`turning`])
//!    and [`warnings`]: what the report says of it, and the ceilings of its layouts
//!    ([`ceiling`]).
//!
//! Stages 1 to 4 are `searched`, shared with [`predict::predict`], which reports the fold
//! table's best design, placed as in stage 7, without simulating.
//! [`chains`] designs several chains, each by these stages, for a target of several shapes or a
//! shape one chain cannot fold.
pub mod ceiling;
pub mod chains;
mod config;
pub mod directions;
pub mod estimate;
pub mod evolve;
pub mod fabrication;
mod folder;
pub mod job;
pub mod layout;
pub mod overlay;
pub mod placement;
pub mod predict;
pub mod progress;
pub mod qp;
pub mod refold;
pub mod report;
pub mod robustness;
pub mod screen_setting;
pub mod screening;
mod searched;
mod secant;
pub mod shortfall;
pub mod spread;
pub mod turning;
mod verification;
pub mod verify;
pub mod warnings;

use serde::Serialize;

pub use crate::characterize::LOW_MAGNET_FORCE_N;
use crate::characterize::{FoldModel, TableError};
use crate::render::RenderError;
use crate::shape::{ShapeError, Target};
use crate::sim::{Backend, SimConfig, SimError};
use ceiling::LayoutCeiling;
pub(crate) use config::within_tolerances;
pub use config::{
    DesignConfig, SoftnessMode, MAX_ESTIMATE_SAMPLES, MAX_GENERATIONS, MAX_POPULATION,
    MAX_QP_ITERATIONS, MAX_ROUNDS, MAX_SCREEN_CANDIDATES, MIN_CELLS, MIN_POPULATION,
};
use estimate::{estimate, Judged, SuccessEstimate};
use folder::{Folder, Simulator, Simulators};
use layout::Layout;
pub use layout::{cell_counts, plan_layouts, plan_layouts_of};
pub use progress::{CancelFlag, ChainStep, Progress, Reporter, Stage};
use screen_setting::{choose_screening, ScreenPick};
use screening::{screen_and_correct, ScreeningCheck};
use searched::{layout_report, placed_prediction, searched, Searched};
use shortfall::success_warning;
use verification::{verification_config, verify_best};
use verify::{ShapeScore, SimulatedFold};
use warnings::design_warnings;
pub use warnings::DesignWarning;

/// Errors of the design search; one line each.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error(transparent)]
    Shape(#[from] ShapeError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The softness QP could not be set up or solved.
    #[error("{0}")]
    Qp(String),
    /// Every candidate the screening or the verification folded failed.
    #[error("every candidate failed to fold; the first: {first_failure}")]
    NothingFolded { first_failure: String },
    /// The screening left no candidate to verify.
    #[error("no candidate to verify")]
    NothingToVerify,
    #[error("target {name} needs about {needed} cells at its stroke width, more than the {allowed} allowed")]
    TooManyCells {
        name: String,
        needed: usize,
        allowed: usize,
    },
    #[error("invalid design parameters: {0}")]
    InvalidConfig(String),
    /// The fixed screening setting cannot run on the design's simulation parameters.
    #[error("screening: {0}")]
    Screening(SimError),
    /// Data built into softfold (`data/`) does not read: the build is broken, not the input.
    #[error("corrupt built-in data: {0}")]
    BuiltinData(String),
    #[error("invalid design parameters: at most {allowed} perturbed copies, got {copies}")]
    TooManyCopies { copies: usize, allowed: usize },
    /// The caller's [`CancelFlag`] was set.
    #[error("the design was cancelled")]
    Cancelled,
    #[error("cannot write the report as JSON: {0}")]
    Report(#[from] serde_json::Error),
}

/// Seconds spent per stage.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timing {
    pub plan_s: f64,
    pub search_s: f64,
    /// The screening folds and their correction rounds.
    pub screening_s: f64,
    /// The verification folds and their correction rounds.
    pub verification_s: f64,
    /// The fold table's estimate of the design's success under the spread.
    pub estimate_s: f64,
}

/// Why a magnet force's candidates were not screened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ScreenSkip {
    /// The fold table's best misfit at it was more than [`DesignConfig::force_screen_margin`]
    /// above the best force's.
    FarBehind,
    /// A fallback force, and the best design screened at the other forces met both tolerances
    /// and the success target.
    NotNeeded,
}

/// The best screened design at one magnet force.
#[derive(Clone, Debug, Serialize)]
pub struct ForceScreened {
    pub magnet_force_n: f64,
    /// Whether it is a fallback force ([`DesignConfig::fallback_forces`]), screened only when
    /// the design at the others fell short.
    pub fallback: bool,
    /// The best [`DesignConfig::misfit`] the fold table predicted at this force.
    pub table_misfit: f64,
    /// Whether its candidates were screened; `skipped` says why not.
    pub screened: bool,
    /// Why its candidates were not screened (`null` when they were).
    pub skipped: Option<ScreenSkip>,
    /// Cells of the best screened design; the fields below are `None` when nothing of this force
    /// was screened or folded.
    pub cells: Option<usize>,
    /// Its [`DesignConfig::misfit`] as screened.
    pub misfit: Option<f64>,
    pub hausdorff_pitch: Option<f64>,
    pub iou: Option<f64>,
}

/// The outcome of a design run.
#[derive(Clone, Debug)]
pub struct DesignRun {
    pub layout: Layout,
    /// Target units per simulation metre.
    pub scale: f64,
    /// The fold table's prediction of the chosen design.
    pub predicted: ShapeScore,
    pub verified: SimulatedFold,
    /// The fold table's estimate of how often the design survives the fabrication spread, with
    /// every cell's sensitivity.
    pub estimate: SuccessEstimate,
    /// The simulator setting of the screening folds at each magnet force, in the order of
    /// [`DesignConfig::forces_searched`].
    pub screening: Vec<ScreenPick>,
    /// Candidates verified, with their verified Hausdorff distance (pitches).
    pub candidates_verified: Vec<f64>,
    /// The screened candidates verified, best screened first: their fit screened and verified.
    pub screening_checks: Vec<ScreeningCheck>,
    /// The best screened design of every magnet force, in the order of
    /// [`DesignConfig::forces_searched`]: the design's force is the best one's, or, when another is
    /// within [`DesignConfig::force_tie_margin`] of it, whichever the verification folds better.
    pub forces_screened: Vec<ForceScreened>,
    /// Every interior cell's turning: asked by the layout, reachable by its folds, verified.
    pub turning: Vec<turning::CellTurning>,
    /// The chosen layout's ceiling: its fit if the chain folded exactly onto it.
    pub layout_ceiling: LayoutCeiling,
    /// The ceiling of the layout, of all those planned, that covers the target most.
    pub best_layout_ceiling: LayoutCeiling,
    pub warnings: Vec<DesignWarning>,
    pub timing: Timing,
}

/// Designs a chain for `target`, in the stages of docs/design-method.md: layouts, each seeded by
/// fold directions and QP softness and searched on the fold table, screening and correction,
/// verification by full simulation, and the report of the chosen design. `progress` is told of
/// every search generation and, fold by fold, of screening and verification; once its flag is
/// set, the design stops with [`DesignError::Cancelled`].
pub fn design(
    target: &Target,
    cfg: &DesignConfig,
    model: &FoldModel,
    backend: Backend,
    progress: &Reporter,
) -> Result<DesignRun, DesignError> {
    let Searched {
        search,
        ranked_per_force,
        mut clock,
        plan_s,
        search_s,
    } = searched(target, cfg, model, progress)?;
    let screening = choose_screening(
        cfg.screening,
        cfg.screen_tolerance_deg,
        &cfg.forces_searched(),
        backend,
        &cfg.sim,
    )?;
    let mut folder = Folder {
        search: &search,
        failures: Vec::new(),
        progress,
    };
    let screen_sims: Vec<SimConfig> = screening.iter().map(|s| s.model.apply(&cfg.sim)).collect();
    let screen_models: Vec<Simulator> = screening
        .iter()
        .zip(&screen_sims)
        .map(|(s, sim)| Simulator {
            magnet_force_n: s.magnet_force_n,
            backend: s.model.backend,
            sim,
        })
        .collect();
    let (per_force, forces_screened) =
        screen_and_correct(&mut folder, &ranked_per_force, Simulators(&screen_models))?;
    let screening_s = clock.lap();
    let verification_sims: Vec<SimConfig> = screening
        .iter()
        .map(|s| verification_config(cfg, s, backend))
        .collect();
    let verification_models: Vec<Simulator> = screening
        .iter()
        .zip(&verification_sims)
        .map(|(s, sim)| Simulator {
            magnet_force_n: s.magnet_force_n,
            backend,
            sim,
        })
        .collect();
    let (chosen, candidates_verified, screening_checks) = verify_best(
        &mut folder,
        &per_force,
        (Simulators(&screen_models), Simulators(&verification_models)),
    )?;
    let verification_s = clock.lap();
    progress.check()?;
    let judged = Judged {
        candidate: &chosen.candidate,
        placed: &chosen.verified.score,
        scale: chosen.verified.scale,
    };
    let estimate = estimate(&search, judged, cfg.estimate_samples, true)?;
    let estimate_s = clock.lap();
    let (_, predicted) = placed_prediction(&search, &chosen.candidate)?;
    let report = layout_report(
        &search,
        &chosen.candidate,
        &chosen.verified.outcome.turning_deg,
    )?;
    let mut warnings = design_warnings(
        cfg,
        &chosen.verified,
        folder.failures,
        &screening_checks,
        &report.turning,
    )?;
    warnings.extend(success_warning(
        cfg,
        &estimate,
        &chosen.verified.score,
        &report.turning,
    ));
    warnings.extend(report.ceiling_warning);
    Ok(DesignRun {
        layout: search.layouts[chosen.candidate.layout].clone(),
        scale: chosen.verified.scale,
        predicted,
        verified: chosen.verified,
        estimate,
        screening,
        candidates_verified,
        screening_checks,
        forces_screened,
        turning: report.turning,
        layout_ceiling: report.layout_ceiling,
        best_layout_ceiling: report.best_layout_ceiling,
        warnings,
        timing: Timing {
            plan_s,
            search_s,
            screening_s,
            verification_s,
            estimate_s,
        },
    })
}
