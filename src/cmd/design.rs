//! `softfold design`: target shape in, verified cell sequence out.
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};

use super::chains::{self, ChainsRun};
use super::choice::{BackendArg, ModelArg, SoftnessArg};
use super::output::{check_destinations, write_each};
use super::prediction;
use super::progress;
use super::workers;
use crate::cmd::stdout::outln;
use softfold::characterize::FoldModel;
use softfold::design::estimate::{mattering_most, SuccessEstimate, Tolerance};
use softfold::design::job::{DesignJob, Designed};
use softfold::design::overlay::pictures;
use softfold::design::robustness::{CopyScores, Robustness};
use softfold::design::{
    CancelFlag, DesignConfig, DesignError, DesignWarning, Reporter, ScreenSkip, SoftnessMode,
};
use softfold::shape::Shapes;
use softfold::sim::{Backend, Model};

#[derive(clap::Args)]
pub struct Args {
    /// A built-in target (see `softfold targets`) or a PNG, SVG or JSON polyline file.
    #[arg(default_value = "E")]
    target: String,
    /// Most cells the chain may have; the search may use fewer [default: 16].
    #[arg(long)]
    cells: Option<usize>,
    /// Softness values a cell may take [default: continuous].
    #[arg(long, value_enum)]
    softness: Option<SoftnessArg>,
    /// Seed of the search; the same seed gives the same design.json (timing aside) [default: 0].
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// Output directory (default out/<target>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also print design.json on stdout.
    #[arg(long)]
    json: bool,
    /// Integrator of the verification (fast: converged at the defaults and checked against
    /// rapier by `softfold bench convergence`; rapier: the reference, needs 16 to 32 substeps).
    #[arg(long, value_enum, default_value = "fast")]
    backend: BackendArg,
    /// Design parameters as JSON (the `parameters` object of a design.json: any field of it, the
    /// rest default; unknown fields are an error). --cells, --softness and --seed override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Also simulate K fabricated copies of the design, drawn from the fabrication spread
    /// (`spread` of the parameters: softness per cell, magnet force, release bends, damping),
    /// and report the fraction within both tolerances with its 95 % interval (0: none; the fold
    /// table's estimate is always made).
    #[arg(long, value_name = "K", default_value_t = 0)]
    robustness: usize,
    /// Stop after the search and report what the fold table predicts its best design folds to
    /// (prediction.json, prediction.svg, prediction.png), in about a second and without any
    /// simulation (so --backend does not apply); `softfold simulate prediction.json` folds it.
    #[arg(long, conflicts_with = "robustness")]
    predict_only: bool,
    /// Most chains: where one chain cannot fold the target (a stroke walked twice, a corner
    /// sharper than a cell turns, too little margin for the fabrication spread), cut it into up
    /// to K pieces, a chain each, using the fewest that meet both tolerances at the target
    /// success. A target of several shapes gets one chain per shape at least
    /// [default: 1].
    #[arg(long, value_name = "K", default_value_t = 1)]
    chains: usize,
    /// Cell model to design for [default: the --config file's, "paper" unless its `sim` says
    /// "model": "hardware"]: the hardware twin searches its own fold table
    /// (data/hardware_fold_table.json), verifies on the twin and reports each cell's PDMS ring.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
}

/// The files a design writes into its output directory.
const OUTPUT_FILES: [&str; 4] = ["design.json", "overlay.svg", "overlay.png", "fold.gif"];

pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    let shapes = Shapes::load(&args.target)?;
    let mut cfg = read_config(args.config.as_deref())?.overridden(
        args.cells,
        args.softness.map(SoftnessMode::from),
        args.seed,
    );
    if let Some(model) = args.model.map(Model::from) {
        cfg.sim = cfg.sim.with_model(model);
    }
    let job =
        DesignJob::new(cfg, args.robustness, Backend::from(args.backend)).map_err(with_flags)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(safe_name(shapes.whole.name())));
    let inputs: Vec<&Path> = [Path::new(&args.target)]
        .into_iter()
        .chain(args.config.as_deref())
        .collect();
    if !shapes.is_single() || args.chains != 1 {
        if !job.cfg.sim.model.is_paper() {
            bail!("a design of several chains (--chains, or a target of several shapes) is the paper model's; --model hardware designs one chain");
        }
        let request = ChainsRun {
            shapes: &shapes,
            cfg: &job.cfg,
            max_chains: args.chains,
            copies: &job.robustness,
            backend: Backend::from(args.backend),
            predict_only: args.predict_only,
            jobs: args.jobs,
            json: args.json,
        };
        return chains::run(request, (&dir, &inputs));
    }
    let target = shapes.whole;
    if args.predict_only {
        return prediction::run(
            &target,
            &job.cfg,
            (&dir, &inputs),
            args.jobs,
            args.json,
            started,
        );
    }
    let outputs: Vec<PathBuf> = OUTPUT_FILES.iter().map(|f| dir.join(f)).collect();
    check_destinations(outputs.iter().map(PathBuf::as_path), &inputs)?;
    let model = FoldModel::builtin_for(job.cfg.sim.model)?;
    let pool = workers::pool(args.jobs)?;
    let bar = progress::design_bar();
    let reporter = Reporter::new(|p| progress::show_design(&bar, p), CancelFlag::default());
    let designed = pool.install(|| {
        let run = job.design(&target, model, &reporter)?;
        job.perturb(run, &target, &reporter)
    });
    bar.finish_and_clear();
    let designed = designed.map_err(with_flags)?;
    let total_s = started.elapsed().as_secs_f64();
    let report = job.report_json(&designed, &target, total_s)?;
    let contents = [report.clone().into_bytes()]
        .into_iter()
        .chain(pictures(
            &designed.run,
            &target,
            designed.robustness.as_ref(),
        )?)
        .collect::<Vec<_>>();
    write_each(&outputs, &contents)?;
    if args.json {
        outln!("{}", report.trim_end());
    }
    print_summary(&designed, &job.cfg, &dir, total_s);
    print_warnings(&designed.run.warnings);
    let score = &designed.run.verified.score;
    print_chains_hint(
        &job.cfg,
        (score.hausdorff_pitch, score.iou),
        designed.run.estimate.fraction,
    );
    Ok(())
}

/// Where one chain of the paper's cells misses a tolerance, or the fold table expects fewer
/// than the target success of its copies (`success`, a fraction) within both, says that several
/// chains may not: the way out of a stroke walked twice or a turn beyond the cells' folds.
pub(crate) fn print_chains_hint(
    cfg: &DesignConfig,
    (hausdorff_pitch, iou): (f64, f64),
    success: f64,
) {
    if !cfg.sim.model.is_paper() {
        return;
    }
    let why = if !cfg.within_tolerance(hausdorff_pitch, iou) {
        "one chain misses the tolerances here".to_string()
    } else if success < cfg.target_success {
        format!(
            "one chain is expected to survive the fabrication spread in {:.0} % of copies here, \
             fewer than the {:.0} % asked",
            100.0 * success,
            100.0 * cfg.target_success
        )
    } else {
        return;
    };
    eprintln!(
        "hint: {why}; --chains 3 lets the design cut the target into up to three chains where \
         one cannot fold it (a stroke walked twice, a turn beyond the cells' folds)"
    );
}

/// A design error in this command's words: with the flag that fixes it.
pub(crate) fn with_flags(e: DesignError) -> anyhow::Error {
    match e {
        DesignError::TooManyCells { .. } => anyhow!("{e} (raise --cells)"),
        DesignError::TooManyCopies { copies, allowed } => anyhow!(
            "invalid design parameters: --robustness must be at most {allowed} copies, got {copies}"
        ),
        e => e.into(),
    }
}

/// A design warning in this command's words: with the flag that avoids it, if one does.
pub(crate) fn with_remedy(w: &DesignWarning) -> String {
    match w {
        DesignWarning::SofterThanHardware { .. } => {
            format!("{w} (--softness presets avoids this)")
        }
        _ => w.to_string(),
    }
}

/// Prints `warnings` on stderr, one line each, in this command's words.
pub(crate) fn print_warnings(warnings: &[DesignWarning]) {
    for w in warnings {
        eprintln!("warning: {}", with_remedy(w));
    }
}

pub(crate) fn read_config(path: Option<&Path>) -> Result<DesignConfig> {
    let Some(path) = path else {
        return Ok(DesignConfig::default());
    };
    let text = softfold::input::read_text(path)?;
    DesignConfig::from_json(&text)
        .with_context(|| format!("{}: not a design configuration", path.display()))
}

/// A directory name for a target: its name without path separators.
fn safe_name(name: &str) -> String {
    let stem = Path::new(name)
        .file_stem()
        .map_or(name.to_string(), |s| s.to_string_lossy().into_owned());
    stem.chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn print_summary(designed: &Designed, cfg: &DesignConfig, dir: &Path, total_s: f64) {
    let (run, robust) = (&designed.run, designed.robustness.as_ref());
    let robustness_s = designed.robustness_s;
    let v = &run.verified.score;
    let p = &run.predicted;
    eprintln!("{} cells, magnets of {:?} N; verified by full simulation: RMSD {:.2} pitch, Hausdorff {:.2} pitch, IoU {:.2}, curvature entropy {:.2} bits",
        run.verified.sequence.cells.len(), run.verified.sequence.magnet_force_n, v.rmsd_pitch, v.hausdorff_pitch, v.iou, v.entropy_bits);
    eprintln!(
        "fold-table prediction: RMSD {:.2} pitch, Hausdorff {:.2} pitch, IoU {:.2}",
        p.rmsd_pitch, p.hausdorff_pitch, p.iou
    );
    eprintln!("fabrication spread: {}", cfg.spread.describe());
    eprintln!("{}", estimate_line(&run.estimate));
    if let Some(r) = robust {
        eprintln!("{}", copies_line(r));
    }
    let robust_time = if robust.is_some() {
        format!(", robustness {robustness_s:.1} s")
    } else {
        String::new()
    };
    for pick in &run.screening {
        eprintln!(
            "screened {:?} N on the {} ({})",
            pick.magnet_force_n,
            pick.model.describe(),
            pick.reason
        );
    }
    if run.forces_screened.len() > 1 {
        let forces: Vec<String> = run
            .forces_screened
            .iter()
            .map(|f| match (f.skipped, f.misfit) {
                (_, Some(m)) => format!("{:?} N: {m:.2}", f.magnet_force_n),
                (None, None) => format!("{:?} N: nothing folded", f.magnet_force_n),
                (Some(ScreenSkip::FarBehind), None) => format!(
                    "{:?} N: not screened, the fold table's best {:.2}",
                    f.magnet_force_n, f.table_misfit
                ),
                (Some(ScreenSkip::NotNeeded), None) => format!(
                    "{:?} N: not screened, a fallback the design did not need (the fold table's best {:.2})",
                    f.magnet_force_n, f.table_misfit
                ),
            })
            .collect();
        eprintln!(
            "magnet force: best screened misfit (Hausdorff + weighted 1 - IoU + weighted RMSD) at {}",
            forces.join("; ")
        );
    }
    eprintln!(
        "time: {total_s:.1} s (search {:.1} s, screening {:.1} s, verification {:.1} s, estimate {:.1} s{robust_time}); written to {}",
        run.timing.search_s,
        run.timing.screening_s,
        run.timing.verification_s,
        run.timing.estimate_s,
        dir.display()
    );
}

/// Percent of a fraction, for the summary.
fn pct(x: f64) -> f64 {
    100.0 * x
}

/// The summary line of the fold table's success estimate.
pub(crate) fn estimate_line(e: &SuccessEstimate) -> String {
    let [lo, hi] = e.interval_95;
    let limiting = e.limiting();
    let most = e.sensitivity.as_ref().map_or(String::new(), |s| {
        let named: Vec<String> = mattering_most(s, limiting, 3)
            .iter()
            .map(|c| {
                c.cell
                    .map_or("the magnet force".into(), |i| format!("cell {i}"))
            })
            .collect();
        if named.is_empty() {
            String::new()
        } else {
            let score = match limiting {
                Tolerance::Iou => "IoU",
                Tolerance::Hausdorff => "Hausdorff distance",
            };
            format!(
                "; the copies' {score} varies most with {}",
                named.join(", ")
            )
        }
    });
    // Without forces either side of the design's in the table, the copies' force is held: the
    // estimate then leaves out what varies their IoU most on the letters.
    let force = if e.magnet_force_varied {
        ""
    } else {
        ", and the magnet force too (the fold table holds no force either side of the design's)"
    };
    format!(
        "success under the spread, by the fold table: {:.1} % of {} copies within both tolerances \
         (95 %: {:.1} to {:.1} %; release bends and damping are left to --robustness{force}){most}",
        pct(e.fraction),
        e.samples,
        pct(lo),
        pct(hi)
    )
}

/// The summary line of the simulated copies.
fn copies_line(r: &Robustness) -> String {
    let cells = r.misses_at_cell.iter().enumerate();
    let mut line = copy_scores_line(
        &r.scores,
        r.estimate_inside_interval,
        cells.map(|(i, &n)| (format!("cell {i}"), n)),
    );
    if r.clamped_softness_values > 0 {
        line += &format!(
            "; {} softness values clamped to the calibrated range",
            r.clamped_softness_values
        );
    }
    line
}

/// The summary line of simulated copies' `scores`, whether the fold table's estimate lies
/// inside their interval (`estimate_inside`), and the parts the misses lie most at (`misses`:
/// each part's count).
pub(crate) fn copy_scores_line(
    scores: &CopyScores,
    estimate_inside: bool,
    misses: impl Iterator<Item = (String, usize)>,
) -> String {
    let f = |x: Option<f64>| x.map_or("-".into(), |x| format!("{x:.3}"));
    let [lo, hi] = scores.interval_95;
    let about_interval = if estimate_inside {
        "; the fold table's estimate lies inside it"
    } else {
        "; the fold table's estimate lies outside it"
    };
    let mut line = format!(
        "simulated copies: {}/{} within both tolerances ({:.0} %, 95 %: {:.0} to {:.0} %\
         {about_interval}); Hausdorff median {}, worst {} pitch; IoU median {}, worst {}",
        scores.within,
        scores.copies,
        pct(scores.within_fraction),
        pct(lo),
        pct(hi),
        f(scores.median_hausdorff_pitch),
        f(scores.worst_hausdorff_pitch),
        f(scores.median_iou),
        f(scores.worst_iou),
    );
    let misses: Vec<String> = misses
        .filter(|(_, n)| *n > 0)
        .map(|(part, n)| format!("{part} ({n})"))
        .collect();
    if !misses.is_empty() {
        line += &format!("; the misses lie most at {}", misses.join(", "));
    }
    if scores.failed > 0 {
        line += &format!("; {} failed to simulate", scores.failed);
    }
    line
}
