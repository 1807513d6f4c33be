//! The layouts and search stages, shared by [`design`](super::design) and
//! [`predict`](super::predict::predict): the target's layouts planned and searched on the fold
//! table once per magnet force; and what the report says of a chosen candidate's layout (its
//! placed prediction, its cells' turning, the ceilings of every layout planned).
use std::ops::Range;
use std::time::Instant;

use crate::characterize::FoldModel;
use crate::shape::Target;

use super::ceiling::{layout_ceilings, LayoutCeiling};
use super::config::list_forces;
use super::evolve::{Candidate, Scored, Search};
use super::layout::plan_layouts;
use super::placement::Placement;
use super::turning;
use super::verify::{shape_score, ShapeScore};
use super::warnings::{best_ceiling, ceiling_warning};
use super::{DesignConfig, DesignError, DesignWarning, Reporter, Stage};

/// The layouts and search stages' result, shared by [`design`] and [`predict::predict`].
pub(super) struct Searched<'a> {
    pub(super) search: Search<'a>,
    /// Every magnet force's candidates, best first.
    pub(super) ranked_per_force: Vec<Vec<Scored>>,
    /// Running on from the search's end, for the stages after it.
    pub(super) clock: StageClock,
    pub(super) plan_s: f64,
    pub(super) search_s: f64,
}

/// The layouts and search stages: the configuration and its forces checked, the target's
/// layouts planned and searched once per magnet force.
pub(super) fn searched<'a>(
    target: &'a Target,
    cfg: &'a DesignConfig,
    model: &'a FoldModel,
    progress: &Reporter,
) -> Result<Searched<'a>, DesignError> {
    let mut clock = StageClock::start();
    cfg.validate()?;
    if model.cell_model() != cfg.sim.model {
        return Err(DesignError::InvalidConfig(format!(
            "the fold table is the {} model's, the simulation the {} model's",
            model.cell_model().name(),
            cfg.sim.model.name()
        )));
    }
    check_forces_in_table(&cfg.forces_searched(), model)?;
    let forces = cfg.forces_searched().len();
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
pub(super) struct LayoutReport {
    /// Every interior cell's turning: asked, reachable, folded.
    pub(super) turning: Vec<turning::CellTurning>,
    pub(super) layout_ceiling: LayoutCeiling,
    pub(super) best_layout_ceiling: LayoutCeiling,
    /// The warning that no planned layout could meet both tolerances, folded exactly.
    pub(super) ceiling_warning: Option<DesignWarning>,
}

/// The report on `chosen`'s layout, its chain folded to turn by `folded_deg` at every interior
/// cell, and on the ceilings of every planned layout.
pub(super) fn layout_report(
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
    let per_force = search.layouts.len() / search.cfg.forces_searched().len();
    (0..search.cfg.forces_searched().len()).map(move |g| g * per_force..(g + 1) * per_force)
}

/// The directions, QP and search stages: every layout seeded by its fold directions
/// ([`Search::directions`]) and QP softness ([`Search::seed_softness`]), then the evolutionary
/// search, once per magnet force; each force's candidates best first.
fn search_per_force(search: &Search, progress: &Reporter) -> Result<Vec<Vec<Scored>>, DesignError> {
    force_groups(search)
        .zip(search.cfg.forces_searched())
        .enumerate()
        .map(|(index, (group, force_n))| {
            progress.at_force(index, force_n);
            search.run(group, progress)
        })
        .collect()
}

/// The fold table's prediction of `candidate`, placed on the target as verified folds are (shift
/// and turn: the search has scaled it already), and its scale (target units per simulation m).
pub(super) fn placed_prediction(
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
pub(super) struct StageClock {
    last: Instant,
}

impl StageClock {
    pub(super) fn start() -> Self {
        Self {
            last: Instant::now(),
        }
    }

    /// Seconds since the last lap (or the start).
    pub(super) fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let seconds = (now - self.last).as_secs_f64();
        self.last = now;
        seconds
    }
}

/// The best candidate of each of the first `count` layouts in `ranked` (best first), with its
/// scale: near-copies of one layout would share its surrogate error.
pub(super) fn best_per_layout(ranked: &[Scored], count: usize) -> Vec<(Candidate, f64)> {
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
