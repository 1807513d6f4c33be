//! A run that fails leaves nothing new behind, and a destination that cannot be written is
//! refused before the run's work.
mod common;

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
