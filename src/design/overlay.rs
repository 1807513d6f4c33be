//! The pictures of a design: the overlay of the folded chain on the target (SVG and PNG) and the
//! animation of its fold.
use crate::render::{
    self, Picture, Primitive, BEYOND_RANGE_ORANGE, HAUSDORFF_VIOLET, PATH_GREEN, TARGET_FILL,
    UNCOVERED_BLACK,
};
use crate::shape::Target;
use crate::sim::{ChainModel, Vec2};

use super::turning::beyond_range;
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
    let mut picture = Picture::default();
    picture.push(Primitive::Region {
        loops: target.outline(),
        fill: TARGET_FILL,
    });
    let motion = run.verified.placement_motion(target)?;
    let scale = run.scale;
    render::add_chain(
        &mut picture,
        model,
        positions,
        &|p| motion.apply([p[0] * scale, p[1] * scale]),
        scale,
    );
    picture.push(Primitive::Polyline {
        points: run.layout.points.clone(),
        stroke: PATH_GREEN,
        stroke_width: 0.08 * run.layout.pitch,
    });
    for p in &run.layout.points {
        picture.push(Primitive::Disc {
            centre: *p,
            radius: 0.08 * run.layout.pitch,
            fill: PATH_GREEN,
            stroke: None,
        });
    }
    add_beyond_range_marks(&mut picture, run);
    add_uncovered_mark(&mut picture, target, run);
    add_hausdorff_mark(&mut picture, target, &run.verified.score, run.layout.pitch);
    Ok(picture)
}

/// A ring around the layout's place of every cell asked to turn beyond what its folds reach.
fn add_beyond_range_marks(picture: &mut Picture, run: &DesignRun) {
    let pitch = run.layout.pitch;
    for turning in beyond_range(&run.turning) {
        picture.push(Primitive::Polyline {
            points: circle(run.layout.points[turning.cell], 0.45 * pitch),
            stroke: BEYOND_RANGE_ORANGE,
            stroke_width: 0.05 * pitch,
        });
    }
}

/// A cross where the target lies farthest outside every cell of the verified chain.
fn add_uncovered_mark(picture: &mut Picture, target: &Target, run: &DesignRun) {
    let Some(uncovered) = run.verified.score.deepest_uncovered else {
        return;
    };
    let [x, y] = target.from_source(uncovered.at_source);
    let arm = 0.25 * run.layout.pitch;
    for (dx, dy) in [(arm, arm), (arm, -arm)] {
        picture.push(Primitive::Polyline {
            points: vec![[x - dx, y - dy], [x + dx, y + dy]],
            stroke: UNCOVERED_BLACK,
            stroke_width: 0.06 * run.layout.pitch,
        });
    }
}

/// Where the verified Hausdorff distance is attained: a dot there and a circle of that radius,
/// which reaches the nearest cell centre (or, around a cell centre, the centreline) and has
/// nothing nearer inside.
fn add_hausdorff_mark(picture: &mut Picture, target: &Target, score: &ShapeScore, pitch: f64) {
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
