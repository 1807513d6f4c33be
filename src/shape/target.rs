//! A target shape: where it came from, its region and its centreline.
use serde::{Deserialize, Serialize};

use super::builtin::EPFL_LETTERS;
use super::error::ShapeError;
use super::graph::CentrelineGraph;
use super::mask::{Frame, Mask, RowCounts};
use super::outline::trace_outline;
use super::parts::EPFL_NAME;
use super::path::{plan, ChainPath};
use super::raster::{pixels_region, ShapeCount};
use super::resample::{resample_chord, resample_n, trim_ends};
use super::source::Source;
use crate::numeric::fixed;

/// Fewest region pixels from which a centreline can be extracted.
const MIN_REGION_PIXELS: usize = 4;
/// Most cell centres a chain path is resampled into ([`Target::chain_points_pitch`],
/// [`Target::chain_points_n`]): many times the longest chain the simulator takes, few enough
/// that `softfold targets` stays fast and its output small.
pub const MAX_CHAIN_POINTS: usize = 4096;
/// Range of a polyline's extent (its bounding box's longer side), in its own units: inside it
/// the geometry (squared distances, areas) neither overflows nor underflows, so that the results
/// do not depend on the coordinates' scale; outside it the polyline is refused.
pub const POLYLINE_EXTENT_RANGE: (f64, f64) = (1e-100, 1e100);
/// Most points a polyline target may have: the design measures its region (the band a chain
/// covers along it) segment by segment, thousands of times, so its time grows with them (a
/// second or two of `design --predict-only` per 300 points on 2 cores).
pub const MAX_POLYLINE_POINTS: usize = 1000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    Builtin,
    Png,
    Svg,
    Polyline,
    Mask,
}

/// The JSON polyline target format: `{"points": [[x, y], ...], "closed": false}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolylineFile {
    pub points: Vec<[f64; 2]>,
    #[serde(default)]
    pub closed: bool,
}

impl PolylineFile {
    /// Parses the JSON polyline format: UTF-8 text, no key twice, no unknown field.
    pub fn parse(bytes: &[u8]) -> Result<PolylineFile, String> {
        let text = crate::input::utf8_text(bytes).map_err(|e| e.to_string())?;
        crate::input::check_unique_keys(text)
            .and_then(|()| serde_json::from_str(text))
            .map_err(|e| e.to_string())
    }
}

/// What a target covers: a raster region, or a polyline whose region is the band a chain of
/// cells covers along it (so it depends on the cell radius).
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    Mask { mask: Mask, frame: Frame },
    Polyline { points: Vec<[f64; 2]>, closed: bool },
}

#[derive(Clone, Debug)]
pub struct Target {
    name: String,
    kind: SourceKind,
    region: Region,
    graph: CentrelineGraph,
    /// [`Target::bbox`], kept: every IoU measurement needs it.
    bbox: [[f64; 2]; 2],
    /// A raster region's pixels counted along its rows, for fast IoU measurements.
    row_counts: Option<RowCounts>,
    /// The pitch a piece's chain is laid at (world units), so that the chains cut from one shape
    /// have cells of one size: [`Target::with_design_pitch`].
    design_pitch: Option<f64>,
}

impl Target {
    /// Loads a built-in target by name (see [`builtin_names`]) or a file by its extension:
    /// `.png`, `.svg` or `.json` (polyline).
    pub fn load(spec: &str) -> Result<Target, ShapeError> {
        if spec == EPFL_NAME {
            return Err(ShapeError::Disconnected {
                name: spec.to_string(),
                count: EPFL_LETTERS.len(),
            });
        }
        match Source::load(spec, ShapeCount::One)? {
            Source::Mask { kind, mask, frame } => Target::from_mask(spec, kind, mask, frame),
            Source::Polyline { points, closed } => Target::from_polyline(spec, points, closed),
        }
    }

    /// A target from a boolean image (`width` x `height`, row-major, row 0 at the top; true is
    /// the shape): the target of the image saved as a black-on-white PNG.
    pub fn from_pixels(
        name: &str,
        size: (usize, usize),
        pixels: &[bool],
    ) -> Result<Target, ShapeError> {
        let (mask, frame) = pixels_region(name, size, pixels, ShapeCount::One)?;
        Target::from_mask(name, SourceKind::Mask, mask, frame)
    }

    /// A target from a region mask (one 8-connected shape) placed by `frame`.
    pub fn from_mask(
        name: &str,
        kind: SourceKind,
        mask: Mask,
        frame: Frame,
    ) -> Result<Target, ShapeError> {
        match mask.components().len() {
            0 => {
                return Err(ShapeError::EmptyImage {
                    name: name.to_string(),
                })
            }
            1 => {}
            count => {
                return Err(ShapeError::Disconnected {
                    name: name.to_string(),
                    count,
                })
            }
        }
        if mask.count() < MIN_REGION_PIXELS {
            return Err(ShapeError::TooSmall {
                name: name.to_string(),
                detail: format!("{} pixels, need {MIN_REGION_PIXELS}", mask.count()),
            });
        }
        let graph = CentrelineGraph::from_region(&mask, &frame);
        Ok(Target::with_caches(
            name,
            kind,
            Region::Mask { mask, frame },
            graph,
        ))
    }

    /// A target from a polyline (its own centreline; points in world units, y up).
    pub fn from_polyline(
        name: &str,
        points: Vec<[f64; 2]>,
        closed: bool,
    ) -> Result<Target, ShapeError> {
        let bad = |detail: String| ShapeError::BadFormat {
            name: name.to_string(),
            format: "JSON polyline",
            detail,
        };
        let min = if closed { 3 } else { 2 };
        if points.len() < min {
            return Err(bad(format!(
                "needs at least {min} points, has {}",
                points.len()
            )));
        }
        if points.len() > MAX_POLYLINE_POINTS {
            return Err(ShapeError::OverLimit {
                name: name.to_string(),
                detail: format!(
                    "the polyline has {} points, more than the {MAX_POLYLINE_POINTS} a target may have: resample it more coarsely",
                    points.len()
                ),
            });
        }
        if points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad("coordinates must be finite numbers".into()));
        }
        let extent = polyline_extent(&points);
        let (smallest, largest) = POLYLINE_EXTENT_RANGE;
        if extent > 0.0 && !(smallest..=largest).contains(&extent) {
            let span = if extent.is_finite() {
                format!("{extent:e} units")
            } else {
                "more units than a floating-point number holds".into()
            };
            return Err(bad(format!(
                "the points span {span}, outside [{smallest:e}, {largest:e}]: rescale them"
            )));
        }
        let graph = CentrelineGraph::from_polyline(&points, closed);
        if graph.total_length() <= 0.0 {
            return Err(ShapeError::TooSmall {
                name: name.to_string(),
                detail: "all points coincide".into(),
            });
        }
        Ok(Target::with_caches(
            name,
            SourceKind::Polyline,
            Region::Polyline { points, closed },
            graph,
        ))
    }

    /// A target of a region and a centreline graph made elsewhere (several shapes' union, or a
    /// part of a shape along some of its strokes): neither connectivity nor size is checked.
    pub(crate) fn with_graph(
        name: &str,
        kind: SourceKind,
        region: Region,
        graph: CentrelineGraph,
    ) -> Target {
        Target::with_caches(name, kind, region, graph)
    }

    /// The target of these parts, with the bounding box and row counts every IoU measurement
    /// reads.
    fn with_caches(name: &str, kind: SourceKind, region: Region, graph: CentrelineGraph) -> Target {
        Target {
            name: name.to_string(),
            kind,
            bbox: region_bbox(&region),
            row_counts: match &region {
                Region::Mask { mask, .. } => Some(mask.row_counts()),
                Region::Polyline { .. } => None,
            },
            region,
            graph,
            design_pitch: None,
        }
    }

    /// This target to be laid at `pitch` (world units): the layouts of its design keep to
    /// that pitch, as the other chains of its shape do.
    pub fn with_design_pitch(self, pitch: f64) -> Target {
        Target {
            design_pitch: Some(pitch),
            ..self
        }
    }

    /// The pitch its layouts keep to, if it has one ([`Target::with_design_pitch`]).
    pub fn design_pitch(&self) -> Option<f64> {
        self.design_pitch
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn kind(&self) -> SourceKind {
        self.kind
    }

    pub fn region(&self) -> &Region {
        &self.region
    }

    pub fn centreline_graph(&self) -> &CentrelineGraph {
        &self.graph
    }

    /// The centreline's strokes as polylines (e.g. for [`super::hausdorff`]).
    pub fn centreline_polylines(&self) -> Vec<Vec<[f64; 2]>> {
        if self.graph.edges.is_empty() {
            return self.graph.nodes.iter().map(|&p| vec![p]).collect();
        }
        self.graph.edges.iter().map(|e| e.points.clone()).collect()
    }

    /// Typical stroke width of a raster target (world units): the median over centreline
    /// points of twice the distance to the background, less the pixel-centre offset. It is the
    /// natural cell pitch: a chain one cell wide fills such a stroke. None for polylines.
    pub fn stroke_width(&self) -> Option<f64> {
        let Region::Mask { mask, frame } = &self.region else {
            return None;
        };
        let mut widths: Vec<f64> = self
            .graph
            .edges
            .iter()
            .flat_map(|e| e.points.iter())
            .chain(&self.graph.nodes)
            .filter_map(|&p| {
                let (c, r) = frame.pixel_of(p);
                mask.get_signed(c, r).then(|| {
                    (2.0 * mask.distance_to_background(c as usize, r as usize) - 1.0)
                        * frame.pixel_size
                })
            })
            .collect();
        widths.sort_by(f64::total_cmp);
        widths.get(widths.len() / 2).copied()
    }

    /// Boundary loops of a raster target (outer counter-clockwise, holes clockwise); none for
    /// a polyline target, whose region depends on the cell radius.
    pub fn outline(&self) -> Vec<Vec<[f64; 2]>> {
        match &self.region {
            Region::Mask { mask, frame } => trace_outline(mask, frame),
            Region::Polyline { .. } => Vec::new(),
        }
    }

    /// Axis-aligned bounding box [[xmin, ymin], [xmax, ymax]] of the region (raster) or the
    /// polyline, world units.
    pub fn bbox(&self) -> [[f64; 2]; 2] {
        self.bbox
    }

    /// A raster region's pixels counted along its rows; `None` for a polyline.
    pub fn row_counts(&self) -> Option<&RowCounts> {
        self.row_counts.as_ref()
    }

    /// Maps a world point back to source coordinates: PNG pixels or SVG canvas units (x right,
    /// y down), or polyline units as given.
    pub fn to_source(&self, p: [f64; 2]) -> [f64; 2] {
        match self.kind {
            SourceKind::Polyline => p,
            _ => [p[0], -p[1]],
        }
    }

    /// Maps a point in source coordinates to the world frame: the inverse of
    /// [`Target::to_source`].
    pub fn from_source(&self, p: [f64; 2]) -> [f64; 2] {
        // Negating y is its own inverse.
        self.to_source(p)
    }

    /// The ordered path covering every stroke, doubling back where needed.
    pub fn chain_path(&self) -> Result<ChainPath, ShapeError> {
        // A polyline's graph has its first point as node 0: keep the direction it was given.
        let start = (self.kind == SourceKind::Polyline).then_some(0);
        plan(&self.graph, start, &self.name)
    }

    /// Cell centres one chord `pitch` apart along the chain path, passes along a doubled-back
    /// stroke moved half a pitch to either side of it; at most [`MAX_CHAIN_POINTS`].
    pub fn chain_points_pitch(&self, pitch: f64) -> Result<Vec<[f64; 2]>, ShapeError> {
        let path = self.chain_path()?.separate_retraces(0.5 * pitch);
        let length = path.length();
        if length <= 0.0 {
            return Err(self.single_point());
        }
        // Each chord spans at least `pitch` of arc, so this bounds the count before resampling.
        let most = length / pitch + 1.0;
        if most > MAX_CHAIN_POINTS as f64 {
            return Err(self.over_limit(format!(
                "pitch {pitch:?} would give up to {} cells along the {} long chain path, more than {MAX_CHAIN_POINTS}",
                fixed(most, 0),
                fixed(length, 3)
            )));
        }
        let points = resample_chord(&path.points, path.closed, pitch);
        if points.len() < 2 {
            return Err(self.too_small(format!(
                "centreline {} long, shorter than the pitch {pitch:?}",
                fixed(length, 3)
            )));
        }
        Ok(points)
    }

    /// Exactly `cells` centres with equal chords spanning the chain path; returns them and the
    /// pitch. The half-pitch separation of doubled-back passes uses the pitch estimated from
    /// the path length, refined once.
    pub fn chain_points_n(&self, cells: usize) -> Result<(Vec<[f64; 2]>, f64), ShapeError> {
        self.chain_points_n_trimmed(cells, [0.0, 0.0])
    }

    /// As [`Target::chain_points_n`], with the (open) chain path shortened at its start and end
    /// by `trim_pitches` times the untrimmed pitch, which moves every centre along the path: a
    /// corner then falls on a cell or between two. A closed path is never trimmed.
    pub fn chain_points_n_trimmed(
        &self,
        cells: usize,
        trim_pitches: [f64; 2],
    ) -> Result<(Vec<[f64; 2]>, f64), ShapeError> {
        if cells > MAX_CHAIN_POINTS {
            return Err(self.over_limit(format!(
                "{cells} cells asked for, more than {MAX_CHAIN_POINTS}"
            )));
        }
        let path = self.chain_path()?;
        if path.length() <= 0.0 {
            return Err(self.single_point());
        }
        let intervals = if path.closed {
            cells
        } else {
            cells.saturating_sub(1)
        }
        .max(1);
        let mut pitch = path.length() / intervals as f64;
        let trim = [trim_pitches[0] * pitch, trim_pitches[1] * pitch];
        let mut result = None;
        for _ in 0..2 {
            let separated = path.separate_retraces(0.5 * pitch);
            let points = if separated.closed {
                separated.points
            } else {
                trim_ends(&separated.points, trim[0], trim[1])
            };
            let (points, p) = resample_n(&points, separated.closed, cells)?;
            pitch = p;
            result = Some(points);
        }
        let frame_pixel = match &self.region {
            Region::Mask { frame, .. } => frame.pixel_size,
            Region::Polyline { .. } => 0.0,
        };
        if pitch < frame_pixel {
            return Err(self.too_small(format!(
                "{cells} cells would be {} apart, less than one pixel ({})",
                fixed(pitch, 3),
                fixed(frame_pixel, 3)
            )));
        }
        Ok((result.expect("two refinement rounds"), pitch))
    }

    /// A shape as wide as it is long (a square, a disc) thins to a single centreline point:
    /// there is no stroke for a chain to follow.
    fn single_point(&self) -> ShapeError {
        self.too_small(
            "its centreline is a single point: the shape is a blob as wide as it is long, with no stroke for a chain to follow".into(),
        )
    }

    fn over_limit(&self, detail: String) -> ShapeError {
        ShapeError::OverLimit {
            name: self.name.clone(),
            detail,
        }
    }

    fn too_small(&self, detail: String) -> ShapeError {
        ShapeError::TooSmall {
            name: self.name.clone(),
            detail,
        }
    }
}

/// The longer side of the points' bounding box (0 when they coincide); infinite when the
/// coordinates' differences overflow.
fn polyline_extent(points: &[[f64; 2]]) -> f64 {
    (0..2)
        .map(|axis| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[axis]), hi.max(p[axis]))
                });
            hi - lo
        })
        .fold(0.0, f64::max)
}

/// Axis-aligned bounding box of a region ([`Target::bbox`]).
fn region_bbox(region: &Region) -> [[f64; 2]; 2] {
    let points: Vec<[f64; 2]> = match region {
        Region::Mask { mask, frame } => {
            let h = 0.5 * frame.pixel_size;
            mask.pixels()
                .flat_map(|(c, r)| {
                    let p = frame.pixel_centre(c as f64, r as f64);
                    [[p[0] - h, p[1] - h], [p[0] + h, p[1] + h]]
                })
                .collect()
        }
        Region::Polyline { points, .. } => points.clone(),
    };
    points.iter().fold(
        [[f64::INFINITY; 2], [f64::NEG_INFINITY; 2]],
        |[lo, hi], p| {
            [
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            ]
        },
    )
}
