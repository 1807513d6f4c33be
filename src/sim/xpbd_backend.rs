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
//!
//! The twin's projections (joints, contacts, bending) move bodies along the constraints'
//! directions at the substep's start (SHAKE, Ryckaert, Ciccotti and Berendsen 1977), which keeps
//! the chain's linear and angular momentum exactly. Directions at the predicted positions, as
//! the paper model's projections take them, turn a little with every pair that rotates within
//! the substep, and each projection then puts in angular momentum in proportion to the force
//! it holds; the twin's contacts hold its magnets' pull at contact, a thousand times a body's
//! weight, and a pair pressed at 2 N without friction spun up to 8 turns a second within 2 s
//! (docs/experiments/2026-12-twin-energy.md). The paper model's projections are kept as they
//! were (its chains settle; not measured for the same error), its folds bit-identical.
use super::bending::BendingSolver;
use super::chain::{for_each_area_gradient, polygon_area, ChainModel, Vec2};
use super::constraints::EqualityConstraints;
use super::deflection::Press;
use super::friction::GroundFriction;
use super::neighbours::{ForceNeighbours, NeighbourList};
use super::ForwardSim;

/// Margin of the contact pair list, in body diameters: it holds every pair closer than one
/// diameter plus this, and is rebuilt once some body has moved half the margin since.
const CONTACT_MARGIN_DIAMETERS: f64 = 0.5;

/// How many times the constraint error a substep's first pass found a later pass may find
/// before the quasi-Newton passes count as diverging and refactor. Normal folds stay below it
/// (in the V chain's first 3000 steps: never at 2 and 4 substeps, nor at N = 64 and 1 substep,
/// in 0.3 % of substeps at 16); diverging passes grow the error tenfold per pass (the V chain
/// started from rapier's rest state, whose soft contacts let bodies overlap).
const DIVERGING_ERROR_GROWTH: f64 = 4.0;

/// Constraint error and overlap, in body diameters, below which a start state is admissible.
const ADMISSIBLE_TOLERANCE_DIAMETERS: f64 = 1e-9;
/// Passes of projection that make a start state admissible, at most (the constraints and the
/// contacts converge in a few).
const MAX_ADMISSIBLE_PASSES: usize = 50;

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
    connectors: ForceNeighbours,
    contacts: ContactList,
    /// Every body's inverse mass relative to the first's, by which contacts share their pushes.
    weights: Vec<f64>,
    /// The twin's rings' bending and ground friction, solved in every pass (absent for the
    /// paper's cells, whose pressure is solved there instead).
    bending: Option<BendingSolver>,
    friction: Option<GroundFriction>,
    /// The deflection test's wall and plate, when the chain is pressed.
    press: Option<Press>,
}

impl<'a> XpbdSim<'a> {
    pub fn new(model: &'a ChainModel) -> Self {
        let n = model.n;
        let positions = model.initial_positions();
        let count = positions.len();
        let mut sim = Self {
            model,
            equality: EqualityConstraints::new(model),
            previous: positions.clone(),
            positions,
            velocities: vec![Vec2::zeros(); count],
            forces: vec![Vec2::zeros(); count],
            area_gradient: vec![Vec2::zeros(); n],
            pressure_impulse: vec![0.0; model.num_cells()],
            connectors: ForceNeighbours::default(),
            contacts: ContactList::default(),
            weights: model.relative_inverse_masses(),
            bending: BendingSolver::new(model, model.cfg.substep_dt()),
            friction: model.cfg.hardware_parameters().map(|hw| {
                GroundFriction::new(
                    hw.friction_coefficient,
                    hw.gravity_m_per_s2,
                    hw.friction_regularisation_m_per_s,
                    model.cfg.substep_dt(),
                    count,
                )
            }),
            press: None,
        };
        sim.make_start_admissible();
        sim
    }

    /// The chain between the deflection test's wall and plate ([`super::deflection`]).
    pub(crate) fn with_press(mut self, press: Press) -> Self {
        self.press = Some(press);
        self
    }

    /// Sets the load on the press's plate, N towards the wall.
    pub(crate) fn press_force(&mut self, force: f64) {
        if let Some(press) = &mut self.press {
            press.set_force(force);
        }
    }

    /// The press's plate surface, m (NaN without a press).
    pub(crate) fn plate_x(&self) -> f64 {
        self.press.as_ref().map_or(f64::NAN, |p| p.plate)
    }

    /// Moves the bodies of a start state that breaks the model's constraints (another backend's
    /// rest state, whose hinges stretch and whose soft contacts let bodies overlap a little)
    /// onto them, at rest. Left to the first substep, the corrections would become a kick of
    /// velocity: tens of body diameters per second, enough to move the nearly neutral joints
    /// of very soft cells by degrees. A bent chain's round cells, turned about their pivot,
    /// overlap beside it and are separated here too. The straight chain is admissible already
    /// and is left as it is, to the bit.
    fn make_start_admissible(&mut self) {
        let diameter = self.model.contact_diameter();
        let tolerance = ADMISSIBLE_TOLERANCE_DIAMETERS * diameter;
        // Its own contact list, so that a fold from an admissible start begins as without it.
        let mut contacts = ContactList::default();
        for _ in 0..MAX_ADMISSIBLE_PASSES {
            let (hinge, pivot) = self.equality.errors(&self.positions);
            contacts.update(self.model, &self.positions, diameter);
            let overlap = contacts.deepest_overlap(&self.positions, diameter);
            if hinge.max(pivot).max(overlap) <= tolerance {
                break;
            }
            self.equality.project(&mut self.positions);
            for &(a, b) in contacts.neighbours.pairs() {
                separate(&mut self.positions, &self.weights, (a, b), diameter, 0.0);
            }
        }
        self.previous.copy_from_slice(&self.positions);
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
        if let Some(press) = &mut self.press {
            press.add_forces(&self.positions, &mut self.forces);
        }
        for (b, (v, f)) in self.velocities.iter_mut().zip(&self.forces).enumerate() {
            *v += f * (h / model.body_mass(b));
        }
        if self.bending.is_some() {
            return;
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
        let g = &mut self.area_gradient;
        for i in 0..model.num_cells() {
            let m = model.cell_body_mass[i];
            let ring = &mut self.positions[i * n..(i + 1) * n];
            let area = polygon_area(ring);
            for_each_area_gradient(ring, |k, gradient| g[k] = gradient);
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
        let diameter = model.contact_diameter();
        self.contacts.update(model, &self.positions, diameter);
        // Equal masses share every correction half and half, which keeps momentum. Contacts are
        // projected plainly, so they never push bodies further apart than touching.
        // The error bound of the substep's later passes, above which they refactor.
        let mut diverging_error = f64::INFINITY;
        // The twin's contacts hold its magnets' pull, thousands of times its bodies' weight:
        // there its projections move bodies along their directions at the substep's start.
        let along_start = self.bending.is_some();
        if along_start {
            self.equality
                .start_substep_at(&self.previous, first_substep);
        }
        if let Some(bending) = &mut self.bending {
            bending.start_substep(&self.previous);
        }
        if let Some(friction) = &mut self.friction {
            friction.start_substep();
        }
        if let Some(press) = &mut self.press {
            press.predict(h);
        }
        for pass in 0..model.cfg.constraint_passes {
            match &mut self.bending {
                Some(bending) => bending.project(&mut self.positions, pass == 0 && first_substep),
                None => self.correct_pressure(h),
            }
            let error = if along_start {
                self.equality
                    .project_along_start(&mut self.positions, diverging_error)
            } else if pass == 0 && first_substep {
                self.equality.project(&mut self.positions)
            } else {
                self.equality
                    .project_again(&mut self.positions, diverging_error)
            };
            if pass == 0 {
                diverging_error = DIVERGING_ERROR_GROWTH * error;
            }
            let contacts = &mut self.contacts;
            for (&(a, b), push) in contacts.neighbours.pairs().iter().zip(&mut contacts.push) {
                *push = if along_start {
                    let normal = self.previous[b as usize] - self.previous[a as usize];
                    separate_along(
                        &mut self.positions,
                        &self.weights,
                        (a, b),
                        normal,
                        diameter,
                        *push,
                    )
                } else {
                    separate(&mut self.positions, &self.weights, (a, b), diameter, *push)
                };
            }
            if let Some(friction) = &mut self.friction {
                friction.project(&mut self.positions, &self.previous);
            }
            if let Some(press) = &mut self.press {
                press.project(&mut self.positions, |b| model.body_mass(b));
            }
        }
        if let Some(press) = &mut self.press {
            press.finish(h);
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

/// Moves bodies `a` and `b` along their line towards `rest` apart, each in proportion to its
/// inverse mass `weights` (half and half for equal masses), given how far the contact has pushed
/// them apart so far in this substep (`pushed`, m): a contact closes a gap only by taking back its
/// own push, so it never pulls. Returns the push after the move.
fn separate(
    positions: &mut [Vec2],
    weights: &[f64],
    (a, b): (u32, u32),
    rest: f64,
    pushed: f64,
) -> f64 {
    let (a, b) = (a as usize, b as usize);
    let d = positions[b] - positions[a];
    let length = d.norm();
    if length == 0.0 {
        return pushed;
    }
    let next = (pushed + rest - length).max(0.0);
    move_apart(positions, weights, (a, b), d * ((next - pushed) / length));
    next
}

/// Moves body `b` by `apart` and body `a` against it, each in proportion to its inverse mass.
fn move_apart(positions: &mut [Vec2], weights: &[f64], (a, b): (usize, usize), apart: Vec2) {
    let total = weights[a] + weights[b];
    positions[a] -= apart * (weights[a] / total);
    positions[b] += apart * (weights[b] / total);
}

/// Like [`separate`], but moving the bodies along `normal` (their line at the substep's start,
/// SHAKE's direction) by the linearised step that brings them `rest` apart: the contact then
/// pushes no pair round, whatever it turned in the substep. `pushed` is the push along it so far.
fn separate_along(
    positions: &mut [Vec2],
    weights: &[f64],
    (a, b): (u32, u32),
    normal: Vec2,
    rest: f64,
    pushed: f64,
) -> f64 {
    let (a, b) = (a as usize, b as usize);
    let d = positions[b] - positions[a];
    let (length, normal_length) = (d.norm(), normal.norm());
    if length == 0.0 || normal_length == 0.0 {
        return pushed;
    }
    let n = normal / normal_length;
    // Moving the two bodies apart along `n` by `s` lengthens their line by `s n . d / |d|`.
    let rate = n.dot(&d) / length;
    if rate <= 0.0 {
        return pushed;
    }
    let next = (pushed + (rest - length) / rate).max(0.0);
    move_apart(positions, weights, (a, b), n * (next - pushed));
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

    /// How far the closest pair of the list overlaps, m (0 when none does).
    fn deepest_overlap(&self, positions: &[Vec2], diameter: f64) -> f64 {
        self.neighbours
            .pairs()
            .iter()
            .map(|&(a, b)| diameter - (positions[b as usize] - positions[a as usize]).norm())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::mixed_chain;
    use crate::sim::SimConfig;

    #[test]
    fn the_straight_chain_starts_as_it_is() {
        let model = mixed_chain(4, 1.5).model(&SimConfig::default()).unwrap();
        let sim = XpbdSim::new(&model);
        assert_eq!(sim.positions, model.initial_positions());
    }

    /// Starts that break the constraints are moved onto them, at rest: a bent chain (round
    /// cells turned about their touching point overlap beside it) and a chain with stretched
    /// hinges whose cells overlap by a tenth of a body diameter.
    #[test]
    fn a_start_that_breaks_the_constraints_is_made_admissible() {
        let straight = mixed_chain(4, 1.5).model(&SimConfig::default()).unwrap();
        let diameter = 2.0 * straight.body_radius;
        let bent = straight
            .clone()
            .with_initial_joint_angles(&[8.0, -5.0, 3.0])
            .unwrap();
        let mut squeezed = straight.initial_positions();
        for (k, p) in squeezed.iter_mut().enumerate() {
            p.x -= 0.1 * diameter * (k / straight.n) as f64;
            p.y += 1e-3 * diameter * (k % 7) as f64;
        }
        let squeezed = straight.with_start_positions(squeezed).unwrap();
        for model in [bent, squeezed] {
            let sim = XpbdSim::new(&model);
            assert_ne!(sim.positions, model.initial_positions());
            let (hinge, pivot) = EqualityConstraints::new(&model).errors(&sim.positions);
            let tolerance = 1e-6 * diameter;
            assert!(
                hinge < tolerance && pivot < tolerance,
                "hinge {hinge}, pivot {pivot}"
            );
            let mut contacts = ContactList::default();
            contacts.update(&model, &sim.positions, diameter);
            let overlap = contacts.deepest_overlap(&sim.positions, diameter);
            assert!(overlap < tolerance, "overlap {overlap}");
            assert!(sim.velocities.iter().all(|v| *v == Vec2::zeros()));
        }
    }
}
