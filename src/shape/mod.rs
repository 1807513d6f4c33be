//! Shapes: loading targets (built-in letters, PNG, SVG, JSON polylines), extracting their outline
//! and centreline, planning the chain path that covers the centreline, resampling it one cell
//! pitch apart, and measuring shapes (turning angles, curvature entropy, shape error).
//!
//! Coordinates: every target lives in a y-up world frame (x right, y up) so that a positive
//! turning angle is a counter-clockwise (left) turn as seen on screen, whatever the source.
//! PNG and SVG sources are y-down; their world coordinates are the source coordinates with y
//! negated (PNG: original image pixels; SVG: canvas units after `viewBox` and transforms), and
//! [`Target::to_source`] maps a world point back ([`Target::from_source`] the other way). JSON polylines are taken as given.
mod builtin;
mod complexity;
mod coverage;
mod entropy;
mod error;
mod graph;
mod mask;
mod metrics;
mod outline;
mod parts;
mod path;
mod pieces;
mod raster;
mod resample;
mod skeleton;
mod source;
mod target;
mod trails;

pub use builtin::{
    builtin_listing, builtin_listing_names, builtin_names, builtin_svg, BUILTIN_SHAPES,
    BUILTIN_TARGETS,
};
pub use complexity::{max_entropy_curves, uniform_distinct_angles, ComplexityPoint};
pub use coverage::{disc_coverage, iou_discs, membrane_iou, DiscCoverage};
pub use entropy::{curvature_entropy, turning_angles, Entropy, MIN_BIN_WIDTH_DEG};
pub use error::ShapeError;
pub use graph::{CentrelineGraph, GraphEdge};
pub use mask::{Frame, Mask, RowCounts};
pub(crate) use metrics::centroid;
pub use metrics::{
    hausdorff, hausdorff_farthest, kabsch, kabsch_align, procrustes_rmsd, similarity_align,
    RigidMotion,
};
pub use parts::{ShapePart, Shapes, EPFL_LETTER_GAP, EPFL_NAME};
pub use path::{ChainPath, Traversal};
pub use raster::{MAX_PNG_PIXELS, MAX_SVG_DEPTH, MAX_SVG_ELEMENTS};
pub use resample::{path_length, resample_chord, resample_n, trim_ends};
pub use target::{
    PolylineFile, Region, SourceKind, Target, MAX_CHAIN_POINTS, MAX_POLYLINE_POINTS,
    POLYLINE_EXTENT_RANGE,
};
pub use trails::{split_centreline, Piece, SplitRule, SHORT_PIECE_WIDTHS, TRAIL_END_GAP_WIDTHS};
