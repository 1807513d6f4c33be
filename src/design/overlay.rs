//! The pictures of a design: the overlay of the folded chain on the target (SVG and PNG) and the
//! animation of its fold; and the picture of a prediction.
use crate::render::{
    self, Picture, Primitive, BEYOND_RANGE_ORANGE, CELL_FILL, COPY_CLOUD_TEAL, HAUSDORFF_VIOLET,
    MEMBRANE_GREY, PATH_GREEN, TARGET_FILL, UNCOVERED_BLACK,
};
use crate::shape::{Region, Target};
use crate::sim::{ChainModel, Vec2};

use super::ceiling::Uncovered;
use super::layout::Layout;
use super::predict::Prediction;
use super::robustness::Robustness;
use super::turning::{beyond_range, CellTurning};
use super::verify::ShapeScore;
use super::{DesignError, DesignRun};

/// Width of the overlay, px.
const OVERLAY_WIDTH_PX: u32 = 800;
/// Width of the fold's animation, px.
const ANIMATION_WIDTH_PX: u32 = 480;

/// The overlay as SVG and PNG and the fold's animation, in that order; the overlay dots every
/// cell's centre in every simulated copy of `copies`, each cell's cloud.
pub fn pictures(
    run: &DesignRun,
    target: &Target,
    copies: Option<&Robustness>,
) -> Result<[Vec<u8>; 3], DesignError> {
    let model = run.verified.sequence.model()?;
    let mut picture = overlay(run, target, &model, &run.verified.outcome.final_positions)?;
    if let Some(copies) = copies {
        add_copy_clouds(&mut picture, target, copies, run.layout.pitch);
    }
    let bounds = picture.bounds(0.3 * run.layout.pitch);
    Ok([
        render::to_svg(&picture, bounds, OVERLAY_WIDTH_PX).into_bytes(),
        render::encode_png(&render::rasterize(&picture, bounds, OVERLAY_WIDTH_PX))?,
        render::fold_animation(&model, &run.verified.frames, ANIMATION_WIDTH_PX)?,
    ])
}

/// The overlay alone, as SVG (overlay.svg).
pub fn overlay_svg(run: &DesignRun, target: &Target) -> Result<String, DesignError> {
    let model = run.verified.sequence.model()?;
    let picture = overlay(run, target, &model, &run.verified.outcome.final_positions)?;
    let bounds = picture.bounds(0.3 * run.layout.pitch);
    Ok(render::to_svg(&picture, bounds, OVERLAY_WIDTH_PX))
}

/// The target region, the designed path and the simulated chain (`model` at `positions`) over it.
fn overlay(
    run: &DesignRun,
    target: &Target,
    model: &ChainModel,
    positions: &[Vec2],
) -> Result<Picture, DesignError> {
    let mut picture = target_picture(target, run.verified.score.cell_radius_target);
    let motion = run.verified.placement_motion(target)?;
    let scale = run.scale;
    render::add_chain(
        &mut picture,
        model,
        positions,
        &|p| motion.apply([p[0] * scale, p[1] * scale]),
        scale,
    );
    add_layout_marks(&mut picture, &run.layout, &run.turning);
    add_score_marks(&mut picture, target, &run.verified.score, run.layout.pitch);
    Ok(picture)
}

/// The picture of a prediction (SVG and PNG): the target, the cells where the fold table
/// predicts them as discs, the layout and the marks of [`pictures`].
pub fn prediction_pictures(
    prediction: &Prediction,
    target: &Target,
) -> Result<[Vec<u8>; 2], DesignError> {
    let score = &prediction.score;
    let mut picture = target_picture(target, score.cell_radius_target);
    for &centre in &score.centers_target {
        picture.push(Primitive::Polygon {
            points: circle(target.from_source(centre), score.cell_radius_target),
            fill: CELL_FILL,
            stroke: MEMBRANE_GREY,
            stroke_width: 0.03 * prediction.layout.pitch,
        });
    }
    add_layout_marks(&mut picture, &prediction.layout, &prediction.turning);
    add_score_marks(&mut picture, target, score, prediction.layout.pitch);
    let bounds = picture.bounds(0.3 * prediction.layout.pitch);
    Ok([
        render::to_svg(&picture, bounds, OVERLAY_WIDTH_PX).into_bytes(),
        render::encode_png(&render::rasterize(&picture, bounds, OVERLAY_WIDTH_PX))?,
    ])
}

/// Every simulated copy's cell centres where it was scored, as small dots.
fn add_copy_clouds(picture: &mut Picture, target: &Target, copies: &Robustness, pitch: f64) {
    for &centre in copies.per_copy.iter().flat_map(|c| &c.centers_target) {
        picture.push(Primitive::Disc {
            centre: target.from_source(centre),
            radius: 0.035 * pitch,
            fill: COPY_CLOUD_TEAL,
            stroke: None,
        });
    }
}

/// A picture of the target region alone: a raster target's outline, or the band of
/// `cell_radius` a chain of cells covers along a polyline.
fn target_picture(target: &Target, cell_radius: f64) -> Picture {
    let mut picture = Picture::default();
    match target.region() {
        Region::Polyline { points, closed } => picture.push(Primitive::Polyline {
            points: points
                .iter()
                .chain(points.first().filter(|_| *closed))
                .copied()
                .collect(),
            stroke: TARGET_FILL,
            stroke_width: 2.0 * cell_radius,
        }),
        Region::Mask { .. } => picture.push(Primitive::Region {
            loops: target.outline(),
            fill: TARGET_FILL,
        }),
    }
    picture
}

/// The target as the design sees it, before any design, as SVG `width_px` wide: its region, its
/// centreline, and a chain's cells of `cell_radius` at `centres` (world units, y up) over it.
pub fn target_preview_svg(
    target: &Target,
    centres: &[[f64; 2]],
    cell_radius: f64,
    width_px: u32,
) -> String {
    let mut picture = target_picture(target, cell_radius);
    for centre in centres {
        picture.push(Primitive::Polyline {
            points: circle(*centre, cell_radius),
            stroke: MEMBRANE_GREY,
            stroke_width: 0.06 * cell_radius,
        });
    }
    for stroke in target.centreline_polylines() {
        picture.push(Primitive::Polyline {
            points: stroke,
            stroke: PATH_GREEN,
            stroke_width: 0.12 * cell_radius,
        });
    }
    let bounds = picture.bounds(0.6 * cell_radius);
    render::to_svg(&picture, bounds, width_px)
}

/// The verification's fold frame by frame as SVG, `width_px` wide, each frame drawn over the
/// target where the design was scored (the overlay's placement) and all framed alike; the last
/// frame is the folded chain of the overlay.
pub fn fold_frame_svgs(
    run: &DesignRun,
    target: &Target,
    width_px: u32,
) -> Result<Vec<String>, DesignError> {
    let model = run.verified.sequence.model()?;
    let motion = run.verified.placement_motion(target)?;
    let scale = run.scale;
    let last = &run.verified.outcome.final_positions;
    let pictures: Vec<Picture> = run
        .verified
        .frames
        .iter()
        .chain(std::iter::once(last))
        .map(|positions| {
            let mut picture = target_picture(target, run.verified.score.cell_radius_target);
            render::add_chain(
                &mut picture,
                &model,
                positions,
                &|p| motion.apply([p[0] * scale, p[1] * scale]),
                scale,
            );
            picture
        })
        .collect();
    let margin = 0.3 * run.layout.pitch;
    let bounds = pictures
        .iter()
        .map(|p| p.bounds(margin))
        .reduce(render::union_bounds)
        .unwrap_or([0.0, 0.0, 1.0, 1.0]);
    Ok(pictures
        .iter()
        .map(|p| render::to_svg(p, bounds, width_px))
        .collect())
}

/// The layout's path and points, and a ring around every cell asked to turn beyond what its
/// folds reach.
fn add_layout_marks(picture: &mut Picture, layout: &Layout, turning: &[CellTurning]) {
    let pitch = layout.pitch;
    picture.push(Primitive::Polyline {
        points: layout.points.clone(),
        stroke: PATH_GREEN,
        stroke_width: 0.08 * pitch,
    });
    for p in &layout.points {
        picture.push(Primitive::Disc {
            centre: *p,
            radius: 0.08 * pitch,
            fill: PATH_GREEN,
            stroke: None,
        });
    }
    for turning in beyond_range(turning) {
        picture.push(Primitive::Polyline {
            points: circle(layout.points[turning.cell], 0.45 * pitch),
            stroke: BEYOND_RANGE_ORANGE,
            stroke_width: 0.05 * pitch,
        });
    }
}

/// The marks of a fold's score: a cross where the target lies farthest outside every cell, and
/// where the Hausdorff distance is attained a dot and a circle of that radius, which reaches the
/// nearest cell centre (or, around a cell centre, the centreline) and has nothing nearer inside.
fn add_score_marks(picture: &mut Picture, target: &Target, score: &ShapeScore, pitch: f64) {
    let marks = ScoreMarks {
        deepest_uncovered: score.deepest_uncovered,
        hausdorff_farthest_target: score.hausdorff_farthest_target,
        hausdorff_pitch: score.hausdorff_pitch,
        pitch,
    };
    marks.add_to(picture, target);
}

/// What the score marks of a fold or of an assembly of chains show, in the target's units.
pub(super) struct ScoreMarks {
    pub deepest_uncovered: Option<Uncovered>,
    pub hausdorff_farthest_target: [f64; 2],
    pub hausdorff_pitch: f64,
    /// The cells' pitch, target units.
    pub pitch: f64,
}

impl ScoreMarks {
    /// Draws the marks on `picture`, in the frame of `target`.
    pub(super) fn add_to(&self, picture: &mut Picture, target: &Target) {
        let pitch = self.pitch;
        if let Some(uncovered) = self.deepest_uncovered {
            let [x, y] = target.from_source(uncovered.at_source);
            let arm = 0.25 * pitch;
            for (dx, dy) in [(arm, arm), (arm, -arm)] {
                picture.push(Primitive::Polyline {
                    points: vec![[x - dx, y - dy], [x + dx, y + dy]],
                    stroke: UNCOVERED_BLACK,
                    stroke_width: 0.06 * pitch,
                });
            }
        }
        let centre = target.from_source(self.hausdorff_farthest_target);
        picture.push(Primitive::Polyline {
            points: circle(centre, self.hausdorff_pitch * pitch),
            stroke: HAUSDORFF_VIOLET,
            stroke_width: 0.03 * pitch,
        });
        picture.push(Primitive::Disc {
            centre,
            radius: 0.06 * pitch,
            fill: HAUSDORFF_VIOLET,
            stroke: None,
        });
    }
}

/// A closed polyline around `centre` at `radius`, fine enough to look round.
pub(super) fn circle([cx, cy]: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    const SEGMENTS: usize = 72;
    (0..=SEGMENTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
            [cx + radius * a.cos(), cy + radius * a.sin()]
        })
        .collect()
}
