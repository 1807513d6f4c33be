//! Output files are written atomically (temporary sibling, then rename) so that a failed run never
//! leaves a partial file behind.
use std::path::Path;

use anyhow::{Context, Result};

/// Writes `bytes` to `path` atomically: a crash or error mid-write leaves no file at `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create directory {}", dir.display()))?;
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let tmp = dir.join(format!(".{}.partial", name.to_string_lossy()));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", path.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}

/// Serializes `value` as pretty JSON and writes it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Writes a figure as PNG at `png` and as SVG beside it.
pub fn write_figure(png: &Path, svg: &str) -> Result<()> {
    write_atomic(&png.with_extension("svg"), svg.as_bytes())?;
    write_atomic(png, &softfold::render::figure::svg_to_png(svg)?)
}
