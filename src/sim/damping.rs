//! The chain's damping ([`ChainModel::add_damping`]): drag on every body, each membrane damped
//! towards its cell's rigid motion ([`RigidVelocity`]), and a rotational damper at each pivot.
//! Damping changes how a chain comes to rest, not where.
use super::chain::{ChainModel, Vec2};

impl ChainModel {
    pub(super) fn add_damping(&self, positions: &[Vec2], velocities: &[Vec2], forces: &mut [Vec2]) {
        for (b, (f, v)) in forces.iter_mut().zip(velocities).enumerate() {
            let drag = self.body_mass(b) * self.cfg.drag_rate;
            *f -= v * drag;
        }
        let motions: Vec<RigidVelocity> = (0..self.num_cells())
            .map(|i| {
                RigidVelocity::of(
                    self.cell_bodies(positions, i),
                    self.cell_bodies(velocities, i),
                )
            })
            .collect();
        for (i, rigid) in motions.iter().enumerate() {
            let relative = self.cell_body_mass[i] * self.cfg.relative_damping_rate;
            for b in i * self.n..(i + 1) * self.n {
                forces[b] -= (velocities[b] - rigid.velocity_at(positions[b])) * relative;
            }
        }
        // The pivots: a rotational damper between neighbouring cells, as a torque on each cell
        // spread over its membrane bodies.
        for (i, pair) in motions.windows(2).enumerate() {
            let spin = pair[0].angular_velocity - pair[1].angular_velocity;
            for (cell, sign) in [(i, -1.0), (i + 1, 1.0)] {
                let inertia_rate = self.cfg.pivot_damping_rate * self.cell_body_mass[cell];
                let rigid = &motions[cell];
                for b in cell * self.n..(cell + 1) * self.n {
                    let r = positions[b] - rigid.centre;
                    forces[b] += Vec2::new(-r.y, r.x) * (sign * spin * inertia_rate);
                }
            }
        }
    }
}

/// The rigid-body part of the velocities of a set of points (a cell's membrane, or a chain's cell
/// centres): the velocity of their centroid and the angular velocity about it that fit their
/// velocities best (least squares). Damping the rest of a cell's motion leaves translation and
/// rotation of cells free, so a chain folds at the rate its magnets set while the membrane's own
/// vibrations die out.
pub(crate) struct RigidVelocity {
    centre: Vec2,
    velocity: Vec2,
    angular_velocity: f64,
}

impl RigidVelocity {
    pub(crate) fn of(positions: &[Vec2], velocities: &[Vec2]) -> Self {
        let n = positions.len().max(1) as f64;
        let centre = positions.iter().sum::<Vec2>() / n;
        let velocity = velocities.iter().sum::<Vec2>() / n;
        let (mut spin, mut inertia) = (0.0, 0.0);
        for (p, v) in positions.iter().zip(velocities) {
            let r = p - centre;
            spin += r.perp(&(v - velocity));
            inertia += r.norm_squared();
        }
        Self {
            centre,
            velocity,
            angular_velocity: if inertia > 0.0 { spin / inertia } else { 0.0 },
        }
    }

    pub(crate) fn velocity_at(&self, p: Vec2) -> Vec2 {
        let r = p - self.centre;
        self.velocity + self.angular_velocity * Vec2::new(-r.y, r.x)
    }
}
