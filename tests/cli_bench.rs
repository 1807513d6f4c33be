//! `softfold bench accuracy` and `bench equilibrium` refuse bad arguments before folding
//! anything: exit code 2, one line naming the problem, and no report or plot left behind.
//! `softfold bench twin` reports both models' costs and their paired ratios.
use std::process::Command;

#[test]
fn a_bad_magnet_force_is_refused_before_any_fold() {
    for bad in ["0", "-1.5", "nan", "inf"] {
        let dir = tempfile::tempdir().unwrap();
        let (report, plot) = (dir.path().join("bench.json"), dir.path().join("pareto.png"));
        let out = Command::new(env!("CARGO_BIN_EXE_softfold"))
            .args(["bench", "accuracy", &format!("--forces=1,{bad}")])
            .arg("--out")
            .arg(&report)
            .arg("--png")
            .arg(&plot)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--forces=1,{bad}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
        assert!(stderr.contains("--forces"), "{stderr:?}");
        assert!(!report.exists() && !plot.exists(), "no output on error");
    }
}

/// `softfold bench equilibrium` refuses an output path it cannot write before its minutes of
/// folds: exit code 2 and one line.
#[test]
fn an_unwritable_equilibrium_report_is_refused_before_any_fold() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let stderr = refused(&["bench", "equilibrium", "--out", out]);
    assert!(stderr.contains("is a directory"), "{stderr:?}");
}

/// The stderr of `softfold ARGS`, asserted to be one line with exit code 2.
fn refused(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
    stderr
}

/// `softfold bench twin` times both models' folds of every preset in pairs and records each
/// ratio beside the times and the steps, with its parameters.
#[test]
fn the_twin_bench_reports_paired_ratios_of_both_models() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("twin.json");
    let out = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(["bench", "twin", "--steps", "480", "--repeats", "1", "--out"])
        .arg(&report)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(json["repeats"], 1);
    assert_eq!(json["steps"], 480);
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "{json}");
    for row in rows {
        for ratio in ["same_setting_ratio", "settled_ratio"] {
            let r = row[ratio].as_f64().unwrap();
            assert!(r.is_finite() && r > 0.0, "{ratio} {r}: {row}");
        }
        for steps in row["settled_steps"].as_array().unwrap() {
            assert!(steps.as_u64().unwrap() > 0, "{row}");
        }
        let wall = row["same_setting_wall_s"].as_array().unwrap();
        assert!(wall.iter().all(|t| t.as_f64().unwrap() > 0.0), "{row}");
    }
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with("| max")).count(),
        2,
        "{stderr}"
    );
}

/// `softfold bench twin` refuses a fold too short for the twin's steps before its table starts:
/// exit code 2 and one line.
#[test]
fn a_twin_bench_too_short_is_refused_before_its_table() {
    let stderr = refused(&["bench", "twin", "--steps", "60"]);
    assert!(stderr.contains("fold_steps"), "{stderr:?}");
}
