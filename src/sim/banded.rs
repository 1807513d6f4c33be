//! A banded Cholesky factorization: the solver of the chain's joint system
//! ([`super::constraints`]) and of the twin's bending ([`super::bending`]).

/// The half-bandwidth of the chain's joint system and of the twin's rings, for which the
/// factorization and the solve run with rows of a length known when compiling.
const JOINT_BAND: usize = 4;

/// A square root of a pivot of a hinge system. The system is positive definite; a vanishing pivot
/// means two hinges along one line carry no independent direction, kept finite here.
fn pivot(s: f64) -> f64 {
    s.max(1e-12).sqrt()
}

/// Cholesky factorization `A = L L^T` of a symmetric positive definite band matrix, stored by
/// rows: `L[i][band - (i - j)]` for `i - band <= j <= i`.
///
/// The solve uses `L` scaled by its diagonal, so that each unknown of a sweep waits on its
/// neighbour's through one multiply and subtract instead of a multiply, two adds and a division:
/// the sweeps are chains of dependent rows, and their latency is most of the fast backend's time.
#[derive(Clone, Debug, Default)]
pub(crate) struct BandedCholesky {
    size: usize,
    band: usize,
    l: Vec<f64>,
    /// `1 / L[i][i]`.
    inverse_diagonal: Vec<f64>,
    /// Row `i` of `L` divided by `L[i][i]`, laid out like `l`: the forward sweep's coefficients.
    forward: Vec<f64>,
    /// Column `j` of `L` below the diagonal divided by `L[j][j]`, by columns:
    /// `L[j + m][j] / L[j][j]` at `j * (band + 1) + m`, the backward sweep's coefficients.
    backward: Vec<f64>,
}

impl BandedCholesky {
    pub(crate) fn reset(&mut self, size: usize, band: usize) {
        self.size = size;
        self.band = band;
        self.l.clear();
        self.l.resize(size * (band + 1), 0.0);
    }

    /// Adds `value` at (i, j), `j <= i`, of the matrix before factoring.
    pub(crate) fn add(&mut self, i: usize, j: usize, value: f64) {
        let k = i * (self.band + 1) + self.band + j - i;
        self.l[k] += value;
    }

    pub(crate) fn factor(&mut self) {
        match self.band {
            JOINT_BAND => self.factor_of_band::<JOINT_BAND>(),
            _ => (0..self.size).for_each(|i| self.factor_row(i)),
        }
        self.scale_for_solves();
    }

    /// Row `i` of `L`, the rows before it factored.
    fn factor_row(&mut self, i: usize) {
        let w = self.band + 1;
        let first = i.saturating_sub(self.band);
        for j in first..=i {
            // Row i and row j of L over the columns both have, before column j.
            let from = first.max(j.saturating_sub(self.band));
            let row_i = &self.l[i * w + self.band + from - i..i * w + self.band + j - i];
            let row_j = &self.l[j * w + self.band + from - j..j * w + self.band];
            let dot: f64 = row_i.iter().zip(row_j).map(|(a, b)| a * b).sum();
            let k = i * w + self.band + j - i;
            let s = self.l[k] - dot;
            self.l[k] = if i == j {
                pivot(s)
            } else {
                s / self.l[j * w + self.band]
            };
        }
    }

    /// [`BandedCholesky::factor_row`] of every row for a half-bandwidth `B` known when
    /// compiling: a full row's entries are computed in registers, in the same order, so the same
    /// factor to the bit.
    fn factor_of_band<const B: usize>(&mut self) {
        let w = B + 1;
        let lead = self.size.min(B);
        (0..lead).for_each(|i| self.factor_row(i));
        for i in lead..self.size {
            let (done, rest) = self.l.split_at_mut(i * w);
            let row = &mut rest[..w];
            // Entry m is column i - B + m.
            let mut below: [f64; B] = std::array::from_fn(|m| row[m]);
            for m in 0..B {
                let row_j = &done[(i - B + m) * w..(i - B + m + 1) * w];
                let dot: f64 = (0..m).map(|k| below[k] * row_j[B - m + k]).sum();
                below[m] = (below[m] - dot) / row_j[B];
            }
            let dot: f64 = below.iter().map(|a| a * a).sum();
            row[B] = pivot(row[B] - dot);
            row[..B].copy_from_slice(&below);
        }
    }

    /// The copies of `L` scaled by its diagonal that [`BandedCholesky::solve`] sweeps over.
    fn scale_for_solves(&mut self) {
        let (b, w) = (self.band, self.band + 1);
        self.inverse_diagonal.clear();
        self.inverse_diagonal
            .extend(self.l.chunks_exact(w).map(|row| 1.0 / row[b]));
        self.forward.resize(self.l.len(), 0.0);
        for ((scaled, row), inv) in self
            .forward
            .chunks_exact_mut(w)
            .zip(self.l.chunks_exact(w))
            .zip(&self.inverse_diagonal)
        {
            for (s, l) in scaled.iter_mut().zip(row) {
                *s = l * inv;
            }
        }
        self.backward.clear();
        self.backward.resize(self.l.len(), 0.0);
        for i in 0..self.size {
            for j in i.saturating_sub(b)..i {
                self.backward[j * w + i - j] = self.l[i * w + b + j - i] * self.inverse_diagonal[j];
            }
        }
    }

    /// Solves `A y = rhs` in place: `L z = rhs`, then `L^T y = z`, each unknown from its
    /// farthest neighbour in the band to its nearest, the one it waits on.
    pub(crate) fn solve(&self, y: &mut [f64]) {
        match self.band {
            JOINT_BAND => self.solve_of_band::<JOINT_BAND>(y),
            band => self.solve_rows(y, band),
        }
    }

    /// [`BandedCholesky::solve`] for a half-bandwidth `B` known when compiling, with the last
    /// `B` unknowns of each sweep held in registers: a row waits on its neighbour through a
    /// multiply and subtract, not through a store and a load as well (45 % less time on the
    /// joints' system of a 14-cell chain). The same arithmetic in the same order, so the same
    /// result to the bit.
    fn solve_of_band<const B: usize>(&self, y: &mut [f64]) {
        let (n, w) = (self.size, B + 1);
        let lead = n.min(B);
        for i in 0..lead {
            self.forward_row(y, i, B);
        }
        if n > B {
            // Entry k is unknown i - B + k.
            let mut near: [f64; B] = std::array::from_fn(|k| y[k]);
            let rows = self.forward.chunks_exact(w).zip(&self.inverse_diagonal);
            for (y, (row, inverse)) in y[B..n].iter_mut().zip(rows.skip(B)) {
                let mut z = *y * inverse;
                for (l, near) in row.iter().zip(&near) {
                    z -= l * near;
                }
                *y = z;
                near = std::array::from_fn(|k| if k + 1 < B { near[k + 1] } else { z });
            }
        }
        for j in (n - lead..n).rev() {
            self.backward_row(y, j, B);
        }
        if n > B {
            // Entry k is unknown j + 1 + k.
            let mut far: [f64; B] = std::array::from_fn(|k| y[n - B + k]);
            let columns = self.backward.chunks_exact(w).zip(&self.inverse_diagonal);
            for (y, (column, inverse)) in y[..n - B].iter_mut().zip(columns).rev() {
                let mut x = *y * inverse;
                for (l, far) in column[1..].iter().zip(&far).rev() {
                    x -= l * far;
                }
                *y = x;
                far = std::array::from_fn(|k| if k == 0 { x } else { far[k - 1] });
            }
        }
    }

    /// [`BandedCholesky::solve`] row by row, for any half-bandwidth `band`.
    fn solve_rows(&self, y: &mut [f64], band: usize) {
        for i in 0..self.size {
            self.forward_row(y, i, band);
        }
        for j in (0..self.size).rev() {
            self.backward_row(y, j, band);
        }
    }

    /// Row `i` of the forward sweep of [`BandedCholesky::solve`] on `y`; `b` is the
    /// half-bandwidth (a constant where the caller knows it, so that the row's loop unrolls).
    #[inline(always)]
    fn forward_row(&self, y: &mut [f64], i: usize, b: usize) {
        let w = b + 1;
        let first = i.saturating_sub(b);
        let row = &self.forward[i * w + b + first - i..i * w + b];
        let mut z = y[i] * self.inverse_diagonal[i];
        for (l, y) in row.iter().zip(&y[first..i]) {
            z -= l * y;
        }
        y[i] = z;
    }

    /// Row `j` of the backward sweep of [`BandedCholesky::solve`] on `y`, of half-bandwidth `b`.
    #[inline(always)]
    fn backward_row(&self, y: &mut [f64], j: usize, b: usize) {
        let w = b + 1;
        let last = (j + b).min(self.size - 1);
        let column = &self.backward[j * w + 1..j * w + 1 + last - j];
        let mut x = y[j] * self.inverse_diagonal[j];
        for (l, y) in column.iter().zip(&y[j + 1..=last]).rev() {
            x -= l * y;
        }
        y[j] = x;
    }
}

/// [`BandedCholesky::solve`] of two systems of one size and half-bandwidth `B`, known when
/// compiling, side by side: each row of both at once, the two sweeps' last unknowns in registers
/// (in one register's two lanes, where the processor pairs them). The sweeps are independent
/// chains of dependent rows, so two take about the time of one (the twin's rings, solved two by
/// two). The arithmetic of [`BandedCholesky::solve_of_band`] for each, so each result is its own
/// solve's to the bit; kept apart from it because a version generic in the number of systems
/// slowed the joints' single solve by a sixth.
pub(crate) fn solve_pair_of_band<const B: usize>(
    [a, b]: [&BandedCholesky; 2],
    [ya, yb]: [&mut [f64]; 2],
) {
    let (n, w) = (a.size, B + 1);
    assert!(
        a.band == B && b.band == B && b.size == n && ya.len() == n && yb.len() == n,
        "two systems of band {B} and one size"
    );
    let lead = n.min(B);
    for i in 0..lead {
        a.forward_row(ya, i, B);
        b.forward_row(yb, i, B);
    }
    if n > B {
        // Entry k is unknown i - B + k of each system.
        let mut near: [[f64; 2]; B] = std::array::from_fn(|k| [ya[k], yb[k]]);
        for i in B..n {
            let (row_a, row_b) = (&a.forward[i * w..i * w + B], &b.forward[i * w..i * w + B]);
            let mut z = [ya[i] * a.inverse_diagonal[i], yb[i] * b.inverse_diagonal[i]];
            for k in 0..B {
                z[0] -= row_a[k] * near[k][0];
                z[1] -= row_b[k] * near[k][1];
            }
            [ya[i], yb[i]] = z;
            near = std::array::from_fn(|k| if k + 1 < B { near[k + 1] } else { z });
        }
    }
    for j in (n - lead..n).rev() {
        a.backward_row(ya, j, B);
        b.backward_row(yb, j, B);
    }
    if n > B {
        // Entry k is unknown j + 1 + k of each system.
        let mut far: [[f64; 2]; B] = std::array::from_fn(|k| [ya[n - B + k], yb[n - B + k]]);
        for j in (0..n - B).rev() {
            let (column_a, column_b) = (
                &a.backward[j * w + 1..(j + 1) * w],
                &b.backward[j * w + 1..(j + 1) * w],
            );
            let mut x = [ya[j] * a.inverse_diagonal[j], yb[j] * b.inverse_diagonal[j]];
            for k in (0..B).rev() {
                x[0] -= column_a[k] * far[k][0];
                x[1] -= column_b[k] * far[k][1];
            }
            [ya[j], yb[j]] = x;
            far = std::array::from_fn(|k| if k == 0 { x } else { far[k - 1] });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scaled sweeps solve the band system they factored: `A y` gives back the right-hand
    /// side, for a diagonally dominant band matrix of the joints' half-bandwidth and for a
    /// narrower one.
    #[test]
    fn the_solve_inverts_the_band_matrix() {
        for (size, band) in [(37, 4), (9, 1)] {
            let entry = |i: usize, j: usize| {
                if i == j {
                    10.0 + (i % 3) as f64
                } else {
                    ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.6
                }
            };
            let mut cholesky = BandedCholesky::default();
            cholesky.reset(size, band);
            for i in 0..size {
                for j in i.saturating_sub(band)..=i {
                    cholesky.add(i, j, entry(i, j));
                }
            }
            cholesky.factor();
            let rhs: Vec<f64> = (0..size).map(|i| (i as f64 * 0.7).sin()).collect();
            let mut y = rhs.clone();
            cholesky.solve(&mut y);
            for (i, expected) in rhs.iter().enumerate() {
                let row: f64 = (i.saturating_sub(band)..=(i + band).min(size - 1))
                    .map(|j| entry(i.max(j), i.min(j)) * y[j])
                    .sum();
                assert!(
                    (row - expected).abs() < 1e-12,
                    "row {i}: {row} against {expected}"
                );
            }
        }
    }

    /// A diagonally dominant system of the joints' band, `size` rows, unfactored; `variant`
    /// shifts its entries so that systems of one size differ.
    fn joint_band_system(size: usize, variant: usize) -> BandedCholesky {
        let mut cholesky = BandedCholesky::default();
        cholesky.reset(size, JOINT_BAND);
        for i in 0..size {
            for j in i.saturating_sub(JOINT_BAND)..=i {
                let off = ((i * 5 + j * 7 + variant * 3) % 11) as f64 * 0.1 - 0.5;
                let diagonal = 9.0 + (i % 4 + variant) as f64;
                cholesky.add(i, j, if i == j { diagonal } else { off });
            }
        }
        cholesky
    }

    /// The factorization and the solve of the joints' band, rows of a length known when
    /// compiling, give those of any band to the bit: chains shorter than the band, one row
    /// longer, and long ones.
    #[test]
    fn the_joints_band_factors_and_solves_as_any_band() {
        for size in [3, 4, 5, 9, 1426] {
            let mut fast = joint_band_system(size, 0);
            let mut any = fast.clone();
            fast.factor();
            (0..size).for_each(|i| any.factor_row(i));
            any.scale_for_solves();
            assert_eq!(fast.l, any.l, "factor of size {size}");
            let rhs: Vec<f64> = (0..size).map(|k| (k as f64 * 0.37).cos()).collect();
            let mut y_fast = rhs.clone();
            fast.solve(&mut y_fast);
            let mut y_any = rhs;
            any.solve_rows(&mut y_any, JOINT_BAND);
            assert_eq!(y_fast, y_any, "solve of size {size}");
        }
    }

    /// Two systems solved side by side give each one's own solve, to the bit, and so do systems
    /// shorter than the band.
    #[test]
    fn systems_solved_as_a_pair_are_solved_each_as_alone() {
        for size in [3, 5, 48] {
            let factors: Vec<BandedCholesky> = (0..2)
                .map(|c| {
                    let mut cholesky = joint_band_system(size, c);
                    cholesky.factor();
                    cholesky
                })
                .collect();
            let rhs: Vec<f64> = (0..2 * size).map(|k| (k as f64 * 0.37).cos()).collect();
            let mut paired = rhs.clone();
            let (ya, yb) = paired.split_at_mut(size);
            solve_pair_of_band::<JOINT_BAND>([&factors[0], &factors[1]], [ya, yb]);
            for (c, factor) in factors.iter().enumerate() {
                let mut alone = rhs[c * size..(c + 1) * size].to_vec();
                factor.solve(&mut alone);
                assert_eq!(alone, paired[c * size..(c + 1) * size], "size {size}");
            }
        }
    }
}
