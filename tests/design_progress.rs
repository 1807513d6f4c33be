//! A design's progress and cancellation (`softfold::design::Reporter`): every stage reports its
//! counts as the configuration sets them, from inside the folds, and a cancelled design stops
//! inside a fold with its own error.
use std::sync::Mutex;

use softfold::characterize::FoldModel;
use softfold::design::{design, CancelFlag, DesignConfig, DesignError, Progress, Reporter, Stage};
use softfold::shape::Target;
use softfold::sim::Backend;

/// A small design of the arc at both magnet forces, with one correction round in screening.
fn small() -> DesignConfig {
    DesignConfig {
        max_cells: 10,
        population: 8,
        generations: 3,
        screen_candidates: 1,
        refine_rounds: 1,
        refine_breadth: 1,
        verify_candidates: 1,
        verify_refine_rounds: 0,
        // Both forces screened, whatever the table thinks of them; no fallback force.
        force_screen_margin: 1e6,
        magnet_forces_n: Some(vec![0.5, 1.5]),
        ..DesignConfig::default()
    }
}

fn arc() -> Target {
    Target::load("arc").unwrap()
}

fn pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
}

#[test]
fn every_stage_reports_its_counts_fold_by_fold() {
    let cfg = small();
    let events = Mutex::new(Vec::<Progress>::new());
    let reporter = Reporter::new(
        |p| events.lock().unwrap().push(p.clone()),
        CancelFlag::default(),
    );
    let model = FoldModel::builtin().unwrap();
    let run = pool()
        .install(|| design(&arc(), &cfg, model, Backend::Fast, &reporter))
        .unwrap();
    drop(reporter);
    let events = events.into_inner().unwrap();
    let of = |stage| events.iter().filter(move |p| p.stage == stage);

    let forces = cfg.forces_searched().len();
    assert_eq!(forces, 2);
    let search: Vec<&Progress> = of(Stage::Search).collect();
    assert!(search.iter().all(|p| p.total == cfg.generations * forces));
    assert_eq!(search.last().unwrap().done, cfg.generations * forces);
    // Each force's generations are reported at that force.
    for (index, &force) in cfg.forces_searched().iter().enumerate() {
        let at_force = search.iter().filter(|p| p.magnet_force_n == Some(force));
        assert!(at_force
            .clone()
            .all(|p| p.force == Some(index + 1) && p.forces == 2));
        let done: Vec<usize> = at_force.map(|p| p.done).collect();
        let first = index * cfg.generations;
        assert!(done.contains(&(first + cfg.generations)), "{done:?}");
        assert!(done
            .iter()
            .all(|&d| (first..=first + cfg.generations).contains(&d)));
    }

    // Stages in order, each ending with every planned fold done.
    let stages: Vec<Stage> = events.iter().map(|p| p.stage).collect();
    let first_screening = stages.iter().position(|&s| s == Stage::Screening).unwrap();
    let first_verification = stages
        .iter()
        .position(|&s| s == Stage::Verification)
        .unwrap();
    assert!(stages[..first_screening]
        .iter()
        .all(|&s| s == Stage::Search));
    assert!(stages[first_screening..first_verification]
        .iter()
        .all(|&s| s == Stage::Screening));
    assert!(stages[first_verification..]
        .iter()
        .all(|&s| s == Stage::Verification));
    for stage in [Stage::Screening, Stage::Verification] {
        let last = of(stage).next_back().unwrap();
        assert_eq!(last.done, last.total, "{last:?}");
        assert!(of(stage).all(|p| p.done <= p.total && p.steps <= p.expected_steps));
        // When every fold is done, the expected steps are the steps taken.
        assert_eq!(last.steps, last.expected_steps, "{last:?}");
    }
    // Screening: one pick per force, with one correction at two gains.
    let screening = of(Stage::Screening).next_back().unwrap();
    let folds_without_failures = forces * (1 + 2);
    assert!(
        screening.total <= folds_without_failures && screening.total >= forces,
        "{screening:?}"
    );
    assert_eq!(of(Stage::Verification).next_back().unwrap().total, 1);
    assert_eq!(run.candidates_verified.len(), 1);
}

#[test]
fn a_cancelled_design_stops_inside_a_fold() {
    let cfg = DesignConfig {
        magnet_forces_n: Some(vec![1.5]),
        ..small()
    };
    let cancel = CancelFlag::default();
    // The steps taken when the flag was set, and every report after.
    let at_cancel = Mutex::new(None::<usize>);
    let after = Mutex::new(Vec::<Progress>::new());
    let reporter = Reporter::new(
        |p| {
            let mut at = at_cancel.lock().unwrap();
            match *at {
                None if p.stage == Stage::Screening && p.steps > 0 => {
                    *at = Some(p.steps);
                    cancel.cancel();
                }
                None => {}
                Some(_) => after.lock().unwrap().push(p.clone()),
            }
        },
        cancel.clone(),
    );
    let model = FoldModel::builtin().unwrap();
    let result = pool().install(|| design(&arc(), &cfg, model, Backend::Fast, &reporter));
    assert!(
        matches!(result, Err(DesignError::Cancelled)),
        "{:?}",
        result.map(|r| r.verified.score)
    );
    assert_eq!(
        DesignError::Cancelled.to_string(),
        "the design was cancelled"
    );
    drop(reporter);
    let at_cancel = at_cancel.into_inner().unwrap().unwrap();
    let after = after.into_inner().unwrap();
    // Each of the two workers may finish the step it was taking; none starts another, and the
    // design goes no further than the screening.
    assert!(
        after.iter().all(|p| p.steps <= at_cancel + 2),
        "{at_cancel} steps at the cancel, then {:?}",
        after.last()
    );
    assert!(after.iter().all(|p| p.stage == Stage::Screening));
}
