//! `softfold characterize ... --model hardware`: the hardware twin's characterizations. The rings'
//! force-deflection test against Table S1's hardware column (Fig. S1d), the contact of two cells
//! (Fig. 4d) and alpha of three (Fig. S3c) over the noise model's runs, mean and standard
//! deviation as the paper's five runs.
use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;

use super::{check_forces, level_labels, min_max, GridArgs};
use crate::cmd::output::{check_outputs, write_figure, write_json};
use crate::cmd::progress;
use softfold::characterize::hardware::{
    calibrate_rings, fold_runs, measure_ring, RingCurve, RunStats,
};
use softfold::characterize::sweep::types_for;
use softfold::render::figure::{ramp, Heatmaps, Plot};
use softfold::sim::{
    Backend, CellSpec, FoldDirection, HardwareSpread, Model, Sequence, SimConfig, Softness,
    SoftnessPreset,
};

/// The magnet forces of the twin's pair sweep, N: the hardware's 150 g magnets.
const PAIR_FORCES_N: [f64; 1] = [1.5];
/// The magnet forces of the twin's triple sweep, N: the hardware's only. Away from it the twin's
/// runs fail (docs/model.md): below it friction holds many folds, above it the softest cells do
/// not come to rest; `--forces` sweeps others.
const TRIPLE_FORCES_N: [f64; 1] = [1.5];
/// The seed of the noise model's runs.
const SEED: u64 = 0;

/// The twin's simulation parameters of a sweep: its defaults, folded until settled.
fn twin_config() -> SimConfig {
    SimConfig {
        until_settled: true,
        ..SimConfig::hardware_twin()
    }
}

/// The five presets, stiffest first, and their hardware softness (m/N).
fn presets() -> Vec<(SoftnessPreset, f64)> {
    SoftnessPreset::ALL
        .iter()
        .rev()
        .map(|&p| (p, p.hardware_softness_m_per_n()))
        .collect()
}

#[derive(Serialize)]
struct RingsReport {
    softfold_version: &'static str,
    seed: Option<u64>,
    sim: SimConfig,
    /// Each preset's ring: Table S1's softness, the measured one, its residual and the curve.
    rings: BTreeMap<&'static str, RingCurve>,
    /// The ring calibration that makes these parameters' rings measure Table S1 exactly.
    ring_calibration: Vec<[f64; 2]>,
}

pub(super) fn deflection(out: &Option<PathBuf>, png: &Option<PathBuf>) -> Result<()> {
    check_outputs(out.as_deref(), png.as_deref())?;
    let cfg = twin_config();
    let presets = presets();
    let bar = progress::bar(presets.len() as u64, "rings");
    let curves = presets
        .iter()
        .map(|(_, s)| {
            let curve = measure_ring(*s, &cfg);
            bar.inc(1);
            curve
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    eprintln!(
        "{:<10} {:>14} {:>14} {:>9} {:>14}",
        "preset", "Table S1 (m/N)", "twin (m/N)", "residual", "nonlinearity"
    );
    for ((p, s), c) in presets.iter().zip(&curves) {
        eprintln!(
            "{:<10} {:>14.2e} {:>14.3e} {:>8.1}% {:>13.1}%",
            p.name(),
            s,
            c.softness_m_per_n,
            100.0 * (c.softness_m_per_n / s - 1.0),
            100.0 * c.nonlinearity
        );
    }
    let targets: Vec<f64> = presets.iter().map(|(_, s)| *s).collect();
    let bar = progress::bar(3 * targets.len() as u64, "calibration");
    let (ring_calibration, _) = calibrate_rings(&targets, &cfg, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!("ring_calibration for these parameters: {ring_calibration:?}");
    if let Some(path) = png {
        write_figure(path, &rings_figure(&presets, &curves))?;
    }
    if let Some(path) = out {
        let rings = presets.iter().map(|(p, _)| p.name()).zip(curves).collect();
        let report = RingsReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: None,
            sim: cfg,
            rings,
            ring_calibration,
        };
        write_json(path, &report)?;
    }
    Ok(())
}

/// Force against deflection of the five rings, mm, as Fig. S1d draws them.
fn rings_figure(presets: &[(SoftnessPreset, f64)], curves: &[RingCurve]) -> String {
    let all = || curves.iter().flat_map(|c| c.points.iter());
    let (_, dhi) = min_max(all().map(|p| 1e3 * p.deflection_m));
    let (_, fhi) = min_max(all().map(|p| p.force_n));
    let mut plot = Plot::new(
        "Force-deflection of the twin's rings (Fig. S1d); dashed: Table S1's softness",
        "deflection (mm)",
        "force (N)",
        (0.0, dhi),
        (0.0, fhi),
    );
    for (i, ((p, s), c)) in presets.iter().zip(curves).enumerate() {
        let colour = ramp(i as f64 / (presets.len() - 1).max(1) as f64);
        let mut points = vec![[0.0, 0.0]];
        points.extend(c.points.iter().map(|q| [1e3 * q.deflection_m, q.force_n]));
        let label = format!("{}: {:.1e} m/N", p.name(), c.softness_m_per_n);
        plot.line(&points, colour, &label, true);
        let end = c.points.last().map_or(0.0, |q| q.force_n);
        plot.line(&[[0.0, 0.0], [1e3 * s * end, end]], colour, "", false);
    }
    plot.to_svg()
}

/// A hardware sequence of cells of the given presets whose joints fold `directions`.
fn sequence(presets: &[SoftnessPreset], directions: &[FoldDirection], force: f64) -> Sequence {
    let cells = types_for(directions)
        .into_iter()
        .zip(presets)
        .map(|(cell_type, &p)| CellSpec {
            cell_type,
            softness: Some(Softness::Preset(p)),
            pressure_constant: None,
        })
        .collect();
    Sequence {
        cells,
        magnet_force_n: force,
        sim: twin_config(),
        initial_joint_angles_deg: Vec::new(),
    }
}

#[derive(Serialize)]
struct TwinSweepReport<T> {
    softfold_version: &'static str,
    seed: u64,
    sim: SimConfig,
    spread: HardwareSpread,
    /// The presets, stiffest first, and their hardware softness, m/N.
    presets: Vec<(&'static str, f64)>,
    magnet_forces_n: Vec<f64>,
    results: T,
}

impl<T> TwinSweepReport<T> {
    fn new(forces: &[f64], spread: &HardwareSpread, results: T) -> Self {
        Self {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: SEED,
            sim: twin_config(),
            spread: spread.clone(),
            presets: presets().iter().map(|(p, s)| (p.name(), *s)).collect(),
            magnet_forces_n: forces.to_vec(),
            results,
        }
    }
}

/// Folds the sequences over the spread's runs with a progress bar.
fn runs(sequences: &[Sequence], backend: Backend, label: &str) -> Result<Vec<RunStats>> {
    let spread = HardwareSpread::default();
    let bar = progress::bar((sequences.len() * spread.runs) as u64, label);
    let stats = fold_runs(sequences, &spread, SEED, backend, &|| bar.inc(1))?;
    bar.finish_and_clear();
    Ok(stats)
}

pub(super) fn pair(args: &GridArgs, backend: Backend) -> Result<()> {
    check_outputs(args.out.as_deref(), args.png.as_deref())?;
    let forces = args.forces.clone().unwrap_or(PAIR_FORCES_N.to_vec());
    check_forces(&forces)?;
    let levels: Vec<SoftnessPreset> = presets().iter().map(|(p, _)| *p).collect();
    let mut sequences = Vec::new();
    for &force in &forces {
        for &a in &levels {
            for &b in &levels {
                sequences.push(sequence(&[a, b], &[FoldDirection::Up], force));
            }
        }
    }
    let stats = runs(&sequences, backend, "pairs")?;
    let k = levels.len();
    let grid = |f: usize, pick: &dyn Fn(&RunStats) -> f64| -> Vec<Vec<f64>> {
        (0..k)
            .map(|i| (0..k).map(|j| pick(&stats[(f * k + i) * k + j])).collect())
            .collect()
    };
    let mut results = Vec::new();
    for (f, &force) in forces.iter().enumerate() {
        let mean = grid(f, &|s| s.contact_mean[0]);
        let sd = grid(f, &|s| s.contact_sd[0]);
        eprintln!("contact fraction at {force} N, mean (sd) of {} runs; rows and columns stiffest to softest:", HardwareSpread::default().runs);
        for (m, s) in mean.iter().zip(&sd) {
            let row: Vec<String> = m
                .iter()
                .zip(s)
                .map(|(m, s)| format!("{m:.2} ({s:.2})"))
                .collect();
            eprintln!("  {}", row.join("  "));
        }
        results.push(
            serde_json::json!({"magnet_force_n": force, "contact_mean": mean, "contact_sd": sd}),
        );
    }
    if let Some(path) = &args.png {
        let labels = level_labels(
            &levels
                .iter()
                .map(|p| p.paper_softness_m_per_n())
                .collect::<Vec<_>>(),
        );
        let figure = Heatmaps {
            title: "Twin contact, mean of runs (Fig. 4d)".into(),
            x_label: "softness of cell 2, per magnet force".into(),
            y_label: "softness of cell 1".into(),
            col_labels: labels.clone(),
            row_labels: labels,
            panels: forces
                .iter()
                .enumerate()
                .map(|(f, force)| (format!("{force} N"), grid(f, &|s| s.contact_mean[0])))
                .collect(),
            value_label: "contact".into(),
        };
        write_figure(path, &figure.to_svg())?;
    }
    if let Some(path) = &args.out {
        let report = TwinSweepReport::new(&forces, &HardwareSpread::default(), (results, stats));
        write_json(path, &report)?;
    }
    Ok(())
}

pub(super) fn triple(args: &GridArgs, backend: Backend) -> Result<()> {
    check_outputs(args.out.as_deref(), args.png.as_deref())?;
    let forces = args.forces.clone().unwrap_or(TRIPLE_FORCES_N.to_vec());
    check_forces(&forces)?;
    let levels = presets();
    let mut sequences = Vec::new();
    for after in [FoldDirection::Up, FoldDirection::Down] {
        for &force in &forces {
            for (p, _) in &levels {
                sequences.push(sequence(&[*p; 3], &[FoldDirection::Up, after], force));
            }
        }
    }
    let stats = runs(&sequences, backend, "triples")?;
    let (same, opposite) = stats.split_at(stats.len() / 2);
    let k = levels.len();
    eprintln!(
        "alpha (deg), three like-folding cells, mean (sd); columns stiffest to softest ({})",
        levels
            .iter()
            .map(|(p, _)| p.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (f, force) in forces.iter().enumerate() {
        let row: Vec<String> = same[f * k..(f + 1) * k]
            .iter()
            .map(|s| format!("{:6.1} ({:.1})", s.alpha_mean_deg[0], s.alpha_sd_deg[0]))
            .collect();
        eprintln!("{force:>5.2} N: {}", row.join(" "));
    }
    if let Some(path) = &args.png {
        write_figure(path, &triple_figure(&levels, &forces, same))?;
    }
    if let Some(path) = &args.out {
        let pack = |part: &[RunStats]| -> Vec<Vec<RunStats>> {
            part.chunks(k).map(<[_]>::to_vec).collect()
        };
        let results = serde_json::json!({"same": pack(same), "opposite": pack(opposite)});
        let report = TwinSweepReport::new(&forces, &HardwareSpread::default(), results);
        write_json(path, &report)?;
    }
    Ok(())
}

/// Alpha against the normalised softness (softness over max_soft's), mean and standard deviation
/// of the runs, one line per force, as Fig. S3c draws the hardware's at 1.5 N.
fn triple_figure(levels: &[(SoftnessPreset, f64)], forces: &[f64], same: &[RunStats]) -> String {
    let softest = levels.iter().map(|(_, s)| *s).fold(0.0, f64::max);
    let k = levels.len();
    let (lo, hi) = min_max(same.iter().map(|s| s.alpha_mean_deg[0]));
    let mut plot = Plot::new(
        "Alpha of three twin cells, mean and sd of the runs (Fig. S3c)",
        "normalised softness (softness / max_soft's)",
        "alpha (deg)",
        (levels[0].1 / softest, 1.0),
        ((lo - 10.0).min(80.0), (hi + 10.0).max(150.0)),
    )
    .log_x();
    for (f, force) in forces.iter().enumerate() {
        let row = &same[f * k..(f + 1) * k];
        let points: Vec<[f64; 2]> = levels
            .iter()
            .zip(row)
            .map(|((_, s), r)| [s / softest, r.alpha_mean_deg[0]])
            .collect();
        let sd: Vec<f64> = row.iter().map(|r| r.alpha_sd_deg[0]).collect();
        let colour = ramp(f as f64 / (forces.len() - 1).max(1) as f64);
        plot.line(&points, colour, &format!("{force} N"), true);
        plot.error_bars(&points, &sd, colour);
    }
    // Labels stand left of their star, and the stiffest sits on the left axis: one label for both.
    plot.star(
        [1.0, 90.0],
        [214, 39, 40],
        "stars: the hardware's 140 and 90",
    );
    plot.star([levels[0].1 / softest, 140.0], [214, 39, 40], "");
    plot.to_svg()
}

/// The fold table's coordinates of the twin: ring stiffness from the softest preset's to the
/// stiffest's, N/m.
pub(super) fn table_coordinates(levels: usize) -> Result<Vec<f64>> {
    let model = Model::Hardware;
    Ok(softfold::numeric::log_spaced(
        model.preset_coordinate(SoftnessPreset::MaxSoft)?,
        model.preset_coordinate(SoftnessPreset::MaxStiff)?,
        levels,
    ))
}
