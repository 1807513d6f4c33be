//! The reference backend: membrane bodies as rapier2d balls, hinges and pivots as impulse revolute
//! joints. Forces of the model are recomputed before every rapier step (one per substep).
use rapier2d::prelude::{
    ColliderBuilder, PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder, RigidBodyHandle,
};

use super::chain::{ChainModel, Vec2};
use super::neighbours::NeighbourList;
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
    grid: NeighbourList,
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

        let positions = model.initial_positions();
        let r = model.body_radius as f32;
        let handles: Vec<RigidBodyHandle> = positions
            .iter()
            .map(|p| {
                let body = RigidBodyBuilder::dynamic()
                    .translation(to_glam(*p))
                    .can_sleep(false);
                let ball = ColliderBuilder::ball(r)
                    .density(cfg.body_density as f32)
                    .friction(0.0)
                    .restitution(0.0);
                world.insert(body, ball).0
            })
            .collect();
        // A hinge pins a body at its neighbour's centre, so the neighbours' centres stay one
        // diameter apart and each body turns with its hinge; a pivot pins the two bodies'
        // touching points together ([`super::constraints`]).
        for (a, b) in model.hinges() {
            let joint = RevoluteJointBuilder::new()
                .local_anchor1(to_glam(positions[b] - positions[a]))
                .local_anchor2(GlamVec2::ZERO)
                .contacts_enabled(false);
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
            grid: NeighbourList::default(),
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

impl ForwardSim for RapierSim<'_> {
    fn step(&mut self) {
        for _ in 0..self.model.cfg.substeps {
            self.forces.iter_mut().for_each(|f| *f = Vec2::zeros());
            self.model.add_forces(
                &self.positions,
                &self.velocities,
                &mut self.grid,
                &mut self.forces,
            );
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
