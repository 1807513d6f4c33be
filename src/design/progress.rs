//! What a running design tells its caller, and how the caller stops it.
//!
//! A [`Reporter`] carries the caller's callback and a [`CancelFlag`]. The design hands it a
//! [`Progress`] after every generation of the search and, fold by fold, from inside the
//! screening and verification simulations (when a fold starts or ends, and every
//! [`REPORT_EVERY`] while folds run). The flag is read at every generation and at every simulated
//! step: a cancelled design stops within a step of each running fold and returns
//! [`DesignError::Cancelled`]. Reports never change what is designed.
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use serde::Serialize;

use super::DesignError;
use crate::sim::SimConfig;

/// Longest wait between two reports while folds run.
pub const REPORT_EVERY: Duration = Duration::from_millis(250);

/// Simulated steps between two looks at the clock, for a report: far more often than
/// [`REPORT_EVERY`] at any fold's speed, yet rare enough to cost nothing.
const STEPS_BETWEEN_CLOCK_READS: usize = 16;

/// The stages of a design that report progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// The evolutionary search on the fold table, one magnet force after another.
    Search,
    /// The search's best candidates folded on the cheap screening setting, then corrected by what
    /// they folded.
    Screening,
    /// The best screened designs folded in full, then corrected.
    Verification,
    /// The design's fabricated copies folded in full (`--robustness`).
    Robustness,
}

impl Stage {
    /// Its name in a sentence: "search", "screening", "verification".
    pub fn name(self) -> &'static str {
        match self {
            Stage::Search => "search",
            Stage::Screening => "screening",
            Stage::Verification => "verification",
            Stage::Robustness => "robustness",
        }
    }
}

/// Where a design is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Progress {
    pub stage: Stage,
    /// Done of `total`: in the search, generations, counted over every magnet force searched so
    /// far (each force is searched for [`DesignConfig::generations`](super::DesignConfig)); in
    /// screening and verification, folds finished (a candidate folded, or failed to).
    pub done: usize,
    /// In the search, `generations` times the number of magnet forces; in screening and
    /// verification, the folds planned (fewer once candidates fail and are not corrected).
    pub total: usize,
    /// The magnet force being searched or screened, N (absent in verification, which may fold a
    /// rival force's design beside the chosen one's).
    pub magnet_force_n: Option<f64>,
    /// Which magnet force is searched or screened, from 1, of `forces`.
    pub force: Option<usize>,
    /// The magnet forces the design tries ([`DesignConfig::forces_searched`](super::DesignConfig::forces_searched)).
    pub forces: usize,
    /// Simulation steps taken by the stage's folds so far, all together (0 in the search).
    pub steps: usize,
    /// Steps the stage's folds are expected to take in all, an estimate: the finished folds'
    /// own, and for every other the mean of the finished ones (a running fold that has taken
    /// more, what it has taken). Before any fold of the stage has finished, a fold is expected to
    /// take the last stage's mean, or in the first stage that folds, the protocol's nominal
    /// `fold_steps + measure_steps`.
    pub expected_steps: usize,
    /// Seconds since the stage began.
    pub elapsed_s: f64,
    /// Seconds the stage should take still, at its rate so far (absent before anything is done).
    pub remaining_s: Option<f64>,
    /// In a design of several chains ([`super::chains`]), which chain the stage is about; absent
    /// in a design of one chain.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chain: Option<ChainStep>,
}

/// Which chain of a design of several chains is predicted or designed: chains are predicted and
/// designed one after another, each count of chains a shape tries in turn.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainStep {
    /// The shape, from 1, of `shapes` (the target's, left to right).
    pub shape: usize,
    pub shapes: usize,
    /// The piece of the shape the chain is for: the shape's name, or `SHAPE/K` for a piece of it.
    pub piece: String,
    /// The chain, from 1, of the `chains` the shape is tried with.
    pub chain: usize,
    pub chains: usize,
    /// Whether it is designed and verified (true), or predicted by the fold table (false).
    pub designed: bool,
}

/// Asks a running design to stop; clones share one flag, so any thread may set it.
#[derive(Clone, Debug, Default)]
pub struct CancelFlag(Arc<AtomicBool>);

impl CancelFlag {
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Release);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Acquire)
    }
}

/// The callback a design reports to, and the flag that stops it.
pub struct Reporter<'a> {
    on_progress: Box<dyn Fn(&Progress) + Sync + 'a>,
    cancel: CancelFlag,
    /// Steps of the stage's folds, finished or running.
    steps: AtomicUsize,
    state: Mutex<StageState>,
    /// The chain being designed, in a design of several chains.
    chain: Mutex<Option<ChainStep>>,
}

/// The counts of the stage under way.
struct StageState {
    stage: Stage,
    done: usize,
    total: usize,
    force: Option<(usize, f64)>,
    forces: usize,
    /// Folds started and not finished.
    folding: usize,
    /// Steps of the finished folds.
    finished_steps: usize,
    /// What a fold is expected to take before any of the stage has finished.
    prior_steps: usize,
    began: Instant,
    last_report: Instant,
}

impl StageState {
    fn new(stage: Stage, total: usize, forces: usize, prior_steps: usize) -> Self {
        let now = Instant::now();
        Self {
            stage,
            done: 0,
            total,
            force: None,
            forces,
            folding: 0,
            finished_steps: 0,
            prior_steps,
            began: now,
            last_report: now,
        }
    }

    /// Steps a fold of this stage is expected to take: the mean of the finished ones, or the prior.
    fn per_fold_steps(&self) -> usize {
        match self.done {
            0 => self.prior_steps,
            done => self.finished_steps / done,
        }
    }
}

impl<'a> Reporter<'a> {
    /// Reports every [`Progress`] to `on_progress` (from the design's worker threads, one at a
    /// time) and stops the design once `cancel` is set.
    pub fn new(on_progress: impl Fn(&Progress) + Sync + 'a, cancel: CancelFlag) -> Self {
        Self {
            on_progress: Box::new(on_progress),
            cancel,
            steps: AtomicUsize::new(0),
            state: Mutex::new(StageState::new(Stage::Search, 0, 0, 0)),
            chain: Mutex::new(None),
        }
    }

    /// Tells nobody, and is never cancelled.
    pub fn silent() -> Reporter<'static> {
        Reporter::new(|_| {}, CancelFlag::default())
    }

    /// The design's error if it was cancelled.
    pub fn check(&self) -> Result<(), DesignError> {
        match self.cancel.is_cancelled() {
            true => Err(DesignError::Cancelled),
            false => Ok(()),
        }
    }

    /// Starts `stage`, of `total` units, of a design of `forces` magnet forces, reporting it at
    /// none done. Until one of its folds has finished, a fold is expected to take what the last
    /// stage's took on average, or, in the first stage that folds, `sim`'s nominal
    /// `fold_steps + measure_steps` (at most `max_steps`).
    pub(super) fn begin(&self, stage: Stage, total: usize, forces: usize, sim: &SimConfig) {
        let nominal = sim.fold_steps + sim.measure_steps;
        let nominal = match sim.until_settled {
            true => nominal.min(sim.max_steps),
            false => nominal,
        };
        self.steps.store(0, Ordering::Relaxed);
        let mut state = self.lock();
        let prior = match (state.stage, state.done) {
            (Stage::Screening | Stage::Verification | Stage::Robustness, 1..) => {
                state.per_fold_steps()
            }
            _ => nominal,
        };
        *state = StageState::new(stage, total, forces, prior);
        self.report(&mut state);
    }

    /// The chain the next stages are about, in a design of several chains.
    pub(crate) fn at_chain(&self, chain: ChainStep) {
        *self.chain.lock().unwrap_or_else(|e| e.into_inner()) = Some(chain);
    }

    /// The magnet force now searched or screened: `index` (from 0) of the design's, `force_n` N.
    pub(super) fn at_force(&self, index: usize, force_n: f64) {
        let mut state = self.lock();
        state.force = Some((index, force_n));
        self.report(&mut state);
    }

    /// One generation of the search done; the design's error if it was cancelled.
    pub(super) fn generation_done(&self) -> Result<(), DesignError> {
        self.check()?;
        let mut state = self.lock();
        state.done += 1;
        self.report(&mut state);
        Ok(())
    }

    /// Planned folds that will not be folded (their candidate failed, so nothing corrects it).
    pub(super) fn drop_planned(&self, folds: usize) {
        if folds > 0 {
            let mut state = self.lock();
            state.total = state.total.saturating_sub(folds);
        }
    }

    /// A counter of one fold's steps, which breaks the fold once the design is cancelled.
    pub(super) fn watch(&self) -> FoldWatch<'_, 'a> {
        self.lock().folding += 1;
        FoldWatch {
            reporter: self,
            steps: 0,
        }
    }

    fn lock(&self) -> MutexGuard<'_, StageState> {
        // A panic elsewhere cannot leave the counts inconsistent enough to matter for a report.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn report(&self, state: &mut StageState) {
        state.last_report = Instant::now();
        (self.on_progress)(&self.progress(state));
    }

    fn progress(&self, state: &StageState) -> Progress {
        let steps = self.steps.load(Ordering::Relaxed);
        let per_fold = state.per_fold_steps();
        // Running folds are expected to take a fold's steps, or more if they have already.
        let running = (steps.saturating_sub(state.finished_steps)).max(state.folding * per_fold);
        let not_started = state.total.saturating_sub(state.done + state.folding);
        let expected_steps = state.finished_steps + running + not_started * per_fold;
        let elapsed_s = state.began.elapsed().as_secs_f64();
        let fraction = match state.stage {
            Stage::Search => state.done as f64 / state.total.max(1) as f64,
            _ => steps as f64 / expected_steps.max(1) as f64,
        };
        Progress {
            stage: state.stage,
            done: state.done,
            total: state.total,
            magnet_force_n: state.force.map(|(_, f)| f),
            force: state.force.map(|(i, _)| i + 1),
            forces: state.forces,
            steps,
            expected_steps,
            elapsed_s,
            remaining_s: (fraction > 0.0).then(|| elapsed_s * (1.0 - fraction) / fraction),
            chain: self.chain.lock().unwrap_or_else(|e| e.into_inner()).clone(),
        }
    }
}

/// One fold's view of the [`Reporter`]: counts its steps, reports now and then, and breaks the
/// fold once the design is cancelled.
pub(super) struct FoldWatch<'r, 'a> {
    reporter: &'r Reporter<'a>,
    steps: usize,
}

impl FoldWatch<'_, '_> {
    /// One step simulated.
    pub(super) fn step(&mut self) -> ControlFlow<()> {
        let reporter = self.reporter;
        if reporter.cancel.is_cancelled() {
            return ControlFlow::Break(());
        }
        self.steps += 1;
        let steps = reporter.steps.fetch_add(1, Ordering::Relaxed) + 1;
        if steps % STEPS_BETWEEN_CLOCK_READS == 0 {
            // Another fold may be reporting: it will have said as much.
            if let Ok(mut state) = reporter.state.try_lock() {
                if state.last_report.elapsed() >= REPORT_EVERY {
                    reporter.report(&mut state);
                }
            }
        }
        ControlFlow::Continue(())
    }

    /// The fold is over, folded or failed.
    pub(super) fn finish(self) {
        let mut state = self.reporter.lock();
        state.folding = state.folding.saturating_sub(1);
        state.done += 1;
        state.finished_steps += self.steps;
        self.reporter.report(&mut state);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording(events: &Mutex<Vec<Progress>>) -> Reporter<'_> {
        Reporter::new(
            |p| events.lock().unwrap().push(p.clone()),
            CancelFlag::default(),
        )
    }

    fn last(events: &Mutex<Vec<Progress>>) -> Progress {
        events.lock().unwrap().last().unwrap().clone()
    }

    /// Before any fold has finished a fold is expected to take the protocol's steps; then the
    /// finished folds' mean, and never fewer than taken.
    #[test]
    fn expected_steps_follow_the_finished_folds() {
        let events = Mutex::new(Vec::new());
        let reporter = recording(&events);
        let sim = SimConfig {
            until_settled: true,
            fold_steps: 100,
            measure_steps: 20,
            max_steps: 1000,
            ..SimConfig::default()
        };
        reporter.begin(Stage::Screening, 3, 2, &sim);
        let begun = last(&events);
        assert_eq!((begun.done, begun.total, begun.steps), (0, 3, 0));
        assert_eq!(begun.expected_steps, 3 * 120);
        assert_eq!(begun.remaining_s, None);
        let mut watch = reporter.watch();
        for _ in 0..60 {
            assert!(watch.step().is_continue());
        }
        watch.finish();
        let one = last(&events);
        assert_eq!((one.done, one.steps), (1, 60));
        assert_eq!(one.expected_steps, 60 + 2 * 60);
        assert!(one.remaining_s.is_some());
        let mut watch = reporter.watch();
        for _ in 0..200 {
            let _ = watch.step();
        }
        watch.finish();
        let two = last(&events);
        assert_eq!(two.expected_steps, 260 + 130);
        reporter.drop_planned(1);
        assert_eq!(reporter.progress(&reporter.lock()).expected_steps, 260);

        // The next stage expects this one's mean; a fold past it, what it has taken.
        reporter.begin(Stage::Verification, 2, 2, &sim);
        assert_eq!(last(&events).expected_steps, 2 * 130);
        let mut watch = reporter.watch();
        for _ in 0..150 {
            let _ = watch.step();
        }
        assert_eq!(
            reporter.progress(&reporter.lock()).expected_steps,
            150 + 130
        );
    }

    /// A fold running longer than [`REPORT_EVERY`] reports from inside.
    #[test]
    fn a_long_fold_reports_before_it_ends() {
        let events = Mutex::new(Vec::new());
        let reporter = recording(&events);
        reporter.begin(Stage::Verification, 1, 1, &SimConfig::default());
        let mut watch = reporter.watch();
        let _ = watch.step();
        std::thread::sleep(REPORT_EVERY + Duration::from_millis(20));
        for _ in 0..STEPS_BETWEEN_CLOCK_READS {
            let _ = watch.step();
        }
        let inside = last(&events);
        assert_eq!(inside.done, 0);
        assert_eq!(inside.steps, STEPS_BETWEEN_CLOCK_READS);
        assert!(inside.elapsed_s >= REPORT_EVERY.as_secs_f64());
    }

    #[test]
    fn a_cancelled_flag_breaks_the_fold_and_the_search() {
        let cancel = CancelFlag::default();
        let reporter = Reporter::new(|_| {}, cancel.clone());
        reporter.begin(Stage::Search, 2, 1, &SimConfig::default());
        assert!(reporter.generation_done().is_ok());
        let mut watch = reporter.watch();
        assert!(watch.step().is_continue());
        cancel.cancel();
        assert!(watch.step().is_break());
        assert!(matches!(
            reporter.generation_done(),
            Err(DesignError::Cancelled)
        ));
        assert!(matches!(reporter.check(), Err(DesignError::Cancelled)));
    }
}
