//! Fold directions (the magnet types) from the signs of the required turning: a dynamic programme
//! over the joints picks the up/down pattern whose best-case turning at every interior cell is
//! closest to the required one.
use crate::characterize::FoldModel;
use crate::numeric::log_spaced;
use crate::sim::FoldDirection;

use super::DesignError;

const DIRECTIONS: [FoldDirection; 2] = [FoldDirection::Up, FoldDirection::Down];

/// Pressure-constant levels tried per cell when costing a direction pair.
const LEVELS: usize = 7;

/// Squared error (deg^2) of the best uniform-softness fold of a cell between joints `before`,
/// `after` against `required_deg`.
fn cell_cost(
    model: &FoldModel,
    before: FoldDirection,
    after: FoldDirection,
    required_deg: f64,
    force: f64,
) -> Result<f64, DesignError> {
    let (lo, hi) = model.pressure_constant_range();
    let mut best = f64::INFINITY;
    for c in log_spaced(lo, hi, LEVELS) {
        let t = model.triple(before, after, [c, c, c], force)?.turning_deg;
        best = best.min((t - required_deg).powi(2));
    }
    Ok(best)
}

/// Joint directions for a chain of `required_deg.len()` cells (turning wanted at each cell; the
/// end cells' values are ignored).
pub fn choose_directions(
    model: &FoldModel,
    required_deg: &[f64],
    force: f64,
) -> Result<Vec<FoldDirection>, DesignError> {
    let n = required_deg.len();
    if n < 2 {
        return Ok(Vec::new());
    }
    let joints = n - 1;
    // cost[j][d]: best total cost of cells 1..=j with joint j folding DIRECTIONS[d].
    let mut cost = vec![[0.0_f64; 2]; joints];
    let mut from = vec![[0_usize; 2]; joints];
    for j in 1..joints {
        for (d, &after) in DIRECTIONS.iter().enumerate() {
            let mut best = (f64::INFINITY, 0);
            for (p, &before) in DIRECTIONS.iter().enumerate() {
                let c = cost[j - 1][p] + cell_cost(model, before, after, required_deg[j], force)?;
                if c < best.0 {
                    best = (c, p);
                }
            }
            cost[j][d] = best.0;
            from[j][d] = best.1;
        }
    }
    let mut d = if cost[joints - 1][0] <= cost[joints - 1][1] {
        0
    } else {
        1
    };
    let mut dirs = vec![DIRECTIONS[d]; joints];
    for j in (1..joints).rev() {
        d = from[j][d];
        dirs[j - 1] = DIRECTIONS[d];
    }
    Ok(dirs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::DEFAULT_MAGNET_FORCE_N;
    use FoldDirection::{Down, Up};

    fn directions(required_deg: &[f64]) -> Vec<FoldDirection> {
        let model = FoldModel::builtin().unwrap();
        choose_directions(model, required_deg, DEFAULT_MAGNET_FORCE_N).unwrap()
    }

    /// Like folds turn a cell (up left, down right), opposite folds hardly: a chain asked to turn
    /// left at every cell folds up at every joint, one asked to stay straight alternates.
    #[test]
    fn turns_fold_alike_and_straight_cells_alternate() {
        assert_eq!(directions(&[0.0, 60.0, 60.0, 60.0, 0.0]), [Up; 4]);
        assert_eq!(directions(&[0.0, -60.0, -60.0, -60.0, 0.0]), [Down; 4]);
        let straight = directions(&[0.0; 6]);
        assert!(straight.windows(2).all(|w| w[0] != w[1]), "{straight:?}");
    }

    /// The programme's pattern costs no more than any other pattern of the chain's joints
    /// (every one of the 2^5 tried), summed as it sums them.
    #[test]
    fn the_chosen_pattern_is_the_cheapest_of_all() {
        let model = FoldModel::builtin().unwrap();
        let force = DEFAULT_MAGNET_FORCE_N;
        let required = [0.0, 70.0, 5.0, -40.0, -80.0, 0.0];
        let cost = |dirs: &[FoldDirection]| -> f64 {
            dirs.windows(2)
                .enumerate()
                .map(|(k, w)| cell_cost(model, w[0], w[1], required[k + 1], force).unwrap())
                .sum()
        };
        let chosen = choose_directions(model, &required, force).unwrap();
        assert_eq!(chosen.len(), required.len() - 1);
        let best = (0..1u32 << chosen.len())
            .map(|bits| {
                let dirs: Vec<FoldDirection> = (0..chosen.len())
                    .map(|j| if bits >> j & 1 == 1 { Up } else { Down })
                    .collect();
                cost(&dirs)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(cost(&chosen) <= best + 1e-9, "{} > {best}", cost(&chosen));
    }

    #[test]
    fn a_chain_of_one_cell_has_no_joints() {
        assert!(directions(&[0.0]).is_empty());
        assert_eq!(directions(&[0.0, 0.0]).len(), 1);
    }
}
