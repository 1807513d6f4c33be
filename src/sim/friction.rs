//! The twin's ground friction: Coulomb friction between each cell's Velcro pads and the bench,
//! each membrane body carrying its share of the cell's weight, so a body sliding at any speed
//! feels `mu m g` against its motion.
//!
//! Coulomb rather than viscous: the pads slide dry on the bench, and a dry contact's friction
//! does not grow with speed; it is what holds a fold short of where the magnets and the rings
//! balance, as a static load does. Implicitly: over a step of `h`, a body moving freely by `w`
//! keeps `w' = w s / |w|`, `s` the root of `s + a s / sqrt(s^2 + delta^2) = |w|`, `a = mu g h^2`
//! the most friction can take back and `delta = eps h`: exact Coulomb friction (stopping a body
//! that would move less than `a`, slowing one that moves more by `a`) regularised below the
//! speed `eps`, where the force falls smoothly to zero as a viscous drag of `mu m g / eps`. The
//! friction is then a continuous function of the state: a fold comes to the same rest whatever
//! the order of floating-point sums, and its step is stable at any coefficient. A body held
//! below the static limit creeps at most at about `eps`.
use super::chain::Vec2;

/// The length of the displacement a body keeps, m, when it would move `free` m without friction
/// and friction can take back `budget` m, regularised at `smooth` m (module docs). Never more
/// than `free`, never less than `free - budget`.
pub fn kept_length(free: f64, budget: f64, smooth: f64) -> f64 {
    if free.is_nan() || free <= 0.0 || budget <= 0.0 {
        return free.max(0.0);
    }
    // f(s) = s + a s / sqrt(s^2 + d^2) - free is increasing and concave on s >= 0, negative at
    // the start below: Newton's steps from there rise monotonically to the root.
    let mut s = (free - budget).max(0.0);
    for _ in 0..50 {
        let root = (s * s + smooth * smooth).sqrt();
        let f = s + budget * s / root - free;
        let slope = 1.0 + budget * smooth * smooth / (root * root * root);
        let next = (s - f / slope).min(free);
        if next - s <= 1e-14 * free {
            return next;
        }
        s = next;
    }
    s
}

/// The displacement `free` (m) a body keeps under friction `budget` (m) regularised at `smooth`
/// (m), [`kept_length`] along it.
pub fn kept(free: Vec2, budget: f64, smooth: f64) -> Vec2 {
    let length = free.norm();
    if length == 0.0 {
        return free;
    }
    free * (kept_length(length, budget, smooth) / length)
}

/// The fast backend's friction over a substep: what it has taken back of every body's motion so
/// far, so that each pass adjusts its own correction (like the contacts' pushes).
pub struct GroundFriction {
    /// `mu g h^2`, m.
    budget: f64,
    /// `eps h`, m.
    smooth: f64,
    taken: Vec<Vec2>,
}

impl GroundFriction {
    /// Friction `coefficient` under `gravity` (m/s^2), regularised at `regularisation` m/s, for
    /// `bodies` bodies and substeps of `h` s.
    pub fn new(coefficient: f64, gravity: f64, regularisation: f64, h: f64, bodies: usize) -> Self {
        Self {
            budget: coefficient * gravity * h * h,
            smooth: regularisation * h,
            taken: vec![Vec2::zeros(); bodies],
        }
    }

    /// Zeroes what friction has taken for a new substep.
    pub fn start_substep(&mut self) {
        self.taken.iter_mut().for_each(|t| *t = Vec2::zeros());
    }

    /// One pass: every body's motion since `previous` made what friction lets it keep of its
    /// motion without friction.
    pub fn project(&mut self, positions: &mut [Vec2], previous: &[Vec2]) {
        for ((x, p), taken) in positions.iter_mut().zip(previous).zip(&mut self.taken) {
            let free = *x - p - *taken;
            let next = kept(free, self.budget, self.smooth) - free;
            *x += next - *taken;
            *taken = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coulomb's law: a body that would move less than the budget (by far) all but stops, one
    /// that moves more is slowed by the budget; never sped up or turned back.
    #[test]
    fn friction_takes_back_at_most_its_budget() {
        let (budget, smooth) = (1e-4, 1e-8);
        assert!(kept_length(0.5e-4, budget, smooth) < 1e-7);
        let sliding = kept_length(3e-4, budget, smooth);
        assert!((sliding - 2e-4).abs() < 1e-9, "{sliding}");
        for free in [0.0, 1e-9, 1e-6, 1e-4, 1.0] {
            let s = kept_length(free, budget, smooth);
            assert!(
                s >= 0.0 && s <= free && s >= free - budget - 1e-15,
                "{free}: {s}"
            );
        }
        let v = kept(Vec2::new(3e-4, -4e-4), budget, smooth);
        assert!((v.norm() - 4e-4).abs() < 1e-9 && v.x > 0.0 && v.y < 0.0);
    }

    /// Regularised: the kept displacement is a continuous, increasing function of the free one.
    #[test]
    fn friction_is_continuous_through_zero() {
        let (budget, smooth) = (1e-4, 1e-6);
        let mut last = 0.0;
        for k in 1..=400 {
            let free = k as f64 * 1e-6;
            let s = kept_length(free, budget, smooth);
            assert!(s > last && s - last < 1e-6, "{free}: {s} after {last}");
            last = s;
        }
    }
}
