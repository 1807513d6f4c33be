//! A chain released slightly bent (`initial_joint_angles_deg`, the robustness test's joint noise)
//! instead of straight: the bend is where it was asked, every hinge and pivot starts closed, no
//! cell starts inside another, and the fold ends where the straight release ends.
use softfold::sim::{
    fold, measure, Backend, CellType, Sequence, SimConfig, Softness, SoftnessPreset, Vec2,
};

use crate::common;

fn sequence(initial_joint_angles_deg: Vec<f64>) -> Sequence {
    Sequence {
        cells: common::specs(
            &[CellType::A, CellType::B, CellType::B],
            Softness::Preset(SoftnessPreset::Mid),
        ),
        magnet_force_n: 2.5,
        sim: SimConfig {
            until_settled: true,
            ..SimConfig::default()
        },
        initial_joint_angles_deg,
    }
}

#[test]
fn a_bent_release_starts_where_asked_and_intact() {
    let bends = [3.0, -2.0];
    let model = sequence(bends.to_vec()).model().unwrap();
    let start = model.initial_positions();
    // The bend of a joint is the relative turn of its two cells; a cell's heading is that of its
    // axis, from its back body (index n/2) to its front body (index 0).
    let n = model.n;
    let heading = |cell: usize| {
        let axis: Vec2 = start[cell * n] - start[cell * n + n / 2];
        axis.y.atan2(axis.x).to_degrees()
    };
    assert!(heading(0).abs() < 1e-9, "the first cell stays put");
    for (j, bend) in bends.iter().enumerate() {
        let turned = heading(j + 1) - heading(j);
        assert!((turned - bend).abs() < 1e-9, "joint {j}: {turned} deg");
    }
    let (gap, _) = measure::widest_hinge_gap(&model, &start);
    assert!(gap < 1e-9, "hinges and pivots start closed (gap {gap})");
    assert!(
        measure::interpenetrations(&model, &start).is_empty(),
        "no body starts inside another cell"
    );
}

#[test]
fn a_slightly_bent_release_folds_like_the_straight_one() {
    let straight = fold(
        &sequence(vec![]).model().unwrap(),
        Backend::Rapier,
        &mut |_, _| {},
    )
    .unwrap();
    let bent = fold(
        &sequence(vec![2.0, -2.0]).model().unwrap(),
        Backend::Rapier,
        &mut |_, _| {},
    )
    .unwrap();
    let (a, b) = (straight.alpha_deg[0], bent.alpha_deg[0]);
    eprintln!("alpha straight {a:.2} deg, bent {b:.2} deg");
    assert!(straight.settled && bent.settled);
    assert!((a - b).abs() < 1.0, "alpha {a} vs {b}");
}

#[test]
fn bad_initial_bends_are_refused() {
    for (bends, expect) in [
        (vec![1.0], "1 angles for 2 joints"),
        (vec![1.0, f64::NAN], "not a number"),
        (vec![15.0, 0.0], "within +-10"),
    ] {
        let err = sequence(bends).model().unwrap_err().to_string();
        assert!(err.contains(expect), "{err:?} should say {expect:?}");
    }
}

/// A bent chain that goes unstable is retried with more substeps from the same bent release.
#[test]
fn the_safe_settings_retry_keeps_the_bend() {
    let mut model = sequence(vec![3.0, -2.0]).model().unwrap();
    model.cfg.substeps = 2;
    let start = model.initial_positions();
    let run = softfold::sim::with_safe_settings(model, |m| {
        if m.cfg.substeps < 4 {
            Err(softfold::sim::SimError::Unstable {
                step: 1,
                cell: 0,
                reason: "made up for the test".into(),
            })
        } else {
            Ok(m.initial_positions())
        }
    })
    .unwrap();
    assert_eq!(run.model.cfg.substeps, 4);
    assert!(run.safe_settings.is_some());
    assert_eq!(run.result, start, "the retry starts from another chain");
}
