//! The library's error type: every message is one line naming the input and the problem.
#[derive(Debug, thiserror::Error)]
pub enum ShapeError {
    #[error("{name}: {error}")]
    Input {
        name: String,
        error: crate::input::InputError,
    },
    #[error("{name}: not a valid {format} file: {detail}")]
    BadFormat {
        name: String,
        format: &'static str,
        detail: String,
    },
    #[error("{name}: unsupported target extension (expected .png, .svg or .json)")]
    UnknownExtension { name: String },
    #[error("unknown target `{name}`: not a built-in ({builtins}) nor an existing file")]
    UnknownTarget { name: String, builtins: String },
    #[error("{name}: image is empty (a single colour, no shape)")]
    EmptyImage { name: String },
    #[error("{name}: {count} disconnected shapes; one chain path covers one connected shape (`softfold design` designs one chain per shape)")]
    Disconnected { name: String, count: usize },
    #[error("{name}: SVG has no drawable geometry")]
    NoGeometry { name: String },
    #[error("{name}: target too small for one cell ({detail})")]
    TooSmall { name: String, detail: String },
    #[error(
        "{name}: centreline too complex for the chain planner ({odd} branch ends, at most {max})"
    )]
    TooComplex {
        name: String,
        odd: usize,
        max: usize,
    },
    /// Something the target cannot use by design (an SVG's images and filter effects).
    #[error("{name}: {detail}")]
    Unsupported { name: String, detail: String },
    /// An input beyond one of the documented size limits (pixels, SVG nesting, cells).
    #[error("{name}: {detail}")]
    OverLimit { name: String, detail: String },
    #[error("invalid input: {0}")]
    InvalidInput(String),
}
