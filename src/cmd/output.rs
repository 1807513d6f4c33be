//! Output files are written atomically (temporary sibling, then rename) and all or none, so that
//! a failed run never leaves a partial or a new file behind; destinations are checked before a
//! run's work, so a bad one fails at once rather than after it.
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// Checks that a file can be written at `path` once the run is done: it is not a directory, and
/// its nearest existing ancestor is a directory where files can be created (tried by creating
/// and removing one, since permission bits do not tell for every user). Creates nothing.
pub fn check_destination(path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!("cannot write {}: it is a directory", path.display());
    }
    path.file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let ancestor = match parent_of(path).ancestors().find(|a| a.exists()) {
        Some(a) => a,
        // Only relative paths run out of ancestors: the search ended at the working directory.
        None => Path::new("."),
    };
    if !ancestor.is_dir() {
        bail!(
            "cannot write {}: {} is not a directory",
            path.display(),
            ancestor.display()
        );
    }
    let probe = ancestor.join(format!(".softfold-write-check-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .with_context(|| {
            format!(
                "cannot write {}: cannot create files in {}",
                path.display(),
                ancestor.display()
            )
        })?;
    std::fs::remove_file(&probe).with_context(|| format!("cannot remove {}", probe.display()))
}

/// [`check_destination`] for every path given; no path may be given twice.
pub fn check_destinations<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<()> {
    let mut seen: Vec<&Path> = Vec::new();
    for path in paths {
        if seen.contains(&path) {
            bail!("{} is given for two outputs", path.display());
        }
        check_destination(path)?;
        seen.push(path);
    }
    Ok(())
}

/// Writes every file or none: each goes to a temporary sibling first and is renamed into place
/// once all are written. When a write or rename fails, the temporary files, the files already
/// renamed and the directories created for them are removed again.
pub fn write_all(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut created = Created::default();
    let result = write_staged(files, &mut created);
    if result.is_err() {
        created.remove();
    }
    result
}

/// [`write_all`] of `contents[i]` to `paths[i]`.
pub fn write_each(paths: &[PathBuf], contents: &[Vec<u8>]) -> Result<()> {
    let files: Vec<(&Path, &[u8])> = paths
        .iter()
        .map(PathBuf::as_path)
        .zip(contents.iter().map(Vec::as_slice))
        .collect();
    write_all(&files)
}

/// Writes `bytes` to `path` atomically: a crash or error mid-write leaves no file at `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all(&[(path, bytes)])
}

/// `value` as pretty JSON, newline-terminated.
pub fn json_bytes<T: serde::Serialize>(value: &T) -> Result<Vec<u8>> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    Ok(text.into_bytes())
}

/// Serializes `value` as pretty JSON and writes it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    write_atomic(path, &json_bytes(value)?)
}

/// Writes a figure as PNG at `png` and as SVG beside it, both or neither.
pub fn write_figure(png: &Path, svg: &str) -> Result<()> {
    let png_bytes = softfold::render::figure::svg_to_png(svg)?;
    write_all(&[
        (&png.with_extension("svg"), svg.as_bytes()),
        (png, &png_bytes),
    ])
}

/// What a [`write_all`] has created so far, to be removed if it fails.
#[derive(Default)]
struct Created {
    dirs: Vec<PathBuf>,
    temporaries: Vec<PathBuf>,
    files: Vec<PathBuf>,
}

impl Created {
    fn remove(self) {
        // Best effort: the run is failing already, and its error is the one to report.
        for path in self.temporaries.iter().chain(&self.files) {
            let _ = std::fs::remove_file(path);
        }
        for dir in self.dirs.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
    }
}

fn write_staged(files: &[(&Path, &[u8])], created: &mut Created) -> Result<()> {
    let mut staged = Vec::new();
    for &(path, bytes) in files {
        let name = path
            .file_name()
            .with_context(|| format!("{} is not a file path", path.display()))?;
        let dir = parent_of(path);
        create_dirs(dir, created)?;
        let tmp = dir.join(format!(".{}.partial", name.to_string_lossy()));
        created.temporaries.push(tmp.clone());
        std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", path.display()))?;
        staged.push((tmp, path));
    }
    for (tmp, path) in staged {
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
        created.temporaries.retain(|t| *t != tmp);
        created.files.push(path.to_path_buf());
    }
    Ok(())
}

/// Creates `dir` and its missing ancestors, outermost first, recording each one created.
fn create_dirs(dir: &Path, created: &mut Created) -> Result<()> {
    let missing: Vec<&Path> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .collect();
    for d in missing.into_iter().rev() {
        std::fs::create_dir(d)
            .with_context(|| format!("cannot create directory {}", d.display()))?;
        created.dirs.push(d.to_path_buf());
    }
    Ok(())
}

/// The directory `path` is in ("." for a bare file name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rename that fails (a directory appeared at the destination after the check) leaves
    /// neither its temporary file, nor the files already renamed, nor the directories created.
    #[test]
    fn a_failed_write_leaves_nothing_behind() {
        let root = tempfile::tempdir().unwrap();
        let first = root.path().join("new/sub/a.json");
        let second = root.path().join("b.json");
        check_destinations([first.as_path(), second.as_path()]).unwrap();
        std::fs::create_dir(&second).unwrap();
        let error = write_all(&[(&first, b"1"), (&second, b"2")]).unwrap_err();
        assert!(format!("{error:#}").contains("cannot write"), "{error:#}");
        let left: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, ["b.json"], "left behind beside the directory");
    }
}
