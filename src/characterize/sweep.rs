//! Running many independent folds in parallel. Results come back in input order whatever the
//! number of threads, so sweeps are bit-identical with any `--jobs`.
use rayon::prelude::*;

use crate::sim::{
    fold, Backend, CellSpec, CellType, ChainModel, FoldDirection, FoldOutcome, Pole, SimConfig,
    SimError,
};

/// Folds every model on `backend` in parallel; `tick` is called once per finished fold.
pub fn fold_all(
    models: &[ChainModel],
    backend: Backend,
    tick: &(dyn Fn() + Sync),
) -> Vec<Result<FoldOutcome, SimError>> {
    models
        .par_iter()
        .map(|m| {
            let outcome = fold(m, backend, &mut |_, _| {});
            tick();
            outcome
        })
        .collect()
}

/// Cell types, starting from type A, whose joints fold the given ways.
pub fn types_for(directions: &[FoldDirection]) -> Vec<CellType> {
    let mut types = vec![CellType::A];
    for &d in directions {
        let last = *types.last().expect("starts with one type");
        types.push(last.next_for(d, Pole::N));
    }
    types
}

/// A chain of cells of the given pressure constants (N), folding the given ways at its joints.
pub fn chain(
    pressure_constants: &[f64],
    directions: &[FoldDirection],
    magnet_force_n: f64,
    cfg: &SimConfig,
) -> Result<ChainModel, SimError> {
    let cells = types_for(directions)
        .into_iter()
        .zip(pressure_constants)
        .enumerate()
        .map(|(i, (cell_type, &c))| {
            CellSpec {
                cell_type,
                softness: None,
                pressure_constant: Some(c),
            }
            .resolve(i)
        })
        .collect::<Result<Vec<_>, _>>()?;
    ChainModel::new(cells, magnet_force_n, cfg.clone())
}
