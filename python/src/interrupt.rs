//! Long calls with the GIL released, progress reported to a Python callback, and Ctrl-C.
//!
//! Python runs its signal handlers on the main thread only, between bytecodes, so a call that
//! runs for a minute inside Rust would not see Ctrl-C. [`run_interruptible`] runs the call on a
//! thread of its own while the calling thread waits with the GIL released, waking every
//! [`POLL`] to run the signal handlers. On KeyboardInterrupt, or when the progress callback
//! raises, it sets the library's [`CancelFlag`]: a design stops within a step of its running
//! folds (`DesignError::Cancelled`), a fold within a step (`SimError::Cancelled`), and the
//! exception is raised. Work whose callbacks cannot stop it (the robustness copies, the fold
//! table) is left by unwinding out of its next tick ([`Progress::counter`]).
use std::ops::ControlFlow;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use pyo3::prelude::*;
use softfold::design::{CancelFlag, Reporter};

/// How often the waiting thread checks for Ctrl-C.
const POLL: Duration = Duration::from_millis(100);

/// The unwinding payload of a call left from a tick that cannot stop it otherwise.
struct Cancelled;

/// What a running call reports its progress to, and the flag that stops it.
pub struct Progress {
    callback: Option<Py<PyAny>>,
    cancel: CancelFlag,
    /// Why the call was cancelled: KeyboardInterrupt or the callback's exception.
    error: Mutex<Option<PyErr>>,
}

impl Progress {
    /// Tells the callback, if any, that `done` of `total` units of `stage` are done; false once
    /// the call is cancelled.
    pub fn report(&self, stage: &str, done: usize, total: usize) -> bool {
        if let Some(callback) = &self.callback {
            if !self.cancel.is_cancelled() {
                let called =
                    Python::attach(|py| callback.call1(py, (stage, done, total)).map(drop));
                if let Err(e) = called {
                    self.cancel(e);
                }
            }
        }
        !self.cancel.is_cancelled()
    }

    /// The library's reporter for a design: every stage's progress to the callback (the search
    /// in generations, screening and verification in folds), and the cancel flag.
    pub fn reporter(&self) -> Reporter<'_> {
        Reporter::new(
            |p| {
                self.report(p.stage.name(), p.done, p.total);
            },
            self.cancel.clone(),
        )
    }

    /// A fold's step callback (or the folds', their steps counted together): reports `stage`
    /// every `every` steps of `planned`, and breaks the fold once the call is cancelled.
    pub fn on_step<'a>(
        &'a self,
        stage: &'a str,
        every: usize,
        planned: usize,
    ) -> impl Fn(usize) -> ControlFlow<()> + Sync + 'a {
        move |step| {
            let go_on = match step % every {
                0 => self.report(stage, step, planned),
                _ => !self.cancel.is_cancelled(),
            };
            if go_on {
                ControlFlow::Continue(())
            } else {
                ControlFlow::Break(())
            }
        }
    }

    /// A tick for callbacks that cannot stop the library's work: counts up to `total` units of
    /// `stage`, reports each, and unwinds out of the work once the call is cancelled.
    pub fn counter<'a>(&'a self, stage: &'a str, total: usize) -> impl Fn() + Sync + 'a {
        let done = AtomicUsize::new(0);
        move || {
            if !self.report(stage, done.fetch_add(1, Ordering::Relaxed) + 1, total) {
                resume_unwind(Box::new(Cancelled));
            }
        }
    }

    fn cancel(&self, error: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        slot.get_or_insert(error);
        self.cancel.cancel();
    }
}

/// Set once the call has returned or unwound.
#[derive(Default)]
struct Finished {
    done: Mutex<bool>,
    changed: Condvar,
}

impl Finished {
    fn set(&self) {
        *self.done.lock().unwrap_or_else(|e| e.into_inner()) = true;
        self.changed.notify_all();
    }

    /// Whether the call has finished, waiting at most `timeout` for it.
    fn wait(&self, timeout: Duration) -> bool {
        let done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        let (done, _) = self
            .changed
            .wait_timeout_while(done, timeout, |done| !*done)
            .unwrap_or_else(|e| e.into_inner());
        *done
    }
}

/// Runs `call` with the GIL released, reporting to `callback`; raises KeyboardInterrupt on
/// Ctrl-C, or the callback's exception, once the call has stopped.
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    callback: Option<Py<PyAny>>,
    call: impl FnOnce(&Progress) -> T + Send,
) -> PyResult<T> {
    let progress = Progress {
        callback,
        cancel: CancelFlag::default(),
        error: Mutex::new(None),
    };
    let finished = Finished::default();
    let outcome = std::thread::scope(|scope| {
        let (progress, finished) = (&progress, &finished);
        let worker = scope.spawn(move || {
            let outcome = catch_unwind(AssertUnwindSafe(|| call(progress)));
            finished.set();
            outcome
        });
        while !py.detach(|| finished.wait(POLL)) {
            if let Err(e) = py.check_signals() {
                progress.cancel(e);
            }
        }
        py.detach(|| worker.join())
    });
    if let Some(error) = progress
        .error
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .take()
    {
        return Err(error);
    }
    match outcome {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(payload)) | Err(payload) => resume_unwind(payload),
    }
}
