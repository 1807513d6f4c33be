//! Cutting a centreline into pieces that chains fold separately: where one chain cannot fold it,
//! at a stroke it would walk twice or a corner sharper than a cell turns.
//!
//! At every node at most two stroke ends are joined into a pass (two chains cannot cross); the
//! others end a trail there. Every choice of passes is tried (the straightest first, a bounded
//! number of them): the trails of each walk no stroke twice, and the best are those that keep no
//! turn sharper than a cell folds, turn least, and leave no piece too short for a chain. Fewer
//! chains than trails merge neighbouring trails into pieces one chain walks as today, doubling
//! back the least stroke length ([`super::path::plan`]). A trail ending where another piece runs
//! on is shortened until it lies [`TRAIL_END_GAP_WIDTHS`] stroke widths from it, so that the two
//! chains' cells lie side by side, not on top of each other.
mod groups;
mod passes;
mod trim;

use super::graph::CentrelineGraph;
use groups::{cut_long, cut_sharpest, doubled_length, merge_cheapest, subgraph};
use passes::{choices, pass_options, trace, with_bend_nodes, with_corner_nodes};
use trim::trimmed;

/// A trail ending on another piece is shortened until it lies this many stroke widths from it:
/// its first cell one pitch from the other chain's, as neighbours in a chain are.
pub const TRAIL_END_GAP_WIDTHS: f64 = 1.0;

/// Most choices of passes tried; beyond, the nodes left keep their straightest pass.
pub(super) const MAX_PASS_CHOICES: usize = 4096;

/// What a piece shorter than [`SHORT_PIECE_WIDTHS`] costs a split, against radians of turning
/// beyond the sharp limit: a few cells laid where no chain fits are worse than a chain.
pub(super) const SHORT_PIECE_COST: f64 = 0.5;

/// Pieces shorter than this (stroke widths) hold fewer than three cells one pitch apart.
pub const SHORT_PIECE_WIDTHS: f64 = 1.5;

/// How a centreline is cut.
#[derive(Clone, Copy, Debug)]
pub struct SplitRule {
    /// The target's stroke width, world units: the gap at trail ends and the corner window.
    pub width: f64,
    /// Turning (rad) beyond which a pass or corner is a place to cut: what no cell folds.
    pub sharp_rad: f64,
    /// Longest piece one chain covers, world units.
    pub max_length: f64,
}

/// One piece of a split centreline: the strokes one chain covers.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// Its strokes: one polyline for a trail (a loop when closed), several for a piece that
    /// doubles back; a single node without strokes where nothing but a point is left.
    pub graph: CentrelineGraph,
    /// Whether it walks some stroke twice.
    pub doubles_back: bool,
}

/// An end of a stroke at a node: the edge and whether it is the edge's `from` end.
pub(super) type End = (usize, bool);

/// Every node's pass, if it has one: the two ends joined, and the turning between them (rad).
pub(super) type Passes = Vec<Option<Pass>>;
/// A pass: the two ends a chain runs through, and the turning between them (rad).
pub(super) type Pass = (End, End, f64);

/// A group of strokes one chain covers: a trail (the edges in walking order, each forward or
/// not, and whether it closes) or several trails merged.
#[derive(Clone, Debug)]
pub(super) enum Group {
    Trail {
        walk: Vec<(usize, bool)>,
        closed: bool,
    },
    Merged(Vec<usize>),
}

impl Group {
    fn edges(&self) -> Vec<usize> {
        match self {
            Group::Trail { walk, .. } => walk.iter().map(|&(e, _)| e).collect(),
            Group::Merged(edges) => edges.clone(),
        }
    }
}

/// The centreline cut into `pieces` pieces, each the centreline of one chain, longest first;
/// `None` when it cannot be cut into that many.
pub fn split_centreline(
    graph: &CentrelineGraph,
    pieces: usize,
    rule: &SplitRule,
) -> Option<Vec<Piece>> {
    if graph.edges.is_empty() || pieces == 0 {
        return None;
    }
    let graph = with_corner_nodes(graph, rule);
    best_split(&graph, pieces, rule, false)
        .or_else(|| best_split(&with_bend_nodes(&graph, rule), pieces, rule, true))
}

/// The least costly split of `graph` into `pieces` over every choice of passes; `at_bends`
/// cuts trails at their sharpest passes while there are chains left ([`cut_sharpest`]).
fn best_split(
    graph: &CentrelineGraph,
    pieces: usize,
    rule: &SplitRule,
    at_bends: bool,
) -> Option<Vec<Piece>> {
    let options = pass_options(graph, rule);
    let mut best: Option<(f64, Vec<Piece>)> = None;
    for passes in choices(&options) {
        let Some((cost, split)) = split_of(graph, passes, pieces, rule, at_bends) else {
            continue;
        };
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, split));
        }
    }
    best.map(|(_, split)| split)
}

/// The pieces of one choice of passes, brought to `pieces` (long trails cut, with `at_bends`
/// trails cut at their sharpest passes too, or neighbours merged), trimmed at their ends, and
/// what they cost ([`split_cost`]).
pub(super) fn split_of(
    graph: &CentrelineGraph,
    mut passes: Passes,
    pieces: usize,
    rule: &SplitRule,
    at_bends: bool,
) -> Option<(f64, Vec<Piece>)> {
    let mut groups = trace(graph, &passes);
    cut_long(graph, &mut passes, &mut groups, pieces, rule);
    if at_bends {
        cut_sharpest(graph, &mut passes, &mut groups, pieces, rule);
    }
    while groups.len() > pieces {
        groups = merge_cheapest(graph, &groups)?;
    }
    if groups.len() != pieces {
        return None;
    }
    let split = trimmed(graph, &groups, rule)?;
    Some((split_cost(graph, &groups, &passes, &split, rule), split))
}

/// What a split costs: every pass it keeps turning beyond `rule.sharp_rad` (rad, ten times),
/// the stroke length walked twice (stroke widths), the pieces too short for a chain
/// ([`SHORT_PIECE_COST`] each), and a tenth of every kept pass's turning (straighter is better).
pub(super) fn split_cost(
    graph: &CentrelineGraph,
    groups: &[Group],
    passes: &Passes,
    split: &[Piece],
    rule: &SplitRule,
) -> f64 {
    let kept: f64 = passes
        .iter()
        .flatten()
        .map(|&(_, _, turn)| 10.0 * (turn - rule.sharp_rad).max(0.0) + 0.1 * turn)
        .sum();
    let doubled: f64 = groups
        .iter()
        .filter_map(|g| match g {
            Group::Merged(edges) => doubled_length(&subgraph(graph, edges).0),
            Group::Trail { .. } => None,
        })
        .sum();
    let short = split
        .iter()
        .filter(|p| p.graph.total_length() < SHORT_PIECE_WIDTHS * rule.width)
        .count();
    kept + doubled / rule.width + SHORT_PIECE_COST * short as f64
}

/// Cumulative arc length at every point of a polyline.
pub(super) fn arc_lengths(points: &[[f64; 2]]) -> Vec<f64> {
    std::iter::once(0.0)
        .chain(points.windows(2).scan(0.0, |s, w| {
            *s += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            Some(*s)
        }))
        .collect()
}

/// The point at arc length `s` of a polyline whose cumulative arc lengths are `arc`.
pub(super) fn point_at(points: &[[f64; 2]], arc: &[f64], s: f64) -> [f64; 2] {
    if points.len() == 1 {
        return points[0];
    }
    let i = arc.partition_point(|&a| a < s).clamp(1, points.len() - 1);
    let span = arc[i] - arc[i - 1];
    let u = if span > 0.0 {
        ((s - arc[i - 1]) / span).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (a, b) = (points[i - 1], points[i]);
    [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
}

/// The angle (rad, 0 to pi) between two directions.
pub(super) fn deflection(a: [f64; 2], b: [f64; 2]) -> f64 {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    cross.atan2(dot).abs()
}

#[cfg(test)]
mod tests {
    use super::super::graph::GraphEdge;
    use super::trim::distance_to;
    use super::*;

    /// A stroke from `a` to `b` as points 0.05 apart.
    fn stroke(a: [f64; 2], b: [f64; 2]) -> Vec<[f64; 2]> {
        let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.05).ceil() as usize;
        (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            })
            .collect()
    }

    /// A graph of strokes between numbered nodes.
    fn graph(nodes: &[[f64; 2]], strokes: &[(usize, usize)]) -> CentrelineGraph {
        CentrelineGraph {
            nodes: nodes.to_vec(),
            edges: strokes
                .iter()
                .map(|&(from, to)| GraphEdge {
                    from,
                    to,
                    points: stroke(nodes[from], nodes[to]),
                })
                .collect(),
        }
    }

    const RULE: SplitRule = SplitRule {
        width: 1.0,
        sharp_rad: 87.0 * std::f64::consts::PI / 180.0,
        max_length: 100.0,
    };

    fn lengths(pieces: &[Piece]) -> Vec<f64> {
        pieces.iter().map(|p| p.graph.total_length()).collect()
    }

    /// The least distance between two pieces' strokes.
    fn gap(a: &Piece, b: &Piece) -> f64 {
        let curves: Vec<&[[f64; 2]]> = b.graph.edges.iter().map(|e| e.points.as_slice()).collect();
        a.graph
            .edges
            .iter()
            .flat_map(|e| e.points.iter())
            .map(|&p| distance_to(p, &curves))
            .fold(f64::INFINITY, f64::min)
    }

    /// A T: two chains are its bar, walked straight through the junction, and its stem,
    /// shortened to one stroke width from the bar; one chain doubles back; three are its three
    /// strokes, ending at the junction, and four find no place left to cut.
    #[test]
    fn a_t_is_its_bar_and_its_stem_one_width_apart() {
        let t = graph(
            &[[-3.0, 0.0], [0.0, 0.0], [3.0, 0.0], [0.0, -4.0]],
            &[(0, 1), (1, 2), (1, 3)],
        );
        let two = split_centreline(&t, 2, &RULE).expect("a T splits in two");
        let l = lengths(&two);
        assert!(
            (l[0] - 6.0).abs() < 1e-9 && (l[1] - 3.0).abs() < 0.06,
            "{l:?}"
        );
        assert!(two.iter().all(|p| !p.doubles_back));
        assert!((gap(&two[1], &two[0]) - TRAIL_END_GAP_WIDTHS).abs() < 0.06);
        let one = split_centreline(&t, 1, &RULE).expect("one chain");
        assert!(one.len() == 1 && one[0].doubles_back);
        let three = split_centreline(&t, 3, &RULE).expect("three strokes");
        assert_eq!(three.len(), 3);
        for (i, a) in three.iter().enumerate() {
            for b in &three[i + 1..] {
                assert!(
                    gap(a, b) >= TRAIL_END_GAP_WIDTHS - 0.06,
                    "{:?}",
                    lengths(&three)
                );
            }
        }
        assert!(split_centreline(&t, 4, &RULE).is_none());
    }

    /// A V is one chain round its apex; two chains meet at the apex, which the longer arm keeps,
    /// the other ending one stroke width from it.
    #[test]
    fn a_v_is_cut_at_its_apex_when_a_cell_cannot_turn_it() {
        let v = graph(&[[-3.0, 4.0], [0.0, 0.0], [3.2, 4.2]], &[(0, 1), (1, 2)]);
        let merged = CentrelineGraph {
            nodes: vec![v.nodes[0], v.nodes[2]],
            edges: vec![GraphEdge {
                from: 0,
                to: 1,
                points: v.edges[0]
                    .points
                    .iter()
                    .chain(&v.edges[1].points[1..])
                    .copied()
                    .collect(),
            }],
        };
        let one = split_centreline(&merged, 1, &RULE).expect("one chain");
        assert_eq!(one.len(), 1);
        let two = split_centreline(&merged, 2, &RULE).expect("cut at the apex");
        let l = lengths(&two);
        assert!(
            (l[0] - 5.28).abs() < 0.01,
            "the longer arm keeps the apex: {l:?}"
        );
        assert!(l[1] < 5.0 - 0.9 && l[1] > 5.0 - 1.2, "{l:?}");
        assert!((gap(&two[1], &two[0]) - TRAIL_END_GAP_WIDTHS).abs() < 0.06);
    }

    /// Where two strokes cross, at most one chain runs through: three chains are one stroke
    /// and the two halves of the other, each ending a stroke width from it.
    #[test]
    fn chains_do_not_cross() {
        let x = graph(
            &[
                [0.0, 0.0],
                [-3.0, -3.0],
                [3.0, 3.0],
                [-3.0, 3.0],
                [3.0, -3.0],
            ],
            &[(1, 0), (0, 2), (3, 0), (0, 4)],
        );
        let three = split_centreline(&x, 3, &RULE).expect("three chains");
        assert_eq!(three.len(), 3);
        let through = three
            .iter()
            .filter(|p| {
                p.graph
                    .edges
                    .iter()
                    .flat_map(|e| &e.points)
                    .any(|q| q[0].hypot(q[1]) < 1e-9)
            })
            .count();
        assert_eq!(through, 1, "one piece reaches the crossing");
        for half in &three[1..] {
            assert!(gap(half, &three[0]) >= TRAIL_END_GAP_WIDTHS - 0.06);
        }
    }
}
