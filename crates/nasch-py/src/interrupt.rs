//! Long runs on a worker thread without the GIL, stopped on Ctrl-C.

use crate::config::run_error;
use nasch_panels::Error;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

/// Runs `work` on a worker thread (in a pool of `threads`, default all cores) while this
/// thread, without the GIL, waits for it and checks for signals; Ctrl-C stops the work.
pub(crate) fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    threads: Option<i64>,
    work: impl FnOnce(&AtomicBool) -> Result<T, Error> + Send + 'static,
) -> PyResult<T> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    match threads {
        None => {}
        Some(n) if n >= 1 => pool = pool.num_threads(n as usize),
        Some(n) => {
            return Err(PyValueError::new_err(format!(
                "threads: at least 1 worker thread (None: all cores), got {n}"
            )))
        }
    }
    let pool = pool
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start worker threads: {e}")))?;
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, mut rx) = mpsc::channel();
    let flag = stop.clone();
    std::thread::spawn(move || {
        let r = pool.install(|| work(&flag));
        let _ = tx.send(r);
    });
    loop {
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(50)), rx));
        rx = back;
        match got {
            Ok(r) => return r.map_err(run_error),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    // The engine stops within milliseconds, a theory solve at its solver's next
                    // step (milliseconds to a few tens of them).
                    py.detach(move || {
                        let _ = rx.recv_timeout(Duration::from_millis(500));
                    });
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the run's worker thread ended without a result (a bug: please report it)",
                ))
            }
        }
    }
}
