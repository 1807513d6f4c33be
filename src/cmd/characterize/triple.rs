//! `softfold characterize triple`: the angle alpha of three cells of one softness, at every
//! softness level and magnet force, both joints folding alike and opposite (paper Fig. S3).

use anyhow::Result;
use serde::Serialize;

use super::{check_forces, min_max, softness_levels, GridArgs};
use crate::cmd::output::{check_outputs, write_figure, write_json};
use crate::cmd::progress;
use softfold::characterize::sweep::{chain, fold_all};
use softfold::render::figure::{ramp, Plot};
use softfold::sim::cell::pressure_constant_for_softness;
use softfold::sim::{Backend, FoldDirection, SimConfig};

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

pub(super) fn triple(args: &GridArgs, backend: Backend) -> Result<()> {
    check_outputs(args.out.as_deref(), args.png.as_deref())?;
    let forces = args.paper_forces();
    check_forces(&forces)?;
    let levels = softness_levels(args.levels)?;
    let cfg = SimConfig::default();
    let mut models = Vec::new();
    for after in [FoldDirection::Up, FoldDirection::Down] {
        for &force in &forces {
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
        .zip(&forces)
        .max_by(|a, b| a.0.total_cmp(b.0))
        .map_or(f64::NAN, |x| *x.1);
    eprintln!(
        "alpha (deg), same folds; rows = force, columns = softness {:?} m/N",
        levels
            .iter()
            .map(|s| format!("{s:.1e}"))
            .collect::<Vec<_>>()
    );
    for (f, r) in forces.iter().zip(&same) {
        eprintln!(
            "{f:>6.2} N: {}",
            r.iter().map(|a| format!("{a:6.1}")).collect::<String>()
        );
    }
    eprintln!("alpha (deg), opposite folds:");
    for (f, r) in forces.iter().zip(&opposite) {
        eprintln!(
            "{f:>6.2} N: {}",
            r.iter().map(|a| format!("{a:6.1}")).collect::<String>()
        );
    }
    let (lo, hi) = min_max(same.iter().flatten().copied());
    eprintln!("alpha from {lo:.1} to {hi:.1} deg (paper: 87 to 148); widest range at {widest} N");
    if let Some(path) = &args.png {
        write_figure(path, &triple_figure(&levels, &forces, &same, &opposite))?;
    }
    if let Some(path) = &args.out {
        let report = TripleReport {
            softfold_version: env!("CARGO_PKG_VERSION"),
            seed: None,
            sim: cfg,
            softness_levels_m_per_n: levels,
            magnet_forces_n: forces.clone(),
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
