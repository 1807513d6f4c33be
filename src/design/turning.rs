//! What every cell of a design must turn against what its folds can: the layout's turning at
//! each interior cell beside the range the fold table gives for that cell's two joints at the
//! design's magnet force, and the turning the verification folded.
use serde::Serialize;

use crate::characterize::{FoldModel, TableError};
use crate::sim::FoldDirection;

/// Turning beyond a cell's reachable range, deg, from which the design warns: smaller excesses
/// are absorbed by the neighbouring cells and the fit's tolerances.
pub const BEYOND_RANGE_WARNING_DEG: f64 = 5.0;

/// One interior cell's turning: asked, reachable and folded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellTurning {
    /// Index of the cell in the chain.
    pub cell: usize,
    /// Turning the layout asks of the cell, deg (positive = left).
    pub required_deg: f64,
    /// Smallest and largest turning the cell's two joints reach at the design's magnet force,
    /// over every softness of the fold table, deg.
    pub reachable_deg: [f64; 2],
    /// Turning of the fold it was measured on, deg: the verification's in a design (design.json's
    /// `verified_deg`), the fold table's in a prediction.
    #[serde(rename = "verified_deg")]
    pub folded_deg: f64,
}

impl CellTurning {
    /// How far the required turning lies outside the reachable range, deg (0 inside it).
    pub fn beyond_range_deg(&self) -> f64 {
        let [lo, hi] = self.reachable_deg;
        (lo - self.required_deg)
            .max(self.required_deg - hi)
            .max(0.0)
    }
}

/// The interior cells' turning of a chain whose joints fold `directions`, laid out to turn by
/// `required_deg` at every cell (0 at both ends) and folded to turn by `folded_deg` at every
/// interior cell.
pub fn cell_turnings(
    table: &FoldModel,
    directions: &[FoldDirection],
    magnet_force_n: f64,
    required_deg: &[f64],
    folded_deg: &[f64],
) -> Result<Vec<CellTurning>, TableError> {
    directions
        .windows(2)
        .zip(folded_deg)
        .enumerate()
        .map(|(k, (joints, &folded_deg))| {
            let (lo, hi) = table.turning_range_deg(joints[0], joints[1], magnet_force_n)?;
            Ok(CellTurning {
                cell: k + 1,
                required_deg: required_deg[k + 1],
                reachable_deg: [lo, hi],
                folded_deg,
            })
        })
        .collect()
}

/// The cells asked to turn more than [`BEYOND_RANGE_WARNING_DEG`] beyond what their folds reach.
pub fn beyond_range(turnings: &[CellTurning]) -> Vec<CellTurning> {
    turnings
        .iter()
        .filter(|t| t.beyond_range_deg() > BEYOND_RANGE_WARNING_DEG)
        .cloned()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::DEFAULT_MAGNET_FORCE_N;
    use FoldDirection::{Down, Up};

    #[test]
    fn like_folds_turn_one_way_and_opposite_folds_little() {
        let table = FoldModel::builtin().unwrap();
        let force = DEFAULT_MAGNET_FORCE_N;
        let (lo, hi) = table.turning_range_deg(Up, Up, force).unwrap();
        assert!(lo > 0.0 && hi > lo, "like folds up turn left: {lo}..{hi}");
        let (down_lo, down_hi) = table.turning_range_deg(Down, Down, force).unwrap();
        assert_eq!((down_lo, down_hi), (-hi, -lo));
        let (o_lo, o_hi) = table.turning_range_deg(Up, Down, force).unwrap();
        assert!(
            o_lo < 0.0 && o_hi > 0.0 && o_hi < lo,
            "opposite: {o_lo}..{o_hi}"
        );
    }

    /// The parity of the connector model: a cell turns little only between opposite folds, so the
    /// joint directions alternate along nearly straight cells, and two left turns by like folds
    /// can have two straight cells between them but not one.
    #[test]
    fn like_signed_turns_need_an_even_number_of_straight_cells_between() {
        let table = FoldModel::builtin().unwrap();
        let force = DEFAULT_MAGNET_FORCE_N;
        let (like_lo, _) = table.turning_range_deg(Up, Up, force).unwrap();
        let turns_left = |a, b| table.turning_range_deg(a, b, force).unwrap().0 >= like_lo;
        let straight = |a, b| {
            let (lo, hi) = table.turning_range_deg(a, b, force).unwrap();
            lo < 0.0 && hi > 0.0 && hi < like_lo
        };
        let directions = |bits: u32, joints: usize| -> Vec<FoldDirection> {
            (0..joints)
                .map(|j| if bits >> j & 1 == 1 { Up } else { Down })
                .collect()
        };
        // Cells between joints (d[i], d[i + 1]): left, then `gap` straight, then left.
        let pattern = |gap: usize| {
            let joints = gap + 3;
            (0..1u32 << joints).any(|bits| {
                let d = directions(bits, joints);
                turns_left(d[0], d[1])
                    && (1..=gap).all(|k| straight(d[k], d[k + 1]))
                    && turns_left(d[gap + 1], d[gap + 2])
            })
        };
        assert!(!pattern(1), "left, one straight cell, left");
        assert!(pattern(2), "left, two straight cells, left");
        assert!(!pattern(3));
    }

    #[test]
    fn a_corner_sharper_than_the_folds_is_beyond_range() {
        let table = FoldModel::builtin().unwrap();
        let directions = [Up, Up, Down, Down];
        let required = [0.0, 150.0, 0.0, -40.0, 0.0];
        let verified = [80.0, 0.0, -40.0];
        let turnings = cell_turnings(
            table,
            &directions,
            DEFAULT_MAGNET_FORCE_N,
            &required,
            &verified,
        )
        .unwrap();
        assert_eq!(turnings.len(), 3);
        let beyond = beyond_range(&turnings);
        assert_eq!(beyond.len(), 1, "{turnings:?}");
        assert_eq!(beyond[0].cell, 1);
        assert!(beyond[0].beyond_range_deg() > 50.0);
    }
}
