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
//!
//! The root is found by Newton's steps from below, started at the largest of the roots of the
//! law's linear bounds (its tangents), a few steps for each body in each pass; the fast backend
//! takes them for groups of bodies at once, whose latencies overlap ([`CoulombLaw`]).
use super::chain::Vec2;

/// The length of the displacement a body keeps, m, when it would move `free` m without friction
/// and friction can take back `budget` m, regularised at `smooth` m (module docs). Never more
/// than `free`, never less than `free - budget`.
pub fn kept_length(free: f64, budget: f64, smooth: f64) -> f64 {
    CoulombLaw::new(budget, smooth).kept_lengths([free])[0]
}

/// Bodies whose Newton steps [`GroundFriction::project`] takes together.
const GROUP: usize = 8;

/// Tangents of the friction's share `s / sqrt(s^2 + d^2)` whose roots bound a body's kept
/// length from below: at 0 and at these multiples of `(a / d)^(1/3) d`, about where the kept
/// length of a body at the static limit lies (the root for `free = a` is `(a d^2 / 2)^(1/3)`
/// when `a >> d`).
const TANGENT_POINTS: [f64; 4] = [0.25, 0.5, 1.0, 2.0];

/// A body's kept length is taken as its root once Newton's last step predicts an error below
/// this share of the free motion (as close as the steps themselves could tell).
const ROOT_TOLERANCE: f64 = 1e-14;

/// The implicit, regularised Coulomb law of one substep (module docs), with what its solve
/// needs precomputed.
#[derive(Clone, Debug)]
struct CoulombLaw {
    /// `a = mu g h^2`, m.
    budget: f64,
    /// `d^2 = (eps h)^2`, m^2.
    smooth_squared: f64,
    /// Each tangent's root at free motion `w` is `(w - offset) * scale`.
    tangents: [(f64, f64); TANGENT_POINTS.len() + 1],
}

impl CoulombLaw {
    fn new(budget: f64, smooth: f64) -> Self {
        let smooth_squared = smooth * smooth;
        let scale = smooth * (budget / smooth).cbrt();
        let tangent = |at: f64| {
            // s / sqrt(s^2 + d^2) is concave on s >= 0: below its tangent at `at`, so the root
            // of s + a (share + slope (s - at)) = w is below the kept length.
            let q = at * at + smooth_squared;
            let (share, slope) = (at / q.sqrt(), smooth_squared / (q * q.sqrt()));
            (budget * (share - slope * at), 1.0 / (1.0 + budget * slope))
        };
        let mut tangents = [tangent(0.0); TANGENT_POINTS.len() + 1];
        for (t, at) in tangents[1..].iter_mut().zip(TANGENT_POINTS) {
            *t = tangent(at * scale);
        }
        Self {
            budget,
            smooth_squared,
            tangents,
        }
    }

    /// A start at most the kept length of a body that would move `free` m: the largest root of
    /// the tangents' bounds and of the sliding bound `free - a`.
    #[inline]
    fn first_guess(&self, free: f64) -> f64 {
        let mut guess = free - self.budget;
        for &(offset, scale) in &self.tangents {
            guess = guess.max((free - offset) * scale);
        }
        guess
    }

    /// [`kept_length`] of several bodies at once. `f(s) = s + a s / sqrt(s^2 + d^2) - free` is
    /// increasing and concave on s >= 0, negative at the first guess: Newton's steps from there
    /// rise monotonically to the root. Each step is one square root and one division (`f / f'`
    /// over a common denominator), and the bodies' steps are independent, so the processor
    /// overlaps their latencies instead of waiting on each in turn; a body whose step predicts an
    /// error below [`ROOT_TOLERANCE`] (the step squared times `f''`'s bound `0.86 a / d^2`)
    /// keeps its root while the others go on.
    #[inline(always)]
    fn kept_lengths<const L: usize>(&self, free: [f64; L]) -> [f64; L] {
        let (a, d2) = (self.budget, self.smooth_squared);
        // A lane's mask is all ones while its body is still stepping: selecting by bits keeps
        // the lanes' work in vector registers.
        let (mut kept, mut active, mut s) = ([0.0; L], [0u64; L], [0.0; L]);
        for l in 0..L {
            kept[l] = free[l].max(0.0);
            active[l] = if free[l] > 0.0 && a > 0.0 {
                u64::MAX
            } else {
                0
            };
            s[l] = self.first_guess(free[l]);
        }
        for _ in 0..50 {
            if active.iter().all(|&m| m == 0) {
                break;
            }
            for l in 0..L {
                let q = s[l] * s[l] + d2;
                let root = q.sqrt();
                let step = q * ((s[l] - free[l]) * root + a * s[l]) / (q * root + a * d2);
                let next = (s[l] - step).min(free[l]);
                let converged = 0.5 * a * step * step <= ROOT_TOLERANCE * free[l] * d2;
                kept[l] =
                    f64::from_bits((next.to_bits() & active[l]) | (kept[l].to_bits() & !active[l]));
                active[l] &= if converged { 0 } else { u64::MAX };
                s[l] = next;
            }
        }
        kept
    }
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
    law: CoulombLaw,
    taken: Vec<Vec2>,
    /// Whether the processor has AVX2, whose registers hold a group's lengths in half as many.
    #[cfg(target_arch = "x86_64")]
    wide: bool,
}

impl GroundFriction {
    /// Friction `coefficient` under `gravity` (m/s^2), regularised at `regularisation` m/s, for
    /// `bodies` bodies and substeps of `h` s.
    pub fn new(coefficient: f64, gravity: f64, regularisation: f64, h: f64, bodies: usize) -> Self {
        Self {
            law: CoulombLaw::new(coefficient * gravity * h * h, regularisation * h),
            taken: vec![Vec2::zeros(); bodies],
            #[cfg(target_arch = "x86_64")]
            wide: std::is_x86_feature_detected!("avx2"),
        }
    }

    /// Zeroes what friction has taken for a new substep.
    pub fn start_substep(&mut self) {
        self.taken.iter_mut().for_each(|t| *t = Vec2::zeros());
    }

    /// One pass: every body's motion since `previous` made what friction lets it keep of its
    /// motion without friction, [`kept`] along it, the bodies' lengths solved in groups
    /// ([`CoulombLaw::kept_lengths`]).
    pub fn project(&mut self, positions: &mut [Vec2], previous: &[Vec2]) {
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: the processor has AVX2 (checked in `new`).
            return unsafe { self.project_avx2(positions, previous) };
        }
        self.project_groups(positions, previous);
    }

    /// [`GroundFriction::project`] compiled for AVX2, four lanes to a register instead of two:
    /// the same operations, each rounded as without it (no fused multiply-adds), so the same
    /// result to the bit.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn project_avx2(&mut self, positions: &mut [Vec2], previous: &[Vec2]) {
        self.project_groups(positions, previous);
    }

    #[inline(always)]
    fn project_groups(&mut self, positions: &mut [Vec2], previous: &[Vec2]) {
        let law = &self.law;
        let mut x = positions.chunks_exact_mut(GROUP);
        let mut p = previous.chunks_exact(GROUP);
        let mut taken = self.taken.chunks_exact_mut(GROUP);
        for ((x, p), taken) in (&mut x).zip(&mut p).zip(&mut taken) {
            let x: &mut [Vec2; GROUP] = x.try_into().expect("a whole group");
            law.project_group(x, p, taken);
        }
        law.project_group(x.into_remainder(), p.remainder(), taken.into_remainder());
    }
}

impl CoulombLaw {
    /// [`GroundFriction::project`] of at most [`GROUP`] bodies: positions `x`, positions at the
    /// substep's start `p`, what friction has taken of their motion so far `taken`.
    #[inline(always)]
    fn project_group(&self, x: &mut [Vec2], p: &[Vec2], taken: &mut [Vec2]) {
        let mut free = [Vec2::zeros(); GROUP];
        let mut lengths = [0.0; GROUP];
        for l in 0..x.len() {
            free[l] = x[l] - p[l] - taken[l];
            lengths[l] = free[l].norm();
        }
        let kept = self.kept_lengths(lengths);
        for l in 0..x.len() {
            let next = along(free[l], kept[l], lengths[l]) - free[l];
            x[l] += next - taken[l];
            taken[l] = next;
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
    /// sliding, at rest, NaN), each as it would alone, to the bit; at the twin's default ratio
    /// of budget to regularisation (about 13) and far from it both ways.
    #[test]
    fn grouped_friction_solve_finds_each_bodys_root() {
        for (budget, smooth) in [(1.66e-8, 1.3e-9), (1e-4, 1e-9), (1e-9, 1e-7)] {
            let law = CoulombLaw::new(budget, smooth);
            let motions: Vec<f64> = (0..256)
                .map(|k| match k % 8 {
                    0 => 0.0,
                    1 => f64::NAN,
                    2 => budget * 1e-3 * k as f64,
                    3 | 4 => budget * (1.0 + 1e-3 * (k as f64 - 128.0)),
                    5 => budget * 10f64.powf(k as f64 / 64.0 - 2.0),
                    _ => budget * (1.0 + 0.37 * k as f64),
                })
                .collect();
            for group in motions.chunks_exact(GROUP) {
                let free: [f64; GROUP] = group.try_into().unwrap();
                let kept = law.kept_lengths(free);
                for (free, kept) in free.into_iter().zip(kept) {
                    if free.is_nan() {
                        assert_eq!(kept, 0.0);
                        continue;
                    }
                    assert_eq!(kept.to_bits(), kept_length(free, budget, smooth).to_bits());
                    let root = bisected_root(free, budget, smooth);
                    assert!(
                        (kept - root).abs() <= 1e-12 * free,
                        "{budget} {smooth} {free}: {kept} against {root}"
                    );
                }
            }
        }
    }

    /// A pass of friction gives the same positions to the bit with AVX2 as without, for groups
    /// and the bodies left over, bodies at rest, held and sliding.
    #[test]
    fn friction_is_the_same_with_avx2_as_without() {
        let previous: Vec<Vec2> = (0..45)
            .map(|k| Vec2::new(k as f64 * 1e-3, (k as f64).sin() * 1e-3))
            .collect();
        let moved: Vec<Vec2> = previous
            .iter()
            .enumerate()
            .map(|(k, p)| p + Vec2::new((k % 7) as f64 * 1e-8, (k % 5) as f64 * -3e-9))
            .collect();
        let mut wide = GroundFriction::new(0.3, 9.81, 1e-3, 1e-3 / 16.0, previous.len());
        let mut narrow = GroundFriction::new(0.3, 9.81, 1e-3, 1e-3 / 16.0, previous.len());
        #[cfg(target_arch = "x86_64")]
        {
            narrow.wide = false;
        }
        let (mut x_wide, mut x_narrow) = (moved.clone(), moved);
        for _ in 0..3 {
            wide.project(&mut x_wide, &previous);
            narrow.project(&mut x_narrow, &previous);
        }
        assert_eq!(x_wide, x_narrow);
        assert_ne!(x_wide, previous);
    }

    /// The tangents' first guess never overshoots the root (so Newton's steps rise to it).
    #[test]
    fn the_first_guess_is_below_the_root() {
        let (budget, smooth) = (1.66e-8, 1.3e-9);
        let law = CoulombLaw::new(budget, smooth);
        for k in 0..400 {
            let free = budget * 10f64.powf(k as f64 / 100.0 - 2.0);
            let guess = law.first_guess(free);
            let root = bisected_root(free, budget, smooth);
            assert!(
                guess <= root * (1.0 + 1e-12),
                "{free}: {guess} above {root}"
            );
        }
    }
}
