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
use super::banded::BandedCholesky;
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
    /// Every body's inverse mass relative to the first body's: the Newton step moves each body
    /// in proportion (all 1 for the paper's cells, which weigh the same).
    weights: Vec<f64>,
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
            weights: model.relative_inverse_masses(),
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

    /// Values and gradients of every row at `x`, in one sweep: a hinge's length serves both
    /// (the same arithmetic as [`EqualityConstraints::evaluate_gradients`] and
    /// [`EqualityConstraints::evaluate_values`] apart, so the same results to the bit).
    fn evaluate(&mut self, x: &[Vec2]) {
        for r in 0..self.rows.len() {
            match self.rows[r] {
                Row::Hinge { a, b } => {
                    let d = x[b] - x[a];
                    let length = d.norm();
                    self.set_hinge_gradient(r, (a, b), d, length);
                    self.values[r] = length - self.diameter;
                }
                Row::Pivot { a, b, axis } => {
                    self.set_pivot_gradient(r, (a, b), axis);
                    self.values[r] = self.pivot_value(x, (a, b), axis);
                }
            }
        }
    }

    /// The touching point of the hinge from body `a` to `a1`, `x_a + M (x_a1 - x_a)`.
    fn touching_point(&self, x: &[Vec2], a: usize, a1: usize) -> Vec2 {
        let m = self.lever;
        let v = x[a1] - x[a];
        x[a] + Vec2::new(m[0][0] * v.x + m[0][1] * v.y, m[1][0] * v.x + m[1][1] * v.y)
    }

    /// Coordinate `axis` of the gap between the touching points of pivot bodies `a` and `b`.
    fn pivot_value(&self, x: &[Vec2], (a, b): (usize, usize), axis: usize) -> f64 {
        let p_a = self.touching_point(x, a, self.next_body(a));
        let p_b = self.touching_point(x, b, self.next_body(b));
        (p_a - p_b)[axis]
    }

    /// Every row's value at `x`.
    fn evaluate_values(&mut self, x: &[Vec2]) {
        for r in 0..self.rows.len() {
            self.values[r] = match self.rows[r] {
                Row::Hinge { a, b } => (x[b] - x[a]).norm() - self.diameter,
                Row::Pivot { a, b, axis } => self.pivot_value(x, (a, b), axis),
            };
        }
    }

    /// Every row's gradient at `x`.
    fn evaluate_gradients(&mut self, x: &[Vec2]) {
        for r in 0..self.rows.len() {
            match self.rows[r] {
                Row::Hinge { a, b } => {
                    let d = x[b] - x[a];
                    self.set_hinge_gradient(r, (a, b), d, d.norm());
                }
                Row::Pivot { a, b, axis } => self.set_pivot_gradient(r, (a, b), axis),
            }
        }
    }

    /// Row `r`'s gradient, a hinge from body `a` to `b` along `d` of `length`.
    fn set_hinge_gradient(&mut self, r: usize, (a, b): (usize, usize), d: Vec2, length: f64) {
        let u = if length > 0.0 { d / length } else { Vec2::x() };
        self.entries[r][0] = (a, -u);
        self.entries[r][1] = (b, u);
        self.entry_count[r] = 2;
    }

    /// Row `r`'s gradient, coordinate `axis` of pivot bodies `a` and `b` (constant: the
    /// touching points are linear in the positions).
    fn set_pivot_gradient(&mut self, r: usize, (a, b): (usize, usize), axis: usize) {
        let m = self.lever;
        let (a1, b1) = (self.next_body(a), self.next_body(b));
        // d P / d x_k for the hinge's far body is row `axis` of M, for the body itself row
        // `axis` of I - M.
        let lever = Vec2::new(m[axis][0], m[axis][1]);
        let own = Vec2::new(
            if axis == 0 { 1.0 } else { 0.0 },
            if axis == 1 { 1.0 } else { 0.0 },
        ) - lever;
        self.entries[r] = [(a, own), (a1, lever), (b, -own), (b1, -lever)];
        self.entry_count[r] = 4;
    }

    /// Factors `J W J^T` at the gradients last evaluated, `W` the relative inverse masses.
    fn factor(&mut self) {
        self.factor.reset(self.rows.len(), self.band);
        for &(r, s, i, j) in &self.couplings {
            let (body, gradient) = self.entries[r][i as usize];
            let value = gradient.dot(&self.entries[s][j as usize].1) * self.weights[body];
            self.factor.add(r, s, value);
        }
        self.factor.factor();
    }

    /// One Newton step towards every constraint at once: moves the bodies by the smallest
    /// mass-weighted displacement that zeroes the constraints' linearization at `x`. Returns the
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
        self.step_with_refactor_above(x, bound)
    }

    /// Takes the constraints' directions of a substep at its start, `start` (SHAKE, Ryckaert,
    /// Ciccotti and Berendsen 1977), factoring `J W J^T` there when `refactor`: the passes'
    /// [`EqualityConstraints::project_along_start`] then move bodies only along them, which
    /// keeps the chain's linear and angular momentum exactly, where directions taken at the
    /// predicted positions turn a little with every pair that rotates in the substep and push
    /// the chain round ([`super::xpbd_backend`]).
    pub fn start_substep_at(&mut self, start: &[Vec2], refactor: bool) {
        self.evaluate_gradients(start);
        if refactor {
            self.factor();
        }
    }

    /// One quasi-Newton step towards every constraint at `x` along the directions of
    /// [`EqualityConstraints::start_substep_at`], refactoring there when the largest error
    /// exceeds `bound` (as [`EqualityConstraints::project_again`]). Returns the largest
    /// constraint error before the step, simulation m.
    pub fn project_along_start(&mut self, x: &mut [Vec2], bound: f64) -> f64 {
        self.evaluate_values(x);
        self.step_with_refactor_above(x, bound)
    }

    /// The Newton step of the rows last evaluated, `J W J^T` factored afresh first when their
    /// largest error exceeds `bound`; returns that error.
    fn step_with_refactor_above(&mut self, x: &mut [Vec2], bound: f64) -> f64 {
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
                x[body] -= g * (y * self.weights[body]);
            }
        }
    }

    /// The constraint forces that best balance `forces` (per body, N) at `x`, in the least-squares
    /// sense weighted by the inverse masses `W`: `J^T lambda` with `J W J^T lambda = -J W
    /// forces`. Added to `forces`, they leave the part of the applied forces the constraints
    /// cannot hold.
    pub fn balance(&mut self, x: &[Vec2], forces: &[Vec2]) -> Vec<Vec2> {
        self.evaluate(x);
        self.factor();
        for r in 0..self.rows.len() {
            self.solution[r] = -self.entries[r][..self.entry_count[r] as usize]
                .iter()
                .map(|&(body, g)| g.dot(&(forces[body] * self.weights[body])))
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
