//! Figure panels of Chowdhury et al. (1997) without their pictures: a TOML config becomes a
//! validated panel, its runs and theory curves become numbers with error bars, and those become
//! the CSV and JSON behind a figure, the claims a check evaluates, or the shard files of a
//! cluster run.
//!
//! Data flow, one way only: a config file ([`config`]) is validated into a [`config::Panel`];
//! [`runner`] runs its Monte Carlo series on `nasch-core` and tabulates its theory series from
//! `nasch-theory`; for a sweep panel [`sweep`] reduces the grid points to flux maxima and peak
//! counts; [`output`] writes the CSV and JSON; [`checks`] evaluates the panel's `[[expect]]`
//! claims on the same data; [`shard`] splits a run over machines and merges it back bit for
//! bit. Nothing here draws or prints: `nasch-plot` draws, the command line (`nasch-figs`) and
//! the Python package (`nasch-py`) print. Every fallible function returns the one [`Error`].
//!
//! ```no_run
//! use nasch_panels::{config::Panel, progress::Silent, runner};
//! let panel = Panel::load("configs/fig5a.toml".as_ref()).unwrap().quick();
//! let data = runner::run_panel(&panel, &Silent).unwrap();
//! for (e, outcome) in nasch_panels::checks::evaluate_panel(&data) {
//!     assert!(outcome.passed, "{}", nasch_panels::checks::report_line(&data, &e, &outcome));
//! }
//! ```

#![deny(missing_docs)]

pub mod accuracy;
pub mod checks;
pub mod config;
pub mod distance;
mod error;
pub mod output;
pub mod peaks;
pub mod progress;
pub mod result;
pub mod rows;
pub mod runner;
pub mod shard;
pub mod sweep;

pub use error::{exit_code, Error};
