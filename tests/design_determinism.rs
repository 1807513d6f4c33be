//! `softfold design` is deterministic: the same seed writes the same design.json (its `timing`
//! aside) whatever the number of worker threads, robustness copies included.
use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// A search of one magnet force without correction rounds: every stage still folds its
/// candidates on the worker threads, in under half the time of the defaults' search.
const SMALL_SEARCH: &str =
    r#"{"magnet_forces_n": [0.5], "refine_rounds": 0, "verify_refine_rounds": 0}"#;

/// Runs `softfold design arc --cells 8` with [`SMALL_SEARCH`] and `--jobs jobs` and returns
/// design.json without its `timing`, as canonical JSON text (serde_json sorts object keys).
fn design_json(out: &Path, jobs: &str, extra: &[&str]) -> String {
    let config = out.with_extension("config.json");
    std::fs::write(&config, SMALL_SEARCH).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args([
            "design", "arc", "--cells", "8", "--seed", "3", "--jobs", jobs,
        ])
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "design --jobs {jobs} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = std::fs::read_to_string(out.join("design.json")).unwrap();
    let mut value: Value = serde_json::from_str(&text).unwrap();
    let timing = value.as_object_mut().unwrap().remove("timing");
    assert!(timing.is_some(), "design.json has a timing section");
    serde_json::to_string(&value).unwrap()
}

/// Names of the top-level fields that differ, for a readable failure.
fn differing_fields(a: &str, b: &str) -> Vec<String> {
    let (a, b): (Value, Value) = (
        serde_json::from_str(a).unwrap(),
        serde_json::from_str(b).unwrap(),
    );
    let (a, b) = (a.as_object().unwrap(), b.as_object().unwrap());
    a.keys()
        .chain(b.keys())
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect()
}

#[test]
fn same_seed_gives_the_same_design_with_one_or_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    // Two perturbed copies: enough to show that the robustness run does not depend on the
    // threads either (with one thread they are folded one after the other, with two at once).
    let robust = ["--robustness", "2"];
    let one = design_json(&dir.path().join("j1"), "1", &robust);
    let two = design_json(&dir.path().join("j2"), "2", &robust);
    assert!(
        one == two,
        "design.json differs between --jobs 1 and --jobs 2 in {:?}",
        differing_fields(&one, &two)
    );

    let d: Value = serde_json::from_str(&one).unwrap();
    assert_eq!(d["seed"], 3);
    check_simulated_copies(&d);
}

/// The simulated copies of a design (`--robustness 2`), as design.json reports them: drawn within
/// the spread, scored against both tolerances, counted with their Wilson interval.
fn check_simulated_copies(d: &Value) {
    let r = &d["robustness"]["simulated"];
    assert_eq!(r["copies"], 2);
    assert_eq!(r["seed"], 3);
    let copies = r["per_copy"].as_array().unwrap();
    assert_eq!(copies.len(), 2);
    let spread = &d["robustness"]["spread"];
    assert_eq!(spread, &d["parameters"]["spread"]);
    let (h_tol, iou_tol) = (
        d["parameters"]["hausdorff_tolerance_pitch"]
            .as_f64()
            .unwrap(),
        d["parameters"]["iou_tolerance"].as_f64().unwrap(),
    );
    let cells = d["cells"].as_array().unwrap().len();
    let force = d["magnet_force_n"].as_f64().unwrap();
    let mut within = 0;
    for copy in copies {
        let (h, iou) = (
            copy["hausdorff_pitch"].as_f64().unwrap(),
            copy["iou"].as_f64().unwrap(),
        );
        let meets = h <= h_tol && iou >= iou_tol;
        within += usize::from(meets);
        assert_eq!(copy["within_tolerance"].as_bool(), Some(meets));
        // Both copies fold about as well as the design (0.47 pitch, IoU 0.78), well within 0.75
        // and 0.7.
        assert!(
            meets && h < 0.6,
            "the copies fold about as well as the design: {copy}"
        );
        // Every copy is released with its joints bent by up to 3 deg, its softness and force
        // differ from the design's by at most 10 %, its damping lies in the spread's ranges.
        let draw = &copy["draw"];
        let bends = draw["release_deg"].as_array().unwrap();
        assert_eq!(bends.len(), cells - 1);
        assert!(
            bends.iter().all(|b| b.as_f64().unwrap().abs() <= 3.0),
            "{bends:?}"
        );
        let f = copy["magnet_force_n"].as_f64().unwrap();
        assert!(f != force && (f / force - 1.0).abs() <= 0.1, "force {f}");
        assert_eq!(copy["softness_m_per_n"].as_array().unwrap().len(), cells);
        let drag = draw["drag_rate_per_s"].as_f64().unwrap();
        assert!((0.0..=0.1).contains(&drag), "{drag}");
        let pivot = draw["pivot_damping_rate_per_s"].as_f64().unwrap();
        assert!((1.0..=4.0).contains(&pivot), "{pivot}");
        assert_eq!(copy["centers_target"].as_array().unwrap().len(), cells);
    }
    assert_eq!(r["within"], within);
    assert_eq!(r["within_fraction"].as_f64(), Some(within as f64 / 2.0));
    // 2 of 2: Wilson's 95 % interval from 0.342 to 1.
    let interval: Vec<f64> = r["interval_95"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        (interval[0] - 0.3424).abs() < 1e-3 && interval[1] == 1.0,
        "{interval:?}"
    );
    let estimate = d["robustness"]["estimate"]["fraction"].as_f64().unwrap();
    assert_eq!(
        r["estimate_inside_interval"].as_bool(),
        Some(interval[0] <= estimate && estimate <= interval[1])
    );
    assert_eq!(r["sensitivity"].as_array().unwrap().len(), cells + 1);
}
