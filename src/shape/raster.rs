//! Turning pictures into region masks: PNG decoding, SVG rasterization, foreground detection.
use resvg::{tiny_skia, usvg};

use super::error::ShapeError;
use super::mask::{Frame, Mask};

/// Longer side, in pixels, at which SVG drawings are rasterized: fine enough that a letter
/// stroke one cell wide is ~40 px across, coarse enough that thinning stays fast.
const SVG_LONG_SIDE_PX: f64 = 320.0;
/// Transparent border around a rasterized SVG so that the shape never touches the image edge.
const SVG_MARGIN_PX: f64 = 4.0;
/// PNGs larger than this on their longer side are box-averaged down before thresholding.
const PNG_MAX_SIDE_PX: usize = 1024;
/// Grey-level contrast below which an image is taken as a single colour (no shape).
const MIN_CONTRAST: f32 = 0.1;
/// Foreground (or hole) components smaller than this fraction of the largest shape are noise.
const SPECK_FRACTION: f64 = 0.01;

/// Per-pixel grey level and opacity, both in [0, 1], row-major.
struct Picture {
    width: usize,
    height: usize,
    grey: Vec<f32>,
    alpha: Vec<f32>,
}

/// Decodes a PNG (any bit depth, grey or colour, with or without alpha) into a region mask in
/// the PNG's pixel frame (world = source pixels with y negated).
pub(crate) fn png_region(name: &str, bytes: &[u8]) -> Result<(Mask, Frame), ShapeError> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png).map_err(|e| {
        ShapeError::BadFormat {
            name: name.to_string(),
            format: "PNG",
            detail: e.to_string(),
        }
    })?;
    let rgba = img.to_rgba32f();
    let (w, h) = (rgba.width() as usize, rgba.height() as usize);
    let mut picture = Picture {
        width: w,
        height: h,
        grey: Vec::with_capacity(w * h),
        alpha: Vec::with_capacity(w * h),
    };
    for p in rgba.pixels() {
        let [r, g, b, a] = p.0;
        // Composite over white so that transparent pixels read as light background.
        let lum = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        picture.grey.push(lum * a + (1.0 - a));
        picture.alpha.push(a);
    }
    let factor = w.max(h).div_ceil(PNG_MAX_SIDE_PX).max(1);
    let picture = downsample(picture, factor);
    let mask = foreground(name, &picture)?;
    let frame = Frame {
        origin: [0.0, 0.0],
        pixel_size: factor as f64,
    };
    Ok((mask, frame))
}

/// Box-averages by an integer factor (a no-op for factor 1).
fn downsample(p: Picture, factor: usize) -> Picture {
    if factor == 1 {
        return p;
    }
    let (w, h) = (p.width.div_ceil(factor), p.height.div_ceil(factor));
    let mut out = Picture {
        width: w,
        height: h,
        grey: vec![0.0; w * h],
        alpha: vec![0.0; w * h],
    };
    let mut count = vec![0.0f32; w * h];
    for r in 0..p.height {
        for c in 0..p.width {
            let i = (r / factor) * w + c / factor;
            out.grey[i] += p.grey[r * p.width + c];
            out.alpha[i] += p.alpha[r * p.width + c];
            count[i] += 1.0;
        }
    }
    for ((g, a), n) in out.grey.iter_mut().zip(&mut out.alpha).zip(&count) {
        *g /= n;
        *a /= n;
    }
    out
}

/// Parses and rasterizes an SVG (transforms, viewBox, fills and strokes honoured by usvg) into
/// a region mask whose world frame is the SVG canvas with y negated.
pub(crate) fn svg_region(name: &str, bytes: &[u8]) -> Result<(Mask, Frame), ShapeError> {
    let tree = usvg::Tree::from_data(bytes, &usvg::Options::default()).map_err(|e| {
        ShapeError::BadFormat {
            name: name.to_string(),
            format: "SVG",
            detail: e.to_string(),
        }
    })?;
    let no_geometry = || ShapeError::NoGeometry {
        name: name.to_string(),
    };
    let bbox = tree.root().abs_stroke_bounding_box();
    if !tree.root().has_children() || bbox.width() <= 0.0 || bbox.height() <= 0.0 {
        return Err(no_geometry());
    }
    let scale = SVG_LONG_SIDE_PX / f64::from(bbox.width().max(bbox.height()));
    let w = (f64::from(bbox.width()) * scale + 2.0 * SVG_MARGIN_PX).ceil() as u32;
    let h = (f64::from(bbox.height()) * scale + 2.0 * SVG_MARGIN_PX).ceil() as u32;
    let mut pixmap = tiny_skia::Pixmap::new(w, h).ok_or_else(no_geometry)?;
    let (x0, y0) = (f64::from(bbox.x()), f64::from(bbox.y()));
    let transform = tiny_skia::Transform::from_row(
        scale as f32,
        0.0,
        0.0,
        scale as f32,
        (SVG_MARGIN_PX - x0 * scale) as f32,
        (SVG_MARGIN_PX - y0 * scale) as f32,
    );
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    let mut picture = Picture {
        width: w as usize,
        height: h as usize,
        grey: Vec::new(),
        alpha: Vec::new(),
    };
    for p in pixmap.pixels() {
        let a = f32::from(p.alpha()) / 255.0;
        // Premultiplied colour composited over white.
        let lum = (0.2126 * f32::from(p.red())
            + 0.7152 * f32::from(p.green())
            + 0.0722 * f32::from(p.blue()))
            / 255.0;
        picture.grey.push(lum + (1.0 - a));
        picture.alpha.push(a);
    }
    let mask = foreground(name, &picture)?;
    if mask.count() == 0 {
        return Err(no_geometry());
    }
    let frame = Frame {
        origin: [x0 - SVG_MARGIN_PX / scale, -(y0 - SVG_MARGIN_PX / scale)],
        pixel_size: 1.0 / scale,
    };
    Ok((mask, frame))
}

/// Separates shape from background. Opacity decides when the picture has transparent parts;
/// otherwise the grey level, split by Otsu's threshold. Of the two classes, the background is
/// the one that covers most of the image border, so dark-on-light and light-on-dark both work.
/// Specks are dropped and pinholes filled, so scanning noise does not add shapes or loops.
fn foreground(name: &str, p: &Picture) -> Result<Mask, ShapeError> {
    let empty = || ShapeError::EmptyImage {
        name: name.to_string(),
    };
    let has_transparency = p.alpha.iter().any(|&a| a < 0.5) && p.alpha.iter().any(|&a| a >= 0.5);
    let (values, threshold) = if has_transparency {
        (&p.alpha, 0.5)
    } else {
        let (lo, hi) = p
            .grey
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &g| {
                (lo.min(g), hi.max(g))
            });
        if hi - lo < MIN_CONTRAST {
            return Err(empty());
        }
        (&p.grey, otsu_threshold(&p.grey))
    };
    let high = Mask::from_fn(p.width, p.height, |c, r| {
        values[r * p.width + c] >= threshold
    });
    let high_on_border = border_pixels(p.width, p.height)
        .filter(|&(c, r)| high.get(c, r))
        .count();
    let border_len = border_pixels(p.width, p.height).count();
    let shape_is_high = 2 * high_on_border < border_len;
    let mut mask = Mask::from_fn(p.width, p.height, |c, r| high.get(c, r) == shape_is_high);
    let shapes = remove_specks(&mut mask);
    match shapes {
        0 => Err(empty()),
        1 => {
            fill_pinholes(&mut mask);
            Ok(mask)
        }
        count => Err(ShapeError::Disconnected {
            name: name.to_string(),
            count,
        }),
    }
}

fn border_pixels(w: usize, h: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..h)
        .flat_map(move |r| (0..w).map(move |c| (c, r)))
        .filter(move |&(c, r)| c == 0 || r == 0 || c + 1 == w || r + 1 == h)
}

/// Otsu's threshold on a 256-bin histogram of values in [0, 1].
fn otsu_threshold(values: &[f32]) -> f32 {
    let bin = |v: f32| ((v.clamp(0.0, 1.0) * 255.0).round()) as usize;
    let mut hist = [0f64; 256];
    for &v in values {
        hist[bin(v)] += 1.0;
    }
    let total: f64 = hist.iter().sum();
    let sum_all: f64 = hist.iter().enumerate().map(|(i, &n)| i as f64 * n).sum();
    let (mut w_low, mut sum_low) = (0.0, 0.0);
    let (mut best, mut best_var) = (0usize, -1.0);
    for (i, &n) in hist.iter().enumerate() {
        w_low += n;
        sum_low += i as f64 * n;
        let w_high = total - w_low;
        if w_low == 0.0 || w_high == 0.0 {
            continue;
        }
        let diff = sum_low / w_low - (sum_all - sum_low) / w_high;
        let var = w_low * w_high * diff * diff;
        if var > best_var {
            best_var = var;
            best = i;
        }
    }
    // Values in bin `best` and below are the low class.
    (best as f32 + 0.5) / 255.0
}

/// Clears foreground components much smaller than the largest; returns how many remain.
fn remove_specks(mask: &mut Mask) -> usize {
    let comps = mask.components();
    let Some(largest) = comps.first().map(Vec::len) else {
        return 0;
    };
    let min_size = (largest as f64 * SPECK_FRACTION).ceil() as usize;
    let mut kept = 0;
    for comp in &comps {
        if comp.len() >= min_size {
            kept += 1;
        } else {
            for &(c, r) in comp {
                mask.set(c, r, false);
            }
        }
    }
    kept
}

/// Fills holes (background components not touching the border) much smaller than the shape.
fn fill_pinholes(mask: &mut Mask) {
    let (w, h) = (mask.width(), mask.height());
    let inverse = Mask::from_fn(w, h, |c, r| !mask.get(c, r));
    let max_hole = (mask.count() as f64 * SPECK_FRACTION) as usize;
    for hole in inverse.components() {
        let on_border = hole
            .iter()
            .any(|&(c, r)| c == 0 || r == 0 || c + 1 == w || r + 1 == h);
        if !on_border && hole.len() <= max_hole {
            for &(c, r) in &hole {
                mask.set(c, r, true);
            }
        }
    }
}
