//! The fold lookup table (from three-cell sweeps) and [`FoldModel`], the API the design search
//! uses to predict a chain without simulating it.
//!
//! For a cell with two neighbours the table holds, for both joints folding the same way and for
//! opposite folds, the turning angle at the middle cell and the distances to both neighbours'
//! centres, on a grid of (magnet force, ln C of the three cells). Mirror symmetry (y -> -y turns
//! every fold over and negates every turning angle) gives the other two direction pairs.
//! Interpolation is multilinear in (force, ln C): continuous, and monotone wherever the grid data
//! is.
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::sim::{Backend, FoldDirection, Model, SimConfig, SimError, DEFAULT_MAGNET_FORCE_N};

/// Version of the table's JSON layout.
pub const TABLE_FORMAT_VERSION: u32 = 1;

/// The fold table's weaker magnet force, N, beside [`DEFAULT_MAGNET_FORCE_N`]: its smaller folds
/// suit gentle curves.
pub const LOW_MAGNET_FORCE_N: f64 = 0.5;

/// Magnet forces a design chooses among by default, N: the fold table's own, beside
/// [`TABLE_SPREAD_FORCES_N`].
pub const TABLE_MAGNET_FORCES_N: [f64; 2] = [LOW_MAGNET_FORCE_N, DEFAULT_MAGNET_FORCE_N];

/// The fold table's stronger magnets, N: twice [`DEFAULT_MAGNET_FORCE_N`], the top of the range
/// `softfold characterize pair` and `triple` sweep. Their like folds turn a cell by up to 85 deg
/// where 1.5 N ones turn 82, which is what a letter's square junctions ask; a paper-model design
/// falls back on them when its designs at [`TABLE_MAGNET_FORCES_N`] fall short.
pub const STRONG_MAGNET_FORCE_N: f64 = 3.0;

/// The forces a design at the default forces falls back on for `model`, N: the stronger magnets
/// on the paper model; none on the hardware twin, whose fold table stops at 1.65 N because a
/// max_soft ring collapses under magnets of 2.5 N (docs/reproducing-the-paper.md).
pub fn fallback_magnet_forces_n(model: Model) -> &'static [f64] {
    match model {
        Model::Paper => &[STRONG_MAGNET_FORCE_N],
        Model::Hardware => &[],
    }
}

/// Every magnet force of the shipped fold table, N, and what `softfold characterize table` sweeps
/// by default: [`TABLE_MAGNET_FORCES_N`], [`STRONG_MAGNET_FORCE_N`] and 10 % either side of each,
/// so that the fold table can predict copies of a design whose magnets are off by the
/// fabrication spread's +-10 %.
pub const TABLE_SPREAD_FORCES_N: [f64; 9] = [0.45, 0.5, 0.55, 1.35, 1.5, 1.65, 2.7, 3.0, 3.3];

/// Errors of the fold model; one line each.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("fold table: {0}")]
    Invalid(String),
    #[error("{what} {value} is outside the fold table's range [{lo}, {hi}]")]
    OutOfRange {
        what: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    },
    /// A fold of the table's grid failed while the table was made.
    #[error("fold table: {0}")]
    Fold(#[from] SimError),
}

/// How the table was made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableGeneration {
    pub softfold_version: String,
    pub backend: Backend,
    /// Simulation parameters of every sweep run.
    pub sim: SimConfig,
}

/// Measurements at one grid point (one three-cell fold).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TripleFold {
    /// Signed turning angle at the middle cell, degrees (positive = left).
    pub turning_deg: f64,
    /// Distance between the first and middle cell centres, simulation m.
    pub pitch_before_m: f64,
    /// Distance between the middle and last cell centres, simulation m.
    pub pitch_after_m: f64,
}

/// The table as stored in `data/fold_table.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoldTable {
    pub format_version: u32,
    pub generated_with: TableGeneration,
    /// Magnet forces of the grid, N, increasing.
    pub magnet_forces_n: Vec<f64>,
    /// Pressure constants of the grid for each of the three cells, N, increasing; for a hardware
    /// table (`generated_with.sim.model` "hardware") the rings' stiffness `1 / softness`, N/m
    /// ([`crate::sim::Model::coordinate_for_softness`]).
    pub pressure_constants: Vec<f64>,
    /// Both joints fold up (left), indexed `[force][c_before][c_middle][c_after]` row-major.
    pub same: Vec<TripleFold>,
    /// The joint before the middle cell folds up, the one after it down; same indexing.
    pub opposite: Vec<TripleFold>,
}

impl FoldTable {
    /// Index of a grid point in `same` / `opposite`.
    pub fn index(&self, force: usize, c: [usize; 3]) -> usize {
        let k = self.pressure_constants.len();
        ((force * k + c[0]) * k + c[1]) * k + c[2]
    }

    fn validate(&self) -> Result<(), TableError> {
        let bad = |why: String| Err(TableError::Invalid(why));
        if self.format_version != TABLE_FORMAT_VERSION {
            return bad(format!(
                "format version {} is not {TABLE_FORMAT_VERSION}",
                self.format_version
            ));
        }
        let increasing = |v: &[f64]| {
            !v.is_empty()
                && v.windows(2).all(|w| w[0] < w[1])
                && v.iter().all(|x| x.is_finite() && *x > 0.0)
        };
        if !increasing(&self.magnet_forces_n) || !increasing(&self.pressure_constants) {
            return bad("grid axes must be positive and increasing".into());
        }
        let len = self.magnet_forces_n.len() * self.pressure_constants.len().pow(3);
        if self.same.len() != len || self.opposite.len() != len {
            return bad(format!("expected {len} grid points per direction pair"));
        }
        Ok(())
    }
}

/// The fold model: turning angles and centre distances of cells in a chain, from the table.
#[derive(Clone, Debug)]
pub struct FoldModel {
    table: FoldTable,
    log_c: Vec<f64>,
}

/// Linear interpolation weights along one axis: lower grid index and fraction towards the next.
fn bracket(axis: &[f64], x: f64, what: &'static str) -> Result<(usize, f64), TableError> {
    let (lo, hi) = (axis[0], axis[axis.len() - 1]);
    // A hair of slack so values computed from the grid ends are not rejected by rounding.
    let slack = 1e-9 * (hi - lo).abs().max(1.0);
    if !(x >= lo - slack && x <= hi + slack) {
        return Err(TableError::OutOfRange {
            what,
            value: x,
            lo,
            hi,
        });
    }
    if axis.len() == 1 {
        return Ok((0, 0.0));
    }
    let i = axis.partition_point(|a| *a <= x).clamp(1, axis.len() - 1) - 1;
    Ok((i, ((x - axis[i]) / (axis[i + 1] - axis[i])).clamp(0.0, 1.0)))
}

impl FoldModel {
    pub fn new(table: FoldTable) -> Result<Self, TableError> {
        table.validate()?;
        let log_c = table.pressure_constants.iter().map(|c| c.ln()).collect();
        Ok(Self { table, log_c })
    }

    /// The paper model's table shipped in the binary (`data/fold_table.json`, made by
    /// `softfold characterize table`).
    pub fn builtin() -> Result<&'static FoldModel, TableError> {
        Self::builtin_for(Model::Paper)
    }

    /// The table of `model`'s cells shipped in the binary: `data/fold_table.json`, or the
    /// hardware twin's `data/hardware_fold_table.json` (`softfold characterize table --model
    /// hardware`), whose coordinates are ring stiffness, N/m.
    pub fn builtin_for(model: Model) -> Result<&'static FoldModel, TableError> {
        static PAPER: OnceLock<Result<FoldModel, String>> = OnceLock::new();
        static HARDWARE: OnceLock<Result<FoldModel, String>> = OnceLock::new();
        let (cell, text) = match model {
            Model::Paper => (&PAPER, include_str!("../../data/fold_table.json")),
            Model::Hardware => (
                &HARDWARE,
                include_str!("../../data/hardware_fold_table.json"),
            ),
        };
        cell.get_or_init(|| {
            let table: FoldTable = serde_json::from_str(text).map_err(|e| e.to_string())?;
            FoldModel::new(table).map_err(|e| e.to_string())
        })
        .as_ref()
        .map_err(|e| TableError::Invalid(e.clone()))
    }

    /// The cell model the table was made with.
    pub fn cell_model(&self) -> Model {
        self.table.generated_with.sim.model
    }

    pub fn table(&self) -> &FoldTable {
        &self.table
    }

    /// Smallest and largest pressure constant of the table, N.
    pub fn pressure_constant_range(&self) -> (f64, f64) {
        let c = &self.table.pressure_constants;
        (c[0], c[c.len() - 1])
    }

    /// The fold of a middle cell of pressure constant `c[1]` between neighbours `c[0]`, `c[2]`
    /// (N), whose joints fold `before` and `after`, under connectors of `magnet_force_n`.
    pub fn triple(
        &self,
        before: FoldDirection,
        after: FoldDirection,
        c: [f64; 3],
        magnet_force_n: f64,
    ) -> Result<TripleFold, TableError> {
        let (f0, tf) = bracket(
            &self.table.magnet_forces_n,
            magnet_force_n,
            "magnet force (N)",
        )?;
        let mut brackets = [(0, 0.0); 3];
        for (b, ci) in brackets.iter_mut().zip(c) {
            *b = bracket(&self.log_c, ci.ln(), "ln pressure constant")?;
        }
        // Mirror symmetry: folding down is folding up seen from the other side.
        let (grid, sign) = match (before, after) {
            (FoldDirection::Up, FoldDirection::Up) => (&self.table.same, 1.0),
            (FoldDirection::Down, FoldDirection::Down) => (&self.table.same, -1.0),
            (FoldDirection::Up, FoldDirection::Down) => (&self.table.opposite, 1.0),
            (FoldDirection::Down, FoldDirection::Up) => (&self.table.opposite, -1.0),
        };
        let mut acc = TripleFold {
            turning_deg: 0.0,
            pitch_before_m: 0.0,
            pitch_after_m: 0.0,
        };
        for corner in 0..16_usize {
            let bit = |k: usize| (corner >> k) & 1;
            let (mut w, force) = if bit(3) == 1 {
                (tf, f0 + 1)
            } else {
                (1.0 - tf, f0)
            };
            if w == 0.0 {
                continue;
            }
            let mut idx = [0; 3];
            for k in 0..3 {
                let (i, t) = brackets[k];
                idx[k] = i + bit(k);
                w *= if bit(k) == 1 { t } else { 1.0 - t };
            }
            if w == 0.0 {
                continue;
            }
            let p = grid[self.table.index(force, idx)];
            acc.turning_deg += w * p.turning_deg;
            acc.pitch_before_m += w * p.pitch_before_m;
            acc.pitch_after_m += w * p.pitch_after_m;
        }
        acc.turning_deg *= sign;
        Ok(acc)
    }

    /// Smallest and largest turning angle (deg, positive = left) a middle cell whose joints fold
    /// `before` and `after` can make under `magnet_force_n`, over every softness of the three
    /// cells the table holds. The interpolation is multilinear, so the extremes are at grid
    /// points.
    pub fn turning_range_deg(
        &self,
        before: FoldDirection,
        after: FoldDirection,
        magnet_force_n: f64,
    ) -> Result<(f64, f64), TableError> {
        Ok(min_max(
            self.grid_folds(before, after, magnet_force_n)?
                .iter()
                .map(|f| f.turning_deg),
        ))
    }

    /// Shortest and longest distance between neighbouring cell centres (simulation m) in the
    /// table's folds under `magnet_force_n`, over both fold kinds and every softness: how
    /// closely a fold packs its cells.
    pub fn pitch_range_m(&self, magnet_force_n: f64) -> Result<(f64, f64), TableError> {
        let mut pitches = Vec::new();
        for after in [FoldDirection::Up, FoldDirection::Down] {
            for f in self.grid_folds(FoldDirection::Up, after, magnet_force_n)? {
                pitches.extend([f.pitch_before_m, f.pitch_after_m]);
            }
        }
        Ok(min_max(pitches.into_iter()))
    }

    /// The folds of joints `before` and `after` at every softness grid point of the three
    /// cells, under `magnet_force_n`.
    fn grid_folds(
        &self,
        before: FoldDirection,
        after: FoldDirection,
        magnet_force_n: f64,
    ) -> Result<Vec<TripleFold>, TableError> {
        let c = &self.table.pressure_constants;
        let mut folds = Vec::with_capacity(c.len().pow(3));
        for &c0 in c {
            for &c1 in c {
                for &c2 in c {
                    folds.push(self.triple(before, after, [c0, c1, c2], magnet_force_n)?);
                }
            }
        }
        Ok(folds)
    }

    /// Predicted cell centres of a chain (simulation m), its first cell at the origin and its
    /// first joint along +x: each interior cell turns the chain by its table turning angle, and
    /// each joint's length is the mean of the two table estimates beside it.
    pub fn predict_centres(
        &self,
        pressure_constants: &[f64],
        directions: &[FoldDirection],
        magnet_force_n: f64,
        rest_pitch_m: f64,
    ) -> Result<Vec<[f64; 2]>, TableError> {
        let n = pressure_constants.len();
        if directions.len() + 1 != n {
            return Err(TableError::Invalid(format!(
                "{n} cells need {} joint directions, got {}",
                n.saturating_sub(1),
                directions.len()
            )));
        }
        let mut turning = vec![0.0; n];
        let mut pitch_sum = vec![0.0; n.saturating_sub(1)];
        let mut pitch_count = vec![0usize; n.saturating_sub(1)];
        for i in 1..n.saturating_sub(1) {
            let fold = self.triple(
                directions[i - 1],
                directions[i],
                [
                    pressure_constants[i - 1],
                    pressure_constants[i],
                    pressure_constants[i + 1],
                ],
                magnet_force_n,
            )?;
            turning[i] = fold.turning_deg.to_radians();
            pitch_sum[i - 1] += fold.pitch_before_m;
            pitch_sum[i] += fold.pitch_after_m;
            pitch_count[i - 1] += 1;
            pitch_count[i] += 1;
        }
        let mut centres = vec![[0.0, 0.0]];
        let mut heading = 0.0_f64;
        for j in 0..n.saturating_sub(1) {
            // A two-cell chain has no middle cell: its joint keeps the rest pitch.
            let pitch = if pitch_count[j] > 0 {
                pitch_sum[j] / pitch_count[j] as f64
            } else {
                rest_pitch_m
            };
            heading += turning[j];
            let last = centres[j];
            centres.push([
                last[0] + pitch * heading.cos(),
                last[1] + pitch * heading.sin(),
            ]);
        }
        Ok(centres)
    }
}

/// Smallest and largest of some values ((inf, -inf) for none).
fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}
