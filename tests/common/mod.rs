//! Helpers shared by the integration tests; not every test uses each.
#![allow(dead_code)]
use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

use softfold::sim::{Cell, CellSpec, CellType, ChainModel, SimConfig, Softness};

/// The cells of a chain of `types`, every one of `softness`, as `SEQ.json` gives them.
pub fn specs(types: &[CellType], softness: Softness) -> Vec<CellSpec> {
    types
        .iter()
        .map(|&cell_type| CellSpec {
            cell_type,
            softness: Some(softness),
            pressure_constant: None,
        })
        .collect()
}

/// [`specs`] resolved for simulation.
pub fn cells(types: &[CellType], softness: Softness) -> Vec<Cell> {
    specs(types, softness)
        .iter()
        .enumerate()
        .map(|(i, spec)| spec.resolve(i).unwrap())
        .collect()
}

/// The chain model of [`cells`] under magnets of `magnet_force_n`.
pub fn chain(
    types: &[CellType],
    softness: Softness,
    magnet_force_n: f64,
    cfg: SimConfig,
) -> ChainModel {
    ChainModel::new(cells(types, softness), magnet_force_n, cfg).unwrap()
}

/// Runs `softfold design TARGET --out DIR ARGS...`; returns (exit code, stderr).
pub fn design(target: &str, out: &Path, args: &[&str]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .arg("design")
        .arg(target)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// Address space a bounded run may use, bytes: a run that needs more is killed (its allocation
/// fails), so a test of it fails instead of swapping the machine.
pub const MEMORY_LIMIT_BYTES: u64 = 2 << 30;

/// Runs softfold with `args` under [`MEMORY_LIMIT_BYTES`].
pub fn softfold_bounded<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    softfold_limited(MEMORY_LIMIT_BYTES, args)
}

/// Runs softfold with `args` in at most `limit_bytes` of address space (the shell's
/// `ulimit -v`).
pub fn softfold_limited<I, S>(limit_bytes: u64, args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {} && exec \"$0\" \"$@\"",
            limit_bytes >> 10
        ))
        .arg(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs softfold with `args` (bounded), asserts it succeeded and returns its stdout as JSON.
pub fn stdout_json<I, S>(args: I) -> serde_json::Value
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let out = softfold_bounded(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Asserts that a run was refused as the README says: exit code 2 and exactly one line
/// `error: ...` on stderr, no panic; returns that line.
pub fn assert_refusal(output: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{what}: stderr {stderr:?}");
    assert_eq!(
        stderr.lines().count(),
        1,
        "{what}: one line expected: {stderr:?}"
    );
    assert!(stderr.starts_with("error: "), "{what}: {stderr:?}");
    assert!(!stderr.contains("panicked"), "{what}: {stderr:?}");
    stderr.trim_end().to_string()
}

/// Runs softfold with `args` (bounded) and asserts a refusal whose message contains `expect`;
/// returns the message.
pub fn refused<I, S>(args: I, expect: &str) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<S> = args.into_iter().collect();
    let shown: Vec<_> = args.iter().map(|a| a.as_ref().to_string_lossy()).collect();
    let line = assert_refusal(&softfold_bounded(&args), &shown.join(" "));
    assert!(
        line.contains(expect),
        "{shown:?}: {line:?} should say {expect:?}"
    );
    line
}

/// The names in `dir`, sorted.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// `v[what]` as a number; panics naming the field and `v` when it is not one.
pub fn num(v: &serde_json::Value, what: &str) -> f64 {
    v[what]
        .as_f64()
        .unwrap_or_else(|| panic!("{what} should be a number in {v}"))
}
