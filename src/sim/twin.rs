//! A chain of the twin's fabricated cells ([`HardwareChain`]): every cell's ring (bending
//! stiffness, mass, PDMS ring, [`super::hardware`]) and its 32 magnets, with the magnets' force
//! law.
//!
//! **Magnets.** `magnets_per_quadrant` magnets sit evenly along each quadrant section, half a
//! spacing in from its ends (at N = 64 exactly on every other body, at other resolutions between
//! two bodies, whose forces they share in proportion), in the middle of the wall. A magnet's
//! centre lies `magnet_depth_mm` below the cell's outer surface, so two magnets of touching
//! cells are `2 depth` apart, and at a distance `d` between their points on the membranes
//! `s = d - 2 r + 2 depth` (`r` the body radius). Two magnets attract (opposite poles) or
//! repel (like poles) along the line between them with the dipole law of two coaxial magnets,
//! `F = F_hold (L / s)^4` for `s >= L`, `L` the magnet length, at which the pair holds with
//! `F_hold` (the sequence's `magnet_force_n`: 150 g of holding force); the law is shifted to
//! end at zero at the connector range (`interaction_radius`, 15 mm). The force of a dipole pair
//! also depends on how the magnets face each other; the central law leaves that out.
//!
//! **Walls.** The Ecoflex walls of touching cells give way: two bodies of different cells closer
//! than a body diameter push apart with `k (2 r - d)`, `k` two walls of Ecoflex in series over a
//! body radius of length ([`HardwareConfig::wall_stiffness_n_per_m`]), until the magnets inside
//! meet, at `d = 2 r - (2 depth - L)`, where the bodies collide hard
//! ([`HardwareChain::contact_diameter`]).

use super::chain::Vec2;
use super::config::SimConfig;
use super::hardware::{HardwareCell, HardwareConfig};
use super::neighbours::NeighbourList;
use super::sequence::Cell;
use super::Pole;

/// Margin of the magnet pair list, as a fraction of the connector range.
const MAGNET_MARGIN: f64 = 0.2;

/// One magnet: on the membrane between body `body` and the next, a fraction `along` of the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Magnet {
    pub body: u32,
    pub next: u32,
    pub along: f64,
    /// +1 north, -1 south.
    pub charge: f64,
}

/// The fabricated cells of a chain.
#[derive(Clone, Debug)]
pub struct HardwareChain {
    pub params: HardwareConfig,
    /// Every cell's ring, in chain order.
    pub cells: Vec<HardwareCell>,
    /// Every cell's magnets, cell-major.
    pub magnets: Vec<Magnet>,
    magnets_per_cell: usize,
    /// Magnet separation minus the distance of their points on the membranes, m.
    separation_offset: f64,
    /// Magnet length, m.
    length: f64,
    /// `(L / s_cut)^4` at the connector range, what the law is shifted by.
    shift: f64,
    /// Distance at which two bodies of touching cells collide hard, m: their walls have given
    /// way as far as the magnets let them.
    pub contact_diameter: f64,
    /// Stiffness of two touching walls per pair of bodies pressed together, N/m.
    pub wall_stiffness: f64,
    body_diameter: f64,
}

impl HardwareChain {
    /// The chain of `cells` (resolved for the hardware model) with `n` bodies per membrane of
    /// radius `body_radius` (m), simulated with `cfg`.
    pub fn new(cells: &[Cell], params: &HardwareConfig, cfg: &SimConfig, body_radius: f64) -> Self {
        let n = cfg.membrane_bodies;
        let per_quadrant = params.magnets_per_quadrant;
        let magnets = cells
            .iter()
            .enumerate()
            .flat_map(|(i, cell)| {
                let q = cell.cell_type.quadrants();
                let poles = [q.upper_front, q.upper_back, q.lower_back, q.lower_front];
                (0..4 * per_quadrant).map(move |j| {
                    let (quadrant, k) = (j / per_quadrant, j % per_quadrant);
                    let at =
                        (quadrant as f64 + (k as f64 + 0.5) / per_quadrant as f64) * n as f64 / 4.0;
                    let body = at.floor() as usize % n;
                    Magnet {
                        body: (i * n + body) as u32,
                        next: (i * n + (body + 1) % n) as u32,
                        along: at - at.floor(),
                        charge: match poles[quadrant] {
                            Pole::N => 1.0,
                            Pole::S => -1.0,
                        },
                    }
                })
            })
            .collect();
        let separation_offset = 2e-3 * params.magnet_depth_mm - 2.0 * body_radius;
        let length = 1e-3 * params.magnet_length_mm;
        let cut = (cfg.interaction_radius + separation_offset).max(length);
        Self {
            params: params.clone(),
            cells: cells
                .iter()
                .map(|c| params.cell(c.softness_m_per_n, cfg))
                .collect(),
            magnets,
            magnets_per_cell: 4 * per_quadrant,
            separation_offset,
            length,
            shift: (length / cut).powi(4),
            contact_diameter: 2.0 * body_radius - params.wall_give_m(),
            wall_stiffness: 0.5 * params.wall_stiffness_n_per_m(body_radius),
            body_diameter: 2.0 * body_radius,
        }
    }

    /// Adds the push of touching walls to `forces`: every pair of bodies of different cells
    /// closer than a body diameter, but the pivots' (`n` bodies per membrane).
    pub fn add_wall_forces(
        &self,
        positions: &[Vec2],
        n: usize,
        neighbours: &mut NeighbourList,
        forces: &mut [Vec2],
    ) {
        let reach = self.body_diameter;
        let bodies: Vec<u32> = (0..positions.len() as u32).collect();
        neighbours.update(&bodies, positions, reach, 0.5 * reach, |a, b| {
            walls_touch(a, b, n)
        });
        for &(a, b) in neighbours.pairs() {
            let (a, b) = (a as usize, b as usize);
            let d = positions[b] - positions[a];
            let r = d.norm();
            if r >= reach || r == 0.0 {
                continue;
            }
            let f = d * (self.wall_stiffness * (reach - r) / r);
            forces[a] -= f;
            forces[b] += f;
        }
    }

    /// Where every magnet is, for membrane body positions `positions`.
    pub fn magnet_positions(&self, positions: &[Vec2]) -> Vec<Vec2> {
        self.magnets
            .iter()
            .map(|m| {
                positions[m.body as usize] * (1.0 - m.along) + positions[m.next as usize] * m.along
            })
            .collect()
    }

    /// Where the magnets of cell `cell` are, with their poles.
    pub fn cell_magnets(&self, positions: &[Vec2], cell: usize) -> Vec<(Vec2, f64)> {
        let per_cell = self.magnets_per_cell;
        self.magnets[cell * per_cell..(cell + 1) * per_cell]
            .iter()
            .map(|m| {
                let at = positions[m.body as usize] * (1.0 - m.along)
                    + positions[m.next as usize] * m.along;
                (at, m.charge)
            })
            .collect()
    }

    /// The pull between two magnets of opposite poles whose points on the membranes are `d` m
    /// apart, N per N of holding force (like poles push as hard).
    pub fn force_per_holding_force(&self, d: f64) -> f64 {
        let s = (d + self.separation_offset).max(self.length);
        ((self.length / s).powi(4) - self.shift).max(0.0)
    }

    /// The work the law does on two magnets of opposite poles whose points are `d` m apart as
    /// they part to the connector range, J per N of holding force: the pair's potential,
    /// `-integral of` [`Self::force_per_holding_force`] `from d to the range`, negated.
    fn work_per_holding_force(&self, d: f64, range: f64) -> f64 {
        let (l, s) = (self.length, d + self.separation_offset);
        let cut = (range + self.separation_offset).max(l);
        if s >= cut {
            return 0.0;
        }
        let inside = (l - s).max(0.0) * (1.0 - self.shift);
        let from = s.max(l);
        let dipole = l.powi(4) / 3.0 * (from.powi(-3) - cut.powi(-3));
        inside + dipole - self.shift * (cut - from)
    }

    /// The potential energy of the magnets (with `law` as [`Self::add_magnet_forces`]) and of
    /// the walls pressed together ([`Self::add_wall_forces`]) at `positions` (`n` bodies per
    /// membrane), J: what the forces this chain adds explicitly store. Over every pair, for
    /// checks and diagnoses, not for the step.
    pub fn potential_energy(
        &self,
        positions: &[Vec2],
        n: usize,
        (holding_force_n, range, repel): (f64, f64, bool),
    ) -> f64 {
        let reach = self.body_diameter;
        let mut walls = 0.0;
        for a in 0..positions.len() {
            for b in a + 1..positions.len() {
                let r = (positions[b] - positions[a]).norm();
                if walls_touch(a, b, n) && r < reach {
                    walls += 0.5 * self.wall_stiffness * (reach - r).powi(2);
                }
            }
        }
        let points = self.magnet_positions(positions);
        let per_cell = self.magnets_per_cell;
        let mut magnets = 0.0;
        for a in 0..points.len() {
            for b in a + 1..points.len() {
                let like = self.magnets[a].charge * self.magnets[b].charge;
                if a / per_cell != b / per_cell && (like < 0.0 || repel) {
                    let r = (points[a] - points[b]).norm();
                    magnets += holding_force_n * like * self.work_per_holding_force(r, range);
                }
            }
        }
        walls + magnets
    }

    /// Adds the magnets' forces, `holding_force_n` N at contact of two magnets, to `forces`,
    /// each magnet's force shared by its two bodies; magnets of one cell do not act on each
    /// other, like poles push only with `repel`.
    pub fn add_magnet_forces(
        &self,
        positions: &[Vec2],
        (holding_force_n, range, repel): (f64, f64, bool),
        neighbours: &mut NeighbourList,
        forces: &mut [Vec2],
    ) {
        let points = self.magnet_positions(positions);
        let per_cell = self.magnets_per_cell;
        let indices: Vec<u32> = (0..points.len() as u32).collect();
        neighbours.update(&indices, &points, range, MAGNET_MARGIN * range, |a, b| {
            a / per_cell != b / per_cell
        });
        for &(a, b) in neighbours.pairs() {
            let (ma, mb) = (&self.magnets[a as usize], &self.magnets[b as usize]);
            let like = ma.charge * mb.charge;
            if like > 0.0 && !repel {
                continue;
            }
            let d = points[a as usize] - points[b as usize];
            let r = d.norm();
            if r >= range || r == 0.0 {
                continue;
            }
            let f = d * (holding_force_n * like * self.force_per_holding_force(r) / r);
            for (m, f) in [(ma, f), (mb, -f)] {
                forces[m.body as usize] += f * (1.0 - m.along);
                forces[m.next as usize] += f * m.along;
            }
        }
    }
}

/// Whether bodies `a` and `b` (`n` per membrane) are of different cells whose walls push when
/// they touch: all but the two bodies a pivot joins (the first of a cell and the middle of the
/// next), which the pivot holds apart.
fn walls_touch(a: usize, b: usize, n: usize) -> bool {
    let (lo, hi) = (a.min(b), a.max(b));
    let pivot = hi / n == lo / n + 1 && lo % n == 0 && hi % n == n / 2;
    lo / n != hi / n && !pivot
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{CellSpec, CellType, Model, Softness, SoftnessPreset};

    fn chain(cfg: &SimConfig) -> HardwareChain {
        let cell = CellSpec {
            cell_type: CellType::A,
            softness: Some(Softness::Preset(SoftnessPreset::Mid)),
            pressure_constant: None,
        }
        .resolve_for(0, Model::Hardware)
        .unwrap();
        let body_radius = cfg.body_radius();
        HardwareChain::new(&[cell], cfg.hardware.as_ref().unwrap(), cfg, body_radius)
    }

    /// 32 magnets, 8 per quadrant of the cell's poles; at N = 64 each on a body.
    #[test]
    fn a_cell_carries_eight_magnets_per_quadrant() {
        let cfg = SimConfig {
            membrane_bodies: 64,
            ..SimConfig::hardware_twin()
        };
        let magnets = chain(&cfg).magnets;
        assert_eq!(magnets.len(), 32);
        assert!(magnets.iter().all(|m| m.along == 0.0 && m.body % 2 == 1));
        let north = magnets.iter().filter(|m| m.charge > 0.0).count();
        // Type A: upper front, lower front and upper back north.
        assert_eq!(north, 24);
    }

    /// The pair's potential is the law's work: its change over a small step is the force, and
    /// it ends at the connector range.
    #[test]
    fn the_magnets_potential_is_the_work_of_their_law() {
        let cfg = SimConfig::hardware_twin();
        let twin = chain(&cfg);
        let range = cfg.interaction_radius;
        let touching = 2.0 * cfg.body_radius();
        // Either side of where the magnets meet (the law's kink), at touching walls and between.
        let meet = twin.contact_diameter;
        for d in [meet - 1e-4, meet + 1e-5, touching, 0.5 * (touching + range)] {
            let step = 1e-7;
            let slope = (twin.work_per_holding_force(d - step, range)
                - twin.work_per_holding_force(d + step, range))
                / (2.0 * step);
            let force = twin.force_per_holding_force(d);
            assert!(
                (slope - force).abs() < 1e-6 * force.max(1e-3),
                "{d}: {slope} against {force}"
            );
        }
        assert_eq!(twin.work_per_holding_force(range, range), 0.0);
    }

    /// The law holds with the holding force at the magnets' own contact, falls as the fourth
    /// power of their distance beyond it, and has ended at the connector range.
    #[test]
    fn the_magnets_hold_at_contact_and_fall_as_a_dipole_pair() {
        let cfg = SimConfig::hardware_twin();
        let twin = chain(&cfg);
        let hw = cfg.hardware.as_ref().unwrap();
        let touching = 2.0 * cfg.body_radius();
        let at_contact = twin.force_per_holding_force(touching);
        let expected = (hw.magnet_length_mm / (2.0 * hw.magnet_depth_mm)).powi(4) - twin.shift;
        assert!((at_contact - expected).abs() < 1e-12);
        assert!(
            at_contact < 0.2,
            "through the walls far below the holding force"
        );
        let farther = twin.force_per_holding_force(touching + 2e-3 * hw.magnet_depth_mm);
        assert!(((farther + twin.shift) / (at_contact + twin.shift) - 1.0 / 16.0).abs() < 1e-12);
        assert_eq!(twin.force_per_holding_force(cfg.interaction_radius), 0.0);
    }
}
