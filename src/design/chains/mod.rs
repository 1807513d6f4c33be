//! Several chains (docs/design-method.md, "Several chains"): a target of several shapes gets one
//! chain per shape at least, and a shape one chain cannot fold is cut into pieces
//! ([`crate::shape::split_centreline`]), each designed as [`design`](super::design) designs one
//! chain, with the fewest chains that meet both tolerances at the target success. The chains fold
//! separately; their assembly, every chain placed at one scale (they are the same cells), is
//! scored as one union against the whole target ([`score`]).
//!
//! A shape's ladder of chain counts ([`ladder`]): one chain as today, then two, three, ... while
//! the budget of `max_chains` lasts, each count predicted by the fold table first
//! ([`predict`](super::predict::predict)) and designed when the prediction does not clearly miss;
//! the first designed count that meets both tolerances at the target success ends the ladder. All
//! chains cut from one shape have one magnet force, the one their prediction prefers; separate
//! shapes choose their own. Where separate shapes, each at the pitch its own design prefers, miss
//! as a union, they are designed again near one pitch ([`one_pitch`]).
pub mod copies;
mod cut;
mod estimate;
mod ladder;
pub mod laid;
pub mod one_pitch;
pub mod pictures;
pub mod read;
pub mod refold;
pub mod report;
mod rung;
pub mod score;

use std::time::Instant;

use crate::characterize::FoldModel;
use crate::shape::{kabsch, RigidMotion, Shapes, Target};
use crate::sim::{Backend, Sequence};

use super::estimate::SuccessEstimate;
use super::layout::Layout;
use super::predict::Prediction;
use super::robustness::CopyScores;
use super::verify::ShapeScore;
use super::warnings::{overlap_warning, tolerance_warning};
use super::{DesignConfig, DesignError, DesignRun, DesignWarning, Reporter};
use estimate::assembly_estimate;
pub use ladder::Attempt;
use laid::Laid;
use one_pitch::OnePitch;
use score::{AssemblyScore, Placed};

/// Most chains an assembly may have.
pub const MAX_CHAINS: usize = 32;
/// Cells of two chains overlapping deeper than this (pitches) are named in a warning: deeper than
/// the flattened contact of two neighbours in a chain.
pub const OVERLAP_WARNING_PITCH: f64 = 0.25;

/// What one chain of an assembly is.
#[derive(Clone, Debug)]
pub enum ChainFold {
    /// Designed and verified as [`design`](super::design) designs one chain.
    Designed(Box<DesignRun>),
    /// The fold table's best design, not simulated ([`predict`](super::predict::predict)).
    Predicted(Box<Prediction>),
    /// A piece too short for a chain of three cells: one or two cells laid along it.
    Laid(Box<Laid>),
}

impl ChainFold {
    /// Its layout: the target points its cells were fitted to.
    pub fn layout(&self) -> &Layout {
        match self {
            ChainFold::Designed(run) => &run.layout,
            ChainFold::Predicted(p) => &p.layout,
            ChainFold::Laid(laid) => &laid.layout,
        }
    }

    /// Its cell sequence.
    pub fn sequence(&self) -> &Sequence {
        match self {
            ChainFold::Designed(run) => &run.verified.sequence,
            ChainFold::Predicted(p) => &p.sequence,
            ChainFold::Laid(laid) => &laid.sequence,
        }
    }

    /// Its score against its own target, where its own design placed it.
    pub fn score(&self) -> &ShapeScore {
        match self {
            ChainFold::Designed(run) => &run.verified.score,
            ChainFold::Predicted(p) => &p.score,
            ChainFold::Laid(laid) => laid.score(),
        }
    }

    /// Target units per simulation metre of its own placement.
    pub fn scale(&self) -> f64 {
        match self {
            ChainFold::Designed(run) => run.scale,
            ChainFold::Predicted(p) => p.scale,
            ChainFold::Laid(laid) => laid.scale,
        }
    }

    /// The fold table's estimate of its success under the fabrication spread; none for a chain
    /// laid without folding.
    pub fn estimate(&self) -> Option<&SuccessEstimate> {
        match self {
            ChainFold::Designed(run) => Some(&run.estimate),
            ChainFold::Predicted(p) => Some(&p.estimate),
            ChainFold::Laid(_) => None,
        }
    }

    /// Its simulated cell centres, simulation m; none for a prediction.
    pub fn simulated_centres(&self) -> Option<&[[f64; 2]]> {
        match self {
            ChainFold::Designed(run) => Some(&run.verified.outcome.centers),
            ChainFold::Laid(laid) => laid.verified.as_ref().map(|v| v.outcome.centers.as_slice()),
            ChainFold::Predicted(_) => None,
        }
    }
}

/// One chain of an assembly.
#[derive(Clone, Debug)]
pub struct Chain {
    /// The shape it belongs to, by its index in [`Shapes::parts`].
    pub shape: usize,
    /// What it was designed for: its shape, or a piece of it, in the shape's frame.
    pub target: Target,
    /// Its design parameters (one magnet force for a piece of a shape).
    pub cfg: DesignConfig,
    pub fold: ChainFold,
}

/// A chain placed in the assembly.
#[derive(Clone, Debug)]
pub struct AssembledChain {
    pub chain: Chain,
    /// Where it lies at the assembly's scale.
    pub placed: Placed,
    /// The rigid motion from its simulated cell centres, scaled by the assembly's scale, to where
    /// it lies in the whole target's world frame; none for a prediction.
    pub pose: Option<RigidMotion>,
}

/// How a shape of the target was covered.
#[derive(Clone, Debug)]
pub struct ShapeOutcome {
    pub name: String,
    /// Chains of the assembly that cover it, by index.
    pub chains: Vec<usize>,
    /// Every chain count tried, fewest first.
    pub attempts: Vec<Attempt>,
    /// Its chains' union against the shape alone, at the assembly's scale.
    pub score: AssemblyScore,
}

/// Several chains designed (or predicted) for a target.
#[derive(Clone, Debug)]
pub struct Assembly {
    pub chains: Vec<AssembledChain>,
    pub shapes: Vec<ShapeOutcome>,
    /// The most chains allowed.
    pub max_chains: usize,
    /// Target units per simulation metre of every chain.
    pub scale: f64,
    /// The union of every chain against the whole target.
    pub score: AssemblyScore,
    /// The fold table's estimate of how often a fabricated copy's union meets both tolerances
    /// under the spread ([`DesignConfig::estimate_samples`] copies).
    pub estimate: CopyScores,
    /// Whether nothing was simulated: every chain is the fold table's prediction.
    pub predicted_only: bool,
    /// The separate shapes designed again near one pitch, where their own pitches' union
    /// missed; absent where it did not, or no shape lay beyond the pitch's freedom.
    pub one_pitch: Option<OnePitch>,
    pub warnings: Vec<DesignWarning>,
    /// Seconds the whole took.
    pub total_s: f64,
}

/// Designs chains for `shapes`, at most `max_chains` of them and at least one per shape, and
/// verifies each on `backend`; every design and prediction reports to `progress`, one after
/// another.
pub fn design_chains(
    shapes: &Shapes,
    cfg: &DesignConfig,
    max_chains: usize,
    model: &FoldModel,
    backend: Backend,
    progress: &Reporter,
) -> Result<Assembly, DesignError> {
    assemble(shapes, cfg, max_chains, model, Some(backend), progress)
}

/// [`design_chains`] by the fold table alone: every count predicted, nothing simulated.
pub fn predict_chains(
    shapes: &Shapes,
    cfg: &DesignConfig,
    max_chains: usize,
    model: &FoldModel,
    progress: &Reporter,
) -> Result<Assembly, DesignError> {
    assemble(shapes, cfg, max_chains, model, None, progress)
}

fn assemble(
    shapes: &Shapes,
    cfg: &DesignConfig,
    max_chains: usize,
    model: &FoldModel,
    simulate: Option<Backend>,
    progress: &Reporter,
) -> Result<Assembly, DesignError> {
    let started = Instant::now();
    let max_chains = check(cfg, max_chains, shapes)?;
    let context = ladder::Context {
        cfg,
        model,
        simulate,
        progress,
        shapes: shapes.parts.len(),
    };
    let (union, one_pitch) = one_pitch::designed(&context, shapes, max_chains)?;
    let scale = union.scale;
    let chains: Vec<AssembledChain> = union
        .chains
        .into_iter()
        .zip(union.placed)
        .map(|((chain, _), placed)| {
            let pose = pose_of(&chain, &placed, scale);
            AssembledChain {
                chain,
                placed,
                pose,
            }
        })
        .collect();
    let shapes_out = shapes
        .parts
        .iter()
        .zip(union.attempts)
        .zip(union.shape_scores)
        .enumerate()
        .map(|(k, ((part, attempts), score))| ShapeOutcome {
            name: part.target.name().to_string(),
            chains: (0..chains.len())
                .filter(|&i| chains[i].chain.shape == k)
                .collect(),
            attempts,
            score,
        })
        .collect();
    let pitch = union.score.pitch_target;
    let placed: Vec<(&Chain, &Placed)> = chains.iter().map(|c| (&c.chain, &c.placed)).collect();
    let estimate = assembly_estimate(&placed, (scale, pitch), (&shapes.whole, cfg), model)?;
    let warnings = assembly_warnings(cfg, &union.score, &estimate);
    Ok(Assembly {
        chains,
        shapes: shapes_out,
        max_chains,
        scale,
        score: union.score,
        estimate,
        predicted_only: simulate.is_none(),
        one_pitch,
        warnings,
        total_s: started.elapsed().as_secs_f64(),
    })
}

/// Refuses what [`design_chains`] would refuse before any work: invalid parameters, a cell model
/// other than the paper's (the chains' fold table and cuts are the paper model's), a count of
/// chains out of range. Returns the most chains, at least one per shape.
pub fn check(cfg: &DesignConfig, max_chains: usize, shapes: &Shapes) -> Result<usize, DesignError> {
    cfg.validate()?;
    if !cfg.sim.model.is_paper() {
        return Err(DesignError::InvalidConfig(
            "a design of several chains is the paper model's; the hardware twin designs one chain"
                .into(),
        ));
    }
    check_chains(max_chains, shapes.parts.len())
}

/// The most chains, at least one per shape: fewer are raised to the number of shapes.
fn check_chains(max_chains: usize, shapes: usize) -> Result<usize, DesignError> {
    if max_chains == 0 || max_chains > MAX_CHAINS {
        return Err(DesignError::InvalidConfig(format!(
            "the most chains must be 1 to {MAX_CHAINS}, got {max_chains}"
        )));
    }
    if shapes > MAX_CHAINS {
        return Err(DesignError::InvalidConfig(format!(
            "the target has {shapes} shapes, more than the {MAX_CHAINS} chains an assembly may have"
        )));
    }
    Ok(max_chains.max(shapes))
}

/// The rigid motion from a chain's simulated centres, scaled by `scale`, to where it was placed.
fn pose_of(chain: &Chain, placed: &Placed, scale: f64) -> Option<RigidMotion> {
    let simulated: Vec<[f64; 2]> = chain
        .fold
        .simulated_centres()?
        .iter()
        .map(|c| [c[0] * scale, c[1] * scale])
        .collect();
    kabsch(&simulated, &placed.centres_whole).ok()
}

/// What the assembly's report warns of: a fit outside the tolerances, chains whose cells
/// overlap deeper than [`OVERLAP_WARNING_PITCH`], and an `estimate` of fewer copies within both
/// than [`DesignConfig::target_success`] (for a fit within them).
fn assembly_warnings(
    cfg: &DesignConfig,
    score: &AssemblyScore,
    estimate: &CopyScores,
) -> Vec<DesignWarning> {
    let fit = ShapeScore {
        centers_target: Vec::new(),
        cell_radius_target: 0.0,
        rmsd_pitch: 0.0,
        hausdorff_pitch: score.hausdorff_pitch,
        hausdorff_farthest_target: score.hausdorff_farthest_target,
        iou: score.iou,
        membrane_iou: None,
        deepest_uncovered: score.deepest_uncovered,
        entropy_bits: 0.0,
        scale_factor: 1.0,
    };
    let overlap = score
        .overlap
        .filter(|o| o.depth_pitch > OVERLAP_WARNING_PITCH)
        .map(|o| overlap_warning([o.chains[0] + 1, o.chains[1] + 1], o.depth_pitch));
    let copies = estimate.copies.max(1) as f64;
    let short =
        (score.within_tolerances && estimate.within_fraction < cfg.target_success).then(|| {
            DesignWarning::AssemblyBelowTargetSuccess {
                estimated: estimate.within_fraction,
                target_success: cfg.target_success,
                below_iou: estimate.below_iou as f64 / copies,
                above_hausdorff: estimate.above_hausdorff as f64 / copies,
            }
        });
    tolerance_warning(cfg, &fit)
        .into_iter()
        .chain(overlap)
        .chain(short)
        .collect()
}
