//! A design's warnings in the page's words, from the library's structured warnings: plain
//! sentences with cells numbered as the page numbers them (from 1), the page's controls as
//! remedies, and the places they speak of as marks on the overlay (its SVG coordinates).
use serde::Serialize;
use softfold::design::chains::{Assembly, ChainFold};
use softfold::design::{DesignConfig, DesignRun, DesignWarning};
use softfold::shape::{Shapes, Target};

/// One warning as the page shows it.
#[derive(Debug, Serialize)]
pub struct PageWarning {
    /// The library's `kind` (design.json's).
    pub kind: &'static str,
    pub text: String,
    /// Where on the overlay the warning is about, in its SVG user units (x right, y down).
    pub marks: Vec<[f64; 2]>,
}

/// Where the places a warning speaks of are on its overlay, in the overlay's SVG units.
struct Places<'a> {
    /// A point of the target's source frame.
    source: &'a dyn Fn([f64; 2]) -> [f64; 2],
    /// A cell by its index, folded, and where it was planned.
    folded_cell: &'a dyn Fn(usize) -> Option<[f64; 2]>,
    planned_cell: &'a dyn Fn(usize) -> Option<[f64; 2]>,
    /// What strays from the target: "The folded chain strays", "The assembled chains stray".
    strays: &'static str,
    /// Whether the design meets both tolerances.
    met: bool,
}

/// A point of the world frame (y up) on an overlay (SVG, y down).
fn on_overlay(world: [f64; 2]) -> [f64; 2] {
    [world[0], -world[1]]
}

/// Every warning of `run` (a design of `target` with `cfg`) in the page's words.
pub fn page_warnings(run: &DesignRun, target: &Target, cfg: &DesignConfig) -> Vec<PageWarning> {
    let score = &run.verified.score;
    let folded = |i: usize| score.centers_target.get(i).map(|&p| target.from_source(p));
    marked_in(run, target, cfg, [0.0, 0.0], &folded)
}

/// `run`'s warnings (a design of `target` with `cfg`) marked on an overlay of a world frame in
/// which `target`'s lies shifted by `offset` and the folded cells at `folded_world` (that frame,
/// y up).
fn marked_in(
    run: &DesignRun,
    target: &Target,
    cfg: &DesignConfig,
    offset: [f64; 2],
    folded_world: &dyn Fn(usize) -> Option<[f64; 2]>,
) -> Vec<PageWarning> {
    let shifted = |p: [f64; 2]| on_overlay([p[0] + offset[0], p[1] + offset[1]]);
    let from_source = |p: [f64; 2]| shifted(target.from_source(p));
    let folded_cell = |i: usize| folded_world(i).map(on_overlay);
    let planned_cell = |i: usize| run.layout.points.get(i).map(|&p| shifted(p));
    let score = &run.verified.score;
    let places = Places {
        source: &from_source,
        folded_cell: &folded_cell,
        planned_cell: &planned_cell,
        strays: "The folded chain strays",
        met: cfg.within_tolerance(score.hausdorff_pitch, score.iou),
    };
    run.warnings.iter().map(|w| worded(w, &places)).collect()
}

/// The warnings of a design of several chains (`assembly` of `shapes`) in the page's words,
/// marked on its overlay: the assembly's own, then each chain's, named by its number (from 1)
/// and marked where the assembly lays the chain (its cells where they lie in it, its target's
/// places where its shape lies in the whole).
pub fn assembly_warnings(assembly: &Assembly, shapes: &Shapes) -> Vec<PageWarning> {
    let whole = &shapes.whole;
    let from_source = |p: [f64; 2]| on_overlay(whole.from_source(p));
    let none = |_: usize| None;
    let places = Places {
        source: &from_source,
        folded_cell: &none,
        planned_cell: &none,
        strays: "The assembled chains stray",
        met: assembly.score.within_tolerances,
    };
    let own = assembly.warnings.iter().map(|w| worded(w, &places));
    let chains = assembly.chains.iter().enumerate().flat_map(|(k, c)| {
        let chain = &c.chain;
        let warnings = match &chain.fold {
            ChainFold::Designed(run) => {
                let placed = |i: usize| c.placed.centres_whole.get(i).copied();
                let offset = shapes.parts[chain.shape].offset;
                marked_in(run, &chain.target, &chain.cfg, offset, &placed)
            }
            ChainFold::Predicted(_) | ChainFold::Laid(_) => Vec::new(),
        };
        warnings.into_iter().map(move |w| PageWarning {
            text: format!("Chain {}: {}", k + 1, w.text),
            ..w
        })
    });
    own.chain(chains).collect()
}

/// One warning in the page's words, its marks at `places`.
fn worded(w: &DesignWarning, places: &Places) -> PageWarning {
    let (from_source, folded_cell, planned_cell, met) = (
        places.source,
        places.folded_cell,
        places.planned_cell,
        places.met,
    );
    let (kind, text, marks): (&str, String, Vec<[f64; 2]>) = match w {
        DesignWarning::CandidateFailed { error } => (
            "candidate_failed",
            format!(
                "One of the candidate chains could not be simulated ({error}); the \
                         design is the best of the others."
            ),
            Vec::new(),
        ),
        DesignWarning::SofterThanHardware {
            cells,
            softest_m_per_n,
        } => (
            "softer_than_hardware",
            format!(
                "{} softer than the softest cell that can be built (max_soft, \
                         {softest_m_per_n} m/N): built as max_soft, they fold less than \
                         simulated. Softness: five presets designs with buildable cells only.",
                cells_phrase(cells, "is", "are")
            ),
            cells.iter().filter_map(|&i| folded_cell(i)).collect(),
        ),
        DesignWarning::VerificationUnstable { substeps, .. } => (
            "verification_unstable",
            format!(
                "The full simulation went unstable with the design's settings and was \
                         repeated with {substeps} substeps; SEQ.json keeps them, so it folds the \
                         same."
            ),
            Vec::new(),
        ),
        DesignWarning::ChainsOverlap {
            chains: [a, b],
            depth_pitch,
        } => (
            "chains_overlap",
            format!(
                "Cells of chains {a} and {b} overlap by {depth_pitch:.2} cell spacings \
                         where the assembly lays them: each fits folded apart, side by side \
                         they would push each other."
            ),
            Vec::new(),
        ),
        DesignWarning::AssemblyBelowTargetSuccess {
            estimated,
            target_success,
            ..
        } => (
            "assembly_below_target_success",
            format!(
                "Of fabricated copies of the chains (softness, magnets and release varied), the \
                 fold table expects {:.0} % to fold within both tolerances together, fewer than \
                 the {:.0} % asked; each chain's own warnings name its cells that matter most.",
                100.0 * estimated,
                100.0 * target_success
            ),
            Vec::new(),
        ),
        DesignWarning::NotSettled { steps } => (
            "not_settled",
            format!(
                "The chain was still moving when the full simulation stopped after \
                         {steps} steps: the folded shape shown may not be its last."
            ),
            Vec::new(),
        ),
        DesignWarning::HausdorffBeyondTolerance {
            hausdorff_pitch,
            hausdorff_tolerance_pitch,
            farthest_at,
            ..
        } => (
            "hausdorff_beyond_tolerance",
            format!(
                "{} from the target by up to {hausdorff_pitch:.2} \
                         cell spacings, more than the {hausdorff_tolerance_pitch} allowed: \
                         farthest at the mark (the violet circle's centre).",
                places.strays
            ),
            vec![from_source(*farthest_at)],
        ),
        DesignWarning::IouBelowTolerance {
            iou,
            iou_tolerance,
            deepest_uncovered,
        } => (
            "iou_below_tolerance",
            format!(
                "The cells cover the target only partly (IoU {iou:.2}, at least \
                         {iou_tolerance} asked){}.",
                deepest_uncovered.map_or(String::new(), |u| format!(
                    ": the mark shows the part of the target farthest from any cell, \
                             {:.2} cell spacings outside",
                    u.depth_pitch
                ))
            ),
            deepest_uncovered
                .iter()
                .map(|u| from_source(u.at_source))
                .collect(),
        ),
        DesignWarning::ScreeningDisagreement { verified, .. } => (
            "screening_disagreement",
            format!(
                "The quick screening simulation misjudged some candidates, which fit \
                         worse in the full simulation; the design is the best of the \
                         {verified} checked in full."
            ),
            Vec::new(),
        ),
        DesignWarning::BeyondFoldRange {
            cells,
            magnet_force_n,
        } => {
            let indices: Vec<usize> = cells.iter().map(|t| t.cell).collect();
            let each: Vec<String> = cells
                .iter()
                .map(|t| {
                    let [lo, hi] = t.reachable_deg;
                    format!(
                        "cell {} should turn {:.0}°, its folds reach {lo:.0}° to \
                                 {hi:.0}°",
                        t.cell + 1,
                        t.required_deg
                    )
                })
                .collect();
            let consequence = if met {
                "the design meets both tolerances all the same"
            } else {
                "there the chain cannot follow the target, which turns more sharply than \
                         these cells fold"
            };
            (
                "beyond_fold_range",
                format!(
                    "{} (orange rings) asked to turn more than {} at {magnet_force_n} N \
                             ({}): {consequence}.",
                    cells_phrase(&indices, "is", "are"),
                    if indices.len() == 1 {
                        "its folds reach"
                    } else {
                        "their folds reach"
                    },
                    each.join("; ")
                ),
                indices.iter().filter_map(|&i| planned_cell(i)).collect(),
            )
        }
        DesignWarning::BelowTargetSuccess(shortfall) => {
            let cells: Vec<usize> = shortfall
                .limiting
                .iter()
                .filter_map(|l| l.sensitivity.cell)
                .collect();
            let varies = if cells.is_empty() {
                "Their magnet force matters most.".to_string()
            } else {
                format!(
                    "{} most (marked).",
                    cells_phrase(&cells, "matters", "matter")
                )
            };
            (
                "below_target_success",
                format!(
                    "Built with the usual fabrication spread (softness, magnet force, \
                             release), about {:.0} % of copies would fold within both \
                             tolerances, fewer than the {:.0} % asked. {varies}",
                    100.0 * shortfall.estimated,
                    100.0 * shortfall.target_success
                ),
                cells.iter().filter_map(|&i| folded_cell(i)).collect(),
            )
        }
        DesignWarning::LayoutCeiling {
            best,
            cell_counts: [fewest, most],
            ..
        } => (
            "layout_ceiling",
            format!(
                "No chain of {fewest} to {most} cells could meet the tolerances even if \
                         it folded exactly: the best ({} cells) would cover the target at IoU \
                         {:.2}{}. A thicker stroke, a simpler shape or more cells (Cells (most)) \
                         help.",
                best.cells,
                best.iou,
                best.deepest_uncovered.map_or(String::new(), |u| format!(
                    " and miss it most at the mark, {:.2} cell spacings outside \
                                 every cell",
                    u.depth_pitch
                ))
            ),
            best.deepest_uncovered
                .iter()
                .map(|u| from_source(u.at_source))
                .collect(),
        ),
    };
    PageWarning { kind, text, marks }
}

/// "Cell 3 is" or "Cells 3, 5 and 8 are", numbered from 1 as the page's table.
fn cells_phrase(cells: &[usize], one: &str, many: &str) -> String {
    let numbers: Vec<String> = cells.iter().map(|i| (i + 1).to_string()).collect();
    match numbers.as_slice() {
        [only] => format!("Cell {only} {one}"),
        [rest @ .., last] => format!("Cells {} and {last} {many}", rest.join(", ")),
        [] => format!("No cell {one}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_numbered_as_the_page_numbers_them() {
        assert_eq!(cells_phrase(&[0], "is", "are"), "Cell 1 is");
        assert_eq!(cells_phrase(&[3, 6], "is", "are"), "Cells 4 and 7 are");
        assert_eq!(
            cells_phrase(&[0, 2, 9], "is", "are"),
            "Cells 1, 3 and 10 are"
        );
    }
}
