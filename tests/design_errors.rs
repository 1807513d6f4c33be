//! `softfold design` on targets it cannot design: impossible or bad targets give exit code 2, one
//! line naming the problem and no output; a target it can design only poorly still gives a
//! design, with a warning naming the error; a letter rendered from a font (nobody tuned for it)
//! designs without manual steps.
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::common;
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
    let force = input(
        dir.path(),
        "force.json",
        br#"{"magnet_forces_n": [1.5, 1.7]}"#,
    );
    assert_refused(
        "L",
        &["--config", force.to_str().unwrap()],
        "magnet force 1.7 N is not one of the fold table's (0.45, 0.5, 0.55, 1.35, 1.5, 1.65, 2.7, 3.0, 3.3 N)",
    );
    let none = input(dir.path(), "none.json", br#"{"magnet_forces_n": []}"#);
    assert_refused(
        "L",
        &["--config", none.to_str().unwrap()],
        "magnet_forces_n",
    );
    let twice = input(
        dir.path(),
        "twice.json",
        br#"{"fallback_magnet_forces_n": [1.5]}"#,
    );
    assert_refused(
        "L",
        &["--config", twice.to_str().unwrap()],
        "magnet_forces_n and fallback_magnet_forces_n must not repeat a force",
    );
    assert_refused("L", &["--config", "no-such-config.json"], "cannot read");
    // The fabrication spread is checked field by field, and its unknown fields refused.
    for (name, config, expect) in [
        (
            "spread.json",
            &br#"{"spread": {"softness_rel": 1.5}}"#[..],
            "spread: softness_rel must be a fraction in [0, 1), got 1.5",
        ),
        (
            "damping.json",
            br#"{"spread": {"drag_rate_per_s": [0.2, 0.1]}}"#,
            "drag_rate_per_s must be a range [low, high]",
        ),
        (
            "field.json",
            br#"{"spread": {"softness": 0.1}}"#,
            "unknown field `softness`",
        ),
    ] {
        let path = input(dir.path(), name, config);
        assert_refused("L", &["--config", path.to_str().unwrap()], expect);
    }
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
/// no fold comes near 180 degrees (a cell turns at most about 82 degrees), so the fit is poor
/// (measured: 7 cells, Hausdorff 0.75 pitch, just within its tolerance once placed, and IoU 0.58
/// against 0.70); even its layouts, folded exactly, miss the tolerances, and the design says so. A JSON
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
    let d: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    let h = d["verification"]["hausdorff_pitch"].as_f64().unwrap();
    let iou = d["verification"]["iou"].as_f64().unwrap();
    let tolerance = d["parameters"]["hausdorff_tolerance_pitch"]
        .as_f64()
        .unwrap();
    let iou_tolerance = d["parameters"]["iou_tolerance"].as_f64().unwrap();
    eprintln!(
        "T: {} cells, Hausdorff {h:.3} pitch, IoU {iou:.3}",
        d["cells"].as_array().unwrap().len(),
    );
    assert!(h > tolerance || iou < iou_tolerance, "{h} / {iou}");
    // Each tolerance missed has its warning, naming the error as reported in design.json, on
    // stderr and in design.json.
    let warnings = d["warnings"].as_array().unwrap();
    let missed = [
        (h > tolerance, "poorly", format!("Hausdorff {h:.3}")),
        (iou < iou_tolerance, "only partly", format!("IoU {iou:.3}")),
    ];
    for (_, words, value) in missed.iter().filter(|(missed, ..)| *missed) {
        let warning = stderr
            .lines()
            .find(|l| l.starts_with("warning: ") && l.contains(words))
            .unwrap_or_else(|| panic!("no warning {words:?} in {stderr:?}"));
        assert!(warning.contains(value), "{warning:?} should name {value}");
    }
    // design.json's warning of the tolerance it missed first, with the number it missed by.
    let (kind, field, value) = if h > tolerance {
        ("hausdorff_beyond_tolerance", "hausdorff_pitch", h)
    } else {
        ("iou_below_tolerance", "iou", iou)
    };
    let warning = warnings
        .iter()
        .find(|w| w["kind"] == kind)
        .unwrap_or_else(|| panic!("no {kind} in {warnings:?}"));
    assert_eq!(warning[field].as_f64(), Some(value), "{warning}");
    // Not even the best layout, folded exactly, meets the tolerances (measured: IoU 0.67 and
    // Hausdorff 0.74 pitch at 7 cells, the stem walked out and back), and a warning says so.
    let best = &d["best_layout_ceiling"];
    let best_iou = best["iou"].as_f64().unwrap();
    assert!(
        best_iou < iou_tolerance || best["hausdorff_pitch"].as_f64().unwrap() > tolerance,
        "{best}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w["kind"] == "layout_ceiling" && w["best"]["iou"].as_f64() == Some(best_iou)),
        "{warnings:?}"
    );
    assert!(
        stderr
            .lines()
            .any(|l| l.starts_with("warning: no layout of")
                && l.contains(&format!("IoU {best_iou:.3}"))),
        "{stderr}"
    );
    assert!(out.join("overlay.png").exists() && out.join("fold.gif").exists());
}

/// The letter C of DejaVu Sans Bold, rendered black on white at 360 pt into a 320 x 420 pixel
/// PNG (`tests/data/dejavu-sans-bold-C.png`, by Pillow's `ImageDraw.text`, thresholded at 50 %):
/// nobody tuned softfold for it. Its arc asks about 27 deg of turning of every cell, the least a
/// like-folding cell gives at 1.5 N (31 to 82 deg), so the design takes the weaker 0.5 N magnets
/// (25 to 70 deg). Measured: 9 cells at 0.5 N, Hausdorff 0.52 pitch, IoU 0.70.
#[test]
fn letter_rendered_from_a_font_designs_without_manual_steps() {
    let png = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dejavu-sans-bold-C.png");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (code, stderr) = design(png.to_str().unwrap(), &out, &[]);
    assert_eq!(code, 0, "design of the font's C failed: {stderr}");
    let d: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    let v = &d["verification"];
    let (h, iou) = (
        v["hausdorff_pitch"].as_f64().unwrap(),
        v["iou"].as_f64().unwrap(),
    );
    eprintln!(
        "font C: {} cells at {} N, Hausdorff {h:.3} pitch, IoU {iou:.3}",
        d["cells"].as_array().unwrap().len(),
        d["magnet_force_n"]
    );
    assert_eq!(
        d["magnet_force_n"].as_f64(),
        Some(softfold::design::LOW_MAGNET_FORCE_N),
        "gentle curves want weak magnets"
    );
    assert!(h <= 0.6 && iou >= 0.65, "Hausdorff {h:.3}, IoU {iou:.3}");
    assert!(out.join("overlay.png").exists() && out.join("fold.gif").exists());
}
