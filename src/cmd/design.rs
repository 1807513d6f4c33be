//! `softfold design`: target shape in, verified cell sequence out.
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;

use super::output::{check_destinations, json_bytes, write_all};
use super::progress;
use super::workers;
use softfold::characterize::FoldModel;
use softfold::design::fabrication::{fabricate, CellFabrication};
use softfold::design::robustness::{robustness, Robustness, RobustnessConfig};
use softfold::design::screening::ScreenPick;
use softfold::design::verify::{ShapeScore, ENTROPY_BIN_DEG};
use softfold::design::{design, DesignConfig, DesignRun, ForceScreened, SoftnessMode, Timing};
use softfold::render::{self, Picture, Primitive, HAUSDORFF_VIOLET, PATH_GREEN, TARGET_FILL};
use softfold::shape::{kabsch, Target};
use softfold::sim::SimSetting;
use softfold::sim::{Backend, CellSpec, FoldDirection, SafeSettings, SimConfig};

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
    softness: Option<SoftnessMode>,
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
    backend: Backend,
    /// Design parameters as JSON (the `parameters` object of a design.json: any field of it, the
    /// rest default; unknown fields are an error). --cells, --softness and --seed override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Re-simulate K perturbed copies of the design (each cell's softness and the magnet force
    /// x U(0.9, 1.1)) and report the fraction within the error tolerance (0: none).
    #[arg(long, value_name = "K", default_value_t = 0)]
    robustness: usize,
}

/// `design.json`: the sequence in the `SEQ.json` schema (cells, magnet_force_n, sim) plus
/// everything needed to judge and rebuild it.
#[derive(Serialize)]
pub(crate) struct DesignReport<'a> {
    /// Marks the file as a design, so `softfold simulate` takes its sequence.
    softfold_design: u32,
    softfold_version: &'static str,
    seed: u64,
    cells: &'a [CellSpec],
    magnet_force_n: f64,
    sim: &'a SimConfig,
    parameters: &'a DesignConfig,
    backend: Backend,
    target: TargetReport,
    directions: Vec<FoldDirection>,
    required_turning_deg: &'a [f64],
    /// The fold table's prediction of this sequence.
    predicted: &'a ShapeScore,
    /// The simulator setting that folded the screened candidates, and why it was chosen.
    screening: &'a ScreenPick,
    /// The best screened design at every magnet force tried (screening model): the design's
    /// `magnet_force_n` is the best one's, or that of one within `force_tie_margin` of it which
    /// the verification folded better.
    magnet_forces_screened: &'a [ForceScreened],
    /// The full simulation of this sequence from the straight chain.
    verification: Verification<'a>,
    fabrication: Vec<CellFabrication>,
    warnings: &'a [String],
    /// The design re-simulated under perturbations (`--robustness K`); absent when K = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    robustness: Option<&'a Robustness>,
    timing: TimingReport<'a>,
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
}

#[derive(Serialize)]
struct TimingReport<'a> {
    #[serde(flatten)]
    stages: &'a Timing,
    /// Seconds spent on the perturbed copies (0 without `--robustness`).
    robustness_s: f64,
    total_s: f64,
}

/// The files a design writes into its output directory.
const OUTPUT_FILES: [&str; 4] = ["design.json", "overlay.svg", "overlay.png", "fold.gif"];

pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    let target = Target::load(&args.target)?;
    let mut cfg = read_config(args.config.as_deref())?;
    cfg.max_cells = args.cells.unwrap_or(cfg.max_cells);
    cfg.softness = args.softness.unwrap_or(cfg.softness);
    cfg.seed = args.seed.unwrap_or(cfg.seed);
    // Everything that can be refused is refused before the search, which takes a minute.
    cfg.validate()?;
    let rcfg = RobustnessConfig::new(args.robustness, cfg.seed, cfg.hausdorff_tolerance_pitch);
    rcfg.validate()?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(safe_name(target.name())));
    let outputs: Vec<PathBuf> = OUTPUT_FILES.iter().map(|f| dir.join(f)).collect();
    check_destinations(outputs.iter().map(PathBuf::as_path))?;
    let model = FoldModel::builtin()?;
    let pool = workers::pool(args.jobs)?;
    let bar = progress::bar(
        (cfg.generations * cfg.magnet_forces_n.len()) as u64,
        "searching",
    );
    let run = pool.install(|| design(&target, &cfg, model, args.backend, &|| bar.inc(1)));
    bar.finish_and_clear();
    let run = run?;
    let robust_started = Instant::now();
    let robust = if args.robustness > 0 {
        let bar = progress::bar(rcfg.copies as u64, "robustness");
        let result = pool.install(|| {
            robustness(
                &run.verified.sequence,
                run.scale,
                &run.layout,
                &target,
                args.backend,
                &rcfg,
                &|| bar.inc(1),
            )
        });
        bar.finish_and_clear();
        Some(result?)
    } else {
        None
    };
    let robustness_s = robust_started.elapsed().as_secs_f64();
    let total_s = started.elapsed().as_secs_f64();

    let times = (robustness_s, total_s);
    let report = report(&run, &target, &cfg, args.backend, robust.as_ref(), times)?;
    let contents = [json_bytes(&report)?]
        .into_iter()
        .chain(pictures(&run, &target)?)
        .collect::<Vec<_>>();
    let files: Vec<(&Path, &[u8])> = outputs
        .iter()
        .map(PathBuf::as_path)
        .zip(contents.iter().map(Vec::as_slice))
        .collect();
    write_all(&files)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    print_summary(&run, robust.as_ref(), &dir, times);
    Ok(())
}

fn read_config(path: Option<&Path>) -> Result<DesignConfig> {
    let Some(path) = path else {
        return Ok(DesignConfig::default());
    };
    let name = path.display();
    let text = softfold::input::read_text(path)?;
    softfold::input::check_unique_keys(&text)
        .and_then(|()| serde_json::from_str(&text))
        .with_context(|| format!("{name}: not a design configuration"))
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

pub(crate) fn report<'a>(
    run: &'a DesignRun,
    target: &Target,
    cfg: &'a DesignConfig,
    backend: Backend,
    robustness: Option<&'a Robustness>,
    (robustness_s, total_s): (f64, f64),
) -> Result<DesignReport<'a>> {
    let seq = &run.verified.sequence;
    let model = seq.model()?;
    let types: Vec<_> = seq.cells.iter().map(|c| c.cell_type).collect();
    let directions = types.windows(2).map(|w| w[0].fold_towards(w[1])).collect();
    let fabrication = model
        .cells
        .iter()
        .map(|c| fabricate(c.cell_type, c.softness_m_per_n))
        .collect();
    let cell_diameter_m = 2.0 * model.cfg.cell_outer_radius();
    Ok(DesignReport {
        softfold_design: 1,
        softfold_version: env!("CARGO_PKG_VERSION"),
        seed: cfg.seed,
        cells: &seq.cells,
        magnet_force_n: seq.magnet_force_n,
        sim: &seq.sim,
        parameters: cfg,
        backend,
        target: TargetReport {
            name: target.name().to_string(),
            scale_target_per_m: run.scale,
            pitch_target: run.layout.pitch,
            path_trim_pitches: run.layout.trim_pitches,
            hardware_m_per_target: model.cfg.hardware_cell_diameter_m
                / (cell_diameter_m * run.scale),
        },
        directions,
        required_turning_deg: &run.layout.required_deg,
        predicted: &run.predicted,
        screening: &run.screening,
        magnet_forces_screened: &run.forces_screened,
        verification: Verification {
            score: &run.verified.score,
            entropy_bin_deg: ENTROPY_BIN_DEG,
            settled: run.verified.outcome.settled,
            steps: run.verified.outcome.steps,
            model: SimSetting {
                backend,
                membrane_bodies: model.cfg.membrane_bodies,
                substeps: model.cfg.substeps,
            }
            .describe(),
            safe_settings: run.verified.safe_settings.as_ref(),
            candidates_hausdorff_pitch: &run.candidates_verified,
        },
        fabrication,
        warnings: &run.warnings,
        robustness,
        timing: TimingReport {
            stages: &run.timing,
            robustness_s,
            total_s,
        },
    })
}

/// The target region, the designed path and the simulated chain over it.
fn overlay(run: &DesignRun, target: &Target, positions: &[softfold::sim::Vec2]) -> Result<Picture> {
    let model = run.verified.sequence.model()?;
    let mut picture = Picture::default();
    picture.push(Primitive::Region {
        loops: target.outline(),
        fill: TARGET_FILL,
    });
    let sim_centres: Vec<[f64; 2]> = softfold::sim::measure::cell_centres(&model, positions)
        .iter()
        .map(|c| [c.x * run.scale, c.y * run.scale])
        .collect();
    let motion = kabsch(&sim_centres, &run.layout.points)?;
    let scale = run.scale;
    render::add_chain(
        &mut picture,
        &model,
        positions,
        &|p| motion.apply([p[0] * scale, p[1] * scale]),
        scale,
    );
    picture.push(Primitive::Polyline {
        points: run.layout.points.clone(),
        stroke: PATH_GREEN,
        stroke_width: 0.08 * run.layout.pitch,
    });
    for p in &run.layout.points {
        picture.push(Primitive::Disc {
            centre: *p,
            radius: 0.08 * run.layout.pitch,
            fill: PATH_GREEN,
            stroke: None,
        });
    }
    add_hausdorff_mark(&mut picture, target, &run.verified.score, run.layout.pitch);
    Ok(picture)
}

/// Where the verified Hausdorff distance is attained: a dot there and a circle of that radius,
/// which reaches the nearest cell centre (or, around a cell centre, the centreline) and has
/// nothing nearer inside.
fn add_hausdorff_mark(picture: &mut Picture, target: &Target, score: &ShapeScore, pitch: f64) {
    let [cx, cy] = target.from_source(score.hausdorff_farthest_target);
    let radius = score.hausdorff_pitch * pitch;
    let circle = (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            [cx + radius * a.cos(), cy + radius * a.sin()]
        })
        .collect();
    picture.push(Primitive::Polyline {
        points: circle,
        stroke: HAUSDORFF_VIOLET,
        stroke_width: 0.03 * pitch,
    });
    picture.push(Primitive::Disc {
        centre: [cx, cy],
        radius: 0.06 * pitch,
        fill: HAUSDORFF_VIOLET,
        stroke: None,
    });
}

/// The overlay as SVG and PNG and the fold's animation, in the order of [`OUTPUT_FILES`].
fn pictures(run: &DesignRun, target: &Target) -> Result<[Vec<u8>; 3]> {
    let picture = overlay(run, target, &run.verified.outcome.final_positions)?;
    let bounds = picture.bounds(0.3 * run.layout.pitch);
    let model = run.verified.sequence.model()?;
    Ok([
        render::to_svg(&picture, bounds, 800).into_bytes(),
        render::encode_png(&render::rasterize(&picture, bounds, 800))?,
        render::fold_animation(&model, &run.verified.frames, 480)?,
    ])
}

fn print_summary(
    run: &DesignRun,
    robust: Option<&Robustness>,
    dir: &Path,
    (robustness_s, total_s): (f64, f64),
) {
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
            "robustness: {}/{} perturbed copies within {:.2} pitch Hausdorff ({:.0}%); median {}, worst {} pitch{}{}",
            r.within(),
            r.copies,
            r.hausdorff_tolerance_pitch,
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
            "magnet force: best screened misfit (RMSD + Hausdorff + weighted 1 - IoU) at {}",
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
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
}
