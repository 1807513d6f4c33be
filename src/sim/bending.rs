//! The twin's ring bending: the elastic energy of each cell's membrane, and its implicit solve in
//! the fast backend's constraint passes.
//!
//! Every body `k` of a ring is a hinge of the discrete elastica: with `phi_k` the membrane's
//! turning at it (the angle from the hinge before it to the hinge after it), the ring's energy is
//! `E = sum EI / (2 l) (phi_k - 2 pi / N)^2`, `l` the hinge length: zero on the round ring, its
//! rest shape. Rapier takes each term as a stiff spring of `EI / l` per radian on the hinge's
//! joint.
//!
//! A hinge at N = 48 is so stiff in bending that explicit forces would need substeps of tens of
//! microseconds. The fast backend takes bending as the compliant constraints `phi_k = 2 pi / N`
//! of compliance `l / EI` (XPBD): in every pass, each ring's `(J W J^T + alpha) d lambda =
//! -(C + alpha lambda)`, `alpha = l / (EI h^2)`, `x += W J^T d lambda`, one banded solve per
//! ring (a body's turning shares bodies with its neighbours' up to two away), factored once per
//! step and reused by the passes after, like the joints ([`super::constraints`]). A turning
//! constraint moves bodies across their hinges, so it hardly stretches them and the joint solve
//! in the same pass hardly undoes it; a curvature constraint on positions (the discrete
//! Laplacian of the round ring) had stretched the hinges, and the stiffest ring then took 16
//! substeps and passes to converge.
use super::banded::{solve_pair_of_band, BandedCholesky};
use super::chain::{ChainModel, Vec2};

/// The rest turning of a ring of `n` bodies at each body, rad.
fn rest_turning(n: usize) -> f64 {
    2.0 * std::f64::consts::PI / n as f64
}

/// The turning at body `z` between the hinge from `before` and the one to `next`, rad, and its
/// gradient with respect to the three bodies.
fn turning(before: Vec2, z: Vec2, next: Vec2) -> (f64, [Vec2; 3]) {
    let (e1, e2) = (z - before, next - z);
    let perp = |e: Vec2| Vec2::new(-e.y, e.x) / e.norm_squared();
    let (g1, g2) = (perp(e1), perp(e2));
    (e1.perp(&e2).atan2(e1.dot(&e2)), [g1, -g1 - g2, g2])
}

/// The bodies of body `k`'s turning on a ring of `n`: the one before it, itself and the one
/// after it.
fn turning_bodies(k: usize, n: usize) -> [usize; 3] {
    let before = if k == 0 { n - 1 } else { k - 1 };
    let after = if k + 1 == n { 0 } else { k + 1 };
    [before, k, after]
}

/// The gradient `gradient` of body `k`'s turning times the positions of its three bodies in
/// `ring`, rad.
fn linear_turning(ring: &[Vec2], k: usize, gradient: &[Vec2; 3]) -> f64 {
    let bodies = turning_bodies(k, ring.len());
    (0..3).map(|d| gradient[d].dot(&ring[bodies[d]])).sum()
}

/// The hinge stiffness of a ring of bending stiffness `ei` (N m^2): `EI / l`, N m per radian.
pub fn hinge_stiffness(model: &ChainModel, ei: f64) -> f64 {
    ei / (2.0 * model.body_radius)
}

/// Calls `each(k, turning error, gradient)` for every body of `ring`.
fn for_each_turning(ring: &[Vec2], mut each: impl FnMut(usize, f64, [Vec2; 3])) {
    let n = ring.len();
    let rest = rest_turning(n);
    for k in 0..n {
        let [before, at, after] = turning_bodies(k, n);
        let (phi, gradient) = turning(ring[before], ring[at], ring[after]);
        each(k, phi - rest, gradient);
    }
}

/// Adds the bending forces of every twin's ring at `positions` to `forces`,
/// `-EI / l (phi_k - 2 pi / N) grad phi_k`: what the rings push with, for the equilibrium
/// residual (the backends take bending implicitly). Nothing for the paper's cells.
pub fn add_forces(model: &ChainModel, positions: &[Vec2], forces: &mut [Vec2]) {
    let Some(twin) = &model.hardware else {
        return;
    };
    let n = model.n;
    for (i, cell) in twin.cells.iter().enumerate() {
        let stiffness = hinge_stiffness(model, cell.bending_stiffness_n_m2);
        let cell_forces = &mut forces[i * n..(i + 1) * n];
        for_each_turning(model.cell_bodies(positions, i), |k, error, gradient| {
            for (b, g) in turning_bodies(k, n).into_iter().zip(&gradient) {
                cell_forces[b] -= g * (stiffness * error);
            }
        });
    }
}

/// The elastic energy of every twin's ring at `positions`, J.
pub fn energy(model: &ChainModel, positions: &[Vec2]) -> f64 {
    let Some(twin) = &model.hardware else {
        return 0.0;
    };
    let mut total = 0.0;
    for (i, cell) in twin.cells.iter().enumerate() {
        let stiffness = hinge_stiffness(model, cell.bending_stiffness_n_m2);
        for_each_turning(model.cell_bodies(positions, i), |_, error, _| {
            total += 0.5 * stiffness * error * error;
        });
    }
    total
}

/// The fast backend's bending solve: each ring's factored system and its accumulated multipliers
/// over the current substep.
pub struct BendingSolver {
    n: usize,
    /// Position of each body's turning in the banded order.
    order: Vec<usize>,
    cells: Vec<RingSystem>,
    /// Every ring's factored system.
    factors: Vec<BandedCholesky>,
    /// Scratch: the right-hand sides of two rings, one after the other.
    rhs: Vec<f64>,
}

/// One ring's multipliers and linearisation.
struct RingSystem {
    /// `l / (EI h^2)`.
    alpha: f64,
    inverse_mass: f64,
    lambda: Vec<f64>,
    /// Every body's turning gradient at the substep's start.
    gradients: Vec<[Vec2; 3]>,
    /// Every body's turning error at the substep's start less its gradient there times the
    /// positions there: the error linearised about the start is this plus the gradient times
    /// the positions, rad.
    offsets: Vec<f64>,
}

/// Half-bandwidth of a ring's system in [`banded_order`]: turnings two bodies apart share a body.
const RING_BAND: usize = 4;

impl BendingSolver {
    /// The solver of `model`'s rings at substeps of `h` s; `None` for the paper's cells.
    pub fn new(model: &ChainModel, h: f64) -> Option<Self> {
        let twin = model.hardware.as_ref()?;
        let n = model.n;
        let cells: Vec<RingSystem> = twin
            .cells
            .iter()
            .enumerate()
            .map(|(i, cell)| RingSystem {
                alpha: 1.0 / (hinge_stiffness(model, cell.bending_stiffness_n_m2) * h * h),
                inverse_mass: 1.0 / model.cell_body_mass[i],
                lambda: vec![0.0; n],
                gradients: vec![[Vec2::zeros(); 3]; n],
                offsets: vec![0.0; n],
            })
            .collect();
        Some(Self {
            n,
            order: banded_order(n),
            factors: vec![BandedCholesky::default(); cells.len()],
            rhs: vec![0.0; 2 * n],
            cells,
        })
    }

    /// Zeroes the multipliers for a new substep and linearises the turnings about its start,
    /// `start`: the passes move bodies along the gradients there only (SHAKE's directions, which
    /// keep the rings' angular momentum,
    /// [`super::constraints::EqualityConstraints::start_substep_at`]) and take the turning
    /// errors from the linearisation (bodies move a thousandth of a hinge in a substep, so it is
    /// off by about a millionth of a radian, and exact at rest), one `atan2` per body and
    /// substep instead of one per pass.
    pub fn start_substep(&mut self, start: &[Vec2]) {
        let n = self.n;
        for (i, cell) in self.cells.iter_mut().enumerate() {
            cell.lambda.iter_mut().for_each(|l| *l = 0.0);
            let ring = &start[i * n..(i + 1) * n];
            let (gradients, offsets) = (&mut cell.gradients, &mut cell.offsets);
            for_each_turning(ring, |k, error, gradient| {
                gradients[k] = gradient;
                offsets[k] = error - linear_turning(ring, k, &gradient);
            });
        }
    }

    /// One pass: every ring moved by one XPBD step of its bending constraints along the
    /// gradients at the substep's start, its system factored afresh there when `refactor`
    /// (once per step); the rings' systems solved two by two ([`solve_pair_of_band`]).
    pub fn project(&mut self, positions: &mut [Vec2], refactor: bool) {
        let (n, order) = (self.n, &self.order);
        let mut rings = self
            .cells
            .iter_mut()
            .zip(&mut self.factors)
            .zip(positions.chunks_exact_mut(n));
        let (rhs_a, rhs_b) = self.rhs.split_at_mut(n);
        loop {
            match (rings.next(), rings.next()) {
                (Some(((a, factor_a), ring_a)), Some(((b, factor_b), ring_b))) => {
                    a.prepare(factor_a, ring_a, order, rhs_a, refactor);
                    b.prepare(factor_b, ring_b, order, rhs_b, refactor);
                    solve_pair_of_band::<RING_BAND>([factor_a, factor_b], [rhs_a, rhs_b]);
                    a.apply(ring_a, order, rhs_a);
                    b.apply(ring_b, order, rhs_b);
                }
                (Some(((a, factor), ring)), None) => {
                    a.prepare(factor, ring, order, rhs_a, refactor);
                    factor.solve(rhs_a);
                    a.apply(ring, order, rhs_a);
                }
                _ => break,
            }
        }
    }
}

impl RingSystem {
    /// Writes into `rhs` the right-hand side of this ring's pass at its positions `ring`, in
    /// `order`, after factoring its system into `factor` when `refactor`.
    fn prepare(
        &self,
        factor: &mut BandedCholesky,
        ring: &[Vec2],
        order: &[usize],
        rhs: &mut [f64],
        refactor: bool,
    ) {
        if refactor {
            *factor = ring_factor(&self.gradients, order, self.inverse_mass, self.alpha);
        }
        for k in 0..ring.len() {
            let error = self.offsets[k] + linear_turning(ring, k, &self.gradients[k]);
            rhs[order[k]] = -(error + self.alpha * self.lambda[k]);
        }
    }

    /// Moves `ring` by the pass's solved multipliers' steps `steps` (in `order`).
    fn apply(&mut self, ring: &mut [Vec2], order: &[usize], steps: &[f64]) {
        let n = ring.len();
        for k in 0..n {
            let step = steps[order[k]];
            self.lambda[k] += step;
            for (b, g) in turning_bodies(k, n).into_iter().zip(&self.gradients[k]) {
                ring[b] += g * (step * self.inverse_mass);
            }
        }
    }
}

/// A ring's `J W J^T + alpha I` at the turning gradients `gradients` (body `k`'s over bodies
/// `k - 1, k, k + 1`), in `order`, factored; `W` is `inverse_mass` throughout.
fn ring_factor(
    gradients: &[[Vec2; 3]],
    order: &[usize],
    inverse_mass: f64,
    alpha: f64,
) -> BandedCholesky {
    let n = gradients.len();
    let mut factor = BandedCholesky::default();
    factor.reset(n, RING_BAND);
    for k in 0..n {
        for offset in 0..=2 {
            // Turnings k and j = k + offset share bodies k + offset - 1 ..= k + 1.
            let j = (k + offset) % n;
            let shared: f64 = (offset..3)
                .map(|d| gradients[k][d].dot(&gradients[j][d - offset]))
                .sum();
            let value = shared * inverse_mass + if offset == 0 { alpha } else { 0.0 };
            let (r, c) = (order[k].max(order[j]), order[k].min(order[j]));
            factor.add(r, c, value);
        }
    }
    factor.factor();
    factor
}

/// Each body's place in an order that makes a ring's cyclic band a plain band: from body `n/2`
/// outwards both ways, so that bodies two apart on the ring are at most four apart.
fn banded_order(n: usize) -> Vec<usize> {
    let half = n / 2;
    let mut order = vec![0; n];
    for offset in 1..half {
        order[half - offset] = 2 * offset - 1;
        order[half + offset] = 2 * offset;
    }
    order[0] = n - 1;
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A round ring has no turning error wherever it is and however it is turned; the turning's
    /// gradient is its change under small moves.
    #[test]
    fn a_round_ring_is_at_rest_and_the_gradient_is_the_turning_change() {
        let n = 48;
        let ring: Vec<Vec2> = (0..n)
            .map(|k| {
                let theta = 2.0 * std::f64::consts::PI * k as f64 / n as f64 + 0.3;
                Vec2::new(3.0, -1.0) + 0.5 * Vec2::new(theta.cos(), theta.sin())
            })
            .collect();
        for_each_turning(&ring, |_, error, _| assert!(error.abs() < 1e-12));
        let (a, b, c) = (
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.1),
            Vec2::new(1.8, 0.7),
        );
        let (phi, gradient) = turning(a, b, c);
        let moves = [
            Vec2::new(1e-7, -2e-7),
            Vec2::new(3e-7, 1e-7),
            Vec2::new(-1e-7, 2e-7),
        ];
        let (moved, _) = turning(a + moves[0], b + moves[1], c + moves[2]);
        let predicted: f64 = gradient.iter().zip(&moves).map(|(g, m)| g.dot(m)).sum();
        assert!((moved - phi - predicted).abs() < 1e-12);
    }

    /// The banded order keeps ring neighbours within two places, and bodies two apart within
    /// four: the half-bandwidth of a ring's system.
    #[test]
    fn the_ring_order_is_banded() {
        for n in [16, 48, 100] {
            let order = banded_order(n);
            let mut seen = order.clone();
            seen.sort();
            assert_eq!(seen, (0..n).collect::<Vec<_>>());
            for k in 0..n {
                assert!(order[k].abs_diff(order[(k + 1) % n]) <= 2);
                assert!(order[k].abs_diff(order[(k + 2) % n]) <= RING_BAND);
            }
        }
    }
}
