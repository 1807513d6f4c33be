//! Every parameter of the forward simulator, in one serde struct with documented units and defaults.
use serde::de::{self, Deserializer};
use serde::{Deserialize, Serialize, Serializer};

use super::hardware::HardwareConfig;
use super::safe::MAX_RETRY_SUBSTEPS;
use super::{Model, SimError, SimSetting};

/// Most substeps per step a configuration may ask for: four times what the automatic retry of
/// an unstable fold goes to ([`MAX_RETRY_SUBSTEPS`]).
pub const MAX_SUBSTEPS: usize = 4 * MAX_RETRY_SUBSTEPS;
/// Smallest time step, s: 1/100,000, a fold of a simulated second in a tenth of the steps a run
/// may have (600 times finer than the default).
pub const MIN_DT_S: f64 = 1e-5;
/// Widest contact tolerance, body radii (twice the default): a gap of at most one body radius
/// between membrane surfaces counts as touching, wider ones count membrane that only faces its
/// neighbour (1e300 counted the whole membrane, a contact fraction of 3.97). Within it the
/// contact fraction stays near 1 at most: very soft cells under strong magnets touch over a
/// little more than the quarter circumference it is measured against (1.02 measured at the
/// default tolerance, 32 bodies, C = 5 N, 100 N magnets; docs/input-limits.md).
pub const MAX_CONTACT_TOLERANCE_BODY_RADII: f64 = 1.0;
/// Most work one step may take: membrane bodies in the chain times substeps times the solver's
/// iterations per substep (the larger of `constraint_passes` and `solver_iterations` x
/// `pgs_iterations`), 16 times the default 16-cell chain's. A step at the limit takes about
/// 0.1 s on the reference backend, so that a run stops within a step of being cancelled.
pub const MAX_STEP_WORK: usize = 16 * 16 * 100 * 4 * 32;

/// Membrane resolution the paper's constants refer to (Supp. 1.1: "a hundred rigid bodies").
pub const REFERENCE_MEMBRANE_BODIES: usize = 100;

/// Simulation parameters. With the paper's model, lengths are in simulation metres (the paper's
/// simulator works with cells a few units across and forces in N) and
/// [`SimConfig::hardware_cell_diameter_m`] maps them to the 55 mm hardware cells for fabrication
/// output; with the hardware twin everything is SI at the hardware's scale. A configuration read
/// from JSON takes the defaults of its `model` ([`SimConfig::for_model`]) for the fields it does
/// not give.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", default, deny_unknown_fields)]
pub struct SimConfig {
    /// The cell model (default `"paper"`; `"hardware"`: the fabricated cells' twin, whose
    /// parameters are [`SimConfig::hardware`] and whose defaults for the other fields are
    /// [`SimConfig::hardware_twin`]'s). Not written for the paper's model.
    #[serde(skip_serializing_if = "Model::is_paper")]
    pub model: Model,
    /// The twin's physical parameters: present with the hardware model (every field written),
    /// absent with the paper's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hardware: Option<HardwareConfig>,
    /// Number of rigid bodies in each cell membrane; a multiple of 4, at least 16 (default 100).
    pub membrane_bodies: usize,
    /// Radius of the ring of membrane body centres, simulation m (default 2.0).
    pub cell_radius: f64,
    /// Diameter of a hardware cell, m, used only to scale output for fabrication (default 0.055).
    pub hardware_cell_diameter_m: f64,
    /// Areal density of a membrane body, kg/m^2 (default 5.0): heavy enough that the stiffest
    /// preset stays stable at the default time step, light enough to fold in 2000 steps. Paper
    /// model only: the twin's masses come from its rings' geometry.
    pub body_density: f64,
    /// Time step of one simulation step, s (default 1/60, the Box2D step of the paper's simulator;
    /// at least [`MIN_DT_S`]).
    pub dt: f64,
    /// Substeps per step; pressure and connector forces are recomputed at every substep
    /// (default 4). Holding forces constant over a step makes stiff cells blow up.
    pub substeps: usize,
    /// Constraint-solver iterations per substep (rapier `num_solver_iterations`, default 1).
    pub solver_iterations: usize,
    /// Internal PGS iterations per solver iteration (rapier `num_internal_pgs_iterations`, default
    /// 32). The membrane must stay inextensible for the pressure model to set the cell's shape: a
    /// ring stretched by 2 % (as with 2 iterations) changes shape at constant area, whatever its
    /// pressure constant. 32 iterations keep the stretch near 0.5 %.
    pub pgs_iterations: usize,
    /// Constraint passes per substep of the fast backend (default 4, at most 256): each solves
    /// every hinge and pivot at once and then pushes touching bodies apart.
    pub constraint_passes: usize,
    /// Steps run to let the chain fold before measuring (default 2000, the paper's protocol);
    /// not used with `until_settled`.
    pub fold_steps: usize,
    /// Steps over which measurements are averaged after folding (default 200).
    pub measure_steps: usize,
    /// Fold until the chain has settled (see `settle_window_steps`) instead of for `fold_steps`,
    /// then measure; at most `max_steps` in all (default false: the paper's fixed protocol).
    /// Chains of 2 to 6 cells take 1100 to 2900 steps in all; long ones fold from their ends
    /// inwards and swing slowly, 16 cells about 9000.
    pub until_settled: bool,
    /// Most steps a run may take with `until_settled`, folding and measuring (default 20000).
    pub max_steps: usize,
    /// Range of a magnetic connector, simulation m (default 0.5, a quarter of the cell radius;
    /// the twin's 0.015 m, where its magnets' force has fallen below 0.1 % of the holding force
    /// and is cut off, shifted to end at zero).
    pub interaction_radius: f64,
    /// Distance below which the connector force stops growing, in body diameters (default 1.43,
    /// the paper's simulator's `9 R / N` at N = 100): the force between two connectors is
    /// `magnet_force_n` at this distance and closer, and falls as the inverse square beyond it.
    /// Paper model only: the twin's magnets hold at their own contact distance.
    pub connector_clamp_diameters: f64,
    /// Whether like poles repel (default true); otherwise they do not act on each other.
    pub same_poles_repel: bool,
    /// Drag on each membrane body relative to the still surroundings, 1/s (default 0.05). Kept
    /// small: drag on a long swinging arm of the chain slows its folding as the cube of its length.
    pub drag_rate: f64,
    /// Relative-velocity damping of the membrane, 1/s (default 5.0): each body is damped towards
    /// the rigid motion (translation + rotation) of its cell, `F = -m * rate * (v - v_rigid)`, so
    /// membrane vibrations die out while whole cells stay free to swing about their pivots.
    pub relative_damping_rate: f64,
    /// Rotational damping at the pivots between cells, 1/s (default 2.0): the torque on each cell
    /// is `-rate * I * (omega_i - omega_neighbour)`, `I` the cell's moment of inertia, so folds
    /// come to rest instead of swinging on frictionless pivots.
    pub pivot_damping_rate: f64,
    /// Gap between membrane body surfaces below which two cells count as in contact, in body
    /// radii (default 0.5, at most [`MAX_CONTACT_TOLERANCE_BODY_RADII`]).
    pub contact_tolerance_body_radii: f64,
    /// A chain has settled when, over a window of this many steps, the chain's rigid motion
    /// taken out, no cell centre moved faster than `settle_speed` or farther than
    /// `settle_distance` from where it was at the window start; it stays settled while the steps
    /// after keep to the same bounds (default 400 steps, 6.7 s). Rigid motion is taken out
    /// because a folded chain can rock or turn slowly as a whole for thousands of steps, which
    /// changes no measurement. A shorter window lets a pair that bounces back after its first
    /// snap, and then creeps on into contact, count as settled (measured in the README).
    pub settle_window_steps: usize,
    /// Cell-centre speed, relative to the chain's rigid motion, that a settled chain stays
    /// below, simulation m/s (default 0.02).
    pub settle_speed: f64,
    /// Distance a settled chain's cell centres stay within over the settle window, after the
    /// best rigid motion of the chain, simulation m (default 0.02, 1 % of the cell radius).
    pub settle_distance: f64,
    /// A cheaper setting to fold to rest at first (default none: fold from the straight chain at
    /// this configuration's own setting). With it, the chain folds from straight at that
    /// setting until settled, and its rest state, each membrane resampled to `membrane_bodies`,
    /// is then released at this configuration's own setting until settled again: the rest state
    /// the dynamics from straight choose (its basin), refined, in about half the steps at this
    /// setting (docs/experiments/2026-12-coarse-start.md). Needs `until_settled`; each stage takes
    /// at most `max_steps`.
    pub coarse_start: Option<SimSetting>,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            model: Model::Paper,
            hardware: None,
            membrane_bodies: REFERENCE_MEMBRANE_BODIES,
            cell_radius: 2.0,
            hardware_cell_diameter_m: 0.055,
            body_density: 5.0,
            dt: 1.0 / 60.0,
            substeps: 4,
            solver_iterations: 1,
            pgs_iterations: 32,
            constraint_passes: 4,
            fold_steps: 2000,
            measure_steps: 200,
            until_settled: false,
            max_steps: 20000,
            interaction_radius: 0.5,
            connector_clamp_diameters: 1.43,
            same_poles_repel: true,
            drag_rate: 0.05,
            relative_damping_rate: 5.0,
            pivot_damping_rate: 2.0,
            contact_tolerance_body_radii: 0.5,
            settle_window_steps: 400,
            settle_speed: 0.02,
            settle_distance: 0.02,
            coarse_start: None,
        }
    }
}

impl Serialize for SimConfig {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        SimConfig::serialize(self, serializer)
    }
}

impl<'de> Deserialize<'de> for SimConfig {
    /// The fields given, on the defaults of the `model` given ([`SimConfig::for_model`]).
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(deserializer)?;
        SimConfig::from_value(value).map_err(de::Error::custom)
    }
}

impl SimConfig {
    /// The hardware twin's defaults: 48 membrane bodies, whose discs are the 3.5 mm wall (48
    /// discs of a ring of radius 25.75 mm are 3.37 mm across); SI units; steps of 1/480 s in 16
    /// substeps, at which the stiffest triple's fold has converged to 0.3 deg (the magnets'
    /// steep force at contact and the stiff rings need them); no drag or pivot damping, which
    /// the ground's friction takes the place of; settle bounds of 1 % of the cell radius per
    /// second and 1 % of it; contact counted within 0.42 mm, the paper model's tolerance at the
    /// hardware's scale.
    pub fn hardware_twin() -> Self {
        Self {
            model: Model::Hardware,
            hardware: Some(HardwareConfig::default()),
            membrane_bodies: 48,
            cell_radius: 0.02575,
            dt: 1.0 / 480.0,
            substeps: 16,
            contact_tolerance_body_radii: 0.25,
            interaction_radius: 0.015,
            drag_rate: 0.0,
            relative_damping_rate: 50.0,
            pivot_damping_rate: 0.0,
            settle_speed: 2.5e-4,
            settle_distance: 2.5e-4,
            ..Self::default()
        }
    }

    /// The defaults of `model`'s chains.
    pub fn for_model(model: Model) -> Self {
        match model {
            Model::Paper => Self::default(),
            Model::Hardware => Self::hardware_twin(),
        }
    }

    /// This configuration for `model`'s cells: unchanged when it is `model`'s, else `model`'s
    /// defaults with this one's protocol (`until_settled`, `max_steps`). What `--model` (and
    /// Python's `model=`) does to a design's `sim`.
    pub fn with_model(&self, model: Model) -> Self {
        if self.model == model {
            return self.clone();
        }
        SimConfig {
            until_settled: self.until_settled,
            max_steps: self.max_steps,
            ..SimConfig::for_model(model)
        }
    }

    /// Reads a configuration from JSON: the fields given on the defaults of its `model`.
    fn from_value(value: serde_json::Value) -> Result<Self, serde_json::Error> {
        let serde_json::Value::Object(given) = value else {
            return SimConfig::deserialize(value);
        };
        let model = match given.get("model") {
            Some(m) => Model::deserialize(m)?,
            None => Model::Paper,
        };
        let serde_json::Value::Object(mut fields) = serde_json::to_value(Self::for_model(model))?
        else {
            unreachable!("a configuration serializes to an object")
        };
        fields.extend(given);
        let mut cfg = SimConfig::deserialize(serde_json::Value::Object(fields))?;
        if cfg.model == Model::Hardware && cfg.hardware.is_none() {
            cfg.hardware = Some(HardwareConfig::default());
        }
        Ok(cfg)
    }

    /// The twin's parameters, for a configuration of the hardware model.
    pub fn hardware_parameters(&self) -> Option<&HardwareConfig> {
        match self.model {
            Model::Paper => None,
            Model::Hardware => self.hardware.as_ref(),
        }
    }

    /// Radius of one membrane body, chosen so that hinged neighbours just touch, simulation m.
    pub fn body_radius(&self) -> f64 {
        self.cell_radius * (std::f64::consts::PI / self.membrane_bodies as f64).sin()
    }

    /// Radius of a cell's outer edge (ring of body centres plus one body), simulation m.
    pub fn cell_outer_radius(&self) -> f64 {
        self.cell_radius + self.body_radius()
    }

    /// Distance between neighbouring cell centres in the straight chain, simulation m: the cells'
    /// outer radii touch, or for the twin stand the link's gap apart
    /// ([`HardwareConfig::pivot_gap_mm`]).
    pub fn rest_pitch(&self) -> f64 {
        match self.hardware_parameters() {
            None => 2.0 * self.cell_outer_radius(),
            Some(hw) => 2.0 * self.cell_outer_radius() + 1e-3 * hw.pivot_gap_mm,
        }
    }

    /// Per-body forces (pressure, connectors) are scaled by this so that a cell's softness and a
    /// quadrant's total magnetic pull do not depend on the membrane resolution.
    pub fn resolution_scale(&self) -> f64 {
        REFERENCE_MEMBRANE_BODIES as f64 / self.membrane_bodies as f64
    }

    /// Duration of one substep, s.
    pub fn substep_dt(&self) -> f64 {
        self.dt / self.substeps as f64
    }

    /// Checks that every parameter is usable; the message names the field, the value and the
    /// bound. The upper bounds keep a run's memory and time bounded.
    pub fn validate(&self) -> Result<(), SimError> {
        self.problem().map_err(SimError::InvalidConfig)
    }

    /// What makes the configuration unusable ([`Self::validate`]), if anything.
    fn problem(&self) -> Result<(), String> {
        /// Most membrane bodies per cell: four times the paper's resolution.
        const MAX_MEMBRANE_BODIES: usize = 400;
        /// Most solver and PGS iterations, and constraint passes, per substep: eight times the
        /// default PGS iterations.
        const MAX_ITERATIONS: usize = 256;
        /// Most steps of one run, folding and measuring (at most `max_steps` with
        /// `until_settled`): 500 times the paper's protocol, 4.6 simulated hours.
        const MAX_RUN_STEPS: usize = 1_000_000;
        /// Shortest fold of the fixed protocol, simulated s (60 steps at the default `dt`): a
        /// chain's kinetic energy peaks at its release snap, within 0.17 s (measured on chains
        /// of 2 to 6 cells, 0.3 to 5 N, `dt` 1/60 to 1/6000 s). A fold that ends before its
        /// peak is too short to measure: the measurement takes energy growing above the fold's
        /// peak for instability, and could not tell a sound chain from an unstable one.
        const MIN_FOLD_S: f64 = 1.0;
        self.validate_model()?;
        let n = self.membrane_bodies;
        if n < 16 || n % 4 != 0 || n > MAX_MEMBRANE_BODIES {
            return Err(format!(
                "membrane_bodies must be a multiple of 4 from 16 to {MAX_MEMBRANE_BODIES}, got {n}"
            ));
        }
        let positive = [
            ("cell_radius", self.cell_radius),
            ("hardware_cell_diameter_m", self.hardware_cell_diameter_m),
            ("body_density", self.body_density),
            ("dt", self.dt),
            ("interaction_radius", self.interaction_radius),
            ("connector_clamp_diameters", self.connector_clamp_diameters),
            (
                "contact_tolerance_body_radii",
                self.contact_tolerance_body_radii,
            ),
            ("settle_speed", self.settle_speed),
            ("settle_distance", self.settle_distance),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{name} must be a positive number, got {value:?}"));
            }
        }
        if self.dt < MIN_DT_S {
            return Err(format!(
                "dt must be at least {MIN_DT_S:e} s (a fold of at least {MIN_FOLD_S} s must fit well within the {MAX_RUN_STEPS} steps a run may take), got {:?}",
                self.dt
            ));
        }
        if self.contact_tolerance_body_radii > MAX_CONTACT_TOLERANCE_BODY_RADII {
            return Err(format!(
                "contact_tolerance_body_radii must be at most {MAX_CONTACT_TOLERANCE_BODY_RADII:?}, got {:?}: a wider gap counts membrane that does not touch as contact",
                self.contact_tolerance_body_radii
            ));
        }
        for (name, value) in [
            ("drag_rate", self.drag_rate),
            ("relative_damping_rate", self.relative_damping_rate),
            ("pivot_damping_rate", self.pivot_damping_rate),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!(
                    "{name} must be a non-negative number, got {value:?}"
                ));
            }
        }
        for (name, value) in [
            ("substeps", self.substeps),
            ("solver_iterations", self.solver_iterations),
            ("pgs_iterations", self.pgs_iterations),
            ("constraint_passes", self.constraint_passes),
            ("measure_steps", self.measure_steps),
            ("settle_window_steps", self.settle_window_steps),
        ] {
            if value == 0 {
                return Err(format!("{name} must be at least 1"));
            }
        }
        for (name, value, limit) in [
            ("substeps", self.substeps, MAX_SUBSTEPS),
            ("solver_iterations", self.solver_iterations, MAX_ITERATIONS),
            ("pgs_iterations", self.pgs_iterations, MAX_ITERATIONS),
            ("constraint_passes", self.constraint_passes, MAX_ITERATIONS),
            ("max_steps", self.max_steps, MAX_RUN_STEPS),
            (
                "settle_window_steps",
                self.settle_window_steps,
                MAX_RUN_STEPS,
            ),
            (
                "fold_steps + measure_steps",
                self.fold_steps.saturating_add(self.measure_steps),
                MAX_RUN_STEPS,
            ),
        ] {
            if value > limit {
                return Err(format!("{name} must be at most {limit}, got {value}"));
            }
        }
        // The fewest steps that last MIN_FOLD_S, so that the number printed is accepted.
        let mut min_fold_steps = (MIN_FOLD_S / self.dt).ceil().min(MAX_RUN_STEPS as f64) as usize;
        while (min_fold_steps as f64) * self.dt < MIN_FOLD_S && min_fold_steps < MAX_RUN_STEPS {
            min_fold_steps += 1;
        }
        if !self.until_settled && self.fold_steps < min_fold_steps {
            return Err(format!(
                "fold_steps must be at least {min_fold_steps} ({MIN_FOLD_S} s at dt = {:?} s), got {}: a shorter fold ends while the chain is still gathering speed, too early to measure",
                self.dt, self.fold_steps
            ));
        }
        if self.interaction_radius > 2.0 * self.cell_radius {
            return Err(format!(
                "interaction_radius must be at most the cell diameter ({:?} m), got {:?}",
                2.0 * self.cell_radius,
                self.interaction_radius
            ));
        }
        let shortest_settled_run = self.settle_window_steps + self.measure_steps;
        if self.until_settled && self.max_steps < shortest_settled_run {
            return Err(format!(
                "max_steps ({}) must be at least settle_window_steps + measure_steps ({shortest_settled_run}) with until_settled",
                self.max_steps
            ));
        }
        self.validate_coarse_start()
    }

    /// The work of one step of a chain of `cells` cells ([`MAX_STEP_WORK`]).
    pub fn step_work(&self, cells: usize) -> usize {
        let iterations = self
            .constraint_passes
            .max(self.solver_iterations.saturating_mul(self.pgs_iterations));
        cells
            .saturating_mul(self.membrane_bodies)
            .saturating_mul(self.substeps)
            .saturating_mul(iterations)
    }

    /// Checks that a chain of `cells` cells can be stepped at this configuration within
    /// [`MAX_STEP_WORK`]; the message names the factors.
    pub fn validate_step_work(&self, cells: usize) -> Result<(), SimError> {
        let work = self.step_work(cells);
        if work > MAX_STEP_WORK {
            return Err(SimError::InvalidConfig(format!(
                "one step would take {work} body iterations ({cells} cells x {} membrane_bodies x {} substeps x {} iterations), more than the {MAX_STEP_WORK} a step may take: use fewer cells, bodies, substeps or iterations",
                self.membrane_bodies,
                self.substeps,
                self.constraint_passes
                    .max(self.solver_iterations.saturating_mul(self.pgs_iterations))
            )));
        }
        Ok(())
    }

    /// The hardware parameters belong to the hardware model, and must be usable.
    fn validate_model(&self) -> Result<(), String> {
        match (self.model, &self.hardware) {
            (Model::Paper, Some(_)) => Err(
                "hardware parameters are given for the paper model: set \"model\": \"hardware\""
                    .into(),
            ),
            (Model::Hardware, None) => Err("the hardware model needs its parameters".into()),
            (Model::Hardware, Some(hw)) => hw.validate(),
            (Model::Paper, None) => Ok(()),
        }
    }

    /// The coarse start must be a setting of its own that this configuration can run.
    fn validate_coarse_start(&self) -> Result<(), String> {
        let Some(coarse) = self.coarse_start else {
            return Ok(());
        };
        if !self.until_settled {
            return Err(
                "coarse_start needs until_settled: it continues from the rest state of a fold to rest"
                    .into(),
            );
        }
        coarse
            .apply(self)
            .problem()
            .map_err(|e| format!("coarse_start: {e}"))
    }
}
