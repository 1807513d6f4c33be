//! The reference backend: membrane bodies as rapier2d balls, hinges and pivots as impulse revolute
//! joints. Forces of the model are recomputed before every rapier step (one per substep).
//!
//! The twin's rings bend at every hinge's joint, a spring of `EI / l` per radian towards the
//! round ring (a rapier joint motor, implicit); the hinge joint of bodies `a` and `b` turns with
//! the turning of the membrane at `b`, since each body turns with its hinge to the next. Ground
//! friction is the friction of [`super::friction`] on each body's velocity, applied as a force.
use rapier2d::prelude::{
    ColliderBuilder, MotorModel, PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder,
    RigidBodyHandle,
};

use super::bending::hinge_stiffness;
use super::chain::{ChainModel, Vec2};
use super::friction::kept;
use super::neighbours::ForceNeighbours;
use super::ForwardSim;

type GlamVec2 = rapier2d::prelude::Vector;

/// Natural frequency of rapier's contact constraints, Hz (rapier's default is 30).
const CONTACT_NATURAL_FREQUENCY_HZ: f32 = 1000.0;

pub struct RapierSim<'a> {
    model: &'a ChainModel,
    world: PhysicsWorld,
    handles: Vec<RigidBodyHandle>,
    positions: Vec<Vec2>,
    velocities: Vec<Vec2>,
    forces: Vec<Vec2>,
    grid: ForceNeighbours,
}

fn to_glam(v: Vec2) -> GlamVec2 {
    GlamVec2::new(v.x as f32, v.y as f32)
}

fn from_glam(v: GlamVec2) -> Vec2 {
    Vec2::new(v.x as f64, v.y as f64)
}

impl<'a> RapierSim<'a> {
    pub fn new(model: &'a ChainModel) -> Self {
        let cfg = &model.cfg;
        let mut world = PhysicsWorld::new();
        world.gravity = GlamVec2::ZERO;
        let params = &mut world.integration_parameters;
        params.dt = cfg.substep_dt() as f32;
        params.num_solver_iterations = cfg.solver_iterations;
        params.num_internal_pgs_iterations = cfg.pgs_iterations;
        // Rapier's tolerances are tuned for objects about a metre across; ours are a body radius.
        params.length_unit = (10.0 * model.body_radius) as f32;
        // Recycled contacts keep their points while a pair moves less than half a body radius
        // here; in a slowly creeping fold that holds cells where they were (a 12-cell chain
        // stopped 25 deg short at two cells), see docs/model.md.
        params.contact_recycling = false;
        // The model's contacts are hard. Rapier's default soft contacts (30 Hz) let loaded cells
        // sink 5 % of a body diameter into each other, 1 deg of alpha on three soft cells; at
        // 300 Hz and above they sink 0.1 % and fold alike.
        params.contact_softness.natural_frequency = CONTACT_NATURAL_FREQUENCY_HZ;
        // Contacts with fixed bodies (the deflection test's wall) are rapier's stiffer static
        // contacts, but at 60 Hz the twin's light bodies (0.16 g) sink a millimetre into the
        // wall under 0.03 N, a fifth of the deflection it is meant to measure: they are as stiff
        // as the others for the twin. (The paper's cells weigh 400 times more.)
        if model.hardware.is_some() {
            params.static_contact_softness.natural_frequency = CONTACT_NATURAL_FREQUENCY_HZ;
        }

        let positions = model.initial_positions();
        // The twin's balls collide at the core its pressed walls leave
        // ([`ChainModel::contact_diameter`]).
        let r = (0.5 * model.contact_diameter()) as f32;
        let handles: Vec<RigidBodyHandle> = positions
            .iter()
            .enumerate()
            .map(|(b, p)| {
                let body = RigidBodyBuilder::dynamic()
                    .translation(to_glam(*p))
                    .can_sleep(false);
                let ball = ColliderBuilder::ball(r)
                    .density(body_density(model, b) as f32)
                    .friction(0.0)
                    .restitution(0.0);
                world.insert(body, ball).0
            })
            .collect();
        // A hinge pins a body at its neighbour's centre, so the neighbours' centres stay one
        // diameter apart and each body turns with its hinge; a pivot pins the two bodies'
        // touching points together ([`super::constraints`]).
        for (a, b) in model.hinges() {
            let mut joint = RevoluteJointBuilder::new()
                .local_anchor1(to_glam(positions[b] - positions[a]))
                .local_anchor2(GlamVec2::ZERO)
                .contacts_enabled(false);
            if let Some(twin) = &model.hardware {
                let ei = twin.cells[a / model.n].bending_stiffness_n_m2;
                joint = joint.motor_model(MotorModel::ForceBased).motor_position(
                    0.0,
                    hinge_stiffness(model, ei) as f32,
                    0.0,
                );
            }
            world
                .impulse_joints
                .insert(handles[a], handles[b], joint, true);
        }
        for (a, b) in model.pivots() {
            let point = model.touching_point(&positions, a);
            let joint = RevoluteJointBuilder::new()
                .local_anchor1(to_glam(point - positions[a]))
                .local_anchor2(to_glam(point - positions[b]))
                .contacts_enabled(false);
            world
                .impulse_joints
                .insert(handles[a], handles[b], joint, true);
        }
        let velocities = vec![Vec2::zeros(); positions.len()];
        Self {
            model,
            world,
            handles,
            forces: vec![Vec2::zeros(); positions.len()],
            positions,
            velocities,
            grid: ForceNeighbours::default(),
        }
    }

    /// The rapier world the chain lives in, for scenes that add bodies of their own around the
    /// chain (the force-deflection test's wall and plate, [`super::deflection`]). The membrane
    /// bodies must not be changed through it; forces added to other bodies persist until reset.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Mutable access to the rapier world; see [`RapierSim::world`].
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    fn read_state(&mut self) {
        for (i, h) in self.handles.iter().enumerate() {
            let body = &self.world.bodies[*h];
            self.positions[i] = from_glam(body.translation());
            self.velocities[i] = from_glam(body.linvel());
        }
    }
}

/// The density of body `b`'s ball that gives it its mass, kg/m^2.
fn body_density(model: &ChainModel, b: usize) -> f64 {
    match model.hardware {
        None => model.cfg.body_density,
        Some(_) => model.body_mass(b) / (std::f64::consts::PI * model.body_radius.powi(2)),
    }
}

impl RapierSim<'_> {
    /// Adds the twin's ground friction over a substep of `h` to `forces`: the force that makes
    /// each body's velocity what friction lets it keep of it ([`super::friction`]).
    fn add_friction(&mut self, h: f64) {
        let Some(hw) = self.model.cfg.hardware_parameters() else {
            return;
        };
        let budget = hw.friction_coefficient * hw.gravity_m_per_s2 * h;
        let smooth = hw.friction_regularisation_m_per_s;
        for (b, (f, v)) in self.forces.iter_mut().zip(&self.velocities).enumerate() {
            *f += (kept(*v, budget, smooth) - v) * (self.model.body_mass(b) / h);
        }
    }
}

impl ForwardSim for RapierSim<'_> {
    fn step(&mut self) {
        let h = self.model.cfg.substep_dt();
        for _ in 0..self.model.cfg.substeps {
            self.forces.iter_mut().for_each(|f| *f = Vec2::zeros());
            self.model.add_forces(
                &self.positions,
                &self.velocities,
                &mut self.grid,
                &mut self.forces,
            );
            self.add_friction(h);
            for (h, f) in self.handles.iter().zip(&self.forces) {
                let body = &mut self.world.bodies[*h];
                body.reset_forces(false);
                body.add_force(to_glam(*f), false);
            }
            self.world.step();
            self.read_state();
        }
    }

    fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    fn velocities(&self) -> &[Vec2] {
        &self.velocities
    }
}
