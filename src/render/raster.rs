use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use super::{Bounds, Picture, Primitive, RenderError, Rgb};

fn paint(c: Rgb) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(c.0, c.1, c.2, 255));
    p.anti_alias = true;
    p
}

fn path_of(points: &[[f64; 2]], close: bool) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    let (first, rest) = points.split_first()?;
    pb.move_to(first[0] as f32, first[1] as f32);
    for p in rest {
        pb.line_to(p[0] as f32, p[1] as f32);
    }
    if close {
        pb.close();
    }
    pb.finish()
}

/// Draws `picture` framed on `bounds` into a pixmap `width_px` wide (white background).
pub fn rasterize(picture: &Picture, bounds: Bounds, width_px: u32) -> Pixmap {
    let (w, h) = (bounds[2] - bounds[0], bounds[3] - bounds[1]);
    let height_px = ((width_px as f64 * h / w).round() as u32).max(1);
    let mut pixmap = Pixmap::new(width_px.max(1), height_px).expect("non-zero pixmap size");
    pixmap.fill(Color::WHITE);
    let s = width_px as f64 / w;
    // World (y up) to pixels (y down).
    let t = Transform::from_row(
        s as f32,
        0.0,
        0.0,
        -s as f32,
        (-bounds[0] * s) as f32,
        (bounds[3] * s) as f32,
    );
    for prim in &picture.primitives {
        match prim {
            Primitive::Polygon {
                points,
                fill,
                stroke,
                stroke_width,
            } => {
                if let Some(path) = path_of(points, true) {
                    pixmap.fill_path(&path, &paint(*fill), FillRule::Winding, t, None);
                    let st = Stroke {
                        width: *stroke_width as f32,
                        ..Stroke::default()
                    };
                    pixmap.stroke_path(&path, &paint(*stroke), &st, t, None);
                }
            }
            Primitive::Polyline {
                points,
                stroke,
                stroke_width,
            } => {
                if let Some(path) = path_of(points, false) {
                    let st = Stroke {
                        width: *stroke_width as f32,
                        line_join: tiny_skia::LineJoin::Round,
                        ..Stroke::default()
                    };
                    pixmap.stroke_path(&path, &paint(*stroke), &st, t, None);
                }
            }
            Primitive::Region { loops, fill } => {
                let mut pb = PathBuilder::new();
                for l in loops.iter().filter(|l| l.len() > 2) {
                    pb.move_to(l[0][0] as f32, l[0][1] as f32);
                    l[1..]
                        .iter()
                        .for_each(|p| pb.line_to(p[0] as f32, p[1] as f32));
                    pb.close();
                }
                if let Some(path) = pb.finish() {
                    pixmap.fill_path(&path, &paint(*fill), FillRule::EvenOdd, t, None);
                }
            }
            Primitive::Disc {
                centre,
                radius,
                fill,
                stroke,
            } => {
                if let Some(path) =
                    PathBuilder::from_circle(centre[0] as f32, centre[1] as f32, *radius as f32)
                {
                    pixmap.fill_path(&path, &paint(*fill), FillRule::Winding, t, None);
                    if let Some(s) = stroke {
                        let st = Stroke {
                            width: (*radius * 0.2) as f32,
                            ..Stroke::default()
                        };
                        pixmap.stroke_path(&path, &paint(*s), &st, t, None);
                    }
                }
            }
        }
    }
    pixmap
}

/// PNG bytes of a pixmap.
pub fn encode_png(pixmap: &Pixmap) -> Result<Vec<u8>, RenderError> {
    pixmap
        .encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}

/// An endlessly looping animated GIF of `frames` (all the same size), `delay_ms` apart.
pub fn encode_gif(frames: &[Pixmap], delay_ms: u32) -> Result<Vec<u8>, RenderError> {
    let mut bytes = Vec::new();
    {
        let mut encoder = GifEncoder::new_with_speed(&mut bytes, 10);
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(|e| RenderError::Encode(e.to_string()))?;
        for pixmap in frames {
            let image =
                RgbaImage::from_raw(pixmap.width(), pixmap.height(), pixmap.data().to_vec())
                    .ok_or_else(|| RenderError::Encode("frame size mismatch".into()))?;
            encoder
                .encode_frame(Frame::from_parts(
                    image,
                    0,
                    0,
                    Delay::from_numer_denom_ms(delay_ms, 1),
                ))
                .map_err(|e| RenderError::Encode(e.to_string()))?;
        }
    }
    Ok(bytes)
}
