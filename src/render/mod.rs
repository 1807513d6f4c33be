//! Pictures of folded chains: SVG (vector), PNG and an animated GIF of the fold.
//!
//! A [`Picture`] is a list of primitives in world coordinates (y up); both the SVG writer and the
//! raster writer draw the same list, so the two always show the same thing.
mod chain;
mod digits;
pub mod figure;
pub mod plot;
mod raster;
mod svg;

pub use chain::{add_chain, add_chain_filled, animate, chain_picture, fold_animation};
pub use digits::add_number;
pub use raster::{encode_gif, encode_png, rasterize};
pub use svg::to_svg;

/// Errors of picture making; one line each.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("cannot make a {width}x{height} image")]
    Size { width: u32, height: u32 },
    #[error("cannot encode the picture: {0}")]
    Encode(String),
}

/// An RGB colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub u8, pub u8, pub u8);

pub const NORTH_RED: Rgb = Rgb(214, 39, 40);
pub const SOUTH_BLUE: Rgb = Rgb(31, 119, 180);
pub const MEMBRANE_GREY: Rgb = Rgb(90, 90, 90);
pub const CELL_FILL: Rgb = Rgb(236, 236, 228);
pub const SOFTNESS_DOT: Rgb = Rgb(255, 255, 255);
pub const TARGET_FILL: Rgb = Rgb(255, 214, 153);
pub const PATH_GREEN: Rgb = Rgb(44, 160, 44);
/// Marks where a design's Hausdorff distance is attained.
pub const HAUSDORFF_VIOLET: Rgb = Rgb(128, 0, 160);
/// Rings a design's cells that are asked to turn beyond what their folds reach.
pub const BEYOND_RANGE_ORANGE: Rgb = Rgb(230, 85, 13);
/// Crosses the point of a target that a designed chain leaves farthest uncovered.
pub const UNCOVERED_BLACK: Rgb = Rgb(20, 20, 20);
/// The colours of the chains of an assembly, in turn (a tenth chain takes the first again).
pub const CHAIN_COLOURS: [Rgb; 9] = [
    Rgb(158, 202, 225),
    Rgb(161, 217, 155),
    Rgb(218, 170, 230),
    Rgb(141, 211, 199),
    Rgb(255, 255, 179),
    Rgb(190, 186, 218),
    Rgb(251, 154, 153),
    Rgb(179, 222, 105),
    Rgb(252, 205, 229),
];
/// The strong counterpart of each of [`CHAIN_COLOURS`]: numbers, paths and first cells.
pub const CHAIN_INKS: [Rgb; 9] = [
    Rgb(33, 113, 181),
    Rgb(35, 139, 69),
    Rgb(122, 1, 119),
    Rgb(1, 108, 89),
    Rgb(140, 110, 0),
    Rgb(84, 39, 143),
    Rgb(203, 24, 29),
    Rgb(77, 146, 33),
    Rgb(197, 27, 125),
];
/// Dots the cell centres of a design's simulated fabricated copies: each cell's cloud.
pub const COPY_CLOUD_TEAL: Rgb = Rgb(0, 128, 128);

/// One thing to draw, in world coordinates (y up).
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// A closed filled polygon with an outline.
    Polygon {
        points: Vec<[f64; 2]>,
        fill: Rgb,
        stroke: Rgb,
        stroke_width: f64,
    },
    /// An open polyline.
    Polyline {
        points: Vec<[f64; 2]>,
        stroke: Rgb,
        stroke_width: f64,
    },
    /// A filled region bounded by closed loops (holes by the even-odd rule), no outline.
    Region {
        loops: Vec<Vec<[f64; 2]>>,
        fill: Rgb,
    },
    /// A filled disc with an optional outline.
    Disc {
        centre: [f64; 2],
        radius: f64,
        fill: Rgb,
        stroke: Option<Rgb>,
    },
}

/// Primitives and the world rectangle they are framed in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Picture {
    pub primitives: Vec<Primitive>,
}

/// World-space bounds (min x, min y, max x, max y).
pub type Bounds = [f64; 4];

impl Picture {
    pub fn push(&mut self, p: Primitive) {
        self.primitives.push(p);
    }

    /// The smallest rectangle holding every primitive, grown by `margin` on each side.
    pub fn bounds(&self, margin: f64) -> Bounds {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut grow = |p: [f64; 2], r: f64| {
            b = [
                b[0].min(p[0] - r),
                b[1].min(p[1] - r),
                b[2].max(p[0] + r),
                b[3].max(p[1] + r),
            ];
        };
        for prim in &self.primitives {
            match prim {
                Primitive::Polygon { points, .. } | Primitive::Polyline { points, .. } => {
                    points.iter().for_each(|p| grow(*p, 0.0))
                }
                Primitive::Region { loops, .. } => {
                    loops.iter().flatten().for_each(|p| grow(*p, 0.0))
                }
                Primitive::Disc { centre, radius, .. } => grow(*centre, *radius),
            }
        }
        if !b[0].is_finite() {
            return [0.0, 0.0, 1.0, 1.0];
        }
        [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin]
    }
}

/// Union of two bounds.
pub fn union_bounds(a: Bounds, b: Bounds) -> Bounds {
    [
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[2].max(b[2]),
        a[3].max(b[3]),
    ]
}
