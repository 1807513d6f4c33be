//! The fast backend: position-based dynamics (XPBD with rigid constraints, Macklin et al. 2016,
//! 2019) on the same model as the reference, [`super::rapier_backend`].
//!
//! Membrane bodies are point particles of mass `body_mass`. The hinges and pivots are the
//! model's equality constraints ([`super::constraints`]); every other pair of bodies (also
//! non-neighbouring bodies of one cell) must stay at least a body diameter apart. Each substep
//! applies the model's forces, predicts positions, projects the constraints and takes velocities
//! as the positions' change over the substep, so contacts are frictionless and perfectly
//! inelastic like the reference's.
//!
//! Substeps are the reference's, `cfg.substeps` per step, so its time step and force updates.
//! Each of `cfg.constraint_passes` passes solves all hinges and pivots at once (one Newton step,
//! a banded linear solve, so a ring's hinges hold to rounding after two or three passes instead
//! of the n^2 Gauss-Seidel passes a ring of n single hinges would need), then pushes touching
//! bodies apart.
use super::chain::{polygon_area, ChainModel, Vec2};
use super::constraints::EqualityConstraints;
use super::neighbours::NeighbourList;
use super::ForwardSim;

/// Margin of the contact pair list, in body diameters: it holds every pair closer than one
/// diameter plus this, and is rebuilt once some body has moved half the margin since.
const CONTACT_MARGIN_DIAMETERS: f64 = 0.5;

pub struct XpbdSim<'a> {
    model: &'a ChainModel,
    /// Hinges and pivots.
    equality: EqualityConstraints,
    positions: Vec<Vec2>,
    velocities: Vec<Vec2>,
    /// Positions at the start of the current substep.
    previous: Vec<Vec2>,
    forces: Vec<Vec2>,
    /// Area gradient of one cell at its bodies, scratch for [`XpbdSim::apply_forces`].
    area_gradient: Vec<Vec2>,
    /// Pressure impulse of each cell over the current substep, times the substep: the
    /// displacement along the area gradient it gives a body of unit mass, m^2 kg... per m.
    pressure_impulse: Vec<f64>,
    connectors: NeighbourList,
    contacts: ContactList,
}

impl<'a> XpbdSim<'a> {
    pub fn new(model: &'a ChainModel) -> Self {
        let n = model.n;
        let positions = model.initial_positions();
        let count = positions.len();
        Self {
            model,
            equality: EqualityConstraints::new(model),
            previous: positions.clone(),
            positions,
            velocities: vec![Vec2::zeros(); count],
            forces: vec![Vec2::zeros(); count],
            area_gradient: vec![Vec2::zeros(); n],
            pressure_impulse: vec![0.0; model.num_cells()],
            connectors: NeighbourList::default(),
            contacts: ContactList::default(),
        }
    }

    /// Changes velocities by the model's forces over a substep of `h` (explicitly; the
    /// pressure's dependence on cell area is taken up by [`XpbdSim::correct_pressure`]), and
    /// records each cell's pressure impulse.
    fn apply_forces(&mut self, h: f64) {
        let model = self.model;
        self.forces.iter_mut().for_each(|f| *f = Vec2::zeros());
        model.add_forces(
            &self.positions,
            &self.velocities,
            &mut self.connectors,
            &mut self.forces,
        );
        let m = model.body_mass;
        for (v, f) in self.velocities.iter_mut().zip(&self.forces) {
            *v += f * (h / m);
        }
        for i in 0..model.num_cells() {
            let area = polygon_area(model.cell_bodies(&self.positions, i));
            self.pressure_impulse[i] = h * h * model.pressure_per_area_gradient(i, area);
        }
    }

    /// Moves every cell's bodies along its area gradient `g` so that the pressure impulse over
    /// the substep matches the pressure at the area reached: one Newton step of
    /// `lambda = h^2 K(A)`, `K(A) g` being the pressure force (`K' = -kappa`). That is linearly
    /// implicit Euler on the breathing mode, stable for any pressure constant, whose rest states
    /// are the model's equilibria: at rest the explicit force already balances the constraints
    /// and the step is zero. Stiff cells would otherwise hold explicit substeps below
    /// `2 sqrt(m / (kappa |g|^2))`.
    fn correct_pressure(&mut self, h: f64) {
        let model = self.model;
        let n = model.n;
        let m = model.body_mass;
        let g = &mut self.area_gradient;
        for i in 0..model.num_cells() {
            let ring = &mut self.positions[i * n..(i + 1) * n];
            let area = polygon_area(ring);
            for k in 0..n {
                let t = ring[(k + 1) % n] - ring[(k + n - 1) % n];
                g[k] = Vec2::new(t.y, -t.x) * 0.5;
            }
            let g2: f64 = g.iter().map(|g| g.norm_squared()).sum();
            let kappa = model.pressure_stiffness(i, area);
            let target = h * h * model.pressure_per_area_gradient(i, area);
            let step = (target - self.pressure_impulse[i]) / (1.0 + h * h * kappa * g2 / m);
            self.pressure_impulse[i] += step;
            for (x, g) in ring.iter_mut().zip(g.iter()) {
                *x += g * (step / m);
            }
        }
    }

    /// One substep of `h`; `first_substep` of its step refactors the joints' system, later
    /// substeps reuse it (the bodies move a fraction of a radius per step).
    fn substep(&mut self, h: f64, first_substep: bool) {
        self.apply_forces(h);
        self.previous.copy_from_slice(&self.positions);
        for (x, v) in self.positions.iter_mut().zip(&self.velocities) {
            *x += *v * h;
        }
        let model = self.model;
        let diameter = 2.0 * model.body_radius;
        self.contacts.update(model, &self.positions, diameter);
        // Equal masses share every correction half and half, which keeps momentum. Contacts are
        // projected plainly, so they never push bodies further apart than touching.
        for pass in 0..model.cfg.constraint_passes {
            self.correct_pressure(h);
            if pass == 0 && first_substep {
                self.equality.project(&mut self.positions);
            } else {
                self.equality.project_again(&mut self.positions);
            }
            let contacts = &mut self.contacts;
            for (&(a, b), push) in contacts.neighbours.pairs().iter().zip(&mut contacts.push) {
                *push = separate(&mut self.positions, a, b, diameter, *push);
            }
        }
        let rate = 1.0 / h;
        for ((v, x), p) in self
            .velocities
            .iter_mut()
            .zip(&self.positions)
            .zip(&self.previous)
        {
            *v = (x - p) * rate;
        }
    }
}

/// Moves bodies `a` and `b` symmetrically along their line towards `rest` apart, given how far
/// the contact has pushed them apart so far in this substep (`pushed`, m): a contact closes a gap
/// only by taking back its own push, so it never pulls. Returns the push after the move.
fn separate(positions: &mut [Vec2], a: u32, b: u32, rest: f64, pushed: f64) -> f64 {
    let (a, b) = (a as usize, b as usize);
    let d = positions[b] - positions[a];
    let length = d.norm();
    if length == 0.0 {
        return pushed;
    }
    let next = (pushed + rest - length).max(0.0);
    let correction = d * (0.5 * (pushed - next) / length);
    positions[a] += correction;
    positions[b] -= correction;
    next
}

impl ForwardSim for XpbdSim<'_> {
    fn step(&mut self) {
        let h = self.model.cfg.substep_dt();
        for k in 0..self.model.cfg.substeps {
            self.substep(h, k == 0);
        }
    }

    fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    fn velocities(&self) -> &[Vec2] {
        &self.velocities
    }
}

/// Pairs of bodies that may touch: all pairs not joined by a hinge or pivot within a diameter
/// plus a margin ([`NeighbourList`]), with what each contact pushed in the current substep.
#[derive(Default)]
struct ContactList {
    neighbours: NeighbourList,
    /// How far each pair's contact has pushed its bodies apart in the current substep, m.
    push: Vec<f64>,
    /// Every body, for the list.
    bodies: Vec<u32>,
}

impl ContactList {
    /// Brings the pairs up to date and zeroes the pushes for a new substep.
    fn update(&mut self, model: &ChainModel, positions: &[Vec2], diameter: f64) {
        if self.bodies.len() != positions.len() {
            self.bodies = (0..positions.len() as u32).collect();
        }
        let n = model.n;
        let linked = |a: usize, b: usize| {
            let (lo, hi) = (a.min(b), a.max(b));
            if lo / n == hi / n {
                hi - lo == 1 || hi - lo == n - 1
            } else {
                hi / n == lo / n + 1 && lo % n == 0 && hi % n == n / 2
            }
        };
        self.neighbours.update(
            &self.bodies,
            positions,
            diameter,
            CONTACT_MARGIN_DIAMETERS * diameter,
            |a, b| !linked(a, b),
        );
        self.push.clear();
        self.push.resize(self.neighbours.pairs().len(), 0.0);
    }
}
