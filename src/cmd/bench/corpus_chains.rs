//! `softfold bench corpus --chains K`: every target designed (or predicted) as `softfold design
//! FILE --chains K` does, a row per target with the chains it used.
use serde::Serialize;

use softfold::characterize::FoldModel;
use softfold::design::chains::{design_chains, predict_chains, Assembly, Attempt, ChainFold};
use softfold::design::predict::near_tolerance;
use softfold::design::{DesignConfig, DesignError, DesignWarning, Reporter};
use softfold::shape::Shapes;
use softfold::sim::Backend;

/// Designs (or, when `predict_only`, predicts) `shapes` with at most `chains` chains, as
/// `softfold design FILE --chains K` does, on `pool`.
pub(super) fn assemble(
    shapes: &Shapes,
    (cfg, predict_only, chains): (&DesignConfig, bool, usize),
    model: &FoldModel,
    backend: Backend,
    pool: &rayon::ThreadPool,
) -> Result<Assembled, DesignError> {
    let assembly = pool.install(|| {
        if predict_only {
            predict_chains(shapes, cfg, chains, model, &Reporter::silent())
        } else {
            design_chains(shapes, cfg, chains, model, backend, &Reporter::silent())
        }
    })?;
    Ok(Assembled::new(&assembly, cfg))
}

/// The summary's line of how many targets used each number of chains, of at most `most`.
pub(super) fn chains_used(used: &[usize], most: usize) -> String {
    let counts: Vec<String> = (1..=most)
        .map(|k| format!("{k}: {}", used.iter().filter(|&&u| u == k).count()))
        .collect();
    format!(
        "Chains used (of at most {most}), by targets: {}; a miss of several chains counts as the folds' (they have no layout ceiling).",
        counts.join(", ")
    )
}

/// The assembly designed (or predicted) for a target.
#[derive(Serialize)]
pub(super) struct Assembled {
    /// Chains used, of at most `--chains`.
    pub chains: usize,
    pub cells: usize,
    /// Every chain's cells and magnet force (N), in turn.
    pub chain_cells: Vec<usize>,
    pub magnet_forces_n: Vec<f64>,
    /// Chains laid as one or two cells, too short to fold.
    pub laid: usize,
    pub hausdorff_pitch: f64,
    pub iou: f64,
    /// Curvature entropy of the chain, bits, when there is one chain.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub entropy_bits: Option<f64>,
    /// The deepest overlap between two chains' cells, pitches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overlap_pitch: Option<f64>,
    /// The fold table's prediction of the chosen count's union.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_iou: Option<f64>,
    /// Both tolerances met by the union (and, when simulated, verified).
    pub success: bool,
    /// The fold table's estimate of how often fabricated copies' union folds within both
    /// tolerances.
    pub success_under_spread: f64,
    /// Whether nothing was simulated.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub predict_only: bool,
    /// A prediction so near a tolerance that its verdict is unsure; absent when simulated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub near_tolerance: Option<bool>,
    /// Every shape's counts tried, fewest first.
    pub attempts: Vec<Vec<Attempt>>,
    /// The assembly's warnings, as design.json writes them.
    pub warnings: Vec<DesignWarning>,
    /// Every chain's own warnings, chain by chain.
    pub chain_warnings: Vec<Vec<DesignWarning>>,
}

impl Assembled {
    pub(super) fn new(assembly: &Assembly, cfg: &DesignConfig) -> Self {
        let chains = &assembly.chains;
        let chosen = |s: &softfold::design::chains::ShapeOutcome| {
            s.attempts
                .iter()
                .find(|a| a.chains == s.chains.len())
                .and_then(|a| a.predicted.as_ref().map(|p| p.iou))
        };
        let predicted_iou = match assembly.shapes.as_slice() {
            [one] => chosen(one),
            _ => None,
        };
        let entropy_bits = match chains.as_slice() {
            [one] => Some(one.chain.fold.score().entropy_bits),
            _ => None,
        };
        let chain_warnings = chains
            .iter()
            .map(|c| match &c.chain.fold {
                ChainFold::Designed(run) => run.warnings.clone(),
                ChainFold::Predicted(p) => p.warnings.clone(),
                ChainFold::Laid(_) => Vec::new(),
            })
            .collect();
        Self {
            chains: chains.len(),
            cells: assembly.score.cells,
            chain_cells: chains
                .iter()
                .map(|c| c.chain.fold.layout().cells())
                .collect(),
            magnet_forces_n: chains
                .iter()
                .map(|c| c.chain.fold.sequence().magnet_force_n)
                .collect(),
            laid: chains
                .iter()
                .filter(|c| matches!(c.chain.fold, ChainFold::Laid(_)))
                .count(),
            hausdorff_pitch: assembly.score.hausdorff_pitch,
            iou: assembly.score.iou,
            entropy_bits,
            overlap_pitch: assembly.score.overlap.map(|o| o.depth_pitch),
            predicted_iou,
            success: assembly.score.within_tolerances,
            success_under_spread: assembly.estimate.within_fraction,
            predict_only: assembly.predicted_only,
            near_tolerance: assembly
                .predicted_only
                .then(|| near_tolerance(cfg, (assembly.score.hausdorff_pitch, assembly.score.iou))),
            attempts: assembly.shapes.iter().map(|s| s.attempts.clone()).collect(),
            warnings: assembly.warnings.clone(),
            chain_warnings,
        }
    }

    /// The row's cells after the target and path columns: chains, cells, Hausdorff, IoU,
    /// entropy, predicted IoU (not in a prediction's table), best layout IoU (none: "-"), time,
    /// success.
    pub(super) fn table_cells(&self, wall_s: f64) -> String {
        let entropy = self
            .entropy_bits
            .map_or("-".to_string(), |e| format!("{e:.2}"));
        let predicted = match (self.predict_only, self.predicted_iou) {
            (true, _) => String::new(),
            (false, Some(p)) => format!("{p:.3} | "),
            (false, None) => "- | ".into(),
        };
        format!(
            "{} | {} | {:.3} | {:.3} | {entropy} | {predicted}- | {wall_s:.1} | {} | {:.2} |",
            self.chains,
            self.cells,
            self.hausdorff_pitch,
            self.iou,
            if self.success { "yes" } else { "no" },
            self.success_under_spread
        )
    }
}
