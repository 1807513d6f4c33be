//! `POST /api/previews`: a target as the design will see it, before any design: its region and
//! centreline, the cells along it, and how many cells the design would try.
use serde::{Deserialize, Serialize};
use softfold::design::overlay::target_preview_svg;
use softfold::design::{cell_counts, DesignConfig, DesignError};

use super::error::ApiError;
use super::target_input::TargetInput;

/// Width of the preview, px.
const PREVIEW_WIDTH_PX: u32 = 360;

/// The request: a target as `POST /api/designs` takes it, and the design parameters that decide
/// its cells (`max_cells`; the rest default).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreviewRequest {
    pub target: TargetInput,
    #[serde(default)]
    pub parameters: DesignConfig,
}

#[derive(Debug, Serialize)]
pub struct Preview {
    /// The target's name, as design.json will name it.
    pub name: String,
    /// Its separate shapes (a picture of several, or `EPFL`), each a chain at least.
    pub shapes: usize,
    /// The picture: region, centreline (green) and cells (grey circles).
    pub svg: String,
    /// Cells drawn: the count one cell per stroke width puts along the path (a drawn stroke,
    /// which has no width: `max_cells`), over every shape.
    pub cells: usize,
    /// The cell counts the design tries, fewest and most (over every shape, a chain each);
    /// absent when a shape needs more cells than allowed.
    pub tried: Option<[usize; 2]>,
    /// `max_cells` of the request.
    pub max_cells: usize,
    /// The stroke width, target units (a raster target's; absent for a drawn stroke).
    pub stroke_width: Option<f64>,
    /// Distance between neighbouring cells, target units (canvas px for a drawn stroke).
    pub pitch: f64,
    /// Length of the chain's path (every shape's), target units.
    pub path_length: f64,
}

impl PreviewRequest {
    pub fn preview(self) -> Result<Preview, ApiError> {
        let cfg = self.parameters;
        let named = self.target.load()?;
        let refuse = |e: DesignError| ApiError::Unprocessable(named.message(e));
        cfg.validate().map_err(refuse)?;
        let shape = |e| refuse(DesignError::Shape(e));
        let parts = &named.shapes.parts;
        let mut tried = Some([0, 0]);
        let mut centres = Vec::new();
        let mut pitches = Vec::new();
        let mut path_length = 0.0;
        for part in parts {
            let target = &part.target;
            tried = match (tried, cell_counts(target, cfg.max_cells)) {
                (Some([lo, hi]), Ok(counts)) => {
                    Some([lo + counts[0], hi + counts[counts.len() - 1]])
                }
                (_, Ok(_) | Err(DesignError::TooManyCells { .. })) => None,
                (_, Err(e)) => return Err(refuse(e)),
            };
            let (points, pitch) = match target.stroke_width() {
                Some(width) => (target.chain_points_pitch(width).map_err(shape)?, width),
                None => target.chain_points_n(cfg.max_cells).map_err(shape)?,
            };
            centres.extend(points.into_iter().map(|p| part.to_whole(p)));
            pitches.push(pitch);
            path_length += target.chain_path().map_err(shape)?.length();
        }
        // The shapes of one picture share its stroke width; EPFL's letters are drawn alike.
        let pitch = pitches.iter().sum::<f64>() / pitches.len().max(1) as f64;
        let whole = named.target();
        let cell_radius = pitch * cfg.sim.cell_outer_radius() / cfg.sim.rest_pitch();
        Ok(Preview {
            svg: target_preview_svg(whole, &centres, cell_radius, PREVIEW_WIDTH_PX),
            name: named.name.clone(),
            shapes: parts.len(),
            cells: centres.len(),
            tried,
            max_cells: cfg.max_cells,
            stroke_width: whole.stroke_width(),
            pitch,
            path_length,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softfold::shape::PolylineFile;

    fn preview_of(target: TargetInput, max_cells: usize) -> Preview {
        let parameters = DesignConfig {
            max_cells,
            ..DesignConfig::default()
        };
        PreviewRequest { target, parameters }.preview().unwrap()
    }

    #[test]
    fn a_letter_shows_the_cells_the_design_tries() {
        let preview = preview_of(TargetInput::Builtin("L".into()), 16);
        let [fewest, most] = preview.tried.unwrap();
        assert!(
            fewest <= preview.cells && preview.cells <= most,
            "{preview:?}"
        );
        // A circle per cell, and the centreline.
        assert!(preview.svg.matches("<polyline").count() > preview.cells);
        assert!(preview.stroke_width.is_some());
    }

    #[test]
    fn a_drawn_stroke_gets_the_cells_allowed_whatever_its_size() {
        let points = vec![[0.0, 0.0], [12.0, 0.0]];
        let file = PolylineFile {
            points,
            closed: false,
        };
        let small = preview_of(TargetInput::Polyline(file), 8);
        assert_eq!(small.cells, 8);
        assert_eq!(small.tried, Some([4, 8]));
        assert!((small.pitch - 12.0 / 7.0).abs() < 1e-9, "{small:?}");
        assert_eq!(small.stroke_width, None);
    }

    #[test]
    fn a_thin_stroke_says_how_many_cells_it_needs() {
        let preview = preview_of(TargetInput::Builtin("L".into()), 3);
        assert_eq!(preview.tried, None);
        assert!(preview.cells > 5, "{preview:?}");
    }
}
