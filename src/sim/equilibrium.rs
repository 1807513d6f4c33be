//! How far a chain state is from the model's equilibrium, from body positions alone (backend
//! independent): at rest, every body's pressure and connector forces must be held by its hinges,
//! its pivot and the contacts pushing on it. The residual is what no choice of constraint forces
//! (contacts only pushing) can hold.
use serde::{Deserialize, Serialize};

use super::bending;
use super::chain::{ChainModel, Vec2};
use super::constraints::EqualityConstraints;
use super::neighbours::ForceNeighbours;

/// Two bodies count as touching when their centres are closer than a diameter plus this
/// fraction of it: the reference's soft contacts and rounding leave gaps of a fraction of that.
const TOUCHING_GAP_DIAMETERS: f64 = 0.01;

/// Rounds of the contact forces' fit (projected Gauss-Seidel, each followed by the least-squares
/// hinge and pivot forces); the residual only falls with more.
const ROUNDS: usize = 1000;

/// The equilibrium residual of a state, and how well it keeps the constraints.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// Largest net force on a body that the constraints cannot hold, N.
    pub max_force_n: f64,
    /// Root mean square of that force over all bodies, N.
    pub rms_force_n: f64,
    /// The cell of the body with the largest net force.
    pub cell: usize,
    /// Largest error of a hinge's length, simulation m.
    pub hinge_error_m: f64,
    /// Largest gap between a pivot's two touching points, simulation m.
    pub pivot_gap_m: f64,
    /// Deepest overlap of two bodies that are neither hinged nor pivoted, simulation m.
    pub penetration_m: f64,
}

/// The residual of `positions` (cell-major body centres, simulation m).
pub fn residual(model: &ChainModel, positions: &[Vec2]) -> Residual {
    residual_and_net_forces(model, positions).0
}

/// The residual and the net force on every body that the constraints cannot hold, N.
pub fn residual_and_net_forces(model: &ChainModel, positions: &[Vec2]) -> (Residual, Vec<Vec2>) {
    let mut applied = vec![Vec2::zeros(); positions.len()];
    model.add_static_forces(positions, &mut ForceNeighbours::default(), &mut applied);
    bending::add_forces(model, positions, &mut applied);
    let mut equality = EqualityConstraints::new(model);
    let (hinge_error_m, pivot_gap_m) = equality.errors(positions);
    let diameter = 2.0 * model.body_radius;
    let contacts = touching_pairs(model, positions, diameter * (1.0 + TOUCHING_GAP_DIAMETERS));
    let penetration_m = contacts
        .iter()
        .map(|&(a, b)| diameter - (positions[a] - positions[b]).norm())
        .fold(0.0, f64::max);
    let normals: Vec<Vec2> = contacts
        .iter()
        .map(|&(a, b)| (positions[b] - positions[a]).normalize())
        .collect();
    let mut push = vec![0.0; contacts.len()];
    let mut net = applied.clone();
    for _ in 0..ROUNDS {
        let mut held = applied.clone();
        for ((&(a, b), n), &p) in contacts.iter().zip(&normals).zip(&push) {
            held[a] -= n * p;
            held[b] += n * p;
        }
        let reaction = equality.balance(positions, &held);
        net = held.iter().zip(&reaction).map(|(f, r)| f + r).collect();
        // Each contact's push by the amount that best cancels the net force along its normal,
        // never pulling.
        for ((&(a, b), n), p) in contacts.iter().zip(&normals).zip(push.iter_mut()) {
            let along = (net[b] - net[a]).dot(n) / 2.0;
            let next = (*p - along).max(0.0);
            net[a] -= n * (*p - next);
            net[b] += n * (*p - next);
            *p = next;
        }
    }
    let (body, max_force_n) =
        net.iter()
            .map(|f| f.norm())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (b, f)| if f > best.1 { (b, f) } else { best },
            );
    let rms_force_n = (net.iter().map(|f| f.norm_squared()).sum::<f64>() / net.len() as f64).sqrt();
    let residual = Residual {
        max_force_n,
        rms_force_n,
        cell: body / model.n,
        hinge_error_m,
        pivot_gap_m,
        penetration_m,
    };
    (residual, net)
}

/// Pairs of bodies closer than `reach` that are neither hinged nor pivoted, lower index first.
fn touching_pairs(model: &ChainModel, positions: &[Vec2], reach: f64) -> Vec<(usize, usize)> {
    let joined: std::collections::HashSet<(usize, usize)> = model
        .hinges()
        .chain(model.pivots())
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    let mut pairs = Vec::new();
    for a in 0..positions.len() {
        for b in a + 1..positions.len() {
            if (positions[a] - positions[b]).norm() < reach && !joined.contains(&(a, b)) {
                pairs.push((a, b));
            }
        }
    }
    pairs
}
