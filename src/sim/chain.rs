//! The chain model shared by every backend: geometry of the straight chain, and the forces of the
//! paper's model (ideal-gas pressure, magnetic connectors, damping) as functions of body states.
use std::f64::consts::PI;

use nalgebra::Vector2;

use super::cell::{FoldDirection, Pole};
use super::config::SimConfig;
use super::neighbours::{ForceNeighbours, NeighbourList};
use super::sequence::Cell;
use super::twin::HardwareChain;
use super::SimError;

pub type Vec2 = Vector2<f64>;

/// A chain of cells, ready to simulate. Bodies are numbered cell-major: body `k` of cell `i` is
/// `i * n + k`, counter-clockwise from the front (+x) of the straight chain.
#[derive(Clone, Debug)]
pub struct ChainModel {
    pub cfg: SimConfig,
    pub cells: Vec<Cell>,
    /// Force between two connectors in close contact, N (at the reference resolution).
    pub magnet_force_n: f64,
    /// Membrane bodies per cell.
    pub n: usize,
    /// Radius of a membrane body, simulation m.
    pub body_radius: f64,
    /// Mass of a membrane body of each cell, kg: one value for the paper's cells; the twin's
    /// stiffer cells are heavier.
    pub cell_body_mass: Vec<f64>,
    /// Polygon area of a cell's body centres at rest, simulation m^2.
    pub rest_area: f64,
    /// Pole strength sign per body (+1 N, -1 S, 0 without connector): the paper's connectors,
    /// all 0 with the twin's magnets, which sit between bodies ([`ChainModel::hardware`]).
    pub charges: Vec<f64>,
    /// The fabricated cells and their magnets, with the hardware model.
    pub hardware: Option<HardwareChain>,
    /// Bodies that carry a connector.
    connectors: Vec<u32>,
    /// Initial bend of every joint, radians (positive = left); all zero for the straight chain.
    initial_joint_angles: Vec<f64>,
    /// Body positions to release the chain from instead of the (bent) straight chain.
    start_positions: Option<Vec<Vec2>>,
}

/// Margin of the connector pair list, as a fraction of the interaction radius: it is rebuilt once
/// a connector has moved half of it.
const CONNECTOR_MARGIN: f64 = 0.2;

/// Largest initial joint bend a chain may be released with, degrees.
pub const MAX_INITIAL_JOINT_ANGLE_DEG: f64 = 10.0;

impl ChainModel {
    pub fn new(cells: Vec<Cell>, magnet_force_n: f64, cfg: SimConfig) -> Result<Self, SimError> {
        cfg.validate()?;
        if cells.is_empty() {
            return Err(SimError::InvalidSequence(
                "the sequence has no cells".into(),
            ));
        }
        cfg.validate_step_work(cells.len())?;
        let n = cfg.membrane_bodies;
        let body_radius = cfg.body_radius();
        let hardware = cfg
            .hardware_parameters()
            .map(|hw| HardwareChain::new(&cells, hw, &cfg, body_radius));
        let charges: Vec<f64> = cells
            .iter()
            .flat_map(|cell| {
                (0..n).map(move |k| connector_pole(cell, k, n).map_or(0.0, Pole::charge))
            })
            .map(|charge| if hardware.is_some() { 0.0 } else { charge })
            .collect();
        let cell_body_mass = match &hardware {
            None => vec![cfg.body_density * PI * body_radius * body_radius; cells.len()],
            Some(twin) => twin.cells.iter().map(|c| c.mass_kg / n as f64).collect(),
        };
        let connectors = (0..charges.len() as u32)
            .filter(|&b| charges[b as usize] != 0.0)
            .collect();
        let rest_area = 0.5 * n as f64 * cfg.cell_radius.powi(2) * (2.0 * PI / n as f64).sin();
        Ok(Self {
            cell_body_mass,
            hardware,
            cfg,
            cells,
            magnet_force_n,
            n,
            body_radius,
            rest_area,
            charges,
            connectors,
            initial_joint_angles: Vec::new(),
            start_positions: None,
        })
    }

    /// The chain released with its joints bent by `angles_deg` (one per joint, degrees,
    /// positive = left) instead of straight. Small bends only: at most
    /// [`MAX_INITIAL_JOINT_ANGLE_DEG`], since a cell turned further about its pivot would start
    /// inside its neighbour.
    pub fn with_initial_joint_angles(mut self, angles_deg: &[f64]) -> Result<Self, SimError> {
        if angles_deg.is_empty() {
            return Ok(self);
        }
        if angles_deg.len() + 1 != self.num_cells() {
            return Err(SimError::InvalidSequence(format!(
                "initial_joint_angles_deg has {} angles for {} joints",
                angles_deg.len(),
                self.num_cells() - 1
            )));
        }
        if let Some(a) = angles_deg
            .iter()
            .find(|a| a.is_nan() || a.abs() > MAX_INITIAL_JOINT_ANGLE_DEG)
        {
            return Err(SimError::InvalidSequence(format!(
                "initial joint angle {a} deg is not a number within +-{MAX_INITIAL_JOINT_ANGLE_DEG} deg"
            )));
        }
        self.initial_joint_angles = angles_deg.iter().map(|a| a.to_radians()).collect();
        Ok(self)
    }

    /// The chain released at rest from the given body positions (cell-major, simulation m)
    /// instead of the straight chain, e.g. another fold's final state.
    pub fn with_start_positions(mut self, positions: Vec<Vec2>) -> Result<Self, SimError> {
        if positions.len() != self.num_bodies() {
            return Err(SimError::InvalidSequence(format!(
                "{} start positions for {} membrane bodies",
                positions.len(),
                self.num_bodies()
            )));
        }
        if positions
            .iter()
            .any(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(SimError::InvalidSequence(
                "a start position is not a number".into(),
            ));
        }
        self.start_positions = Some(positions);
        Ok(self)
    }

    /// The same chain (cells, magnets, initial bends, start positions resampled to the new
    /// resolution) with the simulation parameters `cfg`.
    pub fn with_config(&self, cfg: SimConfig) -> Result<Self, SimError> {
        let mut model = Self::new(self.cells.clone(), self.magnet_force_n, cfg)?;
        model.initial_joint_angles = self.initial_joint_angles.clone();
        model.start_positions = self
            .start_positions
            .as_ref()
            .map(|p| resample_membranes(p, self.n, model.n));
        Ok(model)
    }

    /// The way each joint folds, from the types of the cells beside it.
    pub fn fold_directions(&self) -> Vec<FoldDirection> {
        self.cells
            .windows(2)
            .map(|w| w[0].cell_type.fold_towards(w[1].cell_type))
            .collect()
    }

    /// Mass of membrane body `b`, kg.
    pub fn body_mass(&self, b: usize) -> f64 {
        self.cell_body_mass[b / self.n]
    }

    /// Mass of every body, kg.
    pub fn total_mass(&self) -> f64 {
        let n = self.n as f64;
        self.cell_body_mass.iter().map(|m| m * n).sum()
    }

    /// Every body's inverse mass relative to the first body's: 1 throughout for cells of equal
    /// mass.
    pub fn relative_inverse_masses(&self) -> Vec<f64> {
        let first = self.cell_body_mass[0];
        (0..self.num_bodies())
            .map(|b| first / self.body_mass(b))
            .collect()
    }

    /// Every connector of cell `cell` at `positions`, with its pole (+1 north, -1 south): the
    /// paper's connector bodies, or the twin's magnets.
    pub fn connector_points(&self, positions: &[Vec2], cell: usize) -> Vec<(Vec2, f64)> {
        match &self.hardware {
            Some(twin) => twin.cell_magnets(positions, cell),
            None => {
                let bodies = cell * self.n..(cell + 1) * self.n;
                positions[bodies.clone()]
                    .iter()
                    .zip(&self.charges[bodies])
                    .filter(|(_, &c)| c != 0.0)
                    .map(|(p, &c)| (*p, c))
                    .collect()
            }
        }
    }

    pub fn num_cells(&self) -> usize {
        self.cells.len()
    }

    pub fn num_bodies(&self) -> usize {
        self.cells.len() * self.n
    }

    /// Distance between neighbouring cell centres in the straight chain, simulation m.
    pub fn pitch(&self) -> f64 {
        self.cfg.rest_pitch()
    }

    /// Body positions of the straight chain along +x, first cell centred at the origin.
    pub fn straight_chain(&self) -> Vec<Vec2> {
        let r = self.cfg.cell_radius;
        (0..self.num_cells())
            .flat_map(|i| {
                let centre = Vec2::new(i as f64 * self.pitch(), 0.0);
                (0..self.n).map(move |k| {
                    let theta = 2.0 * PI * k as f64 / self.n as f64;
                    centre + r * Vec2::new(theta.cos(), theta.sin())
                })
            })
            .collect()
    }

    /// Body positions the chain is released from: the straight chain, with every joint in turn
    /// bent by its initial angle (the cells after it turned about the pivot).
    pub fn initial_positions(&self) -> Vec<Vec2> {
        if let Some(start) = &self.start_positions {
            return start.clone();
        }
        let mut positions = self.straight_chain();
        for ((a, b), &angle) in self.pivots().zip(&self.initial_joint_angles) {
            let pivot = 0.5 * (positions[a] + positions[b]);
            let (sin, cos) = angle.sin_cos();
            let first_after = (a / self.n + 1) * self.n;
            for p in &mut positions[first_after..] {
                let d = *p - pivot;
                *p = pivot + Vec2::new(cos * d.x - sin * d.y, sin * d.x + cos * d.y);
            }
        }
        positions
    }

    /// Hinges between neighbouring membrane bodies of the same cell, as body index pairs.
    pub fn hinges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.num_cells()).flat_map(move |i| {
            (0..self.n).map(move |k| (i * self.n + k, i * self.n + (k + 1) % self.n))
        })
    }

    /// Permanent free pivots between neighbouring cells: the front body of cell i and the back
    /// body of cell i+1, which touch in the straight chain.
    pub fn pivots(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.num_cells().saturating_sub(1)).map(move |i| self.pivot(i))
    }

    /// The pivot between cell `cell` and the next: its front body and the next cell's back body.
    pub fn pivot(&self, cell: usize) -> (usize, usize) {
        (cell * self.n, (cell + 1) * self.n + self.n / 2)
    }

    /// The map `M` from a membrane body's hinge towards the next body, `x_{k+1} - x_k`, to the
    /// body's touching point relative to its centre: one body radius out, normal to the hinge
    /// (the twin's: half the link's gap farther, where its link is pinned). Half a rotation by
    /// `-(pi/2 + pi/n)`, row-major ([`super::constraints`]).
    pub fn touching_lever(&self) -> [[f64; 2]; 2] {
        let (sin, cos) = (-(PI / 2.0 + PI / self.n as f64)).sin_cos();
        let half = match self.cfg.hardware_parameters() {
            None => 0.5,
            Some(hw) => 0.5 * (1.0 + 0.5e-3 * hw.pivot_gap_mm / self.body_radius),
        };
        [[half * cos, -half * sin], [half * sin, half * cos]]
    }

    /// Distance between a pivot's two bodies' centres in the straight chain, m: one body diameter,
    /// or for the twin one diameter and the link's gap.
    pub fn pivot_body_distance(&self) -> f64 {
        match self.cfg.hardware_parameters() {
            None => 2.0 * self.body_radius,
            Some(hw) => 2.0 * self.body_radius + 1e-3 * hw.pivot_gap_mm,
        }
    }

    /// The touching point of membrane body `k` at `positions`: where a pivot holds it, simulation m.
    pub fn touching_point(&self, positions: &[Vec2], k: usize) -> Vec2 {
        let m = self.touching_lever();
        let first = k - k % self.n;
        let d = positions[first + (k - first + 1) % self.n] - positions[k];
        positions[k] + Vec2::new(m[0][0] * d.x + m[0][1] * d.y, m[1][0] * d.x + m[1][1] * d.y)
    }

    /// Bodies of cell `i`.
    pub fn cell_bodies<'a>(&self, positions: &'a [Vec2], i: usize) -> &'a [Vec2] {
        &positions[i * self.n..(i + 1) * self.n]
    }

    /// Adds the model's forces on every body to `forces` (which the caller zeroes): pressure,
    /// connectors, drag and hinge-relative damping.
    pub fn add_forces(
        &self,
        positions: &[Vec2],
        velocities: &[Vec2],
        neighbours: &mut ForceNeighbours,
        forces: &mut [Vec2],
    ) {
        self.add_damping(positions, velocities, forces);
        self.add_static_forces(positions, neighbours, forces);
    }

    /// Adds the forces that do not depend on velocities, pressure and connectors (the twin's
    /// magnets), to `forces`: what the constraints must balance at rest, but for the twin's
    /// bending, which every backend takes up implicitly ([`super::bending`]).
    pub fn add_static_forces(
        &self,
        positions: &[Vec2],
        neighbours: &mut ForceNeighbours,
        forces: &mut [Vec2],
    ) {
        let magnets = self.magnet_force_n > 0.0 && self.num_cells() > 1;
        let Some(twin) = &self.hardware else {
            self.add_pressure(positions, forces);
            if magnets {
                self.add_connector_forces(positions, &mut neighbours.connectors, forces);
            }
            return;
        };
        if magnets {
            let law = (
                self.magnet_force_n,
                self.cfg.interaction_radius,
                self.cfg.same_poles_repel,
            );
            twin.add_magnet_forces(positions, law, &mut neighbours.connectors, forces);
        }
        if self.num_cells() > 1 {
            twin.add_wall_forces(positions, self.n, &mut neighbours.walls, forces);
        }
    }

    /// The distance at which two membrane bodies that are neither hinged nor pivoted collide,
    /// m: one body diameter, or for the twin the diameter less what two walls pressed together
    /// give way ([`HardwareChain::contact_diameter`]).
    pub fn contact_diameter(&self) -> f64 {
        match &self.hardware {
            None => 2.0 * self.body_radius,
            Some(twin) => twin.contact_diameter,
        }
    }

    /// The pressure force on cell `i`'s bodies per unit of the area gradient, `K(A)` with force
    /// `K(A) dA/dx_k`, at area `area`, N/m. Eq. 4 of the paper, `C (V_init / V - 1)`, is the
    /// force on a body of the round cell, whose area gradient is one body diameter long.
    pub fn pressure_per_area_gradient(&self, i: usize, area: f64) -> f64 {
        self.cells[i].pressure_constant
            * self.cfg.resolution_scale()
            * (self.rest_area / area - 1.0)
            / (2.0 * self.body_radius)
    }

    /// `-dK/dA` of [`ChainModel::pressure_per_area_gradient`] at `area`, N/m^3.
    pub fn pressure_stiffness(&self, i: usize, area: f64) -> f64 {
        self.cells[i].pressure_constant * self.cfg.resolution_scale() * self.rest_area
            / (2.0 * self.body_radius * area * area)
    }

    fn add_pressure(&self, positions: &[Vec2], forces: &mut [Vec2]) {
        let n = self.n;
        for i in 0..self.num_cells() {
            let ring = self.cell_bodies(positions, i);
            // Each body takes the pressure on the two half segments beside it (the area
            // gradient), so the forces on a cell sum to zero force and zero torque.
            let k_of_a = self.pressure_per_area_gradient(i, polygon_area(ring));
            let cell_forces = &mut forces[i * n..(i + 1) * n];
            for_each_area_gradient(ring, |k, gradient| cell_forces[k] += gradient * k_of_a);
        }
    }

    fn add_connector_forces(
        &self,
        positions: &[Vec2],
        neighbours: &mut NeighbourList,
        forces: &mut [Vec2],
    ) {
        let clamp = 2.0 * self.body_radius * self.cfg.connector_clamp_diameters;
        let strength = self.magnet_force_n * self.cfg.resolution_scale() * clamp * clamp;
        let range = self.cfg.interaction_radius;
        let range2 = range * range;
        let repel = self.cfg.same_poles_repel;
        let n = self.n;
        neighbours.update(
            &self.connectors,
            positions,
            range,
            CONNECTOR_MARGIN * range,
            |a, b| a / n != b / n,
        );
        for &(a, b) in neighbours.pairs() {
            let (a, b) = (a as usize, b as usize);
            let d = positions[a] - positions[b];
            let r2 = d.norm_squared();
            if r2 >= range2 || r2 == 0.0 {
                continue;
            }
            let like = self.charges[a] * self.charges[b];
            if like > 0.0 && !repel {
                continue;
            }
            let r = r2.sqrt();
            // Eq. 5 with r clamped so the force stays finite; like poles repel.
            let magnitude = strength * like / r2.max(clamp * clamp);
            let f = d * (magnitude / r);
            forces[a] += f;
            forces[b] -= f;
        }
    }
}

/// The pole of body `k`'s connector, or `None` for the bodies on quadrant boundaries.
fn connector_pole(cell: &Cell, k: usize, n: usize) -> Option<Pole> {
    let quarter = n / 4;
    if k % quarter == 0 {
        return None;
    }
    let q = cell.cell_type.quadrants();
    Some(match k / quarter {
        0 => q.upper_front,
        1 => q.upper_back,
        2 => q.lower_back,
        _ => q.lower_front,
    })
}

/// Body positions (cell-major, `from` bodies per cell) resampled to `to` bodies per cell: body
/// `k` of `to` lies on its membrane's polygon at the fraction `k / to` of the way round, as body
/// `k` of the straight chain does, so the pivots' bodies (the front and the back) stay in place.
pub fn resample_membranes(positions: &[Vec2], from: usize, to: usize) -> Vec<Vec2> {
    positions
        .chunks_exact(from)
        .flat_map(|ring| {
            (0..to).map(move |k| {
                let along = (k * from) as f64 / to as f64;
                let (before, t) = (along.floor() as usize, along.fract());
                ring[before % from] * (1.0 - t) + ring[(before + 1) % from] * t
            })
        })
        .collect()
}

/// Calls `each` with every vertex of a closed ring and the gradient of the ring's
/// [`polygon_area`] at it, m: half the vector from the vertex before to the one after, turned a
/// right angle outwards. The pressure's inner loop, so the ring wraps around without an integer
/// division per vertex.
pub fn for_each_area_gradient(ring: &[Vec2], mut each: impl FnMut(usize, Vec2)) {
    let n = ring.len();
    let gradient = |tangent: Vec2| Vec2::new(tangent.y, -tangent.x) * 0.5;
    each(0, gradient(ring[1] - ring[n - 1]));
    for (k, w) in ring.windows(3).enumerate() {
        each(k + 1, gradient(w[2] - w[0]));
    }
    each(n - 1, gradient(ring[0] - ring[n - 2]));
}

/// Signed polygon area (shoelace), positive for counter-clockwise vertices.
pub fn polygon_area(ring: &[Vec2]) -> f64 {
    let next = ring.iter().cycle().skip(1);
    0.5 * ring.iter().zip(next).map(|(a, b)| a.perp(b)).sum::<f64>()
}
