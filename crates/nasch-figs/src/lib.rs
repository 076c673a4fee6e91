//! Figures of Chowdhury et al. (1997) from TOML configs: run, write, plot, check.
//!
//! Data flow, one way only: a config file ([`config`]) is validated into a [`config::Panel`];
//! [`runner`] runs its Monte Carlo series on `nasch-core` and tabulates its theory series from
//! `nasch-theory`; for a sweep panel [`sweep`] reduces the grid points to flux maxima and peak
//! counts; [`output`] writes the CSV and JSON, [`plot`] the PNG and SVG; [`checks`]
//! evaluates the panel's `[[expect]]` claims on the same data; [`readme`] rewrites generated
//! Markdown blocks. [`cli`] is the command line (`cargo xtask figures | check | bench`) and the
//! only place that prints. Every fallible function returns the one [`Error`] type.
//!
//! ```no_run
//! use nasch_figs::{config::Panel, runner};
//! let panel = Panel::load("configs/fig5a.toml".as_ref()).unwrap().quick();
//! let data = runner::run_panel(&panel, false).unwrap();
//! for (e, outcome) in nasch_figs::checks::evaluate_panel(&data) {
//!     println!("{}", nasch_figs::checks::report_line(&data, &e, &outcome));
//! }
//! ```

pub mod accuracy;
pub mod bench;
pub mod checks;
pub mod cli;
pub mod config;
mod error;
pub mod output;
pub mod plot;
pub mod readme;
pub mod runner;
pub mod shard;
pub mod slurm;
pub mod svgcheck;
pub mod sweep;

pub use error::{exit_code, Error};
