//! The pictures of a design: the overlay of the folded chain on the target (SVG and PNG) and the
//! animation of its fold; and the picture of a prediction.
use crate::render::{
    self, Picture, Primitive, BEYOND_RANGE_ORANGE, CELL_FILL, HAUSDORFF_VIOLET, MEMBRANE_GREY,
    PATH_GREEN, TARGET_FILL, UNCOVERED_BLACK,
};
use crate::shape::Target;
use crate::sim::{ChainModel, Vec2};

use super::layout::Layout;
use super::predict::Prediction;
use super::turning::{beyond_range, CellTurning};
use super::verify::ShapeScore;
use super::{DesignError, DesignRun};

/// Width of the overlay, px.
const OVERLAY_WIDTH_PX: u32 = 800;
/// Width of the fold's animation, px.
const ANIMATION_WIDTH_PX: u32 = 480;

/// The overlay as SVG and PNG and the fold's animation, in that order.
pub fn pictures(run: &DesignRun, target: &Target) -> Result<[Vec<u8>; 3], DesignError> {
    let model = run.verified.sequence.model()?;
    let picture = overlay(run, target, &model, &run.verified.outcome.final_positions)?;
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
    let mut picture = target_picture(target);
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
    let mut picture = target_picture(target);
    let score = &prediction.score;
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

/// A picture of the target region alone.
fn target_picture(target: &Target) -> Picture {
    let mut picture = Picture::default();
    picture.push(Primitive::Region {
        loops: target.outline(),
        fill: TARGET_FILL,
    });
    picture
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
    if let Some(uncovered) = score.deepest_uncovered {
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
    let centre = target.from_source(score.hausdorff_farthest_target);
    picture.push(Primitive::Polyline {
        points: circle(centre, score.hausdorff_pitch * pitch),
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

/// A closed polyline around `centre` at `radius`, fine enough to look round.
fn circle([cx, cy]: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    const SEGMENTS: usize = 72;
    (0..=SEGMENTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
            [cx + radius * a.cos(), cy + radius * a.sin()]
        })
        .collect()
}
