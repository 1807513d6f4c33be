//! A simulator setting, as benchmarks measure it and the design chooses it: the integrator, the
//! membrane resolution and the substeps; every other parameter comes from a `SimConfig`.
use serde::{Deserialize, Serialize};

use super::{Backend, SimConfig};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSetting {
    pub backend: Backend,
    /// Membrane bodies per cell.
    pub membrane_bodies: usize,
    /// Substeps per step.
    pub substeps: usize,
}

impl SimSetting {
    /// `backend` at the resolution and substeps of `sim`.
    pub fn of(backend: Backend, sim: &SimConfig) -> Self {
        Self {
            backend,
            membrane_bodies: sim.membrane_bodies,
            substeps: sim.substeps,
        }
    }

    /// `sim` with this setting's resolution and substeps, folded at this setting alone (no
    /// [`SimConfig::coarse_start`]).
    pub fn apply(&self, sim: &SimConfig) -> SimConfig {
        SimConfig {
            membrane_bodies: self.membrane_bodies,
            substeps: self.substeps,
            coarse_start: None,
            ..sim.clone()
        }
    }

    /// "fast backend, N = 64, 2 substeps".
    pub fn describe(&self) -> String {
        let plural = if self.substeps == 1 { "" } else { "s" };
        format!(
            "{} backend, N = {}, {} substep{plural}",
            self.backend.name(),
            self.membrane_bodies,
            self.substeps
        )
    }

    /// How `sim` folds on `backend`: "fast backend, N = 100, 4 substeps", and with a coarse start
    /// ", from the rest state of fast backend, N = 64, 1 substep".
    pub fn describe_run(backend: Backend, sim: &SimConfig) -> String {
        let own = Self::of(backend, sim).describe();
        match sim.coarse_start {
            Some(coarse) => format!("{own}, from the rest state of {}", coarse.describe()),
            None => own,
        }
    }

    /// "fast N=64 sub=2", for tables.
    pub fn label(&self) -> String {
        format!(
            "{} N={} sub={}",
            self.backend.name(),
            self.membrane_bodies,
            self.substeps
        )
    }
}
