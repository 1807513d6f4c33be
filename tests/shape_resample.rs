//! Chord resampling (one pitch between consecutive centres) and turning angles.
use softfold::shape::{path_length, resample_chord, resample_n, turning_angles};

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn chord_resampling_places_the_next_point_where_the_circle_cuts_the_path() {
    let l = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]];
    let pts = resample_chord(&l, false, 3.0);
    // Along the first leg, then the circle of radius 3 around (9, 0) cuts x = 10 at y = sqrt(8).
    assert_eq!(&pts[..4], &[[0.0, 0.0], [3.0, 0.0], [6.0, 0.0], [9.0, 0.0]]);
    assert!((pts[4][0] - 10.0).abs() < 1e-12 && (pts[4][1] - 8f64.sqrt()).abs() < 1e-12);
    for w in pts.windows(2) {
        assert!((dist(w[0], w[1]) - 3.0).abs() < 1e-9);
    }
    // Chords, not arcs: fewer points fit on a curve than arc length / pitch would suggest? No:
    // chord <= arc, so at least as many.
    let circle: Vec<[f64; 2]> = (0..400)
        .map(|i| {
            let a = i as f64 / 400.0 * std::f64::consts::TAU;
            [5.0 * a.cos(), 5.0 * a.sin()]
        })
        .collect();
    let pts = resample_chord(&circle, true, 1.3);
    assert!(pts.len() as f64 >= path_length(&circle, true) / 1.3 - 1.0);
    for w in pts.windows(2) {
        assert!((dist(w[0], w[1]) - 1.3).abs() < 1e-9);
    }
}

#[test]
fn resampling_into_n_points_spans_the_path_with_equal_chords() {
    let (pts, pitch) = resample_n(&[[0.0, 0.0], [8.0, 0.0]], false, 5).unwrap();
    assert!((pitch - 2.0).abs() < 1e-9);
    for (i, p) in pts.iter().enumerate() {
        assert!((p[0] - 2.0 * i as f64).abs() < 1e-9 && p[1].abs() < 1e-12);
    }
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let (pts, pitch) = resample_n(&square, true, 8).unwrap();
    assert_eq!(pts.len(), 8);
    assert!((pitch - 0.5).abs() < 1e-9);
    assert!(dist(pts[2], [1.0, 0.0]) < 1e-9 && dist(pts[4], [1.0, 1.0]) < 1e-9);
    // The closing chord matches the others.
    assert!((dist(pts[7], pts[0]) - pitch).abs() < 1e-9);
    assert!(resample_n(&square, true, 2).is_err());
}

#[test]
fn turning_angles_are_signed_counter_clockwise_positive() {
    let ccw_square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let a = turning_angles(&ccw_square, true);
    assert_eq!(a.len(), 4);
    for t in a {
        assert!((t - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
    let right_turn = [[0.0, 0.0], [1.0, 0.0], [1.0, -1.0]];
    assert!((turning_angles(&right_turn, false)[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let straight = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]];
    assert_eq!(turning_angles(&straight, false), vec![0.0, 0.0]);
    assert!(turning_angles(&straight[..2], false).is_empty());
}
