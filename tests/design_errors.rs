//! `softfold design` on targets it cannot design: impossible or bad targets give exit code 2, one
//! line naming the problem and no output; a target it can design only poorly still gives a
//! design, with a warning naming the error; a target drawn by hand (nobody tuned for it) designs
//! without manual steps.
use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::design;

/// The design of `target` is refused: exit code 2, one stderr line containing `expect`, and
/// no output directory.
fn assert_refused(target: &str, args: &[&str], expect: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (code, stderr) = design(target, &out, args);
    assert_eq!(code, 2, "exit code for {target}: stderr {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "one-line error expected for {target}, got {stderr:?}"
    );
    assert!(
        stderr.starts_with("error: ") && stderr.contains(expect),
        "{stderr:?} should name the problem ({expect:?})"
    );
    assert!(!out.exists(), "no output directory on error ({target})");
    // Nothing else written next to it either (e.g. a default out/<target>/).
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| !n.to_string_lossy().starts_with("input"))
        .collect();
    assert!(left.is_empty(), "files left after error: {left:?}");
}

fn input(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(format!("input-{name}"));
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn target_needing_more_cells_than_allowed_is_refused() {
    assert_refused("E", &["--cells", "6"], "more than the 6 allowed");
}

#[test]
fn bad_design_configurations_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let unknown = input(
        dir.path(),
        "unknown.json",
        br#"{"refine_rounds": 1, "bogus": 2}"#,
    );
    assert_refused(
        "L",
        &["--config", unknown.to_str().unwrap()],
        "unknown field `bogus`",
    );
    let range = input(dir.path(), "range.json", br#"{"scale_freedom": 1.5}"#);
    assert_refused("L", &["--config", range.to_str().unwrap()], "scale_freedom");
    assert_refused("L", &["--config", "no-such-config.json"], "cannot read");
}

#[test]
fn unknown_builtin_is_refused() {
    assert_refused("Q", &[], "unknown target `Q`");
}

#[test]
fn empty_image_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let white = image::GrayImage::from_pixel(64, 64, image::Luma([255]));
    let path = dir.path().join("input-white.png");
    white.save(&path).unwrap();
    assert_refused(path.to_str().unwrap(), &[], "image is empty");
}

#[test]
fn unreadable_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fake = input(dir.path(), "fake.png", b"this is not a PNG image\n");
    assert_refused(fake.to_str().unwrap(), &[], "not a valid PNG file");
    let missing = dir.path().join("input-missing.png");
    assert_refused(missing.to_str().unwrap(), &[], "cannot read");
    let bad_json = input(dir.path(), "bad.json", b"{\"points\": [[0, 0], [1");
    assert_refused(bad_json.to_str().unwrap(), &[], "not a valid JSON polyline");
}

/// A T: the chain can cover its three arms only by folding back on itself at the junction, and
/// no fold comes near 180 degrees (a cell turns at most about 65 degrees), so the fit is poor
/// (measured: 7 cells, Hausdorff 1.07 pitches against the 0.75 tolerance, IoU 0.30). A JSON
/// polyline zig-zag is no good here: a polyline has no stroke width, the search may then use
/// as few as `--cells` - 4 cells at a long pitch, and its Hausdorff distance in pitches stays
/// within the tolerance.
#[test]
fn poorly_designable_target_gives_a_design_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 45" width="60" height="45">
  <path fill="none" stroke="black" stroke-width="10" stroke-linecap="round" d="M5 10 H55 M30 10 V30"/>
</svg>
"#;
    let target = input(dir.path(), "T.svg", svg.as_bytes());
    let out = dir.path().join("out");
    let (code, stderr) = design(target.to_str().unwrap(), &out, &["--cells", "7"]);
    assert_eq!(code, 0, "a poor design is still a design: {stderr}");
    let warning = stderr
        .lines()
        .find(|l| l.starts_with("warning: ") && l.contains("poorly"))
        .unwrap_or_else(|| panic!("no warning about the fit in {stderr:?}"));
    let d: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    let h = d["verification"]["hausdorff_pitch"].as_f64().unwrap();
    let tolerance = d["parameters"]["hausdorff_tolerance_pitch"]
        .as_f64()
        .unwrap();
    eprintln!(
        "T: {} cells, Hausdorff {h:.3} pitch, IoU {}",
        d["cells"].as_array().unwrap().len(),
        d["verification"]["iou"]
    );
    assert!(h > tolerance);
    // The warning names the error, as reported in design.json.
    assert!(
        warning.contains(&format!("Hausdorff {h:.2}")),
        "{warning:?} should name Hausdorff {h:.2}"
    );
    let warnings = d["warnings"].as_array().unwrap();
    assert!(warnings
        .iter()
        .any(|w| w.as_str().unwrap().contains("poorly")));
    assert!(out.join("overlay.png").exists() && out.join("fold.gif").exists());
}

/// A letter C drawn here (a thick stroked arc, black on white), not one of the tuned built-ins.
#[test]
fn hand_drawn_letter_designs_without_manual_steps() {
    use tiny_skia::{Color, LineCap, Paint, PathBuilder, Pixmap, Stroke, Transform};
    let dir = tempfile::tempdir().unwrap();
    let (size, radius, width) = (160.0_f32, 40.0_f32, 20.0_f32);
    let mut pixmap = Pixmap::new(size as u32, size as u32).unwrap();
    pixmap.fill(Color::WHITE);
    let mut path = PathBuilder::new();
    // 240 degrees of arc, open to the right.
    let steps = 48;
    for k in 0..=steps {
        let a = (60.0 + 240.0 * k as f32 / steps as f32).to_radians();
        let (x, y) = (size / 2.0 + radius * a.cos(), size / 2.0 - radius * a.sin());
        if k == 0 {
            path.move_to(x, y);
        } else {
            path.line_to(x, y);
        }
    }
    let path = path.finish().unwrap();
    let mut paint = Paint::default();
    paint.set_color(Color::BLACK);
    paint.anti_alias = false;
    let stroke = Stroke {
        width,
        line_cap: LineCap::Round,
        ..Stroke::default()
    };
    pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    let png = dir.path().join("input-C.png");
    pixmap.save_png(&png).unwrap();

    let out = dir.path().join("out");
    let (code, stderr) = design(png.to_str().unwrap(), &out, &["--cells", "10"]);
    assert_eq!(code, 0, "design of a drawn C failed: {stderr}");
    let d: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    let v = &d["verification"];
    eprintln!(
        "drawn C: {} cells, Hausdorff {} pitch, IoU {}",
        d["cells"].as_array().unwrap().len(),
        v["hausdorff_pitch"],
        v["iou"]
    );
    assert!(d["cells"].as_array().unwrap().len() >= 3);
    assert!(out.join("overlay.png").exists() && out.join("fold.gif").exists());
}
