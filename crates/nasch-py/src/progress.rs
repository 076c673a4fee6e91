//! The Python package's progress bar (`progress=True`): car-updates done with an ETA on
//! stderr, drawn only on a terminal (a notebook or a log file gets nothing).

use indicatif::{ProgressBar, ProgressStyle};
use nasch_panels::progress::Progress;
use std::sync::Mutex;

/// A bar on stderr when `show` is set, else nothing.
pub struct Bar {
    show: bool,
    bar: Mutex<ProgressBar>,
}

impl Bar {
    pub fn new(show: bool) -> Bar {
        Bar {
            show,
            bar: Mutex::new(ProgressBar::hidden()),
        }
    }

    fn bar(&self) -> ProgressBar {
        self.bar.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

impl Progress for Bar {
    fn start(&self, id: &str, total: u64) {
        if !self.show {
            return;
        }
        let bar = ProgressBar::new(total).with_prefix(id.to_string());
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>8} [{bar:30}] {percent:>3}% {human_pos}/{human_len} car-updates, ETA {eta}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = bar;
    }

    fn advance(&self, n: u64) {
        self.bar().inc(n);
    }

    fn finish(&self) {
        self.bar().finish_and_clear();
    }
}
