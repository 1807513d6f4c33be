//! Every input that sets a size has a documented limit: above it, one line naming the field, the
//! value and the limit, at once and within bounded memory. The large inputs are made here.
mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use common::{refused, softfold_bounded, softfold_limited};
use softfold::shape::{MAX_CHAIN_POINTS, MAX_PNG_PIXELS, MAX_SVG_DEPTH, MAX_SVG_ELEMENTS};

const TWO_CELLS: &str =
    r#"{"cells": [{"type": "A", "softness": "mid"}, {"type": "B", "softness": "mid"}]"#;

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A two-cell SEQ.json with `sim` set to `sim` (JSON object text).
fn sequence(dir: &Path, sim: &str) -> PathBuf {
    write(
        dir,
        "seq.json",
        format!("{TWO_CELLS}, \"sim\": {sim}}}").as_bytes(),
    )
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// A PNG chunk with its CRC.
fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut bytes = (data.len() as u32).to_be_bytes().to_vec();
    bytes.extend_from_slice(kind);
    bytes.extend_from_slice(data);
    let crc = crc32(&bytes[4..]);
    bytes.extend_from_slice(&crc.to_be_bytes());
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

/// An 8-bit grey PNG of `w` x `h` white pixels with a black bar across its middle sixth,
/// compressed row by row so that a huge image is made without holding it.
fn grey_png(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 0, 0, 0, 0]);
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    let mut row = vec![255u8; w as usize + 1];
    row[0] = 0;
    for y in 0..h {
        let bar = (5 * h / 12..7 * h / 12).contains(&y);
        for (x, p) in row[1..].iter_mut().enumerate() {
            *p = if bar && (w / 8..7 * w / 8).contains(&(x as u32)) {
                0
            } else {
                255
            };
        }
        z.write_all(&row).unwrap();
    }
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    png.extend(chunk(b"IDAT", &z.finish().unwrap()));
    png.extend(chunk(b"IEND", b""));
    png
}

#[test]
fn a_huge_png_is_refused_by_its_header() {
    let dir = tempfile::tempdir().unwrap();
    // 20000 x 20000, mostly white: half a megabyte on disk, 400 megapixels.
    let big = write(dir.path(), "big.png", &grey_png(20_000, 20_000));
    let line = refused(["targets", s(&big)], "20000 x 20000 pixels");
    assert!(
        line.contains(&format!("{} megapixels", MAX_PNG_PIXELS / 1_000_000)),
        "{line}"
    );
    // One pixel over the limit, claimed by a header without image data: refused before
    // decoding.
    let mut header_only = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = (MAX_PNG_PIXELS as u32 + 1).to_be_bytes().to_vec();
    ihdr.extend_from_slice(&1u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 0, 0, 0, 0]);
    header_only.extend(chunk(b"IHDR", &ihdr));
    header_only.extend(chunk(b"IDAT", b""));
    let over = write(dir.path(), "over.png", &header_only);
    refused(["design", s(&over)], "megapixels a target may have");
}

/// A large image within the limit is averaged down band by band: 36 megapixels of 8-bit grey
/// decode to 36 MB, and load within 512 MB of address space (converting the whole image to
/// floating point, as before, took 900 MB).
#[test]
fn a_large_png_within_the_limit_loads_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let png = write(dir.path(), "bar.png", &grey_png(6000, 6000));
    let output = softfold_limited(512 << 20, ["targets", s(&png), "--json"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    let description: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(description["kind"], "png");
}

#[test]
fn deeply_nested_svg_is_refused_before_parsing() {
    let dir = tempfile::tempdir().unwrap();
    let svg = |open: usize, close: usize| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg">{}<rect width="10" height="3"/>{}</svg>"#,
            "<g>".repeat(open),
            "</g>".repeat(close)
        )
    };
    let deep = write(dir.path(), "deep.svg", svg(20_000, 20_000).as_bytes());
    let unclosed = write(dir.path(), "unclosed.svg", svg(100_000, 0).as_bytes());
    for path in [&deep, &unclosed] {
        refused(
            ["targets", s(path)],
            &format!("nested more than {MAX_SVG_DEPTH} deep"),
        );
    }
    // Just within the limit (the root <svg> is one level): parsed as usual.
    let ok = write(
        dir.path(),
        "ok.svg",
        svg(MAX_SVG_DEPTH - 1, MAX_SVG_DEPTH - 1).as_bytes(),
    );
    let output = softfold_bounded(["targets", s(&ok)]);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // Elements hidden in an entity value count too, since the parser expands them.
    let entity = format!(
        r#"<!DOCTYPE svg [<!ENTITY e "{}">]><svg xmlns="http://www.w3.org/2000/svg">&e;</svg>"#,
        "<g>".repeat(300) + &"</g>".repeat(300)
    );
    let entity = write(dir.path(), "entity.svg", entity.as_bytes());
    refused(["targets", s(&entity)], "nested more than");
    let many = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg">{}</svg>"#,
        r#"<rect width="1" height="1"/>"#.repeat(MAX_SVG_ELEMENTS + 1)
    );
    let many = write(dir.path(), "many.svg", many.as_bytes());
    refused(
        ["targets", s(&many)],
        &format!("more than {MAX_SVG_ELEMENTS} elements"),
    );
}

/// A compressed SVG (SVGZ) is decompressed to at most the input size limit.
#[test]
fn a_compressed_svg_cannot_expand_without_bound() {
    let dir = tempfile::tempdir().unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(br#"<svg xmlns="http://www.w3.org/2000/svg"><!--"#)
        .unwrap();
    let spaces = vec![b' '; 1 << 20];
    for _ in 0..=(softfold::input::MAX_INPUT_BYTES >> 20) {
        gz.write_all(&spaces).unwrap();
    }
    let bomb = write(dir.path(), "bomb.svg", &gz.finish().unwrap());
    refused(["targets", s(&bomb)], "MiB an input may have");
}

#[test]
fn chain_resampling_is_bounded() {
    refused(
        ["targets", "L", "--pitch", "1e-6"],
        &format!("more than {MAX_CHAIN_POINTS}"),
    );
    refused(
        ["targets", "L", "--cells", "100000000"],
        "100000000 cells asked for",
    );
}

#[test]
fn design_sizes_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    refused(
        ["design", "L", "--cells", "100000000", "--out", s(&out)],
        "max_cells must be at most 64, got 100000000",
    );
    for (config, message) in [
        (
            r#"{"population": 1000000000}"#,
            "population must be at most 10000, got 1000000000",
        ),
        (r#"{"generations": 100000}"#, "generations must be at most"),
        (
            r#"{"verify_candidates": 1000}"#,
            "verify_candidates must be at most",
        ),
        (
            r#"{"sim": {"membrane_bodies": 100000}}"#,
            "membrane_bodies must be a multiple of 4 from 16 to 400, got 100000",
        ),
    ] {
        let config = write(dir.path(), "config.json", config.as_bytes());
        refused(
            ["design", "L", "--config", s(&config), "--out", s(&out)],
            message,
        );
    }
    refused(
        ["design", "L", "--robustness", "100000", "--out", s(&out)],
        "--robustness must be at most",
    );
    refused(
        ["design", "L", "--jobs", "1000000", "--out", s(&out)],
        "--jobs must be from 1 to",
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn simulation_sizes_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (sim, message) in [
        (
            r#"{"membrane_bodies": 100000}"#,
            "membrane_bodies must be a multiple of 4 from 16 to 400, got 100000",
        ),
        (
            r#"{"substeps": 4294967296}"#,
            "substeps must be at most 64, got 4294967296",
        ),
        (
            r#"{"pgs_iterations": 100000}"#,
            "pgs_iterations must be at most",
        ),
        (
            r#"{"fold_steps": 100000000}"#,
            "fold_steps + measure_steps must be at most 1000000",
        ),
        (
            r#"{"until_settled": true, "max_steps": 100000000}"#,
            "max_steps must be at most 1000000",
        ),
        (
            r#"{"interaction_radius": 1e9}"#,
            "interaction_radius must be at most the cell diameter",
        ),
    ] {
        refused(["simulate", s(&sequence(d, sim))], message);
    }
    // Forces beyond what a step resolves: refused, not folded into a static chain.
    let stiff = write(
        d,
        "stiff.json",
        br#"{"cells": [{"type": "A", "pressure_constant": 1e300}]}"#,
    );
    refused(
        ["simulate", s(&stiff)],
        "pressure_constant must be a positive number of N, at most 1e5, got 1e300",
    );
    let strong = write(
        d,
        "strong.json",
        format!("{TWO_CELLS}, \"magnet_force_n\": 1e300}}").as_bytes(),
    );
    refused(
        ["simulate", s(&strong)],
        "magnet_force_n must be a non-negative number of N, at most 100, got 1e300",
    );
    let cells = vec![r#"{"type": "A", "softness": "mid"}"#; softfold::sim::MAX_CELLS + 1];
    let long = write(
        d,
        "long.json",
        format!(r#"{{"cells": [{}]}}"#, cells.join(",")).as_bytes(),
    );
    refused(["simulate", s(&long)], "more than the 64 a chain may have");
}

/// A fold too short to measure is a parameter error, not an instability after retries.
#[test]
fn a_protocol_too_short_to_measure_is_a_parameter_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for steps in [0, 1, 2, 3, 59] {
        let line = refused(
            [
                "simulate",
                s(&sequence(d, &format!(r#"{{"fold_steps": {steps}}}"#))),
            ],
            "fold_steps must be at least 60 (1 s at dt",
        );
        assert!(line.contains(&format!("got {steps}")), "{line}");
        assert!(!line.contains("unstable"), "{line}");
    }
    refused(
        ["simulate", s(&sequence(d, "{}")), "--steps", "0"],
        "too early to measure",
    );
    // The limit follows the time step: 1 s at dt = 1/600 is 600 steps.
    refused(
        [
            "simulate",
            s(&sequence(
                d,
                r#"{"dt": 0.0016666666666666668, "fold_steps": 100}"#,
            )),
        ],
        "fold_steps must be at least 600",
    );
    // The printed minimum is accepted.
    let output = softfold_bounded([
        "simulate",
        s(&sequence(
            d,
            r#"{"membrane_bodies": 16, "fold_steps": 60, "measure_steps": 10}"#,
        )),
        "--backend",
        "fast",
    ]);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}
