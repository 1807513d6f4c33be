//! `softfold design --predict-only` and `softfold bench corpus --predict-only`: the fold table's
//! verdict on a target without any simulation. Its files sit beside a design's, its sequence is
//! one `softfold simulate` folds, and simulated it turns as predicted; it is the same whatever
//! `--jobs` is; a target no layout can fold is predicted to miss, with the reason.
use std::path::Path;
use std::process::{Command, Output};

use crate::common;

use common::num;
use serde_json::Value;
use softfold::design::predict::near_tolerance;
use softfold::design::DesignConfig;
use softfold::sim::{fold, measure, Backend, Sequence, SimConfig, Vec2};

/// Mean |turning| difference allowed between the prediction and a simulation of its sequence,
/// deg: the fold table is 1.8 deg from the reference on `bench accuracy`'s chains, and the
/// screening setting folded here adds about 1 deg.
const MAX_MEAN_TURNING_ERROR_DEG: f64 = 5.0;

fn softfold(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn predict(target: &str, out: &Path, extra: &[&str]) -> Value {
    predict_with_summary(target, out, extra).0
}

/// prediction.json of `softfold design TARGET --predict-only EXTRA`, and the summary it printed.
fn predict_with_summary(target: &str, out: &Path, extra: &[&str]) -> (Value, String) {
    let mut args = vec!["design", target, "--predict-only"];
    args.extend(extra);
    let run = softfold(&args, out);
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("not simulated"), "{stderr}");
    let report = std::fs::read(out.join("prediction.json")).unwrap();
    (serde_json::from_slice(&report).unwrap(), stderr)
}

/// The L: a prediction within both tolerances, written beside (not over) a design's files, that
/// records its parameters, predicts every cell's turning within the range its folds reach, and
/// whose sequence, simulated, turns as predicted.
#[test]
fn the_l_is_predicted_to_fold_and_folds_as_predicted() {
    let dir = tempfile::tempdir().unwrap();
    let report = predict("L", dir.path(), &[]);
    for file in ["prediction.json", "prediction.svg", "prediction.png"] {
        assert!(dir.path().join(file).is_file(), "{file} missing");
    }
    assert!(!dir.path().join("design.json").exists());
    assert_eq!(report["softfold_prediction"], 1);
    assert_eq!(report["softfold_version"], env!("CARGO_PKG_VERSION"));
    let params = &report["parameters"];
    assert_eq!(
        serde_json::from_value::<DesignConfig>(params.clone()).unwrap(),
        DesignConfig::default().resolved()
    );
    let predicted = &report["predicted"];
    let (h, iou) = (num(predicted, "hausdorff_pitch"), num(predicted, "iou"));
    let within =
        h <= num(params, "hausdorff_tolerance_pitch") && iou >= num(params, "iou_tolerance");
    assert_eq!(report["within_tolerances"], within, "{predicted}");
    assert!(within, "the L is predicted to miss: {h} pitch, IoU {iou}");
    // Predicted at 0.51 pitch and IoU 0.85: farther from both tolerances than the unsure margins.
    assert_eq!(report["near_tolerance"], false, "{predicted}");

    let turning = report["turning"].as_array().unwrap();
    let cells = report["cells"].as_array().unwrap().len();
    assert_eq!(turning.len(), cells - 2);
    let predicted_deg: Vec<f64> = turning
        .iter()
        .map(|t| {
            let p = num(t, "predicted_deg");
            let range = &t["reachable_deg"];
            let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
            assert!(lo - 1e-6 <= p && p <= hi + 1e-6, "{t}");
            p
        })
        .collect();

    let text = std::fs::read_to_string(dir.path().join("prediction.json")).unwrap();
    let mut sequence = Sequence::from_json(&text).unwrap();
    assert_eq!(sequence.cells.len(), cells);
    // The screening setting of the design (fast backend, N = 64, 1 substep) keeps this quick.
    sequence.sim = SimConfig {
        membrane_bodies: 64,
        substeps: 1,
        ..sequence.sim
    };
    let folded = fold(&sequence.model().unwrap(), Backend::Fast, &mut |_, _| {}).unwrap();
    assert!(folded.settled);
    let centres: Vec<Vec2> = folded
        .centers
        .iter()
        .map(|p| Vec2::new(p[0], p[1]))
        .collect();
    let simulated = measure::turning_deg(&centres);
    let mean = simulated
        .iter()
        .zip(&predicted_deg)
        .map(|(s, p)| (s - p).abs())
        .sum::<f64>()
        / predicted_deg.len() as f64;
    eprintln!("predicted {predicted_deg:.1?}\nsimulated {simulated:.1?}\nmean |d| {mean:.2} deg");
    assert!(mean <= MAX_MEAN_TURNING_ERROR_DEG, "mean {mean:.2} deg");
}

/// The same prediction.json, timing aside, with one worker thread and two.
#[test]
fn a_prediction_does_not_depend_on_the_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let runs: Vec<Value> = ["1", "2"]
        .iter()
        .map(|jobs| {
            let out = dir.path().join(jobs);
            let mut report = predict("P", &out, &["--jobs", jobs, "--seed", "4"]);
            assert_eq!(report["seed"], 4);
            assert!(report.as_object_mut().unwrap().remove("timing").is_some());
            report
        })
        .collect();
    assert!(runs[0] == runs[1], "prediction.json depends on --jobs");
}

/// A glyph no planned layout can cover within the tolerances (the serif H: its cross-bar walked
/// out and back) is predicted to miss, and the prediction says why; asking for robustness copies
/// of a prediction is refused in one line.
#[test]
fn a_target_no_layout_can_fold_is_predicted_to_miss_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let report = predict("targets/corpus/serif-H.png", dir.path(), &[]);
    assert_eq!(report["within_tolerances"], false);
    let warnings = report["warnings"].as_array().unwrap();
    let ceiling = warnings
        .iter()
        .find(|w| w["kind"] == "layout_ceiling")
        .unwrap_or_else(|| panic!("{warnings:?}"));
    assert_eq!(ceiling["best"], report["best_layout_ceiling"], "{ceiling}");

    let refused = softfold(
        &["design", "L", "--predict-only", "--robustness", "2"],
        &dir.path().join("r"),
    );
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--robustness"), "{stderr}");
    assert!(!dir.path().join("r").exists());
}

/// A prediction within 0.05 IoU of its tolerance (the sans Z, predicted at IoU 0.709 and verified
/// at 0.672 in docs/corpus.json) says that its verdict is unsure, in prediction.json and on
/// stderr; the L, far within both tolerances, does not.
#[test]
fn a_prediction_near_a_tolerance_says_its_verdict_is_unsure() {
    let dir = tempfile::tempdir().unwrap();
    for (target, near) in [("targets/corpus/sans-Z.png", true), ("L", false)] {
        let out = dir.path().join(if near { "z" } else { "l" });
        let (report, stderr) = predict_with_summary(target, &out, &[]);
        let predicted = &report["predicted"];
        let (h, iou) = (num(predicted, "hausdorff_pitch"), num(predicted, "iou"));
        // The sans Z lies within 0.05 IoU of the 0.7 tolerance; the L lies farther than that
        // and than 0.1 pitch from the 0.75 pitch one.
        let iou_near = (iou - 0.7).abs() <= 0.05;
        assert_eq!(iou_near, near, "{target}: {predicted}");
        assert!(near || (h - 0.75).abs() > 0.1, "{target}: {predicted}");
        assert_eq!(report["near_tolerance"], near, "{target}");
        assert_eq!(stderr.contains("least sure"), near, "{target}: {stderr}");
    }
}

/// `bench corpus --predict-only` on one target: a predicted row, marked as such, no backend.
#[test]
fn bench_corpus_predicts_without_simulating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.json");
    let run = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(["bench", "corpus", "--only", "sans-L", "--predict-only"])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("Predicted success"), "{stdout}");
    let report: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(report["predict_only"], true);
    assert!(report.get("backend").is_none(), "{report}");
    let row = &report["rows"][0];
    assert_eq!(row["outcome"], "predicted", "{row}");
    let success = num(row, "hausdorff_pitch") <= 0.75 && num(row, "iou") >= 0.7;
    assert_eq!(row["success"], success, "{row}");
    assert_eq!(report["succeeded"], u64::from(success));
    let score = (num(row, "hausdorff_pitch"), num(row, "iou"));
    let near = near_tolerance(&DesignConfig::default(), score);
    assert_eq!(row["near_tolerance"], near, "{row}");
    let unsure = format!("{} of the 1 predictions lie within", u64::from(near));
    assert!(stdout.contains(&unsure), "{stdout}");
}

/// The widest turn any cell of `prediction` can reach, deg.
fn widest_reach_deg(prediction: &Value) -> f64 {
    prediction["turning"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|t| t["reachable_deg"].as_array().unwrap().clone())
        .map(|end| end.as_f64().expect("reachable_deg holds numbers").abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_hardware_prediction_reads_the_twins_fold_table() {
    let dir = tempfile::tempdir().unwrap();
    let paper = predict("L", &dir.path().join("paper"), &[]);
    let twin = predict("L", &dir.path().join("twin"), &["--model", "hardware"]);
    // The paper model's prediction.json is as it was before the twin: no `model` field.
    assert!(paper["sim"].get("model").is_none());
    assert_eq!(twin["sim"]["model"], "hardware");
    // The twin's cells turn less far than the paper model's (79 against 82 deg at most): a
    // prediction that read the paper's table would reach as far.
    let (paper_reach, twin_reach) = (widest_reach_deg(&paper), widest_reach_deg(&twin));
    assert!(
        (paper_reach - twin_reach).abs() > 0.5,
        "paper {paper_reach:.2} deg, twin {twin_reach:.2} deg"
    );
}
