//! `softfold characterize pair`: the contact of two cells at every pair of softness levels
//! (paper Fig. 4).

use anyhow::Result;
use serde::Serialize;

use super::{check_forces, level_labels, min_max, softness_levels, GridArgs};
use crate::cmd::output::{check_outputs, write_figure, write_json};
use crate::cmd::progress;
use softfold::characterize::sweep::{chain, fold_all};
use softfold::render::figure::Heatmaps;
use softfold::sim::cell::pressure_constant_for_softness;
use softfold::sim::{Backend, FoldDirection, SimConfig};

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

pub(super) fn pair(args: &GridArgs, backend: Backend) -> Result<()> {
    check_outputs(args.out.as_deref(), args.png.as_deref())?;
    let magnet_forces = args.paper_forces();
    check_forces(&magnet_forces)?;
    let levels = softness_levels(args.levels)?;
    let cfg = SimConfig::default();
    let mut models = Vec::new();
    for &force in &magnet_forces {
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
    for (fi, &force) in magnet_forces.iter().enumerate() {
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
