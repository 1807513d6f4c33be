//! The worker threads of the parallel commands (`--jobs`).
use anyhow::{ensure, Context, Result};

/// Most worker threads `--jobs` may ask for: each thread reserves its own stack, and more
/// threads than cores only add overhead.
pub const MAX_JOBS: usize = 256;

/// A thread pool of `jobs` threads (default: one per core).
pub fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = jobs {
        ensure!(
            (1..=MAX_JOBS).contains(&jobs),
            "--jobs must be from 1 to {MAX_JOBS}, got {jobs}"
        );
        pool = pool.num_threads(jobs);
    }
    pool.build().context("cannot start worker threads")
}
