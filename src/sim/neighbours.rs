//! The broad phase shared by the connectors and the fast backend's contacts: a Verlet list of the
//! body pairs closer than a reach plus a margin, found on a uniform grid, and rebuilt only once
//! some body has moved half the margin since. Between rebuilds every pair closer than the reach
//! is in it. The grid is sorted, so the pair order, and with it every floating-point sum over
//! the pairs, is deterministic.
use super::chain::Vec2;

/// The pair lists a chain's forces keep between steps: its connectors' (the paper's connector
/// bodies or the twin's magnets), and the bodies of the twin's walls that may press on each other.
#[derive(Clone, Debug, Default)]
pub struct ForceNeighbours {
    pub connectors: NeighbourList,
    pub walls: NeighbourList,
}

/// Body pairs that may be within reach.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Body pairs, lower index first, in grid order.
    pairs: Vec<(u32, u32)>,
    /// Positions of the bodies when the list was built.
    built_at: Vec<Vec2>,
    /// Grid keys (grid x, grid y, body), sorted.
    entries: Vec<(i32, i32, u32)>,
    /// (grid x, grid y, start, end) of each occupied grid cell's run in `entries`.
    runs: Vec<(i32, i32, usize, usize)>,
}

impl NeighbourList {
    /// The pairs of the last build.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Brings the list up to date for `bodies` at `positions`: rebuilt, keeping the pairs `keep`
    /// accepts that are closer than `reach + margin`, when it was never built or a body moved
    /// more than half the margin since. Returns whether it was rebuilt.
    pub fn update(
        &mut self,
        bodies: &[u32],
        positions: &[Vec2],
        reach: f64,
        margin: f64,
        keep: impl Fn(usize, usize) -> bool,
    ) -> bool {
        let limit = 0.25 * margin * margin;
        let fresh = self.built_at.len() == bodies.len()
            && bodies
                .iter()
                .zip(&self.built_at)
                .all(|(&b, q)| (positions[b as usize] - q).norm_squared() <= limit);
        if fresh {
            return false;
        }
        self.built_at.clear();
        self.built_at
            .extend(bodies.iter().map(|&b| positions[b as usize]));
        let cell_size = reach + margin;
        self.fill_grid(bodies, positions, cell_size);
        self.pairs.clear();
        let within = cell_size * cell_size;
        let entries = &self.entries;
        let pairs = &mut self.pairs;
        let mut consider = |i: usize, j: usize| {
            let (a, b) = (entries[i].2, entries[j].2);
            if (positions[a as usize] - positions[b as usize]).norm_squared() < within
                && keep(a as usize, b as usize)
            {
                pairs.push((a.min(b), a.max(b)));
            }
        };
        // The "forward" neighbours (gx, gy+1) and (gx+1, gy-1..=gy+1) visit every pair of adjacent
        // grid cells once. Runs are sorted, so the first candidate right neighbour only moves on.
        let runs = &self.runs;
        let mut right = 0;
        for (r, &(gx, gy, start, end)) in runs.iter().enumerate() {
            for i in start..end {
                for j in i + 1..end {
                    consider(i, j);
                }
            }
            let above = runs.get(r + 1).filter(|q| (q.0, q.1) == (gx, gy + 1));
            while right < runs.len() && (runs[right].0, runs[right].1) < (gx + 1, gy - 1) {
                right += 1;
            }
            let beside = runs[right..]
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
        true
    }

    /// Sorts the bodies into grid cells of size `cell_size`. Keys are clamped well inside the
    /// integer range, so that a state blown up to huge or non-finite coordinates is reported
    /// unstable by the caller instead of overflowing here.
    fn fill_grid(&mut self, bodies: &[u32], positions: &[Vec2], cell_size: f64) {
        let key = |p: f64| (p / cell_size).floor().clamp(-1e9, 1e9) as i32;
        self.entries.clear();
        self.entries.extend(bodies.iter().map(|&b| {
            let p = positions[b as usize];
            (key(p.x), key(p.y), b)
        }));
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
