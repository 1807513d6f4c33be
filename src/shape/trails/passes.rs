//! The passes at every node: which two stroke ends a chain runs through, and the trails they
//! make.
use super::super::graph::{CentrelineGraph, GraphEdge};
use super::super::metrics::sub;
use super::{
    arc_lengths, deflection, point_at, End, Group, Pass, Passes, SplitRule, MAX_PASS_CHOICES,
};

/// Half-window over which a corner's turning is measured, stroke widths: a cell at the corner
/// turns the chain between the chords to its neighbours, one pitch either side.
pub(super) const CORNER_HALF_WINDOW_WIDTHS: f64 = 1.0;

/// A stroke's direction at a node is taken between these distances along it, stroke widths:
/// beyond the junction's blob, where the skeleton bends into the node.
pub(super) const DIRECTION_REACH_WIDTHS: (f64, f64) = (0.5, 1.5);

/// Least turning (rad, about 29 deg) over one stroke width either side at which a bend inside a
/// stroke is a place to cut when chains are left over and nothing sharper is ([`with_bend_nodes`]).
pub(super) const BEND_MIN_RAD: f64 = 0.5;

/// The graph with a node at every corner inside a stroke that turns by more than
/// `rule.sharp_rad` over one stroke width either side.
pub(super) fn with_corner_nodes(graph: &CentrelineGraph, rule: &SplitRule) -> CentrelineGraph {
    with_nodes_at(graph, |points| {
        turning_peaks(points, rule.width, rule.sharp_rad)
    })
}

/// The graph with a node at every bend inside a stroke that turns by more than
/// [`BEND_MIN_RAD`] over one stroke width either side: where a smooth stroke (a C, a U) may be
/// cut when more chains are asked for than its junctions and sharp corners give.
pub(super) fn with_bend_nodes(graph: &CentrelineGraph, rule: &SplitRule) -> CentrelineGraph {
    with_nodes_at(graph, |points| {
        turning_peaks(points, rule.width, BEND_MIN_RAD)
    })
}

/// The graph with every edge split at the points `at` picks (indices into its points).
fn with_nodes_at(
    graph: &CentrelineGraph,
    at: impl Fn(&[[f64; 2]]) -> Vec<usize>,
) -> CentrelineGraph {
    let mut out = CentrelineGraph {
        nodes: graph.nodes.clone(),
        edges: Vec::new(),
    };
    for edge in &graph.edges {
        let mut from = edge.from;
        let mut start = 0;
        for k in at(&edge.points) {
            let node = out.nodes.len();
            out.nodes.push(edge.points[k]);
            out.edges.push(GraphEdge {
                from,
                to: node,
                points: edge.points[start..=k].to_vec(),
            });
            (from, start) = (node, k);
        }
        out.edges.push(GraphEdge {
            from,
            to: edge.to,
            points: edge.points[start..].to_vec(),
        });
    }
    out
}

/// Indices of the points of a stroke where it turns most sharply, beyond `least` (rad), over
/// one stroke `width` either side (local maxima at least two windows apart).
pub(super) fn turning_peaks(points: &[[f64; 2]], width: f64, least: f64) -> Vec<usize> {
    let window = CORNER_HALF_WINDOW_WIDTHS * width;
    let arc = arc_lengths(points);
    let total = *arc.last().unwrap_or(&0.0);
    let turning: Vec<f64> = (0..points.len())
        .map(|i| {
            if arc[i] < window || total - arc[i] < window {
                return 0.0;
            }
            let before = point_at(points, &arc, arc[i] - window);
            let after = point_at(points, &arc, arc[i] + window);
            deflection(sub(points[i], before), sub(after, points[i]))
        })
        .collect();
    let mut order: Vec<usize> = (0..points.len()).filter(|&i| turning[i] > least).collect();
    order.sort_by(|&a, &b| turning[b].total_cmp(&turning[a]).then(a.cmp(&b)));
    let mut corners: Vec<usize> = Vec::new();
    for i in order {
        if corners
            .iter()
            .all(|&c| (arc[c] - arc[i]).abs() > 2.0 * window)
        {
            corners.push(i);
        }
    }
    corners.sort_unstable();
    corners
}

/// Every node's possible passes, straightest first, then none (every stroke ends there) at a
/// junction, or at a corner no cell can turn; a node with one end has only none.
pub(super) fn pass_options(graph: &CentrelineGraph, rule: &SplitRule) -> Vec<Vec<Option<Pass>>> {
    (0..graph.nodes.len())
        .map(|v| {
            let ends = ends_at(graph, v);
            let mut options: Vec<(End, End, f64)> = Vec::new();
            for (i, &a) in ends.iter().enumerate() {
                for &b in &ends[i + 1..] {
                    options.push((a, b, pass_turning(graph, a, b, rule.width)));
                }
            }
            options.sort_by(|a, b| a.2.total_cmp(&b.2));
            let may_end = ends.len() > 2 || options.iter().all(|o| o.2 > rule.sharp_rad);
            let none = may_end.then_some(None);
            options.into_iter().map(Some).chain(none).collect()
        })
        .collect()
}

/// The choices of one option per node, as long as there are at most [`MAX_PASS_CHOICES`] of
/// them; the nodes beyond keep their first option.
pub(super) fn choices(options: &[Vec<Option<Pass>>]) -> Vec<Passes> {
    let mut radices: Vec<usize> = options.iter().map(Vec::len).collect();
    let mut total = 1usize;
    for r in radices.iter_mut() {
        if total * *r > MAX_PASS_CHOICES {
            *r = 1;
        }
        total *= *r;
    }
    (0..total)
        .map(|mut index| {
            options
                .iter()
                .zip(&radices)
                .map(|(o, &r)| {
                    let pick = index % r;
                    index /= r;
                    o[pick]
                })
                .collect()
        })
        .collect()
}

/// The stroke ends at node `v`, by edge.
pub(super) fn ends_at(graph: &CentrelineGraph, v: usize) -> Vec<End> {
    graph
        .edges
        .iter()
        .enumerate()
        .flat_map(|(e, edge)| {
            [
                (edge.from == v).then_some((e, true)),
                (edge.to == v).then_some((e, false)),
            ]
        })
        .flatten()
        .collect()
}

/// The turning (rad) of a walk arriving along end `a` and leaving along end `b` of one node.
pub(super) fn pass_turning(graph: &CentrelineGraph, a: End, b: End, width: f64) -> f64 {
    let (da, db) = (leaving(graph, a, width), leaving(graph, b, width));
    deflection([-da[0], -da[1]], db)
}

/// The direction a stroke leaves its node by at end `end`, between the points
/// [`DIRECTION_REACH_WIDTHS`] along it (clamped to its length).
pub(super) fn leaving(graph: &CentrelineGraph, (e, at_from): End, width: f64) -> [f64; 2] {
    let mut points = graph.edges[e].points.clone();
    if !at_from {
        points.reverse();
    }
    let arc = arc_lengths(&points);
    let total = *arc.last().unwrap_or(&0.0);
    let (near, far) = DIRECTION_REACH_WIDTHS;
    let (a, b) = ((near * width).min(0.5 * total), (far * width).min(total));
    sub(point_at(&points, &arc, b), point_at(&points, &arc, a))
}

/// The trails of the passes: from every end no pass takes, along the strokes and on through the
/// passes; then the closed trails left over.
pub(super) fn trace(graph: &CentrelineGraph, passes: &Passes) -> Vec<Group> {
    let partner = |(e, at_from): End| -> Option<End> {
        let edge = &graph.edges[e];
        let node = if at_from { edge.from } else { edge.to };
        let (a, b, _) = passes[node]?;
        if a == (e, at_from) {
            Some(b)
        } else if b == (e, at_from) {
            Some(a)
        } else {
            None
        }
    };
    let mut used = vec![false; graph.edges.len()];
    let mut trails = Vec::new();
    let starts: Vec<End> = (0..graph.nodes.len())
        .flat_map(|v| ends_at(graph, v))
        .filter(|&end| partner(end).is_none())
        .chain((0..graph.edges.len()).map(|e| (e, true)))
        .collect();
    for start in starts {
        if used[start.0] {
            continue;
        }
        let open = partner(start).is_none();
        let mut walk = Vec::new();
        let mut end = start;
        let mut closed = false;
        while !used[end.0] {
            used[end.0] = true;
            walk.push((end.0, end.1));
            match partner((end.0, !end.1)) {
                Some(next) => {
                    closed = !open && next == start;
                    end = next;
                }
                None => break,
            }
        }
        trails.push(Group::Trail { walk, closed });
    }
    trails
}
