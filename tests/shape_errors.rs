//! Bad target inputs give one clear error, from the library and from the command line.
use std::path::{Path, PathBuf};
use std::process::Command;

use image::{GrayImage, Luma};
use softfold::shape::{ShapeError, Target};

fn png(dir: &Path, name: &str, shape: impl Fn(u32, u32) -> bool) -> PathBuf {
    let img = GrayImage::from_fn(60, 60, |x, y| Luma([if shape(x, y) { 0 } else { 255 }]));
    let path = dir.join(name);
    img.save(&path).unwrap();
    path
}

fn write(dir: &Path, name: &str, text: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn load(path: &Path) -> ShapeError {
    Target::load(path.to_str().unwrap()).unwrap_err()
}

#[test]
fn library_errors_name_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(matches!(
        load(&png(d, "white.png", |_, _| false)),
        ShapeError::EmptyImage { .. }
    ));
    let two = png(d, "two.png", |x, y| {
        (5..20).contains(&x) && (5..20).contains(&y)
            || (35..55).contains(&x) && (35..55).contains(&y)
    });
    assert!(matches!(
        load(&two),
        ShapeError::Disconnected { count: 2, .. }
    ));
    let nothing = write(
        d,
        "empty.svg",
        br#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><g/></svg>"#,
    );
    assert!(matches!(load(&nothing), ShapeError::NoGeometry { .. }));
    let dot = png(d, "dot.png", |x, y| x == 30 && y == 30);
    assert!(matches!(load(&dot), ShapeError::TooSmall { .. }));
    let svg_as_png = write(
        d,
        "fake.png",
        br#"<svg xmlns="http://www.w3.org/2000/svg"/>"#,
    );
    assert!(matches!(
        load(&svg_as_png),
        ShapeError::BadFormat { format: "PNG", .. }
    ));
    let png_bytes = std::fs::read(png(d, "real.png", |x, _| x < 30)).unwrap();
    let png_as_svg = write(d, "fake.svg", &png_bytes);
    assert!(matches!(
        load(&png_as_svg),
        ShapeError::BadFormat { format: "SVG", .. }
    ));
    let extra = write(
        d,
        "extra.json",
        br#"{"points": [[0, 0], [1, 0]], "colour": "red"}"#,
    );
    assert!(matches!(load(&extra), ShapeError::BadFormat { .. }));
    let same = write(d, "same.json", br#"{"points": [[1, 1], [1, 1]]}"#);
    assert!(matches!(load(&same), ShapeError::TooSmall { .. }));
    assert!(matches!(
        Target::load("no-such-target"),
        Err(ShapeError::UnknownTarget { .. })
    ));
    let txt = write(d, "shape.txt", b"hello");
    assert!(matches!(load(&txt), ShapeError::UnknownExtension { .. }));
    // A valid target is still too small for one cell of a huge pitch.
    let l = Target::load("L").unwrap();
    assert!(matches!(
        l.chain_points_pitch(1000.0),
        Err(ShapeError::TooSmall { .. })
    ));
    // Every message is one line and names the file.
    let e = load(&two).to_string();
    assert!(!e.contains('\n') && e.contains("two.png"), "{e}");
}

fn run_fails(args: &[&str], out: &Path) {
    let output = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args(args)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2), "{args:?}");
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(!out.exists(), "{} written despite the error", out.display());
}

#[test]
fn cli_bad_targets_exit_2_with_one_line_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out.json");
    let png_out = d.join("out.png");
    let bad = [
        png(d, "white.png", |_, _| false),
        png(d, "two.png", |x, y| {
            (5..20).contains(&x) && (5..20).contains(&y)
                || (35..55).contains(&x) && (35..55).contains(&y)
        }),
        write(
            d,
            "empty.svg",
            br#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"/>"#,
        ),
        write(d, "fake.png", b"not a png"),
        write(d, "bad.json", br#"{"points": "nope"}"#),
    ];
    for b in &bad {
        let b = b.to_str().unwrap();
        run_fails(
            &[
                "targets",
                b,
                "--out",
                out.to_str().unwrap(),
                "--png",
                png_out.to_str().unwrap(),
            ],
            &out,
        );
        assert!(!png_out.exists());
    }
    run_fails(
        &[
            "targets",
            "L",
            "--pitch",
            "1000",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
}

#[test]
fn cli_target_writes_description() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.json");
    let png = dir.path().join("e.png");
    let status = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args([
            "targets",
            "E",
            "--cells",
            "14",
            "--out",
            out.to_str().unwrap(),
            "--png",
            png.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(status.status.success());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["cells"]["count"], 14);
    assert_eq!(v["cells"]["centers"].as_array().unwrap().len(), 14);
    assert!(image::open(&png).is_ok());
}
