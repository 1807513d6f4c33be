//! Helpers shared by the design tests.
use std::path::Path;
use std::process::Command;

/// Runs `softfold design TARGET --out DIR ARGS...`; returns (exit code, stderr).
pub fn design(target: &str, out: &Path, args: &[&str]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .arg("design")
        .arg(target)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}
