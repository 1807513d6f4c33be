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
    kept_lengths([free], budget, smooth)[0]
}

/// Bodies whose Newton steps [`GroundFriction::project`] takes together.
const GROUP: usize = 8;

/// [`kept_length`] of several bodies at once: each body's Newton steps are the scalar ones, to
/// the bit, but the bodies' steps are independent, so the processor overlaps their latencies
/// (a square root and two divisions in each dependent step) instead of waiting on each in turn.
/// A body that has converged keeps its root while the others go on.
fn kept_lengths<const L: usize>(free: [f64; L], budget: f64, smooth: f64) -> [f64; L] {
    let mut kept = free.map(|f| f.max(0.0));
    let mut active = free.map(|f| !f.is_nan() && f > 0.0 && budget > 0.0);
    // f(s) = s + a s / sqrt(s^2 + d^2) - free is increasing and concave on s >= 0, negative at
    // the start below: Newton's steps from there rise monotonically to the root.
    let mut s = free.map(|f| (f - budget).max(0.0));
    for _ in 0..50 {
        if !active.contains(&true) {
            return kept;
        }
        for l in 0..L {
            let root = (s[l] * s[l] + smooth * smooth).sqrt();
            let f = s[l] + budget * s[l] / root - free[l];
            let slope = 1.0 + budget * smooth * smooth / (root * root * root);
            let next = (s[l] - f / slope).min(free[l]);
            let converged = next - s[l] <= 1e-14 * free[l];
            if active[l] {
                kept[l] = next;
                active[l] = !converged;
            }
            s[l] = next;
        }
    }
    kept
}

/// The displacement `free` (m) a body keeps under friction `budget` (m) regularised at `smooth`
/// (m), [`kept_length`] along it.
pub fn kept(free: Vec2, budget: f64, smooth: f64) -> Vec2 {
    let length = free.norm();
    along(free, kept_length(length, budget, smooth), length)
}

/// `free` of length `length` (m) shortened to `kept` m.
fn along(free: Vec2, kept: f64, length: f64) -> Vec2 {
    if length == 0.0 {
        return free;
    }
    free * (kept / length)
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
    /// motion without friction, [`kept`] along it, the bodies' lengths solved in groups
    /// ([`kept_lengths`]).
    pub fn project(&mut self, positions: &mut [Vec2], previous: &[Vec2]) {
        let (positions, previous, taken) = (
            positions.chunks_mut(GROUP),
            previous.chunks(GROUP),
            self.taken.chunks_mut(GROUP),
        );
        for ((x, p), taken) in positions.zip(previous).zip(taken) {
            let mut free = [Vec2::zeros(); GROUP];
            let mut lengths = [0.0; GROUP];
            for (l, ((x, p), taken)) in x.iter().zip(p).zip(taken.iter()).enumerate() {
                free[l] = *x - p - *taken;
                lengths[l] = free[l].norm();
            }
            let kept = kept_lengths(lengths, self.budget, self.smooth);
            for (l, (x, taken)) in x.iter_mut().zip(taken.iter_mut()).enumerate() {
                let next = along(free[l], kept[l], lengths[l]) - free[l];
                *x += next - *taken;
                *taken = next;
            }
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

    /// The root of `s + a s / sqrt(s^2 + d^2) = free` by bisection on `[free - a, free]`: the
    /// reference the Newton steps are checked against.
    fn bisected_root(free: f64, budget: f64, smooth: f64) -> f64 {
        let (mut lo, mut hi) = ((free - budget).max(0.0), free);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid + budget * mid / (mid * mid + smooth * smooth).sqrt() < free {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The grouped solve finds every body's root (to 1e-12 of its motion, against bisection),
    /// whatever the other bodies of its group are doing (stopped, near the static limit,
    /// sliding, at rest, NaN), and gives each the scalar solve's root to the bit.
    #[test]
    fn grouped_friction_solve_is_each_bodys_own() {
        let (budget, smooth) = (1.66e-8, 1.3e-9);
        let motions: Vec<f64> = (0..64)
            .map(|k| match k % 8 {
                0 => 0.0,
                1 => f64::NAN,
                2 => budget * (0.01 + 0.013 * k as f64),
                3 => budget * (1.0 + 1e-3 * (k as f64 - 32.0)),
                _ => budget * (1.0 + 0.37 * k as f64),
            })
            .collect();
        for group in motions.chunks_exact(GROUP) {
            let free: [f64; GROUP] = group.try_into().unwrap();
            let kept = kept_lengths(free, budget, smooth);
            for (free, kept) in free.into_iter().zip(kept) {
                if free.is_nan() {
                    assert_eq!(kept, 0.0);
                    continue;
                }
                assert_eq!(kept.to_bits(), kept_length(free, budget, smooth).to_bits());
                let root = bisected_root(free, budget, smooth);
                assert!(
                    (kept - root).abs() <= 1e-12 * free,
                    "{free}: {kept} against {root}"
                );
            }
        }
    }
}
