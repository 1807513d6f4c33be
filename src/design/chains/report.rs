//! design.json (and prediction.json) of several chains: every chain's own design in full, where
//! the assembly lays it, and the assembly's verification against the whole target. A one-chain
//! design keeps the single-chain format ([`super::super::report::DesignReport`]).
use serde::Serialize;

use crate::shape::{RigidMotion, Shapes};
use crate::sim::{Backend, CellSpec, SimConfig};

use super::super::fabrication::CellFabrication;
use super::super::report::{
    fabrication, DesignReport, PredictionReport, DESIGN_FORMAT_VERSION, PREDICTION_FORMAT_VERSION,
};
use super::super::robustness::CopyScores;
use super::super::spread::FabricationSpread;
use super::super::verify::ShapeScore;
use super::super::{DesignConfig, DesignError, DesignWarning};
use super::copies::AssemblyRobustness;
use super::one_pitch::OnePitch;
use super::score::AssemblyScore;
use super::{AssembledChain, Assembly, Attempt, ChainFold};

/// design.json of an assembly.
#[derive(Serialize)]
pub struct AssemblyReport<'a> {
    /// Marks the file as a design ([`DESIGN_FORMAT_VERSION`]), or as a prediction.
    #[serde(skip_serializing_if = "Option::is_none")]
    softfold_design: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    softfold_prediction: Option<u32>,
    softfold_version: &'static str,
    seed: u64,
    /// The most chains the design could use (`--chains`); every shape has one at least.
    chains_max: usize,
    target: AssemblyTarget,
    /// The chains' verification backend; absent in a prediction.
    #[serde(skip_serializing_if = "Option::is_none")]
    backend: Option<Backend>,
    parameters: &'a DesignConfig,
    /// Every chain, by shape: its own design in full (in its own target's frame), and where the
    /// assembly lays it.
    chains: Vec<ChainReport<'a>>,
    /// The union of every chain's cells, laid as `chains` says, against the whole target.
    verification: &'a AssemblyScore,
    /// Every shape: its chains, their union against the shape alone, and every chain count tried.
    shapes: Vec<ShapeReport<'a>>,
    /// The shapes designed again near one pitch, where their own pitches' union missed.
    #[serde(skip_serializing_if = "Option::is_none")]
    one_pitch: Option<&'a OnePitch>,
    warnings: &'a [DesignWarning],
    /// How often the assembly survives fabrication: the fold table's estimate, and with
    /// `--robustness K` the simulated copies.
    robustness: RobustnessReport<'a>,
    timing: Timing,
}

#[derive(Serialize)]
struct RobustnessReport<'a> {
    spread: &'a FabricationSpread,
    target_success: f64,
    /// The fold table's estimate (`copies` is its samples).
    estimate: &'a CopyScores,
    #[serde(skip_serializing_if = "Option::is_none")]
    simulated: Option<&'a AssemblyRobustness>,
}

#[derive(Serialize)]
struct AssemblyTarget {
    name: String,
    /// The shapes, left to right; each shape's chains are designed in its own frame, placed in
    /// the whole's by `offset` (world units, y up).
    shapes: Vec<ShapeFrame>,
    /// Target units per simulation metre of every chain: they are the same cells.
    scale_target_per_m: f64,
    /// Metres of hardware per target unit (55 mm cells).
    hardware_m_per_target: f64,
}

#[derive(Serialize)]
struct ShapeFrame {
    name: String,
    offset: [f64; 2],
}

#[derive(Serialize)]
struct Timing {
    /// The design's seconds.
    total_s: f64,
    /// The copies' seconds; absent without `--robustness`.
    #[serde(skip_serializing_if = "Option::is_none")]
    robustness_s: Option<f64>,
}

/// One chain: which shape it covers, where it lies, and its design.
#[derive(Serialize)]
struct ChainReport<'a> {
    shape: &'a str,
    /// What its design was made for: the shape, or a piece of it (`SHAPE/K`).
    piece: &'a str,
    /// Its cells simulated, scaled by the assembly's scale and moved by this rigid motion, lie
    /// where the assembly lays them; absent in a prediction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pose: Option<Pose>,
    /// Where the assembly lays it.
    placed: PlacedReport<'a>,
    #[serde(flatten)]
    design: ChainDesign<'a>,
}

/// `p_target = R(rotation) * (scale_target_per_m * p_simulated) + translation`, in the whole
/// target's world frame (y up; source coordinates are (x, -y) for PNG and SVG targets).
#[derive(Serialize)]
pub(super) struct Pose {
    rotation_deg: f64,
    translation_target: [f64; 2],
}

impl Pose {
    pub(super) fn of(motion: &RigidMotion) -> Self {
        let (s, c) = motion.angle.sin_cos();
        let [fx, fy] = motion.from;
        Self {
            rotation_deg: motion.angle.to_degrees(),
            translation_target: [
                motion.to[0] - (c * fx - s * fy),
                motion.to[1] - (s * fx + c * fy),
            ],
        }
    }
}

#[derive(Serialize)]
struct PlacedReport<'a> {
    /// Cell centres in the whole target's source frame (PNG pixels, SVG units; y down).
    centers_target: Vec<[f64; 2]>,
    cell_radius_target: f64,
    /// Its score against its own target (shape or piece) where the assembly lays it.
    score: &'a ShapeScore,
}

/// A chain's own design.
#[derive(Serialize)]
#[serde(untagged)]
enum ChainDesign<'a> {
    Designed(Box<DesignReport<'a>>),
    Predicted(Box<PredictionReport<'a>>),
    Laid(LaidReport<'a>),
}

/// A piece too short for three cells: one or two stiff cells laid along it, not searched.
#[derive(Serialize)]
struct LaidReport<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    softfold_design: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    softfold_prediction: Option<u32>,
    laid: &'static str,
    cells: &'a [CellSpec],
    magnet_force_n: f64,
    sim: &'a SimConfig,
    /// The cells simulated and placed on the piece (in a prediction: where they would lie).
    verification: LaidVerification<'a>,
    fabrication: Vec<CellFabrication>,
}

#[derive(Serialize)]
struct LaidVerification<'a> {
    #[serde(flatten)]
    score: &'a ShapeScore,
    #[serde(skip_serializing_if = "Option::is_none")]
    settled: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    steps: Option<usize>,
}

#[derive(Serialize)]
struct ShapeReport<'a> {
    name: &'a str,
    /// Its chains, by index into `chains`.
    chains: &'a [usize],
    /// Their union against the shape alone where the assembly lays them.
    verification: &'a AssemblyScore,
    /// Every chain count tried, fewest first: the first within both tolerances is the design's.
    attempts: &'a [Attempt],
}

impl<'a> AssemblyReport<'a> {
    /// The report of `assembly` of `shapes` with `cfg`, verified on `backend`.
    pub fn new(
        assembly: &'a Assembly,
        shapes: &Shapes,
        cfg: &'a DesignConfig,
        backend: Backend,
    ) -> Result<Self, DesignError> {
        let sim = &cfg.sim;
        let chains = assembly
            .chains
            .iter()
            .map(|c| chain_report(c, assembly, shapes, backend))
            .collect::<Result<Vec<_>, DesignError>>()?;
        let predicted = assembly.predicted_only;
        Ok(Self {
            softfold_design: (!predicted).then_some(DESIGN_FORMAT_VERSION),
            softfold_prediction: predicted.then_some(PREDICTION_FORMAT_VERSION),
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: cfg.seed,
            chains_max: assembly.max_chains,
            target: AssemblyTarget {
                name: shapes.whole.name().to_string(),
                shapes: shapes
                    .parts
                    .iter()
                    .map(|p| ShapeFrame {
                        name: p.target.name().to_string(),
                        offset: p.offset,
                    })
                    .collect(),
                scale_target_per_m: assembly.scale,
                hardware_m_per_target: sim.hardware_cell_diameter_m
                    / (2.0 * sim.cell_outer_radius() * assembly.scale),
            },
            backend: (!predicted).then_some(backend),
            parameters: cfg,
            chains,
            verification: &assembly.score,
            shapes: assembly
                .shapes
                .iter()
                .map(|s| ShapeReport {
                    name: &s.name,
                    chains: &s.chains,
                    verification: &s.score,
                    attempts: &s.attempts,
                })
                .collect(),
            one_pitch: assembly.one_pitch.as_ref(),
            warnings: &assembly.warnings,
            robustness: RobustnessReport {
                spread: &cfg.spread,
                target_success: cfg.target_success,
                estimate: &assembly.estimate,
                simulated: None,
            },
            timing: Timing {
                total_s: assembly.total_s,
                robustness_s: None,
            },
        })
    }

    /// The report with the assembly's simulated copies and the seconds they took.
    pub fn with_robustness(self, copies: Option<&'a (AssemblyRobustness, f64)>) -> Self {
        Self {
            robustness: RobustnessReport {
                simulated: copies.map(|(r, _)| r),
                ..self.robustness
            },
            timing: Timing {
                robustness_s: copies.map(|&(_, s)| s),
                ..self.timing
            },
            ..self
        }
    }
}

fn chain_report<'a>(
    c: &'a AssembledChain,
    assembly: &'a Assembly,
    shapes: &Shapes,
    backend: Backend,
) -> Result<ChainReport<'a>, DesignError> {
    let chain = &c.chain;
    let design = match &chain.fold {
        ChainFold::Designed(run) => {
            let t = &run.timing;
            let total_s = t.plan_s + t.search_s + t.screening_s + t.verification_s;
            ChainDesign::Designed(Box::new(DesignReport::new(
                run,
                &chain.target,
                &chain.cfg,
                backend,
                None,
                (0.0, total_s),
            )?))
        }
        ChainFold::Predicted(p) => {
            let t = &p.timing;
            let total_s = t.plan_s + t.search_s + t.placement_s;
            ChainDesign::Predicted(Box::new(PredictionReport::new(
                p,
                &chain.target,
                &chain.cfg,
                total_s,
            )?))
        }
        ChainFold::Laid(laid) => ChainDesign::Laid(LaidReport {
            softfold_design: laid.verified.is_some().then_some(DESIGN_FORMAT_VERSION),
            softfold_prediction: laid.verified.is_none().then_some(PREDICTION_FORMAT_VERSION),
            laid: "too short for a chain of three cells: one or two cells of the stiffest preset laid along the piece, not searched",
            cells: &laid.sequence.cells,
            magnet_force_n: laid.sequence.magnet_force_n,
            sim: &laid.sequence.sim,
            verification: LaidVerification {
                score: laid.score(),
                settled: laid.verified.as_ref().map(|v| v.outcome.settled),
                steps: laid.verified.as_ref().map(|v| v.outcome.steps),
            },
            fabrication: fabrication(&laid.sequence.resolve()?, laid.sequence.sim.model),
        }),
    };
    let whole = &shapes.whole;
    Ok(ChainReport {
        shape: &assembly.shapes[chain.shape].name,
        piece: chain.target.name(),
        pose: c.pose.as_ref().map(Pose::of),
        placed: PlacedReport {
            centers_target: c
                .placed
                .centres_whole
                .iter()
                .map(|&p| whole.to_source(p))
                .collect(),
            cell_radius_target: c.placed.radius,
            score: &c.placed.score,
        },
        design,
    })
}
