//! Pieces shortened where they end on another, so that two chains' cells lie side by side.
use super::super::graph::CentrelineGraph;
use super::super::metrics::point_segment;
use super::super::resample::{path_length, trim_ends};
use super::groups::{degree_in, doubled_length, group_length, subgraph};
use super::{arc_lengths, Group, Piece, SplitRule, TRAIL_END_GAP_WIDTHS};

/// Every group as a piece, longest first, each trail end that meets another piece shortened
/// until it lies [`TRAIL_END_GAP_WIDTHS`] from the piece that owns the node (the one passing
/// through it, else the longest there); a trail with nothing left keeps its point farthest from
/// the others. `None` when a merged piece's end cannot be shortened so.
pub(super) fn trimmed(
    graph: &CentrelineGraph,
    groups: &[Group],
    rule: &SplitRule,
) -> Option<Vec<Piece>> {
    let edges: Vec<Vec<usize>> = groups.iter().map(Group::edges).collect();
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by(|&a, &b| {
        group_length(graph, &edges[b])
            .total_cmp(&group_length(graph, &edges[a]))
            .then(a.cmp(&b))
    });
    let owner_curves = |v: usize, of: usize| -> Vec<&[[f64; 2]]> {
        let touching: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&g| degree_in(graph, &edges[g], v) > 0)
            .collect();
        let passing = touching
            .iter()
            .copied()
            .find(|&g| degree_in(graph, &edges[g], v) >= 2);
        match passing.or(touching.first().copied()) {
            Some(o) if o != of && touching.len() >= 2 => edges[o]
                .iter()
                .map(|&e| graph.edges[e].points.as_slice())
                .collect(),
            _ => Vec::new(),
        }
    };
    let gap = TRAIL_END_GAP_WIDTHS * rule.width;
    let mut pieces = Vec::new();
    for &g in &order {
        pieces.push(match &groups[g] {
            Group::Trail { walk, closed } => {
                let (points, ends) = walk_points(graph, walk);
                if *closed {
                    closed_piece(points)
                } else {
                    let others = [owner_curves(ends[0], g), owner_curves(ends[1], g)];
                    trimmed_trail(&points, &others, gap)
                }
            }
            Group::Merged(group) => {
                let (mut piece, original) = subgraph(graph, group);
                for (v, &node) in original.iter().enumerate() {
                    let other = owner_curves(node, g);
                    if piece.degree(v) == 1 && !other.is_empty() {
                        shorten_end(&mut piece, v, &other, gap)?;
                    }
                }
                let doubles_back = doubled_length(&piece).is_some_and(|d| d > 0.0);
                Piece {
                    graph: piece,
                    doubles_back,
                }
            }
        });
    }
    Some(pieces)
}

/// A trail's points in walking order, and the nodes it starts and ends at.
pub(super) fn walk_points(
    graph: &CentrelineGraph,
    walk: &[(usize, bool)],
) -> (Vec<[f64; 2]>, [usize; 2]) {
    let mut points: Vec<[f64; 2]> = Vec::new();
    for &(e, forward) in walk {
        let mut p = graph.edges[e].points.clone();
        if !forward {
            p.reverse();
        }
        let skip = usize::from(!points.is_empty());
        points.extend_from_slice(&p[skip.min(p.len())..]);
    }
    let node = |(e, forward): (usize, bool), at_start: bool| {
        let edge = &graph.edges[e];
        if forward == at_start {
            edge.from
        } else {
            edge.to
        }
    };
    let ends = [node(walk[0], true), node(walk[walk.len() - 1], false)];
    (points, ends)
}

/// A closed trail as a piece: one loop.
pub(super) fn closed_piece(mut points: Vec<[f64; 2]>) -> Piece {
    points.pop();
    Piece {
        graph: CentrelineGraph::from_polyline(&points, true),
        doubles_back: false,
    }
}

/// An open trail shortened at each end until it lies `gap` from `others[end]`'s curves (none:
/// kept); with nothing left, the point of the trail farthest from all of them.
pub(super) fn trimmed_trail(
    points: &[[f64; 2]],
    others: &[Vec<&[[f64; 2]]>; 2],
    gap: f64,
) -> Piece {
    let arc = arc_lengths(points);
    let total = *arc.last().unwrap_or(&0.0);
    let from_start = first_far(points, &others[0], gap).map(|i| arc[i]);
    let reversed: Vec<[f64; 2]> = points.iter().rev().copied().collect();
    let from_end = first_far(&reversed, &others[1], gap).map(|i| arc[points.len() - 1 - i]);
    let kept = match (from_start, from_end) {
        (Some(a), Some(b)) if a < b => Some(trim_ends(points, a, total - b)),
        _ => None,
    };
    let graph = match kept {
        Some(kept) if kept.len() >= 2 => CentrelineGraph::from_polyline(&kept, false),
        _ => {
            let all: Vec<&[[f64; 2]]> = others.iter().flatten().copied().collect();
            let far = points
                .iter()
                .copied()
                .max_by(|&p, &q| distance_to(p, &all).total_cmp(&distance_to(q, &all)))
                .expect("a trail has points");
            CentrelineGraph {
                nodes: vec![far],
                edges: Vec::new(),
            }
        }
    };
    Piece {
        graph,
        doubles_back: false,
    }
}

/// The first of `points` lying `gap` or more from every curve of `others` (the first point
/// when there are none).
pub(super) fn first_far(points: &[[f64; 2]], others: &[&[[f64; 2]]], gap: f64) -> Option<usize> {
    points.iter().position(|&p| distance_to(p, others) >= gap)
}

/// Shortens the edge at end node `v` of `piece` until its end lies `gap` from `other`'s curves.
pub(super) fn shorten_end(
    piece: &mut CentrelineGraph,
    v: usize,
    other: &[&[[f64; 2]]],
    gap: f64,
) -> Option<()> {
    let e = piece.edges.iter().position(|e| e.from == v || e.to == v)?;
    let edge = &mut piece.edges[e];
    let at_from = edge.from == v;
    let mut points = edge.points.clone();
    if !at_from {
        points.reverse();
    }
    let far = first_far(&points, other, gap)?;
    let kept = trim_ends(&points, path_length(&points[..=far], false), 0.0);
    if kept.len() < 2 {
        return None;
    }
    piece.nodes[v] = kept[0];
    edge.points = if at_from {
        kept
    } else {
        kept.into_iter().rev().collect()
    };
    Some(())
}

/// Distance from `p` to the nearest point of any of the polylines (infinite for none).
pub(super) fn distance_to(p: [f64; 2], curves: &[&[[f64; 2]]]) -> f64 {
    curves
        .iter()
        .flat_map(|c| {
            c.windows(2)
                .map(|w| point_segment(p, w[0], w[1]))
                .chain(c.first().map(|&q| point_segment(p, q, q)))
        })
        .fold(f64::INFINITY, f64::min)
}
