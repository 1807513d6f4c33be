//! Output files are written atomically and all or none, so that a failed run never leaves a
//! partial or a new file behind. Each is written to a temporary file created exclusively (no
//! link followed, under an unpredictable name) beside its destination and renamed into place;
//! a destination that is not a regular file (a directory, a device, a FIFO) is refused, never
//! renamed over, and so is the command's own input. Destinations are checked before a run's
//! work, so a bad one fails at once rather than after it.
use std::fs::Metadata;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use tempfile::NamedTempFile;

/// Checks that a file can be written at `path` once the run is done: nothing but a regular file
/// (or a link, which is replaced, not followed) is there, it is none of `inputs`, and its
/// nearest existing ancestor is a directory where a file of its name's length can be created
/// (tried by creating and removing one, since permission bits and name limits do not tell for
/// every user and file system). Creates nothing.
pub fn check_destination(path: &Path, inputs: &[&Path]) -> Result<()> {
    let cannot = |why: String| anyhow::anyhow!("cannot write {}: {why}", path.display());
    if let Some(why) = not_replaceable(path) {
        return Err(cannot(why));
    }
    if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
        return Err(cannot(format!(
            "it is the input {}; write the output to another file",
            input.display()
        )));
    }
    path.file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let ancestor = match parent_of(path).ancestors().find(|a| a.exists()) {
        Some(a) => a,
        // Only relative paths run out of ancestors: the search ended at the working directory.
        None => Path::new("."),
    };
    if !ancestor.is_dir() {
        return Err(cannot(format!("{} is not a directory", ancestor.display())));
    }
    // Every name still to be created (missing directories, the file) must fit the file system.
    let longest = path
        .strip_prefix(ancestor)
        .unwrap_or(path)
        .components()
        .map(|c| c.as_os_str().len())
        .max()
        .unwrap_or(0);
    temporary_in(ancestor, ".softfold-write-check-", longest)
        .map(drop)
        .map_err(|e| {
            cannot(format!(
                "cannot create such a file in {}: {e}",
                ancestor.display()
            ))
        })
}

/// [`check_destination`] for every path given; no path may be given twice.
pub fn check_destinations<'a>(
    paths: impl IntoIterator<Item = &'a Path>,
    inputs: &[&Path],
) -> Result<()> {
    let mut seen: Vec<&Path> = Vec::new();
    for path in paths {
        if seen.contains(&path) {
            bail!("{} is given for two outputs", path.display());
        }
        check_destination(path, inputs)?;
        seen.push(path);
    }
    Ok(())
}

/// [`check_destinations`] of a figure's PNG at `png` and its SVG beside it ([`write_figure`]).
pub fn check_figure(png: &Path) -> Result<()> {
    check_outputs([], [png])
}

/// [`check_destinations`] of the files at `files` and of the figures (PNG and SVG,
/// [`write_figure`]) at `figures`, for a command that reads no input file.
pub fn check_outputs<'a>(
    files: impl IntoIterator<Item = &'a Path>,
    figures: impl IntoIterator<Item = &'a Path>,
) -> Result<()> {
    let mut paths: Vec<PathBuf> = files.into_iter().map(Path::to_path_buf).collect();
    for png in figures {
        paths.extend([png.to_path_buf(), png.with_extension("svg")]);
    }
    check_destinations(paths.iter().map(PathBuf::as_path), &[])
}

/// Writes every file or none: each goes to a temporary file beside it first and is renamed
/// into place once all are written. When a write or rename fails, the temporary files, the
/// files already renamed and the directories created for them are removed again.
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
    Ok(softfold::output::pretty_json(value)?.into_bytes())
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

/// Why `path` cannot be replaced by a file, if something is there that is not a regular file:
/// renaming over it would replace a directory, a device or a FIFO (or the link to one) by a
/// file. A link to a regular file, or to nothing, is replaced and its target left as it is.
fn not_replaceable(path: &Path) -> Option<String> {
    let here = std::fs::symlink_metadata(path).ok()?;
    if here.file_type().is_symlink() {
        let target = std::fs::metadata(path).ok()?;
        return kind_other_than_file(&target).map(|kind| format!("it is a link to {kind}"));
    }
    kind_other_than_file(&here).map(|kind| format!("it is {kind}"))
}

/// What a file system entry is, unless it is a regular file.
fn kind_other_than_file(meta: &Metadata) -> Option<String> {
    let t = meta.file_type();
    let kind = if t.is_file() {
        return None;
    } else if t.is_dir() {
        "a directory"
    } else if t.is_char_device() || t.is_block_device() {
        "a device, not a regular file"
    } else if t.is_fifo() {
        "a FIFO, not a regular file"
    } else if t.is_socket() {
        "a socket, not a regular file"
    } else {
        "not a regular file"
    };
    Some(kind.to_string())
}

/// Whether `a` and `b` name the same existing file (links followed, hard links too).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// A new empty file in `dir` named `prefix` and random characters, at least `length` bytes in
/// all, created exclusively (it cannot be an existing file or a planted link) and readable as
/// the umask allows; removed when dropped.
fn temporary_in(dir: &Path, prefix: &str, length: usize) -> std::io::Result<NamedTempFile> {
    tempfile::Builder::new()
        .prefix(prefix)
        .rand_bytes(length.saturating_sub(prefix.len()).max(8))
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)
}

/// What a [`write_all`] has created so far, to be removed if it fails (its temporary files
/// remove themselves).
#[derive(Default)]
struct Created {
    dirs: Vec<PathBuf>,
    files: Vec<PathBuf>,
}

impl Created {
    fn remove(self) {
        // Best effort: the run is failing already, and its error is the one to report.
        for path in &self.files {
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
        let cannot = || format!("cannot write {}", path.display());
        let name = path
            .file_name()
            .with_context(|| format!("{} is not a file path", path.display()))?;
        let dir = parent_of(path);
        create_dirs(dir, created)?;
        let mut tmp =
            temporary_in(dir, &format!(".{}.", name.to_string_lossy()), 0).with_context(cannot)?;
        std::io::Write::write_all(&mut tmp, bytes).with_context(cannot)?;
        staged.push((tmp, path));
    }
    for (tmp, path) in staged {
        // Checked again: something may have appeared since the run began.
        if let Some(why) = not_replaceable(path) {
            bail!("cannot write {}: {why}", path.display());
        }
        tmp.persist(path)
            .map_err(|e| e.error)
            .with_context(|| format!("cannot write {}", path.display()))?;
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
        check_destinations([first.as_path(), second.as_path()], &[]).unwrap();
        std::fs::create_dir(&second).unwrap();
        let error = write_all(&[(&first, b"1"), (&second, b"2")]).unwrap_err();
        assert!(format!("{error:#}").contains("cannot write"), "{error:#}");
        let left: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, ["b.json"], "left behind beside the directory");
    }

    /// A link planted where a temporary file of the old, predictable name would go is left
    /// alone, and so is what it points to; a link at the destination is replaced, its target
    /// kept.
    #[test]
    fn links_are_never_written_through() {
        let root = tempfile::tempdir().unwrap();
        let d = root.path();
        let victim = d.join("victim");
        std::fs::write(&victim, "precious").unwrap();
        std::os::unix::fs::symlink(&victim, d.join(".a.json.partial")).unwrap();
        std::os::unix::fs::symlink(&victim, d.join("b.json")).unwrap();
        write_all(&[(&d.join("a.json"), b"a"), (&d.join("b.json"), b"b")]).unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(d.join("b.json")).unwrap(), "b");
        assert!(!std::fs::symlink_metadata(d.join("b.json"))
            .unwrap()
            .file_type()
            .is_symlink());
        std::fs::write(d.join("plain"), "").unwrap();
        let mode = |name: &str| std::fs::metadata(d.join(name)).unwrap().mode();
        assert_eq!(
            mode("a.json"),
            mode("plain"),
            "as std::fs::write makes files"
        );
    }
}
