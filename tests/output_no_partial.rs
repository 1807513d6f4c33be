//! A run that fails leaves nothing new behind, and a destination that cannot be written is
//! refused before the run's work.
use crate::common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::{entries, refused};

const SEQ: &str = r#"{"cells": [{"type": "A", "softness": "mid"}, {"type": "B", "softness": "mid"}],
  "sim": {"membrane_bodies": 16, "fold_steps": 60, "measure_steps": 10}}"#;

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn simulate_refuses_a_directory_as_output_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = d.join("seq.json");
    std::fs::write(&seq, SEQ).unwrap();
    std::fs::create_dir(d.join("r.json")).unwrap();
    // Each output at the directory, beside another one that could be written.
    for (flag, other) in [
        ("--out", "--svg"),
        ("--svg", "--out"),
        ("--png", "--out"),
        ("--anim", "--out"),
    ] {
        refused(
            [
                "simulate",
                s(&seq),
                other,
                s(&d.join("ok")),
                flag,
                s(&d.join("r.json")),
            ],
            "r.json: it is a directory",
        );
        assert_eq!(entries(d), ["r.json", "seq.json"], "{flag}");
        assert!(entries(&d.join("r.json")).is_empty());
    }
    // Below a regular file, and two outputs in one file.
    refused(
        ["simulate", s(&seq), "--out", s(&d.join("seq.json/r.json"))],
        "seq.json is not a directory",
    );
    refused(
        [
            "simulate",
            s(&seq),
            "--svg",
            s(&d.join("x")),
            "--png",
            s(&d.join("x")),
        ],
        "given for two outputs",
    );
    assert_eq!(entries(d), ["r.json", "seq.json"]);
}

/// The destination is checked before the design's search, which takes 30 to 90 s for a
/// letter: each of these fails within seconds and writes nothing.
#[test]
fn design_checks_its_output_directory_first() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let blocked = d.join("blocked");
    std::fs::create_dir_all(blocked.join("design.json")).unwrap();
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    for (out, message) in [
        (blocked.clone(), "design.json: it is a directory"),
        (file.clone(), "file is not a directory"),
        (file.join("sub"), "file is not a directory"),
    ] {
        let started = Instant::now();
        refused(["design", "L", "--out", s(&out)], message);
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "{out:?} refused only after the search"
        );
    }
    assert_eq!(entries(d), ["blocked", "file"]);
    assert_eq!(entries(&blocked), ["design.json"]);
    assert!(entries(&blocked.join("design.json")).is_empty());
}

#[test]
fn targets_and_entropy_leave_nothing_on_a_bad_destination() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("taken.png")).unwrap();
    refused(
        [
            "targets",
            "L",
            "--out",
            s(&d.join("t.json")),
            "--png",
            s(&d.join("taken.png")),
        ],
        "taken.png: it is a directory",
    );
    // The figure's SVG is written beside its PNG: both or neither.
    refused(
        ["entropy", "--figure6", "--png", s(&d.join("taken.png"))],
        "cannot write",
    );
    assert_eq!(entries(d), ["taken.png"]);
    assert!(entries(&d.join("taken.png")).is_empty());
}

/// A link planted where a temporary file of a predictable name would go, or at the
/// destination itself, never gets written through: the file it points to stays as it was.
#[test]
fn planted_links_are_not_followed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let victim = d.join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    for name in [
        ".prediction.json.partial",
        ".prediction.svg.partial",
        "prediction.png",
    ] {
        std::os::unix::fs::symlink(&victim, out.join(name)).unwrap();
    }
    let (code, stderr) = common::design("L", &out, &["--predict-only"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    for name in ["prediction.json", "prediction.svg", "prediction.png"] {
        let meta = std::fs::symlink_metadata(out.join(name)).unwrap();
        assert!(meta.is_file(), "{name} is a file of its own");
    }
    let seq = d.join("seq.json");
    std::fs::write(&seq, SEQ).unwrap();
    std::os::unix::fs::symlink(&victim, d.join(".r.json.partial")).unwrap();
    let output = common::softfold_bounded(["simulate", s(&seq), "--out", s(&d.join("r.json"))]);
    assert!(output.status.success());
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
}

/// A device, a FIFO, or a link to one is refused as a destination, never renamed over or
/// written into (and a FIFO never blocks the run).
#[test]
fn only_regular_files_are_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = d.join("seq.json");
    std::fs::write(&seq, SEQ).unwrap();
    let fifo = d.join("fifo");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let to_null = d.join("null-link");
    std::os::unix::fs::symlink("/dev/null", &to_null).unwrap();
    for (destination, what) in [
        (Path::new("/dev/null"), "it is a device, not a regular file"),
        (Path::new("/dev/full"), "it is a device, not a regular file"),
        (fifo.as_path(), "it is a FIFO"),
        (to_null.as_path(), "it is a link to a device"),
    ] {
        for flag in ["--out", "--png"] {
            refused(["simulate", s(&seq), flag, s(destination)], what);
        }
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(entries(d), ["fifo", "null-link", "seq.json"]);
}

/// A command never writes over its own input, by whatever name it is given.
#[test]
fn the_input_is_never_an_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = d.join("seq.json");
    std::fs::write(&seq, SEQ).unwrap();
    std::fs::hard_link(&seq, d.join("hard.json")).unwrap();
    std::os::unix::fs::symlink(&seq, d.join("soft.json")).unwrap();
    for name in ["seq.json", "hard.json", "soft.json"] {
        refused(
            ["simulate", s(&seq), "--out", s(&d.join(name))],
            "it is the input",
        );
    }
    let polyline = d.join("l.json");
    std::fs::write(&polyline, r#"{"points": [[0, 2], [0, 0], [2, 0]]}"#).unwrap();
    refused(
        ["targets", s(&polyline), "--out", s(&polyline)],
        "it is the input",
    );
    // A configuration named as the prediction it would be written over.
    let config = d.join("prediction.json");
    std::fs::write(&config, "{}").unwrap();
    refused(
        [
            "design",
            "L",
            "--config",
            s(&config),
            "--out",
            s(d),
            "--predict-only",
        ],
        "it is the input",
    );
    assert_eq!(std::fs::read_to_string(&seq).unwrap(), SEQ);
    assert_eq!(std::fs::read_to_string(&config).unwrap(), "{}");
}

/// A name the file system cannot hold is found before the design's search, not after it.
#[test]
fn an_impossible_name_fails_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let long = "a".repeat(300);
    for out in [
        d.join(&long),
        d.join(&long).join("sub"),
        d.join("new").join(&long),
    ] {
        let started = Instant::now();
        refused(["design", "L", "--out", s(&out)], "File name too long");
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "{out:?} refused only after the search"
        );
    }
    let seq = d.join("seq.json");
    std::fs::write(&seq, SEQ).unwrap();
    refused(
        [
            "simulate",
            s(&seq),
            "--anim",
            s(&d.join(format!("{long}.gif"))),
        ],
        "File name too long",
    );
    assert_eq!(entries(d), ["seq.json"]);
}
