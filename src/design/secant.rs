//! A factor's secant across the fabrication spread: what the fold table says a cell's softness
//! (or the magnet force) changes in a chain's predicted centres, per unit of the factor, from
//! the factor's low end of the spread to its high end. The table interpolates linearly between
//! grid points, so its own slope jumps at each; the secant takes both slopes a spread that
//! straddles one covers, where reading the table at every draw loses half the jump on average
//! (docs/experiments/2026-12-estimate-against-copies.md).
use super::DesignError;

/// What one factor (a cell's softness or the magnet force) changes in the table's prediction:
/// its secant across the part of the spread the table holds.
pub(super) struct Secant {
    /// The factors the table holds, of those within the spread: low end, high end.
    held: (f64, f64),
    /// Change of every predicted centre per unit of the factor, simulation m.
    per_unit: Vec<[f64; 2]>,
}

impl Secant {
    /// The secant of `predict` (the table's centres at a factor) over `spread` (the factors
    /// within the spread), limited to `held` (those the table holds); none where the two meet.
    pub(super) fn new(
        spread: (f64, f64),
        held: (f64, f64),
        nominal: &[[f64; 2]],
        predict: impl Fn(f64) -> Result<Vec<[f64; 2]>, DesignError>,
    ) -> Result<Self, DesignError> {
        let lo = spread.0.max(held.0).min(1.0);
        let hi = spread.1.min(held.1).max(1.0);
        let end = |f: f64| match f {
            1.0 => Ok(nominal.to_vec()),
            f => predict(f),
        };
        let per_unit = if hi > lo {
            let (a, b) = (end(lo)?, end(hi)?);
            a.iter()
                .zip(&b)
                .map(|(a, b)| [(b[0] - a[0]) / (hi - lo), (b[1] - a[1]) / (hi - lo)])
                .collect()
        } else {
            vec![[0.0; 2]; nominal.len()]
        };
        Ok(Self {
            held: (lo, hi),
            per_unit,
        })
    }

    /// Adds the secant's change at `factor` to `centres`; whether `factor` lies beyond the
    /// table.
    pub(super) fn add(&self, factor: f64, centres: &mut [[f64; 2]]) -> bool {
        let x = factor - 1.0;
        for (c, d) in centres.iter_mut().zip(&self.per_unit) {
            c[0] += d[0] * x;
            c[1] += d[1] * x;
        }
        !(self.held.0..=self.held.1).contains(&factor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One centre that moves along x by `below` per unit of a factor under 1 and by `above`
    /// over it: a table's interpolation with its slope jumping at a grid point.
    fn kinked(below: f64, above: f64) -> impl Fn(f64) -> Result<Vec<[f64; 2]>, DesignError> {
        move |f: f64| {
            let slope = if f < 1.0 { below } else { above };
            Ok(vec![[slope * (f - 1.0), 0.0]])
        }
    }

    #[test]
    fn a_secant_across_a_grid_point_takes_both_slopes_halfway() {
        let nominal = [[0.0, 0.0]];
        let secant = Secant::new((0.9, 1.1), (0.0, 2.0), &nominal, kinked(1.0, 3.0)).unwrap();
        assert!((secant.per_unit[0][0] - 2.0).abs() < 1e-12);
        // Copies drawn either side of the grid point move alike and average to the nominal
        // fold, where the kinked slopes would have moved them 0.1 on average.
        let (mut low, mut high) = (nominal.to_vec(), nominal.to_vec());
        assert!(!secant.add(0.95, &mut low));
        assert!(!secant.add(1.05, &mut high));
        assert!((low[0][0] + 0.1).abs() < 1e-12 && (high[0][0] - 0.1).abs() < 1e-12);
    }

    #[test]
    fn beyond_the_tables_end_the_one_sided_secant_goes_on() {
        let nominal = [[0.0, 0.0]];
        // The table ends at the nominal factor: the slope below it is continued above it.
        let secant = Secant::new((0.9, 1.1), (0.5, 1.0), &nominal, kinked(1.0, 3.0)).unwrap();
        let mut copy = nominal.to_vec();
        assert!(
            secant.add(1.05, &mut copy),
            "a factor beyond the table is counted"
        );
        assert!((copy[0][0] - 0.05).abs() < 1e-12, "{copy:?}");
        // Where the table holds none of the spread but the nominal value, nothing moves.
        let none = Secant::new((1.0, 1.0), (0.5, 1.0), &nominal, kinked(1.0, 3.0)).unwrap();
        let mut copy = nominal.to_vec();
        none.add(1.05, &mut copy);
        assert_eq!(copy, nominal);
    }
}
