//! The legend of a design's overlay (`softfold::design::overlay`): an entry for every kind of
//! mark the overlay of this run draws, in the overlay's own colours.
use serde::Serialize;
use softfold::design::turning::beyond_range;
use softfold::design::DesignRun;
use softfold::render::{
    Rgb, BEYOND_RANGE_ORANGE, CELL_FILL, HAUSDORFF_VIOLET, MEMBRANE_GREY, NORTH_RED, PATH_GREEN,
    SOUTH_BLUE, TARGET_FILL, UNCOVERED_BLACK,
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
    let entry = |swatch, colours: &[Rgb], label| LegendEntry {
        swatch,
        colours: colours.iter().map(|&c| css(c)).collect(),
        label,
    };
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
    if warning_marks {
        entries.push(entry(
            Swatch::Number,
            &[UNCOVERED_BLACK],
            "the place a warning below speaks of, by its number",
        ));
    }
    entries
}

fn css(Rgb(r, g, b): Rgb) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}
