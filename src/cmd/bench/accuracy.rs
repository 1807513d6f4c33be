//! `softfold bench accuracy`: time against error of every simulator setting (and the fold
//! table), with a Pareto plot; its report is `data/accuracy.json`.
use std::path::PathBuf;

use anyhow::Result;

use super::opt;
use crate::cmd::output::{check_outputs, write_figure, write_json};
use crate::cmd::progress;
use crate::cmd::stdout::outln;
use softfold::benchmark::accuracy::{self, AccuracyRow};
use softfold::characterize::FoldModel;
use softfold::design::DesignConfig;
use softfold::render::figure::{ramp, Plot};
use softfold::sim::Backend;

#[derive(clap::Args)]
pub struct AccuracyArgs {
    /// Write every setting's time and errors, with all parameters, as JSON here.
    #[arg(long, default_value = "bench.json")]
    out: PathBuf,
    /// The Pareto plot (time against error); an SVG is written beside it.
    #[arg(long, default_value = "pareto.png")]
    png: PathBuf,
    /// Magnet forces every chain is folded at, N, comma-separated (default: every force a design
    /// searches and may screen at, 0.5, 1.5 and 3.0).
    #[arg(long, value_delimiter = ',')]
    forces: Vec<f64>,
}

pub fn run(args: AccuracyArgs) -> Result<()> {
    check_outputs([args.out.as_path()], [args.png.as_path()])?;
    let table = FoldModel::builtin()?;
    let forces = if args.forces.is_empty() {
        DesignConfig::default().forces_searched()
    } else {
        args.forces.clone()
    };
    if let Some(f) = forces.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        anyhow::bail!("--forces: {f:?} is not a positive number of N");
    }
    let folds = accuracy::settings().len() * forces.len() * 3;
    let bar = progress::bar(folds as u64, "accuracy");
    let report = accuracy::run(&forces, table, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_accuracy(&report.rows);
    for row in &report.rows {
        for c in &row.chains {
            if let Some(e) = &c.error {
                eprintln!(
                    "{}, {} at {} N: {e}",
                    row.variant, c.chain, c.magnet_force_n
                );
            }
        }
    }
    write_figure(
        &args.png,
        &pareto_svg(&report.rows, &report.reference.label()),
    )?;
    write_json(&args.out, &report)?;
    eprintln!(
        "{:.1} s in all; wrote {} and {}",
        report.total_wall_s,
        args.out.display(),
        args.png.display()
    );
    Ok(())
}

fn print_accuracy(rows: &[AccuracyRow]) {
    let forces: Vec<f64> = rows
        .first()
        .map(|r| r.per_force.iter().map(|f| f.magnet_force_n).collect())
        .unwrap_or_default();
    let at_forces: String = forces
        .iter()
        .map(|f| format!(" vs verification at {f} N (deg) |"))
        .collect();
    outln!("| setting | s per fold | steps | settled | mean \\|d alpha\\| (deg) | max \\|d contact\\| | RMSD (pitches) | mean \\|d alpha\\|{at_forces}");
    outln!(
        "|---|---|---|---|---|---|---|{}",
        "---|".repeat(forces.len() + 1)
    );
    for r in rows {
        let wall = r.mean_wall_s_per_fold.map_or("-".into(), |w| {
            if w < 1e-3 {
                format!("{w:.2e}")
            } else {
                format!("{w:.3}")
            }
        });
        let settled = if r.setting.is_some() {
            let n = r.chains.iter().filter(|c| c.settled == Some(true)).count();
            format!("{n}/{}", r.chains.len())
        } else {
            "-".into()
        };
        let at_forces: String = r
            .per_force
            .iter()
            .map(|f| format!(" {} |", opt(f.mean_abs_d_alpha_vs_verification_deg, 2)))
            .collect();
        outln!(
            "| {} | {wall} | {} | {settled} | {} | {} | {} | {} |{at_forces}",
            r.variant,
            opt(r.mean_steps, 0),
            opt(r.mean_abs_d_alpha_deg, 2),
            opt(r.max_abs_d_contact, 3),
            opt(r.mean_rmsd_pitch, 4),
            opt(r.mean_abs_d_alpha_vs_verification_deg, 2)
        );
    }
}

/// Time (log x) against centre RMSD: one line per backend and substeps through the resolutions,
/// the fold table as a point, the default choices as stars.
fn pareto_svg(rows: &[AccuracyRow], reference: &str) -> String {
    let points: Vec<(&AccuracyRow, [f64; 2])> = rows
        .iter()
        .filter_map(|r| Some((r, [r.mean_wall_s_per_fold?, r.mean_rmsd_pitch?])))
        .collect();
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, 0.0_f64, 0.0_f64);
    for (_, p) in &points {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let mut plot = Plot::new(
        &format!("Time against error (reference: {reference}, until settled)"),
        "wall time per fold (s); fast lines: N = 100, 64, 48, 32",
        "centre RMSD to the reference (pitches)",
        (x0 / 2.0, x1 * 2.0),
        (0.0, (y1 * 1.15).max(1e-3)),
    )
    .log_x();
    let mut series: Vec<(Backend, usize)> = accuracy::FAST_SUBSTEPS
        .iter()
        .map(|&s| (Backend::Fast, s))
        .collect();
    series.push((Backend::Rapier, 0));
    let count = series.len();
    for (k, (backend, substeps)) in series.into_iter().enumerate() {
        // Rapier's line runs through its substeps at N = 100; the fast backend's through the
        // resolutions at one substep count.
        let line: Vec<[f64; 2]> = points
            .iter()
            .filter(|(r, _)| {
                r.setting.is_some_and(|s| {
                    s.backend == backend && (backend == Backend::Rapier || s.substeps == substeps)
                }) && !r.variant.contains("reference")
            })
            .map(|(_, p)| *p)
            .collect();
        let label = match backend {
            Backend::Fast => format!("fast, {substeps} substeps"),
            Backend::Rapier => "rapier, N = 100, 4 to 16 substeps".into(),
        };
        plot.line(&line, ramp(k as f64 / (count - 1) as f64), &label, true);
    }
    for (r, p) in &points {
        if r.is_default {
            let label = match r.setting {
                Some(s) => format!("{} default", s.backend.name()),
                None => "fold table".into(),
            };
            plot.star(*p, [200, 30, 30], &label);
        }
    }
    plot.to_svg()
}
