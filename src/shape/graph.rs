//! The centreline as a graph: nodes are stroke ends and junctions, edges are the strokes
//! between them (polylines in world coordinates). Built from a skeleton, pruned of spurs.
use std::collections::BTreeSet;

use serde::Serialize;

use super::mask::{Frame, Mask, RING};
use super::resample::path_length;
use super::skeleton::skeletonize;

/// A terminal branch protruding less than this many times the stroke half-width at its
/// junction is a thinning artefact (from a corner or a square stroke end), not a stroke.
const SPUR_FACTOR: f64 = 1.0;
/// Half-width, in skeleton points, of the moving average that removes pixel staircases.
const SMOOTHING_HALF_WINDOW: usize = 2;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraphEdge {
    pub from: usize,
    pub to: usize,
    /// From node `from` to node `to`, both included; a loop (`from == to`) starts and ends at
    /// the same point.
    pub points: Vec<[f64; 2]>,
}

impl GraphEdge {
    pub fn length(&self) -> f64 {
        path_length(&self.points, false)
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CentrelineGraph {
    pub nodes: Vec<[f64; 2]>,
    pub edges: Vec<GraphEdge>,
}

impl CentrelineGraph {
    /// Number of edge ends at a node (a loop counts twice).
    pub fn degree(&self, node: usize) -> usize {
        self.edges
            .iter()
            .map(|e| usize::from(e.from == node) + usize::from(e.to == node))
            .sum()
    }

    pub fn total_length(&self) -> f64 {
        // A fold from +0, since an empty f64 sum is -0, which prints as "-0.00".
        self.edges.iter().fold(0.0, |sum, e| sum + e.length())
    }

    /// The graph of a polyline: one edge, a loop when closed.
    pub fn from_polyline(points: &[[f64; 2]], closed: bool) -> CentrelineGraph {
        let first = points[0];
        let last = *points.last().expect("polyline has points");
        let mut edge_points = points.to_vec();
        if closed {
            edge_points.push(first);
            CentrelineGraph {
                nodes: vec![first],
                edges: vec![GraphEdge {
                    from: 0,
                    to: 0,
                    points: edge_points,
                }],
            }
        } else {
            CentrelineGraph {
                nodes: vec![first, last],
                edges: vec![GraphEdge {
                    from: 0,
                    to: 1,
                    points: edge_points,
                }],
            }
        }
    }

    /// Skeletonizes a region, traces the skeleton into a graph, prunes spurs and maps the
    /// result into world coordinates.
    pub(crate) fn from_region(region: &Mask, frame: &Frame) -> CentrelineGraph {
        let skel = skeletonize(region);
        let mut g = PixelGraph::trace(&skel);
        g.prune_spurs(region);
        g.into_world(frame)
    }
}

/// The graph in pixel coordinates (x = column, y = row), with removable nodes and edges.
struct PixelGraph {
    nodes: Vec<PixelNode>,
    edges: Vec<Option<GraphEdge>>,
}

struct PixelNode {
    pos: [f64; 2],
    pixels: Vec<(usize, usize)>,
}

fn centre(p: (usize, usize)) -> [f64; 2] {
    [p.0 as f64, p.1 as f64]
}

fn neighbours(m: &Mask, (c, r): (usize, usize)) -> impl Iterator<Item = (usize, usize)> + '_ {
    RING.iter()
        .map(move |&(dc, dr)| (c as isize + dc, r as isize + dr))
        .filter(|&(x, y)| m.get_signed(x, y))
        .map(|(x, y)| (x as usize, y as usize))
}

impl PixelGraph {
    fn trace(skel: &Mask) -> PixelGraph {
        let (w, h) = (skel.width(), skel.height());
        let degree = |p| neighbours(skel, p).count();
        // Node id per pixel: junction pixels are clustered (a crossing is several pixels wide),
        // stroke ends are single pixels.
        let mut node_of = vec![usize::MAX; w * h];
        let mut nodes: Vec<PixelNode> = Vec::new();
        for p in skel.pixels() {
            if degree(p) == 2 || node_of[p.1 * w + p.0] != usize::MAX {
                continue;
            }
            let id = nodes.len();
            let mut pixels = vec![p];
            node_of[p.1 * w + p.0] = id;
            if degree(p) >= 3 {
                let mut i = 0;
                while i < pixels.len() {
                    for q in neighbours(skel, pixels[i]).collect::<Vec<_>>() {
                        if degree(q) >= 3 && node_of[q.1 * w + q.0] == usize::MAX {
                            node_of[q.1 * w + q.0] = id;
                            pixels.push(q);
                        }
                    }
                    i += 1;
                }
            }
            let n = pixels.len() as f64;
            let pos = pixels.iter().fold([0.0, 0.0], |acc, &q| {
                [acc[0] + q.0 as f64 / n, acc[1] + q.1 as f64 / n]
            });
            nodes.push(PixelNode { pos, pixels });
        }
        let mut g = PixelGraph {
            nodes,
            edges: Vec::new(),
        };
        let mut visited = vec![false; w * h];
        let mut direct = BTreeSet::new();
        for id in 0..g.nodes.len() {
            for p in g.nodes[id].pixels.clone() {
                for q in neighbours(skel, p).collect::<Vec<_>>() {
                    let qn = node_of[q.1 * w + q.0];
                    if qn == id {
                        continue;
                    }
                    if qn != usize::MAX {
                        if direct.insert((id.min(qn), id.max(qn))) {
                            g.push_edge(id, qn, vec![g.nodes[id].pos, g.nodes[qn].pos]);
                        }
                    } else if !visited[q.1 * w + q.0] {
                        g.walk(skel, &node_of, &mut visited, id, p, q);
                    }
                }
            }
        }
        // What is left are closed strokes without any node (a ring): give each one node.
        for p in skel.pixels() {
            if node_of[p.1 * w + p.0] == usize::MAX && !visited[p.1 * w + p.0] {
                let id = g.nodes.len();
                g.nodes.push(PixelNode {
                    pos: centre(p),
                    pixels: vec![p],
                });
                node_of[p.1 * w + p.0] = id;
                let q = neighbours(skel, p)
                    .next()
                    .expect("a ring pixel has two neighbours");
                g.walk(skel, &node_of, &mut visited, id, p, q);
            }
        }
        for id in 0..g.nodes.len() {
            g.merge_if_pass_through(id);
        }
        g
    }

    /// Follows a stroke from node `start` (left at pixel `from`) through degree-2 pixels
    /// until it reaches a node, and records the edge.
    fn walk(
        &mut self,
        skel: &Mask,
        node_of: &[usize],
        visited: &mut [bool],
        start: usize,
        from: (usize, usize),
        first: (usize, usize),
    ) {
        let w = skel.width();
        let mut points = vec![self.nodes[start].pos, centre(first)];
        let (mut prev, mut cur) = (from, first);
        visited[cur.1 * w + cur.0] = true;
        loop {
            let next = neighbours(skel, cur).find(|&q| {
                let node = node_of[q.1 * w + q.0];
                if q == prev {
                    false
                } else if node == usize::MAX {
                    !visited[q.1 * w + q.0]
                } else {
                    // Stepping straight back into the start junction is a stub, not a loop.
                    !(node == start && cur == first)
                }
            });
            let Some(next) = next else {
                // A stub bridging two pixels of the same junction: not a stroke.
                return;
            };
            let node = node_of[next.1 * w + next.0];
            if node != usize::MAX {
                points.push(self.nodes[node].pos);
                self.push_edge(start, node, points);
                return;
            }
            visited[next.1 * w + next.0] = true;
            points.push(centre(next));
            (prev, cur) = (cur, next);
        }
    }

    fn push_edge(&mut self, from: usize, to: usize, points: Vec<[f64; 2]>) {
        self.edges.push(Some(GraphEdge { from, to, points }));
    }

    fn live_edges(&self) -> impl Iterator<Item = (usize, &GraphEdge)> {
        self.edges
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.as_ref().map(|e| (i, e)))
    }

    fn degree(&self, node: usize) -> usize {
        self.live_edges()
            .map(|(_, e)| usize::from(e.from == node) + usize::from(e.to == node))
            .sum()
    }

    /// Joins the two edges through a node with exactly two edge ends (that are not one loop).
    fn merge_if_pass_through(&mut self, node: usize) {
        let ends: Vec<usize> = self
            .live_edges()
            .filter(|(_, e)| e.from == node || e.to == node)
            .map(|(i, _)| i)
            .collect();
        if ends.len() != 2 || self.degree(node) != 2 {
            return;
        }
        let a = self.edges[ends[0]].take().expect("live edge");
        let b = self.edges[ends[1]].take().expect("live edge");
        let mut a_pts = a.points;
        let a_start = if a.to == node {
            a.from
        } else {
            a_pts.reverse();
            a.to
        };
        let mut b_pts = b.points;
        let b_end = if b.from == node {
            b.to
        } else {
            b_pts.reverse();
            b.from
        };
        a_pts.extend_from_slice(&b_pts[1..]);
        self.push_edge(a_start, b_end, a_pts);
    }

    /// Repeatedly removes the shortest spur: a branch from a junction to a free end whose tip
    /// disc sticks out of the junction's disc (the largest discs inside the region there) by
    /// less than the junction's half-width, so it adds no stroke of its own. Such branches come
    /// from corners and square stroke ends; a real arm, however thick, sticks out further.
    fn prune_spurs(&mut self, region: &Mask) {
        let half_width = |node: &PixelNode| {
            node.pixels
                .iter()
                .map(|&(c, r)| region.distance_to_background(c, r))
                .fold(0.0, f64::max)
        };
        loop {
            let spur = self
                .live_edges()
                .filter_map(|(i, e)| {
                    let (free, junction) = if self.degree(e.from) == 1 {
                        (e.from, e.to)
                    } else {
                        (e.to, e.from)
                    };
                    if e.from == e.to || self.degree(free) != 1 || self.degree(junction) < 3 {
                        return None;
                    }
                    let junction_width = half_width(&self.nodes[junction]);
                    let protrusion = e.length() + half_width(&self.nodes[free]) - junction_width;
                    (protrusion < SPUR_FACTOR * junction_width).then_some((i, junction, protrusion))
                })
                .min_by(|a, b| a.2.total_cmp(&b.2));
            let Some((edge, junction, _)) = spur else {
                break;
            };
            self.edges[edge] = None;
            self.merge_if_pass_through(junction);
        }
    }

    /// Renumbers the surviving nodes and edges, smooths the pixel staircases and maps
    /// everything to world coordinates.
    fn into_world(self, frame: &Frame) -> CentrelineGraph {
        let mut used: Vec<usize> = self
            .live_edges()
            .flat_map(|(_, e)| [e.from, e.to])
            .collect();
        if used.is_empty() && !self.nodes.is_empty() {
            // A skeleton reduced to a point (a blob): keep that one node.
            used.push(0);
        }
        used.sort_unstable();
        used.dedup();
        let new_id = |old: usize| used.binary_search(&old).expect("node in use");
        let to_world = |p: [f64; 2]| frame.pixel_centre(p[0], p[1]);
        let nodes = used.iter().map(|&n| to_world(self.nodes[n].pos)).collect();
        let edges = self
            .live_edges()
            .map(|(_, e)| GraphEdge {
                from: new_id(e.from),
                to: new_id(e.to),
                points: smooth(&e.points).into_iter().map(to_world).collect(),
            })
            .collect();
        CentrelineGraph { nodes, edges }
    }
}

/// Moving average over interior points; the end points (nodes) stay where they are.
fn smooth(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let k = SMOOTHING_HALF_WINDOW.min(i).min(n - 1 - i);
            let window = &points[i - k..=i + k];
            let m = window.len() as f64;
            window
                .iter()
                .fold([0.0, 0.0], |acc, p| [acc[0] + p[0] / m, acc[1] + p[1] / m])
        })
        .collect()
}
