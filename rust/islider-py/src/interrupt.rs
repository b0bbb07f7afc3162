//! Long work off the GIL, interruptible with Ctrl-C, on cached rayon pools.
//! The work runs on a scoped thread; this thread, holding no GIL, waits for
//! it to finish, checks Python's signals every 20 ms meanwhile and raises
//! the cancel flag the core polls.

use crate::errors::to_py;
use islider_core::{Error, Rule};
use pyo3::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::sync::{Arc, Mutex, OnceLock};

/// The rayon pool of `threads` threads (checked by the core; made once,
/// then reused).
pub fn pool(threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    let threads = islider_core::batch::parallel::check_threads(threads).map_err(to_py)?;
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(HashMap::new()));
    let mut map = pools
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(p) = map.get(&threads) {
        return Ok(p.clone());
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| {
                to_py(Error::new(
                    "threads",
                    Rule::BadOption,
                    format!("threads={threads}: {e}"),
                ))
            })?,
    );
    map.insert(threads, p.clone());
    Ok(p)
}

/// Run `work(cancel)` without the GIL, on `pool` if given (else the global
/// rayon pool). Ctrl-C sets `cancel` and the KeyboardInterrupt is returned
/// once the work has stopped.
pub fn run_interruptible<F>(
    py: Python<'_>,
    pool: Option<Arc<rayon::ThreadPool>>,
    work: F,
) -> PyResult<()>
where
    F: FnOnce(&AtomicBool) + Send,
{
    let cancel = AtomicBool::new(false);
    let mut interrupted: Option<PyErr> = None;
    py.allow_threads(|| {
        std::thread::scope(|s| {
            let cancel = &cancel;
            // the worker says when it is done (or, panicking, drops the
            // sender): the wait ends at once, not at the next 20 ms tick
            let (done, finished) = std::sync::mpsc::channel::<()>();
            let handle = s.spawn(move || {
                match &pool {
                    Some(p) => p.install(|| work(cancel)),
                    None => work(cancel),
                }
                let _ = done.send(());
            });
            while let Err(RecvTimeoutError::Timeout) =
                finished.recv_timeout(std::time::Duration::from_millis(20))
            {
                if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                    cancel.store(true, Ordering::Relaxed);
                    interrupted.get_or_insert(e);
                }
            }
            if handle.join().is_err() {
                interrupted = Some(to_py(Error::new(
                    "designs",
                    Rule::IntegrationFailed,
                    "a batch worker panicked (a bug: please report the design)".to_string(),
                )));
            }
        })
    });
    match interrupted {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
