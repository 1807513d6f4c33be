//! Inverse design: from a target shape to a cell sequence (magnet types + softness), searched on
//! the fold lookup table and verified by full simulation.
//!
//! 1. The target's chain path is resampled into n cells; its turning angles are what each cell
//!    must produce ([`directions`] picks the fold directions, [`qp`] the softness).
//! 2. An evolutionary search ([`evolve`]) refines directions, softness and the number of cells,
//!    scored by the table's forward model.
//! 3. The best few are simulated in full ([`verify`]) and the best verified one is kept.
pub mod directions;
pub mod evolve;
pub mod fabrication;
pub mod qp;
pub mod robustness;
pub mod verify;

use serde::{Deserialize, Serialize};

use crate::characterize::TableError;
use crate::shape::ShapeError;
use crate::sim::{Backend, SimConfig, SimError, DEFAULT_MAGNET_FORCE_N};

/// Errors of the design search; one line each.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error(transparent)]
    Shape(#[from] ShapeError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("{0}")]
    Qp(String),
    #[error("target {name} needs about {needed} cells at its stroke width, more than the {allowed} allowed (raise --cells)")]
    TooManyCells {
        name: String,
        needed: usize,
        allowed: usize,
    },
    #[error("invalid design parameters: {0}")]
    InvalidConfig(String),
}

/// Which softness values a cell may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SoftnessMode {
    /// Any calibrated softness.
    Continuous,
    /// Only the five fabricable presets (the hardware has five ring thicknesses).
    Presets,
}

/// Parameters of a design run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignConfig {
    /// Most cells the chain may have (default 16).
    pub max_cells: usize,
    /// Softness values allowed (default continuous).
    pub softness: SoftnessMode,
    /// Seed of the evolutionary search (default 0).
    pub seed: u64,
    /// Force between two connectors in contact, N (default 2.5, the project's magnet force).
    pub magnet_force_n: f64,
    /// Candidates per generation (default 48).
    pub population: usize,
    /// Generations of the evolutionary search (default 40).
    pub generations: usize,
    /// Best candidates of the search folded by the screening backend (default 8).
    pub screen_candidates: usize,
    /// Integrator of the screening folds (default fast: checked against rapier in
    /// tests/backend_crosscheck.rs, about 5x faster).
    pub screen_backend: Backend,
    /// Rounds of correcting the best screened design by what its simulation folded: the fold
    /// model's error at every cell is taken off the required turning and the softness refitted
    /// (default 2).
    pub refine_rounds: usize,
    /// Best screened candidates simulated by the verification backend; the best verified one is
    /// the design (default 2).
    pub verify_candidates: usize,
    /// QP penalty on ln C differences between neighbours, deg^2 (default 4.0).
    pub qp_smoothness: f64,
    /// QP trust-region penalty on ln C steps, deg^2 (default 20.0).
    pub qp_trust: f64,
    /// QP re-linearizations (default 4).
    pub qp_iterations: usize,
    /// A design is acceptable when its verified Hausdorff distance is at most this, pitches
    /// (default 0.75); worse designs are kept with a warning.
    pub hausdorff_tolerance_pitch: f64,
    /// Simulation parameters of the full-simulation verification (default: the simulator's, run
    /// until settled).
    pub sim: SimConfig,
}

impl Default for DesignConfig {
    fn default() -> Self {
        Self {
            max_cells: 16,
            softness: SoftnessMode::Continuous,
            seed: 0,
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            population: 48,
            generations: 40,
            screen_candidates: 8,
            screen_backend: Backend::Fast,
            refine_rounds: 2,
            verify_candidates: 2,
            qp_smoothness: 4.0,
            qp_trust: 20.0,
            qp_iterations: 4,
            hausdorff_tolerance_pitch: 0.75,
            sim: SimConfig {
                until_settled: true,
                max_steps: 8000,
                ..SimConfig::default()
            },
        }
    }
}

impl DesignConfig {
    pub fn validate(&self) -> Result<(), DesignError> {
        let bad = |why: &str| Err(DesignError::InvalidConfig(why.into()));
        if self.max_cells < 3 {
            return bad("max_cells must be at least 3");
        }
        if self.population < 2 || self.verify_candidates < 1 || self.qp_iterations < 1 {
            return bad(
                "population must be at least 2, verify_candidates and qp_iterations at least 1",
            );
        }
        if !(self.magnet_force_n.is_finite() && self.magnet_force_n > 0.0) {
            return bad("magnet_force_n must be a positive number of N");
        }
        self.sim.validate().map_err(DesignError::InvalidConfig)
    }
}

use std::time::Instant;

use rayon::prelude::*;

use crate::characterize::FoldModel;
use crate::shape::Target;

use evolve::{Candidate, Layout, Search};
use verify::{sequence_of, shape_score, verify, ShapeScore, Verified};

/// Seconds spent per stage.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timing {
    pub plan_s: f64,
    pub search_s: f64,
    pub verification_s: f64,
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
    /// Candidates verified, with their verified Hausdorff distance (pitches).
    pub candidates_verified: Vec<f64>,
    pub warnings: Vec<String>,
    pub timing: Timing,
}

/// Numbers of cells worth trying for `target`: around the count that puts one cell per stroke
/// width along the chain path, never more than allowed.
pub fn cell_counts(target: &Target, max_cells: usize) -> Result<Vec<usize>, DesignError> {
    let Some(width) = target.stroke_width() else {
        // A polyline has no width: use the cells allowed, and a few fewer.
        return Ok((max_cells.saturating_sub(4).max(3)..=max_cells).collect());
    };
    let natural = target.chain_points_pitch(width)?.len();
    // Squeezing two extra cells' worth of path into the chain keeps the pitch within ~15% of the
    // stroke width; beyond that the cells would no longer cover the strokes.
    if natural > max_cells + 2 {
        return Err(DesignError::TooManyCells {
            name: target.name().to_string(),
            needed: natural,
            allowed: max_cells,
        });
    }
    Ok((natural.saturating_sub(2).max(3)..=(natural + 1).min(max_cells)).collect())
}

/// Designs a chain for `target`: search on the fold table, then full-simulation verification of
/// the best candidates. `on_generation` ticks once per search generation.
pub fn design(
    target: &Target,
    cfg: &DesignConfig,
    model: &FoldModel,
    backend: Backend,
    on_generation: &(dyn Fn() + Sync),
) -> Result<DesignRun, DesignError> {
    cfg.validate()?;
    let started = Instant::now();
    let counts = cell_counts(target, cfg.max_cells)?;
    let layouts = counts
        .iter()
        .map(|&n| Layout::new(target, n))
        .collect::<Result<Vec<_>, _>>()?;
    let rest_pitch_m = cfg.sim.rest_pitch();
    let search = Search {
        model,
        layouts,
        centreline: target.centreline_polylines(),
        cfg,
        rest_pitch_m,
    };
    let plan_s = started.elapsed().as_secs_f64();

    let ranked = search.run(on_generation)?;
    let search_s = started.elapsed().as_secs_f64() - plan_s;

    let mut failures = Vec::new();
    let fold_all = |picks: Vec<(Candidate, f64)>,
                    backend: Backend,
                    failures: &mut Vec<String>|
     -> Vec<Folded> {
        let results: Vec<_> = picks
            .into_par_iter()
            .map(|(candidate, scale)| {
                let sequence = sequence_of(&candidate, cfg.softness, cfg.magnet_force_n, &cfg.sim);
                verify(
                    sequence,
                    scale,
                    &search.layouts[candidate.layout],
                    target,
                    backend,
                )
                .map(|verified| Folded {
                    candidate,
                    scale,
                    verified,
                })
            })
            .collect();
        let mut ok: Vec<Folded> = results
            .into_iter()
            .filter_map(|r| {
                r.map_err(|e| failures.push(format!("a candidate failed to fold: {e}")))
                    .ok()
            })
            .collect();
        ok.sort_by(|a, b| a.misfit().total_cmp(&b.misfit()));
        ok
    };
    let picks = ranked
        .iter()
        .take(cfg.screen_candidates)
        .map(|s| (s.candidate.clone(), s.scale))
        .collect();
    let mut screened = fold_all(picks, cfg.screen_backend, &mut failures);
    for _ in 0..cfg.refine_rounds {
        let Some(best) = screened.first() else { break };
        let layout = &search.layouts[best.candidate.layout];
        let predicted = search.predicted_turning(&best.candidate)?;
        // What the simulation folded beyond (or short of) the model, taken off what is asked of it.
        let mut corrected = layout.required_deg.clone();
        for (i, measured) in best.verified.outcome.turning_deg.iter().enumerate() {
            corrected[i + 1] -= measured - predicted[i + 1];
        }
        let refined = search.refit(&best.candidate, &corrected)?;
        let scale = search.score(refined.clone())?.scale;
        screened.extend(fold_all(
            vec![(refined, scale)],
            cfg.screen_backend,
            &mut failures,
        ));
        screened.sort_by(|a, b| a.misfit().total_cmp(&b.misfit()));
    }
    screened.dedup_by(|a, b| a.candidate == b.candidate);
    let picks = screened
        .iter()
        .take(cfg.verify_candidates)
        .map(|f| (f.candidate.clone(), f.scale))
        .collect();
    let verified = fold_all(picks, backend, &mut failures);
    let candidates_verified: Vec<f64> = verified
        .iter()
        .map(|f| f.verified.score.hausdorff_pitch)
        .collect();
    let chosen = verified.into_iter().next().ok_or_else(|| {
        DesignError::Qp(
            failures
                .first()
                .cloned()
                .unwrap_or_else(|| "no candidate to verify".into()),
        )
    })?;
    let verification_s = started.elapsed().as_secs_f64() - plan_s - search_s;

    let layout = search.layouts[chosen.candidate.layout].clone();
    let verified = chosen.verified;
    let predicted_centres = search.score(chosen.candidate.clone())?.centres_target;
    let seq_model = verified.sequence.model()?;
    let radius = (seq_model.cfg.cell_radius + seq_model.body_radius) * chosen.scale;
    let predicted = shape_score(&predicted_centres, radius, &layout, target)?;
    let mut warnings = failures;
    if !verified.outcome.settled {
        warnings.push(format!(
            "the verification fold had not settled after {} steps",
            verified.outcome.steps
        ));
    }
    if verified.score.hausdorff_pitch > cfg.hausdorff_tolerance_pitch {
        warnings.push(format!(
            "the design fits the target only poorly: Hausdorff {:.2} pitches (tolerance {:.2}), IoU {:.2}",
            verified.score.hausdorff_pitch, cfg.hausdorff_tolerance_pitch, verified.score.iou
        ));
    }
    Ok(DesignRun {
        layout,
        scale: chosen.scale,
        predicted,
        verified,
        candidates_verified,
        warnings,
        timing: Timing {
            plan_s,
            search_s,
            verification_s,
        },
    })
}

/// A candidate folded by a simulator.
struct Folded {
    candidate: Candidate,
    scale: f64,
    verified: Verified,
}

impl Folded {
    /// Index-wise and shape-wise misfit together, pitches.
    fn misfit(&self) -> f64 {
        self.verified.score.hausdorff_pitch + self.verified.score.rmsd_pitch
    }
}
