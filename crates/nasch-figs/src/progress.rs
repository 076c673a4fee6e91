//! The command line's view of a run's progress: a bar with an ETA on a terminal; on a log file
//! (a cluster task's stderr) a line every 10 % once the run has taken 10 s, so that short runs
//! stay quiet.

use indicatif::{ProgressBar, ProgressStyle};
use nasch_panels::progress::Progress;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Progress on stderr, as a bar or as log lines (see the module's docs).
pub struct Bar {
    bar: Mutex<ProgressBar>,
    log: Mutex<Option<LineLog>>,
    done: AtomicU64,
    /// The next multiple of 10 % to report in the log.
    next: AtomicU64,
}

struct LineLog {
    id: String,
    total: u64,
    start: Instant,
}

impl Bar {
    /// Progress shown on stderr.
    pub fn new() -> Bar {
        Bar {
            bar: Mutex::new(ProgressBar::hidden()),
            log: Mutex::new(None),
            done: AtomicU64::new(0),
            next: AtomicU64::new(1),
        }
    }

    fn log_line(&self, done: u64) {
        let log = self.log.lock().unwrap_or_else(|e| e.into_inner());
        let Some(l) = log.as_ref() else { return };
        let tenth = (done as u128 * 10 / l.total as u128) as u64;
        let next = self.next.load(Ordering::Relaxed);
        if tenth >= next && l.start.elapsed().as_secs() >= 10 {
            self.next.store(tenth + 1, Ordering::Relaxed);
            let t = l.start.elapsed().as_secs_f64();
            let eta = t * (l.total as f64 / done as f64 - 1.0);
            eprintln!(
                "{}: {}0 % of {:.3e} car-updates after {t:.0} s, ETA {eta:.0} s",
                l.id,
                tenth.min(10),
                l.total as f64
            );
        }
    }
}

impl Default for Bar {
    fn default() -> Bar {
        Bar::new()
    }
}

impl Progress for Bar {
    fn start(&self, id: &str, total: u64) {
        self.done.store(0, Ordering::Relaxed);
        self.next.store(1, Ordering::Relaxed);
        if !std::io::stderr().is_terminal() {
            *self.log.lock().unwrap_or_else(|e| e.into_inner()) = Some(LineLog {
                id: id.to_string(),
                total: total.max(1),
                start: Instant::now(),
            });
            return;
        }
        let bar = ProgressBar::new(total);
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>8} [{bar:30}] {percent:>3}% {human_pos}/{human_len} car-updates, ETA {eta}",
            )
            .expect("constant template")
            .progress_chars("=> "),
        );
        bar.set_prefix(id.to_string());
        *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = bar;
    }

    fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        // ProgressBar is a shared handle: cloning it out keeps the lock short.
        let bar = self.bar.lock().unwrap_or_else(|e| e.into_inner()).clone();
        bar.inc(n);
        self.log_line(done);
    }

    fn finish(&self) {
        self.bar
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .finish_and_clear();
        *self.log.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }
}
