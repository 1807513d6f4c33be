//! Pieces too short for a chain of three cells (a crossbar between two stems, the end of a stem
//! past a junction): one or two cells laid along the piece. Nothing is searched: a single cell
//! does not fold, and two fold into a pair; both are of the stiffest preset, which keeps its
//! round shape, and are simulated as any chain is, then placed on their piece.
use std::ops::ControlFlow;

use crate::characterize::sweep::types_for;
use crate::shape::{Target, SHORT_PIECE_WIDTHS};
use crate::sim::{Backend, CellSpec, FoldDirection, Sequence, Softness, SoftnessPreset};

use super::super::layout::Layout;
use super::super::verify::{shape_score, verify, ShapeScore, SimulatedFold};
use super::super::{DesignConfig, DesignError};

/// A piece shorter than this (stroke widths) gets one cell, longer ones two.
const ONE_CELL_WIDTHS: f64 = 0.5;

/// One or two cells laid along a short piece.
#[derive(Clone, Debug)]
pub struct Laid {
    /// Where the cells are laid: the piece's middle, or two points a stroke width apart across
    /// it.
    pub layout: Layout,
    pub sequence: Sequence,
    /// Target units per simulation metre.
    pub scale: f64,
    /// The cells where they would lie, not simulated (a prediction).
    pub predicted: ShapeScore,
    /// The cells simulated and placed; absent in a prediction.
    pub verified: Option<SimulatedFold>,
}

impl Laid {
    /// The verified placement, or the predicted one.
    pub fn score(&self) -> &ShapeScore {
        self.verified.as_ref().map_or(&self.predicted, |v| &v.score)
    }
}

/// Whether a piece of `length` (world units) of a target of stroke `width` is too short for a
/// chain of three cells.
pub fn is_short(length: f64, width: f64) -> bool {
    length < SHORT_PIECE_WIDTHS * width
}

/// One or two cells laid along `target` (a short piece of stroke `width`) at `magnet_force_n`,
/// simulated on `backend` unless only a prediction is asked for.
pub fn lay(
    target: &Target,
    width: f64,
    magnet_force_n: f64,
    cfg: &DesignConfig,
    simulate: Option<Backend>,
) -> Result<Laid, DesignError> {
    let points = laid_points(target, width);
    let directions = vec![FoldDirection::Up; points.len() - 1];
    let cells = types_for(&directions)
        .into_iter()
        .map(|cell_type| CellSpec {
            cell_type,
            softness: Some(Softness::Preset(SoftnessPreset::MaxStiff)),
            pressure_constant: None,
        })
        .collect();
    let sequence = Sequence {
        cells,
        magnet_force_n,
        sim: cfg.sim.clone(),
        initial_joint_angles_deg: Vec::new(),
    };
    let layout = Layout {
        required_deg: vec![0.0; points.len()],
        points,
        pitch: width,
        trim_pitches: [0.0, 0.0],
        magnet_force_n,
    };
    let scale = width / cfg.sim.rest_pitch();
    let radius = cfg.sim.cell_outer_radius() * scale;
    let predicted = shape_score(&layout.points, radius, cfg.placement(), &layout, target)?;
    let verified = simulate
        .map(|backend| {
            verify(
                sequence.clone(),
                (scale, cfg.placement()),
                &layout,
                target,
                backend,
                None,
                &mut |_| ControlFlow::Continue(()),
            )
        })
        .transpose()?;
    Ok(Laid {
        scale: verified.as_ref().map_or(scale, |v| v.scale),
        layout,
        sequence,
        predicted,
        verified,
    })
}

/// Where the cells of a short piece go: its middle, or for a piece of at least
/// [`ONE_CELL_WIDTHS`], two points `width` apart along it about its middle.
fn laid_points(target: &Target, width: f64) -> Vec<[f64; 2]> {
    let graph = target.centreline_graph();
    let (first, last) = match graph.edges.first() {
        Some(e) => (e.points[0], e.points[e.points.len() - 1]),
        None => (graph.nodes[0], graph.nodes[0]),
    };
    let middle = [0.5 * (first[0] + last[0]), 0.5 * (first[1] + last[1])];
    let (dx, dy) = (last[0] - first[0], last[1] - first[1]);
    let length = dx.hypot(dy);
    if graph.total_length() < ONE_CELL_WIDTHS * width || length == 0.0 {
        return vec![middle];
    }
    let (ux, uy) = (0.5 * width * dx / length, 0.5 * width * dy / length);
    vec![
        [middle[0] - ux, middle[1] - uy],
        [middle[0] + ux, middle[1] + uy],
    ]
}
