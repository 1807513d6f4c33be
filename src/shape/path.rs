//! Planning one chain path that covers every stroke of a centreline graph: a shortest route
//! that may double back (route inspection / "Chinese postman" for an open path).
use std::ops::Range;

use serde::Serialize;

use super::error::ShapeError;
use super::graph::CentrelineGraph;
use super::resample::path_length;

/// Most odd-degree nodes (stroke ends and T-junctions) the exact pairing search accepts; its
/// table has 2^k entries.
pub const MAX_ODD_NODES: usize = 16;

/// One pass of the path along one graph edge.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Traversal {
    pub edge: usize,
    /// Along the edge's own direction (`from` to `to`).
    pub forward: bool,
    /// Indices into [`ChainPath::points`]; consecutive traversals share their joining point.
    pub range: Range<usize>,
    /// The edge was already covered earlier: this pass doubles back along a stroke.
    pub retrace: bool,
}

/// An ordered path through the centreline covering every stroke.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainPath {
    /// World coordinates; a closed path does not repeat its first point.
    pub points: Vec<[f64; 2]>,
    pub closed: bool,
    pub traversals: Vec<Traversal>,
    /// Indices of points where the path turns back on itself at a stroke's free end (the
    /// tip of a hairpin, e.g. the end of the E's middle arm).
    pub reversals: Vec<usize>,
}

impl ChainPath {
    pub fn length(&self) -> f64 {
        path_length(&self.points, self.closed)
    }

    /// Point ranges that double back along an already covered stroke.
    pub fn retraced(&self) -> Vec<Range<usize>> {
        self.traversals
            .iter()
            .filter(|t| t.retrace)
            .map(|t| t.range.clone())
            .collect()
    }

    /// Moves the points of strokes covered twice sideways by `half_gap`, the two passes to
    /// opposite sides, so that cells placed along the path lie side by side instead of on top
    /// of each other. Points joining traversals stay on the centreline, except a hairpin tip,
    /// which is split into one point on each side (a chord of 2 * half_gap across the stroke
    /// end). The out pass takes the side the path arrived from, so the hairpin does not cross
    /// the path's own approach.
    pub fn separate_retraces(&self, half_gap: f64) -> ChainPath {
        let mut moved = self.points.clone();
        let mut tips: Vec<(usize, [f64; 2], [f64; 2])> = Vec::new();
        let mut side_of_first_pass: Vec<Option<f64>> = vec![
            None;
            self.traversals
                .iter()
                .map(|t| t.edge + 1)
                .max()
                .unwrap_or(0)
        ];
        for (i, t) in self.traversals.iter().enumerate() {
            if self.traversals.iter().filter(|u| u.edge == t.edge).count() < 2 {
                continue;
            }
            let is_pair = |a: &Traversal, b: &Traversal| a.edge == b.edge && a.forward != b.forward;
            let hairpin_out = self.traversals.get(i + 1).is_some_and(|u| is_pair(t, u));
            let hairpin_back = i > 0 && is_pair(&self.traversals[i - 1], t);
            // Side relative to the direction of travel (+1 = left).
            let side = if hairpin_out {
                self.approach_side(t)
            } else if hairpin_back {
                self.approach_side(&self.traversals[i - 1])
            } else {
                let canonical = side_of_first_pass[t.edge].map_or(1.0, |s: f64| -s);
                side_of_first_pass[t.edge] = Some(canonical);
                if t.forward {
                    canonical
                } else {
                    -canonical
                }
            };
            let offset = |k: usize, before: usize, after: usize| {
                let (a, b, p) = (self.points[before], self.points[after], self.points[k]);
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let len = dx.hypot(dy);
                if len > 0.0 {
                    [
                        p[0] - side * half_gap * dy / len,
                        p[1] + side * half_gap * dx / len,
                    ]
                } else {
                    p
                }
            };
            let (first, last) = (t.range.start, t.range.end - 1);
            for (k, m) in moved.iter_mut().enumerate().take(last).skip(first + 1) {
                *m = offset(k, k - 1, k + 1);
            }
            if hairpin_out && last > first {
                let out_side = offset(last, last - 1, last);
                let back = &self.traversals[i + 1];
                let back_side = if back.range.end - back.range.start >= 2 {
                    // The return pass leaves the tip in the opposite direction: its left is
                    // this pass's right.
                    let p = self.points[last];
                    [2.0 * p[0] - out_side[0], 2.0 * p[1] - out_side[1]]
                } else {
                    out_side
                };
                tips.push((last, out_side, back_side));
            }
        }
        self.with_split_tips(moved, &tips)
    }

    /// Rebuilds the path from displaced points, replacing each hairpin tip by its two points
    /// and renumbering the traversal ranges and reversals.
    fn with_split_tips(
        &self,
        moved: Vec<[f64; 2]>,
        tips: &[(usize, [f64; 2], [f64; 2])],
    ) -> ChainPath {
        let mut points = Vec::with_capacity(moved.len() + tips.len());
        let mut new_index = Vec::with_capacity(moved.len());
        for (k, p) in moved.into_iter().enumerate() {
            new_index.push(points.len());
            match tips.iter().find(|t| t.0 == k) {
                Some(&(_, out_side, back_side)) => points.extend([out_side, back_side]),
                None => points.push(p),
            }
        }
        let is_tip = |k: usize| tips.iter().any(|t| t.0 == k);
        let traversals = self
            .traversals
            .iter()
            .map(|t| {
                let start = new_index[t.range.start] + usize::from(is_tip(t.range.start));
                Traversal {
                    range: start..new_index[t.range.end - 1] + 1,
                    ..t.clone()
                }
            })
            .collect();
        ChainPath {
            points,
            closed: self.closed,
            traversals,
            reversals: self.reversals.iter().map(|&k| new_index[k]).collect(),
        }
    }

    /// +1 if the point before traversal `t` lies to the left of the traversal's first step
    /// (or the path starts there), else -1.
    fn approach_side(&self, t: &Traversal) -> f64 {
        let start = t.range.start;
        if start == 0 || t.range.len() < 2 {
            return 1.0;
        }
        let (j, prev, next) = (
            self.points[start],
            self.points[start - 1],
            self.points[start + 1],
        );
        let d = [next[0] - j[0], next[1] - j[1]];
        let back = [prev[0] - j[0], prev[1] - j[1]];
        if d[0] * back[1] - d[1] * back[0] >= 0.0 {
            1.0
        } else {
            -1.0
        }
    }
}

/// Plans the chain path of a centreline graph. `start` forces the first node when it can be
/// an end of the path (a polyline keeps its direction); otherwise the path starts top left.
/// `name` labels errors.
pub(crate) fn plan(
    graph: &CentrelineGraph,
    start: Option<usize>,
    name: &str,
) -> Result<ChainPath, ShapeError> {
    if graph.edges.is_empty() {
        return Ok(ChainPath {
            points: graph.nodes.first().copied().into_iter().collect(),
            closed: false,
            traversals: Vec::new(),
            reversals: Vec::new(),
        });
    }
    let n = graph.nodes.len();
    let odd: Vec<usize> = (0..n).filter(|&v| graph.degree(v) % 2 == 1).collect();
    if odd.len() > MAX_ODD_NODES {
        return Err(ShapeError::TooComplex {
            name: name.to_string(),
            odd: odd.len(),
            max: MAX_ODD_NODES,
        });
    }
    let mut copies = vec![1usize; graph.edges.len()];
    let first = if odd.is_empty() {
        start.unwrap_or_else(|| top_left(graph, 0..n))
    } else {
        let routes: Vec<ShortestPaths> =
            odd.iter().map(|&v| ShortestPaths::from(graph, v)).collect();
        let (ends, pairs) = pair_odd_nodes(&odd, &routes);
        for (a, b) in pairs {
            for e in routes[a].edges_to(graph, odd[b]) {
                copies[e] += 1;
            }
        }
        let ends = [odd[ends.0], odd[ends.1]];
        start
            .filter(|s| ends.contains(s))
            .unwrap_or_else(|| top_left(graph, ends.into_iter()))
    };
    let walk = euler_walk(graph, &copies, first);
    Ok(assemble(graph, &walk, odd.is_empty()))
}

/// The node highest up, then leftmost: paths start where one starts reading a letter.
fn top_left(graph: &CentrelineGraph, nodes: impl Iterator<Item = usize>) -> usize {
    nodes
        .filter(|&v| graph.degree(v) > 0)
        .min_by(|&a, &b| {
            let (p, q) = (graph.nodes[a], graph.nodes[b]);
            q[1].total_cmp(&p[1]).then(p[0].total_cmp(&q[0]))
        })
        .expect("graph has edges")
}

/// Dijkstra from one node; graphs are small so a linear scan replaces the heap.
struct ShortestPaths {
    dist: Vec<f64>,
    via: Vec<Option<usize>>,
}

impl ShortestPaths {
    fn from(graph: &CentrelineGraph, source: usize) -> ShortestPaths {
        let n = graph.nodes.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut via = vec![None; n];
        let mut done = vec![false; n];
        dist[source] = 0.0;
        while let Some(u) = (0..n)
            .filter(|&v| !done[v] && dist[v].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        {
            done[u] = true;
            for (i, e) in graph.edges.iter().enumerate() {
                let other = if e.from == u {
                    e.to
                } else if e.to == u {
                    e.from
                } else {
                    continue;
                };
                let d = dist[u] + e.length();
                if d < dist[other] {
                    dist[other] = d;
                    via[other] = Some(i);
                }
            }
        }
        ShortestPaths { dist, via }
    }

    /// Edges of the shortest route from the source to `target`.
    fn edges_to(&self, graph: &CentrelineGraph, target: usize) -> Vec<usize> {
        let mut edges = Vec::new();
        let mut at = target;
        while let Some(e) = self.via[at] {
            edges.push(e);
            let edge = &graph.edges[e];
            at = if edge.to == at { edge.from } else { edge.to };
        }
        edges
    }
}

/// Chooses the two odd nodes that become the path's ends and pairs up the others so that the
/// strokes walked twice (shortest routes between paired nodes) are as short as possible.
/// Exact dynamic programme over subsets. Returns indices into `odd`.
fn pair_odd_nodes(
    odd: &[usize],
    routes: &[ShortestPaths],
) -> ((usize, usize), Vec<(usize, usize)>) {
    let k = odd.len();
    let full = (1usize << k) - 1;
    // best[mask][free]: cheapest pairing of the nodes in `mask`; with free = 1 exactly one of
    // the pairs is the path's two ends, at no cost.
    let mut best = vec![[f64::INFINITY; 2]; full + 1];
    let mut choice = vec![[(0usize, 0usize, false); 2]; full + 1];
    best[0] = [0.0, f64::INFINITY];
    for mask in 1..=full {
        if mask.count_ones() % 2 == 1 {
            continue;
        }
        let i = mask.trailing_zeros() as usize;
        for j in (i + 1..k).filter(|&j| mask & (1 << j) != 0) {
            let rest = mask & !(1 << i) & !(1 << j);
            for free in [0, 1] {
                let as_ends = if free == 1 {
                    best[rest][0]
                } else {
                    f64::INFINITY
                };
                let via_pair = routes[i].dist[odd[j]] + best[rest][free];
                let (cost, ends) = if as_ends < via_pair {
                    (as_ends, true)
                } else {
                    (via_pair, false)
                };
                if cost < best[mask][free] {
                    best[mask][free] = cost;
                    choice[mask][free] = (i, j, ends);
                }
            }
        }
    }
    let (mut mask, mut free) = (full, 1);
    let mut ends = (0, 0);
    let mut pairs = Vec::new();
    while mask != 0 {
        let (i, j, as_ends) = choice[mask][free];
        if as_ends {
            ends = (i, j);
            free = 0;
        } else {
            pairs.push((i, j));
        }
        mask &= !(1 << i) & !(1 << j);
    }
    (ends, pairs)
}

/// Hierholzer's algorithm on the multigraph with `copies[e]` parallel copies of edge e.
/// Returns (edge, forward) in walking order.
fn euler_walk(graph: &CentrelineGraph, copies: &[usize], start: usize) -> Vec<(usize, bool)> {
    // Per node: (edge, copy, forward-when-leaving-here).
    let mut adjacency: Vec<Vec<(usize, usize, bool)>> = vec![Vec::new(); graph.nodes.len()];
    for (e, edge) in graph.edges.iter().enumerate() {
        for copy in 0..copies[e] {
            adjacency[edge.from].push((e, copy, true));
            adjacency[edge.to].push((e, copy, false));
        }
    }
    let max_copies = copies.iter().copied().max().unwrap_or(0);
    let mut used = vec![false; graph.edges.len() * max_copies];
    let mut next_slot = vec![0usize; graph.nodes.len()];
    let mut stack: Vec<(usize, Option<(usize, bool)>)> = vec![(start, None)];
    let mut walk = Vec::new();
    while let Some(&(v, via)) = stack.last() {
        let slot = loop {
            match adjacency[v].get(next_slot[v]) {
                Some(&(e, copy, _)) if used[e * max_copies + copy] => next_slot[v] += 1,
                other => break other.copied(),
            }
        };
        match slot {
            Some((e, copy, forward)) => {
                used[e * max_copies + copy] = true;
                let edge = &graph.edges[e];
                stack.push((
                    if forward { edge.to } else { edge.from },
                    Some((e, forward)),
                ));
            }
            None => {
                stack.pop();
                walk.extend(via);
            }
        }
    }
    walk.reverse();
    walk
}

/// Concatenates the edges' polylines along the walk and marks retraces and hairpin tips.
fn assemble(graph: &CentrelineGraph, walk: &[(usize, bool)], closed: bool) -> ChainPath {
    let mut points: Vec<[f64; 2]> = Vec::new();
    let mut traversals: Vec<Traversal> = Vec::new();
    let mut covered = vec![false; graph.edges.len()];
    for &(e, forward) in walk {
        let mut pts = graph.edges[e].points.clone();
        if !forward {
            pts.reverse();
        }
        let start = points.len().saturating_sub(1);
        let skip = usize::from(!points.is_empty());
        points.extend_from_slice(&pts[skip..]);
        traversals.push(Traversal {
            edge: e,
            forward,
            range: start..points.len(),
            retrace: covered[e],
        });
        covered[e] = true;
    }
    let reversals = traversals
        .windows(2)
        .filter(|w| w[0].edge == w[1].edge && w[0].forward != w[1].forward)
        .map(|w| w[0].range.end - 1)
        .collect();
    if closed {
        // The walk ends where it began; a closed path does not repeat that point.
        points.pop();
        if let Some(last) = traversals.last_mut() {
            last.range.end -= 1;
        }
    }
    ChainPath {
        points,
        closed,
        traversals,
        reversals,
    }
}
