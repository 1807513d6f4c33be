//! `softfold characterize`: the paper's characterization sweeps (Fig. S1, Fig. 4, Fig. S3) and the
//! fold lookup table built from them. Every sweep runs its folds in parallel (`--jobs`); results
//! do not depend on the number of threads.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;

use super::choice::BackendArg;
use super::output::{write_figure, write_json};
use super::progress;
use super::workers;
use softfold::characterize::calibration::{self, DeflectionCurve, PresetCalibration};
use softfold::characterize::generate::{generate_table, TableGrid};
use softfold::characterize::sweep::{chain, fold_all};
use softfold::characterize::TABLE_MAGNET_FORCES_N;
use softfold::numeric::log_spaced;
use softfold::render::figure::{ramp, Heatmaps, Plot};
use softfold::sim::cell::{pressure_constant_for_softness, SoftnessPreset};
use softfold::sim::{Backend, FoldDirection, SimConfig};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    sweep: Sweep,
    /// Worker threads (default: all cores). Results are identical for any value.
    #[arg(long, global = true)]
    jobs: Option<usize>,
    /// Integrator (fast: converged at the defaults; rapier needs 16 to 32 substeps).
    #[arg(long, value_enum, default_value = "fast", global = true)]
    backend: BackendArg,
}

#[derive(clap::Subcommand)]
enum Sweep {
    /// Force-deflection of single cells (Fig. S1b) and the softness of each pressure constant.
    Deflection(DeflectionArgs),
    /// Contact fraction of two cells vs softness and magnet force (Fig. 4b/c).
    Pair(GridArgs),
    /// Angle alpha of three cells vs softness and magnet force (Fig. S3b), same and opposite folds.
    Triple(GridArgs),
    /// The fold lookup table the design search uses (`data/fold_table.json`).
    Table(TableArgs),
    /// Deflection, pair and triple at the paper's resolution, into one directory.
    All(AllArgs),
    /// Candidate models (simulation parameters and calibration window, a JSON file) folded at
    /// the paper's extreme softness and set against the paper's numbers.
    Study(StudyArgs),
}

#[derive(clap::Args)]
struct StudyArgs {
    /// The study: `{"forces_n": [...], "candidates": [{"name", "sim", "window"}, ...]}`.
    file: PathBuf,
    /// Write every candidate's calibration and folds as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
struct DeflectionArgs {
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long)]
    png: Option<PathBuf>,
}

#[derive(clap::Args, Clone)]
struct GridArgs {
    /// Magnet forces between two connectors in contact, N.
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.5,2,2.5,3")]
    forces: Vec<f64>,
    /// Softness levels per cell: 5 = the paper's presets; otherwise log-spaced from max_stiff to max_soft.
    #[arg(long, default_value_t = 5)]
    levels: usize,
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long)]
    png: Option<PathBuf>,
}

#[derive(clap::Args)]
struct TableArgs {
    /// Magnet forces of the table, N (default: the forces the design chooses among, 0.5 and
    /// 1.5).
    #[arg(long, value_delimiter = ',', default_values_t = TABLE_MAGNET_FORCES_N)]
    forces: Vec<f64>,
    /// Pressure-constant levels per cell, log-spaced from max_soft to max_stiff.
    #[arg(long, default_value_t = 8)]
    levels: usize,
    /// Where to write the table.
    #[arg(long, default_value = "data/fold_table.json")]
    out: PathBuf,
}

#[derive(clap::Args)]
struct AllArgs {
    /// Directory for the JSON files and pictures.
    #[arg(long, default_value = "out/characterize")]
    dir: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let pool = workers::pool(args.jobs)?;
    let backend = Backend::from(args.backend);
    pool.install(|| match args.sweep {
        Sweep::Deflection(a) => deflection(&a.out, &a.png),
        Sweep::Pair(a) => pair(&a, backend),
        Sweep::Triple(a) => triple(&a, backend),
        Sweep::Table(a) => table(&a, backend),
        Sweep::All(a) => all(&a, backend),
        Sweep::Study(a) => study(&a),
    })
}

fn study(args: &StudyArgs) -> Result<()> {
    use softfold::characterize::study::{self, paper, Study};
    let text = std::fs::read_to_string(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    let plan: Study = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a study", args.file.display()))?;
    check_forces(&plan.forces_n)?;
    anyhow::ensure!(!plan.candidates.is_empty(), "the study has no candidates");
    let bar = progress::bar(
        (plan.candidates.len() * plan.forces_n.len() * 4) as u64,
        "study",
    );
    let results = study::run(&plan, &|| bar.inc(1))?;
    bar.finish_and_clear();
    println!("| candidate | C max_soft, max_stiff (N) | widest alpha range at (N) | alpha 3 x max_soft (deg) | alpha 3 x max_stiff (deg) | contact 2 x max_soft | contact 2 x max_stiff |");
    println!("|---|---|---|---|---|---|---|");
    println!(
        "| paper | | {} | {} | {} | {} | {} |",
        paper::WIDEST_RANGE_FORCE_N,
        paper::ALPHA_MAX_SOFT_DEG,
        paper::ALPHA_MAX_STIFF_DEG,
        paper::CONTACT_MAX_SOFT,
        paper::CONTACT_MAX_STIFF
    );
    for r in &results {
        let w = r.at_widest();
        println!(
            "| {} | {:.1}, {:.0} | {} | {:.1} | {:.1} | {:.2} | {:.2} |",
            r.candidate.name,
            r.max_soft_pressure_constant,
            r.max_stiff_pressure_constant,
            r.widest_alpha_range_force_n,
            w.alpha_max_soft_deg,
            w.alpha_max_stiff_deg,
            w.contact_max_soft_pair,
            w.contact_max_stiff_pair
        );
    }
    if let Some(path) = &args.out {
        write_json(path, &results)?;
    }
    Ok(())
}

fn all(args: &AllArgs, backend: Backend) -> Result<()> {
    let started = Instant::now();
    let file = |name: &str| Some(args.dir.join(name));
    deflection(&file("deflection.json"), &file("s1.png"))?;
    let grid = GridArgs {
        forces: vec![0.5, 1.0, 1.5, 2.0, 2.5, 3.0],
        levels: 5,
        out: file("pair.json"),
        png: file("fig4.png"),
    };
    pair(&grid, backend)?;
    triple(
        &GridArgs {
            out: file("triple.json"),
            png: file("s3.png"),
            ..grid
        },
        backend,
    )?;
    eprintln!(
        "all sweeps done in {:.0} s; results in {}",
        started.elapsed().as_secs_f64(),
        args.dir.display()
    );
    Ok(())
}

/// Softness values of a sweep, m/N, stiffest first.
fn softness_levels(levels: usize) -> Result<Vec<f64>> {
    anyhow::ensure!(levels >= 2, "--levels must be at least 2");
    if levels == SoftnessPreset::ALL.len() {
        return Ok(SoftnessPreset::ALL
            .iter()
            .rev()
            .map(|p| p.paper_softness_m_per_n())
            .collect());
    }
    Ok(log_spaced(
        SoftnessPreset::MaxStiff.paper_softness_m_per_n(),
        SoftnessPreset::MaxSoft.paper_softness_m_per_n(),
        levels,
    ))
}

fn check_forces(forces: &[f64]) -> Result<()> {
    anyhow::ensure!(!forces.is_empty(), "give at least one magnet force");
    if let Some(f) = forces.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        anyhow::bail!("magnet forces must be positive numbers of N, got {f}");
    }
    Ok(())
}

// ---- deflection (Fig. S1) ----

#[derive(Serialize)]
struct DeflectionReport {
    softfold_version: &'static str,
    seed: Option<u64>,
    sim: SimConfig,
    window: calibration::Window,
    curves: Vec<DeflectionCurve>,
    /// Pressure constant giving each preset its Table S1 softness, interpolated log-log.
    presets: std::collections::BTreeMap<&'static str, PresetCalibration>,
}

fn deflection(out: &Option<PathBuf>, png: &Option<PathBuf>) -> Result<()> {
    let window = calibration::Window::default();
    let constants = calibration::sweep_pressure_constants();
    let bar = progress::bar(constants.len() as u64, "deflection");
    let curves = calibration::measure_curves(&constants, &window, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!("{:>10} {:>14}", "C (N)", "softness (m/N)");
    for c in &curves {
        eprintln!(
            "{:>10.2} {:>14.4e}",
            c.pressure_constant, c.softness_m_per_n
        );
    }
    let mut presets = std::collections::BTreeMap::new();
    for (p, preset) in calibration::calibrate_presets(&curves, &window)? {
        eprintln!(
            "preset {:<9} softness {:.1e} m/N -> C = {:.1} N, measured again {:.3e} m/N",
            p.name(),
            preset.softness_m_per_n,
            preset.pressure_constant,
            preset.measured_softness_m_per_n
        );
        presets.insert(p.name(), preset);
    }
    if let Some(path) = png {
        write_figure(path, &deflection_figure(&curves, &presets))?;
    }
    if let Some(path) = out {
        let report = DeflectionReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: None,
            sim: calibration::calibration_config(),
            window,
            curves,
            presets,
        };
        write_json(path, &report)?;
    }
    Ok(())
}

fn deflection_figure(
    curves: &[DeflectionCurve],
    presets: &std::collections::BTreeMap<&'static str, PresetCalibration>,
) -> String {
    let all = || curves.iter().flat_map(|c| c.points.iter());
    let (dlo, dhi) = min_max(all().map(|p| p.deflection_m));
    let (flo, fhi) = min_max(all().map(|p| p.force_n));
    let mut plot = Plot::new(
        "Force-deflection of single cells (Fig. S1b)",
        "deflection (simulation m)",
        "force (N)",
        (dlo, dhi),
        (flo, fhi),
    )
    .log_y();
    for (i, c) in curves.iter().enumerate() {
        let points: Vec<[f64; 2]> = c
            .points
            .iter()
            .map(|p| [p.deflection_m, p.force_n])
            .collect();
        let label = format!(
            "C={:.0} N: {:.1e} m/N",
            c.pressure_constant, c.softness_m_per_n
        );
        plot.line(
            &points,
            ramp(i as f64 / (curves.len() - 1).max(1) as f64),
            &label,
            true,
        );
    }
    // The presets, each marked at the end of its own (re-measured) curve.
    for (name, preset) in presets {
        if let Some(last) = preset.points.last() {
            plot.star([last.deflection_m, last.force_n], [214, 39, 40], name);
        }
    }
    plot.to_svg()
}

// ---- pair (Fig. 4) ----

#[derive(Serialize)]
struct PairForce {
    magnet_force_n: f64,
    /// `contact_fraction[i][j]`: cell 1 at softness level i, cell 2 at level j.
    contact_fraction: Vec<Vec<f64>>,
    min: f64,
    max: f64,
    range: f64,
}

#[derive(Serialize)]
struct PairReport {
    softfold_version: &'static str,
    seed: Option<u64>,
    sim: SimConfig,
    softness_levels_m_per_n: Vec<f64>,
    forces: Vec<PairForce>,
    /// The force with the widest range of contact fraction over softness pairs, N.
    widest_range_force_n: f64,
}

fn pair(args: &GridArgs, backend: Backend) -> Result<()> {
    check_forces(&args.forces)?;
    let levels = softness_levels(args.levels)?;
    let cfg = SimConfig::default();
    let mut models = Vec::new();
    for &force in &args.forces {
        for &s1 in &levels {
            for &s2 in &levels {
                let c = [
                    pressure_constant_for_softness(s1)?,
                    pressure_constant_for_softness(s2)?,
                ];
                models.push(chain(&c, &[FoldDirection::Up], force, &cfg)?);
            }
        }
    }
    let bar = progress::bar(models.len() as u64, "pairs");
    let outcomes = fold_all(&models, backend, &|| bar.inc(1));
    bar.finish_and_clear();
    let k = levels.len();
    let mut forces = Vec::new();
    for (fi, &force) in args.forces.iter().enumerate() {
        let grid = (0..k)
            .map(|i| {
                (0..k)
                    .map(|j| {
                        Ok(outcomes[(fi * k + i) * k + j]
                            .as_ref()
                            .map_err(|e| anyhow::anyhow!("{e}"))?
                            .contact_fraction[0])
                    })
                    .collect::<Result<Vec<f64>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        let (min, max) = min_max(grid.iter().flatten().copied());
        forces.push(PairForce {
            magnet_force_n: force,
            contact_fraction: grid,
            min,
            max,
            range: max - min,
        });
    }
    let widest = forces
        .iter()
        .max_by(|a, b| a.range.total_cmp(&b.range))
        .map_or(f64::NAN, |f| f.magnet_force_n);
    eprintln!("{:>8} {:>8} {:>8} {:>8}", "force N", "min", "max", "range");
    for f in &forces {
        eprintln!(
            "{:>8.2} {:>8.3} {:>8.3} {:>8.3}",
            f.magnet_force_n, f.min, f.max, f.range
        );
    }
    eprintln!("widest range of contact fraction at {widest} N");
    if let Some(path) = &args.png {
        let figure = Heatmaps {
            title: "Contact fraction of two folded cells (Fig. 4b)".into(),
            x_label: "softness of cell 2, per magnet force".into(),
            y_label: "softness of cell 1".into(),
            col_labels: level_labels(&levels),
            row_labels: level_labels(&levels),
            panels: forces
                .iter()
                .map(|f| {
                    (
                        format!("{} N", f.magnet_force_n),
                        f.contact_fraction.clone(),
                    )
                })
                .collect(),
            value_label: "contact".into(),
        };
        write_figure(path, &figure.to_svg())?;
    }
    if let Some(path) = &args.out {
        write_json(
            path,
            &PairReport {
                softfold_version: env!("CARGO_PKG_VERSION"),
                seed: None,
                sim: cfg,
                softness_levels_m_per_n: levels,
                forces,
                widest_range_force_n: widest,
            },
        )?;
    }
    Ok(())
}

// ---- triple (Fig. S3) ----

#[derive(Serialize)]
struct TripleReport {
    softfold_version: &'static str,
    seed: Option<u64>,
    sim: SimConfig,
    softness_levels_m_per_n: Vec<f64>,
    magnet_forces_n: Vec<f64>,
    /// `alpha_same_deg[force][level]`: three cells of one softness, both joints folding up.
    alpha_same_deg: Vec<Vec<f64>>,
    /// `alpha_opposite_deg[force][level]`: first joint up, second down.
    alpha_opposite_deg: Vec<Vec<f64>>,
    /// The force with the widest range of alpha (same folds) over softness, N.
    widest_range_force_n: f64,
}

fn triple(args: &GridArgs, backend: Backend) -> Result<()> {
    check_forces(&args.forces)?;
    let levels = softness_levels(args.levels)?;
    let cfg = SimConfig::default();
    let mut models = Vec::new();
    for after in [FoldDirection::Up, FoldDirection::Down] {
        for &force in &args.forces {
            for &s in &levels {
                let c = pressure_constant_for_softness(s)?;
                models.push(chain(&[c, c, c], &[FoldDirection::Up, after], force, &cfg)?);
            }
        }
    }
    let bar = progress::bar(models.len() as u64, "triples");
    let outcomes = fold_all(&models, backend, &|| bar.inc(1));
    bar.finish_and_clear();
    let alphas = outcomes
        .into_iter()
        .map(|o| {
            o.map(|o| o.alpha_deg[0])
                .map_err(|e| anyhow::anyhow!("{e}"))
        })
        .collect::<Result<Vec<f64>>>()?;
    let (same, opposite) = alphas.split_at(alphas.len() / 2);
    let rows = |v: &[f64]| {
        v.chunks(levels.len())
            .map(<[f64]>::to_vec)
            .collect::<Vec<_>>()
    };
    let (same, opposite) = (rows(same), rows(opposite));
    let ranges: Vec<f64> = same
        .iter()
        .map(|r| {
            let (lo, hi) = min_max(r.iter().copied());
            hi - lo
        })
        .collect();
    let widest = ranges
        .iter()
        .zip(&args.forces)
        .max_by(|a, b| a.0.total_cmp(b.0))
        .map_or(f64::NAN, |x| *x.1);
    eprintln!(
        "alpha (deg), same folds; rows = force, columns = softness {:?} m/N",
        levels
            .iter()
            .map(|s| format!("{s:.1e}"))
            .collect::<Vec<_>>()
    );
    for (f, r) in args.forces.iter().zip(&same) {
        eprintln!(
            "{f:>6.2} N: {}",
            r.iter().map(|a| format!("{a:6.1}")).collect::<String>()
        );
    }
    eprintln!("alpha (deg), opposite folds:");
    for (f, r) in args.forces.iter().zip(&opposite) {
        eprintln!(
            "{f:>6.2} N: {}",
            r.iter().map(|a| format!("{a:6.1}")).collect::<String>()
        );
    }
    let (lo, hi) = min_max(same.iter().flatten().copied());
    eprintln!("alpha from {lo:.1} to {hi:.1} deg (paper: 87 to 148); widest range at {widest} N");
    if let Some(path) = &args.png {
        write_figure(
            path,
            &triple_figure(&levels, &args.forces, &same, &opposite),
        )?;
    }
    if let Some(path) = &args.out {
        let report = TripleReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: None,
            sim: cfg,
            softness_levels_m_per_n: levels,
            magnet_forces_n: args.forces.clone(),
            alpha_same_deg: same,
            alpha_opposite_deg: opposite,
            widest_range_force_n: widest,
        };
        write_json(path, &report)?;
    }
    Ok(())
}

/// Alpha against softness, one line per force, for same (solid) and opposite folds.
fn triple_figure(
    levels: &[f64],
    forces: &[f64],
    same: &[Vec<f64>],
    opposite: &[Vec<f64>],
) -> String {
    let (lo, hi) = min_max(levels.iter().copied());
    let (alo, ahi) = min_max(same.iter().chain(opposite).flatten().copied());
    let mut plot = Plot::new(
        "Angle alpha of three cells (Fig. S3b)",
        "softness of the three cells (m/N)",
        "alpha (deg)",
        (lo, hi),
        (alo.min(80.0), ahi.max(180.0)),
    )
    .log_x();
    for (k, (f, row)) in forces.iter().zip(same).enumerate() {
        let points: Vec<[f64; 2]> = levels.iter().zip(row).map(|(s, a)| [*s, *a]).collect();
        plot.line(
            &points,
            ramp(k as f64 / (forces.len() - 1).max(1) as f64),
            &format!("{f} N, same folds"),
            true,
        );
    }
    for (k, row) in opposite.iter().enumerate() {
        let points: Vec<[f64; 2]> = levels.iter().zip(row).map(|(s, a)| [*s, *a]).collect();
        plot.line(
            &points,
            ramp(k as f64 / (forces.len() - 1).max(1) as f64),
            if k == 0 { "opposite folds" } else { "" },
            false,
        );
    }
    plot.to_svg()
}

// ---- table ----

fn table(args: &TableArgs, backend: Backend) -> Result<()> {
    check_forces(&args.forces)?;
    anyhow::ensure!(args.levels >= 2, "--levels must be at least 2");
    let mut forces = args.forces.clone();
    forces.sort_by(f64::total_cmp);
    forces.dedup();
    // The fabricable range: the hardware's softest and stiffest rings. Softer cells fold no
    // further (three max_soft cells are within 3 deg of the floor of about 94 deg), stiffer ones
    // hardly straighten a fold more.
    let pressure_constants = log_spaced(
        SoftnessPreset::MaxSoft.pressure_constant()?,
        SoftnessPreset::MaxStiff.pressure_constant()?,
        args.levels,
    );
    let grid = TableGrid {
        magnet_forces_n: forces,
        pressure_constants,
    };
    let bar = progress::bar(grid.runs() as u64, "table");
    let started = Instant::now();
    let cfg = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let table = generate_table(&grid, &cfg, backend, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!(
        "{} three-cell folds in {:.0} s",
        grid.runs(),
        started.elapsed().as_secs_f64()
    );
    write_json(&args.out, &table)
}

// ---- figure helpers ----

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

fn level_labels(levels: &[f64]) -> Vec<String> {
    levels
        .iter()
        .map(|s| {
            SoftnessPreset::ALL
                .iter()
                .find(|p| p.paper_softness_m_per_n() == *s)
                .map_or(format!("{s:.1e}"), |p| p.name().to_string())
        })
        .collect()
}
