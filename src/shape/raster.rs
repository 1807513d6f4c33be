//! Turning pictures into region masks: PNG decoding, SVG rasterization, foreground detection.
use std::borrow::Cow;
use std::io::Cursor;

use resvg::{tiny_skia, usvg};

use super::error::ShapeError;
use super::mask::{Frame, Mask};
use crate::input::{quoted, read_to_limit, utf8_text, InputError};

/// Longer side, in pixels, at which SVG drawings are rasterized: fine enough that a letter
/// stroke one cell wide is ~40 px across, coarse enough that thinning stays fast.
const SVG_LONG_SIDE_PX: f64 = 320.0;
/// Transparent border around a rasterized SVG so that the shape never touches the image edge.
const SVG_MARGIN_PX: f64 = 4.0;
/// PNGs larger than this on their longer side are box-averaged down before thresholding.
const PNG_MAX_SIDE_PX: usize = 1024;
/// Most pixels a PNG may have, read from its header before it is decoded: 40 megapixels (e.g.
/// 8000 x 5000), at most 320 MB decoded (16-bit RGBA); it is then averaged down band by band.
pub const MAX_PNG_PIXELS: u64 = 40_000_000;
/// Deepest nesting of elements an SVG may have: far more than a drawing needs, and far less
/// than the depth (about 20,000) at which the XML parser's recursion overflows the stack.
pub const MAX_SVG_DEPTH: usize = 256;
/// Most elements an SVG may have: the parsed tree's memory grows with them.
pub const MAX_SVG_ELEMENTS: usize = 200_000;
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

/// How many shapes a picture may hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ShapeCount {
    /// One: several disconnected shapes are an error.
    One,
    /// Any number: their mask is returned as it is, pinholes not filled when there are several
    /// (each shape's are filled on its own, [`fill_pinholes`]).
    Several,
}

/// Decodes a PNG (any bit depth, grey or colour, with or without alpha) into a region mask in
/// the PNG's pixel frame (world = source pixels with y negated). At most [`MAX_PNG_PIXELS`].
pub(crate) fn png_region(
    name: &str,
    bytes: &[u8],
    count: ShapeCount,
) -> Result<(Mask, Frame), ShapeError> {
    let bad = |e: image::ImageError| ShapeError::BadFormat {
        name: name.to_string(),
        format: "PNG",
        detail: e.to_string(),
    };
    let reader = || image::ImageReader::with_format(Cursor::new(bytes), image::ImageFormat::Png);
    // The header alone first: a small file can claim a huge image.
    let (w, h) = reader().into_dimensions().map_err(bad)?;
    let pixels = u64::from(w) * u64::from(h);
    if pixels > MAX_PNG_PIXELS {
        return Err(ShapeError::OverLimit {
            name: name.to_string(),
            detail: format!(
                "the PNG is {w} x {h} pixels ({:.1} megapixels), more than the {} megapixels a target may have",
                pixels as f64 / 1e6,
                MAX_PNG_PIXELS / 1_000_000
            ),
        });
    }
    let img = reader().decode().map_err(bad)?;
    image_region(name, &img, count)
}

/// The region mask of a decoded image, as [`png_region`] finds it.
fn image_region(
    name: &str,
    img: &image::DynamicImage,
    count: ShapeCount,
) -> Result<(Mask, Frame), ShapeError> {
    let factor = (img.width().max(img.height()) as usize)
        .div_ceil(PNG_MAX_SIDE_PX)
        .max(1);
    let mask = foreground(name, &averaged(img, factor), count)?;
    let frame = Frame {
        origin: [0.0, 0.0],
        pixel_size: factor as f64,
    };
    Ok((mask, frame))
}

/// The region of a boolean image (`width` x `height`, row-major, row 0 at the top; true is the
/// shape): what [`png_region`] finds in the image saved as a black-on-white PNG, of one shape or
/// of as many as `count` allows.
pub(crate) fn pixels_region(
    name: &str,
    (width, height): (usize, usize),
    pixels: &[bool],
    count: ShapeCount,
) -> Result<(Mask, Frame), ShapeError> {
    let over = |detail: String| ShapeError::OverLimit {
        name: name.to_string(),
        detail,
    };
    if pixels.len() != width * height {
        return Err(ShapeError::BadFormat {
            name: name.to_string(),
            format: "boolean image",
            detail: format!("{} pixels for a {width} x {height} image", pixels.len()),
        });
    }
    if pixels.len() as u64 > MAX_PNG_PIXELS {
        return Err(over(format!(
            "the image is {width} x {height} pixels, more than the {} megapixels a target may have",
            MAX_PNG_PIXELS / 1_000_000
        )));
    }
    let (w, h) = (width as u32, height as u32);
    let grey: Vec<u8> = pixels.iter().map(|&p| if p { 0 } else { 255 }).collect();
    let img = image::GrayImage::from_raw(w, h, grey).ok_or_else(|| ShapeError::EmptyImage {
        name: name.to_string(),
    })?;
    image_region(name, &image::DynamicImage::ImageLuma8(img), count)
}

/// Grey level (composited over white, so that transparent pixels read as light background) and
/// opacity of `img`, box-averaged by an integer factor. Converted to floating point one band of
/// `factor` rows at a time, so that no full-size copy is made beside the decoded image.
fn averaged(img: &image::DynamicImage, factor: usize) -> Picture {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (out_w, out_h) = (w.div_ceil(factor), h.div_ceil(factor));
    let mut out = Picture {
        width: out_w,
        height: out_h,
        grey: vec![0.0; out_w * out_h],
        alpha: vec![0.0; out_w * out_h],
    };
    let mut count = vec![0.0f32; out_w * out_h];
    for band in 0..out_h {
        let top = band * factor;
        let rows = factor.min(h - top);
        let rgba = img
            .crop_imm(0, top as u32, w as u32, rows as u32)
            .to_rgba32f();
        for (c, _, p) in rgba.enumerate_pixels() {
            let [r, g, b, a] = p.0;
            let lum = 0.2126 * r + 0.7152 * g + 0.0722 * b;
            let i = band * out_w + c as usize / factor;
            out.grey[i] += lum * a + (1.0 - a);
            out.alpha[i] += a;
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
pub(crate) fn svg_region(
    name: &str,
    bytes: &[u8],
    count: ShapeCount,
) -> Result<(Mask, Frame), ShapeError> {
    let bad = |detail: String| ShapeError::BadFormat {
        name: name.to_string(),
        format: "SVG",
        detail,
    };
    let text = svg_text(bytes).map_err(|e| match e {
        InputError::TooLarge => ShapeError::Input {
            name: name.to_string(),
            error: e,
        },
        other => bad(other.to_string()),
    })?;
    // XML allows a UTF-8 byte-order mark (JSON inputs are refused with one, to say so).
    let text = text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&text);
    let text = utf8_text(text).map_err(|e| bad(e.to_string()))?;
    check_svg_elements(text).map_err(|detail| ShapeError::OverLimit {
        name: name.to_string(),
        detail,
    })?;
    let tree = parse_svg(name, text)?;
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
    let mask = foreground(name, &picture, count)?;
    if mask.count() == 0 {
        return Err(no_geometry());
    }
    let frame = Frame {
        origin: [x0 - SVG_MARGIN_PX / scale, -(y0 - SVG_MARGIN_PX / scale)],
        pixel_size: 1.0 / scale,
    };
    Ok((mask, frame))
}

/// Most characters of an image reference quoted in a message.
const MAX_QUOTED_HREF_CHARS: usize = 80;

/// The SVG's tree, refused when it draws an image or applies a filter effect. An image is not
/// part of a target's shapes, and reading one would read whatever file (a device, a FIFO, a
/// large drawing) or embedded picture it names; a filter's cost (e.g. `feTurbulence` with a
/// million octaves) is unbounded. Both are refused by name rather than ignored, since the
/// shape drawn without them is not the shape the file shows.
fn parse_svg(name: &str, text: &str) -> Result<usvg::Tree, ShapeError> {
    let images: std::sync::Arc<std::sync::Mutex<Vec<String>>> = Default::default();
    let (by_data, by_string) = (images.clone(), images.clone());
    let options = usvg::Options {
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: Box::new(move |mime, _, _| {
                record(&by_data, format!("an embedded {mime} image"));
                None
            }),
            resolve_string: Box::new(move |href, _| {
                record(
                    &by_string,
                    format!("\"{}\"", quoted(href, MAX_QUOTED_HREF_CHARS)),
                );
                None
            }),
        },
        ..usvg::Options::default()
    };
    let unsupported = |detail: String| ShapeError::Unsupported {
        name: name.to_string(),
        detail,
    };
    let tree = usvg::Tree::from_str(text, &options).map_err(|e| ShapeError::BadFormat {
        name: name.to_string(),
        format: "SVG",
        detail: e.to_string(),
    })?;
    if let Some(image) = images.lock().map_or(None, |i| i.first().cloned()) {
        return Err(unsupported(format!(
            "the SVG draws an image ({image}), and a target is drawn from the SVG's own shapes only: remove the <image> or trace it as paths"
        )));
    }
    if !tree.filters().is_empty() {
        return Err(unsupported(
            "the SVG applies a filter effect (<filter>), whose cost has no bound: remove the filter (a target needs only the shapes' fill and stroke)".into(),
        ));
    }
    Ok(tree)
}

fn record(images: &std::sync::Mutex<Vec<String>>, what: String) {
    if let Ok(mut images) = images.lock() {
        images.push(what);
    }
}

/// The SVG's text bytes, decompressed (to at most [`crate::input::MAX_INPUT_BYTES`]) when gzip-compressed
/// (SVGZ), so that a small file cannot expand without bound.
fn svg_text(bytes: &[u8]) -> Result<Cow<'_, [u8]>, InputError> {
    if !bytes.starts_with(&[0x1f, 0x8b]) {
        return Ok(Cow::Borrowed(bytes));
    }
    read_to_limit(flate2::read::GzDecoder::new(bytes))
        .map(Cow::Owned)
        .map_err(|e| match e {
            InputError::Io(e) => InputError::Encoding(format!("malformed gzip compression: {e}")),
            other => other,
        })
}

/// Refuses an SVG whose elements nest deeper than [`MAX_SVG_DEPTH`] or number more than
/// [`MAX_SVG_ELEMENTS`], by a scan of its tags before it is parsed (the parser recurses on
/// nesting). Tags inside DTD entity values count too: an entity expands to its elements.
fn check_svg_elements(text: &str) -> Result<(), String> {
    let bytes = text.as_bytes();
    let (mut depth, mut elements) = (0usize, 0usize);
    let mut i = 0;
    while let Some(offset) = bytes[i..].iter().position(|&b| b == b'<') {
        i += offset;
        let rest = &bytes[i..];
        let after = |end: &[u8]| {
            rest.windows(end.len())
                .position(|w| w == end)
                .map_or(bytes.len(), |p| i + p + end.len())
        };
        i = if rest.starts_with(b"<!--") {
            after(b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            after(b"]]>")
        } else if rest.starts_with(b"<?") {
            after(b"?>")
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            after(b">")
        } else if rest
            .get(1)
            .is_some_and(|&b| b.is_ascii_alphabetic() || b == b'_' || b >= 0x80)
        {
            let end = tag_end(bytes, i + 1);
            elements += 1;
            if bytes[..end].last() != Some(&b'/') {
                depth += 1;
            }
            (end + 1).min(bytes.len())
        } else {
            // `<!DOCTYPE`, `<!ENTITY`: scanned on, so that the tags in entity values count.
            i + 1
        };
        if depth > MAX_SVG_DEPTH {
            return Err(format!(
                "SVG elements are nested more than {MAX_SVG_DEPTH} deep"
            ));
        }
        if elements > MAX_SVG_ELEMENTS {
            return Err(format!("the SVG has more than {MAX_SVG_ELEMENTS} elements"));
        }
    }
    Ok(())
}

/// Index of the `>` that closes the tag whose name starts at `from`, skipping quoted attribute
/// values (which may hold `>`); the end of the text when there is none.
fn tag_end(bytes: &[u8], from: usize) -> usize {
    let mut quote = None;
    for (k, &b) in bytes.iter().enumerate().skip(from) {
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'>' => return k,
            None => {}
        }
    }
    bytes.len()
}

/// Separates shape from background. Opacity decides when the picture has transparent parts;
/// otherwise the grey level, split by Otsu's threshold. Of the two classes, the background is
/// the one that covers most of the image border, so dark-on-light and light-on-dark both work.
/// Specks are dropped and pinholes filled, so scanning noise does not add shapes or loops.
fn foreground(name: &str, p: &Picture, count: ShapeCount) -> Result<Mask, ShapeError> {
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
    match (shapes, count) {
        (0, _) => Err(empty()),
        (1, _) => {
            fill_pinholes(&mut mask);
            Ok(mask)
        }
        (_, ShapeCount::Several) => Ok(mask),
        (count, ShapeCount::One) => Err(ShapeError::Disconnected {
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
pub(crate) fn fill_pinholes(mask: &mut Mask) {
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
