//! A design's target as the page sends it: a built-in's name, a drawn polyline, or an uploaded
//! PNG, SVG or JSON polyline file; a built-in or a picture may be of several shapes (`EPFL`).
use std::path::Path;

use base64::Engine;
use serde::Deserialize;
use softfold::shape::{builtin_listing, builtin_listing_names, PolylineFile, Shapes, Target};

use super::error::ApiError;

/// Largest target file the page may upload, bytes (decoded): 8 MiB, far above any drawing.
pub const MAX_UPLOAD_BYTES: usize = 8 << 20;

/// A target as a request gives it: an object of one key, `builtin`, `polyline` or `file`.
#[derive(Debug)]
pub enum TargetInput {
    /// A built-in target by name (`GET /api/targets`).
    Builtin(String),
    /// A polyline, as in a `.json` target file (drawn on the page's canvas).
    Polyline(PolylineFile),
    /// An uploaded target file.
    File(UploadedFile),
}

/// A file's name (its extension says the format) and its bytes in base64.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UploadedFile {
    name: String,
    base64: String,
}

impl<'de> Deserialize<'de> for TargetInput {
    /// Each refusal names `target` and what is wrong in it, instead of serde's "expected value"
    /// for a key it does not know.
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let map = serde_json::Map::<String, serde_json::Value>::deserialize(deserializer)?;
        let keys: Vec<String> = map.keys().map(|k| format!("`{k}`")).collect();
        let (Some((key, value)), true) = (map.into_iter().next(), keys.len() == 1) else {
            return Err(D::Error::custom(format!(
                "target must have exactly one of `builtin`, `polyline` or `file`, has {}",
                if keys.is_empty() {
                    "none".into()
                } else {
                    keys.join(", ")
                }
            )));
        };
        let at = |e: serde_json::Error| D::Error::custom(format!("target.{key}: {e}"));
        match key.as_str() {
            "builtin" => serde_json::from_value(value)
                .map(TargetInput::Builtin)
                .map_err(at),
            "polyline" => serde_json::from_value(value)
                .map(TargetInput::Polyline)
                .map_err(at),
            "file" => serde_json::from_value(value)
                .map(TargetInput::File)
                .map_err(at),
            _ => Err(D::Error::custom(format!(
                "target has {key:?}, expected one of `builtin`, `polyline` or `file`"
            ))),
        }
    }
}

/// A loaded target, of one shape or several, and the name to show for it (an upload's own file
/// name, not the temporary file it was read from).
pub struct NamedTarget {
    pub shapes: Shapes,
    pub name: String,
}

impl NamedTarget {
    fn new(shapes: Shapes, name: &str) -> Self {
        Self {
            shapes,
            name: name.to_string(),
        }
    }

    /// The whole target: its one shape, or every shape in one frame.
    pub fn target(&self) -> &Target {
        &self.shapes.whole
    }

    /// `text` naming the target as the user knows it: the library names the shapes and pieces
    /// of an upload after its temporary file (`/tmp/.../x.png#2/1`).
    pub fn renamed(&self, text: &str) -> String {
        text.replace(self.target().name(), &self.name)
    }

    /// `error`'s message naming the target as the user knows it.
    pub fn message(&self, error: impl std::fmt::Display) -> String {
        self.renamed(&error.to_string())
    }

    /// Every string of `value` naming the target as the user knows it.
    pub fn rename_all(&self, value: &mut serde_json::Value) {
        use serde_json::Value;
        match value {
            Value::String(s) => *s = self.renamed(s),
            Value::Array(items) => items.iter_mut().for_each(|v| self.rename_all(v)),
            Value::Object(map) => map.values_mut().for_each(|v| self.rename_all(v)),
            _ => {}
        }
    }
}

/// Whether `name` is a built-in target, of one shape or several.
fn is_builtin(name: &str) -> bool {
    builtin_listing().iter().any(|&(n, _)| n == name)
}

impl TargetInput {
    pub fn load(self) -> Result<NamedTarget, ApiError> {
        let unprocessable = |e: softfold::shape::ShapeError| ApiError::Unprocessable(e.to_string());
        match self {
            // Only built-ins: `Target::load` would also read any path on the server's disk.
            TargetInput::Builtin(name) if is_builtin(&name) => {
                let shapes = Shapes::load(&name).map_err(unprocessable)?;
                Ok(NamedTarget::new(shapes, &name))
            }
            TargetInput::Builtin(name) => Err(ApiError::Unprocessable(format!(
                "unknown built-in target `{name}` (built-ins: {})",
                builtin_listing_names()
            ))),
            TargetInput::Polyline(file) => {
                let name = "drawn stroke";
                let target =
                    Target::from_polyline(name, file.points, file.closed).map_err(unprocessable)?;
                Ok(NamedTarget::new(Shapes::one(target), name))
            }
            TargetInput::File(UploadedFile { name, base64 }) => {
                load_file(&safe_file_name(&name), &base64)
            }
        }
    }
}

fn load_file(name: &str, base64: &str) -> Result<NamedTarget, ApiError> {
    // Checked before decoding, so that a huge upload is not decoded first.
    if base64.len() / 4 * 3 > MAX_UPLOAD_BYTES + 3 {
        return Err(ApiError::TooLarge);
    }
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(base64.trim())
        .map_err(|e| ApiError::BadRequest(format!("{name}: the upload is not base64: {e}")))?;
    if bytes.len() > MAX_UPLOAD_BYTES {
        return Err(ApiError::TooLarge);
    }
    let extension = Path::new(name)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("json") => {
            let file = PolylineFile::parse(&bytes).map_err(|detail| {
                ApiError::Unprocessable(format!("{name}: not a valid JSON polyline file: {detail}"))
            })?;
            let target = Target::from_polyline(name, file.points, file.closed)
                .map_err(|e| ApiError::Unprocessable(e.to_string()))?;
            Ok(NamedTarget::new(Shapes::one(target), name))
        }
        Some("png" | "svg") => load_via_temp_file(name, &bytes),
        _ => Err(ApiError::Unprocessable(format!(
            "{name}: unsupported target extension (expected .png, .svg or .json)"
        ))),
    }
}

/// The library reads PNG and SVG targets from a path only: the upload goes to a file of its own
/// name in a temporary directory, removed when this returns, and the directory is taken out of
/// the library's messages again.
fn load_via_temp_file(name: &str, bytes: &[u8]) -> Result<NamedTarget, ApiError> {
    let internal = |e: std::io::Error| ApiError::Internal(format!("cannot store the upload: {e}"));
    let dir = tempfile::Builder::new()
        .prefix("softfold-serve-")
        .tempdir()
        .map_err(internal)?;
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).map_err(internal)?;
    let spec = path.to_string_lossy().into_owned();
    let shapes = Shapes::load(&spec)
        .map_err(|e| ApiError::Unprocessable(e.to_string().replace(&spec, name)))?;
    Ok(NamedTarget::new(shapes, name))
}

/// Longest uploaded file name kept, bytes: the rest of a longer one is cut (before its
/// extension), since a file system takes 255 bytes and a message needs far fewer.
const MAX_NAME_BYTES: usize = 64;

/// The last component of an uploaded file's name, with anything but letters, digits, `-`, `_`
/// and `.` replaced, so it names a file inside the temporary directory and nothing else; at
/// most [`MAX_NAME_BYTES`] bytes, its extension kept.
fn safe_file_name(name: &str) -> String {
    let last = name.rsplit(['/', '\\']).next().unwrap_or_default();
    let last = shortened(last);
    let safe: String = last
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    match safe.trim_start_matches('.') {
        "" => "upload".to_string(),
        rest => rest.to_string(),
    }
}

/// `name` cut to [`MAX_NAME_BYTES`] bytes (at a character), keeping a short extension.
fn shortened(name: &str) -> String {
    if name.len() <= MAX_NAME_BYTES {
        return name.to_string();
    }
    let extension = Path::new(name)
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .filter(|e| e.len() <= 8)
        .unwrap_or_default();
    let mut end = MAX_NAME_BYTES - extension.len();
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}{extension}", &name[..end])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upload_names_stay_inside_the_temporary_directory() {
        assert_eq!(safe_file_name("../../etc/passwd"), "passwd");
        assert_eq!(safe_file_name("C:\\x\\my letter.svg"), "my_letter.svg");
        assert_eq!(safe_file_name(".."), "upload");
        assert_eq!(safe_file_name(".hidden.png"), "hidden.png");
        let long = format!("{}.svg", "n".repeat(10 << 20));
        assert_eq!(safe_file_name(&long), format!("{}.svg", "n".repeat(60)));
    }
}
