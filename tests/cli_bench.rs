//! `softfold bench accuracy` and `bench equilibrium` refuse bad arguments before folding
//! anything: exit code 2, one line naming the problem, and no report or plot left behind.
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
    let out = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(["bench", "equilibrium", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
    assert!(stderr.contains("is a directory"), "{stderr:?}");
}
