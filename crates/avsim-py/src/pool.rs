//! The thread pool every call into the core runs on: one per process, rebuilt after `fork`.
//!
//! rayon's global pool does not survive `fork`: the child inherits the pool's bookkeeping but none
//! of its threads, so its first parallel call would wait forever for workers that do not exist
//! (a `multiprocessing` / `AsyncVectorEnv` child under the `fork` start method, once the parent
//! had stepped an env). So the binding never uses the global pool: [`detach`] releases the GIL and
//! runs the call inside a pool that belongs to the current process, and a process that finds a pool
//! made by another process id (its parent's, copied by `fork`) builds a fresh one. The parent's
//! copy is left alone, never dropped: its threads are not there to be joined.
//!
//! No lock guards the pool (a lock held by a parent thread at the moment of `fork` stays held in
//! the child forever): the current pool is an atomic pointer to a leaked, immutable record.

use avsim::Error;
use pyo3::Python;
use std::sync::atomic::{AtomicPtr, Ordering};

/// A pool and the process that built it.
struct ProcessPool {
    pid: u32,
    pool: rayon::ThreadPool,
}

/// The pool of the process that last set it (null before the first call). Records are leaked:
/// a reference handed out stays valid for the life of the process.
static CURRENT: AtomicPtr<ProcessPool> = AtomicPtr::new(std::ptr::null_mut());

/// The current process's pool, built on first use in each process. Threads are named
/// `avsim-<i>`; their number is rayon's default (`RAYON_NUM_THREADS`, else one per core).
fn pool() -> avsim::Result<&'static rayon::ThreadPool> {
    let pid = std::process::id();
    loop {
        let current = CURRENT.load(Ordering::Acquire);
        // SAFETY: every non-null pointer stored in CURRENT comes from `Box::into_raw` below and is
        // never freed, so it points to a live, immutable ProcessPool.
        if let Some(record) = unsafe { current.as_ref() } {
            if record.pid == pid {
                return Ok(&record.pool);
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("avsim-{i}"))
            .build()
            .map_err(|e| Error::State(format!("cannot start avsim's worker threads: {e}")))?;
        let fresh = Box::into_raw(Box::new(ProcessPool { pid, pool }));
        match CURRENT.compare_exchange(current, fresh, Ordering::AcqRel, Ordering::Acquire) {
            // The record replaced (another process's) is leaked on purpose: see the module docs.
            Ok(_) => continue,
            Err(_) => {
                // Another thread of this process installed its pool first: use that one.
                // SAFETY: `fresh` came from `Box::into_raw` just above and was never shared.
                drop(unsafe { Box::from_raw(fresh) });
            }
        }
    }
}

/// Runs `f` with the GIL released on this process's pool: every rayon job `f` starts (the batch's
/// per-env loop, tracing, scene preparation) runs on that pool's threads.
pub fn detach<T, F>(py: Python<'_>, f: F) -> avsim::Result<T>
where
    T: Send,
    F: FnOnce() -> avsim::Result<T> + Send,
{
    py.detach(|| pool()?.install(f))
}
