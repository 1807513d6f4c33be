//! `softfold characterize`: the paper's characterization sweeps (Fig. S1, Fig. 4, Fig. S3) and the
//! fold lookup table built from them. Every sweep runs its folds in parallel (`--jobs`); results
//! do not depend on the number of threads.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};

use super::choice::{BackendArg, ModelArg};
use super::output::{check_destinations, check_outputs, write_json};
use super::progress;
use super::workers;
use softfold::characterize::generate::{generate_table, TableGrid};
use softfold::characterize::TABLE_SPREAD_FORCES_N;
use softfold::numeric::log_spaced;
use softfold::sim::cell::SoftnessPreset;
use softfold::sim::{Backend, Model, SimConfig};

mod deflection;
mod hardware;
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
    /// Cell model: the paper's simulator, or the twin of the fabricated cells (its rings
    /// against Table S1's hardware column, its pairs and triples over the noise model's runs).
    #[arg(long, value_enum, default_value = "paper", global = true)]
    model: ModelArg,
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
    /// Magnet forces between two connectors in contact, N [default: 0.5,1,1.5,2,2.5,3; with
    /// --model hardware 1.5 for pairs (the hardware's magnets), 0.5,1,1.5,2,3 for triples].
    #[arg(long, value_delimiter = ',')]
    forces: Option<Vec<f64>>,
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
    /// 1.5, the stronger 3 it may be asked for, and 10 % either side of each for the fabrication
    /// spread).
    #[arg(long, value_delimiter = ',', default_values_t = TABLE_SPREAD_FORCES_N)]
    forces: Vec<f64>,
    /// Pressure-constant levels per cell, log-spaced from max_soft to max_stiff.
    #[arg(long, default_value_t = 8)]
    levels: usize,
    /// Where to write the table [default: data/fold_table.json; with --model hardware
    /// data/hardware_fold_table.json].
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
struct AllArgs {
    /// Directory for the JSON files and pictures [default: out/characterize; with --model
    /// hardware out/characterize-hardware].
    #[arg(long)]
    dir: Option<PathBuf>,
}

/// The paper model's default magnet forces of the pair and triple sweeps, N.
const PAPER_FORCES_N: [f64; 6] = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];

impl GridArgs {
    /// The forces given, or the paper model's defaults.
    fn paper_forces(&self) -> Vec<f64> {
        self.forces.clone().unwrap_or(PAPER_FORCES_N.to_vec())
    }
}

pub fn run(args: Args) -> Result<()> {
    let pool = workers::pool(args.jobs)?;
    let backend = Backend::from(args.backend);
    let model = Model::from(args.model);
    pool.install(|| match (args.sweep, model) {
        (Sweep::Deflection(a), Model::Paper) => deflection(&a.out, &a.png),
        (Sweep::Deflection(a), Model::Hardware) => hardware::deflection(&a.out, &a.png),
        (Sweep::Pair(a), Model::Paper) => pair(&a, backend),
        (Sweep::Pair(a), Model::Hardware) => hardware::pair(&a, backend),
        (Sweep::Triple(a), Model::Paper) => triple(&a, backend),
        (Sweep::Triple(a), Model::Hardware) => hardware::triple(&a, backend),
        (Sweep::Table(a), model) => table(&a, backend, model),
        (Sweep::All(a), model) => all(&a, backend, model),
        (Sweep::Study(a), Model::Paper) => study(&a),
        (Sweep::Study(_), Model::Hardware) => {
            anyhow::bail!("the study of free parameters is the paper model's")
        }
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

fn all(args: &AllArgs, backend: Backend, model: Model) -> Result<()> {
    let started = Instant::now();
    let dir = args.dir.clone().unwrap_or_else(|| match model {
        Model::Paper => PathBuf::from("out/characterize"),
        Model::Hardware => PathBuf::from("out/characterize-hardware"),
    });
    let file = |name: &str| Some(dir.join(name));
    let path = |name: &str| dir.join(name);
    let figures = match model {
        Model::Paper => ["s1.png", "fig4.png", "s3.png"],
        Model::Hardware => ["s1d.png", "fig4d.png", "s3c.png"],
    };
    check_outputs(
        ["deflection.json", "pair.json", "triple.json"]
            .map(path)
            .iter()
            .map(PathBuf::as_path),
        figures.map(path).iter().map(PathBuf::as_path),
    )?;
    let grid = GridArgs {
        forces: None,
        levels: 5,
        out: file("pair.json"),
        png: file("fig4.png"),
    };
    let triple_grid = GridArgs {
        out: file("triple.json"),
        png: file("s3.png"),
        ..grid.clone()
    };
    match model {
        Model::Paper => {
            deflection(&file("deflection.json"), &file("s1.png"))?;
            pair(&grid, backend)?;
            triple(&triple_grid, backend)?;
        }
        Model::Hardware => {
            hardware::deflection(&file("deflection.json"), &file("s1d.png"))?;
            hardware::pair(
                &GridArgs {
                    png: file("fig4d.png"),
                    ..grid
                },
                backend,
            )?;
            hardware::triple(
                &GridArgs {
                    png: file("s3c.png"),
                    ..triple_grid
                },
                backend,
            )?;
        }
    }
    eprintln!(
        "all sweeps done in {:.0} s; results in {}",
        started.elapsed().as_secs_f64(),
        dir.display()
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

fn table(args: &TableArgs, backend: Backend, model: Model) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| match model {
        Model::Paper => PathBuf::from("data/fold_table.json"),
        Model::Hardware => PathBuf::from("data/hardware_fold_table.json"),
    });
    check_outputs([out.as_path()], [])?;
    let mut grid = TableGrid::fabricable(&args.forces, args.levels)?;
    let cfg = match model {
        Model::Paper => TableGrid::sim_config(),
        Model::Hardware => {
            grid.pressure_constants = hardware::table_coordinates(args.levels)?;
            SimConfig {
                until_settled: true,
                ..SimConfig::hardware_twin()
            }
        }
    };
    let bar = progress::bar(grid.runs() as u64, "table");
    let started = Instant::now();
    let table = generate_table(&grid, &cfg, backend, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!(
        "{} three-cell folds in {:.0} s",
        grid.runs(),
        started.elapsed().as_secs_f64()
    );
    write_json(&out, &table)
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
