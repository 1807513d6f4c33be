//! `softfold characterize`: the paper's characterization sweeps (Fig. S1, Fig. 4, Fig. S3) and the
//! fold lookup table built from them. Every sweep runs its folds in parallel (`--jobs`); results
//! do not depend on the number of threads.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};

use super::choice::BackendArg;
use super::output::{check_destinations, check_outputs, write_json};
use super::progress;
use super::workers;
use softfold::characterize::generate::{generate_table, TableGrid};
use softfold::characterize::TABLE_SPREAD_FORCES_N;
use softfold::numeric::log_spaced;
use softfold::sim::cell::SoftnessPreset;
use softfold::sim::Backend;

mod deflection;
mod pair;
mod triple;

use crate::cmd::stdout::outln;
use deflection::deflection;
use pair::pair;
use triple::triple;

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
    /// 1.5, and 10 % either side of each for the fabrication spread).
    #[arg(long, value_delimiter = ',', default_values_t = TABLE_SPREAD_FORCES_N)]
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
    let text = softfold::input::read_text(&args.file)?;
    let plan: Study = softfold::input::from_json_object(&text)
        .with_context(|| format!("{} is not a study", args.file.display()))?;
    check_forces(&plan.forces_n)?;
    anyhow::ensure!(!plan.candidates.is_empty(), "the study has no candidates");
    if let Some(out) = &args.out {
        check_destinations([out.as_path()], &[args.file.as_path()])?;
    }
    let bar = progress::bar(
        (plan.candidates.len() * plan.forces_n.len() * 4) as u64,
        "study",
    );
    let results = study::run(&plan, &|| bar.inc(1))?;
    bar.finish_and_clear();
    outln!("| candidate | C max_soft, max_stiff (N) | widest alpha range at (N) | alpha 3 x max_soft (deg) | alpha 3 x max_stiff (deg) | contact 2 x max_soft | contact 2 x max_stiff |");
    outln!("|---|---|---|---|---|---|---|");
    outln!(
        "| paper | | {} | {} | {} | {} | {} |",
        paper::WIDEST_RANGE_FORCE_N,
        paper::ALPHA_MAX_SOFT_DEG,
        paper::ALPHA_MAX_STIFF_DEG,
        paper::CONTACT_MAX_SOFT,
        paper::CONTACT_MAX_STIFF
    );
    for r in &results {
        let w = r.at_widest();
        outln!(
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
    let path = |name: &str| args.dir.join(name);
    check_outputs(
        ["deflection.json", "pair.json", "triple.json"]
            .map(path)
            .iter()
            .map(PathBuf::as_path),
        ["s1.png", "fig4.png", "s3.png"]
            .map(path)
            .iter()
            .map(PathBuf::as_path),
    )?;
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
        anyhow::bail!("magnet forces must be positive numbers of N, got {f:?}");
    }
    Ok(())
}

fn table(args: &TableArgs, backend: Backend) -> Result<()> {
    check_outputs([args.out.as_path()], [])?;
    let grid = TableGrid::fabricable(&args.forces, args.levels)?;
    let bar = progress::bar(grid.runs() as u64, "table");
    let started = Instant::now();
    let cfg = TableGrid::sim_config();
    let table = generate_table(&grid, &cfg, backend, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!(
        "{} three-cell folds in {:.0} s",
        grid.runs(),
        started.elapsed().as_secs_f64()
    );
    write_json(&args.out, &table)
}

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
