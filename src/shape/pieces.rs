//! A target cut along pieces of its centreline ([`super::split_centreline`]): each piece is a
//! target of its own, whose region is the part of the target's nearer to that piece than to any
//! other, so that a chain designed for it is scored on what it is meant to cover.
use super::graph::CentrelineGraph;
use super::metrics::point_segment;
use super::parts::cut_out;
use super::path::plan;
use super::target::{Region, Target};

/// Spacing of the points a piece's distance is measured to, pixels: far finer than a stroke.
const PIECE_SAMPLE_PX: f64 = 2.0;

impl Target {
    /// The target cut along `pieces` (each a connected part of its centreline): one target per
    /// piece, named `NAME/K`, in this target's frame; `None` when a piece is nearest to none of
    /// the target's pixels.
    pub fn split_along(&self, pieces: Vec<CentrelineGraph>) -> Option<Vec<Target>> {
        let name = |k: usize| format!("{}/{}", self.name(), k + 1);
        match self.region() {
            Region::Mask { mask, frame } => {
                let curves: Vec<Vec<Vec<[f64; 2]>>> = pieces
                    .iter()
                    .map(|p| sampled(p, PIECE_SAMPLE_PX * frame.pixel_size))
                    .collect();
                let mut owned: Vec<Vec<(usize, usize)>> = vec![Vec::new(); pieces.len()];
                for (c, r) in mask.pixels() {
                    let p = frame.pixel_centre(c as f64, r as f64);
                    owned[nearest(p, &curves)].push((c, r));
                }
                if owned.iter().any(Vec::is_empty) {
                    return None;
                }
                let targets = pieces
                    .into_iter()
                    .zip(owned)
                    .enumerate()
                    .map(|(k, (piece, pixels))| {
                        let (mask, frame) = cut_out(&pixels, frame);
                        Target::with_graph(
                            &name(k),
                            self.kind(),
                            Region::Mask { mask, frame },
                            piece,
                        )
                    })
                    .collect();
                Some(targets)
            }
            Region::Polyline { .. } => Some(
                pieces
                    .into_iter()
                    .enumerate()
                    .map(|(k, piece)| {
                        let path = plan(&piece, None, &name(k)).ok();
                        let (points, closed) = path
                            .map_or_else(|| (piece.nodes.clone(), false), |p| (p.points, p.closed));
                        Target::with_graph(
                            &name(k),
                            self.kind(),
                            Region::Polyline { points, closed },
                            piece,
                        )
                    })
                    .collect(),
            ),
        }
    }
}

/// The piece's strokes, each as points about `spacing` apart along it.
fn sampled(piece: &CentrelineGraph, spacing: f64) -> Vec<Vec<[f64; 2]>> {
    piece
        .edges
        .iter()
        .map(|edge| {
            let mut points: Vec<[f64; 2]> = Vec::new();
            for (i, &p) in edge.points.iter().enumerate() {
                let far = points
                    .last()
                    .is_none_or(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= spacing);
                if far || i + 1 == edge.points.len() {
                    points.push(p);
                }
            }
            points
        })
        .collect()
}

/// The index of the piece (its strokes as polylines) nearest to `p`; the first of equals.
fn nearest(p: [f64; 2], curves: &[Vec<Vec<[f64; 2]>>]) -> usize {
    let distance = |strokes: &Vec<Vec<[f64; 2]>>| {
        strokes
            .iter()
            .flat_map(|s| {
                s.windows(2)
                    .map(|w| point_segment(p, w[0], w[1]))
                    .chain((s.len() == 1).then(|| point_segment(p, s[0], s[0])))
            })
            .fold(f64::INFINITY, f64::min)
    };
    curves
        .iter()
        .map(distance)
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |best, (k, d)| if d < best.1 { (k, d) } else { best },
        )
        .0
}
