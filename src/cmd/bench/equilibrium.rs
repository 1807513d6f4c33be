//! `softfold bench equilibrium`: the 16-cell chain and the 12 softest cells curling onto
//! themselves folded to rest at every setting a design could verify with, each setting's time
//! beside its error against the converged reference, in one run (issue "equilibrium in a
//! second": a 16-cell chain at rest in under 2 s, within 1 deg mean and 3 deg max |d alpha|).
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use crate::cmd::output::{check_destinations, check_figure, write_figure, write_json};
use softfold::benchmark::accuracy::{verification, REFERENCE};
use softfold::benchmark::convergence::{max_abs_diff, mean_abs_diff};
use softfold::benchmark::{mixed_chain, self_folding_chain, BenchChain};
use softfold::render::figure::{ramp, Plot};
use softfold::sim::{
    fold, Backend, FoldOutcome, SimConfig, SimError, SimSetting, DEFAULT_MAGNET_FORCE_N,
};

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
    /// Also draw each fold's time against its error here (PNG, and SVG beside it).
    #[arg(long)]
    png: Option<PathBuf>,
}

/// One chain folded to rest at one setting, against the reference fold of that chain.
#[derive(Serialize)]
struct EquilibriumRow {
    chain: String,
    setting: SimSetting,
    /// The setting folded to rest at first, whose rest state `setting` folded on from.
    coarse_start: Option<SimSetting>,
    /// The fold's measures; absent when it went unstable.
    #[serde(flatten)]
    measured: Option<Measured>,
    /// The diagnosis of a fold that went unstable.
    unstable: Option<String>,
}

/// A fold's steps, time and error against the reference.
#[derive(Serialize)]
struct Measured {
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

/// The settings compared, each with the coarse start it folds on from, if any: the design's
/// verification from straight and from the screening's rest state, the screening, and the
/// cheaper and the reference-like ones around them; rapier at its default 4 substeps.
fn settings() -> Vec<(SimSetting, Option<SimSetting>)> {
    let fast = |membrane_bodies, substeps| SimSetting {
        backend: Backend::Fast,
        membrane_bodies,
        substeps,
    };
    let screening = fast(64, 1);
    vec![
        (verification(), None),
        (verification(), Some(screening)),
        (fast(100, 2), None),
        (fast(100, 2), Some(screening)),
        (screening, None),
        (fast(64, 2), None),
        (fast(48, 1), None),
        (
            SimSetting {
                backend: Backend::Rapier,
                membrane_bodies: 100,
                substeps: 4,
            },
            None,
        ),
    ]
}

pub fn run(args: EquilibriumArgs) -> Result<()> {
    check_destinations(args.out.iter().map(PathBuf::as_path), &[])?;
    if let Some(png) = &args.png {
        check_figure(png)?;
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
        "{:<36} {:<88} {:>6} {:>8} {:>9} {:>9} {:>9} {:>7}",
        "chain", "setting", "steps", "s", "mean dα", "max dα", "max dc", "target"
    );
    let mut rows = Vec::new();
    for chain in &chains {
        let (reference, reference_s) = fold_at(chain, REFERENCE.backend, &REFERENCE.apply(&sim))??;
        eprintln!(
            "{:<36} {:<88} {:>6} {:>8.2} {:>9} {:>9} {:>9} {:>7}",
            chain.name,
            REFERENCE.describe(),
            reference.steps,
            reference_s,
            "ref",
            "ref",
            "ref",
            "-"
        );
        for (setting, coarse_start) in settings() {
            let cfg = run_config(setting, coarse_start, &sim);
            let (measured, unstable) = match fold_at(chain, setting.backend, &cfg)? {
                Ok((outcome, wall_s)) => (Some(compare(&outcome, wall_s, &reference)), None),
                Err(e @ SimError::Unstable { .. }) => (None, Some(e.to_string())),
                Err(e) => return Err(e.into()),
            };
            let described = SimSetting::describe_run(setting.backend, &cfg);
            match (&measured, &unstable) {
                (Some(m), _) => eprintln!(
                    "{:<36} {:<88} {:>6} {:>8.2} {:>9.2} {:>9.2} {:>9.3} {:>7}",
                    chain.name,
                    described,
                    m.steps,
                    m.wall_s,
                    m.mean_abs_d_alpha_deg,
                    m.max_abs_d_alpha_deg,
                    m.max_abs_d_contact,
                    if m.meets_target { "meets" } else { "misses" }
                ),
                (None, reason) => eprintln!(
                    "{:<36} {:<88} {}",
                    chain.name,
                    described,
                    reason.as_deref().unwrap_or_default()
                ),
            }
            rows.push(EquilibriumRow {
                chain: chain.name.clone(),
                setting,
                coarse_start,
                measured,
                unstable,
            });
        }
    }
    if let Some(png) = &args.png {
        write_figure(png, &pareto_svg(&chains, &rows))?;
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

/// `sim` at `setting`, folded on from the rest state at `coarse_start` if given.
fn run_config(setting: SimSetting, coarse_start: Option<SimSetting>, sim: &SimConfig) -> SimConfig {
    SimConfig {
        coarse_start,
        ..setting.apply(sim)
    }
}

/// `chain` folded to rest by `backend` with `cfg`, and the seconds it took; the outer error is
/// a chain or configuration the simulator refuses, the inner one the fold's.
fn fold_at(
    chain: &BenchChain,
    backend: Backend,
    cfg: &SimConfig,
) -> Result<Result<(FoldOutcome, f64), SimError>> {
    let model = chain.model(cfg)?;
    let started = Instant::now();
    let outcome = fold(&model, backend, &mut |_, _| {});
    Ok(outcome.map(|o| (o, started.elapsed().as_secs_f64())))
}

fn compare(outcome: &FoldOutcome, wall_s: f64, reference: &FoldOutcome) -> Measured {
    let (alpha, reference_alpha) = (&outcome.alpha_deg, &reference.alpha_deg);
    let mean_abs_d_alpha_deg = mean_abs_diff(alpha, reference_alpha);
    let max_abs_d_alpha_deg = max_abs_diff(alpha, reference_alpha);
    Measured {
        steps: outcome.steps,
        settled: outcome.settled,
        wall_s,
        mean_abs_d_alpha_deg,
        max_abs_d_alpha_deg,
        max_abs_d_contact: max_abs_diff(&outcome.contact_fraction, &reference.contact_fraction),
        meets_target: outcome.settled
            && wall_s < TARGET_S
            && mean_abs_d_alpha_deg <= TARGET_MEAN_DEG
            && max_abs_d_alpha_deg <= TARGET_MAX_DEG,
    }
}

/// Time (log) against mean |d alpha| (log) of every fold that came to rest: per chain, a line
/// through the folds from straight of the fast backend, fastest first, and a star for each
/// other fold (rapier, named; the coarse starts from N = 64); the target's bounds as grey lines.
fn pareto_svg(chains: &[BenchChain], rows: &[EquilibriumRow]) -> String {
    let measured: Vec<(&EquilibriumRow, [f64; 2])> = rows
        .iter()
        .filter_map(|r| {
            let m = r.measured.as_ref()?;
            Some((r, [m.wall_s, m.mean_abs_d_alpha_deg.max(1e-3)]))
        })
        .collect();
    let (mut x, mut y) = ((TARGET_S, TARGET_S), (TARGET_MEAN_DEG, TARGET_MEAN_DEG));
    for (_, p) in &measured {
        x = (x.0.min(p[0]), x.1.max(p[0]));
        y = (y.0.min(p[1]), y.1.max(p[1]));
    }
    let (x, y) = ((x.0 / 1.5, x.1 * 1.5), (y.0 / 1.5, y.1 * 1.5));
    let mut plot = Plot::new(
        "Folding to rest against the reference (fast, N = 100, 16 substeps)",
        "wall time per fold (s); lines: fast from straight; stars unnamed: from N = 64's rest",
        "mean |d alpha| (deg)",
        x,
        y,
    )
    .log_x()
    .log_y();
    let grey = [150, 150, 150];
    plot.line(
        &[[x.0, TARGET_MEAN_DEG], [x.1, TARGET_MEAN_DEG]],
        grey,
        "target",
        false,
    );
    plot.line(&[[TARGET_S, y.0], [TARGET_S, y.1]], grey, "", false);
    for (k, chain) in chains.iter().enumerate() {
        // The ramp's dark and middle colours: its yellow end is hard to see on white.
        let colour = ramp(0.6 * k as f64 / chains.len().max(2).saturating_sub(1) as f64);
        let short_name = chain.name.split(',').next().unwrap_or_default();
        let of_chain = measured.iter().filter(|(r, _)| r.chain == chain.name);
        let (line, others): (Vec<&(&EquilibriumRow, [f64; 2])>, Vec<_>) = of_chain
            .partition(|(r, _)| r.setting.backend == Backend::Fast && r.coarse_start.is_none());
        let mut line: Vec<[f64; 2]> = line.iter().map(|(_, p)| *p).collect();
        line.sort_by(|a, b| a[0].total_cmp(&b[0]));
        plot.line(&line, colour, short_name, true);
        for (r, p) in others {
            // Coarse starts sit close together: the axis label names them instead.
            let label = match r.coarse_start {
                Some(_) => String::new(),
                None => format!("{} sub={}", r.setting.backend.name(), r.setting.substeps),
            };
            plot.star(*p, colour, &label);
        }
    }
    plot.to_svg()
}
