//! What a fold watches while it runs: the settle criterion, step by step, and the running sums
//! of the measurement window that become its [`FoldOutcome`].
use super::chain::{ChainModel, Vec2};
use super::measure;
use super::protocol::{FoldOutcome, SettlingSample};
use super::SimConfig;

/// The settle criterion, step by step, over consecutive windows of `settle_window_steps`: a
/// window is calm when, the chain's rigid motion taken out, every cell centre stayed slower than
/// `settle_speed` and within `settle_distance` of where it was at the window start. A step that
/// is not calm starts a new window there.
pub(super) struct SettleTracker {
    /// Cell centres at the start of the current window.
    anchor: Vec<Vec2>,
    /// Calm steps so far in the current window.
    calm_steps: usize,
    /// The last complete window was calm, and so far the current one is.
    pub(super) settled: bool,
}

impl SettleTracker {
    /// The chain starts at rest in its initial configuration.
    pub(super) fn new(model: &ChainModel) -> Self {
        Self {
            anchor: measure::cell_centres(model, &model.initial_positions()),
            calm_steps: 0,
            settled: false,
        }
    }

    pub(super) fn observe(&mut self, cfg: &SimConfig, centres: Vec<Vec2>, max_shape_speed: f64) {
        let calm = max_shape_speed < cfg.settle_speed
            && measure::max_shape_change(&self.anchor, &centres) <= cfg.settle_distance;
        if !calm {
            self.settled = false;
            self.start_window(centres);
            return;
        }
        self.calm_steps += 1;
        if self.calm_steps == cfg.settle_window_steps {
            // Each window is measured from its own start: a chain creeping by just under the
            // bound per window stays settled, instead of adding up past the bound over a long
            // calm stretch (as in the measurement window after an early stop).
            self.settled = true;
            self.start_window(centres);
        }
    }

    fn start_window(&mut self, centres: Vec<Vec2>) {
        self.anchor = centres;
        self.calm_steps = 0;
    }
}

/// Running sums of the measurements over the measurement window.
pub(super) struct Window {
    samples: usize,
    centres: Vec<Vec2>,
    contact: Vec<f64>,
    area: Vec<f64>,
}

impl Window {
    pub(super) fn new(model: &ChainModel) -> Self {
        let cells = model.num_cells();
        Self {
            samples: 0,
            centres: vec![Vec2::zeros(); cells],
            contact: vec![0.0; cells.saturating_sub(1)],
            area: vec![0.0; cells],
        }
    }

    pub(super) fn add(&mut self, model: &ChainModel, positions: &[Vec2]) {
        self.samples += 1;
        add_into(&mut self.centres, measure::cell_centres(model, positions));
        add_into(
            &mut self.contact,
            measure::contact_fractions(model, positions),
        );
        add_into(&mut self.area, measure::area_ratios(model, positions));
    }

    pub(super) fn finish(
        self,
        final_positions: Vec<Vec2>,
        settled: bool,
        steps: usize,
        peak_kinetic_energy_j: f64,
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
            coarse_start_steps: 0,
            peak_kinetic_energy_j,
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
