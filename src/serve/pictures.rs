//! The pictures the page shows: the design's overlay and the frames of a fold, as SVG.
use softfold::design::verify::ShapeScore;
use softfold::design::DesignRun;
use softfold::render::{self, Picture, Primitive, HAUSDORFF_VIOLET, PATH_GREEN, TARGET_FILL};
use softfold::shape::{kabsch, ShapeError, Target};
use softfold::sim::{ChainModel, SimError, Vec2};

/// Width of the overlay, px (as the CLI's overlay.svg).
const OVERLAY_WIDTH_PX: u32 = 800;
/// Width of a fold frame, px.
const FRAME_WIDTH_PX: u32 = 480;

#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Shape(#[from] ShapeError),
}

/// The overlay of `softfold design` (overlay.svg): the target region, the designed path, the
/// folded chain over them and where the Hausdorff distance is attained. The CLI's drawing is
/// private to `cmd::design`; this is the same drawing from the same library calls.
pub fn overlay_svg(run: &DesignRun, target: &Target) -> Result<String, PictureError> {
    let model = run.verified.sequence.model()?;
    let positions = &run.verified.outcome.final_positions;
    let mut picture = Picture::default();
    picture.push(Primitive::Region {
        loops: target.outline(),
        fill: TARGET_FILL,
    });
    let sim_centres: Vec<[f64; 2]> = softfold::sim::measure::cell_centres(&model, positions)
        .iter()
        .map(|c| [c.x * run.scale, c.y * run.scale])
        .collect();
    let motion = kabsch(&sim_centres, &run.layout.points)?;
    let scale = run.scale;
    render::add_chain(
        &mut picture,
        &model,
        positions,
        &|p| motion.apply([p[0] * scale, p[1] * scale]),
        scale,
    );
    let pitch = run.layout.pitch;
    picture.push(Primitive::Polyline {
        points: run.layout.points.clone(),
        stroke: PATH_GREEN,
        stroke_width: 0.08 * pitch,
    });
    for p in &run.layout.points {
        picture.push(Primitive::Disc {
            centre: *p,
            radius: 0.08 * pitch,
            fill: PATH_GREEN,
            stroke: None,
        });
    }
    add_hausdorff_mark(&mut picture, target, &run.verified.score, pitch);
    let bounds = picture.bounds(0.3 * pitch);
    Ok(render::to_svg(&picture, bounds, OVERLAY_WIDTH_PX))
}

/// A dot where the verified Hausdorff distance is attained and a circle of that radius.
fn add_hausdorff_mark(picture: &mut Picture, target: &Target, score: &ShapeScore, pitch: f64) {
    let [cx, cy] = target.from_source(score.hausdorff_farthest_target);
    let radius = score.hausdorff_pitch * pitch;
    let circle = (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            [cx + radius * a.cos(), cy + radius * a.sin()]
        })
        .collect();
    picture.push(Primitive::Polyline {
        points: circle,
        stroke: HAUSDORFF_VIOLET,
        stroke_width: 0.03 * pitch,
    });
    picture.push(Primitive::Disc {
        centre: [cx, cy],
        radius: 0.06 * pitch,
        fill: HAUSDORFF_VIOLET,
        stroke: None,
    });
}

/// Every frame of a fold as SVG, all framed alike (as the frames of the CLI's fold.gif), so
/// that the page's slider shows the chain moving rather than the view.
pub fn frame_svgs(model: &ChainModel, frames: &[Vec<Vec2>]) -> Vec<String> {
    let pictures: Vec<Picture> = frames
        .iter()
        .map(|p| render::chain_picture(model, p))
        .collect();
    let margin = model.cfg.cell_radius * 0.5;
    let Some(bounds) = pictures
        .iter()
        .map(|p| p.bounds(margin))
        .reduce(render::union_bounds)
    else {
        return Vec::new();
    };
    pictures
        .iter()
        .map(|p| render::to_svg(p, bounds, FRAME_WIDTH_PX))
        .collect()
}
