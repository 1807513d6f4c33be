//! The pictures of an assembly: the overlay (every chain's cells, coloured and numbered, on the
//! target), the assembly plan (where each chain goes, its first cell marked) and the fold of
//! every chain into its place.
use crate::render::{
    self, add_number, Picture, Primitive, Rgb, CHAIN_COLOURS, CHAIN_INKS, COPY_CLOUD_TEAL,
    MEMBRANE_GREY, TARGET_FILL,
};
use crate::shape::Shapes;
use crate::sim::Vec2;

use super::super::overlay::{circle, ScoreMarks};
use super::super::DesignError;
use super::copies::AssemblyRobustness;
use super::{AssembledChain, Assembly};

/// Width of the overlay and the plan, px.
const PICTURE_WIDTH_PX: u32 = 1000;
/// Width of the fold's animation, px.
const ANIMATION_WIDTH_PX: u32 = 640;

/// The overlay (SVG, PNG), the plan (SVG, PNG) and, when the chains were simulated, the fold's
/// animation, in that order; with `copies`, the overlay dots every copy's cell centres.
pub fn assembly_pictures(
    assembly: &Assembly,
    shapes: &Shapes,
    copies: Option<&AssemblyRobustness>,
) -> Result<Vec<Vec<u8>>, DesignError> {
    let mut overlay = overlay(assembly, shapes)?;
    if let Some(copies) = copies {
        add_copy_clouds(&mut overlay, assembly, shapes, copies);
    }
    let mut files = Vec::new();
    for picture in [overlay, plan(assembly, shapes)] {
        let b = bounds(assembly, &picture);
        files.push(render::to_svg(&picture, b, PICTURE_WIDTH_PX).into_bytes());
        files.push(render::encode_png(&render::rasterize(
            &picture,
            b,
            PICTURE_WIDTH_PX,
        ))?);
    }
    if !assembly.predicted_only {
        files.push(animation(assembly, shapes)?);
    }
    Ok(files)
}

/// The overlay and the plan as SVG, `width_px` wide (a page's; the files are
/// [`assembly_pictures`]).
pub fn assembly_svgs(
    assembly: &Assembly,
    shapes: &Shapes,
    width_px: u32,
) -> Result<[String; 2], DesignError> {
    let svg = |picture: Picture| render::to_svg(&picture, bounds(assembly, &picture), width_px);
    Ok([svg(overlay(assembly, shapes)?), svg(plan(assembly, shapes))])
}

/// A picture's frame: its contents and a margin of 0.3 pitch.
fn bounds(assembly: &Assembly, picture: &Picture) -> render::Bounds {
    picture.bounds(0.3 * assembly.score.pitch_target)
}

/// The colours of chain `k`: its cells' fill and its ink.
fn colours(k: usize) -> (Rgb, Rgb) {
    (
        CHAIN_COLOURS[k % CHAIN_COLOURS.len()],
        CHAIN_INKS[k % CHAIN_INKS.len()],
    )
}

fn backdrop(shapes: &Shapes) -> Picture {
    let mut picture = Picture::default();
    picture.push(Primitive::Region {
        loops: shapes.whole.outline(),
        fill: TARGET_FILL,
    });
    picture
}

/// Every chain where the assembly lays it: its simulated membranes (a prediction's cells as
/// discs) in its colour, its number by its first cell; and the assembly's score marks.
fn overlay(assembly: &Assembly, shapes: &Shapes) -> Result<Picture, DesignError> {
    let mut picture = backdrop(shapes);
    for (k, c) in assembly.chains.iter().enumerate() {
        let (fill, _) = colours(k);
        match (final_positions(c), &c.pose) {
            (Some(positions), Some(pose)) => {
                let model = c.chain.fold.sequence().model()?;
                let scale = assembly.scale;
                let to_world = |p: [f64; 2]| pose.apply([p[0] * scale, p[1] * scale]);
                render::add_chain_filled(&mut picture, &model, positions, (&to_world, scale), fill);
            }
            _ => add_discs(&mut picture, c, fill, MEMBRANE_GREY),
        }
    }
    add_labels(&mut picture, assembly);
    add_score_marks(&mut picture, assembly, shapes);
    Ok(picture)
}

/// Every simulated copy's cell centres where it was laid, as small dots: each cell's cloud.
fn add_copy_clouds(
    picture: &mut Picture,
    assembly: &Assembly,
    shapes: &Shapes,
    copies: &AssemblyRobustness,
) {
    let laid = copies.per_copy.iter().flat_map(|c| c.centers_target.iter());
    for &centre in laid.flatten() {
        picture.push(Primitive::Disc {
            centre: shapes.whole.from_source(centre),
            radius: 0.035 * assembly.score.pitch_target,
            fill: COPY_CLOUD_TEAL,
            stroke: None,
        });
    }
}

/// Where each chain goes: its cells' outlines and the line through them in its colour, its
/// first cell filled with its ink, and its number beside it.
fn plan(assembly: &Assembly, shapes: &Shapes) -> Picture {
    let mut picture = backdrop(shapes);
    let pitch = assembly.score.pitch_target;
    for (k, c) in assembly.chains.iter().enumerate() {
        let (fill, ink) = colours(k);
        add_discs(&mut picture, c, fill, ink);
        picture.push(Primitive::Polyline {
            points: c.placed.centres_whole.clone(),
            stroke: ink,
            stroke_width: 0.08 * pitch,
        });
        picture.push(Primitive::Disc {
            centre: c.placed.centres_whole[0],
            radius: 0.35 * c.placed.radius,
            fill: ink,
            stroke: None,
        });
    }
    add_labels(&mut picture, assembly);
    picture
}

/// A chain's cells as discs where the assembly lays them, outlined in `stroke`.
fn add_discs(picture: &mut Picture, c: &AssembledChain, fill: Rgb, stroke: Rgb) {
    let r = c.placed.radius;
    for &centre in &c.placed.centres_whole {
        picture.push(Primitive::Disc {
            centre,
            radius: r,
            fill,
            stroke: None,
        });
        picture.push(Primitive::Polyline {
            points: circle(centre, r),
            stroke,
            stroke_width: 0.06 * r,
        });
    }
}

/// Every chain's number (from 1) beside its first cell, on the side farthest from every cell.
fn add_labels(picture: &mut Picture, assembly: &Assembly) {
    let cells: Vec<[f64; 2]> = assembly
        .chains
        .iter()
        .flat_map(|c| c.placed.centres_whole.iter().copied())
        .collect();
    let clearance = |p: [f64; 2]| {
        cells
            .iter()
            .map(|q| (p[0] - q[0]).hypot(p[1] - q[1]))
            .fold(f64::INFINITY, f64::min)
    };
    for (k, c) in assembly.chains.iter().enumerate() {
        let (_, ink) = colours(k);
        let (first, r) = (c.placed.centres_whole[0], c.placed.radius);
        let at = (0..16)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 16.0;
                [first[0] + 2.0 * r * a.cos(), first[1] + 2.0 * r * a.sin()]
            })
            .max_by(|&p, &q| clearance(p).total_cmp(&clearance(q)))
            .expect("sixteen places");
        add_number(picture, k + 1, at, 1.2 * r, ink);
    }
}

/// A cross where the target lies farthest outside every cell, and where the Hausdorff distance is
/// attained a dot and a circle of that radius, as on one chain's overlay.
fn add_score_marks(picture: &mut Picture, assembly: &Assembly, shapes: &Shapes) {
    let score = &assembly.score;
    let marks = ScoreMarks {
        deepest_uncovered: score.deepest_uncovered,
        hausdorff_farthest_target: score.hausdorff_farthest_target,
        hausdorff_pitch: score.hausdorff_pitch,
        pitch: score.pitch_target,
    };
    marks.add_to(picture, &shapes.whole);
}

/// A chain's simulated body positions at rest; none for a prediction.
fn final_positions(c: &AssembledChain) -> Option<&[Vec2]> {
    match &c.chain.fold {
        super::ChainFold::Designed(run) => Some(&run.verified.outcome.final_positions),
        super::ChainFold::Laid(laid) => laid
            .verified
            .as_ref()
            .map(|v| v.outcome.final_positions.as_slice()),
        super::ChainFold::Predicted(_) => None,
    }
}

/// Every chain folding from straight into its place on the target, as the frames of fold.gif in
/// SVG, `width_px` wide and all framed alike (for a page's slider); none in a prediction.
pub fn assembly_frame_svgs(
    assembly: &Assembly,
    shapes: &Shapes,
    width_px: u32,
) -> Result<Vec<String>, DesignError> {
    let pictures = fold_pictures(assembly, shapes)?;
    let margin = 0.5 * assembly.score.pitch_target;
    let Some(bounds) = pictures
        .iter()
        .map(|p| p.bounds(margin))
        .reduce(render::union_bounds)
    else {
        return Ok(Vec::new());
    };
    Ok(pictures
        .iter()
        .map(|p| render::to_svg(p, bounds, width_px))
        .collect())
}

/// fold.gif: [`fold_pictures`] animated.
fn animation(assembly: &Assembly, shapes: &Shapes) -> Result<Vec<u8>, DesignError> {
    Ok(render::animate(
        &fold_pictures(assembly, shapes)?,
        0.5 * assembly.score.pitch_target,
        ANIMATION_WIDTH_PX,
    )?)
}

/// Every chain folding from straight into its place on the target, all at once: each frame of a
/// chain moved by its pose, a chain that settled early held at rest.
fn fold_pictures(assembly: &Assembly, shapes: &Shapes) -> Result<Vec<Picture>, DesignError> {
    let mut chains = Vec::new();
    for c in &assembly.chains {
        let frames = match &c.chain.fold {
            super::ChainFold::Designed(run) => &run.verified.frames,
            super::ChainFold::Laid(laid) => match &laid.verified {
                Some(v) => &v.frames,
                None => continue,
            },
            super::ChainFold::Predicted(_) => continue,
        };
        let Some(pose) = c.pose else { continue };
        chains.push((c.chain.fold.sequence().model()?, frames, pose));
    }
    let length = chains.iter().map(|(_, f, _)| f.len()).max().unwrap_or(0);
    let scale = assembly.scale;
    Ok((0..length)
        .map(|i| {
            let mut picture = backdrop(shapes);
            for (k, (model, frames, pose)) in chains.iter().enumerate() {
                let Some(positions) = frames.get(i).or(frames.last()) else {
                    continue;
                };
                let to_world = |p: [f64; 2]| pose.apply([p[0] * scale, p[1] * scale]);
                render::add_chain_filled(
                    &mut picture,
                    model,
                    positions,
                    (&to_world, scale),
                    colours(k).0,
                );
            }
            picture
        })
        .collect())
}
