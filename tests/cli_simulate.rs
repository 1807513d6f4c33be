//! `softfold simulate` as a user runs it: bad input gives exit code 2, one line naming the
//! problem, and no result file; good input gives a result with the documented fields.
use std::path::Path;
use std::process::Command;

fn simulate(seq_json: Option<&str>, dir: &Path, extra: &[&str]) -> (i32, String) {
    let seq = dir.join("seq.json");
    if let Some(text) = seq_json {
        std::fs::write(&seq, text).unwrap();
    }
    let out = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .arg("simulate")
        .arg(&seq)
        .arg("--out")
        .arg(dir.join("result.json"))
        .arg("--png")
        .arg(dir.join("pic.png"))
        .args(extra)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_rejected(seq_json: Option<&str>, expect_in_message: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (code, stderr) = simulate(seq_json, dir.path(), &[]);
    assert_eq!(code, 2, "exit code for {seq_json:?}: stderr {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "one-line error expected, got {stderr:?}"
    );
    assert!(
        stderr.contains(expect_in_message),
        "{stderr:?} should mention {expect_in_message:?}"
    );
    assert!(
        !dir.path().join("result.json").exists(),
        "no result file on error"
    );
    assert!(!dir.path().join("pic.png").exists(), "no picture on error");
}

#[test]
fn missing_file_is_rejected() {
    assert_rejected(None, "cannot read");
}

#[test]
fn malformed_json_is_rejected() {
    assert_rejected(Some("{\"cells\": [ {\"type\": \"A\""), "EOF");
}

#[test]
fn unknown_field_is_rejected() {
    assert_rejected(
        Some(r#"{"cells": [{"type": "A", "softness": "mid", "colour": "red"}]}"#),
        "unknown field `colour`",
    );
    assert_rejected(
        Some(r#"{"cells": [{"type": "A", "softness": "mid"}], "sim": {"time_step": 1}}"#),
        "unknown field `time_step`",
    );
}

#[test]
fn unknown_type_letter_is_rejected() {
    assert_rejected(
        Some(r#"{"cells": [{"type": "E", "softness": "mid"}]}"#),
        "unknown variant `E`",
    );
}

#[test]
fn bad_softness_is_rejected() {
    assert_rejected(
        Some(r#"{"cells": [{"type": "A", "softness": -0.01}]}"#),
        "softness must be a positive number",
    );
    assert_rejected(
        Some(r#"{"cells": [{"type": "A", "softness": "NaN"}]}"#),
        "unknown softness preset",
    );
    assert_rejected(
        Some(r#"{"cells": [{"type": "A", "softness": 1e999}]}"#),
        "out of range",
    );
    assert_rejected(
        Some(r#"{"cells": [{"type": "A", "pressure_constant": 0}]}"#),
        "pressure_constant must be a positive",
    );
}

#[test]
fn zero_cells_are_rejected() {
    assert_rejected(Some(r#"{"cells": []}"#), "no cells");
}

#[test]
fn bad_membrane_resolution_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stderr) = simulate(
        Some(r#"{"cells": [{"type": "A", "softness": "mid"}]}"#),
        dir.path(),
        &["--membrane-bodies", "30"],
    );
    assert_eq!(code, 2);
    assert!(
        stderr.contains("membrane_bodies must be a multiple of 4"),
        "{stderr}"
    );
    assert!(!dir.path().join("result.json").exists());
}

#[test]
fn a_good_sequence_writes_the_documented_result() {
    let dir = tempfile::tempdir().unwrap();
    let seq = r#"{"cells": [{"type": "A", "softness": "soft"}, {"type": "A", "softness": "mid"}, {"type": "A", "softness": "stiff"}],
                  "magnet_force_n": 1.5}"#;
    let (code, stderr) = simulate(
        Some(seq),
        dir.path(),
        &["--steps", "600", "--membrane-bodies", "48"],
    );
    assert_eq!(code, 0, "{stderr}");
    let result: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("result.json")).unwrap()).unwrap();
    assert_eq!(result["centers"].as_array().unwrap().len(), 3);
    assert_eq!(result["contact_fraction"].as_array().unwrap().len(), 2);
    assert_eq!(result["alpha_deg"].as_array().unwrap().len(), 1);
    assert_eq!(result["area_ratio"].as_array().unwrap().len(), 3);
    assert_eq!(result["steps"], 800);
    assert_eq!(result["sequence"]["sim"]["membrane_bodies"], 48);
    assert!(result["settled"].is_boolean() && result["wall_s"].is_number());
    assert_eq!(result["softfold_version"], env!("CARGO_PKG_VERSION"));
    let alpha = result["alpha_deg"][0].as_f64().unwrap();
    assert!(
        alpha > 60.0 && alpha < 175.0,
        "three cells folding the same way bend: alpha {alpha}"
    );
    let png = std::fs::read(dir.path().join("pic.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn an_unstable_stiff_chain_is_rerun_with_more_substeps_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    // 23100 N, seven times the stiffest preset: rapier's explicit pressure goes unstable within a
    // few steps at 2 substeps.
    let seq = r#"{"cells": [{"type": "A", "pressure_constant": 23100}, {"type": "B", "pressure_constant": 23100}]}"#;
    let (code, stderr) = simulate(
        Some(seq),
        dir.path(),
        &["--steps", "400", "--backend", "rapier", "--substeps", "2"],
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("warning: unstable with 2 substeps"),
        "{stderr}"
    );
    let result: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("result.json")).unwrap()).unwrap();
    let substeps = result["safe_settings"]["substeps"].as_u64().unwrap();
    assert!(substeps > 2, "re-run with more substeps: {substeps}");
    assert!(
        result["area_ratio"]
            .as_array()
            .unwrap()
            .iter()
            .all(|a| (a.as_f64().unwrap() - 1.0).abs() < 0.01),
        "a stiff cell holds its area"
    );
}
