//! The frames of a fold as SVG, for the page's slider (the overlay is the library's).
use softfold::render::{self, Picture};
use softfold::sim::{ChainModel, Vec2};

/// Width of a fold frame, px.
const FRAME_WIDTH_PX: u32 = 480;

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
