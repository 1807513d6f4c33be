//! Curvature entropy (paper Supp. 3, Eq. 9-11) from turning angles, library and CLI.
use std::path::Path;
use std::process::Command;

use softfold::shape::curvature_entropy;

const W: f64 = 0.1;

#[test]
fn equal_angles_have_zero_entropy() {
    let h = curvature_entropy(&[0.7; 12], W);
    assert_eq!(h.bits, 0.0);
    assert_eq!(h.samples, 12);
    assert_eq!(h.bins.len(), 1);
    assert_eq!(curvature_entropy(&[], W).bits, 0.0);
}

#[test]
fn n_distinct_angles_give_log2_n() {
    for n in 1..=16 {
        let angles: Vec<f64> = (0..n).map(|i| i as f64 * 3.0 * W - 1.0).collect();
        let h = curvature_entropy(&angles, W);
        assert!(
            (h.bits - (n as f64).log2()).abs() < 1e-12,
            "n = {n}: {}",
            h.bits
        );
        assert!((h.nats - (n as f64).ln()).abs() < 1e-12);
    }
    // Two values, one three times as frequent: H = 2 - 3/4 log2 3.
    let h = curvature_entropy(&[0.0, 0.0, 0.0, 1.0], W);
    assert!((h.bits - (2.0 - 0.75 * 3f64.log2())).abs() < 1e-12);
}

#[test]
fn bins_are_centred_on_multiples_of_the_width() {
    // Sign noise around straight stays in one bin; half a width away starts the next.
    let h = curvature_entropy(&[-0.49 * W, 0.0, 0.49 * W], W);
    assert_eq!(h.bins, vec![(0, 3)]);
    let h = curvature_entropy(&[0.51 * W, -0.51 * W], W);
    assert_eq!(h.bins, vec![(-1, 1), (1, 1)]);
}

fn softfold(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .output()
        .unwrap()
}

fn json_of(path: &Path) -> serde_json::Value {
    let out = softfold(&["entropy", path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn cli_reads_results_designs_and_polylines_alike() {
    let dir = tempfile::tempdir().unwrap();
    let pts = "[[0,0],[1,0],[2,1],[2,2],[1,3],[0,3],[0,4]]";
    let files = [
        ("poly.json", format!(r#"{{"points": {pts}}}"#)),
        (
            "result.json",
            format!(r#"{{"centers": {pts}, "other": 1}}"#),
        ),
        (
            "design.json",
            format!(r#"{{"verification": {{"centers_target": {pts}}}}}"#),
        ),
    ];
    let mut reports = Vec::new();
    for (name, text) in &files {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        reports.push(json_of(&path));
    }
    for r in &reports {
        for key in [
            "entropy_bits",
            "entropy_nats",
            "turning_angles_deg",
            "bin_width_deg",
        ] {
            assert!(r.get(key).is_some(), "missing {key}");
        }
        assert_eq!(r["entropy_bits"], reports[0]["entropy_bits"]);
        assert_eq!(r["turning_angles_deg"].as_array().unwrap().len(), 5);
        assert_eq!(r["by_bin_width"].as_array().unwrap().len(), 3);
    }
    // Turns 45, 45, 45, 45, -90: two bins, p = 4/5 and 1/5.
    let want = -(0.8f64 * 0.8f64.log2() + 0.2 * 0.2f64.log2());
    assert!((reports[0]["entropy_bits"].as_f64().unwrap() - want).abs() < 1e-12);
}

#[test]
fn cli_rejects_unknown_json_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [
        ("other.json", r#"{"cells": []}"#),
        ("extra.json", r#"{"points": [[0,0]], "x": 1}"#),
        ("bad.json", "nope"),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let out = softfold(&["entropy", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(name), "{err}");
    }
}
