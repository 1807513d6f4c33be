//! What a target spec names (a built-in, or a PNG, SVG or JSON polyline file), read before it
//! becomes one target or several ([`super::Shapes`]).
use std::path::Path;

use super::builtin::{builtin_listing_names, builtin_svg};
use super::error::ShapeError;
use super::mask::{Frame, Mask};
use super::raster::{png_region, svg_region, ShapeCount};
use super::target::{PolylineFile, SourceKind};

/// What a target spec names, before it becomes one or more targets.
pub(crate) enum Source {
    Mask {
        kind: SourceKind,
        mask: Mask,
        frame: Frame,
    },
    Polyline {
        points: Vec<[f64; 2]>,
        closed: bool,
    },
}

impl Source {
    /// A built-in target by name (see [`super::builtin_listing`]) or a file by its extension: `.png`,
    /// `.svg` or `.json` (polyline); a picture of several shapes only when `count` allows it.
    pub(crate) fn load(spec: &str, count: ShapeCount) -> Result<Source, ShapeError> {
        let masked = |kind, (mask, frame)| Source::Mask { kind, mask, frame };
        if let Some(svg) = builtin_svg(spec) {
            return Ok(masked(
                SourceKind::Builtin,
                svg_region(spec, svg.as_bytes(), count)?,
            ));
        }
        let path = Path::new(spec);
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let Some(ext @ ("png" | "svg" | "json")) = ext.as_deref() else {
            return Err(if path.exists() {
                ShapeError::UnknownExtension {
                    name: spec.to_string(),
                }
            } else {
                ShapeError::UnknownTarget {
                    name: spec.to_string(),
                    builtins: builtin_listing_names(),
                }
            });
        };
        let bytes = crate::input::read_limited(path).map_err(|error| ShapeError::Input {
            name: spec.to_string(),
            error,
        })?;
        Ok(match ext {
            "png" => masked(SourceKind::Png, png_region(spec, &bytes, count)?),
            "svg" => masked(SourceKind::Svg, svg_region(spec, &bytes, count)?),
            _ => {
                let file = PolylineFile::parse(&bytes).map_err(|detail| ShapeError::BadFormat {
                    name: spec.to_string(),
                    format: "JSON polyline",
                    detail,
                })?;
                Source::Polyline {
                    points: file.points,
                    closed: file.closed,
                }
            }
        })
    }
}
