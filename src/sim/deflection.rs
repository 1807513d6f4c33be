//! The paper's force-deflection test (Supp. 1.1, Fig. S1a): one cell between a fixed constraining
//! wall and a plate pushed towards the wall with a given force; the plate's displacement at
//! equilibrium is the cell's deflection under that force.
//!
//! Units: forces in N, lengths in simulation m (the units of [`SimConfig::cell_radius`]), so
//! softness comes out in m/N like the paper's Table S1.
//!
//! The scene is the reference backend's single-cell world ([`RapierSim`], membrane bodies, hinges
//! and the model's pressure and damping forces recomputed every substep) with two extra rapier
//! bodies: a fixed wall touching the back (-x) of the cell, and a plate touching its front (+x)
//! that can only translate along x, pushed towards the wall by a constant force. Loads are applied
//! in the given order, each ramped up from the previous one and held until the plate has come to
//! rest; the plate position is then averaged over a window. Everything is deterministic.
//!
//! Accuracy: where the membrane is inextensible the curve follows the ideal-gas law of a cell
//! pressed flat, `F = 6.25 C d^3 / R^3`, to 2-3% (checked at 48 bodies with 8 to 32 substeps by
//! the sim_deflection tests). The reading includes whatever the membrane's hinges stretch, so at
//! coarse solver settings stiff cells deflect more than their pressure constant alone allows.
use rapier2d::prelude::{ColliderBuilder, LockedAxes, RigidBodyBuilder, RigidBodyHandle};
use serde::{Deserialize, Serialize};

use super::chain::ChainModel;
use super::config::SimConfig;
use super::protocol::check_stability;
use super::rapier_backend::RapierSim;
use super::sequence::Cell;
use super::{ForwardSim, SimError};

type GlamVec2 = rapier2d::prelude::Vector;

/// One point of a force-deflection curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeflectionPoint {
    /// Force pushing the plate towards the wall, N.
    pub force_n: f64,
    /// Displacement of the plate towards the wall from where it first touched the unloaded cell,
    /// simulation m.
    pub deflection_m: f64,
    /// Steps simulated for this load (ramp and settling), each of [`SimConfig::dt`].
    pub steps: usize,
}

/// Steps over which each load is ramped up linearly from the previous one (1 s at 60 Hz): a
/// sudden load would make the plate overshoot and ring.
const RAMP_STEPS: usize = 60;
/// The plate has settled when its position has stayed within [`SETTLE_TOLERANCE`] over this many
/// consecutive steps; the reading is the mean position over the same window.
const SETTLE_WINDOW: usize = 60;
/// Largest spread of the plate position over the settling window, in cell radii.
const SETTLE_TOLERANCE: f64 = 2e-5;
/// Most steps one load may take to settle, in addition to the ramp.
const MAX_SETTLE_STEPS: usize = 20_000;
/// Mass of the plate relative to the whole cell membrane: light, so the plate adds little inertia
/// to the cell's squeeze mode.
const PLATE_MASS_RATIO: f64 = 0.25;
/// Linear damping of the plate, 1/s (rapier's `linear_damping`). Damping does no work at rest, so
/// it changes how fast the plate settles, not where.
const PLATE_DAMPING_RATE: f64 = 5.0;

/// Pushes `cell` against a wall with each force of `forces_n` in turn (N, applied in order,
/// normally increasing) and returns the deflection under each, simulation m. `cfg` sets the
/// membrane resolution, time step and damping as for a fold.
///
/// Errors: an invalid configuration or force, a cell that goes unstable (non-finite state, torn
/// hinge, collapsed cell), or a plate that does not come to rest.
pub fn deflection_curve(
    cell: Cell,
    forces_n: &[f64],
    cfg: &SimConfig,
) -> Result<Vec<DeflectionPoint>, SimError> {
    if let Some(f) = forces_n.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
        return Err(SimError::InvalidConfig(format!(
            "deflection forces must be non-negative numbers of N, got {f}"
        )));
    }
    let model = ChainModel::new(vec![cell], 0.0, cfg.clone())?;
    let mut scene = Scene::new(&model);
    let mut previous = 0.0;
    let mut points = Vec::with_capacity(forces_n.len());
    for &force in forces_n {
        let start = scene.step;
        for s in 1..=RAMP_STEPS {
            scene.advance(previous + (force - previous) * s as f64 / RAMP_STEPS as f64)?;
        }
        let deflection = scene.settle(force)?;
        points.push(DeflectionPoint {
            force_n: force,
            deflection_m: deflection,
            steps: scene.step - start,
        });
        previous = force;
    }
    Ok(points)
}

/// Softness of a cell from its force-deflection curve, m/N: the slope `s` of the least-squares line
/// `d = s * F` through the origin over the points given (the paper "linearizes the curves for the
/// plotted range", Supp. 1.1), `s = sum(F d) / sum(F^2)`. NaN for a curve without a non-zero force.
pub fn linearized_softness(curve: &[DeflectionPoint]) -> f64 {
    let (fd, ff) = curve.iter().fold((0.0, 0.0), |(fd, ff), p| {
        (fd + p.force_n * p.deflection_m, ff + p.force_n * p.force_n)
    });
    if ff > 0.0 {
        fd / ff
    } else {
        f64::NAN
    }
}

/// The single cell with its wall and plate.
struct Scene<'a> {
    model: &'a ChainModel,
    sim: RapierSim<'a>,
    plate: RigidBodyHandle,
    /// x of the plate's centre when it touches the unloaded cell, simulation m.
    plate_rest_x: f64,
    /// Steps simulated so far.
    step: usize,
}

impl<'a> Scene<'a> {
    fn new(model: &'a ChainModel) -> Self {
        let mut sim = RapierSim::new(model);
        let r = model.cfg.cell_radius;
        let body_r = model.body_radius;
        // Both boards reach well past the cell, which grows along y as it is squeezed.
        let half_thickness = 2.0 * body_r;
        let half_height = 2.0 * r;
        let surface = r + body_r;
        let plate_mass = PLATE_MASS_RATIO * model.body_mass * model.n as f64;
        let plate_rest_x = surface + half_thickness;
        let world = sim.world_mut();
        let board = || {
            ColliderBuilder::cuboid(half_thickness as f32, half_height as f32)
                .friction(0.0)
                .restitution(0.0)
        };
        let wall = RigidBodyBuilder::fixed().translation(GlamVec2::new(-plate_rest_x as f32, 0.0));
        world.insert(wall, board());
        let plate = RigidBodyBuilder::dynamic()
            .translation(GlamVec2::new(plate_rest_x as f32, 0.0))
            .locked_axes(LockedAxes::ROTATION_LOCKED | LockedAxes::TRANSLATION_LOCKED_Y)
            .additional_mass(plate_mass as f32)
            .linear_damping(PLATE_DAMPING_RATE as f32)
            .can_sleep(false);
        let (plate, _) = world.insert(plate, board().density(0.0));
        Self {
            model,
            sim,
            plate,
            plate_rest_x,
            step: 0,
        }
    }

    /// One step with `force` N on the plate towards the wall; checks the cell stays sound.
    fn advance(&mut self, force: f64) -> Result<(), SimError> {
        let plate = &mut self.sim.world_mut().bodies[self.plate];
        plate.reset_forces(false);
        plate.add_force(GlamVec2::new(-force as f32, 0.0), false);
        self.sim.step();
        self.step += 1;
        self.check()
    }

    fn plate_x(&self) -> f64 {
        self.sim.world().bodies[self.plate].translation().x as f64
    }

    /// Holds `force` until the plate rests; returns its mean displacement over the settling window.
    fn settle(&mut self, force: f64) -> Result<f64, SimError> {
        let tolerance = SETTLE_TOLERANCE * self.model.cfg.cell_radius;
        let mut window: Vec<f64> = Vec::with_capacity(SETTLE_WINDOW);
        for _ in 0..MAX_SETTLE_STEPS {
            self.advance(force)?;
            let x = self.plate_x();
            window.push(x);
            // Start the window afresh at every step the plate leaves the band around its start.
            let (lo, hi) = window
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            if hi - lo > tolerance {
                window.clear();
                window.push(x);
            }
            if window.len() == SETTLE_WINDOW {
                let mean = window.iter().sum::<f64>() / window.len() as f64;
                return Ok(self.plate_rest_x - mean);
            }
        }
        Err(SimError::Unstable {
            step: self.step,
            cell: 0,
            reason: format!("the deflection plate did not come to rest within {MAX_SETTLE_STEPS} steps under {force} N"),
        })
    }

    fn check(&self) -> Result<(), SimError> {
        if !self.plate_x().is_finite() {
            return Err(SimError::Unstable {
                step: self.step,
                cell: 0,
                reason: "the deflection plate's position is not a number".into(),
            });
        }
        check_stability(
            self.model,
            self.step,
            self.sim.positions(),
            self.sim.velocities(),
        )
    }
}
