//! `design.json`: the format of a design's report. [`Sequence::from_json`] reads its sequence back
//! (`softfold simulate design.json`), so the sequence's fields keep their `SEQ.json` names.
use serde::Serialize;

use crate::shape::Target;
use crate::sim::{
    Backend, Cell, CellSpec, FoldDirection, Model, SafeSettings, Sequence, SimConfig, SimSetting,
};

use super::ceiling::LayoutCeiling;
use super::estimate::SuccessEstimate;
use super::fabrication::{fabricate, CellFabrication};
use super::layout::Layout;
use super::predict::{Prediction, PredictionTiming};
use super::robustness::Robustness;
use super::screen_setting::ScreenPick;
use super::screening::ScreeningCheck;
use super::spread::FabricationSpread;
use super::turning::CellTurning;
use super::verify::{ShapeScore, ENTROPY_BIN_DEG};
use super::{DesignConfig, DesignError, DesignRun, DesignWarning, ForceScreened, Timing};

/// Version of the design.json layout, its `softfold_design` field.
pub const DESIGN_FORMAT_VERSION: u32 = 1;

/// Every top-level field of a `design.json` ([`DesignReport`] with its flattened record), and the
/// sequence's `initial_joint_angles_deg`: [`Sequence::from_json`] refuses any other, so a field
/// added to the report must be added here.
pub const DESIGN_FIELDS: &[&str] = &[
    "softfold_design",
    "softfold_version",
    "seed",
    "cells",
    "magnet_force_n",
    "sim",
    "initial_joint_angles_deg",
    "parameters",
    "backend",
    "target",
    "directions",
    "required_turning_deg",
    "turning",
    "layout_ceiling",
    "best_layout_ceiling",
    "predicted",
    "screening",
    "magnet_forces_screened",
    "verification",
    "fabrication",
    "warnings",
    "robustness",
    "timing",
];

/// Every top-level field of a `prediction.json` ([`PredictionReport`]), as [`DESIGN_FIELDS`].
pub const PREDICTION_FIELDS: &[&str] = &[
    "softfold_prediction",
    "softfold_version",
    "seed",
    "cells",
    "magnet_force_n",
    "sim",
    "initial_joint_angles_deg",
    "parameters",
    "target",
    "directions",
    "required_turning_deg",
    "turning",
    "layout_ceiling",
    "best_layout_ceiling",
    "predicted",
    "within_tolerances",
    "near_tolerance",
    "fabrication",
    "warnings",
    "robustness",
    "timing",
];

/// `design.json`: the sequence in the `SEQ.json` schema (cells, magnet_force_n, sim) plus
/// everything needed to judge and rebuild it; its fields are [`DESIGN_FIELDS`].
#[derive(Serialize)]
pub struct DesignReport<'a> {
    /// Marks the file as a design ([`DESIGN_FORMAT_VERSION`]), so that [`Sequence::from_json`]
    /// takes its sequence.
    softfold_design: u32,
    #[serde(flatten)]
    record: SequenceRecord<'a>,
    backend: Backend,
    target: TargetReport,
    directions: Vec<FoldDirection>,
    required_turning_deg: &'a [f64],
    /// Every interior cell's turning: asked by the layout, reachable by its two joints' folds
    /// at `magnet_force_n` (over every softness of the fold table), and verified, deg.
    turning: &'a [CellTurning],
    /// The chosen layout's points taken as a chain folded exactly onto them: what no fold of it
    /// beats by much.
    layout_ceiling: &'a LayoutCeiling,
    /// The same for the layout, of all those planned (every cell count, path trim and magnet
    /// force), that covers the target most; when even it misses a tolerance, a warning says so.
    best_layout_ceiling: &'a LayoutCeiling,
    /// The fold table's prediction of this sequence.
    predicted: &'a ShapeScore,
    /// The simulator setting that folded the screened candidates at each magnet force, and why
    /// it was chosen.
    screening: &'a [ScreenPick],
    /// The best screened design at every magnet force tried (screening model): the design's
    /// `magnet_force_n` is the best one's, or that of one within `force_tie_margin` of it which
    /// the verification folded better.
    magnet_forces_screened: &'a [ForceScreened],
    /// The full simulation of this sequence from the straight chain.
    verification: Verification<'a>,
    fabrication: Vec<CellFabrication>,
    /// What the report warns of, each an object of its `kind` (docs/formats.md).
    warnings: &'a [DesignWarning],
    /// How often the design survives fabrication: the spread, the fold table's estimate, and
    /// the simulated copies when any were made.
    robustness: RobustnessReport<'a>,
    timing: TimingReport<'a>,
}

/// design.json's and prediction.json's `robustness`.
#[derive(Serialize)]
struct RobustnessReport<'a> {
    /// The fabrication spread every copy is drawn from (`parameters.spread`).
    spread: &'a FabricationSpread,
    /// The success the design should reach (`parameters.target_success`).
    target_success: f64,
    /// The fold table's estimate over `parameters.estimate_samples` copies, with every cell's
    /// sensitivity.
    estimate: &'a SuccessEstimate,
    /// The copies simulated in full (`--robustness K`); absent when none were.
    #[serde(skip_serializing_if = "Option::is_none")]
    simulated: Option<&'a Robustness>,
}

impl<'a> RobustnessReport<'a> {
    fn new(
        cfg: &'a DesignConfig,
        estimate: &'a SuccessEstimate,
        simulated: Option<&'a Robustness>,
    ) -> Self {
        Self {
            spread: &cfg.spread,
            target_success: cfg.target_success,
            estimate,
            simulated,
        }
    }
}

/// What a design.json and a prediction.json begin with: the softfold and seed that made the
/// sequence, the sequence in the `SEQ.json` schema, and every design parameter.
#[derive(Serialize)]
struct SequenceRecord<'a> {
    softfold_version: &'static str,
    seed: u64,
    cells: &'a [CellSpec],
    magnet_force_n: f64,
    sim: &'a SimConfig,
    parameters: &'a DesignConfig,
}

impl<'a> SequenceRecord<'a> {
    fn new(sequence: &'a Sequence, cfg: &'a DesignConfig) -> Self {
        Self {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: cfg.seed,
            cells: &sequence.cells,
            magnet_force_n: sequence.magnet_force_n,
            sim: &sequence.sim,
            parameters: cfg,
        }
    }
}

#[derive(Serialize)]
struct TargetReport {
    name: String,
    /// Target units per simulation metre (one cell radius is `cell_radius` simulation m).
    scale_target_per_m: f64,
    /// Distance between neighbouring target cell centres, target units.
    pitch_target: f64,
    /// Chain path left uncovered at its start and end by the chosen layout, pitches.
    path_trim_pitches: [f64; 2],
    /// Metres of hardware per target unit (55 mm cells).
    hardware_m_per_target: f64,
}

impl TargetReport {
    /// `target` as a chain of `scale` target units per simulation metre laid on `layout`, cells
    /// sized by `sim`.
    fn new(target: &Target, scale: f64, layout: &Layout, sim: &SimConfig) -> Self {
        let cell_diameter_m = 2.0 * sim.cell_outer_radius();
        Self {
            name: target.name().to_string(),
            scale_target_per_m: scale,
            pitch_target: layout.pitch,
            path_trim_pitches: layout.trim_pitches,
            hardware_m_per_target: sim.hardware_cell_diameter_m / (cell_diameter_m * scale),
        }
    }
}

/// How to build every cell of a chain of `model`'s cells.
pub(crate) fn fabrication(cells: &[Cell], model: Model) -> Vec<CellFabrication> {
    cells
        .iter()
        .map(|c| fabricate(c.cell_type, c.softness_m_per_n, model))
        .collect()
}

#[derive(Serialize)]
struct Verification<'a> {
    #[serde(flatten)]
    score: &'a ShapeScore,
    entropy_bin_deg: f64,
    settled: bool,
    steps: usize,
    model: String,
    /// Present when the design's settings went unstable and the fold was repeated with the
    /// substeps now in `sim`.
    #[serde(skip_serializing_if = "Option::is_none")]
    safe_settings: Option<&'a SafeSettings>,
    /// Hausdorff distance (pitches) of every candidate verified.
    candidates_hausdorff_pitch: &'a [f64],
    /// The screened candidates verified, best screened first: their Hausdorff distance
    /// (pitches) on the screening setting and in the verification.
    screened_candidates: &'a [ScreeningCheck],
}

#[derive(Serialize)]
struct TimingReport<'a> {
    #[serde(flatten)]
    stages: &'a Timing,
    /// Seconds spent on the perturbed copies (0 when none were made).
    robustness_s: f64,
    total_s: f64,
}

impl<'a> DesignReport<'a> {
    /// The report of `run`, designed for `target` with `cfg` and verified on `backend`, with its
    /// robustness if measured, and the seconds that and the whole run took.
    pub fn new(
        run: &'a DesignRun,
        target: &Target,
        cfg: &'a DesignConfig,
        backend: Backend,
        robustness: Option<&'a Robustness>,
        (robustness_s, total_s): (f64, f64),
    ) -> Result<Self, DesignError> {
        let seq = &run.verified.sequence;
        let model = seq.model()?;
        let fabrication = fabrication(&model.cells, model.cfg.model);
        Ok(DesignReport {
            softfold_design: DESIGN_FORMAT_VERSION,
            record: SequenceRecord::new(seq, cfg),
            backend,
            target: TargetReport::new(target, run.scale, &run.layout, &model.cfg),
            directions: model.fold_directions(),
            required_turning_deg: &run.layout.required_deg,
            turning: &run.turning,
            layout_ceiling: &run.layout_ceiling,
            best_layout_ceiling: &run.best_layout_ceiling,
            predicted: &run.predicted,
            screening: &run.screening,
            magnet_forces_screened: &run.forces_screened,
            verification: Verification {
                score: &run.verified.score,
                entropy_bin_deg: ENTROPY_BIN_DEG,
                settled: run.verified.outcome.settled,
                steps: run.verified.outcome.steps,
                model: SimSetting::describe_run(backend, &model.cfg),
                safe_settings: run.verified.safe_settings.as_ref(),
                candidates_hausdorff_pitch: &run.candidates_verified,
                screened_candidates: &run.screening_checks,
            },
            fabrication,
            warnings: &run.warnings,
            robustness: RobustnessReport::new(cfg, &run.estimate, robustness),
            timing: TimingReport {
                stages: &run.timing,
                robustness_s,
                total_s,
            },
        })
    }
}

/// Version of the prediction.json layout, its `softfold_prediction` field.
pub const PREDICTION_FORMAT_VERSION: u32 = 1;

/// `prediction.json`: the fold table's best design of a target, not simulated, in the `SEQ.json`
/// schema (so `softfold simulate prediction.json` folds it) plus what it was predicted to fold
/// to; its fields are [`PREDICTION_FIELDS`].
#[derive(Serialize)]
pub struct PredictionReport<'a> {
    /// Marks the file as a prediction ([`PREDICTION_FORMAT_VERSION`]): nothing in it has been
    /// simulated.
    softfold_prediction: u32,
    #[serde(flatten)]
    record: SequenceRecord<'a>,
    target: TargetReport,
    directions: Vec<FoldDirection>,
    required_turning_deg: &'a [f64],
    /// Every interior cell's turning: asked by the layout, reachable by its two joints' folds at
    /// `magnet_force_n`, and predicted by the fold table, deg.
    turning: Vec<PredictedTurning>,
    layout_ceiling: &'a LayoutCeiling,
    best_layout_ceiling: &'a LayoutCeiling,
    /// The fold table's prediction, placed on the target as a verified fold is.
    predicted: &'a ShapeScore,
    /// Whether `predicted` meets both tolerances of `parameters`.
    within_tolerances: bool,
    /// Whether `predicted` lies within 0.05 IoU or 0.1 pitch of a tolerance, where the fold
    /// table's verdict disagreed with the verification about one time in seven.
    near_tolerance: bool,
    fabrication: Vec<CellFabrication>,
    /// What the report warns of, each an object of its `kind` (docs/formats.md).
    warnings: &'a [DesignWarning],
    /// The spread and the fold table's estimate of how often the design survives it.
    robustness: RobustnessReport<'a>,
    timing: PredictionTimingReport<'a>,
}

/// One interior cell's turning in a prediction, deg.
#[derive(Serialize)]
struct PredictedTurning {
    cell: usize,
    required_deg: f64,
    reachable_deg: [f64; 2],
    predicted_deg: f64,
}

#[derive(Serialize)]
struct PredictionTimingReport<'a> {
    #[serde(flatten)]
    stages: &'a PredictionTiming,
    total_s: f64,
}

/// prediction.json of `prediction` for `target` with `cfg`, the whole run having taken `total_s`
/// seconds: pretty JSON, newline-terminated.
pub fn prediction_json(
    prediction: &Prediction,
    target: &Target,
    cfg: &DesignConfig,
    total_s: f64,
) -> Result<String, DesignError> {
    let report = PredictionReport::new(prediction, target, cfg, total_s)?;
    Ok(crate::output::pretty_json(&report)?)
}

impl<'a> PredictionReport<'a> {
    /// The report of `prediction` for `target` with `cfg`, and the seconds the whole run took.
    pub fn new(
        prediction: &'a Prediction,
        target: &Target,
        cfg: &'a DesignConfig,
        total_s: f64,
    ) -> Result<Self, DesignError> {
        let seq = &prediction.sequence;
        let model = seq.model()?;
        Ok(PredictionReport {
            softfold_prediction: PREDICTION_FORMAT_VERSION,
            record: SequenceRecord::new(seq, cfg),
            target: TargetReport::new(target, prediction.scale, &prediction.layout, &model.cfg),
            directions: model.fold_directions(),
            required_turning_deg: &prediction.layout.required_deg,
            turning: prediction
                .turning
                .iter()
                .map(|t| PredictedTurning {
                    cell: t.cell,
                    required_deg: t.required_deg,
                    reachable_deg: t.reachable_deg,
                    predicted_deg: t.folded_deg,
                })
                .collect(),
            layout_ceiling: &prediction.layout_ceiling,
            best_layout_ceiling: &prediction.best_layout_ceiling,
            predicted: &prediction.score,
            within_tolerances: prediction.within_tolerances,
            near_tolerance: prediction.near_tolerance,
            fabrication: fabrication(&model.cells, model.cfg.model),
            warnings: &prediction.warnings,
            robustness: RobustnessReport::new(cfg, &prediction.estimate, None),
            timing: PredictionTimingReport {
                stages: &prediction.timing,
                total_s,
            },
        })
    }
}
