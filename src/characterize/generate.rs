//! Making the fold table: one three-cell fold per grid point and direction pair.
use crate::sim::{measure, Backend, FoldDirection, SimConfig, SimError, Vec2};

use super::sweep::{chain, fold_all};
use super::table::{FoldTable, TableGeneration, TripleFold, TABLE_FORMAT_VERSION};

/// The grid of a table to generate.
#[derive(Clone, Debug)]
pub struct TableGrid {
    /// Magnet forces, N, increasing.
    pub magnet_forces_n: Vec<f64>,
    /// Pressure constants, N, increasing.
    pub pressure_constants: Vec<f64>,
}

impl TableGrid {
    /// Number of three-cell folds the table needs.
    pub fn runs(&self) -> usize {
        2 * self.magnet_forces_n.len() * self.pressure_constants.len().pow(3)
    }
}

/// Folds every grid point on `backend` (in parallel; `tick` once per fold) and builds the table.
pub fn generate_table(
    grid: &TableGrid,
    cfg: &SimConfig,
    backend: Backend,
    tick: &(dyn Fn() + Sync),
) -> Result<FoldTable, SimError> {
    let mut models = Vec::with_capacity(grid.runs());
    for after in [FoldDirection::Up, FoldDirection::Down] {
        for &force in &grid.magnet_forces_n {
            for &c0 in &grid.pressure_constants {
                for &c1 in &grid.pressure_constants {
                    for &c2 in &grid.pressure_constants {
                        models.push(chain(
                            &[c0, c1, c2],
                            &[FoldDirection::Up, after],
                            force,
                            cfg,
                        )?);
                    }
                }
            }
        }
    }
    let folds = fold_all(&models, backend, tick)
        .into_iter()
        .map(|outcome| {
            let outcome = outcome?;
            let c: Vec<Vec2> = outcome
                .centers
                .iter()
                .map(|p| Vec2::new(p[0], p[1]))
                .collect();
            Ok(TripleFold {
                turning_deg: measure::turning_deg(&c)[0],
                pitch_before_m: (c[1] - c[0]).norm(),
                pitch_after_m: (c[2] - c[1]).norm(),
            })
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let half = folds.len() / 2;
    Ok(FoldTable {
        format_version: TABLE_FORMAT_VERSION,
        generated_with: TableGeneration {
            softfold_version: env!("CARGO_PKG_VERSION").into(),
            backend,
            sim: cfg.clone(),
        },
        magnet_forces_n: grid.magnet_forces_n.clone(),
        pressure_constants: grid.pressure_constants.clone(),
        same: folds[..half].to_vec(),
        opposite: folds[half..].to_vec(),
    })
}
