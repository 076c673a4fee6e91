//! The command line behind `cargo xtask`: figures, check, bench, merge, slurm and svg-check.
//!
//! The numbers come from `nasch-panels` (configs, runner, sweeps, claims, shards, data rows) and
//! the pictures from `nasch-plot`; this crate adds what only a command line needs: argument
//! parsing ([`cli`]), the progress bar ([`progress`]), a panel's four files written together
//! ([`write`]), the generated README blocks ([`readme`]), Slurm job scripts ([`slurm`]) and the
//! engine benchmark ([`bench`]). It is the only crate of the workspace that prints.

#![deny(missing_docs)]

pub mod bench;
pub mod cli;
pub mod progress;
pub mod readme;
pub mod slurm;
pub mod write;
