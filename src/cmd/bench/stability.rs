//! `softfold bench stability`: hard cases (very stiff or soft cells, long chains, large steps) on
//! each backend, with the safe-settings retry.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use rayon::prelude::*;
use serde::Serialize;

use crate::cmd::output::{check_outputs, write_json};
use softfold::sim::measure::{interpenetrations, widest_hinge_gap};
use softfold::sim::{
    fold, with_safe_settings, Backend, CellSpec, CellType, ChainModel, FoldOutcome, SafeSettings,
    SimConfig, SimError, SoftnessPreset, DEFAULT_MAGNET_FORCE_N,
};

use super::opt;
use softfold::benchmark::MIXED_TYPES;

#[derive(clap::Args)]
pub struct StabilityArgs {
    /// Write the table, with every case's parameters, as JSON here.
    #[arg(long, default_value = "stability.json")]
    out: PathBuf,
}

/// Longest run of a stability case, steps (folding and measuring).
const STABILITY_MAX_STEPS: usize = 8000;
/// Area ratios a converged fold keeps.
const CONVERGED_AREA_BAND: (f64, f64) = (0.95, 1.05);

/// A hard case: cells (type, pressure constant), magnet force and simulation parameters.
#[derive(Clone, Serialize)]
struct HardCase {
    name: &'static str,
    cells: Vec<(CellType, f64)>,
    magnet_force_n: f64,
    sim: SimConfig,
}

fn hard_cases() -> Result<Vec<HardCase>> {
    let c = |p: SoftnessPreset| p.pressure_constant();
    let stiff = c(SoftnessPreset::MaxStiff)?;
    let soft = c(SoftnessPreset::MaxSoft)?;
    let types = |n: usize| -> Vec<CellType> {
        (0..n).map(|i| MIXED_TYPES[i % MIXED_TYPES.len()]).collect()
    };
    let mixed: Vec<CellType> = types(6);
    let presets = |n: usize| -> Result<Vec<f64>> {
        (0..n)
            .map(|i| Ok(c(SoftnessPreset::ALL[i % SoftnessPreset::ALL.len()])?))
            .collect()
    };
    let uniform = |ts: &[CellType], pc: f64| ts.iter().map(|&t| (t, pc)).collect::<Vec<_>>();
    let sim = SimConfig {
        until_settled: true,
        max_steps: STABILITY_MAX_STEPS,
        ..SimConfig::default()
    };
    Ok(vec![
        HardCase {
            name: "6 x max_stiff",
            cells: uniform(&mixed, stiff),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: sim.clone(),
        },
        HardCase {
            name: "6 x 10 max_stiff",
            cells: uniform(&mixed, 10.0 * stiff),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: sim.clone(),
        },
        HardCase {
            name: "6 x max_soft, 3 N",
            cells: uniform(&mixed, soft),
            magnet_force_n: 3.0,
            sim: sim.clone(),
        },
        HardCase {
            name: "32 cells, N = 48",
            cells: types(32).into_iter().zip(presets(32)?).collect(),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: SimConfig {
                membrane_bodies: 48,
                ..sim.clone()
            },
        },
        HardCase {
            name: "12 x A (folds onto itself)",
            cells: uniform(&[CellType::A; 12], c(SoftnessPreset::Mid)?),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: sim.clone(),
        },
        HardCase {
            name: "6 mixed, dt = 1/30",
            cells: mixed.iter().copied().zip(presets(6)?).collect(),
            magnet_force_n: DEFAULT_MAGNET_FORCE_N,
            sim: SimConfig {
                dt: 1.0 / 30.0,
                ..sim
            },
        },
    ])
}

impl HardCase {
    fn model(&self) -> Result<ChainModel, SimError> {
        let cells = self
            .cells
            .iter()
            .enumerate()
            .map(|(i, &(cell_type, pc))| {
                CellSpec {
                    cell_type,
                    softness: None,
                    pressure_constant: Some(pc),
                }
                .resolve(i)
            })
            .collect::<Result<_, _>>()?;
        ChainModel::new(cells, self.magnet_force_n, self.sim.clone())
    }
}

#[derive(Serialize)]
struct StabilityRow {
    case: &'static str,
    backend: Backend,
    converged: bool,
    /// All attempts, the unstable ones included.
    wall_s: f64,
    /// Substeps of the run measured: the case's own, or the safe settings'; `null` when every
    /// attempt went unstable.
    substeps: Option<usize>,
    /// Present when the case went unstable at its own settings and was re-run with more substeps.
    safe_settings: Option<SafeSettings>,
    steps: Option<usize>,
    settled: Option<bool>,
    area_ratio_min: Option<f64>,
    area_ratio_max: Option<f64>,
    interpenetrating_pairs: Option<usize>,
    widest_hinge_gap_body_radii: Option<f64>,
    /// Every number of the outcome (centres, contacts, angles, areas, settling samples) is finite.
    all_finite: Option<bool>,
    /// Why the run did not converge: the simulator's diagnosis, or which check failed.
    diagnosis: Option<String>,
}

#[derive(Serialize)]
struct StabilityReport {
    softfold_version: &'static str,
    converged_area_band: (f64, f64),
    threads: usize,
    total_wall_s: f64,
    cases: Vec<HardCase>,
    rows: Vec<StabilityRow>,
}

fn all_finite(o: &FoldOutcome) -> bool {
    let settling = o
        .settling
        .iter()
        .flat_map(|s| [s.kinetic_energy_j, s.max_speed, s.max_cell_speed]);
    o.centers
        .iter()
        .flatten()
        .chain(&o.contact_fraction)
        .chain(&o.alpha_deg)
        .chain(&o.turning_deg)
        .chain(&o.area_ratio)
        .copied()
        .chain(settling)
        .chain(o.final_positions.iter().flat_map(|p| [p.x, p.y]))
        .all(f64::is_finite)
}

/// Folds a hard case, with more substeps if it goes unstable at its own, and checks the result.
fn stability_row(case: &HardCase, backend: Backend) -> Result<StabilityRow> {
    let started = Instant::now();
    let run = with_safe_settings(case.model()?, |model| fold(model, backend, &mut |_, _| {}));
    let mut row = StabilityRow {
        case: case.name,
        backend,
        converged: false,
        wall_s: started.elapsed().as_secs_f64(),
        substeps: None,
        safe_settings: None,
        steps: None,
        settled: None,
        area_ratio_min: None,
        area_ratio_max: None,
        interpenetrating_pairs: None,
        widest_hinge_gap_body_radii: None,
        all_finite: None,
        diagnosis: None,
    };
    let (model, o) = match run {
        Ok(run) => {
            row.substeps = Some(run.model.cfg.substeps);
            row.safe_settings = run.safe_settings;
            (run.model, run.result)
        }
        Err(e) => {
            row.diagnosis = Some(e.to_string());
            return Ok(row);
        }
    };
    let finite = all_finite(&o);
    let lo = o.area_ratio.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = o
        .area_ratio
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let overlaps = interpenetrations(&model, &o.final_positions).len();
    let (gap, _) = widest_hinge_gap(&model, &o.final_positions);
    let mut failed = Vec::new();
    if !finite {
        failed.push("a non-finite number in the outcome".to_string());
    }
    if !o.settled {
        failed.push(format!(
            "not settled: in the last {} of {} steps a cell centre moved, rigid motion taken out, \
             faster than {} m/s or farther than {} m",
            case.sim.settle_window_steps, o.steps, case.sim.settle_speed, case.sim.settle_distance
        ));
    }
    if !(lo >= CONVERGED_AREA_BAND.0 && hi <= CONVERGED_AREA_BAND.1) {
        failed.push(format!(
            "area ratio {lo:.3} to {hi:.3} outside [{}, {}]",
            CONVERGED_AREA_BAND.0, CONVERGED_AREA_BAND.1
        ));
    }
    if overlaps > 0 {
        failed.push(format!("{overlaps} interpenetrating cell pairs"));
    }
    row.converged = failed.is_empty();
    row.diagnosis = (!failed.is_empty()).then(|| failed.join("; "));
    row.steps = Some(o.steps);
    row.settled = Some(o.settled);
    row.area_ratio_min = Some(lo);
    row.area_ratio_max = Some(hi);
    row.interpenetrating_pairs = Some(overlaps);
    row.widest_hinge_gap_body_radii = Some(gap / model.body_radius);
    row.all_finite = Some(finite);
    Ok(row)
}

/// The table's last column: the diagnosis, after what made the case re-run with safe settings.
fn stability_note(r: &StabilityRow) -> String {
    let diagnosis = r.diagnosis.as_deref().unwrap_or("");
    let (Some(safe), Some(steps)) = (&r.safe_settings, r.steps) else {
        return diagnosis.to_string();
    };
    let run = format!("{} substeps ({steps} steps)", safe.substeps);
    if r.converged {
        format!("{}; converged with {run}", safe.reason)
    } else {
        format!("{}; with {run}: {diagnosis}", safe.reason)
    }
}

pub fn run(args: StabilityArgs) -> Result<()> {
    check_outputs([args.out.as_path()], [])?;
    let started = Instant::now();
    let cases = hard_cases()?;
    let jobs: Vec<(usize, Backend)> = (0..cases.len())
        .flat_map(|c| [Backend::Rapier, Backend::Fast].map(|b| (c, b)))
        .collect();
    eprintln!(
        "folding {} hard cases x 2 backends on {} threads ...",
        cases.len(),
        rayon::current_num_threads()
    );
    let rows = jobs
        .par_iter()
        .map(|&(c, b)| stability_row(&cases[c], b))
        .collect::<Result<Vec<_>>>()?;
    eprintln!(
        "{:<28} {:>7} {:>9} {:>8} {:>7} {:>7} {:>13} {:>6} {:>5}  diagnosis",
        "case", "backend", "converged", "substeps", "steps", "wall s", "area ratio", "gap/r", "NaN"
    );
    for r in &rows {
        let area = match (r.area_ratio_min, r.area_ratio_max) {
            (Some(lo), Some(hi)) => format!("{lo:.3}-{hi:.3}"),
            _ => "-".into(),
        };
        eprintln!(
            "{:<28} {:>7} {:>9} {:>8} {:>7} {:>7.1} {:>13} {:>6} {:>5}  {}",
            r.case,
            r.backend.name(),
            if r.converged { "yes" } else { "no" },
            r.substeps.map_or("-".into(), |s| s.to_string()),
            r.steps.map_or("-".into(), |s| s.to_string()),
            r.wall_s,
            area,
            opt(r.widest_hinge_gap_body_radii, 2),
            r.all_finite.map_or("-", |f| if f { "no" } else { "YES" }),
            stability_note(r)
        );
    }
    let total_wall_s = started.elapsed().as_secs_f64();
    let report = StabilityReport {
        softfold_version: env!("CARGO_PKG_VERSION"),
        converged_area_band: CONVERGED_AREA_BAND,
        threads: rayon::current_num_threads(),
        total_wall_s,
        cases,
        rows,
    };
    write_json(&args.out, &report)?;
    eprintln!("{total_wall_s:.1} s in all; wrote {}", args.out.display());
    Ok(())
}
