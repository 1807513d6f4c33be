//! `softfold bench corpus`: designs every target of the corpus (docs/corpus.md) as `softfold
//! design` does with its defaults, one after another, and reports each design's cells, errors,
//! entropy and time, and the success rate. A target the design refuses is a row with the reason.
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{ensure, Result};
use serde::Serialize;

use crate::cmd::design::{read_config, with_flags};
use crate::cmd::output::{check_destination, write_json};
use crate::cmd::stdout::outln;
use crate::cmd::{progress, workers};
use softfold::benchmark::corpus::{corpus_files, target_name, CORPUS_DIR};
use softfold::characterize::FoldModel;
use softfold::design::predict::{predict, UNSURE_HAUSDORFF_MARGIN_PITCH, UNSURE_IOU_MARGIN};
use softfold::design::{design, DesignConfig, Reporter};
use softfold::shape::Shapes;
use softfold::sim::Backend;

use super::corpus_chains::{assemble, chains_used};
use super::corpus_row::{designed, predicted, table_row, CorpusRow, Outcome, PathSummary};

#[derive(clap::Args)]
pub struct CorpusArgs {
    /// Only the targets whose name (file name without .png) contains this (default: all).
    #[arg(long)]
    only: Option<String>,
    /// Most cells a chain may have, as `softfold design --cells` [default: 16].
    #[arg(long)]
    cells: Option<usize>,
    /// Seed of every design's search [default: 0].
    #[arg(long)]
    seed: Option<u64>,
    /// Design parameters as JSON, as `softfold design --config` takes them (e.g.
    /// `{"rank_samples": 0}` ranks folds by their nominal fit alone, as before); --cells and
    /// --seed override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Worker threads (default: all cores); the JSON does not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// Write every row, with the seed, softfold version and all parameters, as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Directory of the corpus PNGs.
    #[arg(long, default_value = CORPUS_DIR)]
    corpus: PathBuf,
    /// Predict every target by the fold table as `softfold design --predict-only` does, without
    /// simulating: the whole corpus in about a minute; every row is then the prediction.
    #[arg(long)]
    predict_only: bool,
    /// Most chains per target, as `softfold design --chains`.
    #[arg(long, value_name = "K", default_value_t = 1)]
    chains: usize,
}

/// The report: every row and what produced it. No times or thread counts, so that it is the
/// same, byte for byte, whatever `--jobs` is.
#[derive(Serialize)]
struct CorpusReport<'a> {
    softfold_version: &'static str,
    seed: u64,
    corpus: &'a Path,
    only: Option<&'a str>,
    /// Absent when every row is predicted by the fold table (`--predict-only`).
    #[serde(skip_serializing_if = "Option::is_none")]
    backend: Option<Backend>,
    /// Every row is the fold table's prediction, nothing simulated; absent when false, so that a
    /// designed corpus's report is what it was before predictions existed.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    predict_only: bool,
    /// The most chains per target (`--chains`); absent for one, as before several existed.
    #[serde(skip_serializing_if = "Option::is_none")]
    chains_max: Option<usize>,
    parameters: &'a DesignConfig,
    targets: usize,
    designed: usize,
    succeeded: usize,
    /// Designed targets that missed although a planned layout, folded exactly, met both
    /// tolerances; the other misses no fold of the layouts tried could have avoided.
    fold_missed: usize,
    /// Targets within both tolerances, of all targets (refused ones included).
    success_rate: f64,
    /// Targets within both tolerances whose fabricated copies the fold table expects to fold
    /// within them at least `parameters.target_success` of the time (an assembly's: its union),
    /// and their share of all targets.
    robust_succeeded: usize,
    robust_success_rate: f64,
    rows: &'a [CorpusRow],
}

pub fn run(args: CorpusArgs) -> Result<()> {
    let files: Vec<PathBuf> = corpus_files(&args.corpus)?
        .into_iter()
        .filter(|f| {
            args.only
                .as_ref()
                .is_none_or(|o| target_name(f).contains(o.as_str()))
        })
        .collect();
    ensure!(!files.is_empty(), "--only matches no corpus target");
    let given = read_config(args.config.as_deref())?;
    let cfg = DesignConfig {
        max_cells: args.cells.unwrap_or(given.max_cells),
        seed: args.seed.unwrap_or(given.seed),
        ..given
    }
    .resolved();
    cfg.validate().map_err(with_flags)?;
    if let Some(out) = &args.out {
        check_destination(out, &[])?;
    }
    let model = FoldModel::builtin()?;
    let backend = Backend::Fast;
    let pool = workers::pool(args.jobs)?;

    let bar = progress::bar(
        files.len() as u64,
        if args.predict_only {
            "predicting"
        } else {
            "designing"
        },
    );
    let print = |line: String| bar.suspend(|| outln!("{line}"));
    print(if args.predict_only {
        "| target | path | chains | cells | predicted Hausdorff (pitch) | predicted IoU | entropy (bits) | best layout IoU | time (s) | predicted success | success under spread |"
    } else {
        "| target | path | chains | cells | Hausdorff (pitch) | IoU | entropy (bits) | predicted IoU | best layout IoU | time (s) | success | success under spread |"
    }.into());
    print(
        if args.predict_only {
            "|---|---|---|---|---|---|---|---|---|---|---|"
        } else {
            "|---|---|---|---|---|---|---|---|---|---|---|---|"
        }
        .into(),
    );
    let mut rows = Vec::new();
    for file in &files {
        let name = target_name(file);
        bar.set_message(name.clone());
        let started = Instant::now();
        let how = (&cfg, args.predict_only, args.chains);
        let row = design_row(name, file, how, model, backend, &pool);
        print(table_row(
            &row,
            started.elapsed().as_secs_f64(),
            args.predict_only,
        ));
        rows.push(row);
        bar.inc(1);
    }
    bar.finish_and_clear();

    let designed = rows.iter().filter(|r| r.verdict().is_some()).count();
    let succeeded = rows.iter().filter(|r| r.success()).count();
    let fold_missed = rows.iter().filter(|r| r.fold_missed()).count();
    let success_rate = succeeded as f64 / rows.len() as f64;
    outln!(
        "\n{} (Hausdorff <= {} pitch and IoU >= {}): {succeeded} of {} targets ({:.0} %); \
         {designed} designed, {} refused. Of the {} designed misses, {fold_missed} had a layout \
         that folded exactly would meet both; the other {} had none.",
        if args.predict_only {
            "Predicted success, by the fold table alone"
        } else {
            "Success"
        },
        cfg.hausdorff_tolerance_pitch,
        cfg.iou_tolerance,
        rows.len(),
        100.0 * success_rate,
        rows.len() - designed,
        designed - succeeded,
        designed - succeeded - fold_missed
    );
    let robust_succeeded = rows
        .iter()
        .filter(|r| r.robust_success(cfg.target_success))
        .count();
    let robust_success_rate = robust_succeeded as f64 / rows.len().max(1) as f64;
    outln!(
        "Within both tolerances and expected by the fold table to stay so for at least {:.0} % of \
         fabricated copies ({}{}): {robust_succeeded} of {} targets ({:.0} %).",
        100.0 * cfg.target_success,
        cfg.spread.describe(),
        if args.chains > 1 {
            "; an assembly's copies every chain drawn on its own, their union scored"
        } else {
            ""
        },
        rows.len(),
        100.0 * robust_success_rate
    );
    if args.chains > 1 {
        let used: Vec<usize> = rows.iter().filter_map(|r| r.chains).collect();
        outln!("{}", chains_used(&used, args.chains));
    }
    if args.predict_only {
        outln!(
            "{} of the {designed} predictions lie within {UNSURE_IOU_MARGIN} IoU or {UNSURE_HAUSDORFF_MARGIN_PITCH} pitch of a tolerance, where the verdict is least sure (docs/design-method.md).",
            rows.iter().filter(|r| r.predicted_near_tolerance()).count()
        );
    }
    if let Some(out) = &args.out {
        let report = CorpusReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: cfg.seed,
            corpus: &args.corpus,
            only: args.only.as_deref(),
            backend: (!args.predict_only).then_some(backend),
            predict_only: args.predict_only,
            chains_max: (args.chains > 1).then_some(args.chains),
            parameters: &cfg,
            targets: rows.len(),
            designed,
            succeeded,
            fold_missed,
            success_rate,
            robust_succeeded,
            robust_success_rate,
            rows: &rows,
        };
        write_json(out, &report)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// Loads and designs one target as `softfold design FILE` does (or predicts it, as `softfold
/// design FILE --predict-only` does, when `predict_only`); a target that does not load or that
/// the design refuses is a row with the reason.
fn design_row(
    name: String,
    file: &Path,
    (cfg, predict_only, chains): (&DesignConfig, bool, usize),
    model: &FoldModel,
    backend: Backend,
    pool: &rayon::ThreadPool,
) -> CorpusRow {
    // In the words `softfold design` would print.
    let refused = |e: anyhow::Error| Outcome::Refused {
        reason: format!("{e:#}"),
    };
    let (path, outcome) = match Shapes::load(&file.to_string_lossy()) {
        Err(e) => (None, refused(e.into())),
        Ok(shapes) if chains > 1 || !shapes.is_single() => {
            let path = shapes.is_single().then(|| shapes.whole.chain_path().ok());
            let outcome = assemble(&shapes, (cfg, predict_only, chains), model, backend, pool)
                .map(|a| Outcome::Assembled(Box::new(a)));
            let outcome = outcome.unwrap_or_else(|e| refused(with_flags(e)));
            (path.flatten().as_ref().map(PathSummary::new), outcome)
        }
        Ok(Shapes { whole: target, .. }) => match target.chain_path() {
            Err(e) => (None, refused(e.into())),
            Ok(chain_path) => {
                let path = Some(PathSummary::new(&chain_path));
                let outcome = if predict_only {
                    pool.install(|| predict(&target, cfg, model, &Reporter::silent()))
                        .map(|p| Outcome::Predicted(Box::new(predicted(&p))))
                } else {
                    pool.install(|| design(&target, cfg, model, backend, &Reporter::silent()))
                        .map(|run| Outcome::Designed(Box::new(designed(&run, cfg))))
                };
                (path, outcome.unwrap_or_else(|e| refused(with_flags(e))))
            }
        },
    };
    let chains = match &outcome {
        Outcome::Assembled(a) => Some(a.chains),
        Outcome::Refused { .. } => None,
        Outcome::Designed(_) | Outcome::Predicted(_) => Some(1),
    };
    CorpusRow {
        target: name,
        path,
        chains,
        outcome,
    }
}
