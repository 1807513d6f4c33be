//! One job at a time, and stopping a job whose page has gone.
//!
//! The library's progress callbacks cannot return an error, so a cancelled job unwinds out of
//! them with [`Cancelled`] (`resume_unwind`, which skips the panic hook: nothing is printed) and
//! [`run_cancellable`] catches exactly that payload; any other panic is propagated. The design
//! search and a fold observe the flag at every generation or step; the design's screening and
//! verification have no callback, so a cancel there takes effect when they return.
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::error::ApiError;

/// The right to run the one job the server runs at a time; dropping it frees the server.
pub struct Slot(Arc<AtomicBool>);

impl Slot {
    /// Takes the server's slot, or says it is busy.
    pub fn acquire(busy: &Arc<AtomicBool>) -> Result<Slot, ApiError> {
        busy.compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire)
            .map_err(|_| ApiError::Busy)?;
        Ok(Slot(Arc::clone(busy)))
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

/// Set when the request that started a job is gone (its response dropped by the server).
#[derive(Clone, Default)]
pub struct CancelFlag(Arc<AtomicBool>);

impl CancelFlag {
    /// A guard that cancels the job when dropped: held by the response, it is dropped when the
    /// client disconnects or the response has been sent.
    pub fn on_drop(&self) -> CancelOnDrop {
        CancelOnDrop(self.clone())
    }

    /// Unwinds out of the job if it was cancelled; called from progress callbacks.
    pub fn check(&self) {
        if self.0.load(Ordering::Acquire) {
            resume_unwind(Box::new(Cancelled));
        }
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Acquire)
    }
}

pub struct CancelOnDrop(CancelFlag);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0 .0.store(true, Ordering::Release);
    }
}

/// The unwinding payload of a cancelled job.
struct Cancelled;

/// Runs `job`; `None` if it was cancelled through [`CancelFlag::check`].
pub fn run_cancellable<T>(job: impl FnOnce() -> T) -> Option<T> {
    // Nothing the job shares outlives it but the flag and the channels it reports to, which an
    // unwind leaves consistent.
    match catch_unwind(AssertUnwindSafe(job)) {
        Ok(value) => Some(value),
        Err(payload) if payload.is::<Cancelled>() => None,
        Err(payload) => resume_unwind(payload),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_job_is_refused_until_the_first_ends() {
        let busy = Arc::new(AtomicBool::new(false));
        let first = Slot::acquire(&busy).unwrap();
        assert!(matches!(Slot::acquire(&busy), Err(ApiError::Busy)));
        drop(first);
        assert!(Slot::acquire(&busy).is_ok());
    }

    #[test]
    fn a_cancelled_job_stops_at_its_next_check() {
        let flag = CancelFlag::default();
        drop(flag.on_drop());
        let mut reached = false;
        let result = run_cancellable(|| {
            flag.check();
            reached = true;
        });
        assert!(result.is_none() && !reached);
        assert_eq!(run_cancellable(|| 7), Some(7));
    }
}
