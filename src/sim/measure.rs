//! Geometric measurements of a chain, from membrane body positions only (backend independent).
use super::chain::{polygon_area, ChainModel, Vec2};
use super::damping::RigidVelocity;
use crate::shape::kabsch;

/// Centre of every cell: the centroid of its membrane bodies.
pub fn cell_centres(model: &ChainModel, positions: &[Vec2]) -> Vec<Vec2> {
    (0..model.num_cells())
        .map(|i| {
            let ring = model.cell_bodies(positions, i);
            ring.iter().sum::<Vec2>() / ring.len() as f64
        })
        .collect()
}

/// Area of every cell relative to its rest area, V / V_init.
pub fn area_ratios(model: &ChainModel, positions: &[Vec2]) -> Vec<f64> {
    (0..model.num_cells())
        .map(|i| polygon_area(model.cell_bodies(positions, i)) / model.rest_area)
        .collect()
}

/// Contact fraction at every joint (paper Fig. 4a): the length of a cell's membrane that touches
/// its neighbour, over a quarter circumference, averaged over the two cells of the joint. A point
/// of the membrane touches when its surface is within the contact tolerance of the other cell:
/// the gap is known at the bodies and taken as linear along each hinge between them, so that the
/// fraction moves smoothly rather than a whole body at a time.
pub fn contact_fractions(model: &ChainModel, positions: &[Vec2]) -> Vec<f64> {
    let tolerance = model.body_radius * model.cfg.contact_tolerance_body_radii;
    let quarter = 0.5 * std::f64::consts::PI * model.cfg.cell_radius;
    (0..model.num_cells().saturating_sub(1))
        .map(|i| {
            let a = model.cell_bodies(positions, i);
            let b = model.cell_bodies(positions, i + 1);
            let diameter = 2.0 * model.body_radius;
            let touching = membrane_within(a, b, diameter, tolerance)
                + membrane_within(b, a, diameter, tolerance);
            0.5 * touching / quarter
        })
        .collect()
}

/// Length of the membrane ring `a` whose surface gap to the bodies of `b` is at most
/// `tolerance`, simulation m.
fn membrane_within(a: &[Vec2], b: &[Vec2], diameter: f64, tolerance: f64) -> f64 {
    let gaps: Vec<f64> = a
        .iter()
        .map(|p| {
            let nearest = b
                .iter()
                .map(|q| (p - q).norm_squared())
                .fold(f64::INFINITY, f64::min);
            nearest.sqrt() - diameter - tolerance
        })
        .collect();
    let n = a.len();
    (0..n)
        .map(|k| {
            let (g0, g1) = (gaps[k], gaps[(k + 1) % n]);
            let length = (a[(k + 1) % n] - a[k]).norm();
            let inside = if g0 <= 0.0 && g1 <= 0.0 {
                1.0
            } else if g0 > 0.0 && g1 > 0.0 {
                0.0
            } else {
                // The gap crosses the tolerance inside this hinge.
                -g0.min(g1) / (g0 - g1).abs()
            };
            length * inside
        })
        .sum()
}

/// Angle alpha at every interior cell between the lines to its two neighbours' centres, degrees
/// (paper Fig. S3a; 180 = straight).
pub fn alpha_deg(centres: &[Vec2]) -> Vec<f64> {
    centres
        .windows(3)
        .map(|w| {
            let (u, v) = (w[0] - w[1], w[2] - w[1]);
            u.angle(&v).to_degrees()
        })
        .collect()
}

/// Signed turning angle at every interior cell, degrees: positive where the chain turns left
/// (counter-clockwise), 0 where it runs straight.
pub fn turning_deg(centres: &[Vec2]) -> Vec<f64> {
    centres
        .windows(3)
        .map(|w| {
            let (u, v) = (w[1] - w[0], w[2] - w[1]);
            u.perp(&v).atan2(u.dot(&v)).to_degrees()
        })
        .collect()
}

/// The widest opening of any hinge or pivot: distance between the two body centres minus one
/// body diameter (hinged bodies touch at rest; a twin's pivot's bodies stand the link's gap
/// farther apart), with the cell it belongs to.
pub fn widest_hinge_gap(model: &ChainModel, positions: &[Vec2]) -> (f64, usize) {
    let diameter = 2.0 * model.body_radius;
    let pivot_rest = model.pivot_body_distance();
    let hinges = model.hinges().map(|h| (h, diameter));
    let pivots = model.pivots().map(|p| (p, pivot_rest));
    hinges
        .chain(pivots)
        .map(|((a, b), rest)| ((positions[a] - positions[b]).norm() - rest, a / model.n))
        .fold(
            (f64::NEG_INFINITY, 0),
            |best, x| if x.0 > best.0 { x } else { best },
        )
}

/// Membrane bodies of one cell found inside the membrane polygon of another: (body's cell, other
/// cell) pairs. Empty for a chain without interpenetration.
pub fn interpenetrations(model: &ChainModel, positions: &[Vec2]) -> Vec<(usize, usize)> {
    let centres = cell_centres(model, positions);
    let reach = 2.0 * (model.cfg.cell_radius + model.body_radius);
    let mut found = Vec::new();
    for i in 0..model.num_cells() {
        let ring = model.cell_bodies(positions, i);
        for j in
            (0..model.num_cells()).filter(|&j| j != i && (centres[j] - centres[i]).norm() < reach)
        {
            if model
                .cell_bodies(positions, j)
                .iter()
                .any(|p| inside_polygon(*p, ring))
            {
                found.push((j, i));
            }
        }
    }
    found
}

/// Even-odd rule point-in-polygon test.
fn inside_polygon(p: Vec2, ring: &[Vec2]) -> bool {
    let mut inside = false;
    let n = ring.len();
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// Translational kinetic energy of all bodies, J, and the largest body speed, simulation m/s.
pub fn kinetic_energy_and_max_speed(model: &ChainModel, velocities: &[Vec2]) -> (f64, f64) {
    velocities
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(ke, vmax), (b, v)| {
            let s2 = v.norm_squared();
            (
                ke + 0.5 * model.body_mass(b) * s2,
                f64::max(vmax, s2.sqrt()),
            )
        })
}

/// How far the chain's shape has changed from `before` to `after` (cell centres, simulation m):
/// the largest distance of a centre in `after` from its place in `before`, once `after` is
/// moved onto `before` by the best rotation and translation (2-D Kabsch, least squares). A
/// chain that only turns or drifts as a whole has not changed shape.
pub fn max_shape_change(before: &[Vec2], after: &[Vec2]) -> f64 {
    let points = |c: &[Vec2]| c.iter().map(|v| [v.x, v.y]).collect::<Vec<[f64; 2]>>();
    let (before, after) = (points(before), points(after));
    // No centres, no change.
    let Ok(motion) = kabsch(&after, &before) else {
        return 0.0;
    };
    after
        .iter()
        .zip(&before)
        .map(|(&a, b)| {
            let moved = motion.apply(a);
            Vec2::new(moved[0] - b[0], moved[1] - b[1]).norm()
        })
        .fold(0.0, f64::max)
}

/// The largest speed of a cell centre relative to the chain's rigid motion, simulation m/s: the
/// centre velocities less the translation and rotation that fit them best (least squares), so a
/// chain that turns or drifts as a whole, without changing shape, has none.
pub fn max_shape_speed(centres: &[Vec2], centre_velocities: &[Vec2]) -> f64 {
    let rigid = RigidVelocity::of(centres, centre_velocities);
    centres
        .iter()
        .zip(centre_velocities)
        .map(|(&c, v)| (v - rigid.velocity_at(c)).norm())
        .fold(0.0, f64::max)
}
