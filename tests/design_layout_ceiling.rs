//! The layout ceiling: a layout's points taken as a chain folded exactly onto them. Before any
//! fold it says whether a target can be covered within the tolerances, and where it cannot.
use softfold::characterize::FoldModel;
use softfold::design::ceiling::{layout_ceilings, LayoutCeiling};
use softfold::design::layout::Layout;
use softfold::design::placement::Placement;
use softfold::design::{plan_layouts, DesignConfig};
use softfold::shape::{Frame, Mask, SourceKind, Target};

use crate::common;
use common::{refused, stdout_json};

/// Stroke width of the test targets, px.
const WIDTH_PX: usize = 24;

/// A vertical bar `WIDTH_PX` wide and 8 widths long in a margin; with `foot`, a square block
/// two widths wide at its bottom, as a ball terminal: wider than any cell.
fn bar(foot: bool) -> Target {
    let w = WIDTH_PX;
    let mask = Mask::from_fn(5 * w, 10 * w, |c, r| {
        let stem = (2 * w..3 * w).contains(&c) && (w..9 * w).contains(&r);
        let block = foot && (3 * w / 2..7 * w / 2).contains(&c) && (7 * w..9 * w).contains(&r);
        stem || block
    });
    let frame = Frame {
        origin: [0.0, 0.0],
        pixel_size: 1.0,
    };
    let name = if foot { "bar-with-foot" } else { "bar" };
    Target::from_mask(name, SourceKind::Mask, mask, frame).unwrap()
}

/// Every planned layout of `target` at the default parameters, with its ceiling.
fn ceilings(target: &Target) -> Vec<(Layout, LayoutCeiling)> {
    ceilings_placed(target, DesignConfig::default().placement())
}

/// The layouts' own points, not moved: where a test needs to know them.
fn unplaced() -> Placement {
    Placement {
        scale_range: (1.0, 1.0),
        goal: None,
    }
}

/// [`ceilings`], the layouts' points placed on the target as `placement` says.
fn ceilings_placed(target: &Target, placement: Placement) -> Vec<(Layout, LayoutCeiling)> {
    let layouts = plan_layouts(target, &DesignConfig::default()).unwrap();
    let model = FoldModel::builtin().unwrap();
    let centreline = target.centreline_polylines();
    let ceilings = layout_ceilings(&layouts, model, (target, &centreline), placement).unwrap();
    layouts.into_iter().zip(ceilings).collect()
}

fn best(ceilings: &[(Layout, LayoutCeiling)]) -> &(Layout, LayoutCeiling) {
    ceilings
        .iter()
        .max_by(|a, b| a.1.iou.total_cmp(&b.1.iou))
        .unwrap()
}

#[test]
fn a_bar_one_cell_wide_is_covered_by_its_layouts() {
    let cfg = DesignConfig::default();
    let all = ceilings(&bar(false));
    let (_, top) = best(&all);
    assert!(
        cfg.within_tolerance(top.hausdorff_pitch, top.iou),
        "{top:?}"
    );
    for (layout, c) in &all {
        assert_eq!(c.cells, layout.cells());
        assert!(c.iou > 0.0 && c.iou <= 1.0, "{c:?}");
    }
    // Placed as they are, whatever covers the bar best.
    for (_, c) in &ceilings_placed(&bar(false), unplaced()) {
        // Only the gaps between round cells and the bar's square ends are left uncovered, and
        // the path a layout trims off its ends.
        let depth = c.deepest_uncovered.map_or(0.0, |u| u.depth_pitch);
        let trim = c.trim_pitches[0].max(c.trim_pitches[1]);
        assert!(depth < 0.3 + trim, "{c:?}");
    }
}

#[test]
fn a_foot_wider_than_the_cells_is_where_the_layouts_miss() {
    let plain = ceilings(&bar(false));
    let footed = ceilings(&bar(true));
    let (_, with_foot) = best(&footed);
    assert!(best(&plain).1.iou - with_foot.iou > 0.05, "{with_foot:?}");
    let w = WIDTH_PX as f64;
    for (_, c) in &ceilings_placed(&bar(true), unplaced()) {
        let u = c.deepest_uncovered.expect("the foot is uncovered");
        let [x, y] = u.at_source;
        // In the foot, beside the stem, and farther from every cell than the plain bar's gaps.
        assert!((7.0 * w..9.0 * w).contains(&y), "{c:?}");
        assert!(!(2.0 * w..3.0 * w).contains(&x), "{c:?}");
        assert!(u.depth_pitch > 0.3, "{c:?}");
    }
}

#[test]
fn the_deepest_uncovered_point_is_outside_every_cell_by_its_depth() {
    let target = bar(true);
    // At the layout's own points, which the test knows.
    for (layout, c) in ceilings_placed(&target, unplaced()) {
        let u = c.deepest_uncovered.unwrap();
        let p = target.from_source(u.at_source);
        let nearest = layout
            .points
            .iter()
            .map(|q| (p[0] - q[0]).hypot(p[1] - q[1]))
            .fold(f64::INFINITY, f64::min);
        let depth = nearest / layout.pitch - c.radius_pitch;
        assert!((depth - u.depth_pitch).abs() < 1e-9, "{depth} vs {c:?}");
    }
}

/// The ceiling's cells are as large against their pitch as the fold table's folds pack them:
/// never apart (a pivot holds neighbours at most touching, radius/pitch at least 1/2) and
/// closer only by how far their membranes flatten against each other.
#[test]
fn the_cell_radius_of_a_ceiling_is_that_of_folded_neighbours() {
    let model = FoldModel::builtin().unwrap();
    let rest_pitch_m = 2.0 * model.table().generated_with.sim.cell_outer_radius();
    for force in model.table().magnet_forces_n.clone() {
        let (shortest, longest) = model.pitch_range_m(force).unwrap();
        assert!(shortest > 0.7 * rest_pitch_m, "{force} N: {shortest}");
        assert!(
            shortest < longest && longest <= 1.001 * rest_pitch_m,
            "{force} N: {longest}"
        );
    }
    for (_, c) in ceilings(&bar(true)) {
        assert!((0.5..0.7).contains(&c.radius_pitch), "{c:?}");
    }
}

/// `softfold targets X --ceilings N` scores the layouts of 3 to N cells before any design, and
/// names the counts the design would try, or why it refuses the target.
#[test]
fn targets_reports_the_ceiling_of_every_cell_count() {
    let cfg = DesignConfig::default();
    let e = stdout_json(["targets", "E", "--ceilings", "16", "--json"]);
    let c = &e["layout_ceilings"];
    let by_count = c["by_count"].as_array().unwrap();
    let counts: Vec<u64> = by_count
        .iter()
        .map(|b| b["cells"].as_u64().unwrap())
        .collect();
    // Counts in order, each once; a layout whose end comes back onto the chain (the E's middle
    // arm at some pitches) drops that end's cells, so some counts are not seen.
    assert!(counts.windows(2).all(|w| w[0] < w[1]), "{counts:?}");
    assert!(counts[0] >= 3 && counts.last() == Some(&16), "{counts:?}");
    for b in by_count {
        let (h, iou) = (
            b["hausdorff_pitch"].as_f64().unwrap(),
            b["iou"].as_f64().unwrap(),
        );
        assert_eq!(b["meets_tolerances"], cfg.within_tolerance(h, iou), "{b}");
    }
    let tried = c["design_cell_counts"].as_array().unwrap();
    assert!(!tried.is_empty() && c["design_refusal"].is_null(), "{c}");
    // The E's strokes are one cell wide: some count the design tries meets both, folded exactly.
    assert!(by_count
        .iter()
        .any(|b| tried.contains(&b["cells"]) && b["meets_tolerances"] == true));

    let corpus = concat!(env!("CARGO_MANIFEST_DIR"), "/targets/corpus/sans-X.png");
    let x = stdout_json(["targets", corpus, "--ceilings", "5", "--json"]);
    let c = &x["layout_ceilings"];
    assert!(c["design_cell_counts"].is_null(), "{c}");
    assert!(
        c["design_refusal"].as_str().unwrap().contains("19 cells"),
        "{c}"
    );

    refused(
        ["targets", "E", "--ceilings", "2"],
        "--ceilings must be between 3",
    );
}
