//! Every input that sets a size has a documented limit: above it, one line naming the field, the
//! value and the limit, at once and within bounded memory. The large inputs are made here.
use crate::common;

use std::io::Write;
use std::path::{Path, PathBuf};

use common::{refused, softfold_bounded, softfold_limited};
use softfold::shape::{
    MAX_CHAIN_POINTS, MAX_PNG_PIXELS, MAX_POLYLINE_POINTS, MAX_SVG_DEPTH, MAX_SVG_ELEMENTS,
};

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

/// Asserts that `design L --config CONFIG --out OUT` is refused saying `message`.
fn refused_config(config: &Path, out: &Path, message: &str) {
    refused(
        ["design", "L", "--config", s(config), "--out", s(out)],
        message,
    );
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
        refused_config(&config, &out, message);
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
        (
            r#"{"constraint_passes": 1000000000}"#,
            "constraint_passes must be at most 256, got 1000000000",
        ),
        (
            r#"{"membrane_bodies": 400, "substeps": 64, "pgs_iterations": 256}"#,
            "one step would take 13107200 body iterations (2 cells x 400 membrane_bodies x 64 substeps x 256 iterations), more than the 3276800",
        ),
        (
            r#"{"dt": 1e-300}"#,
            "dt must be at least 1e-5 s (a fold of at least 1 s must fit well within the 1000000 steps a run may take), got 1e-300",
        ),
        (
            r#"{"contact_tolerance_body_radii": 1e300}"#,
            "contact_tolerance_body_radii must be at most 1.0, got 1e300",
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
    // A pressure constant below the softest calibrated cell's would be a softness beyond the
    // calibrated range, which a softness is refused for.
    let limp = write(
        d,
        "limp.json",
        br#"{"cells": [{"type": "A", "pressure_constant": 1e-300}]}"#,
    );
    refused(
        ["simulate", s(&limp)],
        "pressure_constant must be at least 2.0 N (the softest calibrated cell, softness 0.794066 m/N), got 1e-300",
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

#[test]
fn design_work_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    let forces: Vec<String> = (1..=17).map(|f| format!("{}", f as f64 / 10.0)).collect();
    for (config, message) in [
        (
            format!(r#"{{"magnet_forces_n": [{}]}}"#, forces.join(", ")),
            "magnet_forces_n and fallback_magnet_forces_n must have at most 16 forces together, got 17".to_string(),
        ),
        (
            r#"{"max_cells": 64, "sim": {"membrane_bodies": 400, "substeps": 8}}"#.into(),
            "invalid simulation parameters: one step would take".into(),
        ),
    ] {
        let config = write(d, "config.json", config.as_bytes());
        refused_config(&config, &out, &message);
    }
    assert!(!out.exists(), "nothing written");
}

/// A polyline's point count sets the design's work (its region is measured segment by segment):
/// one point over the limit is refused before any of it.
#[test]
fn a_polyline_target_has_at_most_its_points() {
    let dir = tempfile::tempdir().unwrap();
    let points: Vec<[f64; 2]> = (0..=MAX_POLYLINE_POINTS)
        .map(|i| [i as f64, (i as f64 * 0.1).sin()])
        .collect();
    let path = write(
        dir.path(),
        "many.json",
        serde_json::json!({ "points": points })
            .to_string()
            .as_bytes(),
    );
    let out = dir.path().join("out");
    refused(
        ["design", s(&path), "--predict-only", "--out", s(&out)],
        &format!("1001 points, more than the {MAX_POLYLINE_POINTS} a target may have"),
    );
    assert!(!out.exists());
}

/// The same L at the ends of the documented extent range and at 1: the same design, predicted,
/// to rounding (the chord walk's discriminant, a fourth power of lengths, once overflowed at 3e77 and
/// underflowed at 1e-77, which hung or panicked).
#[test]
fn a_polyline_designs_alike_at_every_extent() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let predict = |extent: f64| {
        let points = [[0.0, extent], [0.0, 0.0], [0.7 * extent, 0.0]];
        let name = format!("l{extent:e}.json");
        let path = write(
            d,
            &name,
            serde_json::json!({ "points": points })
                .to_string()
                .as_bytes(),
        );
        let out = d.join(format!("out{extent:e}"));
        let output = softfold_bounded(["design", s(&path), "--predict-only", "--out", s(&out)]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(0), "extent {extent:e}: {stderr}");
        let text = std::fs::read_to_string(out.join("prediction.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()
    };
    let unit = predict(1.0);
    let (smallest, largest) = softfold::shape::POLYLINE_EXTENT_RANGE;
    for extent in [smallest, largest] {
        let p = predict(extent);
        let close = |a: &serde_json::Value, b: &serde_json::Value, what: &str| {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-9 * b.abs(),
                "extent {extent:e}: {what} {a} vs {b}"
            );
        };
        let (cells, unit_cells) = (p["cells"].as_array().unwrap(), &unit["cells"]);
        assert_eq!(cells.len(), unit_cells.as_array().unwrap().len());
        for (i, cell) in cells.iter().enumerate() {
            assert_eq!(cell["type"], unit_cells[i]["type"], "extent {extent:e}");
            close(&cell["softness"], &unit_cells[i]["softness"], "softness");
        }
        for score in ["iou", "hausdorff_pitch", "rmsd_pitch"] {
            close(&p["predicted"][score], &unit["predicted"][score], score);
        }
    }
}

/// An SVG scaled to 1e30 is a target like any other, and says its sizes in a few characters.
#[test]
fn a_huge_svg_is_measured_and_printed_in_its_scale() {
    let dir = tempfile::tempdir().unwrap();
    let svg = write(
        dir.path(),
        "huge.svg",
        br##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60"><g transform="scale(1e30)"><path d="M10 0 V40 H40" fill="none" stroke="#000" stroke-width="10"/></g></svg>"##,
    );
    let output = softfold_bounded(["targets", s(&svg), "--cells", "8"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(stdout.contains("e31 long"), "{stdout}");
    assert!(!has_long_number(&stdout), "{stdout}");
}

/// Whether `text` has a run of more than 20 digits (a number printed in full).
fn has_long_number(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_digit())
        .any(|run| run.len() > 20)
}

/// SVG filters cost without bound and `<image>` reads whatever it names (a device, a FIFO, a
/// drawing past the input limit): both are refused by name, at once.
#[test]
fn svg_filters_and_images_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fifo = d.join("fifo.png");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let svg = |extra: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">{extra}<rect width="100" height="40"/></svg>"#
        )
    };
    let image = |href: &str| svg(&format!(r#"<image href="{href}" width="10" height="10"/>"#));
    for (name, text, message) in [
        (
            "turbulence.svg",
            svg(
                r#"<filter id="f"><feTurbulence baseFrequency="0.05" numOctaves="1000000"/></filter><rect width="9" height="9" filter="url(#f)"/>"#,
            ),
            "the SVG applies a filter effect",
        ),
        (
            "zero.svg",
            image("/dev/zero"),
            r#"draws an image ("/dev/zero")"#,
        ),
        ("fifo.svg", image(fifo.to_str().unwrap()), r#"fifo.png")"#),
        (
            "embedded.svg",
            image("data:image/png;base64,iVBORw0KGgo="),
            "an embedded image/png image",
        ),
    ] {
        let started = std::time::Instant::now();
        refused(["targets", s(&write(d, name, text.as_bytes()))], message);
        assert!(started.elapsed().as_secs() < 10, "{name}");
    }
}

/// Parameters are objects: serde would read `[]` as a struct of every default.
#[test]
fn configurations_must_be_objects() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused(
        ["simulate", s(&sequence(d, "[]"))],
        "invalid type: sequence, expected a JSON object",
    );
    let config = write(d, "config.json", b"[]");
    let out = d.join("out");
    refused_config(
        &config,
        &out,
        "not a design configuration: invalid type: sequence, expected a JSON object",
    );
    let nested = write(d, "nested.json", br#"{"sim": []}"#);
    refused_config(&nested, &out, "expected a JSON object");
}

/// A design.json or prediction.json read as a sequence: a misspelt field is an error, not the
/// default.
#[test]
fn a_report_with_an_unknown_field_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for marker in ["softfold_design", "softfold_prediction"] {
        let report = write(
            d,
            "report.json",
            format!(r#"{{"{marker}": 1, "cells": [{{"type": "A", "softness": "mid"}}], "magnet_forse_n": 2.5}}"#)
                .as_bytes(),
        );
        refused(
            ["simulate", s(&report)],
            "unknown field `magnet_forse_n` in a",
        );
    }
}

/// What a message quotes of the input is short: a 30 MB key, a 1e300.
#[test]
fn messages_quote_the_input_briefly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let key = "k".repeat(30 << 20);
    let big = write(
        d,
        "key.json",
        format!(r#"{{"cells": [], "{key}": 1}}"#).as_bytes(),
    );
    let line = refused(["simulate", s(&big)], "bytes in all)");
    assert!(line.len() < 400, "{} characters", line.len());
    let newline = write(
        d,
        "newline.json",
        format!(r#"{TWO_CELLS}, "sim": {{"a\nb": 1}}}}"#).as_bytes(),
    );
    refused(["simulate", s(&newline)], r"unknown field `a\nb`");
    let line = refused(
        ["simulate", s(&sequence(d, r#"{"cell_radius": -1e300}"#))],
        "cell_radius must be a positive number, got -1e300",
    );
    assert!(!has_long_number(&line), "{line}");
}
