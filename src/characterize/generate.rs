//! Making the fold table: one three-cell fold per grid point and direction pair. The folds are
//! independent: [`generate_table`] folds them on this machine's threads, and
//! [`TableGrid::models`], [`table_fold`] and [`assemble_table`] let a caller fold them anywhere
//! (the Python package's Dask batches) and build the same table.
use crate::numeric::log_spaced;
use crate::sim::cell::SoftnessPreset;
use crate::sim::{
    measure, Backend, ChainModel, FoldDirection, FoldOutcome, SimConfig, SimError, Vec2,
};

use super::sweep::{chain, fold_all};
use super::table::{FoldTable, TableError, TableGeneration, TripleFold, TABLE_FORMAT_VERSION};

/// The grid of a table to generate.
#[derive(Clone, Debug)]
pub struct TableGrid {
    /// Magnet forces, N, increasing.
    pub magnet_forces_n: Vec<f64>,
    /// Pressure constants, N, increasing.
    pub pressure_constants: Vec<f64>,
}

impl TableGrid {
    /// The grid of `softfold characterize table`: `forces` (N, sorted, each once) and `levels`
    /// pressure constants log-spaced over the fabricable range, the hardware's softest to its
    /// stiffest ring. Softer cells fold no further (three max_soft cells are within 3 deg of the
    /// floor of about 94 deg), stiffer ones hardly straighten a fold more.
    pub fn fabricable(forces: &[f64], levels: usize) -> Result<Self, TableError> {
        let bad = |why: String| Err(TableError::Invalid(why));
        if forces.is_empty() {
            return bad("give at least one magnet force".into());
        }
        if let Some(f) = forces.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
            return bad(format!(
                "magnet forces must be positive numbers of N, got {f}"
            ));
        }
        if levels < 2 {
            return bad(format!(
                "pressure-constant levels must be at least 2, got {levels}"
            ));
        }
        let mut magnet_forces_n = forces.to_vec();
        magnet_forces_n.sort_by(f64::total_cmp);
        magnet_forces_n.dedup();
        let range = |p: SoftnessPreset| {
            p.pressure_constant()
                .map_err(|e| TableError::Invalid(e.to_string()))
        };
        Ok(Self {
            magnet_forces_n,
            pressure_constants: log_spaced(
                range(SoftnessPreset::MaxSoft)?,
                range(SoftnessPreset::MaxStiff)?,
                levels,
            ),
        })
    }

    /// The simulation parameters of every fold of `softfold characterize table`: the defaults,
    /// each fold run until settled.
    pub fn sim_config() -> SimConfig {
        SimConfig {
            until_settled: true,
            ..SimConfig::default()
        }
    }

    /// Number of three-cell folds the table needs.
    pub fn runs(&self) -> usize {
        2 * self.magnet_forces_n.len() * self.pressure_constants.len().pow(3)
    }

    /// The chain of every fold the table needs, in the table's order ([`TableGrid::model`]).
    pub fn models(&self, cfg: &SimConfig) -> Result<Vec<ChainModel>, SimError> {
        (0..self.runs()).map(|i| self.model(i, cfg)).collect()
    }

    /// The chain of the table's fold `index` (below [`TableGrid::runs`]): both joints folding
    /// up, then up and down; within each, by force, then by the three cells' pressure
    /// constants, the last fastest.
    pub fn model(&self, index: usize, cfg: &SimConfig) -> Result<ChainModel, SimError> {
        if index >= self.runs() {
            return Err(SimError::InvalidConfig(format!(
                "fold {index} of a table of {} folds",
                self.runs()
            )));
        }
        let c = &self.pressure_constants;
        let k = c.len();
        let (per_force, per_pair) = (k.pow(3), self.runs() / 2);
        let after = [FoldDirection::Up, FoldDirection::Down][index / per_pair];
        let within = index % per_pair;
        let force = self.magnet_forces_n[within / per_force];
        let cells = within % per_force;
        let pressure_constants = [c[cells / (k * k)], c[cells / k % k], c[cells % k]];
        chain(&pressure_constants, &[FoldDirection::Up, after], force, cfg)
    }
}

/// What the table keeps of one three-cell fold.
pub fn table_fold(outcome: &FoldOutcome) -> TripleFold {
    let c: Vec<Vec2> = outcome
        .centers
        .iter()
        .map(|p| Vec2::new(p[0], p[1]))
        .collect();
    TripleFold {
        turning_deg: measure::turning_deg(&c)[0],
        pitch_before_m: (c[1] - c[0]).norm(),
        pitch_after_m: (c[2] - c[1]).norm(),
    }
}

/// The table of `grid` from its folds, in the order of [`TableGrid::models`], made with `cfg`
/// on `backend`.
pub fn assemble_table(
    grid: &TableGrid,
    cfg: &SimConfig,
    backend: Backend,
    folds: Vec<TripleFold>,
) -> Result<FoldTable, TableError> {
    if folds.len() != grid.runs() {
        return Err(TableError::Invalid(format!(
            "the table's grid needs {} folds, got {}",
            grid.runs(),
            folds.len()
        )));
    }
    let mut same = folds;
    let opposite = same.split_off(grid.runs() / 2);
    Ok(FoldTable {
        format_version: TABLE_FORMAT_VERSION,
        generated_with: TableGeneration {
            softfold_version: env!("CARGO_PKG_VERSION").into(),
            backend,
            sim: cfg.clone(),
        },
        magnet_forces_n: grid.magnet_forces_n.clone(),
        pressure_constants: grid.pressure_constants.clone(),
        same,
        opposite,
    })
}

/// Folds every grid point on `backend` (in parallel; `tick` once per fold) and builds the table.
pub fn generate_table(
    grid: &TableGrid,
    cfg: &SimConfig,
    backend: Backend,
    tick: &(dyn Fn() + Sync),
) -> Result<FoldTable, TableError> {
    let folds = fold_all(&grid.models(cfg)?, backend, tick)
        .into_iter()
        .map(|outcome| Ok(table_fold(&outcome?)))
        .collect::<Result<Vec<_>, SimError>>()?;
    assemble_table(grid, cfg, backend, folds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::CellType;

    /// Fold `index` is the grid point the table's nested order puts there: directions outermost,
    /// then force, then the three cells, the last fastest.
    #[test]
    fn fold_index_follows_the_tables_order() {
        let grid = TableGrid::fabricable(&[1.5, 0.5], 3).unwrap();
        let cfg = TableGrid::sim_config();
        let c = &grid.pressure_constants;
        let mut expected = Vec::new();
        for after_up in [true, false] {
            for &force in &grid.magnet_forces_n {
                for c0 in c {
                    for c1 in c {
                        for c2 in c {
                            expected.push((after_up, force, [*c0, *c1, *c2]));
                        }
                    }
                }
            }
        }
        assert_eq!(expected.len(), grid.runs());
        for (i, (after_up, force, cs)) in expected.into_iter().enumerate() {
            let m = grid.model(i, &cfg).unwrap();
            let got: Vec<f64> = m.cells.iter().map(|cell| cell.pressure_constant).collect();
            assert_eq!(got, cs, "fold {i}");
            assert_eq!(m.magnet_force_n, force, "fold {i}");
            // Up then up keeps the type sequence of two up folds; up then down differs at the last.
            let up_up = crate::characterize::sweep::types_for(&[FoldDirection::Up; 2]);
            assert_eq!(m.cells[2].cell_type == up_up[2], after_up, "fold {i}");
            assert_eq!(m.cells[0].cell_type, CellType::A);
        }
        assert!(grid.model(grid.runs(), &cfg).is_err());
    }

    #[test]
    fn a_grid_without_forces_or_levels_is_refused() {
        assert!(TableGrid::fabricable(&[], 8).is_err());
        assert!(TableGrid::fabricable(&[f64::NAN], 8).is_err());
        assert!(TableGrid::fabricable(&[1.5], 1).is_err());
        let grid = TableGrid::fabricable(&[1.5, 0.5, 1.5], 2).unwrap();
        assert_eq!(grid.magnet_forces_n, [0.5, 1.5]);
    }
}
