//! `softfold design` on simple targets, as a user runs it: the design reaches its error bound,
//! writes every documented file and field, and re-simulates (`softfold simulate design.json`) to
//! the fold it reports.
//!
//! Each test runs one full design (search on the fold table, then full-simulation verification of
//! a few candidates); the verification folds are what takes the time.
use std::path::Path;
use std::process::Command;

use serde_json::Value;
use softfold::design::fabrication::nearest_preset;
use softfold::design::screening::SCREENING_DISAGREEMENT_PITCH;
use softfold::design::turning::BEYOND_RANGE_WARNING_DEG;
use softfold::design::DesignConfig;
use softfold::shape::{hausdorff_farthest, Target};
use softfold::sim::{CellType, FoldDirection, SimConfig, SoftnessPreset};

use crate::common;
use common::design;

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} should be a number, got {v}"))
}

fn points(v: &Value, what: &str) -> Vec<[f64; 2]> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what} should be an array"))
        .iter()
        .map(|p| [num(&p[0], what), num(&p[1], what)])
        .collect()
}

/// Distances between every pair of points: unchanged by any rotation, reflection and
/// translation, so it compares two copies of a chain given in different frames.
fn distance_matrix(p: &[[f64; 2]]) -> Vec<f64> {
    let mut d = Vec::new();
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            d.push(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt());
        }
    }
    d
}

/// What a design of a target is measured to be: its cells and magnet force, and bounds a little
/// outside its verified Hausdorff distance and IoU.
struct Expected {
    cells: usize,
    magnet_force_n: f64,
    max_hausdorff: f64,
    min_iou: f64,
}

/// Designs `target`, checks it against what it is measured to be, its files and fields, and
/// that it re-simulates to the fold it reports. Returns design.json.
fn design_and_check(target: &str, args: &[&str], expected: Expected) -> Value {
    let Expected {
        cells,
        magnet_force_n,
        max_hausdorff,
        min_iou,
    } = expected;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("design");
    let (code, stderr) = design(target, &out, args);
    assert_eq!(code, 0, "design {target} failed: {stderr}");
    let d = read_json(&out.join("design.json"));
    let v = &d["verification"];
    let (h, iou) = (
        num(&v["hausdorff_pitch"], "hausdorff"),
        num(&v["iou"], "iou"),
    );
    eprintln!(
        "{target}: {} cells, Hausdorff {h:.3} pitch, IoU {iou:.3}, RMSD {:.3} pitch",
        d["cells"].as_array().map_or(0, Vec::len),
        num(&v["rmsd_pitch"], "rmsd")
    );
    assert!(
        h <= max_hausdorff,
        "{target}: verified Hausdorff {h:.3} pitch > {max_hausdorff}"
    );
    assert!(
        iou >= min_iou,
        "{target}: verified IoU {iou:.3} < {min_iou}"
    );
    check_membranes_cover_as_the_discs(v, target);
    assert_eq!(d["cells"].as_array().map(Vec::len), Some(cells), "{target}");
    assert_eq!(
        d["magnet_force_n"].as_f64(),
        Some(magnet_force_n),
        "{target}"
    );
    // Within the tolerance, so no warning about the fit.
    assert!(
        !stderr.contains("poorly"),
        "{target}: unexpected warning: {stderr}"
    );

    check_files(&out);
    check_fields(&d, target);
    check_resimulation(&d, &out, dir.path());
    d
}

fn check_files(out: &Path) {
    let bytes = |name: &str| {
        std::fs::read(out.join(name)).unwrap_or_else(|e| panic!("{name} not written: {e}"))
    };
    let svg = String::from_utf8(bytes("overlay.svg")).unwrap();
    assert!(svg.contains("<svg"), "overlay.svg is not an SVG");
    assert!(
        bytes("overlay.png").starts_with(b"\x89PNG\r\n\x1a\n"),
        "overlay.png lacks the PNG signature"
    );
    assert!(
        bytes("fold.gif").starts_with(b"GIF89a") || bytes("fold.gif").starts_with(b"GIF87a"),
        "fold.gif lacks the GIF signature"
    );
    // No partial files left behind by the atomic writes.
    for entry in std::fs::read_dir(out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".partial"), "partial file {name} left");
    }
}

/// The reported Hausdorff distance, and where it is attained, follow from the reported centres.
fn check_hausdorff_farthest(v: &Value, target: &str, pitch: f64) {
    let shape = Target::load(target).unwrap();
    // The built-in targets are SVGs: their world frame is the source frame with y negated.
    let world = |p: &[f64; 2]| [p[0], -p[1]];
    let centres: Vec<[f64; 2]> = points(&v["centers_target"], "centers_target")
        .iter()
        .map(world)
        .collect();
    let (h, at) = hausdorff_farthest(&centres, &shape.centreline_polylines());
    let reported = num(&v["hausdorff_pitch"], "hausdorff");
    assert!(
        (h / pitch - reported).abs() < 1e-9,
        "{h} / {pitch} against {reported}"
    );
    let f = &v["hausdorff_farthest_target"];
    let far = world(&[num(&f[0], "farthest x"), num(&f[1], "farthest y")]);
    assert!(
        (far[0] - at[0]).hypot(far[1] - at[1]) < 1e-9,
        "{far:?} against {at:?}"
    );
}

/// The fields that follow from the cells: their fold directions, what each asks of its ring, the
/// turning required at the chain's ends, and the hardware scale.
fn check_derived_fields(d: &Value, cells: &[Value]) {
    let types: Vec<CellType> = cells
        .iter()
        .map(|c| serde_json::from_value(c["type"].clone()).unwrap())
        .collect();
    let directions: Vec<FoldDirection> = serde_json::from_value(d["directions"].clone()).unwrap();
    let expected: Vec<FoldDirection> = types.windows(2).map(|w| w[0].fold_towards(w[1])).collect();
    assert_eq!(directions, expected);
    let required = d["required_turning_deg"].as_array().unwrap();
    assert_eq!(required.len(), cells.len());
    assert_eq!(
        (
            num(&required[0], "turning"),
            num(&required[cells.len() - 1], "turning")
        ),
        (0.0, 0.0)
    );
    check_turning(d, &directions, required);
    for (f, c) in d["fabrication"].as_array().unwrap().iter().zip(cells) {
        let softness = num(&c["softness"], "softness");
        let preset: SoftnessPreset = serde_json::from_value(f["preset"].clone()).unwrap();
        assert_eq!(preset, nearest_preset(softness), "{f}");
        assert_eq!(f["type"], c["type"]);
    }
    let sim: SimConfig = serde_json::from_value(d["sim"].clone()).unwrap();
    let scale = num(&d["target"]["scale_target_per_m"], "scale");
    let hardware = num(&d["target"]["hardware_m_per_target"], "hardware scale");
    let expected = sim.hardware_cell_diameter_m / (2.0 * sim.cell_outer_radius() * scale);
    assert!(
        (hardware / expected - 1.0).abs() < 1e-12,
        "{hardware} against {expected}"
    );
}

/// Every interior cell's turning is listed beside its folds' range (like folds turn one way,
/// opposite folds either way), and the warning names cells beyond it exactly when there are.
fn check_turning(d: &Value, directions: &[FoldDirection], required: &[Value]) {
    let turning = d["turning"].as_array().expect("turning");
    assert_eq!(turning.len(), directions.len() - 1);
    let mut beyond = false;
    for (k, t) in turning.iter().enumerate() {
        assert_eq!(t["cell"], k + 1);
        assert_eq!(t["required_deg"], required[k + 1]);
        let lo = num(&t["reachable_deg"][0], "reachable_deg");
        let hi = num(&t["reachable_deg"][1], "reachable_deg");
        if directions[k] == directions[k + 1] {
            assert!(lo * hi > 0.0, "like folds: {t}");
        } else {
            assert!(lo < 0.0 && hi > 0.0, "opposite folds: {t}");
        }
        let asked = num(&t["required_deg"], "required_deg");
        beyond |= asked < lo - BEYOND_RANGE_WARNING_DEG || asked > hi + BEYOND_RANGE_WARNING_DEG;
        assert!(num(&t["verified_deg"], "verified_deg").is_finite());
    }
    let warned = d["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w["kind"] == "beyond_fold_range");
    assert_eq!(warned, beyond, "{:?}", d["warnings"]);
}

/// Every screened candidate verified has both fits listed, and the report warns exactly when
/// one verified much worse than it screened.
fn check_screening_against_verification(d: &Value) {
    let checks = d["verification"]["screened_candidates"]
        .as_array()
        .expect("screened_candidates");
    assert!(!checks.is_empty());
    let disagree = checks.iter().any(|c| {
        num(&c["verified_hausdorff_pitch"], "verified")
            - num(&c["screened_hausdorff_pitch"], "screened")
            > SCREENING_DISAGREEMENT_PITCH
    });
    let warned = d["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w["kind"] == "screening_disagreement");
    assert_eq!(warned, disagree, "{checks:?}");
}

/// Largest difference between the IoU of the verified fold's cell discs and of its simulated
/// membranes where it was scored: measured -0.004 to +0.015 over the corpus's 80 designs
/// (docs/corpus.json; the discs at the cells' outer radius at rest, the membranes flattened
/// against each other).
const MAX_DISC_MEMBRANE_IOU_GAP: f64 = 0.02;

/// The discs the design is scored by cover the target as the simulated membranes do.
fn check_membranes_cover_as_the_discs(v: &Value, target: &str) {
    let (discs, membranes) = (
        num(&v["iou"], "iou"),
        num(&v["membrane_iou"], "membrane_iou"),
    );
    assert!(
        (discs - membranes).abs() <= MAX_DISC_MEMBRANE_IOU_GAP,
        "{target}: IoU of the discs {discs:.4}, of the membranes {membranes:.4}"
    );
}

/// The verified chain's deepest uncovered point lies outside every cell by the depth reported.
fn check_deepest_uncovered(v: &Value, pitch: f64) {
    let Some(u) = v["deepest_uncovered"].as_object() else {
        return;
    };
    let at = [num(&u["at_source"][0], "x"), num(&u["at_source"][1], "y")];
    let nearest = points(&v["centers_target"], "centers_target")
        .iter()
        .map(|c| (c[0] - at[0]).hypot(c[1] - at[1]))
        .fold(f64::INFINITY, f64::min);
    let depth = (nearest - num(&v["cell_radius_target"], "radius")) / pitch;
    assert!(depth > 0.0, "{u:?}");
    assert!(
        (depth - num(&u["depth_pitch"], "depth")).abs() < 1e-6,
        "{depth} vs {u:?}"
    );
}

/// The chosen layout's ceiling is of the design's cell count and covers no more than the best
/// planned layout's; the warning that no layout can meet the tolerances comes only when the best
/// misses one.
fn check_layout_ceiling(d: &Value, cfg: &DesignConfig, cells: usize) {
    let (chosen, best) = (&d["layout_ceiling"], &d["best_layout_ceiling"]);
    assert_eq!(chosen["cells"], cells, "{chosen}");
    assert!(num(&best["iou"], "best iou") >= num(&chosen["iou"], "iou"));
    let best_meets = cfg.within_tolerance(
        num(&best["hausdorff_pitch"], "best hausdorff"),
        num(&best["iou"], "best iou"),
    );
    let warned = d["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w["kind"] == "layout_ceiling");
    assert!(!(warned && best_meets), "{best}");
}

fn check_fields(d: &Value, target: &str) {
    assert_eq!(d["softfold_design"], 1);
    assert_eq!(d["softfold_version"], env!("CARGO_PKG_VERSION"));
    // Designed at the defaults, which the report records in full, the magnet forces written out.
    assert_eq!(d["seed"], 0);
    let parameters: DesignConfig = serde_json::from_value(d["parameters"].clone()).unwrap();
    assert_eq!(parameters, DesignConfig::default().resolved());
    // The sequence in the SEQ.json schema: every cell exactly {type, softness}.
    let cells = d["cells"].as_array().expect("cells");
    assert!(cells.len() >= 3);
    for (i, c) in cells.iter().enumerate() {
        let obj = c.as_object().unwrap();
        let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, ["softness", "type"], "cell {i}: {c}");
    }
    check_derived_fields(d, cells);

    let t = &d["target"];
    assert_eq!(t["name"], target);
    let v = &d["verification"];
    assert_eq!(
        points(&v["centers_target"], "centers_target").len(),
        cells.len()
    );
    check_hausdorff_farthest(v, target, num(&t["pitch_target"], "pitch"));
    check_deepest_uncovered(v, num(&t["pitch_target"], "pitch"));
    // The design is the best verified candidate, and the candidates are listed best first.
    assert_eq!(
        v["candidates_hausdorff_pitch"][0], v["hausdorff_pitch"],
        "{v}"
    );
    check_screening_against_verification(d);
    check_layout_ceiling(d, &parameters, cells.len());
    assert_eq!(
        points(&d["predicted"]["centers_target"], "predicted centres").len(),
        cells.len()
    );
    // One screening setting per force tried, in their order; the design's force's folded it.
    let picks = d["screening"].as_array().expect("screening per force");
    let picked_forces: Vec<&Value> = picks.iter().map(|p| &p["magnet_force_n"]).collect();
    let listed = |key: &str| d["parameters"][key].as_array().unwrap().clone();
    let tried = [
        listed("magnet_forces_n"),
        listed("fallback_magnet_forces_n"),
    ]
    .concat();
    assert_eq!(picked_forces, tried.iter().collect::<Vec<_>>(), "{picks:?}");
    let screening = picks
        .iter()
        .find(|p| p["magnet_force_n"] == d["magnet_force_n"])
        .expect("the design's force screened");
    assert!(
        screening["model"]["membrane_bodies"].is_u64() && screening["reason"].is_string(),
        "screening model missing: {screening}"
    );
    // The fast backend's verification folds on from the rest state of the screening setting, and
    // says so (re-simulating it follows the same path: check_resimulation).
    let verify_from_screening = d["parameters"]["verify_from_screening"] == true;
    if d["backend"] == "fast" && verify_from_screening {
        assert_eq!(d["sim"]["coarse_start"], screening["model"], "{}", d["sim"]);
        let model = v["model"].as_str().expect("verification model");
        assert!(
            model.contains(", from the rest state of fast backend, N = "),
            "{model}"
        );
    }
    // Every force tried is listed; the design's is the best screened one, or one within the tie
    // margin of it (the verification decides near-ties).
    let forces = d["magnet_forces_screened"]
        .as_array()
        .expect("magnet_forces_screened");
    assert_eq!(forces.len(), tried.len());
    let screened = |f: &Value| f["misfit"].as_f64().unwrap_or(f64::INFINITY);
    let best = forces.iter().map(screened).fold(f64::INFINITY, f64::min);
    let tie = num(&d["parameters"]["force_tie_margin"], "force_tie_margin");
    assert!(
        forces.iter().any(
            |f| f["magnet_force_n"] == d["magnet_force_n"] && screened(f) <= best * (1.0 + tie)
        ),
        "{forces:?}"
    );
    // A force is screened when the fold table puts it within the margin of the best force.
    let table = |f: &Value| num(&f["table_misfit"], "table_misfit");
    let table_best = forces.iter().map(table).fold(f64::INFINITY, f64::min);
    let margin = num(
        &d["parameters"]["force_screen_margin"],
        "force_screen_margin",
    );
    // A fallback force within the margin is screened only when the design at the others fell
    // short; the design's own force was screened.
    for f in forces {
        let worth = table(f) <= table_best * (1.0 + margin);
        let not_needed = f["skipped"] == "not_needed";
        assert!(!not_needed || f["fallback"] == true, "{f}");
        assert_eq!(f["screened"].as_bool(), Some(worth && !not_needed), "{f}");
        assert_eq!(f["misfit"].is_number(), worth && !not_needed, "{f}");
        assert_eq!(f["skipped"].is_null(), worth && !not_needed, "{f}");
    }
    check_success_estimate(d);
}

/// Every design carries the fold table's estimate of its success under the spread; simulated
/// copies only with --robustness.
fn check_success_estimate(d: &Value) {
    let r = &d["robustness"];
    assert!(
        r.get("simulated").is_none(),
        "no copies without --robustness"
    );
    assert_eq!(r["spread"], d["parameters"]["spread"]);
    let e = &r["estimate"];
    assert_eq!(e["samples"], d["parameters"]["estimate_samples"]);
    let fraction = num(&e["fraction"], "fraction");
    let within = num(&e["within"], "within");
    assert_eq!(fraction, within / num(&e["samples"], "samples"));
    let interval = [
        num(&e["interval_95"][0], "interval_95"),
        num(&e["interval_95"][1], "interval_95"),
    ];
    assert!(interval[0] <= fraction && fraction <= interval[1], "{e}");
    let cells = d["cells"].as_array().unwrap().len();
    assert_eq!(e["sensitivity"]["cells"].as_array().unwrap().len(), cells);
}

/// `softfold simulate design.json` folds the design's own sequence with its own simulation
/// parameters, and the simulator is deterministic, so it must reproduce the verification
/// exactly: the same number of steps and settled flag, and the same cell centres. The
/// re-simulation reports centres in simulation metres, the design in the target frame (scaled by
/// `target.scale_target_per_m`, then rigidly aligned onto the target and mapped to the source's
/// y-down frame: both rigid), so the centres are compared by their pairwise distances, which the
/// rigid maps preserve; the only difference left is floating-point rounding of the alignment.
fn check_resimulation(d: &Value, out: &Path, tmp: &Path) {
    let result = tmp.join("r.json");
    let status = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .arg("simulate")
        .arg(out.join("design.json"))
        .arg("--out")
        .arg(&result)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "simulate design.json failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let r = read_json(&result);
    let v = &d["verification"];
    assert_eq!(r["steps"], v["steps"], "re-simulation took other steps");
    assert_eq!(r["settled"], v["settled"]);
    let scale = num(&d["target"]["scale_target_per_m"], "scale");
    let sim: Vec<[f64; 2]> = points(&r["centers"], "centers")
        .iter()
        .map(|p| [p[0] * scale, p[1] * scale])
        .collect();
    let design = points(&v["centers_target"], "centers_target");
    assert_eq!(sim.len(), design.len());
    let (a, b) = (distance_matrix(&sim), distance_matrix(&design));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs() / y.max(1e-12))
        .fold(0.0, f64::max);
    eprintln!("re-simulated pairwise centre distances agree to {worst:.1e} (relative)");
    assert!(
        worst < 1e-6,
        "re-simulated centres differ from the design's: relative {worst:e}"
    );
}

// Bounds: a little outside what the designs get now (seed 0, built-in fold table, fast
// verification), so that a real regression fails but re-tuning noise does not; the cell count and
// magnet force are what the search finds now, so a change of them is a change of the design.

/// Measured: 8 cells with 0.5 N magnets, Hausdorff 0.48 pitch, IoU 0.79, RMSD 0.09 pitch. The
/// arc needs about 19 degrees of turning per cell, which no cell makes (a cell turns about 0
/// degrees between opposite folds and 25 to 70 between like ones at 0.5 N), so the chain
/// approximates it by a polygon.
#[test]
fn arc_reaches_its_error_bound_and_resimulates() {
    design_and_check(
        "arc",
        &[],
        Expected {
            cells: 8,
            magnet_force_n: 0.5,
            max_hausdorff: 0.55,
            min_iou: 0.75,
        },
    );
}

/// Measured at the defaults (16 cells allowed): 8 cells with 0.5 N magnets, Hausdorff 0.52 pitch,
/// IoU 0.81, within the letter targets (Hausdorff 0.75, IoU 0.7).
#[test]
fn letter_l_reaches_its_error_bound_and_resimulates() {
    design_and_check(
        "L",
        &[],
        Expected {
            cells: 8,
            magnet_force_n: 0.5,
            max_hausdorff: 0.6,
            min_iou: 0.75,
        },
    );
}
