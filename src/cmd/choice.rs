//! The library's enumerations as command-line values: the library does not depend on clap.
use softfold::design::SoftnessMode;
use softfold::sim::{Backend, Model};

/// [`Backend`] on the command line; the variants' comments are `--backend`'s help.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum BackendArg {
    /// rapier2d rigid bodies and impulse joints; converges at 16 to 32 substeps.
    Rapier,
    /// Position-based dynamics with an exact joint solve on the same model: converged at the
    /// default 4 substeps, about 3 times faster per step.
    Fast,
}

impl From<BackendArg> for Backend {
    fn from(arg: BackendArg) -> Self {
        match arg {
            BackendArg::Rapier => Backend::Rapier,
            BackendArg::Fast => Backend::Fast,
        }
    }
}

/// [`SoftnessMode`] on the command line; the variants' comments are `--softness`'s help.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum SoftnessArg {
    /// Any calibrated softness.
    Continuous,
    /// Only the five fabricable presets (the hardware has five ring thicknesses).
    Presets,
}

impl From<SoftnessArg> for SoftnessMode {
    fn from(arg: SoftnessArg) -> Self {
        match arg {
            SoftnessArg::Continuous => SoftnessMode::Continuous,
            SoftnessArg::Presets => SoftnessMode::Presets,
        }
    }
}

/// [`Model`] on the command line; the variants' comments are `--model`'s help.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ModelArg {
    /// The paper's simulator: ideal-gas cells, 96 connectors, no ground (simulation metres).
    Paper,
    /// The twin of the fabricated cells: elastic rings, 32 magnets, mass, ground friction (SI).
    Hardware,
}

impl From<ModelArg> for Model {
    fn from(arg: ModelArg) -> Self {
        match arg {
            ModelArg::Paper => Model::Paper,
            ModelArg::Hardware => Model::Hardware,
        }
    }
}
