//! The layouts stage: the target resampled into every number of cells worth trying, at every
//! path trim, for every magnet force. What a layout's cells could cover at best is its ceiling
//! ([`ceiling`](super::ceiling)); chains are placed onto it by [`placement`](super::placement).
use crate::shape::{turning_angles, Target};

use super::{DesignConfig, DesignError};

/// The target resampled into a given number of cells, for chains of a given magnet force.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Target cell centres, target units.
    pub points: Vec<[f64; 2]>,
    /// Distance between consecutive target centres, target units.
    pub pitch: f64,
    /// Turning wanted at every cell, degrees (0 at the two ends).
    pub required_deg: Vec<f64>,
    /// How much of the chain path was left uncovered at its start and end, pitches.
    pub trim_pitches: [f64; 2],
    /// Force between two connectors in contact of the chains designed on it, N.
    pub magnet_force_n: f64,
}

/// Path trims (start, end; pitches) tried for every number of cells: they shift the cells along
/// the path, so that each corner falls once on a cell and once between two. A cell turns the
/// chain either by about 0 deg or by 45 to 80 deg, so which of the two a corner needs matters.
pub const LAYOUT_TRIMS: [[f64; 2]; 4] = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.5], [0.25, 0.25]];

impl Layout {
    pub fn new(
        target: &Target,
        cells: usize,
        trim_pitches: [f64; 2],
        magnet_force_n: f64,
    ) -> Result<Self, DesignError> {
        let (mut points, pitch) = target.chain_points_n_trimmed(cells, trim_pitches)?;
        trim_revisited_ends(&mut points, pitch);
        let mut required_deg = vec![0.0; points.len()];
        for (slot, t) in required_deg[1..]
            .iter_mut()
            .zip(turning_angles(&points, false))
        {
            *slot = t.to_degrees();
        }
        Ok(Self {
            points,
            pitch,
            required_deg,
            trim_pitches,
            magnet_force_n,
        })
    }

    pub fn cells(&self) -> usize {
        self.points.len()
    }
}

/// Numbers of cells worth trying for `target`: around the count that puts one cell per stroke
/// width (or per design pitch, [`Target::with_design_pitch`]) along the chain path, never more
/// than allowed.
pub fn cell_counts(target: &Target, max_cells: usize) -> Result<Vec<usize>, DesignError> {
    let Some(width) = target.stroke_width() else {
        // A polyline has no width: use the cells allowed, and a few fewer.
        return Ok((max_cells.saturating_sub(4).max(3)..=max_cells).collect());
    };
    let natural = target
        .chain_points_pitch(target.design_pitch().unwrap_or(width))?
        .len();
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

/// The layouts stage: the target resampled into every number of cells worth trying, at every
/// path trim, for every magnet force. Force-major, so that each force's layouts are one
/// contiguous group for its search.
pub fn plan_layouts(target: &Target, cfg: &DesignConfig) -> Result<Vec<Layout>, DesignError> {
    plan_layouts_of(target, cfg, &cell_counts(target, cfg.max_cells)?)
}

/// [`plan_layouts`] for the given cell counts; a target with a design pitch keeps only the
/// layouts near it ([`DESIGN_PITCH_FREEDOM`]).
pub fn plan_layouts_of(
    target: &Target,
    cfg: &DesignConfig,
    counts: &[usize],
) -> Result<Vec<Layout>, DesignError> {
    let trims = layout_trims(target)?;
    let layouts: Vec<Layout> = cfg
        .forces_searched()
        .iter()
        .flat_map(|&force| {
            counts.iter().flat_map(move |&n| {
                trims
                    .iter()
                    .map(move |&trim| Layout::new(target, n, trim, force))
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(match target.design_pitch() {
        Some(pitch) => near_pitch(layouts, pitch),
        None => layouts,
    })
}

/// How far a piece's layout pitch may lie from its shape's design pitch, a fraction: the
/// assembly draws every chain of a shape at one scale, so a chain laid at another pitch would
/// be drawn too large or too small for its piece.
pub const DESIGN_PITCH_FREEDOM: f64 = 0.1;

/// How far `pitch` lies from `design_pitch`, as the absolute log of their ratio, and the most it
/// may: [`DESIGN_PITCH_FREEDOM`] either way.
pub fn off_design_pitch(pitch: f64, design_pitch: f64) -> (f64, f64) {
    (
        (pitch / design_pitch).ln().abs(),
        (1.0 + DESIGN_PITCH_FREEDOM).ln(),
    )
}

/// The layouts whose pitch lies within [`DESIGN_PITCH_FREEDOM`] of `pitch`; where none of a
/// magnet force's does, its nearest.
fn near_pitch(layouts: Vec<Layout>, pitch: f64) -> Vec<Layout> {
    let off = |l: &Layout| off_design_pitch(l.pitch, pitch).0;
    let within = off_design_pitch(pitch, pitch).1;
    let mut forces: Vec<f64> = layouts.iter().map(|l| l.magnet_force_n).collect();
    forces.dedup();
    forces
        .into_iter()
        .flat_map(|force| {
            let of_force: Vec<&Layout> = layouts
                .iter()
                .filter(|l| l.magnet_force_n == force)
                .collect();
            let nearest = of_force
                .iter()
                .map(|l| off(l))
                .fold(f64::INFINITY, f64::min);
            of_force
                .into_iter()
                .filter(move |l| off(l) <= within.max(nearest))
                .cloned()
        })
        .collect()
}

/// The path trims of [`LAYOUT_TRIMS`] that place a target's cells differently: a closed path has
/// no ends to trim.
fn layout_trims(target: &Target) -> Result<&'static [[f64; 2]], DesignError> {
    Ok(if target.chain_path()?.closed {
        &LAYOUT_TRIMS[..1]
    } else {
        &LAYOUT_TRIMS
    })
}

/// Drops chain ends that come back onto the chain (a path that ends, or starts, at a junction it
/// passes again, like the P's bowl closing on its stem): two cells cannot share a place.
fn trim_revisited_ends(points: &mut Vec<[f64; 2]>, pitch: f64) {
    let crowded = |points: &[[f64; 2]], i: usize| {
        points.iter().enumerate().any(|(j, q)| {
            i.abs_diff(j) > 1
                && ((points[i][0] - q[0]).powi(2) + (points[i][1] - q[1]).powi(2)).sqrt()
                    < 0.75 * pitch
        })
    };
    while points.len() > 3 && crowded(points, points.len() - 1) {
        points.pop();
    }
    while points.len() > 3 && crowded(points, 0) {
        points.remove(0);
    }
}
