//! The library's enumerations as command-line values: the library does not depend on clap.
use softfold::design::SoftnessMode;
use softfold::sim::Backend;

/// [`Backend`] on the command line; the variants' comments are `--backend`'s help.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum BackendArg {
    /// rapier2d rigid bodies and impulse joints: the reference.
    Rapier,
    /// Position-based dynamics (XPBD) on the same model: several times faster, and stable at
    /// stiffer cells ([`xpbd_backend`]).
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
