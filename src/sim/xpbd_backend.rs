//! The fast backend: position-based dynamics (XPBD with rigid constraints, Macklin et al. 2016,
//! 2019) on the same model as the reference, [`super::rapier_backend`].
//!
//! Membrane bodies are point particles of mass `body_mass`. A hinge or pivot between two touching
//! balls keeps their centres one body diameter apart, so each is a distance constraint of rest
//! length `2 * body_radius`; every other pair of bodies (also non-neighbouring bodies of one cell)
//! must stay at least that far apart. Each substep applies the model's forces, predicts positions,
//! projects the constraints and takes velocities as the positions' change over the substep, so
//! contacts are frictionless and perfectly inelastic like the reference's.
//!
//! Substeps are the reference's, `cfg.substeps` per step, so its time step and force updates. A
//! ring of hinges converges slowly under plain Gauss-Seidel (its longest waves need about n^2
//! passes), and a stretched ring flattens against its neighbours at constant area whatever its
//! pressure; over-relaxed passes ([`ITERATIONS`], [`LINK_OVER_RELAXATION`]) keep hinges within
//! 0.3% of a diameter of their rest length, as the reference's solver does.
use super::chain::{polygon_area, ChainModel, ConnectorGrid, Vec2};
use super::ForwardSim;

/// Gauss-Seidel passes over the constraints per substep. With 3 passes hinges stay stretched by
/// 1.7% and two folded cells touch over 0.9 of a quarter circumference instead of the reference's
/// 0.57-0.76; 6 over-relaxed passes match it (tests/backend_crosscheck.rs).
const ITERATIONS: usize = 6;

/// Over-relaxation of the hinge and pivot projections (successive over-relaxation, 1 = plain
/// Gauss-Seidel): 1.8 cuts the residual stretch four- to sevenfold at 6 passes; 1.9 diverges.
const LINK_OVER_RELAXATION: f64 = 1.8;

/// Margin of the contact pair list, in body diameters: it holds every pair closer than one
/// diameter plus this, and is rebuilt once some body has moved half the margin since.
const CONTACT_MARGIN_DIAMETERS: f64 = 0.5;

pub struct XpbdSim<'a> {
    model: &'a ChainModel,
    /// Hinges and pivots, as body pairs.
    links: Vec<(u32, u32)>,
    positions: Vec<Vec2>,
    velocities: Vec<Vec2>,
    /// Positions at the start of the current substep.
    previous: Vec<Vec2>,
    forces: Vec<Vec2>,
    /// Area gradient of one cell at its bodies, scratch for [`XpbdSim::apply_forces`].
    area_gradient: Vec<Vec2>,
    connector_grid: ConnectorGrid,
    contacts: ContactList,
}

impl<'a> XpbdSim<'a> {
    pub fn new(model: &'a ChainModel) -> Self {
        let n = model.n;
        let mut links: Vec<(u32, u32)> =
            model.hinges().map(|(a, b)| (a as u32, b as u32)).collect();
        // Even hinges of every ring first, then odd ones: consecutive constraints share no body,
        // so their square roots and divisions overlap in the pipeline (twice as fast as ring order,
        // with the same results to a fraction of a percent).
        links.sort_by_key(|&(a, _)| ((a as usize % n) % 2, a));
        links.extend(model.pivots().map(|(a, b)| (a as u32, b as u32)));
        let positions = model.initial_positions();
        let count = positions.len();
        Self {
            model,
            links,
            previous: positions.clone(),
            positions,
            velocities: vec![Vec2::zeros(); count],
            forces: vec![Vec2::zeros(); count],
            area_gradient: vec![Vec2::zeros(); n],
            connector_grid: ConnectorGrid::default(),
            contacts: ContactList::default(),
        }
    }

    /// Changes velocities by the model's forces over a substep of `h`, taking the pressure's
    /// dependence on cell area implicitly. The pressure force on a cell is `K(A) g`, `g` the
    /// gradient of the area A, with `K' = -kappa < 0`: a stiffness `kappa g g^T` of the cell's
    /// breathing mode that holds explicit steps to `h < 2 sqrt(m / (kappa |g|^2))`, about the
    /// default substep for the stiffest preset. Linearly implicit Euler on that term alone,
    /// `(m + h^2 kappa g g^T) dv = h (F - h kappa g g^T v)`, solved per cell by Sherman-Morrison,
    /// is stable for any pressure constant and keeps every rest state (dv = 0 where F = v = 0).
    fn apply_forces(&mut self, h: f64) {
        let model = self.model;
        let n = model.n;
        self.forces.iter_mut().for_each(|f| *f = Vec2::zeros());
        model.add_forces(
            &self.positions,
            &self.velocities,
            &mut self.connector_grid,
            &mut self.forces,
        );
        let m = model.body_mass;
        let g = &mut self.area_gradient;
        for (i, cell) in model.cells.iter().enumerate() {
            let ring = model.cell_bodies(&self.positions, i);
            let area = polygon_area(ring);
            // -dK/dA for the pressure of ChainModel, K(A) = C s (A0 / A - 1) / (2 r_b).
            let kappa = cell.pressure_constant * model.cfg.resolution_scale() * model.rest_area
                / (2.0 * model.body_radius * area * area);
            for k in 0..n {
                let t = ring[(k + 1) % n] - ring[(k + n - 1) % n];
                g[k] = Vec2::new(t.y, -t.x) * 0.5;
            }
            let (v, f) = (
                &mut self.velocities[i * n..(i + 1) * n],
                &self.forces[i * n..(i + 1) * n],
            );
            let g_dot_v: f64 = g.iter().zip(v.iter()).map(|(g, v)| g.dot(v)).sum();
            let g2: f64 = g.iter().map(|g| g.norm_squared()).sum();
            // dv = (b - g c (g.b) / (1 + c |g|^2)) / m with b = h (F - h kappa g (g.v)), c = h^2 kappa / m.
            let g_dot_f: f64 = g.iter().zip(f).map(|(g, f)| g.dot(f)).sum();
            let g_dot_b = h * (g_dot_f - h * kappa * g_dot_v * g2);
            let c = h * h * kappa / m;
            let along_g = h * h * kappa * g_dot_v + c * g_dot_b / (1.0 + c * g2);
            for k in 0..n {
                v[k] += (f[k] * h - g[k] * along_g) / m;
            }
        }
    }

    fn substep(&mut self, h: f64) {
        self.apply_forces(h);
        self.previous.copy_from_slice(&self.positions);
        for (x, v) in self.positions.iter_mut().zip(&self.velocities) {
            *x += *v * h;
        }
        let model = self.model;
        let diameter = 2.0 * model.body_radius;
        self.contacts.update(model, &self.positions, diameter);
        // Equal masses share every correction half and half, which keeps momentum. Contacts are
        // projected plainly, so they never push bodies further apart than touching.
        for _ in 0..ITERATIONS {
            for &(a, b) in &self.links {
                separate(
                    &mut self.positions,
                    a,
                    b,
                    diameter,
                    false,
                    LINK_OVER_RELAXATION,
                );
            }
            for &(a, b) in &self.contacts.pairs {
                separate(&mut self.positions, a, b, diameter, true, 1.0);
            }
        }
        let rate = 1.0 / h;
        for ((v, x), p) in self
            .velocities
            .iter_mut()
            .zip(&self.positions)
            .zip(&self.previous)
        {
            *v = (x - p) * rate;
        }
    }
}

/// Moves bodies `a` and `b` symmetrically towards `rest` apart, by `omega` times the error; a
/// contact only pushes them apart.
fn separate(positions: &mut [Vec2], a: u32, b: u32, rest: f64, contact: bool, omega: f64) {
    let (a, b) = (a as usize, b as usize);
    let d = positions[b] - positions[a];
    let length = d.norm();
    if length == 0.0 || (contact && length >= rest) {
        return;
    }
    let correction = d * (0.5 * omega * (length - rest) / length);
    positions[a] += correction;
    positions[b] -= correction;
}

impl ForwardSim for XpbdSim<'_> {
    fn step(&mut self) {
        let h = self.model.cfg.substep_dt();
        for _ in 0..self.model.cfg.substeps {
            self.substep(h);
        }
    }

    fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    fn velocities(&self) -> &[Vec2] {
        &self.velocities
    }
}

/// Pairs of bodies that may touch (a Verlet list): all pairs not joined by a hinge or pivot that
/// were closer than a diameter plus the margin when it was built. While no body has moved half the
/// margin since, every pair closer than a diameter is in it.
#[derive(Default)]
struct ContactList {
    /// Body pairs, lower index first, in grid order.
    pairs: Vec<(u32, u32)>,
    /// Positions when the list was built.
    built_at: Vec<Vec2>,
    /// Grid keys (grid x, grid y, body), sorted: sorting makes the pair order, and so the
    /// Gauss-Seidel passes, deterministic.
    entries: Vec<(i32, i32, u32)>,
    /// (grid x, grid y, start, end) of each occupied grid cell's run in `entries`.
    runs: Vec<(i32, i32, usize, usize)>,
}

impl ContactList {
    fn update(&mut self, model: &ChainModel, positions: &[Vec2], diameter: f64) {
        let margin = CONTACT_MARGIN_DIAMETERS * diameter;
        let moved = |(p, q): (&Vec2, &Vec2)| (p - q).norm_squared() > 0.25 * margin * margin;
        if self.built_at.len() == positions.len()
            && !positions.iter().zip(&self.built_at).any(moved)
        {
            return;
        }
        self.built_at.clear();
        self.built_at.extend_from_slice(positions);
        let reach = diameter + margin;
        self.fill_grid(positions, reach);

        self.pairs.clear();
        let n = model.n;
        let linked = |a: usize, b: usize| {
            let (lo, hi) = (a.min(b), a.max(b));
            if lo / n == hi / n {
                hi - lo == 1 || hi - lo == n - 1
            } else {
                hi / n == lo / n + 1 && lo % n == 0 && hi % n == n / 2
            }
        };
        let mut consider = |i: usize, j: usize| {
            let (a, b) = (self.entries[i].2, self.entries[j].2);
            if (positions[a as usize] - positions[b as usize]).norm_squared() < reach * reach
                && !linked(a as usize, b as usize)
            {
                self.pairs.push((a.min(b), a.max(b)));
            }
        };
        // The "forward" neighbours (gx, gy+1) and (gx+1, gy-1..=gy+1) visit every pair of adjacent
        // grid cells once. Runs are sorted, so the first candidate right neighbour only moves on.
        let mut right = 0;
        for (r, &(gx, gy, start, end)) in self.runs.iter().enumerate() {
            for i in start..end {
                for j in i + 1..end {
                    consider(i, j);
                }
            }
            let above = self.runs.get(r + 1).filter(|q| (q.0, q.1) == (gx, gy + 1));
            while right < self.runs.len()
                && (self.runs[right].0, self.runs[right].1) < (gx + 1, gy - 1)
            {
                right += 1;
            }
            let beside = self.runs[right..]
                .iter()
                .take_while(|q| (q.0, q.1) <= (gx + 1, gy + 1));
            for &(_, _, qs, qe) in above.into_iter().chain(beside) {
                for i in start..end {
                    for j in qs..qe {
                        consider(i, j);
                    }
                }
            }
        }
    }

    /// Sorts the bodies into grid cells of size `cell_size`.
    fn fill_grid(&mut self, positions: &[Vec2], cell_size: f64) {
        let key = |p: f64| (p / cell_size).floor() as i32;
        self.entries.clear();
        self.entries.extend(
            positions
                .iter()
                .enumerate()
                .map(|(b, p)| (key(p.x), key(p.y), b as u32)),
        );
        self.entries.sort_unstable();
        self.runs.clear();
        let mut start = 0;
        for end in 1..=self.entries.len() {
            let (gx, gy, _) = self.entries[start];
            if end == self.entries.len() || (self.entries[end].0, self.entries[end].1) != (gx, gy) {
                self.runs.push((gx, gy, start, end));
                start = end;
            }
        }
    }
}
