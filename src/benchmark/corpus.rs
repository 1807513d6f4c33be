//! The design corpus: the target pictures that `softfold bench corpus` designs (docs/corpus.md),
//! rendered by `scripts/render_corpus.py` into [`CORPUS_DIR`]: every uppercase letter and digit
//! of a sans and a serif face, a few silhouettes and hand-drawn-like strokes.
use std::path::{Path, PathBuf};

/// Where the corpus is, relative to the repository's root.
pub const CORPUS_DIR: &str = "targets/corpus";

/// Errors of listing the corpus; one line each.
#[derive(Debug, thiserror::Error)]
pub enum CorpusError {
    #[error("cannot read the corpus directory {dir}")]
    Read {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("no corpus targets (*.png) in {0} (scripts/render_corpus.py renders them)")]
    Empty(PathBuf),
}

/// The PNG files in `dir`, by file name.
pub fn corpus_files(dir: &Path) -> Result<Vec<PathBuf>, CorpusError> {
    let read = |source| CorpusError::Read {
        dir: dir.to_path_buf(),
        source,
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(read)? {
        let path = entry.map_err(read)?.path();
        if path.extension().is_some_and(|e| e == "png") && path.is_file() {
            files.push(path);
        }
    }
    if files.is_empty() {
        return Err(CorpusError::Empty(dir.to_path_buf()));
    }
    files.sort();
    Ok(files)
}

/// A corpus target's name: its file name without the extension (`sans-A`).
pub fn target_name(file: &Path) -> String {
    file.file_stem().map_or_else(
        || file.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}
