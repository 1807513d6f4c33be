use std::fmt::Write;

use super::{Bounds, Picture, Primitive, Rgb};

fn colour(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

fn points_attr(points: &[[f64; 2]]) -> String {
    // The SVG y axis points down: flip world y.
    points
        .iter()
        .map(|p| format!("{:.4},{:.4}", p[0], -p[1]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// An SVG document of `picture` framed on `bounds`, `width_px` wide.
pub fn to_svg(picture: &Picture, bounds: Bounds, width_px: u32) -> String {
    let (w, h) = (bounds[2] - bounds[0], bounds[3] - bounds[1]);
    let height_px = (width_px as f64 * h / w).round().max(1.0);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width_px}\" height=\"{height_px}\" viewBox=\"{:.4} {:.4} {:.4} {:.4}\">\n",
        bounds[0], -bounds[3], w, h
    );
    let _ = writeln!(
        out,
        "<rect x=\"{:.4}\" y=\"{:.4}\" width=\"{w:.4}\" height=\"{h:.4}\" fill=\"white\"/>",
        bounds[0], -bounds[3]
    );
    for prim in &picture.primitives {
        let _ = match prim {
            Primitive::Polygon { points, fill, stroke, stroke_width } => writeln!(
                out,
                "<polygon points=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"{stroke_width:.4}\"/>",
                points_attr(points),
                colour(*fill),
                colour(*stroke)
            ),
            Primitive::Polyline { points, stroke, stroke_width } => writeln!(
                out,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{stroke_width:.4}\" stroke-linejoin=\"round\"/>",
                points_attr(points),
                colour(*stroke)
            ),
            Primitive::Region { loops, fill } => {
                let d: String = loops.iter().map(|l| format!("M{}Z", points_attr(l).replace(' ', " L"))).collect();
                writeln!(out, "<path d=\"{d}\" fill=\"{}\" fill-rule=\"evenodd\"/>", colour(*fill))
            }
            Primitive::Disc { centre, radius, fill, stroke } => {
                let outline = stroke.map_or(String::new(), |s| format!(" stroke=\"{}\" stroke-width=\"{:.4}\"", colour(s), radius * 0.2));
                writeln!(out, "<circle cx=\"{:.4}\" cy=\"{:.4}\" r=\"{radius:.4}\" fill=\"{}\"{outline}/>", centre[0], -centre[1], colour(*fill))
            }
        };
    }
    out.push_str("</svg>\n");
    out
}
