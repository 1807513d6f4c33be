//! The legend of a design's overlay (`softfold::design::overlay`): an entry for every kind of
//! mark the overlay of this run draws, in the overlay's own colours; and of the overlay and plan
//! of several chains.
use serde::Serialize;
use softfold::design::chains::Assembly;
use softfold::design::turning::beyond_range;
use softfold::design::DesignRun;
use softfold::render::{
    Rgb, BEYOND_RANGE_ORANGE, CELL_FILL, CHAIN_COLOURS, CHAIN_INKS, HAUSDORFF_VIOLET,
    MEMBRANE_GREY, NORTH_RED, PATH_GREEN, SOUTH_BLUE, TARGET_FILL, UNCOVERED_BLACK,
};

/// How the page draws an entry's swatch.
#[derive(Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Swatch {
    Area,
    Line,
    Cell,
    Poles,
    Circle,
    Cross,
    Ring,
    Number,
    /// A cell of each chain's colour.
    Chains,
}

#[derive(Debug, Serialize)]
pub struct LegendEntry {
    pub swatch: Swatch,
    /// CSS colours of the swatch.
    pub colours: Vec<String>,
    pub label: &'static str,
}

/// The entries for `run`'s overlay, in drawing order; `warning_marks` adds the page's numbered
/// warning marks.
pub fn legend(run: &DesignRun, warning_marks: bool) -> Vec<LegendEntry> {
    let mut entries = vec![
        entry(
            Swatch::Area,
            &[TARGET_FILL],
            "target, as the design sees it (a drawn stroke: the band the cells should cover)",
        ),
        entry(
            Swatch::Cell,
            &[CELL_FILL, MEMBRANE_GREY],
            "folded cells (full simulation); the white dot is bigger for stiffer cells",
        ),
        entry(
            Swatch::Poles,
            &[NORTH_RED, SOUTH_BLUE],
            "magnetic connectors: north (red) and south (blue) poles",
        ),
        entry(
            Swatch::Line,
            &[PATH_GREEN],
            "designed path: where each cell was planned",
        ),
        entry(
            Swatch::Circle,
            &[HAUSDORFF_VIOLET],
            "where the chain is farthest from the target: the circle's radius is that distance",
        ),
    ];
    if run.verified.score.deepest_uncovered.is_some() {
        entries.push(entry(
            Swatch::Cross,
            &[UNCOVERED_BLACK],
            "the part of the target farthest outside every cell",
        ));
    }
    if !beyond_range(&run.turning).is_empty() {
        entries.push(entry(
            Swatch::Ring,
            &[BEYOND_RANGE_ORANGE],
            "a cell asked to turn more than its folds reach",
        ));
    }
    entries.extend(warning_marks.then(warning_entry));
    entries
}

fn entry(swatch: Swatch, colours: &[Rgb], label: &'static str) -> LegendEntry {
    LegendEntry {
        swatch,
        colours: colours.iter().map(|&c| css(c)).collect(),
        label,
    }
}

/// The page's numbered warning marks.
fn warning_entry() -> LegendEntry {
    entry(
        Swatch::Number,
        &[UNCOVERED_BLACK],
        "the place a warning below speaks of, by its number",
    )
}

fn css(Rgb(r, g, b): Rgb) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The entries for the overlay and the plan of a design of several chains
/// (`softfold::design::chains::pictures`); `warning_marks` adds the page's numbered warning marks.
pub fn chains_legend(assembly: &Assembly, warning_marks: bool) -> Vec<LegendEntry> {
    let chains = assembly.chains.len().min(CHAIN_COLOURS.len());
    let mut entries = vec![
        entry(
            Swatch::Area,
            &[TARGET_FILL],
            "target, as the design sees it: every shape",
        ),
        entry(
            Swatch::Chains,
            &CHAIN_COLOURS[..chains],
            "each chain's folded cells (full simulation) in its own colour, where the assembly lays it",
        ),
        entry(
            Swatch::Number,
            &CHAIN_INKS[..chains.min(CHAIN_INKS.len())],
            "a chain's number, beside its first cell (the plan fills that cell)",
        ),
        entry(
            Swatch::Circle,
            &[HAUSDORFF_VIOLET],
            "where the chains are farthest from the target: the circle's radius is that distance",
        ),
    ];
    if assembly.score.deepest_uncovered.is_some() {
        entries.push(entry(
            Swatch::Cross,
            &[UNCOVERED_BLACK],
            "the part of the target farthest outside every cell: a gap",
        ));
    }
    entries.extend(warning_marks.then(warning_entry));
    entries
}
