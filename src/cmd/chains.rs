//! `softfold design TARGET --chains K` and a target of several shapes: several chains designed
//! (or predicted, with `--predict-only`), their assembly scored, written and summarized
//! (`softfold::design::chains`).
use std::path::{Path, PathBuf};

use anyhow::Result;

use super::design::{copy_scores_line, print_warnings, with_flags, with_remedy};
use super::output::{check_destinations, json_bytes, write_each};
use super::stdout::outln;
use super::{progress, workers};
use softfold::characterize::FoldModel;
use softfold::design::chains::copies::assembly_robustness;
use softfold::design::chains::one_pitch::OnePitch;
use softfold::design::chains::pictures::assembly_pictures;
use softfold::design::chains::report::AssemblyReport;
use softfold::design::chains::score::AssemblyScore;
use softfold::design::chains::{design_chains, predict_chains, Assembly, ChainFold};
use softfold::design::robustness::{CopyScores, RobustnessConfig};
use softfold::design::{CancelFlag, DesignConfig, DesignWarning, Reporter};
use softfold::shape::Shapes;
use softfold::sim::Backend;

/// The files a design of several chains writes into its output directory.
const DESIGN_FILES: [&str; 6] = [
    "design.json",
    "overlay.svg",
    "overlay.png",
    "assembly.svg",
    "assembly.png",
    "fold.gif",
];
/// The files a prediction of several chains writes: beside a design's, not over them.
const PREDICTION_FILES: [&str; 5] = [
    "prediction.json",
    "prediction.svg",
    "prediction.png",
    "prediction-assembly.svg",
    "prediction-assembly.png",
];

/// How a run of several chains is asked for.
pub struct ChainsRun<'a> {
    pub shapes: &'a Shapes,
    pub cfg: &'a DesignConfig,
    pub max_chains: usize,
    /// The fabricated copies of the assembly to simulate (none when `copies` is 0).
    pub copies: &'a RobustnessConfig,
    pub backend: Backend,
    pub predict_only: bool,
    pub jobs: Option<usize>,
    pub json: bool,
}

/// Designs (or predicts) the chains and writes their files into `dir`, none of them over one of
/// `inputs`.
pub fn run(request: ChainsRun, (dir, inputs): (&Path, &[&Path])) -> Result<()> {
    let names: &[&str] = if request.predict_only {
        &PREDICTION_FILES
    } else {
        &DESIGN_FILES
    };
    let outputs: Vec<PathBuf> = names.iter().map(|f| dir.join(f)).collect();
    check_destinations(outputs.iter().map(PathBuf::as_path), inputs)?;
    let model = FoldModel::builtin()?;
    let pool = workers::pool(request.jobs)?;
    let bar = progress::design_bar();
    let reporter = Reporter::new(|p| progress::show_design(&bar, p), CancelFlag::default());
    let (shapes, cfg, k) = (request.shapes, request.cfg, request.max_chains);
    let assembly = pool.install(|| {
        if request.predict_only {
            predict_chains(shapes, cfg, k, model, &reporter)
        } else {
            design_chains(shapes, cfg, k, model, request.backend, &reporter)
        }
    });
    let assembly = assembly.map_err(with_flags)?;
    let designed = (&shapes.whole, cfg);
    let robustness = pool
        .install(|| {
            assembly_robustness(
                &assembly,
                designed,
                request.backend,
                request.copies,
                &reporter,
            )
        })
        .map_err(with_flags)?;
    bar.finish_and_clear();
    let report = AssemblyReport::new(&assembly, shapes, cfg, request.backend)?
        .with_robustness(robustness.as_ref());
    let contents: Vec<Vec<u8>> = [json_bytes(&report)?]
        .into_iter()
        .chain(assembly_pictures(
            &assembly,
            shapes,
            robustness.as_ref().map(|(r, _)| r),
        )?)
        .collect();
    write_each(&outputs, &contents)?;
    if request.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    }
    print_summary(&assembly, cfg, dir);
    eprintln!("{}", estimate_line(&assembly.estimate));
    if let Some((r, seconds)) = &robustness {
        let chains = r.misses_at_chain.iter().enumerate();
        let misses = chains.map(|(k, &n)| (format!("chain {}", k + 1), n));
        let line = copy_scores_line(&r.scores, r.estimate_inside_interval, misses);
        eprintln!("{line} ({seconds:.1} s)");
    }
    for (k, c) in assembly.chains.iter().enumerate() {
        for w in own_warnings(&c.chain.fold) {
            eprintln!("warning: chain {}: {}", k + 1, with_remedy(w));
        }
    }
    print_warnings(&assembly.warnings);
    Ok(())
}

/// The summary line of the fold table's estimate of the assembly's success.
fn estimate_line(e: &CopyScores) -> String {
    let [lo, hi] = e.interval_95;
    format!(
        "success under the spread, by the fold table: {:.1} % of {} copies of the assembly \
         within both tolerances (95 %: {:.1} to {:.1} %; every chain drawn on its own; release \
         bends and damping are left to --robustness)",
        100.0 * e.within_fraction,
        e.copies,
        100.0 * lo,
        100.0 * hi
    )
}

/// A chain's own design's warnings.
fn own_warnings(fold: &ChainFold) -> &[DesignWarning] {
    match fold {
        ChainFold::Designed(run) => &run.warnings,
        ChainFold::Predicted(p) => &p.warnings,
        ChainFold::Laid(_) => &[],
    }
}

fn print_summary(assembly: &Assembly, cfg: &DesignConfig, dir: &Path) {
    let how = if assembly.predicted_only {
        "predicted by the fold table, not simulated"
    } else {
        "each verified by full simulation"
    };
    eprintln!(
        "{} chains (at most {}), {how}:",
        assembly.chains.len(),
        assembly.max_chains
    );
    for (k, c) in assembly.chains.iter().enumerate() {
        let own = c.chain.fold.score();
        let kind = match &c.chain.fold {
            ChainFold::Laid(_) => ", laid (too short to fold)",
            _ => "",
        };
        eprintln!(
            "  chain {} ({}): {} cells, magnets of {:?} N{kind}; own fit Hausdorff {:.2} pitch, IoU {:.2}; in the assembly {:.2} / {:.2}",
            k + 1,
            c.chain.target.name(),
            c.chain.fold.layout().cells(),
            c.chain.fold.sequence().magnet_force_n,
            own.hausdorff_pitch,
            own.iou,
            c.placed.score.hausdorff_pitch,
            c.placed.score.iou,
        );
    }
    for s in &assembly.shapes {
        let tried: Vec<String> = s
            .attempts
            .iter()
            .map(|a| {
                let p = a.predicted.as_ref();
                let v = a.verified.as_ref();
                let fit = |s: Option<&softfold::design::chains::score::AssemblyScore>| {
                    s.map_or("-".to_string(), |s| {
                        format!("{:.2} / {:.2}", s.hausdorff_pitch, s.iou)
                    })
                };
                format!(
                    "{} chain(s): predicted {}, verified {}",
                    a.chains,
                    fit(p),
                    fit(v)
                )
            })
            .collect();
        eprintln!(
            "  shape {}: {} chain(s), Hausdorff {:.2} pitch, IoU {:.2} ({})",
            s.name,
            s.chains.len(),
            s.score.hausdorff_pitch,
            s.score.iou,
            tried.join("; ")
        );
    }
    if let Some(o) = &assembly.one_pitch {
        eprintln!("  {}", one_pitch_line(o));
    }
    let v = &assembly.score;
    eprintln!(
        "assembly: {} cells, Hausdorff {:.2} pitch, IoU {:.2}: {} (Hausdorff <= {} pitch, IoU >= {}); deepest overlap between chains {}",
        v.cells,
        v.hausdorff_pitch,
        v.iou,
        if v.within_tolerances {
            "meets both tolerances"
        } else {
            "does not meet both tolerances"
        },
        cfg.hausdorff_tolerance_pitch,
        cfg.iou_tolerance,
        v.overlap
            .map_or("none".to_string(), |o| format!("{:.2} pitch (chains {} and {})", o.depth_pitch, o.chains[0] + 1, o.chains[1] + 1)),
    );
    eprintln!(
        "time: {:.1} s; written to {}",
        assembly.total_s,
        dir.display()
    );
}

/// What the separate shapes designed again near one pitch gave, or why they were not.
fn one_pitch_line(o: &OnePitch) -> String {
    let scores = |s: &AssemblyScore| format!("{:.3} / {:.3}", s.hausdorff_pitch, s.iou);
    let names = o.redesigned.join(", ");
    let at = format!(
        "near chain {}'s pitch ({:.2} target units)",
        o.from_chain + 1,
        o.pitch_target
    );
    let predicted = o.predicted.as_ref().map(|p| {
        format!(
            "the fold table predicted {} against {} at their own pitches",
            scores(&p.near_pitch),
            scores(&p.own_pitches)
        )
    });
    match &o.near_pitch {
        Some(n) => format!(
            "at their own pitches the shapes' union scored {}; with {names} designed again {at} {}{}: {} kept",
            scores(&o.own_pitches),
            scores(n),
            predicted.map(|p| format!(" ({p})")).unwrap_or_default(),
            if o.kept { "the latter" } else { "the former" },
        ),
        None => format!(
            "at their own pitches the shapes' union scored {}; {names} not designed again {at}: {}, no fewer misses",
            scores(&o.own_pitches),
            predicted.unwrap_or_default(),
        ),
    }
}
