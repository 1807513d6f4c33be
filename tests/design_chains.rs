//! Several chains (`softfold design TARGET --chains K`, a target of several shapes): a picture of
//! two shapes is designed one chain per shape and `softfold simulate` folds both back to where
//! the assembly lays them; an H is cut into the fewest chains the fold table says meet both
//! tolerances, and climbs further for the target success; EPFL is four chains, each the letter's
//! own; `bench corpus --chains` counts them.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use image::{GrayImage, Luma};
use serde_json::Value;

/// `v` as a number.
fn num(v: &Value) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{v} should be a number"))
}

fn softfold(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .output()
        .unwrap()
}

fn succeed(args: &[&str]) -> String {
    let run = softfold(args);
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "softfold {args:?}: {stderr}");
    stderr
}

fn read(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn png(dir: &Path, name: &str, shape: impl Fn(u32, u32) -> bool) -> PathBuf {
    let img = GrayImage::from_fn(160, 120, |x, y| Luma([if shape(x, y) { 0 } else { 255 }]));
    let path = dir.join(name);
    img.save(&path).unwrap();
    path
}

fn points(v: &Value) -> Vec<[f64; 2]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [num(&p[0]), num(&p[1])])
        .collect()
}

/// Two bars of four cells: two chains, one per shape, each a full design within both tolerances
/// and laid where it was designed; simulated again, each folds as designed, its cells, moved
/// by its pose, lie where the assembly lays them, and their union scores as the design's.
#[test]
fn two_shapes_are_two_chains_and_fold_back_into_place() {
    let dir = tempfile::tempdir().unwrap();
    let two = png(dir.path(), "two.png", |x, y| {
        (10..100).contains(&x) && (10..30).contains(&y)
            || (40..130).contains(&x) && (80..100).contains(&y)
    });
    let out = dir.path().join("design");
    succeed(&[
        "design",
        two.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    for file in [
        "overlay.svg",
        "overlay.png",
        "assembly.svg",
        "assembly.png",
        "fold.gif",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let d = read(&out.join("design.json"));
    assert_eq!(
        d["chains_max"], 2,
        "one chain per shape, whatever --chains says"
    );
    let chains = d["chains"].as_array().unwrap();
    assert_eq!(chains.len(), 2);
    assert!(d["verification"]["within_tolerances"].as_bool().unwrap());
    let scale = num(&d["target"]["scale_target_per_m"]);
    for chain in chains {
        for field in [
            "cells",
            "magnet_force_n",
            "fabrication",
            "pose",
            "screening",
        ] {
            assert!(!chain[field].is_null(), "{field}");
        }
        let own = &chain["verification"];
        assert!(num(&own["hausdorff_pitch"]) <= 0.75 && num(&own["iou"]) >= 0.7);
        assert!(own["centers_target"].is_array() && own["cell_radius_target"].is_number());
    }
    let sim = dir.path().join("sim.json");
    succeed(&[
        "simulate",
        out.join("design.json").to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    let s = read(&sim);
    for (chain, fold) in chains.iter().zip(s["chains"].as_array().unwrap()) {
        assert_eq!(
            fold["steps"], chain["verification"]["steps"],
            "folds as designed"
        );
        let pose = &chain["pose"];
        let (sin, cos) = num(&pose["rotation_deg"]).to_radians().sin_cos();
        let t = points(&Value::Array(vec![pose["translation_target"].clone()]))[0];
        let placed = points(&chain["placed"]["centers_target"]);
        for (c, p) in points(&fold["centers"]).iter().zip(&placed) {
            let (x, y) = (scale * c[0], scale * c[1]);
            let world = [cos * x - sin * y + t[0], sin * x + cos * y + t[1]];
            // The picture's source frame is y down.
            let d = (world[0] - p[0]).hypot(world[1] + p[1]);
            assert!(d < 1e-6 * scale, "cell {c:?} lands {d} from {p:?}");
        }
        // Laid where the assembly lays it, the fold it was designed with keeps its pose.
        let laid = &fold["pose"];
        let close = |a: &Value, b: &Value| (num(a) - num(b)).abs() < 1e-9;
        assert!(close(&laid["rotation_deg"], &pose["rotation_deg"]));
        for i in 0..2 {
            let (a, b) = (
                &laid["translation_target"][i],
                &pose["translation_target"][i],
            );
            assert!(close(a, b), "translation {a} against {b}");
        }
    }
    // Folded as designed and laid so, the chains' union scores as the design's verification.
    let (v, designed) = (&s["verification"], &d["verification"]);
    for key in ["hausdorff_pitch", "iou", "pitch_target"] {
        assert!((num(&v[key]) - num(&designed[key])).abs() < 1e-9, "{key}");
    }
    assert_eq!(v["within_tolerances"], designed["within_tolerances"]);
    assert_eq!(v["cells"], designed["cells"]);
}

/// The two bars of four cells, designed by a short search with `--robustness` copies: without a
/// spread every copy is the design, each chain folded again (or predicted by the fold table) and
/// laid where the assembly lays it, so their union scores as the design's verification; with the
/// default spread each chain of a copy draws its own, and the copies are the same for any
/// `--jobs`.
#[test]
fn an_assemblys_copies_are_its_chains_fabricated_each_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let two = png(dir.path(), "two.png", |x, y| {
        (10..100).contains(&x) && (10..30).contains(&y)
            || (40..130).contains(&x) && (80..100).contains(&y)
    });
    let quick = r#""population": 12, "generations": 6, "screen_candidates": 2, "refine_rounds": 0,
        "verify_candidates": 1, "verify_refine_rounds": 0"#;
    let no_spread = r#""spread": {"softness_rel": 0, "magnet_force_rel": 0, "release_deg": 0,
        "drag_rate_per_s": [0.05, 0.05], "pivot_damping_rate_per_s": [2, 2]}"#;
    let design = |name: &str, config: String, jobs: &str| {
        let path = dir.path().join(format!("{name}.json"));
        std::fs::write(&path, config).unwrap();
        let out = dir.path().join(name);
        let stderr = succeed(&[
            "design",
            two.to_str().unwrap(),
            "--config",
            path.to_str().unwrap(),
            "--robustness",
            "3",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(stderr.contains("simulated copies: "), "{stderr}");
        let d = read(&out.join("design.json"));
        // Each copy's cells are dotted where it was laid: one teal dot per cell and copy.
        let svg = std::fs::read_to_string(out.join("overlay.svg")).unwrap();
        let cells: usize = d["chains"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["cells"].as_array().unwrap().len())
            .sum();
        assert_eq!(svg.matches(r##"fill="#008080""##).count(), 3 * cells);
        d
    };
    let d = design("none", format!("{{{quick}, {no_spread}}}"), "2");
    let (v, r) = (&d["verification"], &d["robustness"]["simulated"]);
    assert_eq!(r["copies"], 3);
    // The fold table's copies are the design too: each chain's prediction laid onto its fold.
    let e = &d["robustness"]["estimate"];
    assert_eq!(e["copies"], 500);
    assert!((num(&e["median_iou"]) - num(&v["iou"])).abs() < 1e-9, "{e}");
    assert!((num(&e["median_hausdorff_pitch"]) - num(&v["hausdorff_pitch"])).abs() < 1e-9);
    assert_eq!(e["within"] == 500, v["within_tolerances"] == true);
    for copy in r["per_copy"].as_array().unwrap() {
        for key in ["hausdorff_pitch", "iou"] {
            assert!(
                (num(&copy[key]) - num(&v[key])).abs() < 1e-9,
                "{key}: {copy}"
            );
        }
        assert_eq!(copy["within_tolerance"], v["within_tolerances"]);
        for (laid, chain) in copy["centers_target"]
            .as_array()
            .unwrap()
            .iter()
            .zip(d["chains"].as_array().unwrap())
        {
            let (laid, placed) = (points(laid), points(&chain["placed"]["centers_target"]));
            for (a, b) in laid.iter().zip(&placed) {
                assert!(
                    (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6,
                    "{a:?} laid where {b:?} is placed"
                );
            }
        }
    }

    let spread = |jobs| design(&format!("jobs{jobs}"), format!("{{{quick}}}"), jobs);
    let (one, two_jobs) = (spread("1"), spread("2"));
    assert_eq!(
        one["robustness"], two_jobs["robustness"],
        "the same for any --jobs"
    );
    let r = &one["robustness"]["simulated"];
    let copies = r["per_copy"].as_array().unwrap();
    let within = copies
        .iter()
        .filter(|c| c["within_tolerance"] == true)
        .count();
    assert_eq!(r["within"], within);
    let [lo, hi] = [num(&r["interval_95"][0]), num(&r["interval_95"][1])];
    assert!(lo <= num(&r["within_fraction"]) && num(&r["within_fraction"]) <= hi);
    for copy in copies {
        let draws = copy["draws"].as_array().unwrap();
        assert_eq!(draws.len(), 2, "a draw per chain");
        assert_ne!(draws[0], draws[1], "each chain fabricated on its own");
        let factor = num(&draws[0]["magnet_force_factor"]);
        assert!((0.9..=1.1).contains(&factor), "{factor}");
    }
    assert!(num(&one["timing"]["robustness_s"]) > 0.0);
}

/// The corpus's sans H walks two strokes twice as one chain. With up to three chains at 0.5 and
/// 1.5 N it is cut into three, one count after another: one and two are predicted to miss,
/// three to meet both tolerances, with no stroke walked twice; with up to two it stays short of
/// them. With the 3 N fallback, whose like folds turn further, two chains meet both (each
/// chain of the shape at 3 N), but laid side by side they overlap by more than a quarter pitch:
/// the ladder expects none of their copies to lie as planned and takes the three.
#[test]
fn an_h_is_cut_into_the_fewest_chains_that_meet_both() {
    let dir = tempfile::tempdir().unwrap();
    let h = "targets/corpus/sans-H.png";
    let weak = dir.path().join("weak.json");
    std::fs::write(&weak, r#"{"magnet_forces_n": [0.5, 1.5]}"#).unwrap();
    let predict = |chains: &str, config: Option<&Path>, name: &str| {
        let out = dir.path().join(name);
        let mut args = vec!["design", h, "--chains", chains, "--predict-only"];
        if let Some(config) = config {
            args.extend(["--config", config.to_str().unwrap()]);
        }
        args.extend(["--out", out.to_str().unwrap()]);
        let stderr = succeed(&args);
        let p = read(&out.join("prediction.json"));
        assert!(
            !stderr.contains("hint: "),
            "several chains need no hint: {stderr}"
        );
        p
    };
    // One chain misses, and says that several may not.
    let one = dir.path().join("one");
    let stderr = succeed(&[
        "design",
        h,
        "--predict-only",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert!(
        stderr.contains("hint: one chain misses the tolerances here; --chains 3"),
        "{stderr}"
    );
    let p = predict("3", Some(&weak), "three");
    assert_eq!(p["chains"].as_array().unwrap().len(), 3);
    assert!(p["verification"]["within_tolerances"].as_bool().unwrap());
    let attempts = p["shapes"][0]["attempts"].as_array().unwrap();
    let met: Vec<bool> = attempts
        .iter()
        .map(|a| a["predicted"]["within_tolerances"].as_bool().unwrap())
        .collect();
    assert_eq!(met, [false, false, true]);
    assert_eq!(attempts[0]["doubling_back"], 1);
    assert_eq!(attempts[2]["doubling_back"], 0);
    let overlap = p["verification"]["overlap"]["depth_pitch"]
        .as_f64()
        .unwrap_or(0.0);
    assert!(overlap <= 0.25, "chains overlap by {overlap} pitch");
    let p = predict("2", Some(&weak), "two");
    assert_eq!(p["chains"].as_array().unwrap().len(), 2);
    assert!(!p["verification"]["within_tolerances"].as_bool().unwrap());
    let p = predict("3", None, "fallback");
    let two = &p["shapes"][0]["attempts"][1];
    assert!(two["predicted"]["within_tolerances"].as_bool().unwrap());
    assert_eq!(two["magnet_force_n"], 3.0);
    assert!(
        num(&two["predicted"]["overlap"]["depth_pitch"]) > 0.25,
        "{two}"
    );
    assert_eq!(p["chains"].as_array().unwrap().len(), 3);
    assert!(p["verification"]["within_tolerances"].as_bool().unwrap());
    let overlap = p["verification"]["overlap"]["depth_pitch"]
        .as_f64()
        .unwrap_or(0.0);
    assert!(overlap <= 0.25, "chains overlap by {overlap} pitch");
}

/// The ladder climbs for success, not only for the tolerances: E folds within both as one chain,
/// but where the target success is above what the fold table expects of that chain's copies,
/// the ladder cuts it into more chains, and takes the fewest that reach the target (else the
/// count within both tolerances of the highest expected success; chains overlapping deeply
/// expect none). Every count within both tolerances carries its expected success; a count that
/// misses carries none.
#[test]
fn a_shape_climbs_to_the_fewest_chains_expected_to_survive_the_spread() {
    let dir = tempfile::tempdir().unwrap();
    let predict = |target_success: f64| {
        let config = dir.path().join(format!("{target_success}.json"));
        std::fs::write(
            &config,
            format!(r#"{{"target_success": {target_success}}}"#),
        )
        .unwrap();
        let out = dir.path().join(format!("{target_success}"));
        succeed(&[
            "design",
            "E",
            "--chains",
            "3",
            "--predict-only",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        read(&out.join("prediction.json"))
    };
    // (chains, within both, expected success as ranked) of every count tried, and the count
    // chosen. Chains that overlap by more than a quarter pitch rank as expecting no success.
    let ladder = |p: &Value| {
        let tried: Vec<(usize, bool, Option<f64>)> = p["shapes"][0]["attempts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                let within = a["predicted"]["within_tolerances"].as_bool().unwrap();
                let success = a.get("predicted_success").map(num);
                assert_eq!(success.is_some(), within, "{a}");
                assert!(success.is_none_or(|s| (0.0..=1.0).contains(&s)), "{a}");
                let overlap = a["predicted"]["overlap"]["depth_pitch"].as_f64();
                let ranked = success.map(|s| if overlap > Some(0.25) { 0.0 } else { s });
                (a["chains"].as_u64().unwrap() as usize, within, ranked)
            })
            .collect();
        (tried, p["chains"].as_array().unwrap().len())
    };
    let (tried, chosen) = ladder(&predict(0.9));
    let one_chain = tried[0].2.expect("E as one chain is predicted within both");
    if one_chain >= 0.9 {
        assert_eq!((tried.len(), chosen), (1, 1), "{tried:?}");
    }
    let target = 0.999;
    assert!(one_chain < target, "{tried:?}");
    let (tried, chosen) = ladder(&predict(target));
    // One chain alone, short of that success, points to several.
    let config = dir.path().join(format!("{target}.json"));
    let out = dir.path().join("one");
    let stderr = succeed(&[
        "design",
        "E",
        "--predict-only",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        stderr.contains("hint: one chain is expected to survive the fabrication spread in"),
        "{stderr}"
    );
    assert!(tried.len() > 1, "the ladder should climb: {tried:?}");
    let reaching = tried
        .iter()
        .find(|(_, within, s)| *within && s.is_some_and(|s| s >= target));
    let most = tried
        .iter()
        .filter_map(|&(n, _, s)| Some((n, s?)))
        .reduce(|a, b| if b.1 > a.1 { b } else { a });
    let expected = reaching.map(|r| r.0).or(most.map(|m| m.0)).unwrap();
    assert_eq!(chosen, expected, "{tried:?}");
    if reaching.is_none() {
        assert_eq!(
            tried.len(),
            3,
            "a shape short of the target climbs to the budget: {tried:?}"
        );
    }
}

/// An assembly of one chain is fabricated as the chain's own design is: its first chain draws
/// the one-chain design's copies, so the fold table's estimate for the assembly is the chain's
/// own (the corpus's sans C, one chain on the IoU bound, with no success asked so that the
/// ladder stops at one chain).
#[test]
fn an_assembly_of_one_chain_is_estimated_as_its_chain() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("any-success.json");
    std::fs::write(&config, r#"{"target_success": 0}"#).unwrap();
    let out = dir.path().join("sans-C");
    succeed(&[
        "design",
        "targets/corpus/sans-C.png",
        "--chains",
        "2",
        "--predict-only",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let p = read(&out.join("prediction.json"));
    assert_eq!(p["chains"].as_array().unwrap().len(), 1);
    let own = num(&p["shapes"][0]["attempts"][0]["predicted_success"]);
    assert!(0.0 < own && own < 1.0, "{own}: too sure to compare");
    let estimate = &p["robustness"]["estimate"];
    assert_eq!(num(&estimate["within_fraction"]), own, "{estimate}");
}

/// EPFL: four chains, one per letter, each the letter's own prediction to the bit, and their
/// assembly scored against the whole logo.
#[test]
fn epfl_is_four_chains_each_the_letters_own() {
    let dir = tempfile::tempdir().unwrap();
    let epfl = dir.path().join("epfl");
    succeed(&[
        "design",
        "EPFL",
        "--chains",
        "4",
        "--predict-only",
        "--out",
        epfl.to_str().unwrap(),
    ]);
    let p = read(&epfl.join("prediction.json"));
    let chains = p["chains"].as_array().unwrap();
    let shapes: Vec<&str> = chains
        .iter()
        .map(|c| c["shape"].as_str().unwrap())
        .collect();
    assert_eq!(shapes, ["E", "P", "F", "L"]);
    for letter in ["E", "L"] {
        let alone = dir.path().join(letter);
        succeed(&[
            "design",
            letter,
            "--predict-only",
            "--out",
            alone.to_str().unwrap(),
        ]);
        let own = read(&alone.join("prediction.json"));
        let chain = chains.iter().find(|c| c["shape"] == letter).unwrap();
        assert_eq!(chain["cells"], own["cells"], "{letter}");
        assert_eq!(chain["predicted"], own["predicted"], "{letter}");
    }
    let v = &p["verification"];
    assert_eq!(
        v["cells"],
        chains
            .iter()
            .map(|c| c["cells"].as_array().unwrap().len())
            .sum::<usize>()
    );
    assert!(num(&v["iou"]) > 0.0 && v["hausdorff_pitch"].is_number());
}

/// `bench corpus --chains` designs as `design --chains` does and says how many chains each
/// target used.
#[test]
fn bench_corpus_counts_the_chains() {
    let dir = tempfile::tempdir().unwrap();
    let corpus = dir.path().join("corpus");
    std::fs::create_dir(&corpus).unwrap();
    std::fs::copy("targets/corpus/sans-T.png", corpus.join("sans-T.png")).unwrap();
    let report = dir.path().join("report.json");
    let run = softfold(&[
        "bench",
        "corpus",
        "--corpus",
        corpus.to_str().unwrap(),
        "--chains",
        "3",
        "--predict-only",
        "--out",
        report.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let table = String::from_utf8_lossy(&run.stdout);
    assert!(table.contains("| chains |"), "{table}");
    assert!(
        table.contains("| sans-T | doubles back 1x | 2 |"),
        "{table}"
    );
    let r = read(&report);
    assert_eq!(r["rows"][0]["chains"], 2);
    assert_eq!(r["rows"][0]["outcome"], "assembled");
    // The assembly's success under the spread is the fold table's estimate for its union.
    let success = num(&r["rows"][0]["success_under_spread"]);
    assert!((0.0..=1.0).contains(&success), "{success}");
    let robust = success >= 0.9 && r["rows"][0]["success"] == true;
    assert_eq!(r["robust_succeeded"], usize::from(robust));
}

/// The corpus's serif E cut into two chains: the union meets both tolerances on the IoU bound
/// (0.700), and the fold table's estimate for its copies' union is short of the 90 % asked, which
/// the prediction warns of in the estimate's own numbers.
#[test]
fn an_assembly_short_of_the_target_success_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("serif-E");
    let stderr = succeed(&[
        "design",
        "targets/corpus/serif-E.png",
        "--chains",
        "3",
        "--cells",
        "20",
        "--predict-only",
        "--out",
        out.to_str().unwrap(),
    ]);
    let p = read(&out.join("prediction.json"));
    assert!(p["verification"]["within_tolerances"].as_bool().unwrap());
    let estimate = &p["robustness"]["estimate"];
    let fraction = num(&estimate["within_fraction"]);
    assert!(fraction < 0.9, "{estimate}");
    let warning = p["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["kind"] == "assembly_below_target_success")
        .unwrap_or_else(|| panic!("{}", p["warnings"]));
    assert_eq!(num(&warning["estimated"]), fraction);
    let below = num(&warning["below_iou"]) * num(&estimate["copies"]);
    assert!((below - num(&estimate["below_iou"])).abs() < 1e-9);
    assert!(
        stderr.contains("of the assembly's fabricated copies to fold within both tolerances"),
        "{stderr}"
    );
}

/// Bad requests are refused in one line before any work.
#[test]
fn chains_flags_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    for (args, word) in [
        (vec!["design", "L", "--chains", "0"], "chains"),
        (
            vec!["design", "L", "--chains", "2", "--robustness", "300"],
            "--robustness",
        ),
    ] {
        let mut args = args.clone();
        args.extend(["--out", out.to_str().unwrap()]);
        let run = softfold(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(word) && stderr.trim().lines().count() == 1,
            "{stderr}"
        );
        assert!(!out.exists(), "nothing written");
    }
}

/// An i: its dot is a stub of centreline far shorter than a cell, which one chain cannot fold
/// and which had refused the whole target; it gets one cell laid on it, the stem a chain.
#[test]
fn an_i_has_its_dot_laid_as_one_cell() {
    let dir = tempfile::tempdir().unwrap();
    let i = png(dir.path(), "i.png", |x, y| {
        (70..92).contains(&x) && ((8..34).contains(&y) || (44..112).contains(&y))
    });
    let out = dir.path().join("i");
    succeed(&[
        "design",
        i.to_str().unwrap(),
        "--predict-only",
        "--out",
        out.to_str().unwrap(),
    ]);
    let p = read(&out.join("prediction.json"));
    let chains = p["chains"].as_array().unwrap();
    assert_eq!(chains.len(), 2);
    let laid: Vec<&Value> = chains.iter().filter(|c| !c["laid"].is_null()).collect();
    assert_eq!(laid.len(), 1, "the dot alone is laid");
    assert_eq!(laid[0]["cells"].as_array().unwrap().len(), 1);
    let v = &p["verification"];
    assert!(num(&v["hausdorff_pitch"]) <= 0.75 && num(&v["iou"]) >= 0.7);
}

/// A piece kept near the pitch of its shape's longest chain (`Target::with_design_pitch`): every
/// layout its design plans lies within `DESIGN_PITCH_FREEDOM` of that pitch (here 1.4 stroke
/// widths), where on its own the design tries pitches farther from it.
#[test]
fn a_piece_at_a_design_pitch_keeps_its_layouts_near_it() {
    use softfold::design::layout::DESIGN_PITCH_FREEDOM;
    use softfold::design::{plan_layouts, DesignConfig};
    use softfold::shape::Target;
    let dir = tempfile::tempdir().unwrap();
    let bar = png(dir.path(), "bar.png", |x, y| {
        (10..150).contains(&x) && (50..66).contains(&y)
    });
    let bar = Target::load(bar.to_str().unwrap()).unwrap();
    let width = bar.stroke_width().unwrap();
    let cfg = DesignConfig::default();
    let pitches = |t: &Target| -> Vec<f64> {
        plan_layouts(t, &cfg)
            .unwrap()
            .iter()
            .map(|l| l.pitch)
            .collect()
    };
    let free = pitches(&bar);
    let pitch = 1.4 * width;
    let off = |p: f64| (p / pitch).ln().abs();
    let window = (1.0 + DESIGN_PITCH_FREEDOM).ln() + 1e-12;
    assert!(free.iter().any(|&p| off(p) > window), "{free:?}");
    let kept = pitches(&bar.clone().with_design_pitch(pitch));
    assert!(!kept.is_empty());
    assert!(
        kept.iter().all(|&p| off(p) <= window),
        "{kept:?} near {pitch}"
    );
    assert!(
        kept.len() >= cfg.forces_searched().len(),
        "a layout per force"
    );
}

/// Two separate bars, 16 and 10 pixels wide, one above the other: two.png in `dir`.
fn unlike_bars(dir: &Path) -> PathBuf {
    png(dir, "two.png", |x, y| {
        (10..100).contains(&x) && (10..26).contains(&y)
            || (30..150).contains(&x) && (80..90).contains(&y)
    })
}

/// Two separate bars, 16 and 10 pixels wide: each designed alone picks cells about its own
/// width, and drawn at one scale (they are the same cells) one bar's cells are too large or too
/// small, so their union misses. The shapes are then designed again near one pitch (the layout
/// pitch of the chain that fits worst where the union lays it): the redesigned shape's chain
/// keeps within `DESIGN_PITCH_FREEDOM` of it, and that union, kept, meets both tolerances.
#[test]
fn separate_shapes_whose_union_misses_are_designed_again_near_one_pitch() {
    use softfold::design::layout::DESIGN_PITCH_FREEDOM;
    let dir = tempfile::tempdir().unwrap();
    let two = unlike_bars(dir.path());
    let out = dir.path().join("prediction");
    succeed(&[
        "design",
        two.to_str().unwrap(),
        "--predict-only",
        "--out",
        out.to_str().unwrap(),
    ]);
    let p = read(&out.join("prediction.json"));
    let one = &p["one_pitch"];
    assert!(one.is_object(), "the own pitches' union missed: {p}");
    let own = &one["own_pitches"];
    assert!(!own["within_tolerances"].as_bool().unwrap());
    assert!(one["kept"].as_bool().unwrap());
    let misfit = |s: &Value| num(&s["hausdorff_pitch"]) + (1.0 - num(&s["iou"]));
    assert!(misfit(&one["near_pitch"]) < misfit(own) - 0.2, "{one}");
    assert!(one["near_pitch"]["within_tolerances"].as_bool().unwrap());
    assert_eq!(&p["verification"], &one["near_pitch"], "the kept union");
    let pitch = num(&one["pitch_target"]);
    let chains = p["chains"].as_array().unwrap();
    let window = (1.0 + DESIGN_PITCH_FREEDOM).ln() + 1e-12;
    for chain in chains {
        let own = num(&chain["target"]["pitch_target"]);
        assert!((own / pitch).ln().abs() <= window, "{own} near {pitch}");
    }
    let redesigned = one["redesigned"].as_array().unwrap();
    assert_eq!(redesigned.len(), 1, "the reference's shape is kept");
}

/// The same two bars designed and simulated (one magnet force, no correction rounds): before
/// simulating the redesign near one pitch, the fold table predicts both unions, and the shapes
/// are designed again because the one near the pitch is predicted to miss fewer tolerances; the
/// simulated union near the pitch is the assembly.
#[test]
fn a_simulated_redesign_near_one_pitch_is_asked_of_the_fold_table_first() {
    let dir = tempfile::tempdir().unwrap();
    let two = unlike_bars(dir.path());
    let config = dir.path().join("small.json");
    std::fs::write(
        &config,
        r#"{"magnet_forces_n": [1.5], "refine_rounds": 0, "verify_refine_rounds": 0}"#,
    )
    .unwrap();
    let out = dir.path().join("design");
    succeed(&[
        "design",
        two.to_str().unwrap(),
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let d = read(&out.join("design.json"));
    let one = &d["one_pitch"];
    let predicted = &one["predicted"];
    assert!(
        !predicted["own_pitches"]["within_tolerances"]
            .as_bool()
            .unwrap(),
        "{one}"
    );
    assert!(predicted["near_pitch"]["within_tolerances"]
        .as_bool()
        .unwrap());
    assert!(predicted["fewer_misses_near"].as_bool().unwrap());
    assert!(!one["own_pitches"]["within_tolerances"].as_bool().unwrap());
    assert!(one["kept"].as_bool().unwrap());
    assert_eq!(
        &d["verification"], &one["near_pitch"],
        "the simulated union kept"
    );
    assert_ne!(
        &one["near_pitch"], &predicted["near_pitch"],
        "simulated, not the prediction"
    );
}
