//! The design corpus (targets/corpus/, docs/corpus.md) and `softfold bench corpus`: the corpus
//! holds two faces' letters and digits and loads as targets, most of them within the default
//! cell limit; the bench designs a target, refuses one with its reason, and writes the same JSON
//! whatever `--jobs` is.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use crate::common;

use common::num;
use serde_json::Value;
use softfold::benchmark::corpus::{corpus_files, target_name, CORPUS_DIR};
use softfold::design::{cell_counts, DesignConfig};
use softfold::shape::Target;

const CHARACTERS: &str = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
const FACES: [&str; 2] = ["sans", "serif"];

fn corpus() -> Vec<PathBuf> {
    corpus_files(Path::new(CORPUS_DIR)).unwrap()
}

fn names() -> Vec<String> {
    corpus().iter().map(|f| target_name(f)).collect()
}

fn bench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(["bench", "corpus"])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_corpus_has_every_letter_and_digit_of_two_faces() {
    let names = names();
    assert!(names.len() >= 60, "{} targets", names.len());
    for face in FACES {
        for c in CHARACTERS.chars() {
            let name = format!("{face}-{c}");
            assert!(names.contains(&name), "{name} is missing");
        }
    }
    let count = |prefix: &str| names.iter().filter(|n| n.starts_with(prefix)).count();
    assert!(count("shape-") >= 3, "silhouettes: {names:?}");
    assert!((6..=10).contains(&count("hand-")), "strokes: {names:?}");
}

/// Every file loads as `softfold design` loads it, and nearly all fit the default cell limit at
/// their stroke width. The glyphs with holes or branches are in it as such (a junction or a loop
/// in the centreline), and their chain paths walk every stroke.
#[test]
fn every_corpus_target_loads_and_fits_the_default_cells() {
    let max_cells = DesignConfig::default().max_cells;
    let mut too_long = Vec::new();
    for file in corpus() {
        let name = target_name(&file);
        let target = Target::load(&file.to_string_lossy())
            .unwrap_or_else(|e| panic!("{name} does not load: {e}"));
        let path = target
            .chain_path()
            .unwrap_or_else(|e| panic!("{name} has no chain path: {e}"));
        if cell_counts(&target, max_cells).is_err() {
            too_long.push(name.clone());
        }
        let holed_or_branched = ["A", "B", "P", "R", "4", "8"]
            .iter()
            .any(|c| FACES.iter().any(|f| name == format!("{f}-{c}")));
        if holed_or_branched {
            let graph = target.centreline_graph();
            let junction = (0..graph.nodes.len()).any(|n| graph.degree(n) >= 3);
            let hole = graph.edges.iter().any(|e| e.from == e.to) || path.closed;
            assert!(
                junction || hole,
                "{name}: a centreline without holes or branches"
            );
            let mut walked: Vec<usize> = path.traversals.iter().map(|t| t.edge).collect();
            walked.sort();
            walked.dedup();
            assert_eq!(
                walked.len(),
                graph.edges.len(),
                "{name}: strokes not walked"
            );
        }
        if name.ends_with("-O") {
            assert!(path.closed, "{name} should be a closed path");
        }
    }
    assert!(
        too_long.len() <= 4,
        "too long for {max_cells} cells: {too_long:?}"
    );
}

/// The cheapest target (sans-I, 3 to 4 cells) designed with one and two worker threads: the same
/// JSON, byte for byte, with finite scores and a success flag that follows the tolerances.
#[test]
fn bench_corpus_designs_a_target_whatever_the_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let outs: Vec<PathBuf> = ["1", "2"]
        .iter()
        .map(|j| dir.path().join(format!("jobs-{j}.json")))
        .collect();
    let runs: Vec<_> = ["1", "2"]
        .iter()
        .zip(&outs)
        .map(|(jobs, out)| {
            Command::new(env!("CARGO_BIN_EXE_softfold"))
                .args(["bench", "corpus", "--only", "sans-I", "--jobs", jobs])
                .arg("--out")
                .arg(out)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for run in runs {
        let output = run.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{stderr}");
    }
    let bytes: Vec<Vec<u8>> = outs.iter().map(|o| std::fs::read(o).unwrap()).collect();
    assert!(bytes[0] == bytes[1], "the JSON depends on --jobs");

    let report: Value = serde_json::from_slice(&bytes[0]).unwrap();
    assert_eq!(report["softfold_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(report["seed"], 0);
    // Designed, not predicted: the report of a designed corpus as before predictions existed.
    assert_eq!(report["backend"], "fast");
    assert!(report.get("predict_only").is_none(), "{report}");
    let params = &report["parameters"];
    assert_eq!(
        serde_json::from_value::<DesignConfig>(params.clone()).unwrap(),
        DesignConfig::default().resolved()
    );
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1, "{rows:?}");
    let row = &rows[0];
    assert_eq!(row["target"], "sans-I");
    assert_eq!(row["outcome"], "designed", "{row}");
    let cells = row["cells"].as_u64().unwrap();
    assert!((3..=5).contains(&cells), "{cells} cells");
    for field in ["rmsd_pitch", "hausdorff_pitch", "iou", "entropy_bits"] {
        assert!(num(row, field).is_finite(), "{field}: {row}");
    }
    let (h, iou) = (num(row, "hausdorff_pitch"), num(row, "iou"));
    assert!(h > 0.0 && (0.0..=1.0).contains(&iou), "{row}");
    let success =
        h <= num(params, "hausdorff_tolerance_pitch") && iou >= num(params, "iou_tolerance");
    assert_eq!(row["success"], success, "{row}");
    assert_eq!(report["succeeded"], u64::from(success));
    assert_eq!(report["designed"], 1);
}

/// A target the design refuses (sans-X needs 19 cells, 16 allowed) is a row with the reason and
/// the flag that lifts it, not a failed run; a filter that matches nothing is bad input.
#[test]
fn bench_corpus_reports_a_refusal_as_a_row() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.json");
    let run = bench(&["--only", "sans-X", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let line = stdout
        .lines()
        .find(|l| l.starts_with("| sans-X |"))
        .unwrap_or_else(|| panic!("no row for sans-X: {stdout}"));
    assert!(
        line.contains("refused:") && line.contains("--cells"),
        "{line}"
    );
    assert!(stdout.contains("0 of 1 targets"), "{stdout}");
    let report: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let row = &report["rows"][0];
    assert_eq!(row["outcome"], "refused", "{row}");
    assert!(
        row["reason"].as_str().unwrap().contains("19 cells"),
        "{row}"
    );
    assert_eq!(row["path"]["closed"], false);
    assert!(
        row["path"]["retraced_strokes"].as_u64().unwrap() > 0,
        "{row}"
    );

    let bad = bench(&["--only", "no-such-target"]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
    assert!(stderr.contains("--only"), "{stderr:?}");
}
