//! A banded Cholesky factorization: the solver of the chain's joint system
//! ([`super::constraints`]) and of the twin's bending ([`super::bending`]).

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
        let w = self.band + 1;
        for i in 0..self.size {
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
                    // A hinge system is positive definite; a vanishing pivot means two hinges
                    // along one line carry no independent direction, kept finite here.
                    s.max(1e-12).sqrt()
                } else {
                    s / self.l[j * w + self.band]
                };
            }
        }
        self.scale_for_solves();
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
        solve_each(std::slice::from_ref(self), y);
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

/// [`BandedCholesky::solve`] of several factorizations of one size and half-bandwidth, each on
/// its block of `ys` (the blocks one after another), row by row across them: the systems' sweeps
/// are independent chains of dependent rows, so the processor overlaps their latencies instead
/// of waiting on each in turn. Each system's result is its own solve's, to the bit.
pub(crate) fn solve_each(factors: &[BandedCholesky], ys: &mut [f64]) {
    let band = factors.first().map_or(0, |f| f.band);
    sweep_each(factors, ys, band);
}

/// [`solve_each`] for factorizations of half-bandwidth `B`, known when compiling (the twin's
/// rings): the rows' loops unroll. The same arithmetic, so the same results to the bit.
pub(crate) fn solve_each_of_band<const B: usize>(factors: &[BandedCholesky], ys: &mut [f64]) {
    assert!(
        factors.iter().all(|f| f.band == B),
        "every system of band {B}"
    );
    sweep_each(factors, ys, B);
}

#[inline(always)]
fn sweep_each(factors: &[BandedCholesky], ys: &mut [f64], band: usize) {
    let Some(size) = factors.first().map(|f| f.size) else {
        return;
    };
    debug_assert!(factors
        .iter()
        .all(|f| f.size == size && f.band == band && ys.len() == size * factors.len()));
    for i in 0..size {
        for (factor, y) in factors.iter().zip(ys.chunks_exact_mut(size)) {
            factor.forward_row(y, i, band);
        }
    }
    for j in (0..size).rev() {
        for (factor, y) in factors.iter().zip(ys.chunks_exact_mut(size)) {
            factor.backward_row(y, j, band);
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

    /// Systems solved together, of a band known at run time or when compiling, give each one's
    /// own solve, to the bit.
    #[test]
    fn systems_solved_together_are_solved_each_as_alone() {
        let (size, band) = (23, 4);
        let factors: Vec<BandedCholesky> = (0..3)
            .map(|c| {
                let mut cholesky = BandedCholesky::default();
                cholesky.reset(size, band);
                for i in 0..size {
                    for j in i.saturating_sub(band)..=i {
                        let off = ((i * 5 + j * 7 + c * 3) % 11) as f64 * 0.1 - 0.5;
                        cholesky.add(i, j, if i == j { 9.0 + c as f64 } else { off });
                    }
                }
                cholesky.factor();
                cholesky
            })
            .collect();
        let rhs: Vec<f64> = (0..3 * size).map(|k| (k as f64 * 0.37).cos()).collect();
        let mut together = rhs.clone();
        solve_each(&factors, &mut together);
        let mut of_band = rhs.clone();
        solve_each_of_band::<4>(&factors, &mut of_band);
        assert_eq!(of_band, together);
        for (c, factor) in factors.iter().enumerate() {
            let mut alone = rhs[c * size..(c + 1) * size].to_vec();
            factor.solve(&mut alone);
            assert_eq!(alone, together[c * size..(c + 1) * size]);
        }
    }
}
