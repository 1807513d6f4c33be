//! `softfold bench equilibrium`: the 16-cell chain and the 12 softest cells curling onto
//! themselves folded to rest at every setting a design could verify with, each setting's time
//! beside its error against the converged reference, in one run (issue "equilibrium in a
//! second": a 16-cell chain at rest in under 2 s, within 1 deg mean and 3 deg max |d alpha|).
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use crate::cmd::output::{check_destination, write_json};
use softfold::benchmark::accuracy::{verification, REFERENCE};
use softfold::benchmark::convergence::max_abs_diff;
use softfold::benchmark::{mixed_chain, self_folding_chain, BenchChain};
use softfold::sim::{fold, Backend, FoldOutcome, SimConfig, SimSetting, DEFAULT_MAGNET_FORCE_N};

/// The target of a fold to rest: seconds, and mean and largest |d alpha| (deg) against the
/// converged reference.
const TARGET_S: f64 = 2.0;
const TARGET_MEAN_DEG: f64 = 1.0;
const TARGET_MAX_DEG: f64 = 3.0;

#[derive(clap::Args)]
pub struct EquilibriumArgs {
    /// Also write every fold's row as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// One chain folded to rest at one setting, against the reference fold of that chain.
#[derive(Serialize)]
struct EquilibriumRow {
    chain: String,
    setting: SimSetting,
    steps: usize,
    settled: bool,
    wall_s: f64,
    mean_abs_d_alpha_deg: f64,
    max_abs_d_alpha_deg: f64,
    max_abs_d_contact: f64,
    /// Under [`TARGET_S`] and within both |d alpha| bounds.
    meets_target: bool,
}

#[derive(Serialize)]
struct EquilibriumReport {
    softfold_version: &'static str,
    reference: SimSetting,
    /// Every setting runs this configuration with its own resolution and substeps.
    sim: SimConfig,
    rows: Vec<EquilibriumRow>,
}

/// The settings compared: the design's verification and screening, and the cheaper and the
/// reference-like ones around them; rapier at its default 4 substeps.
fn settings() -> Vec<SimSetting> {
    let fast = |membrane_bodies, substeps| SimSetting {
        backend: Backend::Fast,
        membrane_bodies,
        substeps,
    };
    vec![
        verification(),
        fast(100, 2),
        fast(64, 1),
        fast(64, 2),
        fast(48, 1),
        SimSetting {
            backend: Backend::Rapier,
            membrane_bodies: 100,
            substeps: 4,
        },
    ]
}

pub fn run(args: EquilibriumArgs) -> Result<()> {
    if let Some(out) = &args.out {
        check_destination(out)?;
    }
    let sim = SimConfig {
        until_settled: true,
        ..SimConfig::default()
    };
    let chains = [
        mixed_chain(16, DEFAULT_MAGNET_FORCE_N),
        self_folding_chain(),
    ];
    eprintln!(
        "{:<36} {:<38} {:>6} {:>8} {:>9} {:>9} {:>9} {:>7}",
        "chain", "setting", "steps", "s", "mean dα", "max dα", "max dc", "target"
    );
    let mut rows = Vec::new();
    for chain in &chains {
        let (reference, reference_s) = fold_at(chain, &REFERENCE, &sim)?;
        eprintln!(
            "{:<36} {:<38} {:>6} {:>8.2} {:>9} {:>9} {:>9} {:>7}",
            chain.name,
            REFERENCE.describe(),
            reference.steps,
            reference_s,
            "ref",
            "ref",
            "ref",
            "-"
        );
        for setting in settings() {
            let (outcome, wall_s) = fold_at(chain, &setting, &sim)?;
            let row = compare(chain, setting, &outcome, wall_s, &reference);
            eprintln!(
                "{:<36} {:<38} {:>6} {:>8.2} {:>9.2} {:>9.2} {:>9.3} {:>7}",
                row.chain,
                setting.describe(),
                row.steps,
                row.wall_s,
                row.mean_abs_d_alpha_deg,
                row.max_abs_d_alpha_deg,
                row.max_abs_d_contact,
                if row.meets_target { "meets" } else { "misses" }
            );
            rows.push(row);
        }
    }
    if let Some(out) = &args.out {
        let report = EquilibriumReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            reference: REFERENCE,
            sim,
            rows,
        };
        write_json(out, &report)?;
    }
    Ok(())
}

/// `chain` folded to rest at `setting`, and the seconds it took.
fn fold_at(
    chain: &BenchChain,
    setting: &SimSetting,
    sim: &SimConfig,
) -> Result<(FoldOutcome, f64)> {
    let model = chain.model(&setting.apply(sim))?;
    let started = Instant::now();
    let outcome = fold(&model, setting.backend, &mut |_, _| {})?;
    Ok((outcome, started.elapsed().as_secs_f64()))
}

fn compare(
    chain: &BenchChain,
    setting: SimSetting,
    outcome: &FoldOutcome,
    wall_s: f64,
    reference: &FoldOutcome,
) -> EquilibriumRow {
    let (alpha, reference_alpha) = (&outcome.alpha_deg, &reference.alpha_deg);
    let mean_abs_d_alpha_deg = alpha
        .iter()
        .zip(reference_alpha)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>()
        / alpha.len().max(1) as f64;
    let max_abs_d_alpha_deg = max_abs_diff(alpha, reference_alpha);
    let max_abs_d_contact = max_abs_diff(&outcome.contact_fraction, &reference.contact_fraction);
    EquilibriumRow {
        chain: chain.name.clone(),
        setting,
        steps: outcome.steps,
        settled: outcome.settled,
        wall_s,
        mean_abs_d_alpha_deg,
        max_abs_d_alpha_deg,
        max_abs_d_contact,
        meets_target: outcome.settled
            && wall_s < TARGET_S
            && mean_abs_d_alpha_deg <= TARGET_MEAN_DEG
            && max_abs_d_alpha_deg <= TARGET_MAX_DEG,
    }
}
