//! Targets of several shapes and shapes cut into pieces (`softfold::shape::Shapes`,
//! `split_centreline`, `Target::split_along`): a picture of two shapes is two targets in its
//! frame, the built-in EPFL is the four letters as loaded on their own, one stroke width apart,
//! and a shape's pieces share its region out between them.
use std::path::{Path, PathBuf};

use image::{GrayImage, Luma};
use softfold::shape::{
    split_centreline, Region, Shapes, SplitRule, Target, EPFL_LETTER_GAP, EPFL_NAME,
};

/// A black-on-white PNG of `width` x `height` where `shape(x, y)` holds.
fn png(
    dir: &Path,
    name: &str,
    (width, height): (u32, u32),
    shape: impl Fn(u32, u32) -> bool,
) -> PathBuf {
    let img = GrayImage::from_fn(width, height, |x, y| {
        Luma([if shape(x, y) { 0 } else { 255 }])
    });
    let path = dir.join(name);
    img.save(&path).unwrap();
    path
}

fn pixels(target: &Target) -> usize {
    match target.region() {
        Region::Mask { mask, .. } => mask.count(),
        Region::Polyline { .. } => panic!("{} is a polyline", target.name()),
    }
}

/// Two bars: two shapes, left one first, in the picture's own coordinates; their union is the
/// whole target, and each is what it would be drawn alone.
#[test]
fn a_picture_of_two_shapes_is_two_targets() {
    let dir = tempfile::tempdir().unwrap();
    let right = |x: u32, y: u32| (70..90).contains(&x) && (10..110).contains(&y);
    let left = |x: u32, y: u32| (10..90).contains(&x) && (10..30).contains(&y);
    let lower = |x: u32, y: u32| right(x, y) && y > 40;
    let two = png(dir.path(), "two.png", (120, 140), |x, y| {
        left(x, y) || lower(x, y)
    });
    let shapes = Shapes::load(two.to_str().unwrap()).unwrap();
    assert_eq!(shapes.parts.len(), 2);
    let [a, b] = [&shapes.parts[0].target, &shapes.parts[1].target];
    assert!(a.name().ends_with("#1") && b.name().ends_with("#2"));
    assert!(a.bbox()[0][0] < b.bbox()[0][0], "left to right");
    assert_eq!(pixels(a) + pixels(b), pixels(&shapes.whole));
    let edges = |t: &Target| t.centreline_graph().edges.len();
    assert_eq!(edges(a) + edges(b), edges(&shapes.whole));
    // The lower bar alone, drawn in the same place: the same centreline, to rounding.
    let alone = png(dir.path(), "alone.png", (120, 140), lower);
    let alone = Target::load(alone.to_str().unwrap()).unwrap();
    let points = |t: &Target| -> Vec<[f64; 2]> {
        t.centreline_graph()
            .edges
            .iter()
            .flat_map(|e| e.points.clone())
            .collect()
    };
    let (p, q) = (points(&alone), points(b));
    assert_eq!(p.len(), q.len());
    for (p, q) in p.iter().zip(&q) {
        assert!(
            (p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9,
            "{p:?} {q:?}"
        );
    }
    assert!(
        Target::load(two.to_str().unwrap()).is_err(),
        "one chain path covers one shape"
    );
}

/// A target of one shape is the target `Target::load` loads, whatever the loader.
#[test]
fn one_shape_loads_as_before() {
    for name in ["L", "E", "tests/data/dejavu-sans-bold-Z.png"] {
        let shapes = Shapes::load(name).unwrap();
        let target = Target::load(name).unwrap();
        assert!(shapes.is_single());
        assert_eq!(shapes.whole.region(), target.region(), "{name}");
        assert_eq!(shapes.whole.centreline_graph(), target.centreline_graph());
    }
}

/// EPFL: the built-in letters, each in its own frame exactly as loaded alone, left to right on
/// one baseline, one stroke width apart (to a pixel of their raster).
#[test]
fn epfl_is_the_four_letters_one_stroke_width_apart() {
    let epfl = Shapes::load(EPFL_NAME).unwrap();
    let names: Vec<&str> = epfl.parts.iter().map(|p| p.target.name()).collect();
    assert_eq!(names, ["E", "P", "F", "L"]);
    let pixel = match epfl.whole.region() {
        Region::Mask { frame, .. } => frame.pixel_size,
        Region::Polyline { .. } => unreachable!(),
    };
    for (part, name) in epfl.parts.iter().zip(names) {
        let alone = Target::load(name).unwrap();
        assert_eq!(part.target.region(), alone.region());
        assert_eq!(part.target.centreline_graph(), alone.centreline_graph());
        assert_eq!(part.offset[1], 0.0, "one baseline");
    }
    for pair in epfl.parts.windows(2) {
        let right_edge = pair[0].target.bbox()[1][0] + pair[0].offset[0];
        let left_edge = pair[1].target.bbox()[0][0] + pair[1].offset[0];
        let gap = left_edge - right_edge;
        assert!((gap - EPFL_LETTER_GAP).abs() <= pixel, "gap {gap}");
    }
    let total: usize = epfl.parts.iter().map(|p| pixels(&p.target)).sum();
    assert_eq!(total, pixels(&epfl.whole));
    assert!(Target::load(EPFL_NAME).is_err());
}

/// A shape cut along pieces of its centreline shares its pixels out between them, every pixel to
/// one piece, each piece's nearest to it.
#[test]
fn pieces_share_the_region_out() {
    let t = Target::load("tests/data/dejavu-sans-bold-Z.png").unwrap();
    let width = t.stroke_width().unwrap();
    let rule = cut_at_sharp_corners(width);
    let pieces = split_centreline(t.centreline_graph(), 2, &rule).expect("the Z's corners cut it");
    let parts = t
        .split_along(pieces.iter().map(|p| p.graph.clone()).collect())
        .expect("every piece has pixels");
    assert_eq!(parts.len(), 2);
    assert_eq!(parts.iter().map(pixels).sum::<usize>(), pixels(&t));
    for (part, piece) in parts.iter().zip(&pieces) {
        assert_eq!(part.centreline_graph(), &piece.graph);
        assert!(
            pixels(part) > pixels(&t) / 5,
            "{} has a fair share",
            part.name()
        );
    }
}

/// Distance from `p` to the segment `a`-`b`.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// A stroke 20 pixels wide along the polyline `corners`, as a target.
fn stroke_target(dir: &Path, name: &str, corners: &[[f64; 2]]) -> Target {
    let path = png(dir, name, (300, 200), |x, y| {
        let p = [x as f64, y as f64];
        corners
            .windows(2)
            .any(|w| to_segment(p, w[0], w[1]) <= 10.0)
    });
    Target::load(path.to_str().unwrap()).unwrap()
}

/// A stroke with a 60 deg bend and no junction: a chain turns it, so it is one trail, but when
/// two chains are asked for it is cut at the bend, one arm ending a stroke width from the other;
/// a straight bar of the same length has no place to cut.
#[test]
fn a_bend_is_where_a_stroke_without_junctions_is_cut() {
    let dir = tempfile::tempdir().unwrap();
    let bend = [
        30.0 + 120.0 * 60f64.to_radians().cos(),
        40.0 + 120.0 * 60f64.to_radians().sin(),
    ];
    let bent = stroke_target(
        dir.path(),
        "bent.png",
        &[bend, [150.0, 40.0], [270.0, 40.0]],
    );
    let width = bent.stroke_width().unwrap();
    let rule = cut_at_sharp_corners(width);
    let one = split_centreline(bent.centreline_graph(), 1, &rule).expect("one chain");
    let whole = one[0].graph.total_length();
    let two = split_centreline(bent.centreline_graph(), 2, &rule).expect("cut at the bend");
    assert_eq!(two.len(), 2);
    let lengths: Vec<f64> = two.iter().map(|p| p.graph.total_length()).collect();
    assert!(two.iter().all(|p| !p.doubles_back));
    // The arms are equal: the longer keeps the bend, the shorter ends one width before it.
    assert!(
        (lengths[0] - 0.5 * whole).abs() < 0.5 * width,
        "{lengths:?} of {whole}"
    );
    assert!(
        (lengths[0] - lengths[1] - width).abs() < 0.5 * width,
        "{lengths:?} of {whole}"
    );
    let straight = stroke_target(dir.path(), "bar.png", &[[30.0, 100.0], [270.0, 100.0]]);
    let rule = cut_at_sharp_corners(straight.stroke_width().unwrap());
    assert!(split_centreline(straight.centreline_graph(), 2, &rule).is_none());
}

/// Cuts at corners sharper than 87 deg, for a stroke `width` wide, with no length limit in
/// practice.
fn cut_at_sharp_corners(width: f64) -> SplitRule {
    SplitRule {
        width,
        sharp_rad: 87f64.to_radians(),
        max_length: 100.0 * width,
    }
}
