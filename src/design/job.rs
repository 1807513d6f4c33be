//! A design as `softfold design` makes it and design.json records it: the parameters checked,
//! the design run, its perturbed copies when asked for, and the report. The CLI
//! and the Python package both go through [`DesignJob`], so that both write the same design.json
//! for the same inputs and seed (timing aside).
use std::time::Instant;

use crate::characterize::FoldModel;
use crate::output::pretty_json;
use crate::shape::Target;
use crate::sim::Backend;

use super::report::DesignReport;
use super::robustness::{robustness, Robustness, RobustnessConfig};
use super::{design, DesignConfig, DesignError, DesignRun, Reporter};

/// A design's parameters, checked before the search.
#[derive(Clone, Debug)]
pub struct DesignJob {
    pub cfg: DesignConfig,
    /// The fabricated copies simulated after the design (`--robustness K`; none when 0).
    pub robustness: RobustnessConfig,
    /// The verification's integrator.
    pub backend: Backend,
}

/// A finished design: its run, its perturbed copies when any were made, and the seconds they took.
#[derive(Clone, Debug)]
pub struct Designed {
    pub run: DesignRun,
    pub robustness: Option<Robustness>,
    /// Seconds spent on the perturbed copies (0 when none were made).
    pub robustness_s: f64,
}

impl DesignJob {
    /// The job of designing with `cfg` and simulating `copies` perturbed copies on `backend`;
    /// everything that can be refused is refused here, before the search, which takes a minute.
    pub fn new(cfg: DesignConfig, copies: usize, backend: Backend) -> Result<Self, DesignError> {
        let cfg = cfg.resolved();
        cfg.validate()?;
        let robustness = RobustnessConfig::new(copies, &cfg);
        robustness.validate()?;
        Ok(Self {
            cfg,
            robustness,
            backend,
        })
    }

    /// The design of `target` ([`design`]), telling `reporter` its progress.
    pub fn design(
        &self,
        target: &Target,
        model: &FoldModel,
        reporter: &Reporter,
    ) -> Result<DesignRun, DesignError> {
        design(target, &self.cfg, model, self.backend, reporter)
    }

    /// `run` with its fabricated copies simulated, if any are asked for, telling `reporter` of
    /// every copy ([`Stage::Robustness`](super::Stage::Robustness)).
    pub fn perturb(
        &self,
        run: DesignRun,
        target: &Target,
        reporter: &Reporter,
    ) -> Result<Designed, DesignError> {
        let started = Instant::now();
        let robust = if self.robustness.copies > 0 {
            Some(robustness(
                &run.verified.sequence,
                (run.scale, self.cfg.placement()),
                &run.layout,
                target,
                self.backend,
                &self.robustness,
                run.estimate.fraction,
                reporter,
            )?)
        } else {
            None
        };
        Ok(Designed {
            run,
            robustness: robust,
            robustness_s: started.elapsed().as_secs_f64(),
        })
    }

    /// design.json of `designed` (for `target`), the whole run having taken `total_s` seconds:
    /// pretty JSON, newline-terminated, as the file is written.
    pub fn report_json(
        &self,
        designed: &Designed,
        target: &Target,
        total_s: f64,
    ) -> Result<String, DesignError> {
        let report = DesignReport::new(
            &designed.run,
            target,
            &self.cfg,
            self.backend,
            designed.robustness.as_ref(),
            (designed.robustness_s, total_s),
        )?;
        Ok(pretty_json(&report)?)
    }
}
