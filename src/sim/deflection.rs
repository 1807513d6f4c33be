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
//!
//! The hardware twin's cells are pressed on the fast backend instead ([`Press`]: the wall and the
//! plate are constraints of its passes, the plate a body of its own), in SI units and off the
//! bench (no ground friction, as in a test rig): rapier's iterative joints do not hold a stiff
//! elastic ring (with every hinge a stiff rotational spring, the stiffest ring read 50 % softer
//! at 0.1 N and collapsed flat at 1 N, docs/model.md), while the fast backend solves its bending
//! exactly.
use rapier2d::prelude::{ColliderBuilder, LockedAxes, RigidBodyBuilder, RigidBodyHandle};
use serde::{Deserialize, Serialize};

use super::chain::{ChainModel, Vec2};
use super::config::SimConfig;
use super::rapier_backend::RapierSim;
use super::sequence::Cell;
use super::stability::check_stability;
use super::xpbd_backend::XpbdSim;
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
/// The same for the hardware twin's cells, whose deflections are tens of body radii: 0.1 % of
/// the deflection at the window's end (half a radius). Pressed hard, a stiff ring's contacts with
/// the plate keep the plate jittering by a few micrometres (7 um under 5 N).
const TWIN_SETTLE_TOLERANCE: f64 = 5e-4;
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
    let mut cfg = cfg.clone();
    if let Some(hw) = &mut cfg.hardware {
        hw.friction_coefficient = 0.0;
    }
    let model = ChainModel::new(vec![cell], 0.0, cfg)?;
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
    sim: Pressed<'a>,
    /// x of the plate's centre when it touches the unloaded cell, simulation m.
    plate_rest_x: f64,
    /// Steps simulated so far.
    step: usize,
}

/// The integrator of a scene: rapier with its plate body, or the fast backend with its press.
enum Pressed<'a> {
    Rapier(Box<RapierSim<'a>>, RigidBodyHandle),
    Fast(Box<XpbdSim<'a>>),
}

impl<'a> Scene<'a> {
    fn new(model: &'a ChainModel) -> Self {
        if model.hardware.is_some() {
            let press = Press::new(model);
            let plate_rest_x = press.plate;
            return Self {
                model,
                sim: Pressed::Fast(Box::new(XpbdSim::new(model).with_press(press))),
                plate_rest_x,
                step: 0,
            };
        }
        let mut sim = RapierSim::new(model);
        let r = model.cfg.cell_radius;
        let body_r = model.body_radius;
        // Both boards reach well past the cell, which grows along y as it is squeezed.
        let half_thickness = 2.0 * body_r;
        let half_height = 2.0 * r;
        let surface = r + body_r;
        let plate_mass = PLATE_MASS_RATIO * model.cell_body_mass[0] * model.n as f64;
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
            sim: Pressed::Rapier(Box::new(sim), plate),
            plate_rest_x,
            step: 0,
        }
    }

    /// One step with `force` N on the plate towards the wall; checks the cell stays sound.
    fn advance(&mut self, force: f64) -> Result<(), SimError> {
        match &mut self.sim {
            Pressed::Rapier(sim, handle) => {
                let plate = &mut sim.world_mut().bodies[*handle];
                plate.reset_forces(false);
                plate.add_force(GlamVec2::new(-force as f32, 0.0), false);
                sim.step();
            }
            Pressed::Fast(sim) => {
                sim.press_force(force);
                sim.step();
            }
        }
        self.step += 1;
        self.check()
    }

    fn plate_x(&self) -> f64 {
        match &self.sim {
            Pressed::Rapier(sim, handle) => sim.world().bodies[*handle].translation().x as f64,
            Pressed::Fast(sim) => sim.plate_x(),
        }
    }

    fn forward(&self) -> &dyn ForwardSim {
        match &self.sim {
            Pressed::Rapier(sim, _) => sim.as_ref(),
            Pressed::Fast(sim) => sim.as_ref(),
        }
    }

    /// Holds `force` until the plate rests; returns its mean displacement over the settling window.
    fn settle(&mut self, force: f64) -> Result<f64, SimError> {
        let bound = match self.sim {
            Pressed::Rapier(..) => SETTLE_TOLERANCE,
            Pressed::Fast(_) => TWIN_SETTLE_TOLERANCE,
        };
        let tolerance = bound * self.model.cfg.cell_radius;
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
        let sim = self.forward();
        check_stability(self.model, self.step, sim.positions(), sim.velocities())
    }
}

/// The fast backend's wall and plate for the twin's cells: the Ecoflex wall of every membrane
/// body gives way against them (a push of `k` per m of overlap of its outer surface, `k` one wall
/// over a body's length) until its magnet meets them, where the body collides hard (`x >= wall +
/// r - give`, `x <= plate - r + give`); the hard contacts are projected in every pass, shared by
/// inverse mass with the plate, a body of its own moving along x only. The plate is pushed
/// towards the wall by the load and damped, nearly critically for the cell's nominal softness
/// (damping does no work at rest).
pub(crate) struct Press {
    /// The wall's and the plate's surfaces, m.
    wall: f64,
    pub(crate) plate: f64,
    previous: f64,
    velocity: f64,
    mass: f64,
    damping_rate: f64,
    force: f64,
    /// The bodies' push on the plate over the current substep, N.
    reaction: f64,
    /// A body's radius, m, how far its wall gives way against a board, m, and the push per m
    /// it gives way, N/m.
    radius: f64,
    give: f64,
    stiffness: f64,
}

impl Press {
    fn new(model: &ChainModel) -> Self {
        let surface = model.cfg.cell_radius + model.body_radius;
        let mass = PLATE_MASS_RATIO * model.total_mass();
        let softness = model.cells[0].softness_m_per_n;
        let hw = model.cfg.hardware.clone().unwrap_or_default();
        Self {
            wall: -surface,
            plate: surface,
            previous: surface,
            velocity: 0.0,
            mass,
            damping_rate: 2.0 / (softness * mass).sqrt(),
            force: 0.0,
            reaction: 0.0,
            radius: model.body_radius,
            give: 0.5 * hw.wall_give_m(),
            stiffness: hw.wall_stiffness_n_per_m(2.0 * model.body_radius),
        }
    }

    /// Adds the boards' push on the bodies' walls to `forces`, and records the plate's share.
    pub(crate) fn add_forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) {
        self.reaction = 0.0;
        for (x, f) in positions.iter().zip(forces.iter_mut()) {
            let into_wall = self.wall - (x.x - self.radius);
            if into_wall > 0.0 {
                f.x += self.stiffness * into_wall;
            }
            let into_plate = x.x + self.radius - self.plate;
            if into_plate > 0.0 {
                f.x -= self.stiffness * into_plate;
                self.reaction += self.stiffness * into_plate;
            }
        }
    }

    pub(crate) fn set_force(&mut self, force: f64) {
        self.force = force;
    }

    /// The plate's load and damping over a substep of `h`, and its predicted position.
    pub(crate) fn predict(&mut self, h: f64) {
        self.velocity +=
            h * ((self.reaction - self.force) / self.mass - self.damping_rate * self.velocity);
        self.previous = self.plate;
        self.plate += self.velocity * h;
    }

    /// Every body out of the wall and the plate; `body_mass(b)`, kg.
    pub(crate) fn project(&mut self, positions: &mut [Vec2], body_mass: impl Fn(usize) -> f64) {
        let core = self.radius - self.give;
        for (b, x) in positions.iter_mut().enumerate() {
            x.x = x.x.max(self.wall + core);
            let overlap = x.x + core - self.plate;
            if overlap > 0.0 {
                let (w_body, w_plate) = (1.0 / body_mass(b), 1.0 / self.mass);
                x.x -= overlap * w_body / (w_body + w_plate);
                self.plate += overlap * w_plate / (w_body + w_plate);
            }
        }
    }

    /// The plate's velocity from its motion over the substep of `h`.
    pub(crate) fn finish(&mut self, h: f64) {
        self.velocity = (self.plate - self.previous) / h;
    }
}
