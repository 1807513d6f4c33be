//! The paper's simulation protocol (Supp. 1.3): release the straight chain, fold for a number of
//! steps, then average the measurements over a window; with stability checks at every step.
use serde::{Deserialize, Serialize};

use super::chain::{ChainModel, Vec2};
use super::measure;
use super::{Backend, SimError};

/// Kinetic energy and speed at one step, to show how the chain settles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettlingSample {
    pub step: usize,
    /// Translational kinetic energy of all membrane bodies, J.
    pub kinetic_energy_j: f64,
    /// Largest membrane body speed, simulation m/s.
    pub max_speed: f64,
    /// Largest cell centre speed, simulation m/s: what decides whether the chain has settled,
    /// since single membrane bodies keep a small contact jitter.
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
    /// Whether every cell centre stayed slower than `settle_speed` over the measurement window.
    pub settled: bool,
    /// Steps simulated.
    pub steps: usize,
    /// Kinetic energy and max speed every [`SETTLING_SAMPLE_EVERY`] steps.
    pub settling: Vec<SettlingSample>,
    /// Membrane body positions at the last step, simulation m.
    #[serde(skip)]
    pub final_positions: Vec<Vec2>,
}

/// Steps between two settling samples.
pub const SETTLING_SAMPLE_EVERY: usize = 10;

/// Area ratios outside this band mean a collapsed or burst cell.
const AREA_RATIO_BAND: (f64, f64) = (0.5, 1.5);

/// Kinetic energy below this, J, is rounding noise (a lone cell at rest carries about 1e-25 J):
/// it never counts as energy growing after the fold.
const KINETIC_ENERGY_FLOOR_J: f64 = 1e-12;

/// Runs the protocol on `backend`: `fold_steps` steps (more with `until_settled`, until the max
/// body speed has stayed below `settle_speed` for a whole measurement window), then
/// `measure_steps` steps of measurement. `observer` sees the body positions after every step.
pub fn fold(
    model: &ChainModel,
    backend: Backend,
    observer: &mut dyn FnMut(usize, &[Vec2]),
) -> Result<FoldOutcome, SimError> {
    let cfg = &model.cfg;
    let mut sim = backend.start(model);
    let mut settling = Vec::new();
    let mut peak_energy = 0.0_f64;
    let mut calm_steps = 0;
    let mut step = 0;
    let mut run_step =
        |step: usize, sim: &mut Box<dyn super::ForwardSim + '_>| -> Result<(f64, f64), SimError> {
            sim.step();
            let (positions, velocities) = (sim.positions(), sim.velocities());
            check_stability(model, step, positions, velocities)?;
            let (ke, vmax) = measure::kinetic_energy_and_max_speed(model, velocities);
            let cell_speed = measure::max_cell_speed(model, velocities);
            if step % SETTLING_SAMPLE_EVERY == 0 {
                settling.push(SettlingSample {
                    step,
                    kinetic_energy_j: ke,
                    max_speed: vmax,
                    max_cell_speed: cell_speed,
                });
            }
            observer(step, positions);
            Ok((ke, cell_speed))
        };
    let fold_limit = if cfg.until_settled {
        cfg.max_steps
            .saturating_sub(cfg.measure_steps)
            .max(cfg.fold_steps)
    } else {
        cfg.fold_steps
    };
    while step < fold_limit && (step < cfg.fold_steps || calm_steps < cfg.measure_steps) {
        step += 1;
        let (ke, vmax) = run_step(step, &mut sim)?;
        calm_steps = if vmax < cfg.settle_speed {
            calm_steps + 1
        } else {
            0
        };
        peak_energy = peak_energy.max(ke);
    }
    let mut window = Window::new(model);
    let mut window_max_speed = 0.0_f64;
    for _ in 0..cfg.measure_steps {
        step += 1;
        let (ke, vmax) = run_step(step, &mut sim)?;
        if ke > peak_energy && ke > KINETIC_ENERGY_FLOOR_J {
            return Err(SimError::Unstable {
                step,
                cell: fastest_cell(model, sim.velocities()),
                reason: format!("kinetic energy {ke:.3e} J grew above its peak while folding ({peak_energy:.3e} J)"),
            });
        }
        window_max_speed = window_max_speed.max(vmax);
        window.add(model, sim.positions());
    }
    Ok(window.finish(
        sim.positions().to_vec(),
        window_max_speed < cfg.settle_speed,
        step,
        settling,
    ))
}

/// Stops a run that has gone wrong, naming the cell: non-finite state, a body that moves more than
/// its radius in one substep, a torn hinge, or a collapsed or burst cell.
pub(crate) fn check_stability(
    model: &ChainModel,
    step: usize,
    positions: &[Vec2],
    velocities: &[Vec2],
) -> Result<(), SimError> {
    let unstable = |cell: usize, reason: String| Err(SimError::Unstable { step, cell, reason });
    if let Some(b) = (0..positions.len()).find(|&b| {
        !(positions[b].iter().all(|x| x.is_finite()) && velocities[b].iter().all(|x| x.is_finite()))
    }) {
        return unstable(
            b / model.n,
            "a membrane body's position or velocity is not a number".into(),
        );
    }
    let step_limit = model.body_radius / model.cfg.substep_dt();
    if let Some(b) = (0..velocities.len()).find(|&b| velocities[b].norm() > step_limit) {
        return unstable(
            b / model.n,
            format!(
                "a membrane body moves faster ({:.3} m/s) than one body radius per substep",
                velocities[b].norm()
            ),
        );
    }
    let (gap, cell) = measure::widest_hinge_gap(model, positions);
    if gap > model.body_radius {
        return unstable(
            cell,
            format!(
                "a hinge is torn open by {gap:.4} m, more than a body radius ({:.4} m)",
                model.body_radius
            ),
        );
    }
    for (cell, ratio) in measure::area_ratios(model, positions)
        .into_iter()
        .enumerate()
    {
        if !(AREA_RATIO_BAND.0..=AREA_RATIO_BAND.1).contains(&ratio) {
            return unstable(
                cell,
                format!(
                    "area ratio {ratio:.3} is outside [{}, {}]",
                    AREA_RATIO_BAND.0, AREA_RATIO_BAND.1
                ),
            );
        }
    }
    Ok(())
}

fn fastest_cell(model: &ChainModel, velocities: &[Vec2]) -> usize {
    let fastest = (0..velocities.len())
        .max_by(|&a, &b| velocities[a].norm().total_cmp(&velocities[b].norm()));
    fastest.unwrap_or(0) / model.n
}

/// Running sums of the measurements over the measurement window.
struct Window {
    samples: usize,
    centres: Vec<Vec2>,
    contact: Vec<f64>,
    area: Vec<f64>,
}

impl Window {
    fn new(model: &ChainModel) -> Self {
        let cells = model.num_cells();
        Self {
            samples: 0,
            centres: vec![Vec2::zeros(); cells],
            contact: vec![0.0; cells.saturating_sub(1)],
            area: vec![0.0; cells],
        }
    }

    fn add(&mut self, model: &ChainModel, positions: &[Vec2]) {
        self.samples += 1;
        add_into(&mut self.centres, measure::cell_centres(model, positions));
        add_into(
            &mut self.contact,
            measure::contact_fractions(model, positions),
        );
        add_into(&mut self.area, measure::area_ratios(model, positions));
    }

    fn finish(
        self,
        final_positions: Vec<Vec2>,
        settled: bool,
        steps: usize,
        settling: Vec<SettlingSample>,
    ) -> FoldOutcome {
        let k = self.samples.max(1) as f64;
        let centres: Vec<Vec2> = self.centres.iter().map(|c| c / k).collect();
        FoldOutcome {
            centers: centres.iter().map(|c| [c.x, c.y]).collect(),
            contact_fraction: self.contact.iter().map(|c| c / k).collect(),
            alpha_deg: measure::alpha_deg(&centres),
            turning_deg: measure::turning_deg(&centres),
            area_ratio: self.area.iter().map(|a| a / k).collect(),
            settled,
            steps,
            settling,
            final_positions,
        }
    }
}

fn add_into<T: std::ops::AddAssign + Copy>(sum: &mut [T], values: Vec<T>) {
    for (s, v) in sum.iter_mut().zip(values) {
        *s += v;
    }
}
