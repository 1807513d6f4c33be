//! `softfold bench convergence`: each backend's folds of the benchmark chains as its substeps are
//! refined, where each converges, and how far the two backends' converged folds differ.
use std::path::PathBuf;

use anyhow::Result;

use super::opt;
use crate::cmd::output::{check_outputs, write_json};
use crate::cmd::progress;
use crate::cmd::stdout::outln;
use softfold::benchmark::convergence::{self, ConvergenceReport};
use softfold::benchmark::convergence_chains;
use softfold::sim::SimConfig;

#[derive(clap::Args)]
pub struct ConvergenceArgs {
    /// Write every fold, the ladders' changes and the agreement, with all parameters, as JSON.
    #[arg(long, default_value = "convergence.json")]
    out: PathBuf,
    /// Only the chains whose name contains this (default: all).
    #[arg(long)]
    only: Option<String>,
}

pub fn run(args: ConvergenceArgs) -> Result<()> {
    check_outputs([args.out.as_path()], [])?;
    let chains: Vec<_> = convergence_chains()
        .into_iter()
        .filter(|c| {
            args.only
                .as_ref()
                .is_none_or(|o| c.name.contains(o.as_str()))
        })
        .collect();
    anyhow::ensure!(!chains.is_empty(), "--only matches no benchmark chain");
    let base = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let bar = progress::bar(convergence::tick_count(&chains) as u64, "convergence");
    let report = convergence::run(&chains, &base, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_report(&report);
    write_json(&args.out, &report)?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

fn print_report(report: &ConvergenceReport) {
    outln!(
        "Each rung halves the step; converged = every further refinement moves alpha < {} deg and contact < {}.\n",
        report.converged_alpha_deg, report.converged_contact
    );
    outln!("| chain | setting | steps | s per fold | max \\|d alpha\\| to next (deg) | max \\|d contact\\| to next | residual (N) | settled |");
    outln!("|---|---|---|---|---|---|---|---|");
    for summary in &report.summaries {
        let ladder = report
            .ladders
            .iter()
            .find(|l| l[0].backend == summary.backend)
            .expect("a ladder per backend");
        for (k, setting) in ladder.iter().enumerate() {
            let fold = report
                .folds
                .iter()
                .find(|f| f.chain == summary.chain && f.setting == *setting)
                .expect("every rung folded");
            let change = summary.changes.get(k);
            let mark = if summary.converged_at == Some(k) {
                " (converged)"
            } else {
                ""
            };
            if let Some(diagnosis) = &fold.unstable {
                outln!(
                    "| {} | {} | unstable: {diagnosis} | | | | | |",
                    summary.chain,
                    setting.label()
                );
                continue;
            }
            outln!(
                "| {} | {}{mark} | {} | {:.2} | {} | {} | {} | {} |",
                summary.chain,
                setting.label(),
                fold.steps,
                fold.wall_s,
                opt(change.map(|c| c.0).filter(|c| c.is_finite()), 2),
                opt(change.map(|c| c.1).filter(|c| c.is_finite()), 3),
                opt(fold.residual.as_ref().map(|r| r.max_force_n), 3),
                fold.settled
            );
        }
    }
    outln!("\n| chain | fast | rapier | mean \\|d alpha\\| (deg) | max \\|d alpha\\| (deg) | max \\|d contact\\| | fast from rapier's state moves (deg, contact) | rapier from fast's state moves |");
    outln!("|---|---|---|---|---|---|---|---|");
    for a in &report.agreement {
        outln!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.3} | {} | {} |",
            a.chain,
            a.fast.label(),
            a.rapier.label(),
            a.mean_d_alpha_deg,
            a.max_d_alpha_deg,
            a.max_d_contact,
            swap_moves(a.fast_from_rapier_moves),
            swap_moves(a.rapier_from_fast_moves)
        );
    }
    for a in &report.agreement {
        for diagnosis in &a.swap_diagnoses {
            outln!("\n{}: the swap went unstable at {diagnosis}", a.chain);
        }
    }
}

/// A swap's moves as "d alpha, d contact", or "unstable".
fn swap_moves(moves: Option<(f64, f64)>) -> String {
    moves.map_or("unstable".into(), |(alpha, contact)| {
        format!("{alpha:.2}, {contact:.3}")
    })
}
