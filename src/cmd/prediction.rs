//! `softfold design --predict-only`: the fold table's verdict on a target in about a second,
//! without simulating (`softfold::design::predict`).
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;

use super::design::{print_chains_hint, print_warnings, with_flags};
use super::output::{check_destinations, write_each};
use super::{progress, workers};
use crate::cmd::stdout::outln;
use softfold::characterize::FoldModel;
use softfold::design::overlay::prediction_pictures;
use softfold::design::predict::{
    predict, Prediction, UNSURE_HAUSDORFF_MARGIN_PITCH, UNSURE_IOU_MARGIN,
};
use softfold::design::report::prediction_json;
use softfold::design::{CancelFlag, DesignConfig, Reporter};
use softfold::shape::Target;

/// The files a prediction writes into its output directory: beside a design's, not over them.
const OUTPUT_FILES: [&str; 3] = ["prediction.json", "prediction.svg", "prediction.png"];

/// Predicts `target`'s design with `cfg` on `jobs` threads and writes it into `dir`, over none
/// of `inputs`; `json` also prints prediction.json on stdout.
pub fn run(
    target: &Target,
    cfg: &DesignConfig,
    (dir, inputs): (&Path, &[&Path]),
    jobs: Option<usize>,
    json: bool,
    started: Instant,
) -> Result<()> {
    let outputs: Vec<PathBuf> = OUTPUT_FILES.iter().map(|f| dir.join(f)).collect();
    check_destinations(outputs.iter().map(PathBuf::as_path), inputs)?;
    let model = FoldModel::builtin_for(cfg.sim.model)?;
    let pool = workers::pool(jobs)?;
    let bar = progress::design_bar();
    let reporter = Reporter::new(|p| progress::show_design(&bar, p), CancelFlag::default());
    let prediction = pool.install(|| predict(target, cfg, model, &reporter));
    bar.finish_and_clear();
    let prediction = prediction.map_err(with_flags)?;
    let total_s = started.elapsed().as_secs_f64();
    let report = prediction_json(&prediction, target, cfg, total_s)?;
    let contents = [report.clone().into_bytes()]
        .into_iter()
        .chain(prediction_pictures(&prediction, target)?)
        .collect::<Vec<_>>();
    write_each(&outputs, &contents)?;
    if json {
        outln!("{}", report.trim_end());
    }
    print_summary(&prediction, cfg, dir, total_s);
    print_warnings(&prediction.warnings);
    let score = &prediction.score;
    print_chains_hint(
        cfg,
        (score.hausdorff_pitch, score.iou),
        prediction.estimate.fraction,
    );
    Ok(())
}

fn print_summary(prediction: &Prediction, cfg: &DesignConfig, dir: &Path, total_s: f64) {
    let p = &prediction.score;
    eprintln!(
        "{} cells, magnets of {:?} N; predicted by the fold table, not simulated: RMSD {:.2} pitch, Hausdorff {:.2} pitch, IoU {:.2}, curvature entropy {:.2} bits",
        prediction.sequence.cells.len(),
        prediction.sequence.magnet_force_n,
        p.rmsd_pitch,
        p.hausdorff_pitch,
        p.iou,
        p.entropy_bits
    );
    eprintln!(
        "verdict: {} both tolerances (Hausdorff <= {} pitch, IoU >= {}), by the fold table alone{} (how often it agrees with the verification: docs/design-method.md)",
        if prediction.within_tolerances {
            "meets"
        } else {
            "misses"
        },
        cfg.hausdorff_tolerance_pitch,
        cfg.iou_tolerance,
        if prediction.near_tolerance {
            format!(
                ", and near a tolerance (within {UNSURE_IOU_MARGIN} IoU or {UNSURE_HAUSDORFF_MARGIN_PITCH} pitch), where it is least sure"
            )
        } else {
            String::new()
        }
    );
    let t = &prediction.timing;
    eprintln!(
        "time: {total_s:.1} s (search {:.1} s, placement {:.1} s); written to {}; `softfold design` without --predict-only designs and verifies it",
        t.search_s,
        t.placement_s,
        dir.display()
    );
}
