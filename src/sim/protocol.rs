//! The paper's simulation protocol (Supp. 1.3): release the straight chain, fold for a number of
//! steps, then average the measurements over a window; with stability checks at every step.
use std::borrow::Cow;
use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use super::chain::{resample_membranes, ChainModel, Vec2};
use super::hardware::HardwareCell;
use super::measure;
use super::safe::SafeSettings;
use super::sequence::{Cell, Sequence};
use super::settling::{SettleTracker, Window};
use super::stability::{check_stability, fastest_cell};
use super::{Backend, ForwardSim, SimError, SimSetting};

/// What the protocol's stages tell their observer after every step: the step and the body
/// positions, given as [`StepPositions`] so that an observer that looks at few steps (frames of
/// an animation) does not pay for resampling a coarse start's every step.
type StepObserver<'a> = dyn FnMut(usize, &StepPositions) -> ControlFlow<()> + 'a;

/// The body positions after a step, at the resolution of the fold being run: a coarse start's
/// membranes are resampled to it only when asked for.
struct StepPositions<'a> {
    positions: &'a [Vec2],
    /// Membrane bodies per cell of `positions`, and of the fold's model.
    resample: Option<(usize, usize)>,
}

impl StepPositions<'_> {
    fn get(&self) -> Cow<'_, [Vec2]> {
        match self.resample {
            None => Cow::Borrowed(self.positions),
            Some((from, to)) => Cow::Owned(resample_membranes(self.positions, from, to)),
        }
    }
}

/// Kinetic energy and speed at one step, to show how the chain settles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettlingSample {
    pub step: usize,
    /// Translational kinetic energy of all membrane bodies, J.
    pub kinetic_energy_j: f64,
    /// Largest membrane body speed, simulation m/s.
    pub max_speed: f64,
    /// Largest cell centre speed, simulation m/s (a whole chain turning counts too; the settle
    /// criterion takes that out). Cell centres, not bodies, since single membrane bodies keep a
    /// small contact jitter.
    pub max_cell_speed: f64,
}

/// What a fold produced: measurements averaged over the measurement window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FoldOutcome {
    /// Cell centres, simulation m.
    pub centers: Vec<[f64; 2]>,
    /// Contact fraction per joint (1.0 = a full quarter circumference in contact).
    pub contact_fraction: Vec<f64>,
    /// Angle alpha per interior cell, degrees (180 = straight).
    pub alpha_deg: Vec<f64>,
    /// Signed turning angle per interior cell, degrees (positive = left turn).
    pub turning_deg: Vec<f64>,
    /// Area ratio V / V_init per cell.
    pub area_ratio: Vec<f64>,
    /// Whether the chain had settled at the end of the run: in its last complete window of
    /// `settle_window_steps` steps, and since, no cell centre moved, rigid motion taken out,
    /// faster than `settle_speed` or farther than `settle_distance` from where it was at the
    /// window start. With `until_settled`, false means `max_steps` ran out first.
    pub settled: bool,
    /// Steps simulated, folding and measuring (with a coarse start, its steps too).
    pub steps: usize,
    /// Steps of these taken at the coarse start's setting
    /// ([`SimConfig::coarse_start`](super::SimConfig::coarse_start); 0 without one).
    #[serde(default)]
    pub coarse_start_steps: usize,
    /// Largest kinetic energy of the membrane bodies while folding, J.
    #[serde(default)]
    pub peak_kinetic_energy_j: f64,
    /// Kinetic energy and max speed every [`SETTLING_SAMPLE_EVERY`] steps.
    pub settling: Vec<SettlingSample>,
    /// Membrane body positions at the last step, simulation m.
    #[serde(skip)]
    pub final_positions: Vec<Vec2>,
}

/// What a fold of a sequence records (`softfold simulate --out`, the web app's fold): the
/// measurements, the inputs and every parameter.
#[derive(Serialize)]
pub struct FoldReport<'a> {
    pub softfold_version: &'static str,
    /// The simulation has no random input; recorded so every output file names its seed.
    pub seed: Option<u64>,
    pub backend: Backend,
    pub sequence: &'a Sequence,
    /// Present when the given settings went unstable and the run was repeated with more substeps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safe_settings: Option<SafeSettings>,
    /// The cells as simulated, with the pressure constant each softness maps to.
    pub resolved_cells: &'a [Cell],
    /// The hardware twin's cells as fabricated: each ring's bending stiffness, mass and PDMS
    /// ring (absent for the paper's model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hardware_cells: Option<Vec<HardwareCell>>,
    /// Units of the lengths and speeds below: the paper model's simulation metres (cell radius
    /// 2), or for the twin SI metres at the hardware's scale (absent for the paper's model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_unit: Option<&'static str>,
    #[serde(flatten)]
    pub outcome: &'a FoldOutcome,
    pub wall_s: f64,
}

impl<'a> FoldReport<'a> {
    /// The report of `outcome`, folded from `sequence` (its cells resolved as `resolved_cells`)
    /// on `backend` in `wall_s` seconds, with this softfold's version and no seed.
    pub fn new(
        backend: Backend,
        sequence: &'a Sequence,
        safe_settings: Option<SafeSettings>,
        resolved_cells: &'a [Cell],
        outcome: &'a FoldOutcome,
        wall_s: f64,
    ) -> Self {
        Self {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: None,
            backend,
            sequence,
            safe_settings,
            resolved_cells,
            hardware_cells: sequence.sim.hardware_parameters().map(|hw| {
                resolved_cells
                    .iter()
                    .map(|c| hw.cell(c.softness_m_per_n, &sequence.sim))
                    .collect()
            }),
            length_unit: sequence
                .sim
                .hardware_parameters()
                .map(|_| "m (SI, the fabricated cells' scale)"),
            outcome,
            wall_s,
        }
    }
}

/// Steps between two settling samples.
pub const SETTLING_SAMPLE_EVERY: usize = 10;

/// Runs [`fold`], keeping the body positions at the start and after every `frame_every`-th step
/// for an animation (only the start when `frame_every` is `None`); `on_step` sees every step's
/// number, and stops the fold with [`SimError::Cancelled`] when it breaks.
pub fn fold_with_frames(
    model: &ChainModel,
    backend: Backend,
    frame_every: Option<usize>,
    on_step: &mut dyn FnMut(usize) -> ControlFlow<()>,
) -> Result<(FoldOutcome, Vec<Vec<Vec2>>), SimError> {
    let mut frames = vec![model.initial_positions()];
    let outcome = fold_observed(
        model,
        backend,
        &mut frame_recorder(&mut frames, frame_every, on_step),
    )?;
    Ok((outcome, frames))
}

/// Runs [`continue_fold`] from `coarse` and the frames [`fold_with_frames`] kept of it, every
/// `frame_every`-th step: the frames are those `fold_with_frames` keeps of a fold with `coarse`'s
/// setting as its coarse start, membranes resampled to `model`'s resolution. `on_step` as in
/// [`fold_with_frames`].
pub fn continue_fold_with_frames(
    model: &ChainModel,
    backend: Backend,
    (coarse, coarse_frames): (&FoldOutcome, &[Vec<Vec2>]),
    frame_every: Option<usize>,
    on_step: &mut dyn FnMut(usize) -> ControlFlow<()>,
) -> Result<(FoldOutcome, Vec<Vec<Vec2>>), SimError> {
    let coarse_n = bodies_per_cell(coarse, model);
    let mut frames = vec![model.initial_positions()];
    frames.extend(
        coarse_frames
            .iter()
            .skip(1)
            .map(|f| resample_membranes(f, coarse_n, model.n)),
    );
    let outcome = continue_observed(
        model,
        backend,
        coarse,
        &mut frame_recorder(&mut frames, frame_every, on_step),
    )?;
    Ok((outcome, frames))
}

/// An observer that keeps the body positions of every `frame_every`-th step in `frames`.
fn frame_recorder<'a>(
    frames: &'a mut Vec<Vec<Vec2>>,
    frame_every: Option<usize>,
    on_step: &'a mut dyn FnMut(usize) -> ControlFlow<()>,
) -> impl FnMut(usize, &StepPositions) -> ControlFlow<()> + 'a {
    move |step, positions| {
        if frame_every.is_some_and(|every| step % every == 0) {
            frames.push(positions.get().into_owned());
        }
        on_step(step)
    }
}

/// Runs the protocol on `backend`: fold for `fold_steps` steps, or with `until_settled` until
/// the chain has settled (see
/// [`SimConfig::settle_window_steps`](super::SimConfig::settle_window_steps)) or only
/// `measure_steps` of `max_steps` are left, then measure over `measure_steps` steps; with
/// `until_settled`, a chain that moves again while being measured folds on. With a
/// [`SimConfig::coarse_start`](super::SimConfig::coarse_start), the chain first folds to rest at that setting and [`continue_fold`] goes on from there. `observer` sees
/// the body positions after every step (at this model's resolution in both stages).
pub fn fold(
    model: &ChainModel,
    backend: Backend,
    observer: &mut dyn FnMut(usize, &[Vec2]),
) -> Result<FoldOutcome, SimError> {
    fold_observed(model, backend, &mut |step, positions| {
        observer(step, &positions.get());
        ControlFlow::Continue(())
    })
}

/// [`fold`], stopped with [`SimError::Cancelled`] at the first step `observer` breaks at.
fn fold_observed(
    model: &ChainModel,
    backend: Backend,
    observer: &mut StepObserver,
) -> Result<FoldOutcome, SimError> {
    let Some(coarse) = model.cfg.coarse_start else {
        return fold_stage(model, backend, Stage::default(), observer);
    };
    let coarse_model = model.with_config(coarse.apply(&model.cfg))?;
    let first = fold_stage(
        &coarse_model,
        coarse.backend,
        Stage::default(),
        &mut |step, positions| {
            let resampled = StepPositions {
                positions: positions.positions,
                resample: Some((coarse_model.n, model.n)),
            };
            observer(step, &resampled)
        },
    )
    .map_err(|e| in_coarse_start(e, &coarse))?;
    continue_observed(model, backend, &first, observer)
}

/// Continues `coarse`, a fold to rest of the same chain at another setting, on `model` and
/// `backend`: its last body positions, each membrane resampled to `model`'s resolution, are
/// released at rest and folded until settled again. Steps and settling samples count on from
/// `coarse`'s; the measurement's instability check compares with the peak kinetic energy of
/// both stages.
pub fn continue_fold(
    model: &ChainModel,
    backend: Backend,
    coarse: &FoldOutcome,
    observer: &mut dyn FnMut(usize, &[Vec2]),
) -> Result<FoldOutcome, SimError> {
    continue_observed(model, backend, coarse, &mut |step, positions| {
        observer(step, &positions.get());
        ControlFlow::Continue(())
    })
}

/// [`continue_fold`], stopped with [`SimError::Cancelled`] at the first step `observer` breaks at.
fn continue_observed(
    model: &ChainModel,
    backend: Backend,
    coarse: &FoldOutcome,
    observer: &mut StepObserver,
) -> Result<FoldOutcome, SimError> {
    let start = resample_membranes(
        &coarse.final_positions,
        bodies_per_cell(coarse, model),
        model.n,
    );
    let model = model.clone().with_start_positions(start)?;
    let stage = Stage {
        first_step: coarse.steps,
        peak_energy: coarse.peak_kinetic_energy_j,
        settling: coarse.settling.clone(),
    };
    let mut outcome = fold_stage(&model, backend, stage, observer)?;
    outcome.coarse_start_steps = coarse.steps;
    Ok(outcome)
}

/// Membrane bodies per cell of `outcome`, a fold of `model`'s chain at any resolution.
fn bodies_per_cell(outcome: &FoldOutcome, model: &ChainModel) -> usize {
    outcome.final_positions.len() / model.num_cells().max(1)
}

/// A coarse start's instability, named as such: it happened at the coarse start's setting, not
/// at the model's own.
fn in_coarse_start(e: SimError, coarse: &SimSetting) -> SimError {
    match e {
        SimError::Unstable { step, cell, reason } => SimError::Unstable {
            step,
            cell,
            reason: format!("{reason} (in the coarse start, {})", coarse.describe()),
        },
        e => e,
    }
}

/// Where a stage of a fold starts: the steps, the peak kinetic energy (J) and the settling
/// samples of the stages before it.
#[derive(Default)]
struct Stage {
    first_step: usize,
    peak_energy: f64,
    settling: Vec<SettlingSample>,
}

/// One stage of [`fold`], on `model` as it is (its coarse start aside).
fn fold_stage(
    model: &ChainModel,
    backend: Backend,
    stage: Stage,
    observer: &mut StepObserver,
) -> Result<FoldOutcome, SimError> {
    let cfg = &model.cfg;
    let mut run = Run {
        model,
        sim: backend.start(model),
        first_step: stage.first_step,
        step: 0,
        settling: stage.settling,
        settle: SettleTracker::new(model),
        observer,
    };
    let (fold_limit, stop_when_settled) = if cfg.until_settled {
        (cfg.max_steps.saturating_sub(cfg.measure_steps), true)
    } else {
        (cfg.fold_steps, false)
    };
    let mut peak_energy = stage.peak_energy;
    let window = loop {
        while run.step < fold_limit && !(stop_when_settled && run.settle.settled) {
            peak_energy = peak_energy.max(run.advance()?);
        }
        let window = run.measure(peak_energy)?;
        // A chain that moved again while being measured (a slow swing paused at its turning
        // point) has not settled: fold on while steps are left.
        if !stop_when_settled || run.settle.settled || run.step >= fold_limit {
            break window;
        }
    };
    Ok(window.finish(
        run.sim.positions().to_vec(),
        run.settle.settled,
        run.fold_step(),
        peak_energy,
        run.settling,
    ))
}

/// Kinetic energy of the whole chain moving at `settle_speed`, J. Below it a chain is at rest by
/// the settle criterion and its energy only jitters (three cells without magnets: about 1e-8 J,
/// up and down), so it never counts as energy growing after the fold: a chain that hardly moves
/// can stop folding with a peak no higher than that jitter.
fn resting_energy_j(model: &ChainModel) -> f64 {
    0.5 * model.total_mass() * model.cfg.settle_speed.powi(2)
}

/// A fold in progress: the integrator and what is recorded at every step.
struct Run<'a> {
    model: &'a ChainModel,
    sim: Box<dyn ForwardSim + 'a>,
    /// Steps of the stages before this one.
    first_step: usize,
    /// Steps of this stage so far.
    step: usize,
    settling: Vec<SettlingSample>,
    settle: SettleTracker,
    observer: &'a mut StepObserver<'a>,
}

impl Run<'_> {
    /// Steps of the whole fold so far, the stages before this one included.
    fn fold_step(&self) -> usize {
        self.first_step + self.step
    }

    /// One step: integrate, check stability, record, and stop if the observer says so; returns
    /// the kinetic energy, J.
    fn advance(&mut self) -> Result<f64, SimError> {
        self.step += 1;
        let step = self.fold_step();
        self.sim.step();
        let (positions, velocities) = (self.sim.positions(), self.sim.velocities());
        check_stability(self.model, step, positions, velocities)?;
        let (ke, vmax) = measure::kinetic_energy_and_max_speed(self.model, velocities);
        let centres = measure::cell_centres(self.model, positions);
        let centre_velocities = measure::cell_centres(self.model, velocities);
        let cell_speed = centre_velocities
            .iter()
            .map(|v| v.norm())
            .fold(0.0, f64::max);
        let shape_speed = measure::max_shape_speed(&centres, &centre_velocities);
        self.settle.observe(&self.model.cfg, centres, shape_speed);
        if step % SETTLING_SAMPLE_EVERY == 0 {
            self.settling.push(SettlingSample {
                step,
                kinetic_energy_j: ke,
                max_speed: vmax,
                max_cell_speed: cell_speed,
            });
        }
        let positions = StepPositions {
            positions,
            resample: None,
        };
        match (self.observer)(step, &positions) {
            ControlFlow::Continue(()) => Ok(ke),
            ControlFlow::Break(()) => Err(SimError::Cancelled { step }),
        }
    }

    /// `measure_steps` steps of measurement; energy growing above its peak while folding,
    /// `peak_energy` J, means the run has gone unstable.
    fn measure(&mut self, peak_energy: f64) -> Result<Window, SimError> {
        let mut window = Window::new(self.model);
        for _ in 0..self.model.cfg.measure_steps {
            let ke = self.advance()?;
            if ke > peak_energy && ke > resting_energy_j(self.model) {
                return Err(SimError::Unstable {
                    step: self.fold_step(),
                    cell: fastest_cell(self.model, self.sim.velocities()),
                    reason: format!("kinetic energy {ke:.3e} J grew above its peak while folding ({peak_energy:.3e} J)"),
                });
            }
            window.add(self.model, self.sim.positions());
        }
        Ok(window)
    }
}
