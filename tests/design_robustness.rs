//! Designs that survive fabrication: the fold table's estimate of a design's success under the
//! fabrication spread, checked against the design's own simulated copies (`--robustness`), and
//! the copies' clouds in the overlay. One small design (the arc, 8 cells, a short search) serves
//! every check.
use std::path::Path;
use std::sync::OnceLock;

use serde_json::Value;
use softfold::characterize::FoldModel;
use softfold::design::estimate::{estimate, predicted_scores, Judged};
use softfold::design::evolve::{Candidate, Search};
use softfold::design::layout::Layout;
use softfold::design::spread::{FabricationSpread, SpreadDraw};
use softfold::design::verify::ShapeScore;
use softfold::design::DesignConfig;
use softfold::shape::Target;
use softfold::sim::cell::pressure_constant_for_softness;
use softfold::sim::FoldDirection;

use crate::common;
use common::design;

/// Copies simulated.
const COPIES: usize = 4;

/// A short search: the checks are of the copies, not of the design.
const QUICK: &str = r#"{"population": 12, "generations": 6, "screen_candidates": 2,
    "refine_rounds": 0, "verify_candidates": 1, "verify_refine_rounds": 0}"#;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// design.json of the arc designed with `--robustness COPIES`, and the overlay's SVG: designed
/// once for every test of this file.
fn designed() -> &'static (Value, String) {
    static DESIGNED: OnceLock<(Value, String)> = OnceLock::new();
    DESIGNED.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("design_robustness");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        design_arc(&dir)
    })
}

fn design_arc(dir: &Path) -> (Value, String) {
    let config = dir.join("quick.json");
    std::fs::write(&config, QUICK).unwrap();
    let out = dir.join("out");
    let copies = COPIES.to_string();
    let (code, stderr) = design(
        "arc",
        &out,
        &[
            "--cells",
            "8",
            "--seed",
            "3",
            "--robustness",
            &copies,
            "--config",
            config.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("success under the spread, by the fold table"),
        "{stderr}"
    );
    assert!(stderr.contains("simulated copies: "), "{stderr}");
    let text = std::fs::read_to_string(out.join("design.json")).unwrap();
    let svg = std::fs::read_to_string(out.join("overlay.svg")).unwrap();
    (serde_json::from_str(&text).unwrap(), svg)
}

/// The design's search problem and its chosen candidate, rebuilt from design.json: what the
/// fold table's estimate judges.
struct Rebuilt {
    target: Target,
    cfg: DesignConfig,
    layout: Layout,
    candidate: Candidate,
    placed: ShapeScore,
    scale: f64,
    softness: Vec<f64>,
}

impl Rebuilt {
    fn new(d: &Value) -> Self {
        let target = Target::load("arc").unwrap();
        let cfg: DesignConfig = serde_json::from_value(d["parameters"].clone()).unwrap();
        let cells = d["cells"].as_array().unwrap();
        let trim: [f64; 2] =
            serde_json::from_value(d["target"]["path_trim_pitches"].clone()).unwrap();
        let force = num(&d["magnet_force_n"]);
        let layout = Layout::new(&target, cells.len(), trim, force).unwrap();
        let directions: Vec<FoldDirection> =
            serde_json::from_value(d["directions"].clone()).unwrap();
        let softness: Vec<f64> = cells.iter().map(|c| num(&c["softness"])).collect();
        let log_c = softness
            .iter()
            .map(|&s| pressure_constant_for_softness(s).unwrap().ln())
            .collect();
        let v = &d["verification"];
        let placed = ShapeScore {
            centers_target: serde_json::from_value(v["centers_target"].clone()).unwrap(),
            cell_radius_target: num(&v["cell_radius_target"]),
            rmsd_pitch: num(&v["rmsd_pitch"]),
            hausdorff_pitch: num(&v["hausdorff_pitch"]),
            hausdorff_farthest_target: [0.0; 2],
            iou: num(&v["iou"]),
            membrane_iou: None,
            deepest_uncovered: None,
            entropy_bits: 0.0,
            scale_factor: 1.0,
        };
        Self {
            target,
            cfg,
            layout,
            candidate: Candidate {
                layout: 0,
                directions,
                log_c,
            },
            placed,
            scale: num(&d["target"]["scale_target_per_m"]),
            softness,
        }
    }

    fn search<'a>(&'a self, cfg: &'a DesignConfig) -> Search<'a> {
        Search {
            model: FoldModel::builtin().unwrap(),
            layouts: vec![self.layout.clone()],
            centreline: self.target.centreline_polylines(),
            target: &self.target,
            cfg,
            rest_pitch_m: cfg.sim.rest_pitch(),
        }
    }

    fn judged(&self) -> Judged<'_> {
        Judged {
            candidate: &self.candidate,
            placed: &self.placed,
            scale: self.scale,
        }
    }
}

#[test]
fn the_fold_tables_estimate_agrees_with_the_simulated_copies() {
    let (d, svg) = designed();
    let rebuilt = Rebuilt::new(d);
    let search = rebuilt.search(&rebuilt.cfg);
    let r = &d["robustness"];
    let cells = rebuilt.softness.len();

    // The table predicts each simulated copy, from its softness and force alone (not its release
    // bends and damping), about as it folded: measured within 0.005 IoU and 0.002 pitch.
    let copies = r["simulated"]["per_copy"].as_array().unwrap();
    assert_eq!(copies.len(), COPIES);
    let force = num(&d["magnet_force_n"]);
    let draws: Vec<SpreadDraw> = copies
        .iter()
        .map(|c| SpreadDraw {
            softness_factor: c["softness_m_per_n"]
                .as_array()
                .unwrap()
                .iter()
                .zip(&rebuilt.softness)
                .map(|(s, nominal)| num(s) / nominal)
                .collect(),
            magnet_force_factor: num(&c["magnet_force_n"]) / force,
            ..SpreadDraw::nominal(cells, &rebuilt.cfg.sim)
        })
        .collect();
    let predicted = predicted_scores(&search, rebuilt.judged(), &draws).unwrap();
    for (copy, (h, iou)) in copies.iter().zip(&predicted) {
        let (sim_h, sim_iou) = (num(&copy["hausdorff_pitch"]), num(&copy["iou"]));
        assert!(
            (h - sim_h).abs() < 0.02 && (iou - sim_iou).abs() < 0.015,
            "table {h:.3} / {iou:.3} against simulated {sim_h:.3} / {sim_iou:.3}"
        );
    }

    // The reported estimate is the table's over `estimate_samples` copies, and this arc, well
    // within both tolerances, survives in both.
    let e = &r["estimate"];
    assert_eq!(num(&e["samples"]) as usize, rebuilt.cfg.estimate_samples);
    let fraction = num(&e["fraction"]);
    let simulated = &r["simulated"];
    assert!(fraction > 0.95, "{e}");
    assert_eq!(simulated["within"], COPIES);
    let lo = num(&simulated["interval_95"][0]);
    assert_eq!(
        simulated["estimate_inside_interval"].as_bool(),
        Some(fraction >= lo)
    );

    // Each copy's cells are dotted where it was scored: one teal dot per cell and copy.
    let dots = svg.matches(r##"fill="#008080""##).count();
    assert_eq!(dots, COPIES * cells, "teal dots in the overlay");
}

/// With no spread every copy is the design itself: the table lays it exactly onto the judged
/// fold, so it scores as the fold did and the estimate is the fold's own verdict; a wider
/// softness spread spreads the copies' scores more.
#[test]
fn without_a_spread_every_copy_is_the_design() {
    let (d, _) = designed();
    let rebuilt = Rebuilt::new(d);
    let none = DesignConfig {
        spread: FabricationSpread {
            softness_rel: 0.0,
            magnet_force_rel: 0.0,
            release_deg: 0.0,
            ..FabricationSpread::default()
        },
        ..rebuilt.cfg.clone()
    };
    let search = rebuilt.search(&none);
    let e = estimate(&search, rebuilt.judged(), 50, true).unwrap();
    let (h, iou) = (rebuilt.placed.hausdorff_pitch, rebuilt.placed.iou);
    assert!((e.median_hausdorff_pitch - h).abs() < 1e-9, "{e:?}");
    assert!((e.median_iou - iou).abs() < 1e-9, "{e:?}");
    let within = rebuilt.cfg.within_tolerance(h, iou);
    assert_eq!(e.fraction, if within { 1.0 } else { 0.0 });
    assert_eq!(e.clamped_values, 0);

    let spread_iou = |rel: f64| {
        let cfg = DesignConfig {
            spread: FabricationSpread {
                softness_rel: rel,
                magnet_force_rel: 0.0,
                ..FabricationSpread::default()
            },
            ..rebuilt.cfg.clone()
        };
        let e = estimate(&rebuilt.search(&cfg), rebuilt.judged(), 200, true).unwrap();
        let s = e.sensitivity.unwrap();
        s.cells.iter().map(|c| c.iou_sd).sum::<f64>()
    };
    let (narrow, wide) = (spread_iou(0.05), spread_iou(0.3));
    assert!(wide > 2.0 * narrow, "{narrow} against {wide}");
}
