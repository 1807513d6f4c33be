//! `softfold bench accuracy` refuses a magnet force it cannot fold at before folding anything:
//! exit code 2, one line naming the flag, and neither report nor plot left behind.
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
