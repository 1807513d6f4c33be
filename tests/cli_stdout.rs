//! Standard output as a pipeline uses it: a reader that goes away (`softfold ... | head`) ends
//! the command quietly with exit code 0, as ripgrep does; a full device is an error of one line.
use crate::common;

use std::process::{Command, Output, Stdio};

use common::assert_refusal;

/// Runs softfold with `args`, its stdout a pipe whose reading end is closed before it writes.
fn with_closed_stdout(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_pipe_is_a_quiet_success() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for args in [
        vec!["design", "L", "--predict-only", "--json", "--out", out],
        vec!["targets", "--json"],
        vec!["targets", "L"],
        vec!["entropy", "--figure6", "--max-parts", "4"],
    ] {
        let output = with_closed_stdout(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!stderr.contains("error"), "{args:?}: {stderr}");
    }
    // The design's files were written before its JSON was printed.
    assert!(dir.path().join("out/prediction.json").is_file());
}

#[test]
fn a_full_device_is_an_error() {
    for args in [["targets", "--json"], ["targets", "L"]] {
        let output = Command::new(env!("CARGO_BIN_EXE_softfold"))
            .args(args)
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let line = assert_refusal(&output, &args.join(" "));
        assert!(
            line.contains("cannot write to standard output: No space left on device"),
            "{line}"
        );
    }
}
