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
//! 5. `screen_and_correct`: the best candidates folded on a cheap simulator setting
//!    ([`screening`]) and corrected by what they folded.
//! 6. `verify_best`: the best screened ones simulated in full ([`verify`](mod@verify)), on from
//!    their screening folds' rest states ([`DesignConfig::verify_from_screening`]); the best
//!    verified one is kept.
//! 7. `placed_prediction`, the cells' turning against their folds' range ([`turning`]) and
//!    [`warnings`]: what the report says of it, and the ceilings of its layouts ([`layout`]).
//!
//! [`predict::predict`] runs stages 1 to 4 alone and reports the fold table's best design,
//! placed as in stage 7, without simulating.
mod config;
pub mod directions;
pub mod evolve;
pub mod fabrication;
mod folder;
pub mod layout;
pub mod overlay;
pub mod predict;
pub mod progress;
pub mod qp;
pub mod report;
pub mod robustness;
pub mod screening;
pub mod turning;
pub mod verify;
pub mod warnings;

use std::ops::Range;
use std::time::Instant;

use serde::Serialize;

pub use crate::characterize::LOW_MAGNET_FORCE_N;
use crate::characterize::{FoldModel, TableError};
use crate::render::RenderError;
use crate::shape::{ShapeError, Target};
use crate::sim::{Backend, SimError};
pub(crate) use config::within_tolerances;
pub use config::{
    DesignConfig, SoftnessMode, MAX_GENERATIONS, MAX_POPULATION, MAX_QP_ITERATIONS, MAX_ROUNDS,
    MAX_SCREEN_CANDIDATES,
};
use evolve::{Candidate, Scored, Search};
use folder::{screen_and_correct, verification_config, verify_best, Folder, Simulator};
pub use layout::{cell_counts, plan_layouts, plan_layouts_of};
use layout::{layout_ceilings, Layout, LayoutCeiling, Placement};
pub use progress::{CancelFlag, Progress, Reporter, Stage};
use screening::{choose_screening, ScreenPick, ScreeningCheck};
use verify::{shape_score, ShapeScore, Verified};
pub use warnings::DesignWarning;
use warnings::{best_ceiling, ceiling_warning, design_warnings};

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
    /// Data built into softfold (`data/`) does not read: the build is broken, not the input.
    #[error("corrupt built-in data: {0}")]
    BuiltinData(String),
    #[error("invalid design parameters: at most {allowed} perturbed copies, got {copies}")]
    TooManyCopies { copies: usize, allowed: usize },
    /// The caller's [`CancelFlag`] was set.
    #[error("the design was cancelled")]
    Cancelled,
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
}

/// The best screened design at one magnet force.
#[derive(Clone, Debug, Serialize)]
pub struct ForceScreened {
    pub magnet_force_n: f64,
    /// The best [`DesignConfig::misfit`] the fold table predicted at this force.
    pub table_misfit: f64,
    /// Whether its candidates were screened: not when `table_misfit` was more than
    /// [`DesignConfig::force_screen_margin`] above the best force's.
    pub screened: bool,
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
    pub verified: Verified,
    /// The simulator setting of the screening folds.
    pub screening: ScreenPick,
    /// Candidates verified, with their verified Hausdorff distance (pitches).
    pub candidates_verified: Vec<f64>,
    /// The screened candidates verified, best screened first: their fit screened and verified.
    pub screening_checks: Vec<ScreeningCheck>,
    /// The best screened design of every magnet force, in the order of
    /// [`DesignConfig::magnet_forces_n`]: the design's force is the best one's, or, when another is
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
        &cfg.magnet_forces_n,
        backend,
        &cfg.sim,
    )?;
    let mut folder = Folder {
        search: &search,
        failures: Vec::new(),
        progress,
    };
    let screen_sim = screening.model.apply(&cfg.sim);
    let screen_model = Simulator {
        backend: screening.model.backend,
        sim: &screen_sim,
    };
    let (per_force, forces_screened) =
        screen_and_correct(&mut folder, &ranked_per_force, screen_model)?;
    let screening_s = clock.lap();
    let verification_sim = verification_config(cfg, &screening, backend);
    let verification_model = Simulator {
        backend,
        sim: &verification_sim,
    };
    let (chosen, candidates_verified, screening_checks) =
        verify_best(&mut folder, &per_force, (screen_model, verification_model))?;
    let verification_s = clock.lap();
    progress.check()?;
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
    warnings.extend(report.ceiling_warning);
    Ok(DesignRun {
        layout: search.layouts[chosen.candidate.layout].clone(),
        scale: chosen.verified.scale,
        predicted,
        verified: chosen.verified,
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
        },
    })
}

/// The layouts and search stages' result, shared by [`design`] and [`predict::predict`].
struct Searched<'a> {
    search: Search<'a>,
    /// Every magnet force's candidates, best first.
    ranked_per_force: Vec<Vec<Scored>>,
    /// Running on from the search's end, for the stages after it.
    clock: StageClock,
    plan_s: f64,
    search_s: f64,
}

/// The layouts and search stages: the configuration and its forces checked, the target's
/// layouts planned and searched once per magnet force.
fn searched<'a>(
    target: &'a Target,
    cfg: &'a DesignConfig,
    model: &'a FoldModel,
    progress: &Reporter,
) -> Result<Searched<'a>, DesignError> {
    let mut clock = StageClock::start();
    cfg.validate()?;
    check_forces_in_table(&cfg.magnet_forces_n, model)?;
    let forces = cfg.magnet_forces_n.len();
    progress.begin(Stage::Search, cfg.generations * forces, forces, &cfg.sim);
    let search = Search {
        model,
        layouts: plan_layouts(target, cfg)?,
        centreline: target.centreline_polylines(),
        target,
        cfg,
        rest_pitch_m: cfg.sim.rest_pitch(),
    };
    let plan_s = clock.lap();
    let ranked_per_force = search_per_force(&search, progress)?;
    let search_s = clock.lap();
    Ok(Searched {
        search,
        ranked_per_force,
        clock,
        plan_s,
        search_s,
    })
}

/// What the report says of a chosen candidate's layout.
struct LayoutReport {
    /// Every interior cell's turning: asked, reachable, folded.
    turning: Vec<turning::CellTurning>,
    layout_ceiling: LayoutCeiling,
    best_layout_ceiling: LayoutCeiling,
    /// The warning that no planned layout could meet both tolerances, folded exactly.
    ceiling_warning: Option<DesignWarning>,
}

/// The report on `chosen`'s layout, its chain folded to turn by `folded_deg` at every interior
/// cell, and on the ceilings of every planned layout.
fn layout_report(
    search: &Search,
    chosen: &Candidate,
    folded_deg: &[f64],
) -> Result<LayoutReport, DesignError> {
    let layout = &search.layouts[chosen.layout];
    let turning = turning::cell_turnings(
        search.model,
        &chosen.directions,
        layout.magnet_force_n,
        &layout.required_deg,
        folded_deg,
    )?;
    let ceilings = layout_ceilings(
        &search.layouts,
        search.model,
        (search.target, &search.centreline),
        search.cfg.placement(),
    )?;
    let best_layout_ceiling = best_ceiling(&ceilings);
    Ok(LayoutReport {
        turning,
        ceiling_warning: ceiling_warning(search.cfg, &ceilings, &best_layout_ceiling),
        layout_ceiling: ceilings[chosen.layout].clone(),
        best_layout_ceiling,
    })
}

/// The layouts of every magnet force, as ranges of indices into [`plan_layouts`]'s list.
fn force_groups(search: &Search) -> impl Iterator<Item = Range<usize>> {
    let per_force = search.layouts.len() / search.cfg.magnet_forces_n.len();
    (0..search.cfg.magnet_forces_n.len()).map(move |g| g * per_force..(g + 1) * per_force)
}

/// The directions, QP and search stages: every layout seeded by its fold directions
/// ([`Search::directions`]) and QP softness ([`Search::seed_softness`]), then the evolutionary
/// search, once per magnet force; each force's candidates best first.
fn search_per_force(search: &Search, progress: &Reporter) -> Result<Vec<Vec<Scored>>, DesignError> {
    force_groups(search)
        .zip(&search.cfg.magnet_forces_n)
        .enumerate()
        .map(|(index, (group, &force_n))| {
            progress.at_force(index, force_n);
            search.run(group, progress)
        })
        .collect()
}

/// The fold table's prediction of `candidate`, placed on the target as verified folds are (shift
/// and turn: the search has scaled it already), and its scale (target units per simulation m).
fn placed_prediction(
    search: &Search,
    candidate: &Candidate,
) -> Result<(f64, ShapeScore), DesignError> {
    let prediction = search.score(candidate.clone())?;
    let radius = search.cfg.sim.cell_outer_radius() * prediction.scale;
    let placement = Placement {
        scale_range: (1.0, 1.0),
        ..search.cfg.placement()
    };
    let score = shape_score(
        &prediction.centres_target,
        radius,
        placement,
        &search.layouts[candidate.layout],
        search.target,
    )?;
    Ok((prediction.scale, score))
}

/// Seconds between the ends of consecutive stages.
struct StageClock {
    last: Instant,
}

impl StageClock {
    fn start() -> Self {
        Self {
            last: Instant::now(),
        }
    }

    /// Seconds since the last lap (or the start).
    fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let seconds = (now - self.last).as_secs_f64();
        self.last = now;
        seconds
    }
}

/// The best candidate of each of the first `count` layouts in `ranked` (best first), with its
/// scale: near-copies of one layout would share its surrogate error.
fn best_per_layout(ranked: &[Scored], count: usize) -> Vec<(Candidate, f64)> {
    let mut layouts_picked = Vec::new();
    ranked
        .iter()
        .filter(|s| {
            let fresh = !layouts_picked.contains(&s.candidate.layout);
            layouts_picked.push(s.candidate.layout);
            fresh
        })
        .take(count)
        .map(|s| (s.candidate.clone(), s.scale))
        .collect()
}

/// Every force of `forces` must be one of the fold table's: the table is not interpolated
/// between forces, where folds change too much for a linear guess.
fn check_forces_in_table(forces: &[f64], model: &FoldModel) -> Result<(), DesignError> {
    let table = &model.table().magnet_forces_n;
    match forces.iter().find(|f| !table.contains(f)) {
        Some(f) => Err(DesignError::InvalidConfig(format!(
            "magnet force {f:?} N is not one of the fold table's ({} N)",
            list_forces(table, ", ")
        ))),
        None => Ok(()),
    }
}

/// Magnet forces for a message, `separator` between them: "1.0, 2.5".
fn list_forces(forces: &[f64], separator: &str) -> String {
    forces
        .iter()
        .map(|f| format!("{f:?}"))
        .collect::<Vec<_>>()
        .join(separator)
}
