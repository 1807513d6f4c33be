//! Targets of several shapes: a picture of disconnected shapes, or a built-in made of several
//! letters (`EPFL`, the logo the paper folds as four chains, Fig. 5a). Each shape is a target of
//! its own, which chains are designed for; the whole is what their assembly is scored against.
use super::builtin::EPFL_LETTERS;
use super::error::ShapeError;
use super::graph::{CentrelineGraph, GraphEdge};
use super::mask::{Frame, Mask};
use super::raster::{fill_pinholes, pixels_region, ShapeCount};
use super::source::Source;
use super::target::{Region, SourceKind, Target};

/// Pixels of background kept around a shape cut out of a picture: thinning and the distance to
/// the background see the same neighbourhood as in the whole picture.
const SHAPE_MARGIN_PX: usize = 2;

/// One shape of a target, in a frame of its own.
#[derive(Clone, Debug)]
pub struct ShapePart {
    pub target: Target,
    /// Added to the shape's world coordinates to place it in the whole target's (world units).
    pub offset: [f64; 2],
}

impl ShapePart {
    /// A point of the shape's world frame in the whole's.
    pub fn to_whole(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] + self.offset[0], p[1] + self.offset[1]]
    }
}

/// A target of one or more separate shapes.
#[derive(Clone, Debug)]
pub struct Shapes {
    /// Every shape's region and centreline in one frame: what an assembly of chains is scored
    /// against.
    pub whole: Target,
    /// Each shape, left to right (then top to bottom) by its bounding box.
    pub parts: Vec<ShapePart>,
}

impl Shapes {
    /// Loads a target as [`Target::load`] does, except that a picture of several disconnected
    /// shapes is split into them, and the built-in `EPFL` is its four letters.
    pub fn load(spec: &str) -> Result<Shapes, ShapeError> {
        if spec == EPFL_NAME {
            return epfl();
        }
        match Source::load(spec, ShapeCount::Several)? {
            Source::Mask { kind, mask, frame } => Shapes::of_mask(spec, kind, mask, frame),
            Source::Polyline { points, closed } => {
                Ok(Shapes::one(Target::from_polyline(spec, points, closed)?))
            }
        }
    }

    /// A boolean image (as [`Target::from_pixels`] takes it) of one shape or several: the target
    /// of the image saved as a black-on-white PNG, split into its shapes as [`Shapes::load`]
    /// splits that PNG.
    pub fn from_pixels(
        name: &str,
        size: (usize, usize),
        pixels: &[bool],
    ) -> Result<Shapes, ShapeError> {
        let (mask, frame) = pixels_region(name, size, pixels, ShapeCount::Several)?;
        Shapes::of_mask(name, SourceKind::Mask, mask, frame)
    }

    /// A target of one shape.
    pub fn one(target: Target) -> Shapes {
        Shapes {
            whole: target.clone(),
            parts: vec![ShapePart {
                target,
                offset: [0.0, 0.0],
            }],
        }
    }

    /// Whether the target is one shape.
    pub fn is_single(&self) -> bool {
        self.parts.len() == 1
    }

    /// The shapes of a mask: its 8-connected components, each a target named `NAME#K` in the
    /// mask's frame, cut out with a margin and its pinholes filled on its own.
    fn of_mask(
        name: &str,
        kind: SourceKind,
        mask: Mask,
        frame: Frame,
    ) -> Result<Shapes, ShapeError> {
        let components = mask.components();
        if components.len() <= 1 {
            return Ok(Shapes::one(Target::from_mask(name, kind, mask, frame)?));
        }
        let mut cut: Vec<(Mask, Frame)> = components
            .iter()
            .map(|pixels| cut_out(pixels, &frame))
            .collect();
        cut.sort_by(|a, b| reading_order(a.1.origin, b.1.origin));
        let parts = cut
            .into_iter()
            .enumerate()
            .map(|(k, (mut mask, frame))| {
                fill_pinholes(&mut mask);
                let target = Target::from_mask(&format!("{name}#{}", k + 1), kind, mask, frame)?;
                Ok(ShapePart {
                    target,
                    offset: [0.0, 0.0],
                })
            })
            .collect::<Result<Vec<_>, ShapeError>>()?;
        Shapes::assemble(name, kind, parts)
    }

    /// The whole of `parts`, whose masks have one pixel size and whose offsets place their pixels
    /// on one grid.
    fn assemble(name: &str, kind: SourceKind, parts: Vec<ShapePart>) -> Result<Shapes, ShapeError> {
        let (mask, frame) = paste(&parts)?;
        let mut graph = CentrelineGraph::default();
        for part in &parts {
            let g = part.target.centreline_graph();
            let first = graph.nodes.len();
            graph
                .nodes
                .extend(g.nodes.iter().map(|&p| part.to_whole(p)));
            graph.edges.extend(g.edges.iter().map(|e| GraphEdge {
                from: e.from + first,
                to: e.to + first,
                points: e.points.iter().map(|&p| part.to_whole(p)).collect(),
            }));
        }
        let whole = Target::with_graph(name, kind, Region::Mask { mask, frame }, graph);
        Ok(Shapes { whole, parts })
    }
}

/// The name of the built-in target of the EPFL logo's four letters.
pub const EPFL_NAME: &str = "EPFL";

/// Space between neighbouring letters of `EPFL`, between their outlines, world units: one stroke
/// width (one cell pitch, 10 units in `targets/*.svg`).
pub const EPFL_LETTER_GAP: f64 = 10.0;

/// The built-in `EPFL`: the letters `E`, `P`, `F` and `L` as loaded on their own, on one
/// baseline, left to right, [`EPFL_LETTER_GAP`] apart (rounded to their raster's pixels). Each
/// letter keeps its own frame, so its chain is designed as `softfold design E` designs it.
fn epfl() -> Result<Shapes, ShapeError> {
    let mut parts: Vec<ShapePart> = Vec::new();
    let mut right_edge: Option<f64> = None;
    for letter in EPFL_LETTERS {
        let target = Target::load(letter)?;
        let [[x0, _], [x1, _]] = target.bbox();
        let pixel = pixel_size(&target)?;
        let shift = right_edge.map_or(0.0, |edge| edge + EPFL_LETTER_GAP - x0);
        let shift = (shift / pixel).round() * pixel;
        right_edge = Some(x1 + shift);
        parts.push(ShapePart {
            target,
            offset: [shift, 0.0],
        });
    }
    Shapes::assemble(EPFL_NAME, SourceKind::Builtin, parts)
}

/// The pixel size of a raster target.
fn pixel_size(target: &Target) -> Result<f64, ShapeError> {
    match target.region() {
        Region::Mask { frame, .. } => Ok(frame.pixel_size),
        Region::Polyline { .. } => Err(ShapeError::InvalidInput(format!(
            "{}: a polyline cannot be a shape of a picture",
            target.name()
        ))),
    }
}

/// Left to right by the left edge, then top to bottom (world y up).
fn reading_order(a: [f64; 2], b: [f64; 2]) -> std::cmp::Ordering {
    a[0].total_cmp(&b[0]).then(b[1].total_cmp(&a[1]))
}

/// The component's pixels as a mask of their bounding box and [`SHAPE_MARGIN_PX`], in a frame
/// that keeps their world coordinates.
pub(super) fn cut_out(pixels: &[(usize, usize)], frame: &Frame) -> (Mask, Frame) {
    let (c0, r0) = pixels
        .iter()
        .fold((usize::MAX, usize::MAX), |(c, r), &(pc, pr)| {
            (c.min(pc), r.min(pr))
        });
    let (c1, r1) = pixels
        .iter()
        .fold((0, 0), |(c, r), &(pc, pr)| (c.max(pc), r.max(pr)));
    let (left, top) = (
        c0.saturating_sub(SHAPE_MARGIN_PX),
        r0.saturating_sub(SHAPE_MARGIN_PX),
    );
    let (width, height) = (
        c1 + SHAPE_MARGIN_PX + 1 - left,
        r1 + SHAPE_MARGIN_PX + 1 - top,
    );
    let mut mask = Mask::new(width, height);
    for &(c, r) in pixels {
        mask.set(c - left, r - top, true);
    }
    let origin = [
        frame.origin[0] + left as f64 * frame.pixel_size,
        frame.origin[1] - top as f64 * frame.pixel_size,
    ];
    (
        mask,
        Frame {
            origin,
            pixel_size: frame.pixel_size,
        },
    )
}

/// One mask holding every part's pixels where its offset puts them, and its frame.
fn paste(parts: &[ShapePart]) -> Result<(Mask, Frame), ShapeError> {
    let placed: Vec<(&Mask, [f64; 2], f64)> = parts
        .iter()
        .map(|part| match part.target.region() {
            Region::Mask { mask, frame } => {
                Ok((mask, part.to_whole(frame.origin), frame.pixel_size))
            }
            Region::Polyline { .. } => Err(ShapeError::InvalidInput(format!(
                "{}: a polyline cannot be a shape of a picture",
                part.target.name()
            ))),
        })
        .collect::<Result<_, _>>()?;
    let pixel = placed[0].2;
    let left = placed.iter().map(|p| p.1[0]).fold(f64::INFINITY, f64::min);
    let top = placed
        .iter()
        .map(|p| p.1[1])
        .fold(f64::NEG_INFINITY, f64::max);
    // Each part's first pixel on the whole grid; its offset was chosen to land on a pixel.
    let corners: Vec<(usize, usize)> = placed
        .iter()
        .map(|&(_, origin, size)| {
            let on_grid = |v: f64| v.round().max(0.0) as usize;
            debug_assert!((size - pixel).abs() <= 1e-9 * pixel, "one pixel size");
            (
                on_grid((origin[0] - left) / pixel),
                on_grid((top - origin[1]) / pixel),
            )
        })
        .collect();
    let width = placed
        .iter()
        .zip(&corners)
        .map(|(p, c)| c.0 + p.0.width())
        .max()
        .unwrap_or(0);
    let height = placed
        .iter()
        .zip(&corners)
        .map(|(p, c)| c.1 + p.0.height())
        .max()
        .unwrap_or(0);
    let mut whole = Mask::new(width, height);
    for ((mask, _, _), &(dc, dr)) in placed.iter().zip(&corners) {
        for (c, r) in mask.pixels() {
            whole.set(c + dc, r + dr, true);
        }
    }
    let frame = Frame {
        origin: [left, top],
        pixel_size: pixel,
    };
    Ok((whole, frame))
}
