//! Shape error metrics against hand-computed cases.
use softfold::shape::{
    disc_coverage, hausdorff, hausdorff_farthest, iou_discs, membrane_iou, procrustes_rmsd,
    similarity_align, Frame, Mask, SourceKind, Target,
};

const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];

#[test]
fn rmsd_ignores_rotation_and_translation_but_not_scale() {
    let (s, c) = 30f64.to_radians().sin_cos();
    let moved: Vec<[f64; 2]> = SQUARE
        .iter()
        .map(|p| [c * p[0] - s * p[1] + 5.0, s * p[0] + c * p[1] - 3.0])
        .collect();
    assert!(procrustes_rmsd(&SQUARE, &moved).unwrap() < 1e-12);
    // Doubled about its centre: centred corners (+-1, +-1) vs (+-2, +-2), each off by sqrt 2.
    let doubled: Vec<[f64; 2]> = SQUARE
        .iter()
        .map(|p| [2.0 * p[0] - 1.0, 2.0 * p[1] - 1.0])
        .collect();
    assert!((procrustes_rmsd(&SQUARE, &doubled).unwrap() - 2f64.sqrt()).abs() < 1e-12);
    // One corner moved by 1 along x: best fit leaves residuals; by index, it is not zero.
    let mut bent = SQUARE;
    bent[2][0] += 1.0;
    assert!(procrustes_rmsd(&SQUARE, &bent).unwrap() > 0.3);
    assert!(procrustes_rmsd(&SQUARE, &SQUARE[..3]).is_err());
}

#[test]
fn similarity_fit_recovers_a_turned_scaled_copy_within_its_scale_range() {
    let (s, c) = 40f64.to_radians().sin_cos();
    // SQUARE turned by 40 deg, 1.1 times as large, moved.
    let copy: Vec<[f64; 2]> = SQUARE
        .iter()
        .map(|p| {
            let (x, y) = (1.1 * p[0], 1.1 * p[1]);
            [c * x - s * y + 4.0, s * x + c * y + 1.0]
        })
        .collect();
    let (aligned, scale) = similarity_align(&SQUARE, &copy, (0.8, 1.2)).unwrap();
    assert!((scale - 1.1).abs() < 1e-12, "scale {scale}");
    for (a, b) in aligned.iter().zip(&copy) {
        assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-12);
    }
    // A range that excludes 1.1 clamps the scale, and the points no longer land.
    let (aligned, scale) = similarity_align(&SQUARE, &copy, (0.9, 1.0)).unwrap();
    assert_eq!(scale, 1.0);
    assert!(aligned
        .iter()
        .zip(&copy)
        .any(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]) > 0.05));
}

#[test]
fn hausdorff_between_centres_and_a_centreline() {
    let perimeter = vec![SQUARE.to_vec(), vec![SQUARE[3], SQUARE[0]]];
    // Corners against the square's sides: the side midpoints are 1 from the nearest corner.
    assert!((hausdorff(&SQUARE, &perimeter) - 1.0).abs() < 1e-12);
    // Shifted by 0.5 along x: the midpoints of the vertical sides are sqrt(0.5^2 + 1) away.
    let shifted: Vec<[f64; 2]> = SQUARE.iter().map(|p| [p[0] + 0.5, p[1]]).collect();
    assert!((hausdorff(&shifted, &perimeter) - 1.25f64.sqrt()).abs() < 1e-12);
    // A point far off dominates the forward direction.
    let mut far = SQUARE.to_vec();
    far.push([1.0, 7.0]);
    assert!((hausdorff(&far, &perimeter) - 5.0).abs() < 1e-12);
}

#[test]
fn hausdorff_names_where_it_is_attained() {
    let perimeter = vec![SQUARE.to_vec(), vec![SQUARE[3], SQUARE[0]]];
    // Shifted by 0.5 along x: attained at the midpoint of a vertical side, on the centreline.
    let shifted: Vec<[f64; 2]> = SQUARE.iter().map(|p| [p[0] + 0.5, p[1]]).collect();
    let (d, at) = hausdorff_farthest(&shifted, &perimeter);
    assert!((d - 1.25f64.sqrt()).abs() < 1e-12);
    assert!(
        (at[1] - 1.0).abs() < 1e-12 && (at[0].abs() < 1e-12 || (at[0] - 2.0).abs() < 1e-12),
        "{at:?}"
    );
    let nearest = shifted
        .iter()
        .map(|p| (p[0] - at[0]).hypot(p[1] - at[1]))
        .fold(f64::INFINITY, f64::min);
    assert!((nearest - d).abs() < 1e-12);
    // A point far off: attained at that point itself.
    let mut far = SQUARE.to_vec();
    far.push([1.0, 7.0]);
    assert_eq!(hausdorff_farthest(&far, &perimeter), (5.0, [1.0, 7.0]));
    assert_eq!(hausdorff_farthest(&[], &perimeter).0, f64::INFINITY);
}

fn square_target() -> Target {
    // 10 x 10 square at [0, 10]^2, 0.05 per pixel.
    let mask = Mask::from_fn(200, 200, |_, _| true);
    let mut framed = Mask::new(204, 204);
    for r in 0..200 {
        for c in 0..200 {
            framed.set(c + 2, r + 2, mask.get(c, r));
        }
    }
    let frame = Frame {
        origin: [-0.1, 10.1],
        pixel_size: 0.05,
    };
    Target::from_mask("square", SourceKind::Mask, framed, frame).unwrap()
}

#[test]
fn iou_of_discs_with_a_region() {
    let t = square_target();
    let pi = std::f64::consts::PI;
    let inside = iou_discs(&[[5.0, 5.0]], 3.0, &t);
    assert!((inside - 9.0 * pi / 100.0).abs() < 0.003, "{inside}");
    // Centred on an edge: half the disc inside.
    let half = 4.5 * pi;
    let edge = iou_discs(&[[10.0, 5.0]], 3.0, &t);
    assert!((edge - half / (100.0 + half)).abs() < 0.003, "{edge}");
    // Far away: no overlap.
    assert_eq!(iou_discs(&[[50.0, 50.0]], 3.0, &t), 0.0);
    // A polyline target's region is the band a chain of that radius covers.
    let line = Target::from_polyline("line", vec![[0.0, 0.0], [10.0, 0.0]], false).unwrap();
    let band = iou_discs(&[[5.0, 0.0]], 1.0, &line);
    assert!((band - pi / (20.0 + pi)).abs() < 0.01, "{band}");
}

/// A closed polygon of `n` points on the circle of `radius` about `centre`, clockwise when
/// `clockwise`.
fn circle_polygon(centre: [f64; 2], radius: f64, n: usize, clockwise: bool) -> Vec<[f64; 2]> {
    let sign = if clockwise { -1.0 } else { 1.0 };
    (0..n)
        .map(|k| {
            let a = sign * std::f64::consts::TAU * k as f64 / n as f64;
            [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
        })
        .collect()
}

/// Membranes are counted as the regions they enclose: a fine polygon on a disc's circle covers
/// as the disc does, whichever way round it runs; overlapping membranes count once; a square
/// membrane on the square region covers it exactly; a polyline's band is of the radius given.
#[test]
fn iou_of_membranes_with_a_region() {
    let t = square_target();
    for clockwise in [false, true] {
        let membrane = circle_polygon([5.0, 5.0], 3.0, 256, clockwise);
        let iou = membrane_iou(&[membrane], 3.0, &t);
        assert!(
            (iou - iou_discs(&[[5.0, 5.0]], 3.0, &t)).abs() < 0.002,
            "{iou}"
        );
    }
    let pair = [[4.0, 5.0], [6.0, 5.0]];
    let membranes: Vec<_> = pair
        .iter()
        .map(|&c| circle_polygon(c, 3.0, 256, false))
        .collect();
    let iou = membrane_iou(&membranes, 3.0, &t);
    assert!((iou - iou_discs(&pair, 3.0, &t)).abs() < 0.002, "{iou}");
    let square = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
    assert!(membrane_iou(&[square], 1.0, &t) > 0.99);
    assert_eq!(
        membrane_iou(&[circle_polygon([50.0, 50.0], 3.0, 64, false)], 3.0, &t),
        0.0
    );
    let line = Target::from_polyline("line", vec![[0.0, 0.0], [10.0, 0.0]], false).unwrap();
    let band = membrane_iou(&[circle_polygon([5.0, 0.0], 1.0, 256, false)], 1.0, &line);
    assert!(
        (band - iou_discs(&[[5.0, 0.0]], 1.0, &line)).abs() < 0.01,
        "{band}"
    );
}

#[test]
fn the_region_a_disc_misses_most_is_the_farthest_corner() {
    let t = square_target();
    let coverage = disc_coverage(&[[3.0, 3.0]], 2.0, &t, true);
    assert_eq!(coverage.iou, iou_discs(&[[3.0, 3.0]], 2.0, &t));
    let (p, depth) = coverage.deepest_uncovered.unwrap();
    // The corner (10, 10), sampled at the nearest pixel centre inside the square.
    assert!(
        (p[0] - 10.0).abs() < 0.1 && (p[1] - 10.0).abs() < 0.1,
        "{p:?}"
    );
    let expected = (7.0f64.hypot(7.0)) - 2.0;
    assert!((depth - expected).abs() < 0.1, "{depth} vs {expected}");
    // A disc covering the whole square leaves nothing uncovered.
    let all = disc_coverage(&[[5.0, 5.0]], 8.0, &t, true);
    assert_eq!(all.deepest_uncovered, None);
}

/// A ring (annulus of radii 2 and 4 about (5, 5)) rastered at 0.05 per pixel: a region with a
/// hole, so that a row of it has two runs.
fn ring_target() -> Target {
    let frame = Frame {
        origin: [0.0, 10.0],
        pixel_size: 0.05,
    };
    let mask = Mask::from_fn(200, 200, |c, r| {
        let p = frame.pixel_centre(c as f64, r as f64);
        let d = (p[0] - 5.0).hypot(p[1] - 5.0);
        (2.0..=4.0).contains(&d)
    });
    Target::from_mask("ring", SourceKind::Mask, mask, frame).unwrap()
}

/// Overlapping discs scattered over and beyond a region, the same draws every run.
fn scattered_discs(count: usize, around: [f64; 2], spread: f64, seed: u64) -> Vec<[f64; 2]> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            [
                around[0] + rng.random_range(-spread..spread),
                around[1] + rng.random_range(-spread..spread),
            ]
        })
        .collect()
}

#[test]
fn a_raster_iou_counted_by_runs_equals_the_pixel_by_pixel_walk() {
    // Without `find_uncovered` a raster's IoU is counted from its rows' runs; with it, every
    // pixel is visited. Both must count the same pixels, so the IoUs agree to the bit.
    let t = ring_target();
    for seed in 0..20 {
        let centres = scattered_discs(12, [5.0, 5.0], 6.0, seed);
        let radius = 0.3 + 0.1 * seed as f64;
        let by_runs = disc_coverage(&centres, radius, &t, false).iou;
        let walked = disc_coverage(&centres, radius, &t, true).iou;
        assert_eq!(by_runs, walked, "seed {seed}, radius {radius}");
        assert!(by_runs > 0.0 && by_runs < 1.0, "seed {seed}: {by_runs}");
    }
}

#[test]
fn a_band_iou_matches_a_brute_force_count() {
    // A zigzag polyline's region is the band of the cells' radius around it.
    let zigzag = vec![[0.0, 0.0], [4.0, 3.0], [8.0, 0.0], [12.0, 3.0]];
    let t = Target::from_polyline("zigzag", zigzag.clone(), false).unwrap();
    let to_zigzag = |p: [f64; 2]| {
        zigzag
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let s = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1])
                    / (d[0] * d[0] + d[1] * d[1]))
                    .clamp(0.0, 1.0);
                (p[0] - a[0] - s * d[0]).hypot(p[1] - a[1] - s * d[1])
            })
            .fold(f64::INFINITY, f64::min)
    };
    for seed in 0..5 {
        let centres = scattered_discs(10, [6.0, 1.5], 6.0, seed);
        let radius = 1.0;
        let step = radius / 40.0;
        let (mut both, mut either) = (0u64, 0u64);
        for j in -240..=400 {
            for i in -280..=760 {
                let p = [i as f64 * step, j as f64 * step];
                let in_band = to_zigzag(p) <= radius;
                let in_discs = centres
                    .iter()
                    .any(|c| (p[0] - c[0]).hypot(p[1] - c[1]) <= radius);
                both += u64::from(in_band && in_discs);
                either += u64::from(in_band || in_discs);
            }
        }
        let brute = both as f64 / either as f64;
        let iou = iou_discs(&centres, radius, &t);
        assert!((iou - brute).abs() < 0.01, "seed {seed}: {iou} vs {brute}");
    }
}
