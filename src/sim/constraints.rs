//! The chain's equality constraints, shared by every backend's definition of the model and solved
//! exactly by the fast backend: every hinge keeps its two membrane bodies' centres one body
//! diameter apart (the hinge sits at the neighbour's centre, as in the paper's simulator), and
//! every pivot keeps the touching points of its two cells together.
//!
//! The touching point of a membrane body is the point one body radius outside it, normal to its
//! hinge towards the next body: `x_k + M (x_{k+1} - x_k)`, with `M` half a rotation by
//! `-(pi/2 + pi/n)` ([`ChainModel::touching_point`]). A pivot is a point fixed on both membranes,
//! about which the two cells turn freely.
//!
//! All constraints together are one sparse system: ordered ring by ring, each ring's hinges from
//! its back pivot outwards to its front pivot and the pivot between two rings, the matrix
//! `J J^T` is banded with a half-bandwidth of about 4, so one Newton step of the whole set is a
//! banded Cholesky solve, linear in the number of bodies (`Projection`). Gauss-Seidel passes over
//! single hinges, by contrast, take about n^2 passes to straighten out a ring of n bodies.
use super::chain::{ChainModel, Vec2};

/// One scalar constraint: a hinge's length, or one coordinate of a pivot's two touching points.
#[derive(Clone, Copy, Debug)]
enum Row {
    /// `|x_b - x_a| - diameter`.
    Hinge { a: usize, b: usize },
    /// Coordinate `axis` of `P_a - P_b`, `P` the touching points of the pivot's two bodies.
    Pivot { a: usize, b: usize, axis: usize },
}

/// A gradient entry of a row: the body and the row's gradient with respect to its position.
type Entry = (usize, Vec2);

/// The equality constraints of a chain, in banded order, with scratch space for solving them.
pub struct EqualityConstraints {
    rows: Vec<Row>,
    /// Half-bandwidth of `J J^T` in row order.
    band: usize,
    /// Row pairs `(r, s)`, `s <= r`, that share a body, with the entry indices of the shared body
    /// in each: the non-zeros of `J J^T`.
    couplings: Vec<(usize, usize, u8, u8)>,
    /// Hinge rest length, simulation m.
    diameter: f64,
    /// The touching-point map `M` (row-major), see the module docs.
    lever: [[f64; 2]; 2],
    n: usize,
    entries: Vec<[Entry; 4]>,
    entry_count: Vec<u8>,
    values: Vec<f64>,
    factor: BandedCholesky,
    solution: Vec<f64>,
}

impl EqualityConstraints {
    pub fn new(model: &ChainModel) -> Self {
        let n = model.n;
        let mut rows = Vec::with_capacity(model.num_bodies() + 2 * model.num_cells());
        for cell in 0..model.num_cells() {
            let first = cell * n;
            // From the back pivot (body n/2) outwards both ways to the front pivot (body 0):
            // neighbouring hinges are at most two rows apart and the pivots' hinges at the ends.
            let half = n / 2;
            let mut order = vec![half];
            for offset in 1..half {
                order.push(half - offset);
                order.push(half + offset);
            }
            order.push(0);
            for k in order {
                rows.push(Row::Hinge {
                    a: first + k,
                    b: first + (k + 1) % n,
                });
            }
            if cell + 1 < model.num_cells() {
                let (a, b) = model.pivot(cell);
                for axis in 0..2 {
                    rows.push(Row::Pivot { a, b, axis });
                }
            }
        }
        let mut constraints = Self {
            band: 0,
            couplings: Vec::new(),
            diameter: 2.0 * model.body_radius,
            lever: model.touching_lever(),
            n,
            entries: vec![[(0, Vec2::zeros()); 4]; rows.len()],
            entry_count: vec![0; rows.len()],
            values: vec![0.0; rows.len()],
            factor: BandedCholesky::default(),
            solution: vec![0.0; rows.len()],
            rows,
        };
        constraints.find_couplings();
        constraints
    }

    /// Number of scalar constraints.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are none (never, for a chain of at least one cell).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    fn next_body(&self, k: usize) -> usize {
        let first = k - k % self.n;
        first + (k - first + 1) % self.n
    }

    /// The bodies each row depends on, from the structure alone (gradients at a straight chain).
    fn find_couplings(&mut self) {
        let bodies: Vec<Vec<usize>> = self
            .rows
            .iter()
            .map(|row| match *row {
                Row::Hinge { a, b } => vec![a, b],
                Row::Pivot { a, b, .. } => vec![a, self.next_body(a), b, self.next_body(b)],
            })
            .collect();
        let mut band = 0;
        let mut couplings = Vec::new();
        for r in 0..bodies.len() {
            // Rows sharing a body are never far apart in this order; 16 rows is ample.
            for s in r.saturating_sub(16)..=r {
                for (i, br) in bodies[r].iter().enumerate() {
                    for (j, bs) in bodies[s].iter().enumerate() {
                        if br == bs {
                            couplings.push((r, s, i as u8, j as u8));
                            band = band.max(r - s);
                        }
                    }
                }
            }
        }
        self.band = band;
        self.couplings = couplings;
    }

    /// Values and gradients of every row at `x`.
    fn evaluate(&mut self, x: &[Vec2]) {
        let m = self.lever;
        let apply =
            |v: Vec2| Vec2::new(m[0][0] * v.x + m[0][1] * v.y, m[1][0] * v.x + m[1][1] * v.y);
        for (r, row) in self.rows.iter().enumerate() {
            match *row {
                Row::Hinge { a, b } => {
                    let d = x[b] - x[a];
                    let length = d.norm();
                    let u = if length > 0.0 { d / length } else { Vec2::x() };
                    self.values[r] = length - self.diameter;
                    self.entries[r][0] = (a, -u);
                    self.entries[r][1] = (b, u);
                    self.entry_count[r] = 2;
                }
                Row::Pivot { a, b, axis } => {
                    let (a1, b1) = (self.next_body(a), self.next_body(b));
                    let p_a = x[a] + apply(x[a1] - x[a]);
                    let p_b = x[b] + apply(x[b1] - x[b]);
                    self.values[r] = (p_a - p_b)[axis];
                    // d P / d x_k for the hinge's far body is row `axis` of M, for the body
                    // itself row `axis` of I - M.
                    let lever = Vec2::new(m[axis][0], m[axis][1]);
                    let own = Vec2::new(
                        if axis == 0 { 1.0 } else { 0.0 },
                        if axis == 1 { 1.0 } else { 0.0 },
                    ) - lever;
                    self.entries[r] = [(a, own), (a1, lever), (b, -own), (b1, -lever)];
                    self.entry_count[r] = 4;
                }
            }
        }
    }

    /// Factors `J J^T` at the gradients last evaluated.
    fn factor(&mut self) {
        self.factor.reset(self.rows.len(), self.band);
        for &(r, s, i, j) in &self.couplings {
            let value = self.entries[r][i as usize]
                .1
                .dot(&self.entries[s][j as usize].1);
            self.factor.add(r, s, value);
        }
        self.factor.factor();
    }

    /// One Newton step towards every constraint at once: moves the bodies by the smallest
    /// displacement (equal masses) that zeroes the constraints' linearization at `x`. Returns the
    /// largest constraint error before the step, simulation m.
    pub fn project(&mut self, x: &mut [Vec2]) -> f64 {
        self.evaluate(x);
        self.factor();
        self.step(x);
        self.largest_error()
    }

    /// Like [`EqualityConstraints::project`], but with `J J^T` as last factored: a quasi-Newton
    /// step, for the passes of a substep after its first, where the bodies have moved a
    /// fraction of a body radius since (the constraints converge a little slower per pass, at a
    /// third of the cost). Where the largest constraint error exceeds `bound` (simulation m),
    /// the stale factor is no longer trusted and `J J^T` is factored afresh: far from the
    /// factored state (a chain started from another model's rest state, pushed apart by its
    /// contacts) the quasi-Newton steps grow the error tenfold per pass instead of shrinking it.
    pub fn project_again(&mut self, x: &mut [Vec2], bound: f64) -> f64 {
        self.evaluate(x);
        let error = self.largest_error();
        if error > bound {
            self.factor();
        }
        self.step(x);
        error
    }

    fn largest_error(&self) -> f64 {
        self.values.iter().fold(0.0, |e, v| e.max(v.abs()))
    }

    /// Moves the bodies by the Newton step of the constraints last evaluated (the values stay
    /// those before the step).
    fn step(&mut self, x: &mut [Vec2]) {
        self.solution.copy_from_slice(&self.values);
        self.factor.solve(&mut self.solution);
        for r in 0..self.rows.len() {
            let y = self.solution[r];
            for &(body, g) in &self.entries[r][..self.entry_count[r] as usize] {
                x[body] -= g * y;
            }
        }
    }

    /// The constraint forces that best balance `forces` (per body, N) at `x`, in the least-squares
    /// sense: `J^T lambda` with `J J^T lambda = -J forces`. Added to `forces`, they leave the part
    /// of the applied forces the constraints cannot hold.
    pub fn balance(&mut self, x: &[Vec2], forces: &[Vec2]) -> Vec<Vec2> {
        self.evaluate(x);
        self.factor();
        for r in 0..self.rows.len() {
            self.solution[r] = -self.entries[r][..self.entry_count[r] as usize]
                .iter()
                .map(|&(body, g)| g.dot(&forces[body]))
                .sum::<f64>();
        }
        self.factor.solve(&mut self.solution);
        let mut reaction = vec![Vec2::zeros(); x.len()];
        for r in 0..self.rows.len() {
            for &(body, g) in &self.entries[r][..self.entry_count[r] as usize] {
                reaction[body] += g * self.solution[r];
            }
        }
        reaction
    }

    /// The largest hinge error and the largest pivot gap at `x`, simulation m.
    pub fn errors(&mut self, x: &[Vec2]) -> (f64, f64) {
        self.evaluate(x);
        let mut hinge: f64 = 0.0;
        let mut pivot: f64 = 0.0;
        for (row, v) in self.rows.iter().zip(&self.values) {
            match row {
                Row::Hinge { .. } => hinge = hinge.max(v.abs()),
                Row::Pivot { .. } => pivot = pivot.max(v.abs()),
            }
        }
        (hinge, pivot)
    }
}

/// Cholesky factorization `A = L L^T` of a symmetric positive definite band matrix, stored by
/// rows: `L[i][band - (i - j)]` for `i - band <= j <= i`.
///
/// The solve uses `L` scaled by its diagonal, so that each unknown of a sweep waits on its
/// neighbour's through one multiply and subtract instead of a multiply, two adds and a division:
/// the sweeps are chains of dependent rows, and their latency is most of the fast backend's time.
#[derive(Default)]
struct BandedCholesky {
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
    fn reset(&mut self, size: usize, band: usize) {
        self.size = size;
        self.band = band;
        self.l.clear();
        self.l.resize(size * (band + 1), 0.0);
    }

    /// Adds `value` at (i, j), `j <= i`, of the matrix before factoring.
    fn add(&mut self, i: usize, j: usize, value: f64) {
        let k = i * (self.band + 1) + self.band + j - i;
        self.l[k] += value;
    }

    fn factor(&mut self) {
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
    fn solve(&self, y: &mut [f64]) {
        let (b, w) = (self.band, self.band + 1);
        for i in 0..self.size {
            let first = i.saturating_sub(b);
            let row = &self.forward[i * w + b + first - i..i * w + b];
            let mut z = y[i] * self.inverse_diagonal[i];
            for (l, y) in row.iter().zip(&y[first..i]) {
                z -= l * y;
            }
            y[i] = z;
        }
        for j in (0..self.size).rev() {
            let last = (j + b).min(self.size - 1);
            let column = &self.backward[j * w + 1..j * w + 1 + last - j];
            let mut x = y[j] * self.inverse_diagonal[j];
            for (l, y) in column.iter().zip(&y[j + 1..=last]).rev() {
                x -= l * y;
            }
            y[j] = x;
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
}
