//! `softfold design` on simple targets, as a user runs it: the design reaches its error bound,
//! writes every documented file and field, and re-simulates (`softfold simulate design.json`) to
//! the fold it reports.
//!
//! Each test runs one full design (search on the fold table, then full-simulation verification of
//! a few candidates); the verification folds are what takes the time.
use std::path::Path;
use std::process::Command;

use serde_json::Value;
use softfold::shape::{hausdorff_farthest, Target};

mod common;
use common::design;

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} should be a number, got {v}"))
}

fn points(v: &Value, what: &str) -> Vec<[f64; 2]> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what} should be an array"))
        .iter()
        .map(|p| [num(&p[0], what), num(&p[1], what)])
        .collect()
}

/// Distances between every pair of points: unchanged by any rotation, reflection and
/// translation, so it compares two copies of a chain given in different frames.
fn distance_matrix(p: &[[f64; 2]]) -> Vec<f64> {
    let mut d = Vec::new();
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            d.push(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt());
        }
    }
    d
}

/// Designs `target`, checks its verified error against the bounds, its files and fields, and
/// that it re-simulates to the fold it reports. Returns design.json.
fn design_and_check(target: &str, args: &[&str], max_hausdorff: f64, min_iou: f64) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("design");
    let (code, stderr) = design(target, &out, args);
    assert_eq!(code, 0, "design {target} failed: {stderr}");
    let d = read_json(&out.join("design.json"));
    let v = &d["verification"];
    let (h, iou) = (
        num(&v["hausdorff_pitch"], "hausdorff"),
        num(&v["iou"], "iou"),
    );
    eprintln!(
        "{target}: {} cells, Hausdorff {h:.3} pitch, IoU {iou:.3}, RMSD {:.3} pitch",
        d["cells"].as_array().map_or(0, Vec::len),
        num(&v["rmsd_pitch"], "rmsd")
    );
    assert!(
        h <= max_hausdorff,
        "{target}: verified Hausdorff {h:.3} pitch > {max_hausdorff}"
    );
    assert!(
        iou >= min_iou,
        "{target}: verified IoU {iou:.3} < {min_iou}"
    );
    // Within the tolerance, so no warning about the fit.
    assert!(
        !stderr.contains("poorly"),
        "{target}: unexpected warning: {stderr}"
    );

    check_files(&out);
    check_fields(&d, target);
    check_resimulation(&d, &out, dir.path());
    d
}

fn check_files(out: &Path) {
    let bytes = |name: &str| {
        std::fs::read(out.join(name)).unwrap_or_else(|e| panic!("{name} not written: {e}"))
    };
    let svg = String::from_utf8(bytes("overlay.svg")).unwrap();
    assert!(svg.contains("<svg"), "overlay.svg is not an SVG");
    assert!(
        bytes("overlay.png").starts_with(b"\x89PNG\r\n\x1a\n"),
        "overlay.png lacks the PNG signature"
    );
    assert!(
        bytes("fold.gif").starts_with(b"GIF89a") || bytes("fold.gif").starts_with(b"GIF87a"),
        "fold.gif lacks the GIF signature"
    );
    // No partial files left behind by the atomic writes.
    for entry in std::fs::read_dir(out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".partial"), "partial file {name} left");
    }
}

/// The reported Hausdorff distance, and where it is attained, follow from the reported centres.
fn check_hausdorff_farthest(v: &Value, target: &str, pitch: f64) {
    let shape = Target::load(target).unwrap();
    // The built-in targets are SVGs: their world frame is the source frame with y negated.
    let world = |p: &[f64; 2]| [p[0], -p[1]];
    let centres: Vec<[f64; 2]> = points(&v["centers_target"], "centers_target")
        .iter()
        .map(world)
        .collect();
    let (h, at) = hausdorff_farthest(&centres, &shape.centreline_polylines());
    let reported = num(&v["hausdorff_pitch"], "hausdorff");
    assert!(
        (h / pitch - reported).abs() < 1e-9,
        "{h} / {pitch} against {reported}"
    );
    let f = &v["hausdorff_farthest_target"];
    let far = world(&[num(&f[0], "farthest x"), num(&f[1], "farthest y")]);
    assert!(
        (far[0] - at[0]).hypot(far[1] - at[1]) < 1e-9,
        "{far:?} against {at:?}"
    );
}

fn check_fields(d: &Value, target: &str) {
    assert_eq!(d["softfold_design"], 1);
    assert_eq!(d["softfold_version"], env!("CARGO_PKG_VERSION"));
    assert!(d["seed"].is_u64(), "seed missing");
    assert!(d["parameters"].is_object(), "parameters missing");
    assert!(
        d["parameters"]["hausdorff_tolerance_pitch"].is_number(),
        "parameters lack the tolerance"
    );
    // The sequence in the SEQ.json schema: every cell exactly {type, softness}.
    let cells = d["cells"].as_array().expect("cells");
    assert!(cells.len() >= 3);
    for (i, c) in cells.iter().enumerate() {
        let obj = c.as_object().unwrap();
        let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, ["softness", "type"], "cell {i}: {c}");
        assert!(
            matches!(c["type"].as_str(), Some("A" | "B" | "C" | "D")),
            "cell {i} type {}",
            c["type"]
        );
        assert!(
            c["softness"].as_f64().is_some_and(|s| s > 0.0) || c["softness"].is_string(),
            "cell {i} softness {}",
            c["softness"]
        );
    }
    assert!(d["magnet_force_n"].as_f64().is_some_and(|f| f > 0.0));
    assert!(d["sim"].is_object());

    let t = &d["target"];
    assert_eq!(t["name"], target);
    assert!(num(&t["scale_target_per_m"], "scale") > 0.0);

    let v = &d["verification"];
    for key in [
        "cell_radius_target",
        "rmsd_pitch",
        "hausdorff_pitch",
        "iou",
        "entropy_bits",
    ] {
        assert!(v[key].is_number(), "verification.{key} missing: {v}");
    }
    assert_eq!(
        points(&v["centers_target"], "centers_target").len(),
        cells.len()
    );
    check_hausdorff_farthest(v, target, num(&t["pitch_target"], "pitch"));
    for key in ["rmsd_pitch", "hausdorff_pitch", "iou", "centers_target"] {
        assert!(!d["predicted"][key].is_null(), "predicted.{key} missing");
    }
    let fab = d["fabrication"].as_array().expect("fabrication");
    assert_eq!(fab.len(), cells.len());
    for (f, c) in fab.iter().zip(cells) {
        assert_eq!(f["type"], c["type"]);
        for key in ["poles", "preset", "ring"] {
            assert!(!f[key].is_null(), "fabrication lacks {key}: {f}");
        }
        assert!(f["ring"]["wall_thickness_mm"].as_f64().unwrap() > 0.0);
    }
    for key in [
        "plan_s",
        "search_s",
        "screening_s",
        "verification_s",
        "total_s",
    ] {
        assert!(d["timing"][key].is_number(), "timing.{key} missing");
    }
    let screening = &d["screening"];
    assert!(
        screening["model"]["membrane_bodies"].is_u64() && screening["reason"].is_string(),
        "screening model missing: {screening}"
    );
    // Every force tried is listed; the design's is the best screened one, or one within the tie
    // margin of it (the verification decides near-ties).
    let forces = d["magnet_forces_screened"]
        .as_array()
        .expect("magnet_forces_screened");
    let tried = d["parameters"]["magnet_forces_n"].as_array().unwrap();
    assert_eq!(forces.len(), tried.len());
    let screened = |f: &Value| f["misfit"].as_f64().unwrap_or(f64::INFINITY);
    let best = forces.iter().map(screened).fold(f64::INFINITY, f64::min);
    let tie = num(&d["parameters"]["force_tie_margin"], "force_tie_margin");
    assert!(
        forces.iter().any(
            |f| f["magnet_force_n"] == d["magnet_force_n"] && screened(f) <= best * (1.0 + tie)
        ),
        "{forces:?}"
    );
    // A force is screened when the fold table puts it within the margin of the best force.
    let table = |f: &Value| num(&f["table_misfit"], "table_misfit");
    let table_best = forces.iter().map(table).fold(f64::INFINITY, f64::min);
    let margin = num(
        &d["parameters"]["force_screen_margin"],
        "force_screen_margin",
    );
    for f in forces {
        let worth = table(f) <= table_best * (1.0 + margin);
        assert_eq!(f["screened"].as_bool(), Some(worth), "{f}");
        assert_eq!(f["misfit"].is_number(), worth, "{f}");
    }
    assert!(
        d.get("robustness").is_none_or(Value::is_null),
        "no robustness without --robustness"
    );
}

/// `softfold simulate design.json` folds the design's own sequence with its own simulation
/// parameters, and the simulator is deterministic, so it must reproduce the verification
/// exactly: the same number of steps and settled flag, and the same cell centres. The
/// re-simulation reports centres in simulation metres, the design in the target frame (scaled by
/// `target.scale_target_per_m`, then rigidly aligned onto the target and mapped to the source's
/// y-down frame: both rigid), so the centres are compared by their pairwise distances, which the
/// rigid maps preserve; the only difference left is floating-point rounding of the alignment.
fn check_resimulation(d: &Value, out: &Path, tmp: &Path) {
    let result = tmp.join("r.json");
    let status = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .arg("simulate")
        .arg(out.join("design.json"))
        .arg("--out")
        .arg(&result)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "simulate design.json failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let r = read_json(&result);
    let v = &d["verification"];
    assert_eq!(r["steps"], v["steps"], "re-simulation took other steps");
    assert_eq!(r["settled"], v["settled"]);
    let scale = num(&d["target"]["scale_target_per_m"], "scale");
    let sim: Vec<[f64; 2]> = points(&r["centers"], "centers")
        .iter()
        .map(|p| [p[0] * scale, p[1] * scale])
        .collect();
    let design = points(&v["centers_target"], "centers_target");
    assert_eq!(sim.len(), design.len());
    let (a, b) = (distance_matrix(&sim), distance_matrix(&design));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs() / y.max(1e-12))
        .fold(0.0, f64::max);
    eprintln!("re-simulated pairwise centre distances agree to {worst:.1e} (relative)");
    assert!(
        worst < 1e-6,
        "re-simulated centres differ from the design's: relative {worst:e}"
    );
}

// Bounds: the design tolerance (Hausdorff 0.75 pitch, `hausdorff_tolerance_pitch`) and an IoU
// floor, a little below what the designs get now (seed 0, built-in fold table, rapier
// verification), so that a real regression fails but re-tuning noise does not.

/// Measured: 8 cells with 1 N magnets, Hausdorff 0.60 pitch, IoU 0.62, RMSD 0.21 pitch (with
/// 2.5 N magnets only: 0.62 / 0.63). The arc needs about 19 degrees of turning per cell, which no
/// cell makes (a cell turns -8 to 9 degrees between opposite folds, and between like ones 49 to
/// 79 at 2.5 N, 41 to 67 at 1 N), so the chain approximates it by a polygon.
#[test]
fn arc_reaches_its_error_bound_and_resimulates() {
    design_and_check("arc", &[], 0.68, 0.55);
}

/// Measured at the defaults (16 cells allowed): 8 cells, Hausdorff 0.52 pitch, IoU 0.84 with seed
/// 0; seeds 1 and 2 give 0.56 / 0.78 and 0.56 / 0.72, so the IoU floor is the letter
/// target, 0.7 (and its Hausdorff target 0.75, tightened to 0.6).
#[test]
fn letter_l_reaches_its_error_bound_and_resimulates() {
    design_and_check("L", &[], 0.6, 0.7);
}
