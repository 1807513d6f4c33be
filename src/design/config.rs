//! The parameters of a design run ([`DesignConfig`]), their bounds, and the tolerances a design
//! is judged by.
use serde::{Deserialize, Serialize};

use super::placement::{Placement, PlacementGoal};
use super::screen_setting::ScreenChoice;
use super::spread::FabricationSpread;
use super::DesignError;
use crate::characterize::{fallback_magnet_forces_n, TABLE_MAGNET_FORCES_N};
use crate::sim::{SimConfig, MAX_CELLS};

/// Which softness values a cell may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SoftnessMode {
    /// Any calibrated softness.
    Continuous,
    /// Only the five fabricable presets (the hardware has five ring thicknesses).
    Presets,
}

/// Parameters of a design run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignConfig {
    /// Most cells the chain may have (default 16).
    pub max_cells: usize,
    /// Softness values allowed (default continuous).
    pub softness: SoftnessMode,
    /// Seed of the evolutionary search (default 0).
    pub seed: u64,
    /// Magnet forces (between two connectors in contact, N) the chain may be designed for: the
    /// search runs once per force, each force near the best is screened on its own, and the best
    /// screened force is verified (default `null`: [0.5, 1.5]; any of the fold table's forces may
    /// be listed, its stronger 3.0 among them; one value fixes the force). Weaker magnets fold
    /// every cell less: 25 to 70 deg of turning at 0.5 N against 31 to 82 at 1.5 and 35 to 85
    /// at 3.
    pub magnet_forces_n: Option<Vec<f64>>,
    /// Magnet forces (N) searched beside `magnet_forces_n` but screened only when the best
    /// design screened at those falls short: it misses a tolerance, or the fold table expects
    /// fewer than `target_success` of its fabricated copies within both (default `null`: [3.0]
    /// on the paper model when `magnet_forces_n` is the default, none otherwise; the hardware
    /// twin's table stops at 1.65 N). The stronger magnets cost twice the screening work (their
    /// folds need 2 substeps) and are spent only where the weaker ones leave the design short.
    pub fallback_magnet_forces_n: Option<Vec<f64>>,
    /// A magnet force is screened only when the fold table's best misfit at it is within this
    /// fraction of the best force's (default 0.25): on the letters the table had ranked the two
    /// forces up to 23 % the wrong way round with the RMSD in the misfit (L with seed 2; P with
    /// seed 0 by 15 %); without it, 0.25 gives the same 81 corpus designs as 0.3 and spares E's
    /// 0.5 N designs, 29 % behind (docs/experiments/2026-12-rmsd-weight.md).
    pub force_screen_margin: f64,
    /// When another force's best screened design is within this fraction of the best one's
    /// misfit (default 0.05), the verification folds it in place of the best force's last
    /// candidate, and rapier decides between the forces (L with seed 1: 0.82 against 0.83).
    pub force_tie_margin: f64,
    /// Candidates per generation (default 48).
    pub population: usize,
    /// Generations of the evolutionary search (default 40).
    pub generations: usize,
    /// Best candidates of the search folded by the screening backend, at most one per layout
    /// (default 8).
    pub screen_candidates: usize,
    /// Simulator setting of the screening folds (default `"auto"`: at each force searched
    /// (`magnet_forces_n`, `fallback_magnet_forces_n`), the cheapest setting that `softfold bench accuracy` measured within
    /// `screen_tolerance_deg` of the verification's fold angles at it, see
    /// [`screen_setting`](super::screen_setting); or `{"fixed": {"backend", "membrane_bodies",
    /// "substeps"}}` at every force).
    pub screening: ScreenChoice,
    /// Mean |d alpha| against the verification that an automatically chosen screening setting
    /// may have, degrees (default 1.5: no more than the fold table's own error, 1.5 to 1.9 deg,
    /// or the screening would judge the search's candidates worse than the table that ranked
    /// them).
    pub screen_tolerance_deg: f64,
    /// Rounds of correcting the best screened design by what its simulation folded: the fold
    /// model's error at every cell is taken off the required turning and the softness refitted
    /// (default 2).
    pub refine_rounds: usize,
    /// Screened designs corrected in every screening round, best first (default 2: the best
    /// screened design is not always the best corrected one).
    pub refine_breadth: usize,
    /// Rounds of the same correction on the best verified design, folded by the verification
    /// backend (default 1): the screening backend's folds differ from the reference's by a few
    /// degrees, most at stiff cells.
    pub verify_refine_rounds: usize,
    /// Best screened candidates simulated by the verification backend; the best verified one is
    /// the design (default 2).
    pub verify_candidates: usize,
    /// Whether the fast backend's verification folds start from the rest state each chain
    /// reaches at the screening setting (a [`SimConfig::coarse_start`]) instead of from straight
    /// (default true): the rest state the folds from straight reach, refined at the
    /// verification's setting, in about half the time (docs/experiments/2026-12-coarse-start.md).
    /// Not used when `sim` has a coarse start of its own or folds for a fixed number of steps,
    /// nor by rapier, whose verification is the check from straight.
    pub verify_from_screening: bool,
    /// QP penalty on ln C differences between neighbours, deg^2 (default 20.0; see the README for
    /// the sweep that chose it).
    pub qp_smoothness: f64,
    /// QP trust-region penalty on ln C steps, deg^2 (default 20.0).
    pub qp_trust: f64,
    /// QP re-linearizations (default 4).
    pub qp_iterations: usize,
    /// Weight of the region misfit (1 - IoU) beside the RMSD and Hausdorff distance (pitches) in
    /// what the search minimizes and in the choice among verified designs (default 1.0). Without
    /// it, fewer and larger cells than the strokes are wide look best, since errors are counted in
    /// pitches.
    pub iou_weight: f64,
    /// Weight of the index-wise RMSD to the layout's points (pitches) beside the Hausdorff
    /// distance and the region misfit, wherever folds are compared (default 0.0): the tolerances
    /// judge a design by its Hausdorff distance and IoU alone, and an RMSD term holds the chain
    /// to the layout's equal chords where a chain of other pitches or turns would cover the
    /// target better (docs/experiments/2026-12-rmsd-weight.md); 1.0, with `force_screen_margin`
    /// 0.3, gives the designs before.
    pub rmsd_weight: f64,
    /// How much the folded chain may be drawn larger or smaller than the layout's pitch to fit
    /// the target, a fraction (default 0.15): the target has no size of its own, but a free
    /// scale would let a poor fold hide by shrinking.
    pub scale_freedom: f64,
    /// Whether every simulated fold, and every layout's ceiling, is placed on the target by a
    /// search for the pose (shift, turn and scale within `scale_freedom`) that meets the
    /// tolerances and covers the target best, starting from the least-squares alignment onto
    /// its layout (default true; false keeps that alignment, as the search's fold-table
    /// predictions always do). The target has no pose of its own either.
    pub placement_search: bool,
    /// A design is acceptable when its verified Hausdorff distance is at most this, pitches
    /// (default 0.75); worse designs are kept with a warning. Folds within both tolerances rank
    /// before those that are not, in every ranking of simulated folds.
    pub hausdorff_tolerance_pitch: f64,
    /// A design covering less of the target region than this IoU (default 0.7) is kept with a
    /// warning; see `hausdorff_tolerance_pitch` for the ranking.
    pub iou_tolerance: f64,
    /// How far a fabricated chain may differ from the design: softness per cell, magnet force,
    /// release bends and damping ([`FabricationSpread`]; default +-10 %, +-10 %, +-3 deg, drag 0
    /// to 0.1 /s, pivot damping 1 to 4 /s).
    pub spread: FabricationSpread,
    /// Copies of the design the fold table predicts under the spread for its reported success
    /// estimate (default 500).
    pub estimate_samples: usize,
    /// Copies the fold table predicts for every simulated fold, to rank the folds by their
    /// expected success under the spread (default 64); 0 ranks them by the nominal fit alone,
    /// as designs were ranked before.
    pub rank_samples: usize,
    /// Fraction of fabricated copies a design should fold within both tolerances (default 0.9):
    /// below it, the report warns and names the cells that matter most.
    pub target_success: f64,
    /// Simulation parameters of the full-simulation verification (default: the simulator's, run
    /// until settled).
    #[serde(deserialize_with = "crate::input::object")]
    pub sim: SimConfig,
}

impl Default for DesignConfig {
    fn default() -> Self {
        Self {
            max_cells: 16,
            softness: SoftnessMode::Continuous,
            seed: 0,
            magnet_forces_n: None,
            fallback_magnet_forces_n: None,
            force_screen_margin: 0.25,
            force_tie_margin: 0.05,
            population: 48,
            generations: 40,
            screen_candidates: 8,
            screening: ScreenChoice::Auto,
            screen_tolerance_deg: 1.5,
            refine_rounds: 2,
            refine_breadth: 2,
            verify_refine_rounds: 1,
            verify_candidates: 2,
            verify_from_screening: true,
            qp_smoothness: 20.0,
            qp_trust: 20.0,
            qp_iterations: 4,
            iou_weight: 1.0,
            rmsd_weight: 0.0,
            scale_freedom: 0.15,
            placement_search: true,
            hausdorff_tolerance_pitch: 0.75,
            iou_tolerance: 0.7,
            spread: FabricationSpread::default(),
            estimate_samples: 500,
            rank_samples: 64,
            target_success: 0.9,
            sim: SimConfig {
                until_settled: true,
                max_steps: 12000,
                ..SimConfig::default()
            },
        }
    }
}

/// Fewest cells a chain may be designed with ([`DesignConfig::max_cells`]).
pub const MIN_CELLS: usize = 3;
/// Fewest candidates per generation: the search breeds from at least two.
pub const MIN_POPULATION: usize = 2;

/// Most candidates per generation (default 48): with [`MAX_GENERATIONS`], what bounds the
/// search's time; its memory is a few generations' candidates.
pub const MAX_POPULATION: usize = 10_000;
/// Most generations of the evolutionary search (default 40).
pub const MAX_GENERATIONS: usize = 10_000;
/// Most screened candidates (default 8): each is a simulation.
pub const MAX_SCREEN_CANDIDATES: usize = 64;
/// Most correction rounds and candidates per round, of the screening and of the verification
/// (defaults 1 or 2): each is a simulation.
pub const MAX_ROUNDS: usize = 16;
/// Most QP re-linearizations (default 4).
pub const MAX_QP_ITERATIONS: usize = 100;
/// Most magnet forces a design searches at, each a search of its own: 16.
pub const MAX_MAGNET_FORCES: usize = 16;
/// Most copies the fold table predicts for an estimate (defaults 500 and 64): each costs about
/// a tenth of a millisecond.
pub const MAX_ESTIMATE_SAMPLES: usize = 100_000;

impl DesignConfig {
    /// The magnet forces screened first, N: the field `magnet_forces_n`, or the default.
    pub fn base_forces(&self) -> &[f64] {
        self.magnet_forces_n
            .as_deref()
            .unwrap_or(&TABLE_MAGNET_FORCES_N)
    }

    /// The magnet forces screened only when the designs at [`Self::base_forces`] fall short, N.
    pub fn fallback_forces(&self) -> &[f64] {
        match (&self.fallback_magnet_forces_n, &self.magnet_forces_n) {
            (Some(forces), _) => forces,
            (None, None) => fallback_magnet_forces_n(self.sim.model),
            (None, Some(_)) => &[],
        }
    }

    /// Every magnet force the design searches, N: [`Self::base_forces`], then
    /// [`Self::fallback_forces`].
    pub fn forces_searched(&self) -> Vec<f64> {
        [self.base_forces(), self.fallback_forces()].concat()
    }

    /// The same parameters with the defaults that depend on others written out (the magnet
    /// forces), as a design records them.
    pub fn resolved(mut self) -> Self {
        self.fallback_magnet_forces_n = Some(self.fallback_forces().to_vec());
        self.magnet_forces_n = Some(self.base_forces().to_vec());
        self
    }

    /// Parameters from JSON (the `parameters` object of a design.json: any field of it, the
    /// rest default); anything but one object, an unknown field or a key given twice is an
    /// error.
    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        crate::input::from_json_object(text)
    }

    /// These parameters with the cells, softness and seed a caller gives over them (`softfold
    /// design --cells --softness --seed`, the Python keywords).
    pub fn overridden(
        self,
        max_cells: Option<usize>,
        softness: Option<SoftnessMode>,
        seed: Option<u64>,
    ) -> Self {
        Self {
            max_cells: max_cells.unwrap_or(self.max_cells),
            softness: softness.unwrap_or(self.softness),
            seed: seed.unwrap_or(self.seed),
            ..self
        }
    }

    pub fn validate(&self) -> Result<(), DesignError> {
        let bad = |why: &str| Err(DesignError::InvalidConfig(why.into()));
        if self.max_cells < MIN_CELLS {
            return Err(DesignError::InvalidConfig(format!(
                "max_cells must be at least {MIN_CELLS}"
            )));
        }
        if self.population < MIN_POPULATION || self.verify_candidates < 1 || self.qp_iterations < 1
        {
            return Err(DesignError::InvalidConfig(format!(
                "population must be at least {MIN_POPULATION}, verify_candidates and qp_iterations at least 1"
            )));
        }
        // A chain longer than the simulator takes, or work without bounds, is refused here,
        // before any of it is done.
        for (name, value, limit) in [
            ("max_cells", self.max_cells, MAX_CELLS),
            ("population", self.population, MAX_POPULATION),
            ("generations", self.generations, MAX_GENERATIONS),
            (
                "screen_candidates",
                self.screen_candidates,
                MAX_SCREEN_CANDIDATES,
            ),
            ("refine_rounds", self.refine_rounds, MAX_ROUNDS),
            ("refine_breadth", self.refine_breadth, MAX_ROUNDS),
            (
                "verify_refine_rounds",
                self.verify_refine_rounds,
                MAX_ROUNDS,
            ),
            ("verify_candidates", self.verify_candidates, MAX_ROUNDS),
            ("qp_iterations", self.qp_iterations, MAX_QP_ITERATIONS),
            (
                "estimate_samples",
                self.estimate_samples,
                MAX_ESTIMATE_SAMPLES,
            ),
            ("rank_samples", self.rank_samples, MAX_ESTIMATE_SAMPLES),
        ] {
            if value > limit {
                return Err(DesignError::InvalidConfig(format!(
                    "{name} must be at most {limit}, got {value}"
                )));
            }
        }
        for (name, value) in [
            ("hausdorff_tolerance_pitch", self.hausdorff_tolerance_pitch),
            ("qp_smoothness", self.qp_smoothness),
            ("qp_trust", self.qp_trust),
            ("rmsd_weight", self.rmsd_weight),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DesignError::InvalidConfig(format!(
                    "{name} must be a non-negative number, got {value:?}"
                )));
            }
        }
        if !(self.iou_weight.is_finite() && self.iou_weight >= 0.0) {
            return bad("iou_weight must be a non-negative number");
        }
        if !(self.screen_tolerance_deg.is_finite() && self.screen_tolerance_deg >= 0.0) {
            return bad("screen_tolerance_deg must be a non-negative number of degrees");
        }
        if let ScreenChoice::Fixed(m) = &self.screening {
            let sim = m.apply(&self.sim);
            sim.validate().map_err(DesignError::Screening)?;
        }
        if !(0.0..=1.0).contains(&self.iou_tolerance) {
            return bad("iou_tolerance must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.target_success) {
            return bad("target_success must be a fraction in [0, 1]");
        }
        if self.estimate_samples < 1 {
            return bad("estimate_samples must be at least 1");
        }
        self.spread.validate()?;
        if !(0.0..1.0).contains(&self.scale_freedom) {
            return bad("scale_freedom must be a fraction in [0, 1)");
        }
        if self.base_forces().is_empty() {
            return bad("magnet_forces_n must be a non-empty list of positive numbers of N");
        }
        let forces = self.forces_searched();
        if forces.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
            return bad(
                "magnet_forces_n and fallback_magnet_forces_n must list positive numbers of N",
            );
        }
        if forces
            .iter()
            .enumerate()
            .any(|(i, f)| forces[..i].contains(f))
        {
            return bad("magnet_forces_n and fallback_magnet_forces_n must not repeat a force");
        }
        for (name, margin) in [
            ("force_screen_margin", self.force_screen_margin),
            ("force_tie_margin", self.force_tie_margin),
        ] {
            if !(margin.is_finite() && margin >= 0.0) {
                return Err(DesignError::InvalidConfig(format!(
                    "{name} must be a non-negative fraction"
                )));
            }
        }
        if forces.len() > MAX_MAGNET_FORCES {
            return Err(DesignError::InvalidConfig(format!(
                "magnet_forces_n and fallback_magnet_forces_n must have at most {MAX_MAGNET_FORCES} forces together, got {}",
                forces.len()
            )));
        }
        self.sim.validate()?;
        Ok(self.sim.validate_step_work(self.max_cells)?)
    }

    /// What the search minimizes and the verified designs are ranked by: the Hausdorff distance
    /// (pitches), the weighted region misfit and the weighted RMSD (pitches).
    pub fn misfit(&self, rmsd_pitch: f64, hausdorff_pitch: f64, iou: f64) -> f64 {
        self.rmsd_weight * rmsd_pitch + hausdorff_pitch + self.iou_weight * (1.0 - iou)
    }

    /// Whether a fold (simulated or predicted) at `(hausdorff_pitch, iou)`, of which the fold
    /// table expects the fraction `success` of copies within both tolerances (`None`: not
    /// estimated), falls short of what the design asks, so that a fallback force is tried: it
    /// misses a tolerance, or `success` is below [`Self::target_success`].
    pub(super) fn falls_short(
        &self,
        (hausdorff_pitch, iou): (f64, f64),
        success: Option<f64>,
    ) -> bool {
        !self.within_tolerance(hausdorff_pitch, iou)
            || success.is_some_and(|s| s < self.target_success)
    }

    /// Whether a verified fold meets both tolerances: Hausdorff distance (pitches) at most
    /// `hausdorff_tolerance_pitch` and IoU at least `iou_tolerance`.
    pub fn within_tolerance(&self, hausdorff_pitch: f64, iou: f64) -> bool {
        within_tolerances(
            (hausdorff_pitch, iou),
            (self.hausdorff_tolerance_pitch, self.iou_tolerance),
        )
    }

    /// Scale factors the alignment may apply to a folded chain.
    pub fn scale_range(&self) -> (f64, f64) {
        (1.0 - self.scale_freedom, 1.0 + self.scale_freedom)
    }

    /// How a simulated fold is placed on the target ([`DesignConfig::placement_search`]).
    pub fn placement(&self) -> Placement {
        Placement {
            scale_range: self.scale_range(),
            goal: self.placement_search.then_some(PlacementGoal {
                tolerances: (self.hausdorff_tolerance_pitch, self.iou_tolerance),
                iou_weight: self.iou_weight,
            }),
        }
    }
}

/// Whether a fold's `(hausdorff_pitch, iou)` meets `(hausdorff_tolerance_pitch, iou_tolerance)`:
/// Hausdorff distance at most its tolerance and IoU at least its own.
pub(crate) fn within_tolerances(
    (hausdorff_pitch, iou): (f64, f64),
    (hausdorff_tolerance_pitch, iou_tolerance): (f64, f64),
) -> bool {
    hausdorff_pitch <= hausdorff_tolerance_pitch && iou >= iou_tolerance
}

/// Magnet forces for a message, `separator` between them: "1.0, 2.5".
pub(super) fn list_forces(forces: &[f64], separator: &str) -> String {
    forces
        .iter()
        .map(|f| format!("{f:?}"))
        .collect::<Vec<_>>()
        .join(separator)
}

#[cfg(test)]
mod tests {
    use super::DesignConfig;

    /// By default folds are compared by what the tolerances judge: alike in Hausdorff distance and
    /// IoU, they tie whatever their RMSD, and a closer Hausdorff distance wins over a smaller
    /// RMSD; `rmsd_weight` 1 is the sum of all three, as before.
    #[test]
    fn the_default_misfit_leaves_the_rmsd_out() {
        let cfg = DesignConfig::default();
        assert_eq!(cfg.misfit(0.1, 0.5, 0.8), cfg.misfit(0.9, 0.5, 0.8));
        assert!(cfg.misfit(0.9, 0.4, 0.8) < cfg.misfit(0.1, 0.5, 0.8));
        let before = DesignConfig {
            rmsd_weight: 1.0,
            ..DesignConfig::default()
        };
        assert_eq!(before.misfit(0.9, 0.4, 0.8), 0.9 + 0.4 + (1.0 - 0.8));
        assert!(before.misfit(0.9, 0.4, 0.8) > before.misfit(0.1, 0.5, 0.8));
    }
}
