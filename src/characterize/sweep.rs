//! Running many independent folds in parallel. Results come back in input order whatever the
//! number of threads, so sweeps are bit-identical with any `--jobs`.
use rayon::prelude::*;

use crate::sim::{
    fold, Backend, CellSpec, CellType, ChainModel, FoldDirection, FoldOutcome, Model, Pole,
    SimConfig, SimError, Softness,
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

/// A chain of cells at the given fold-table coordinates (the paper's pressure constants, N, or
/// the twin's ring stiffness, N/m, by `cfg.model`: [`Model::coordinate_for_softness`]), folding
/// the given ways at its joints.
pub fn chain(
    coordinates: &[f64],
    directions: &[FoldDirection],
    magnet_force_n: f64,
    cfg: &SimConfig,
) -> Result<ChainModel, SimError> {
    let model = cfg.model;
    let cells = types_for(directions)
        .into_iter()
        .zip(coordinates)
        .enumerate()
        .map(|(i, (cell_type, &c))| {
            let spec = match model {
                Model::Paper => CellSpec {
                    cell_type,
                    softness: None,
                    pressure_constant: Some(c),
                },
                Model::Hardware => CellSpec {
                    cell_type,
                    softness: Some(Softness::MetresPerNewton(model.softness_for_coordinate(c))),
                    pressure_constant: None,
                },
            };
            spec.resolve_for(i, model)
        })
        .collect::<Result<Vec<_>, _>>()?;
    ChainModel::new(cells, magnet_force_n, cfg.clone())
}
