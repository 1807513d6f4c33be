//! A deterministic fuzz of the input loaders: random bytes and random mutations of valid
//! SEQ.json, SVG, PNG and polyline inputs, a fixed number of each from a fixed seed, run through
//! the command line under a memory limit. Every run must succeed (exit 0) or refuse (exit 2 and
//! one line `error: ...`), never panic or crash, and leave no file behind when it refuses.
use crate::common;

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::{assert_refusal, entries, softfold_bounded};

const SEED: u64 = 0x5eed_f01d;
/// Runs per input format: mutations of the valid input, one in eight pure random bytes (about
/// 12 s in all in a debug build).
const RUNS_PER_FORMAT: usize = 250;

/// Short, small folds, so that a mutation that stays valid simulates in milliseconds.
const SEQ: &str = r#"{
  "cells": [
    {"type": "A", "softness": "max_soft"},
    {"type": "B", "softness": 0.02},
    {"type": "C", "pressure_constant": 300.0}
  ],
  "magnet_force_n": 2.5,
  "initial_joint_angles_deg": [1.0, -2.0],
  "sim": {"membrane_bodies": 16, "fold_steps": 60, "measure_steps": 10, "substeps": 2}
}"#;

const SVG: &str = r##"<?xml version="1.0"?>
<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60" width="60" height="60">
  <!-- an L -->
  <g transform="translate(5 5)">
    <path d="M10 0 V40 H40" fill="none" stroke="#000" stroke-width="10"/>
  </g>
</svg>"##;

const POLYLINE: &str =
    r#"{"points": [[0, 30], [0, 20], [0, 10], [0, 0], [10, 0], [20, 0]], "closed": false}"#;

/// Tokens spliced in by mutations: numbers at the ends of their ranges, other types, markup
/// (an SVG filter that would run for minutes, images naming a device and embedded data).
const TOKENS: [&str; 26] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-300",
    "NaN",
    "4294967296",
    "18446744073709551616",
    "\"\"",
    "null",
    "[]",
    "{}",
    "\u{feff}",
    "\"type\": \"A\", ",
    ",",
    "<g>",
    "</g>",
    "&e;",
    "<!ENTITY e \"<g>\">",
    "\u{0}",
    "\"max_soft\"",
    "\"closed\": true, ",
    r#"<filter id="f"><feTurbulence numOctaves="1000000"/></filter>"#,
    r#" filter="url(#f)" "#,
    r#"<image href="/dev/zero" width="9" height="9"/>"#,
    r#"<image href="data:image/png;base64,iVBORw0KGgo=" width="9" height="9"/>"#,
];

fn png() -> Vec<u8> {
    let img = image::GrayImage::from_fn(48, 48, |x, y| {
        image::Luma([
            if (8..16).contains(&x) && y < 40 || (8..40).contains(&x) && (32..40).contains(&y) {
                0
            } else {
                255
            },
        ])
    });
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    bytes
}

/// Characters that matter to JSON and XML, drawn for most edits of a text format so that the
/// edits reach past the UTF-8 check into the parsers and the models.
const TEXT_BYTES: &[u8] = b"{}[]\":,<>/=!?&;#-+.e0123456789 abcdefgxyzAB\n";

/// A random byte: any, or for a text format mostly one of [`TEXT_BYTES`].
fn random_byte(rng: &mut ChaCha8Rng, text: bool) -> u8 {
    if text && rng.random_bool(0.9) {
        TEXT_BYTES[rng.random_range(0..TEXT_BYTES.len())]
    } else {
        rng.random()
    }
}

/// One to three random edits of `base`: bits, bytes, insertions, deletions, repeats, spliced
/// tokens, replaced numbers, truncation.
fn mutate(rng: &mut ChaCha8Rng, base: &[u8], text: bool) -> Vec<u8> {
    let mut bytes = base.to_vec();
    for _ in 0..rng.random_range(1..=3) {
        let at = rng.random_range(0..=bytes.len());
        match rng.random_range(0..8) {
            // A text format keeps its top bit mostly, so it stays ASCII.
            0 if at < bytes.len() => {
                bytes[at] ^= 1 << rng.random_range(0..if text { 7 } else { 8 })
            }
            1 if at < bytes.len() => bytes[at] = random_byte(rng, text),
            2 => {
                let n = rng.random_range(1..=8);
                let random: Vec<u8> = (0..n).map(|_| random_byte(rng, text)).collect();
                bytes.splice(at..at, random);
            }
            3 => {
                let end = (at + rng.random_range(1..=16)).min(bytes.len());
                bytes.drain(at..end);
            }
            4 => {
                let end = (at + rng.random_range(1..=64)).min(bytes.len());
                let span = bytes[at..end].to_vec();
                let times = rng.random_range(1..=64);
                bytes.splice(at..at, span.repeat(times));
            }
            5 => {
                let token = TOKENS[rng.random_range(0..TOKENS.len())];
                bytes.splice(at..at, token.bytes());
            }
            6 => replace_number(rng, &mut bytes, at),
            _ => bytes.truncate(at),
        }
    }
    bytes
}

/// Numbers a mutation puts in place of one: over every limit, at the ends of f64 and of a
/// polyline's extents (where its geometry once overflowed), zero, negative, and a few valid ones.
const NUMBERS: [&str; 14] = [
    "0",
    "-1",
    "0.5",
    "64",
    "400",
    "1e-300",
    "1e308",
    "-1e308",
    "4294967296",
    "1000000000",
    "18446744073709551616",
    "1e-95",
    "3e79",
    "3e85",
];

/// Replaces the first number at or after `at` with one of [`NUMBERS`], so that the edit keeps
/// the syntax and reaches the checks of the values.
fn replace_number(rng: &mut ChaCha8Rng, bytes: &mut Vec<u8>, at: usize) {
    let is_number = |b: &u8| b.is_ascii_digit() || b"+-.eE".contains(b);
    let Some(start) = bytes[at..]
        .iter()
        .position(u8::is_ascii_digit)
        .map(|p| at + p)
    else {
        return;
    };
    let end = bytes[start..]
        .iter()
        .position(|b| !is_number(b))
        .map_or(bytes.len(), |p| start + p);
    let number = NUMBERS[rng.random_range(0..NUMBERS.len())];
    bytes.splice(start..end, number.bytes());
}

/// A PNG's chunks with their CRCs recomputed, so that a mutation reaches the decoder rather
/// than stopping at the checksum; the bytes as they are when they do not parse as chunks.
fn fix_png_crcs(mut bytes: Vec<u8>) -> Vec<u8> {
    let mut at = 8;
    while at + 12 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let Some(end) = (at + 8).checked_add(len).filter(|&e| e + 4 <= bytes.len()) else {
            break;
        };
        let crc = crc32(&bytes[at + 4..end]);
        bytes[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
    bytes
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = (crc >> 1) ^ (0xEDB8_8320 & (!(crc & 1)).wrapping_add(1));
        }
    }
    !crc
}

/// The input of run `i`: a few runs of pure random bytes, the rest mutations of `base`.
fn input(rng: &mut ChaCha8Rng, i: usize, base: &[u8], text: bool) -> Vec<u8> {
    if i % 8 == 0 {
        let n = rng.random_range(0..512);
        (0..n).map(|_| rng.random()).collect()
    } else {
        mutate(rng, base, text)
    }
}

/// Runs `args` (the input file and output paths inside them) and checks the outcome; `out` is
/// the directory all outputs go to, which a refusal must leave empty.
fn check(args: &[&str], out: &Path, bytes: &[u8]) {
    let output = softfold_bounded(args);
    let shown = format!(
        "{args:?} on {:?}",
        String::from_utf8_lossy(&bytes[..bytes.len().min(300)])
    );
    match output.status.code() {
        Some(0) => {}
        Some(2) => {
            assert_refusal(&output, &shown);
            assert!(entries(out).is_empty(), "{shown}: left {:?}", entries(out));
        }
        code => panic!(
            "{shown}: exit {code:?}, stderr {:?}",
            String::from_utf8_lossy(&output.stderr)
        ),
    }
    std::fs::remove_dir_all(out).unwrap();
    std::fs::create_dir(out).unwrap();
}

/// `RUNS_PER_FORMAT` runs of `command` (given the input file and the output directory) on
/// inputs made from `base`, each format with its own random stream; `extension` names the
/// input's type.
fn fuzz(stream: u64, extension: &str, base: &[u8], command: impl Fn(&str, &str) -> Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    rng.set_stream(stream);
    for i in 0..RUNS_PER_FORMAT {
        let text = extension != "png";
        let mut bytes = input(&mut rng, i, base, text);
        if !text && rng.random_bool(0.5) {
            bytes = fix_png_crcs(bytes);
        }
        let file = dir.path().join(format!("input.{extension}"));
        std::fs::write(&file, &bytes).unwrap();
        let args = command(file.to_str().unwrap(), out.to_str().unwrap());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        check(&args, &out, &bytes);
    }
}

#[test]
fn fuzzed_sequences() {
    fuzz(0, "json", SEQ.as_bytes(), |file, out| {
        [
            "simulate",
            file,
            "--backend",
            "fast",
            "--out",
            &format!("{out}/r.json"),
            "--svg",
            &format!("{out}/r.svg"),
        ]
        .map(String::from)
        .to_vec()
    });
}

#[test]
fn fuzzed_polylines() {
    fuzz(1, "json", POLYLINE.as_bytes(), |file, out| {
        ["targets", file, "--json", "--out", &format!("{out}/t.json")]
            .map(String::from)
            .to_vec()
    });
    fuzz(2, "json", POLYLINE.as_bytes(), |file, _| {
        ["entropy", file, "--json"].map(String::from).to_vec()
    });
}

#[test]
fn fuzzed_svgs() {
    fuzz(3, "svg", SVG.as_bytes(), |file, out| {
        [
            "targets",
            file,
            "--out",
            &format!("{out}/t.json"),
            "--png",
            &format!("{out}/t.png"),
        ]
        .map(String::from)
        .to_vec()
    });
}

#[test]
fn fuzzed_pngs() {
    fuzz(4, "png", &png(), |file, out| {
        [
            "targets",
            file,
            "--out",
            &format!("{out}/t.json"),
            "--png",
            &format!("{out}/t.png"),
        ]
        .map(String::from)
        .to_vec()
    });
}
