//! Hostile or odd inputs get a true diagnosis: the documented, printed and accepted numbers
//! agree, geometry does not depend on the coordinates' scale, and encodings, duplicate keys and
//! shapeless targets are named as such.
use crate::common;

use std::path::{Path, PathBuf};

use common::{refused, softfold_bounded};
use softfold::sim::cell::calibrated_softness_range;
use softfold::sim::{CellSpec, CellType, Softness};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn one_cell(softness: f64) -> CellSpec {
    common::specs(&[CellType::A], Softness::MetresPerNewton(softness)).remove(0)
}

/// The bounds an out-of-range softness error prints are the calibrated range exactly, and
/// both are accepted; the next numbers outward are not.
#[test]
fn the_printed_softness_range_is_the_accepted_one() {
    let dir = tempfile::tempdir().unwrap();
    let seq = write(
        dir.path(),
        "seq.json",
        br#"{"cells": [{"type": "A", "softness": 10.0}]}"#,
    );
    let line = refused(["simulate", s(&seq)], "outside the calibrated range [");
    let range = line
        .split_once("range [")
        .unwrap()
        .1
        .split_once(']')
        .unwrap()
        .0;
    let (lo, hi) = range.split_once(", ").unwrap();
    let printed: (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
    assert_eq!(printed, calibrated_softness_range(), "{line}");
    for bound in [printed.0, printed.1] {
        assert!(one_cell(bound).resolve(0).is_ok(), "{bound} refused");
    }
    for outside in [printed.0.next_down(), printed.1.next_up()] {
        assert!(one_cell(outside).resolve(0).is_err(), "{outside} accepted");
    }
    // The README documents the same numbers.
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    assert!(
        readme.contains(&format!("calibrated range [{lo}, {hi}]")),
        "README range"
    );
}

#[test]
fn duplicate_keys_are_refused_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = write(
        d,
        "seq.json",
        br#"{"cells": [{"type": "A", "type": "B", "softness": "mid"}]}"#,
    );
    refused(["simulate", s(&seq)], "duplicate key `type`");
    let nested = write(
        d,
        "nested.json",
        br#"{"cells": [{"type": "A", "softness": "mid"}], "sim": {"dt": 0.1, "dt": 0.2}}"#,
    );
    refused(["simulate", s(&nested)], "duplicate key `dt`");
    let design = write(
        d,
        "design.json",
        br#"{"softfold_design": 1, "softfold_design": 1, "cells": []}"#,
    );
    refused(["simulate", s(&design)], "duplicate key `softfold_design`");
    let polyline = write(
        d,
        "line.json",
        br#"{"points": [[0, 0], [9, 0]], "points": [[0, 0], [0, 9]]}"#,
    );
    refused(["targets", s(&polyline)], "duplicate key `points`");
    refused(["entropy", s(&polyline)], "duplicate key `points`");
    let result = write(
        d,
        "result.json",
        br#"{"centers": [[0, 0], [1, 0], [1, 1]], "centers": []}"#,
    );
    refused(["entropy", s(&result)], "duplicate key `centers`");
    let config = write(d, "config.json", br#"{"seed": 1, "seed": 2}"#);
    refused(
        [
            "design",
            "L",
            "--config",
            s(&config),
            "--out",
            s(&d.join("out")),
        ],
        "duplicate key `seed`",
    );
}

#[test]
fn encodings_other_than_utf8_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let json = r#"{"cells": [{"type": "A", "softness": "mid"}]}"#;
    let utf16 = |big_endian: bool, mark: bool| -> Vec<u8> {
        let units = mark
            .then_some(0xFEFF)
            .into_iter()
            .chain(json.encode_utf16());
        units
            .flat_map(|u| {
                if big_endian {
                    u.to_be_bytes()
                } else {
                    u.to_le_bytes()
                }
            })
            .collect()
    };
    let bom = [b"\xEF\xBB\xBF".as_slice(), json.as_bytes()].concat();
    for (name, bytes, message) in [
        ("bom.json", bom, "UTF-8 byte-order mark"),
        ("le.json", utf16(false, true), "UTF-16"),
        ("be.json", utf16(true, true), "UTF-16"),
        ("bare.json", utf16(false, false), "UTF-16 or UTF-32"),
        ("latin1.json", b"{\"cells\": [\xE9]}".to_vec(), "not UTF-8"),
    ] {
        let path = write(d, name, &bytes);
        let line = refused(["simulate", s(&path)], message);
        assert!(!line.contains("expected value"), "{line}");
    }
    let polyline = write(
        d,
        "line.json",
        &[
            b"\xEF\xBB\xBF".as_slice(),
            br#"{"points": [[0, 0], [9, 0]]}"#,
        ]
        .concat(),
    );
    refused(["targets", s(&polyline)], "UTF-8 byte-order mark");
    refused(["entropy", s(&polyline)], "UTF-8 byte-order mark");
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg"><rect width="9" height="2"/></svg>"#;
    let svg16: Vec<u8> = [0xFEFF]
        .into_iter()
        .chain(svg.encode_utf16())
        .flat_map(u16::to_le_bytes)
        .collect();
    refused(["targets", s(&write(d, "u16.svg", &svg16))], "UTF-16");
    // XML allows a UTF-8 byte-order mark, so an SVG may have one.
    let svg_bom = [b"\xEF\xBB\xBF".as_slice(), svg.as_bytes()].concat();
    let output = softfold_bounded(["targets", s(&write(d, "bom.svg", &svg_bom))]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
}

/// Turning angles and entropy of one L, drawn at every scale from 1e-300 to 1e308.
#[test]
fn geometry_does_not_depend_on_the_coordinates_scale() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let l = [[0.0, 2.0], [0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
    // The L moved by -shift along both axes, then scaled.
    let entropy_of = |scale: f64, shift: f64| -> serde_json::Value {
        let points: Vec<[f64; 2]> = l
            .iter()
            .map(|p| [(p[0] - shift) * scale, (p[1] - shift) * scale])
            .collect();
        let path = write(
            d,
            "l.json",
            serde_json::json!({ "points": points })
                .to_string()
                .as_bytes(),
        );
        let output = softfold_bounded(["entropy", s(&path), "--json"]);
        assert_eq!(
            output.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        serde_json::from_slice(&output.stdout).unwrap()
    };
    let unit = entropy_of(1.0, 0.0);
    for scale in [1e-300, 1e-30, 1e30, 8.5e307] {
        let scaled = entropy_of(scale, 0.0);
        assert_eq!(
            scaled["turning_angles_deg"], unit["turning_angles_deg"],
            "scale {scale}"
        );
        assert_eq!(
            scaled["entropy_bits"], unit["entropy_bits"],
            "scale {scale}"
        );
    }
    // Centred on the origin, spanning nearly all of f64 (the issue's +-1.7e308).
    let huge = entropy_of(1.7e308, 1.0);
    assert_eq!(huge["turning_angles_deg"], unit["turning_angles_deg"]);
    // As a target, a polyline outside the supported extent is refused, not given null lengths.
    let (smallest, largest) = softfold::shape::POLYLINE_EXTENT_RANGE;
    for scale in [smallest / 10.0, largest * 10.0] {
        let points: Vec<[f64; 2]> = l.iter().map(|p| [p[0] * scale, p[1] * scale]).collect();
        let path = write(
            d,
            "t.json",
            serde_json::json!({ "points": points })
                .to_string()
                .as_bytes(),
        );
        refused(["targets", s(&path)], "rescale them");
    }
    let huge = write(
        d,
        "huge.json",
        br#"{"points": [[-1.7e308, 1.7e308], [-1.7e308, -1.7e308], [1.7e308, -1.7e308]]}"#,
    );
    refused(
        ["targets", s(&huge)],
        "more units than a floating-point number holds",
    );
    // Inside it, the turning is the same at both ends of the range.
    for scale in [smallest, largest] {
        let points: Vec<[f64; 2]> = l
            .iter()
            .map(|p| [p[0] * scale / 2.0, p[1] * scale / 2.0])
            .collect();
        let path = write(
            d,
            "t.json",
            serde_json::json!({ "points": points })
                .to_string()
                .as_bytes(),
        );
        let output = softfold_bounded(["targets", s(&path), "--json"]);
        assert_eq!(
            output.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let description: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        let turns = &description["cells"]["turning_angles_deg"];
        assert_eq!(turns.as_array().unwrap().len(), 3, "scale {scale}: {turns}");
        assert!(
            (turns[1].as_f64().unwrap() - 90.0).abs() < 1e-9,
            "scale {scale}: {turns}"
        );
    }
}

#[test]
fn a_shape_without_a_stroke_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let square = image::GrayImage::from_fn(200, 200, |x, y| {
        image::Luma([if (50..150).contains(&x) && (50..150).contains(&y) {
            0
        } else {
            255
        }])
    });
    let path = dir.path().join("square.png");
    square.save(&path).unwrap();
    for command in ["targets", "design"] {
        let line = refused(
            [command, s(&path), "--out", s(&dir.path().join("out"))],
            "centreline is a single point",
        );
        assert!(!line.contains("-0"), "{line}");
    }
}

#[test]
fn out_of_range_parameters_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let config = write(d, "config.json", br#"{"hausdorff_tolerance_pitch": -0.5}"#);
    refused(
        [
            "design",
            "L",
            "--config",
            s(&config),
            "--out",
            s(&d.join("out")),
        ],
        "hausdorff_tolerance_pitch must be a non-negative number, got -0.5",
    );
    let polyline = write(d, "line.json", br#"{"points": [[0, 0], [1, 0], [1, 1], [2, 1], [2, 2], [3, 2], [3, 3], [4, 3], [4, 4], [5, 4], [5, 5]]}"#);
    let line = refused(
        ["entropy", s(&polyline), "--bins-deg", "1e-300"],
        "--bins-deg must be in [1e-6, 360]",
    );
    assert!(line.contains("got 1e-300"), "{line}");
}

/// A fold that blows up within its first step (a time step of 1000 s) is reported as unstable
/// on both backends; a position that overflowed the broad-phase grid once crashed the fast one.
#[test]
fn a_fold_that_blows_up_within_a_step_is_unstable_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let seq = write(
        dir.path(),
        "seq.json",
        br#"{"cells": [{"type": "A", "softness": "max_stiff"}, {"type": "B", "softness": "max_stiff"}],
             "sim": {"membrane_bodies": 16, "dt": 1000}}"#,
    );
    for backend in ["fast", "rapier"] {
        refused(
            ["simulate", s(&seq), "--backend", backend],
            "simulation unstable at step 1",
        );
    }
}
