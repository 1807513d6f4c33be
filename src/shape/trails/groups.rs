//! Trails cut where they are too long for one chain, and merged where there are fewer chains
//! than trails.
use super::super::graph::{CentrelineGraph, GraphEdge};
use super::super::path::plan;
use super::super::resample::path_length;
use super::passes::trace;
use super::{Group, Passes, SplitRule, SHORT_PIECE_WIDTHS, TRAIL_END_GAP_WIDTHS};

/// Cuts trails longer than one chain covers at their sharpest pass near their middle, while
/// there are chains for the pieces.
pub(super) fn cut_long(
    graph: &CentrelineGraph,
    passes: &mut Passes,
    groups: &mut Vec<Group>,
    pieces: usize,
    rule: &SplitRule,
) {
    while groups.len() < pieces {
        let Some(long) = groups
            .iter()
            .position(|g| group_length(graph, &g.edges()) > rule.max_length)
        else {
            return;
        };
        let edges = groups[long].edges();
        let Some(node) = middle_nodes(graph, &edges)
            .into_iter()
            .filter(|&v| passes[v].is_some_and(|(a, _, _)| edges.contains(&a.0)))
            .max_by(|&a, &b| pass_turn(passes, a).total_cmp(&pass_turn(passes, b)))
        else {
            return;
        };
        passes[node] = None;
        *groups = trace(graph, passes);
    }
}

/// Cuts trails, while there are chains for more pieces, at the sharpest pass of all whose two
/// sides each hold a chain of three cells after the cut's gap ([`SHORT_PIECE_WIDTHS`] plus
/// [`TRAIL_END_GAP_WIDTHS`] stroke widths): where no trail is too long, the turn one chain
/// folds worst is the place to end a chain.
pub(super) fn cut_sharpest(
    graph: &CentrelineGraph,
    passes: &mut Passes,
    groups: &mut Vec<Group>,
    pieces: usize,
    rule: &SplitRule,
) {
    let shortest = (SHORT_PIECE_WIDTHS + TRAIL_END_GAP_WIDTHS) * rule.width;
    while groups.len() < pieces {
        let mut nodes: Vec<usize> = (0..graph.nodes.len())
            .filter(|&v| passes[v].is_some())
            .collect();
        nodes.sort_by(|&a, &b| {
            pass_turn(passes, b)
                .total_cmp(&pass_turn(passes, a))
                .then(a.cmp(&b))
        });
        let cut = nodes.into_iter().find_map(|v| {
            let mut cut = passes.clone();
            cut[v] = None;
            let traced = trace(graph, &cut);
            let sides_hold_chains = traced
                .iter()
                .filter(|g| degree_in(graph, &g.edges(), v) > 0)
                .all(|g| group_length(graph, &g.edges()) >= shortest);
            (traced.len() > groups.len() && sides_hold_chains).then_some((cut, traced))
        });
        let Some((cut, traced)) = cut else {
            return;
        };
        (*passes, *groups) = (cut, traced);
    }
}

/// The turning (rad) of node `v`'s pass; 0 without one.
pub(super) fn pass_turn(passes: &Passes, v: usize) -> f64 {
    passes[v].map_or(0.0, |p| p.2)
}

/// The nodes between a trail's edges in the middle half of its length.
pub(super) fn middle_nodes(graph: &CentrelineGraph, edges: &[usize]) -> Vec<usize> {
    let total = group_length(graph, edges);
    let mut walked = 0.0;
    let mut nodes = Vec::new();
    for &e in edges {
        walked += graph.edges[e].length();
        if (0.25 * total..=0.75 * total).contains(&walked) {
            nodes.extend([graph.edges[e].to, graph.edges[e].from]);
        }
    }
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// The groups with the two neighbouring ones whose merged piece doubles back along the least
/// stroke length merged; `None` when no two may merge.
pub(super) fn merge_cheapest(graph: &CentrelineGraph, groups: &[Group]) -> Option<Vec<Group>> {
    let edges: Vec<Vec<usize>> = groups.iter().map(Group::edges).collect();
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..groups.len() {
        for j in i + 1..groups.len() {
            if !shares_node(graph, &edges[i], &edges[j]) || crosses(graph, &edges, (i, j)) {
                continue;
            }
            let merged: Vec<usize> = edges[i].iter().chain(&edges[j]).copied().collect();
            let Some(doubled) = doubled_length(&subgraph(graph, &merged).0) else {
                continue;
            };
            if best.is_none_or(|(d, _, _)| doubled < d) {
                best = Some((doubled, i, j));
            }
        }
    }
    let (_, i, j) = best?;
    let mut merged: Vec<Group> = groups.to_vec();
    merged.remove(j);
    merged[i] = Group::Merged(edges[i].iter().chain(&edges[j]).copied().collect());
    Some(merged)
}

/// How many stroke ends of `edges` are at node `v`.
pub(super) fn degree_in(graph: &CentrelineGraph, edges: &[usize], v: usize) -> usize {
    edges
        .iter()
        .map(|&e| usize::from(graph.edges[e].from == v) + usize::from(graph.edges[e].to == v))
        .sum()
}

/// Whether groups `i` and `j` merged would pass through a node that another group passes
/// through too: two chains cannot cross.
pub(super) fn crosses(
    graph: &CentrelineGraph,
    groups: &[Vec<usize>],
    (i, j): (usize, usize),
) -> bool {
    (0..graph.nodes.len()).any(|v| {
        degree_in(graph, &groups[i], v) + degree_in(graph, &groups[j], v) >= 2
            && groups
                .iter()
                .enumerate()
                .any(|(k, g)| k != i && k != j && degree_in(graph, g, v) >= 2)
    })
}

pub(super) fn shares_node(graph: &CentrelineGraph, a: &[usize], b: &[usize]) -> bool {
    (0..graph.nodes.len()).any(|v| degree_in(graph, a, v) > 0 && degree_in(graph, b, v) > 0)
}

/// The stroke length the chain path of `graph` walks twice; `None` when it cannot be planned.
pub(super) fn doubled_length(graph: &CentrelineGraph) -> Option<f64> {
    let path = plan(graph, None, "piece").ok()?;
    Some(
        path.retraced()
            .iter()
            .map(|r| path_length(&path.points[r.clone()], false))
            .sum(),
    )
}

/// The graph of some of `graph`'s edges, its nodes renumbered, with the index in `graph` of
/// each of its nodes.
pub(super) fn subgraph(graph: &CentrelineGraph, edges: &[usize]) -> (CentrelineGraph, Vec<usize>) {
    let mut nodes: Vec<usize> = edges
        .iter()
        .flat_map(|&e| [graph.edges[e].from, graph.edges[e].to])
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    let id = |v: usize| nodes.binary_search(&v).expect("node of the group");
    let sub = CentrelineGraph {
        nodes: nodes.iter().map(|&v| graph.nodes[v]).collect(),
        edges: edges
            .iter()
            .map(|&e| GraphEdge {
                from: id(graph.edges[e].from),
                to: id(graph.edges[e].to),
                points: graph.edges[e].points.clone(),
            })
            .collect(),
    };
    (sub, nodes)
}

pub(super) fn group_length(graph: &CentrelineGraph, edges: &[usize]) -> f64 {
    edges.iter().map(|&e| graph.edges[e].length()).sum()
}
