//! Minimal raster plotting (tiny-skia) for target previews: world coordinates
//! (y up) mapped onto a pixmap with independent x and y scales. No text: tiny-skia has none.
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use super::RenderError;

pub struct Canvas {
    pixmap: Pixmap,
    scale: [f64; 2],
    offset: [f64; 2],
}

/// An RGBA colour, 0-255 per channel.
pub type Rgba = [u8; 4];

fn paint(color: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(color[0], color[1], color[2], color[3]));
    p.anti_alias = true;
    p
}

impl Canvas {
    /// A white canvas of `width` x `height` pixels showing the world box `[[x0, y0], [x1, y1]]`
    /// inside a margin of `margin` pixels; `keep_aspect` uses one scale for both axes.
    pub fn new(
        width: u32,
        height: u32,
        world: [[f64; 2]; 2],
        margin: f64,
        keep_aspect: bool,
    ) -> Result<Canvas, RenderError> {
        let mut pixmap = Pixmap::new(width, height).ok_or(RenderError::Size { width, height })?;
        pixmap.fill(Color::WHITE);
        let span = [
            (world[1][0] - world[0][0]).max(1e-12),
            (world[1][1] - world[0][1]).max(1e-12),
        ];
        let mut scale = [
            (f64::from(width) - 2.0 * margin) / span[0],
            (f64::from(height) - 2.0 * margin) / span[1],
        ];
        if keep_aspect {
            let s = scale[0].min(scale[1]);
            scale = [s, s];
        }
        // Centre the box; y flips because pixel rows go down.
        let offset = [
            0.5 * f64::from(width) - scale[0] * 0.5 * (world[0][0] + world[1][0]),
            0.5 * f64::from(height) + scale[1] * 0.5 * (world[0][1] + world[1][1]),
        ];
        Ok(Canvas {
            pixmap,
            scale,
            offset,
        })
    }

    /// Pixel position of a world point.
    pub fn to_px(&self, p: [f64; 2]) -> (f32, f32) {
        (
            (self.offset[0] + self.scale[0] * p[0]) as f32,
            (self.offset[1] - self.scale[1] * p[1]) as f32,
        )
    }

    fn path(&self, points: &[[f64; 2]], closed: bool) -> Option<tiny_skia::Path> {
        let mut pb = PathBuilder::new();
        let (first, rest) = points.split_first()?;
        let (x, y) = self.to_px(*first);
        pb.move_to(x, y);
        for &p in rest {
            let (x, y) = self.to_px(p);
            pb.line_to(x, y);
        }
        if closed {
            pb.close();
        }
        pb.finish()
    }

    pub fn polyline(&mut self, points: &[[f64; 2]], closed: bool, color: Rgba, width_px: f32) {
        if let Some(path) = self.path(points, closed) {
            let stroke = Stroke {
                width: width_px,
                ..Stroke::default()
            };
            self.pixmap
                .stroke_path(&path, &paint(color), &stroke, Transform::identity(), None);
        }
    }

    /// Fills closed loops with the even-odd rule, so holes stay empty.
    pub fn fill_loops(&mut self, loops: &[Vec<[f64; 2]>], color: Rgba) {
        let mut pb = PathBuilder::new();
        for l in loops {
            if let Some((first, rest)) = l.split_first() {
                let (x, y) = self.to_px(*first);
                pb.move_to(x, y);
                for &p in rest {
                    let (x, y) = self.to_px(p);
                    pb.line_to(x, y);
                }
                pb.close();
            }
        }
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(
                &path,
                &paint(color),
                FillRule::EvenOdd,
                Transform::identity(),
                None,
            );
        }
    }

    /// A circle of a radius in world units (x scale), outlined or filled.
    pub fn circle(&mut self, centre: [f64; 2], radius: f64, color: Rgba, fill: bool) {
        let (x, y) = self.to_px(centre);
        self.circle_px(x, y, (radius * self.scale[0]) as f32, color, fill);
    }

    /// A circle of a radius in pixels (markers).
    pub fn circle_px(&mut self, x: f32, y: f32, r: f32, color: Rgba, fill: bool) {
        let Some(path) = PathBuilder::from_circle(x, y, r.max(0.5)) else {
            return;
        };
        if fill {
            self.pixmap.fill_path(
                &path,
                &paint(color),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        } else {
            let stroke = Stroke {
                width: 1.5,
                ..Stroke::default()
            };
            self.pixmap
                .stroke_path(&path, &paint(color), &stroke, Transform::identity(), None);
        }
    }

    pub fn encode_png(&self) -> Result<Vec<u8>, RenderError> {
        self.pixmap
            .encode_png()
            .map_err(|e| RenderError::Encode(e.to_string()))
    }
}
