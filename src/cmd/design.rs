//! `softfold design`: target shape in, verified cell sequence out.
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};

use super::chains::{self, ChainsRun};
use super::choice::{BackendArg, SoftnessArg};
use super::output::{check_destinations, write_each};
use super::prediction;
use super::progress;
use super::workers;
use crate::cmd::stdout::outln;
use softfold::characterize::FoldModel;
use softfold::design::job::{DesignJob, Designed};
use softfold::design::overlay::pictures;
use softfold::design::{
    CancelFlag, DesignConfig, DesignError, DesignWarning, Reporter, SoftnessMode,
};
use softfold::shape::Shapes;
use softfold::sim::Backend;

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
    /// Re-simulate K perturbed copies of the design (each cell's softness and the magnet force
    /// x U(0.9, 1.1)) and report the fraction within the error tolerance (0: none).
    #[arg(long, value_name = "K", default_value_t = 0)]
    robustness: usize,
    /// Stop after the search and report what the fold table predicts its best design folds to
    /// (prediction.json, prediction.svg, prediction.png), in about a second and without any
    /// simulation (so --backend does not apply); `softfold simulate prediction.json` folds it.
    #[arg(long, conflicts_with = "robustness")]
    predict_only: bool,
    /// Most chains: where one chain cannot fold the target (a stroke walked twice, a corner
    /// sharper than a cell turns), cut it into up to K pieces, a chain each, using the fewest
    /// that meet both tolerances. A target of several shapes gets one chain per shape at least
    /// [default: 1].
    #[arg(long, value_name = "K", default_value_t = 1)]
    chains: usize,
}

/// The files a design writes into its output directory.
const OUTPUT_FILES: [&str; 4] = ["design.json", "overlay.svg", "overlay.png", "fold.gif"];

pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    let shapes = Shapes::load(&args.target)?;
    let cfg = read_config(args.config.as_deref())?.overridden(
        args.cells,
        args.softness.map(SoftnessMode::from),
        args.seed,
    );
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
        if args.robustness > 0 {
            bail!("--robustness copies one chain; it does not apply to a design of several chains (--chains, or a target of several shapes)");
        }
        let request = ChainsRun {
            shapes: &shapes,
            cfg: &job.cfg,
            max_chains: args.chains,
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
    let model = FoldModel::builtin()?;
    let pool = workers::pool(args.jobs)?;
    let bar = progress::design_bar();
    let reporter = Reporter::new(|p| progress::show_design(&bar, p), CancelFlag::default());
    let run = pool.install(|| job.design(&target, model, &reporter));
    bar.finish_and_clear();
    let run = run.map_err(with_flags)?;
    let bar = progress::bar(job.robustness.copies as u64, "robustness");
    let designed = pool.install(|| job.perturb(run, &target, &|| bar.inc(1)));
    bar.finish_and_clear();
    let designed = designed?;
    let total_s = started.elapsed().as_secs_f64();
    let report = job.report_json(&designed, &target, total_s)?;
    let contents = [report.clone().into_bytes()]
        .into_iter()
        .chain(pictures(&designed.run, &target)?)
        .collect::<Vec<_>>();
    write_each(&outputs, &contents)?;
    if args.json {
        outln!("{}", report.trim_end());
    }
    print_summary(&designed, &dir, total_s);
    print_warnings(&designed.run.warnings);
    Ok(())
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

fn read_config(path: Option<&Path>) -> Result<DesignConfig> {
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

fn print_summary(designed: &Designed, dir: &Path, total_s: f64) {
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
    if let Some(r) = robust {
        let h = |x: Option<f64>| x.map_or("-".into(), |x| format!("{x:.2}"));
        let failed = r.hausdorff_pitch.iter().filter(|h| h.is_none()).count();
        let p = &r.perturbation;
        eprintln!(
            "robustness perturbations: {}; {}; {}",
            p.softness, p.magnet_force, p.joint_noise
        );
        eprintln!(
            "robustness: {}/{} perturbed copies within {:.2} pitch Hausdorff and IoU {:.2} ({:.0}%); Hausdorff median {}, worst {} pitch{}{}",
            r.within(),
            r.copies,
            r.hausdorff_tolerance_pitch,
            r.iou_tolerance,
            100.0 * r.within_tolerance_fraction,
            h(r.median_hausdorff_pitch()),
            h(r.worst_hausdorff_pitch()),
            if failed > 0 {
                format!(", {failed} failed to simulate")
            } else {
                String::new()
            },
            if r.clamped_softness_values > 0 {
                format!(
                    ", {} softness values clamped to the calibrated range",
                    r.clamped_softness_values
                )
            } else {
                String::new()
            },
        );
    }
    let robust_time = if robust.is_some() {
        format!(", robustness {robustness_s:.1} s")
    } else {
        String::new()
    };
    eprintln!(
        "screened on the {} ({})",
        run.screening.model.describe(),
        run.screening.reason
    );
    if run.forces_screened.len() > 1 {
        let forces: Vec<String> = run
            .forces_screened
            .iter()
            .map(|f| match (f.screened, f.misfit) {
                (_, Some(m)) => format!("{:?} N: {m:.2}", f.magnet_force_n),
                (true, None) => format!("{:?} N: nothing folded", f.magnet_force_n),
                (false, None) => format!(
                    "{:?} N: not screened, the fold table's best {:.2}",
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
        "time: {total_s:.1} s (search {:.1} s, screening {:.1} s, verification {:.1} s{robust_time}); written to {}",
        run.timing.search_s,
        run.timing.screening_s,
        run.timing.verification_s,
        dir.display()
    );
}
