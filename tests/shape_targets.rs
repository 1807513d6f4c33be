//! Loading targets: built-ins and every file format, and the centreline / chain path they give.
use std::path::Path;

use image::{GrayImage, ImageBuffer, Luma, Rgba, RgbaImage};
use softfold::shape::{builtin_names, turning_angles, CentrelineGraph, SourceKind, Target};

fn save_png(
    dir: &Path,
    name: &str,
    w: u32,
    h: u32,
    shape: impl Fn(u32, u32) -> bool,
    ink: u8,
    paper: u8,
) -> String {
    let img = GrayImage::from_fn(w, h, |x, y| Luma([if shape(x, y) { ink } else { paper }]));
    let path = dir.join(name);
    img.save(&path).unwrap();
    path.to_string_lossy().into_owned()
}

fn ring(x: u32, y: u32) -> bool {
    let r = ((x as f64 - 50.0).powi(2) + (y as f64 - 50.0).powi(2)).sqrt();
    (20.0..32.0).contains(&r)
}

/// Square-cornered L: stem x 20..32, y 10..80; foot x 20..70, y 68..80 (pixels, y down).
fn l_shape(x: u32, y: u32) -> bool {
    ((20..32).contains(&x) && (10..80).contains(&y))
        || ((20..70).contains(&x) && (68..80).contains(&y))
}

fn degrees(g: &CentrelineGraph) -> Vec<usize> {
    (0..g.nodes.len()).map(|v| g.degree(v)).collect()
}

#[test]
fn every_builtin_loads_and_letters_fold_from_at_most_16_cells() {
    let names = builtin_names();
    for needed in ["E", "P", "F", "L", "arc", "s-curve", "spiral"] {
        assert!(names.contains(&needed), "missing built-in {needed}");
    }
    for name in names {
        let t = Target::load(name).unwrap();
        assert_eq!(t.kind(), SourceKind::Builtin);
        assert!(
            !t.centreline_graph().edges.is_empty(),
            "{name} has no centreline"
        );
        // Built-ins are drawn with one cell pitch = stroke width = 10 units.
        let w = t.stroke_width().unwrap();
        assert!((w - 10.0).abs() < 0.75, "{name}: stroke width {w}");
        let cells = t.chain_points_pitch(10.0).unwrap();
        if ["E", "P", "F", "L"].contains(&name) {
            assert!(
                cells.len() <= 16 && cells.len() >= 6,
                "{name}: {} cells",
                cells.len()
            );
        }
    }
}

#[test]
fn ring_png_gives_a_closed_centreline() {
    let dir = tempfile::tempdir().unwrap();
    let path = save_png(dir.path(), "ring.png", 100, 100, ring, 0, 255);
    let t = Target::load(&path).unwrap();
    assert_eq!(t.kind(), SourceKind::Png);
    let g = t.centreline_graph();
    assert_eq!(g.edges.len(), 1);
    assert_eq!(
        g.edges[0].from, g.edges[0].to,
        "the ring's stroke is a loop"
    );
    let path = t.chain_path().unwrap();
    assert!(path.closed);
    assert!(path.retraced().is_empty());
    // Centreline radius ~26 pixels around (50.5, -50.5) in the y-up world frame.
    for p in &path.points {
        let r = ((p[0] - 50.5).powi(2) + (p[1] + 50.5).powi(2)).sqrt();
        assert!((r - 26.0).abs() < 2.0, "point {p:?} at radius {r}");
    }
    // Outline: the outer boundary counter-clockwise, the hole clockwise.
    let outline = t.outline();
    assert_eq!(outline.len(), 2);
    let area = |l: &Vec<[f64; 2]>| {
        (0..l.len())
            .map(|i| {
                let (a, b) = (l[i], l[(i + 1) % l.len()]);
                0.5 * (a[0] * b[1] - b[0] * a[1])
            })
            .sum::<f64>()
    };
    let mut areas: Vec<f64> = outline.iter().map(area).collect();
    areas.sort_by(f64::total_cmp);
    assert!(areas[0] < 0.0 && areas[1] > 0.0, "areas {areas:?}");
    assert!(
        (areas[1] + areas[0] - t_mask_area(&t)).abs() < 1.0,
        "{areas:?} vs {}",
        t_mask_area(&t)
    );
}

fn t_mask_area(t: &Target) -> f64 {
    match t.region() {
        softfold::shape::Region::Mask { mask, frame } => {
            mask.count() as f64 * frame.pixel_size.powi(2)
        }
        _ => unreachable!(),
    }
}

#[test]
fn light_l_on_dark_gives_one_open_branch_with_a_right_angle() {
    let dir = tempfile::tempdir().unwrap();
    // Reverse contrast: light shape on a dark background is detected too.
    let path = save_png(dir.path(), "l.png", 90, 90, l_shape, 240, 10);
    let t = Target::load(&path).unwrap();
    let g = t.centreline_graph();
    assert_eq!(
        g.edges.len(),
        1,
        "one branch, corner spur pruned: {:?}",
        degrees(g)
    );
    assert_ne!(g.edges[0].from, g.edges[0].to);
    let p = t.chain_path().unwrap();
    assert!(!p.closed && p.retraced().is_empty());
    let n = p.points.len();
    let k = n / 3;
    let dir_a = [
        p.points[k][0] - p.points[0][0],
        p.points[k][1] - p.points[0][1],
    ];
    let dir_b = [
        p.points[n - 1][0] - p.points[n - 1 - k][0],
        p.points[n - 1][1] - p.points[n - 1 - k][1],
    ];
    let turn = (dir_a[0] * dir_b[1] - dir_a[1] * dir_b[0])
        .atan2(dir_a[0] * dir_b[0] + dir_a[1] * dir_b[1]);
    // Starts at the top of the stem, goes down, then turns left (counter-clockwise) along the foot.
    assert!(
        (turn.to_degrees() - 90.0).abs() < 8.0,
        "corner {} deg",
        turn.to_degrees()
    );
    assert!(p.points[0][1] > p.points[n - 1][1]);
    // Same L, dark on light: same mask.
    let path2 = save_png(dir.path(), "l2.png", 90, 90, l_shape, 10, 240);
    let t2 = Target::load(&path2).unwrap();
    assert_eq!(t.region(), t2.region());
}

#[test]
fn e_has_three_arms_joined_by_a_spine_and_doubles_back_once() {
    let t = Target::load("E").unwrap();
    let g = t.centreline_graph();
    let deg = degrees(g);
    assert_eq!(g.edges.len(), 3, "degrees {deg:?}");
    assert_eq!(
        deg.iter().filter(|&&d| d == 3).count(),
        1,
        "one junction on the spine"
    );
    assert_eq!(deg.iter().filter(|&&d| d == 1).count(), 3, "three arm ends");
    let junction = g.nodes[deg.iter().position(|&d| d == 3).unwrap()];
    for (v, &d) in deg.iter().enumerate() {
        if d == 1 {
            assert!(
                g.nodes[v][0] > junction[0] + 10.0,
                "arm end {:?} right of the spine",
                g.nodes[v]
            );
        }
    }
    let path = t.chain_path().unwrap();
    assert_eq!(
        path.retraced().len(),
        1,
        "only the middle arm is walked twice"
    );
    assert_eq!(
        path.reversals.len(),
        1,
        "one hairpin at the middle arm's end"
    );
    // The doubled-back stroke is the middle arm: the shortest one.
    let retraced_edge = path.traversals.iter().find(|t| t.retrace).unwrap().edge;
    let shortest = (0..3)
        .min_by(|&a, &b| g.edges[a].length().total_cmp(&g.edges[b].length()))
        .unwrap();
    assert_eq!(retraced_edge, shortest);
    // Starts at the top arm's end (top left first).
    let top = g
        .nodes
        .iter()
        .map(|p| p[1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((path.points[0][1] - top).abs() < 1e-9);
    // Separated passes do not put cells on top of each other in the middle arm.
    let cells = t.chain_points_pitch(10.0).unwrap();
    for i in 0..cells.len() {
        for j in i + 2..cells.len() {
            let d =
                ((cells[i][0] - cells[j][0]).powi(2) + (cells[i][1] - cells[j][1]).powi(2)).sqrt();
            assert!(d > 5.0, "cells {i} and {j} only {d} apart");
        }
    }
}

#[test]
fn svg_transforms_viewbox_fills_and_strokes_are_honoured() {
    let dir = tempfile::tempdir().unwrap();
    let filled = dir.path().join("bar.svg");
    // viewBox scales by 10; the group translates by 2 user units.
    std::fs::write(
        &filled,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10" width="100" height="100">
             <g transform="translate(2,0)"><rect x="1" y="4" width="6" height="2" fill="red"/></g></svg>"#,
    )
    .unwrap();
    let t = Target::load(filled.to_str().unwrap()).unwrap();
    assert_eq!(t.kind(), SourceKind::Svg);
    let [[x0, y0], [x1, y1]] = t.bbox();
    for (got, want) in [(x0, 30.0), (x1, 90.0), (y0, -60.0), (y1, -40.0)] {
        assert!((got - want).abs() < 0.5, "bbox {:?}", t.bbox());
    }
    assert_eq!(t.to_source([30.0, -40.0]), [30.0, 40.0]);
    assert_eq!(t.from_source([30.0, 40.0]), [30.0, -40.0]);
    let stroked = dir.path().join("line.svg");
    std::fs::write(
        &stroked,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="40">
             <path d="M10 20 H90" stroke="black" stroke-width="8" stroke-linecap="round" fill="none"/></svg>"#,
    )
    .unwrap();
    let t = Target::load(stroked.to_str().unwrap()).unwrap();
    let g = t.centreline_graph();
    assert_eq!(g.edges.len(), 1);
    assert!(
        (g.total_length() - 80.0).abs() < 3.0,
        "length {}",
        g.total_length()
    );
    assert!((t.stroke_width().unwrap() - 8.0).abs() < 0.6);
}

#[test]
fn sixteen_bit_and_rgba_pngs_load() {
    let dir = tempfile::tempdir().unwrap();
    let grey16: ImageBuffer<Luma<u16>, Vec<u16>> = ImageBuffer::from_fn(100, 100, |x, y| {
        Luma([if ring(x, y) { 1000 } else { 60000 }])
    });
    let p16 = dir.path().join("ring16.png");
    grey16.save(&p16).unwrap();
    // Opaque shape on a transparent background: opacity decides.
    let rgba = RgbaImage::from_fn(100, 100, |x, y| {
        if ring(x, y) {
            Rgba([255, 255, 255, 255])
        } else {
            Rgba([0, 0, 0, 0])
        }
    });
    let pa = dir.path().join("ring_alpha.png");
    rgba.save(&pa).unwrap();
    let reference =
        Target::load(&save_png(dir.path(), "ring8.png", 100, 100, ring, 0, 255)).unwrap();
    for p in [p16, pa] {
        let t = Target::load(p.to_str().unwrap()).unwrap();
        assert_eq!(t.region(), reference.region(), "{}", p.display());
    }
}

#[test]
fn json_polyline_is_its_own_centreline() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("zig.json");
    std::fs::write(
        &path,
        r#"{"points": [[0, 0], [10, 0], [10, 10], [20, 10]], "closed": false}"#,
    )
    .unwrap();
    let t = Target::load(path.to_str().unwrap()).unwrap();
    assert_eq!(t.kind(), SourceKind::Polyline);
    let p = t.chain_path().unwrap();
    assert_eq!(
        p.points,
        vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [20.0, 10.0]]
    );
    let turns: Vec<f64> = turning_angles(&p.points, false)
        .iter()
        .map(|a| a.to_degrees())
        .collect();
    assert!((turns[0] - 90.0).abs() < 1e-9 && (turns[1] + 90.0).abs() < 1e-9);
    let (cells, pitch) = t.chain_points_n(4).unwrap();
    assert_eq!(cells.len(), 4);
    assert!((pitch - 10.0).abs() < 1e-9);
}

#[test]
fn loading_is_deterministic() {
    let a = Target::load("P").unwrap().chain_points_n(14).unwrap();
    let b = Target::load("P").unwrap().chain_points_n(14).unwrap();
    assert_eq!(a, b);
}
