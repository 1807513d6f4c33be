//! One job at a time, and stopping a job whose page has gone.
//!
//! A job's [`CancelFlag`] (the library's) is set when its request goes away: the design reads it
//! at every search generation and every simulated step of screening and verification, a fold at
//! every step.
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use softfold::design::CancelFlag;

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

/// Cancels a job when dropped: held by the response, it is dropped when the client disconnects
/// or the response has been sent.
pub struct CancelOnDrop(pub CancelFlag);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.cancel();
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
    fn a_dropped_request_cancels_its_job() {
        let flag = CancelFlag::default();
        let guard = CancelOnDrop(flag.clone());
        assert!(!flag.is_cancelled());
        drop(guard);
        assert!(flag.is_cancelled());
    }
}
