//! Forward simulator: chains of soft cells fold from the straight configuration (paper, Supp. 1).
//!
//! [`ChainModel`] holds the model shared by all backends (geometry, pressure, connectors,
//! damping); a [`ForwardSim`] backend integrates it; [`fold`] runs the paper's protocol on any
//! backend and measures the result; [`with_safe_settings`] repeats an unstable fold with more
//! substeps.
mod banded;
pub mod bending;
pub mod cell;
pub mod chain;
pub mod config;
pub mod constraints;
mod damping;
pub mod deflection;
pub mod equilibrium;
pub mod friction;
pub mod hardware;
pub mod measure;
pub mod model;
pub mod neighbours;
pub mod protocol;
pub mod rapier_backend;
pub mod run;
pub mod safe;
pub mod sequence;
pub mod setting;
mod settling;
pub mod spread;
mod stability;
pub mod twin;
pub mod xpbd_backend;

pub use cell::{CellType, FoldDirection, Pole, QuadrantPoles, SoftnessPreset};
pub use chain::{ChainModel, Vec2};
pub use config::{
    SimConfig, MAX_CONTACT_TOLERANCE_BODY_RADII, MAX_STEP_WORK, MAX_SUBSTEPS, MIN_DT_S,
};
pub use hardware::HardwareConfig;
pub use model::Model;
pub use protocol::{
    continue_fold, continue_fold_with_frames, fold, fold_with_frames, FoldOutcome, FoldReport,
    SettlingSample,
};
pub use safe::{with_safe_settings, SafeRun, SafeSettings, MAX_RETRY_SUBSTEPS};
pub use sequence::{
    Cell, CellSpec, Sequence, Softness, DEFAULT_MAGNET_FORCE_N, MAX_CELLS, MAX_MAGNET_FORCE_N,
};
pub use setting::SimSetting;
pub use spread::HardwareSpread;

use serde::{Deserialize, Serialize};

/// Errors of the forward simulator; each message is one line naming the problem.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("invalid sequence: {0}")]
    InvalidSequence(String),
    #[error("invalid simulation parameters: {0}")]
    InvalidConfig(String),
    #[error("simulation unstable at step {step}, cell {cell}: {reason}")]
    Unstable {
        step: usize,
        cell: usize,
        reason: String,
    },
    /// The fold's observer asked it to stop (a cancelled design or fold).
    #[error("the fold was cancelled at step {step}")]
    Cancelled { step: usize },
}

/// A time integrator of a [`ChainModel`].
pub trait ForwardSim {
    /// Advances the chain by one step of `cfg.dt`.
    fn step(&mut self);
    /// Centres of all membrane bodies, cell-major, simulation m.
    fn positions(&self) -> &[Vec2];
    /// Velocities of all membrane bodies, simulation m/s.
    fn velocities(&self) -> &[Vec2];
}

/// The available integrators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// rapier2d rigid bodies and impulse joints: the reference.
    Rapier,
    /// Position-based dynamics (XPBD) on the same model: several times faster, and stable at
    /// stiffer cells ([`xpbd_backend`]).
    Fast,
}

impl Backend {
    /// Its name on the command line and in output: "rapier" or "fast".
    pub fn name(self) -> &'static str {
        match self {
            Backend::Rapier => "rapier",
            Backend::Fast => "fast",
        }
    }

    /// A new integrator of `model`, starting from the straight chain at rest.
    pub fn start<'a>(self, model: &'a ChainModel) -> Box<dyn ForwardSim + 'a> {
        match self {
            Backend::Rapier => Box::new(rapier_backend::RapierSim::new(model)),
            Backend::Fast => Box::new(xpbd_backend::XpbdSim::new(model)),
        }
    }
}
