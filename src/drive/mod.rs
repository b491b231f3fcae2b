//! Drivers: one run loop ([`run_loop`]) and the steppers that advance a
//! damaged lattice to its next recorded cycle: quasi-static solves at the
//! load peaks with adaptive jumps ([`quasi_static`], [`jump`]) and the
//! explicit dynamics of the article ([`explicit`]).

pub mod error;
pub mod explicit;
pub mod history;
pub mod jump;
pub mod observer;
pub mod quasi_static;
pub mod run_loop;
pub mod stepper;
pub mod within_cycle;

/// Runs `f` in a pool of `threads` worker threads (None: one per core), so
/// that every parallel pass of a run starts from a worker. A run is
/// bit-identical for a given thread count.
pub fn in_pool<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, run_loop::RunError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        pool = pool.num_threads(n);
    }
    let pool = pool
        .build()
        .map_err(|e| run_loop::RunError::Threads(e.to_string()))?;
    Ok(pool.install(f))
}
