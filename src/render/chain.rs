//! Drawing a chain of cells as the paper does (Fig. 5b): membranes, connectors coloured by pole,
//! and a white dot per cell that is bigger for stiffer cells.
use super::{
    Picture, Primitive, RenderError, CELL_FILL, MEMBRANE_GREY, NORTH_RED, SOFTNESS_DOT, SOUTH_BLUE,
};
use crate::sim::{ChainModel, Model, SoftnessPreset, Vec2};

/// The chain at `positions`.
pub fn chain_picture(model: &ChainModel, positions: &[Vec2]) -> Picture {
    let mut picture = Picture::default();
    add_chain(&mut picture, model, positions, &|p| p, 1.0);
    picture
}

/// Adds the chain at `positions` to `picture`, each point mapped by `to_world`, a similarity
/// that scales lengths by `scale`.
pub fn add_chain(
    picture: &mut Picture,
    model: &ChainModel,
    positions: &[Vec2],
    to_world: &dyn Fn([f64; 2]) -> [f64; 2],
    scale: f64,
) {
    add_chain_filled(picture, model, positions, (to_world, scale), CELL_FILL);
}

/// [`add_chain`] with the cells filled by `fill`.
pub fn add_chain_filled(
    picture: &mut Picture,
    model: &ChainModel,
    positions: &[Vec2],
    (to_world, scale): (&dyn Fn([f64; 2]) -> [f64; 2], f64),
    fill: super::Rgb,
) {
    let r = model.body_radius * scale;
    for i in 0..model.num_cells() {
        let ring: Vec<[f64; 2]> = model
            .cell_bodies(positions, i)
            .iter()
            .map(|p| to_world([p.x, p.y]))
            .collect();
        let centre = ring
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        let centre = [centre[0] / ring.len() as f64, centre[1] / ring.len() as f64];
        picture.push(Primitive::Polygon {
            points: ring.clone(),
            fill,
            stroke: MEMBRANE_GREY,
            stroke_width: r,
        });
        for (p, charge) in model.connector_points(positions, i) {
            let fill = if charge > 0.0 { NORTH_RED } else { SOUTH_BLUE };
            picture.push(Primitive::Disc {
                centre: to_world([p.x, p.y]),
                radius: 0.8 * r,
                fill,
                stroke: None,
            });
        }
        let dot = stiffness_dot_radius(model.cfg.model, model.cells[i].softness_m_per_n)
            * model.cfg.cell_radius
            * scale;
        picture.push(Primitive::Disc {
            centre,
            radius: dot,
            fill: SOFTNESS_DOT,
            stroke: Some(MEMBRANE_GREY),
        });
    }
}

/// Dot radius as a fraction of the cell radius: 0.12 for `model`'s softest preset up to 0.5 for
/// its stiffest, logarithmic in softness in between.
fn stiffness_dot_radius(model: Model, softness_m_per_n: f64) -> f64 {
    let soft = model.preset_softness_m_per_n(SoftnessPreset::MaxSoft).ln();
    let stiff = model.preset_softness_m_per_n(SoftnessPreset::MaxStiff).ln();
    let t = ((soft - softness_m_per_n.ln()) / (soft - stiff)).clamp(0.0, 1.0);
    0.12 + 0.38 * t
}

/// An animated GIF of a fold: one frame per set of body positions, all framed alike.
pub fn fold_animation(
    model: &ChainModel,
    frames: &[Vec<Vec2>],
    width_px: u32,
) -> Result<Vec<u8>, RenderError> {
    let pictures: Vec<Picture> = frames.iter().map(|p| chain_picture(model, p)).collect();
    animate(&pictures, model.cfg.cell_radius * 0.5, width_px)
}

/// An animated GIF of `pictures`, all framed alike with `margin` (world units) around them.
pub fn animate(pictures: &[Picture], margin: f64, width_px: u32) -> Result<Vec<u8>, RenderError> {
    let bounds = pictures
        .iter()
        .map(|p| p.bounds(margin))
        .reduce(super::union_bounds)
        .ok_or_else(|| RenderError::Encode("no frames to animate".into()))?;
    let pixmaps: Vec<_> = pictures
        .iter()
        .map(|p| super::rasterize(p, bounds, width_px))
        .collect();
    super::encode_gif(&pixmaps, 80)
}
