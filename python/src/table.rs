//! The fold table from Python: its grid, one fold of it (for a task of a cluster), the table
//! assembled from folds, and the whole table on this machine's threads, as `softfold
//! characterize table` makes it.
use pyo3::prelude::*;
use softfold::characterize::generate::{assemble_table, generate_table, table_fold, TableGrid};
use softfold::characterize::table::TripleFold;
use softfold::output::pretty_json;
use softfold::sim::fold;

use super::interrupt::{run_interruptible, Progress};
use super::{pool, value_error};

/// The grid of `softfold characterize table --forces F --levels L`.
fn table_grid(forces: &[f64], levels: usize) -> PyResult<TableGrid> {
    TableGrid::fabricable(forces, levels).map_err(value_error)
}

/// Number of three-cell folds of the table.
#[pyfunction]
pub fn table_runs(forces: Vec<f64>, levels: usize) -> PyResult<usize> {
    Ok(table_grid(&forces, levels)?.runs())
}

/// One fold of the table, `index` in its order: (turning deg, pitch before m, pitch after m).
#[pyfunction]
#[pyo3(signature = (forces, levels, index, *, backend="fast"))]
pub fn table_fold_at(
    py: Python<'_>,
    forces: Vec<f64>,
    levels: usize,
    index: usize,
    backend: &str,
) -> PyResult<(f64, f64, f64)> {
    let grid = table_grid(&forces, levels)?;
    let backend = super::backend(backend)?;
    let model = grid
        .model(index, &TableGrid::sim_config())
        .map_err(value_error)?;
    let outcome = run_interruptible(py, None, |_: &Progress| {
        fold(&model, backend, &mut |_, _| {})
    })?
    .map_err(value_error)?;
    let f = table_fold(&outcome);
    Ok((f.turning_deg, f.pitch_before_m, f.pitch_after_m))
}

/// The table of these folds (in the table's order) as `softfold characterize table` writes it.
#[pyfunction]
#[pyo3(signature = (forces, levels, folds, *, backend="fast"))]
pub fn table_assemble(
    forces: Vec<f64>,
    levels: usize,
    folds: Vec<(f64, f64, f64)>,
    backend: &str,
) -> PyResult<String> {
    let grid = table_grid(&forces, levels)?;
    let folds = folds
        .into_iter()
        .map(|(turning_deg, pitch_before_m, pitch_after_m)| TripleFold {
            turning_deg,
            pitch_before_m,
            pitch_after_m,
        })
        .collect();
    let table = assemble_table(
        &grid,
        &TableGrid::sim_config(),
        super::backend(backend)?,
        folds,
    )
    .map_err(value_error)?;
    pretty_json(&table).map_err(value_error)
}

/// The whole table on this machine's threads, as `softfold characterize table` makes it.
#[pyfunction]
#[pyo3(signature = (forces, levels, *, backend="fast", jobs=None, progress=None))]
pub fn table(
    py: Python<'_>,
    forces: Vec<f64>,
    levels: usize,
    backend: &str,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let grid = table_grid(&forces, levels)?;
    let backend = super::backend(backend)?;
    let pool = pool(jobs)?;
    let table = run_interruptible(py, progress, |progress: &Progress| {
        let on_fold = progress.counter("table", grid.runs());
        pool.install(|| generate_table(&grid, &TableGrid::sim_config(), backend, &on_fold))
    })?
    .map_err(value_error)?;
    pretty_json(&table).map_err(value_error)
}
