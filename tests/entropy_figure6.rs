//! Fig. 6: theoretical maximum curvature entropy vs number of parts, checked against the
//! formulas documented in the README.
use std::process::Command;

use softfold::shape::max_entropy_curves;

fn h_bits(counts: &[usize]) -> f64 {
    let n: usize = counts.iter().sum();
    -counts
        .iter()
        .filter(|&&c| c > 0)
        .map(|&c| {
            let p = c as f64 / n as f64;
            p * p.log2()
        })
        .sum::<f64>()
}

/// README formula for uniform softness, n >= 3: z interior straight cells (sign changes),
/// p and m interior cells turning +2a and -2a, ends turning +-a. z = 0: all joints alike,
/// counts (2, n - 2). z even >= 2: ends alike, counts (2, p, z, m). z odd: ends differ,
/// counts (1, 1, p, z, m); p + z + m = n - 2 with p, m free.
fn uniform_formula(n: usize) -> f64 {
    if n < 3 {
        return 0.0;
    }
    let mut best = h_bits(&[2, n - 2]);
    for z in 1..=n - 2 {
        for p in 0..=n - 2 - z {
            let m = n - 2 - z - p;
            let h = if z % 2 == 0 {
                h_bits(&[2, p, z, m])
            } else {
                h_bits(&[1, 1, p, z, m])
            };
            best = best.max(h);
        }
    }
    best
}

#[test]
fn curves_match_the_readme_formulas() {
    let curves = max_entropy_curves(16);
    assert_eq!(curves.len(), 16);
    for (i, p) in curves.iter().enumerate() {
        let n = i + 1;
        assert_eq!(p.parts, n);
        assert!((p.non_uniform_bits - (n as f64).log2()).abs() < 1e-12);
        assert!(
            (p.uniform_bits - uniform_formula(n)).abs() < 1e-12,
            "n = {n}: {} vs {}",
            p.uniform_bits,
            uniform_formula(n)
        );
    }
    // Uniform softness reaches log2 5 at five parts and never exceeds it: five distinct angles.
    let want = [0.0, 0.0, 3f64.log2(), 2.0, 5f64.log2()];
    for (p, w) in curves.iter().zip(want) {
        assert!((p.uniform_bits - w).abs() < 1e-12, "n = {}", p.parts);
    }
    let distinct: Vec<usize> = curves.iter().map(|p| p.uniform_distinct).collect();
    assert_eq!(&distinct[..6], &[1, 1, 3, 4, 5, 5]);
    assert!(distinct.iter().all(|&d| d <= 5));
    assert!(curves.iter().all(|p| p.uniform_bits <= 5f64.log2() + 1e-12));
    assert!(curves[5..]
        .iter()
        .all(|p| p.non_uniform_bits > p.uniform_bits + 0.2));
}

#[test]
fn cli_draws_the_figure_with_stars() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("design.json");
    std::fs::write(
        &design,
        r#"{"verification": {"centers_target": [[0,0],[1,0],[2,1],[2,2],[1,3]]}}"#,
    )
    .unwrap();
    let png = dir.path().join("fig6.png");
    let out = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .args([
            "entropy",
            "--figure6",
            "--json",
            "--png",
            png.to_str().unwrap(),
            "--design",
            design.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["curves"].as_array().unwrap().len(), 16);
    assert_eq!(v["stars"][0]["parts"], 5);
    let img = image::open(&png).unwrap();
    assert!(
        img.width() >= 600 && img.height() >= 400,
        "a readable figure"
    );
    let svg = std::fs::read_to_string(png.with_extension("svg")).unwrap();
    assert!(svg.contains("<polygon"), "the design's star is drawn");
}
