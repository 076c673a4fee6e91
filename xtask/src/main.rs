//! `cargo xtask figures | check | bench`: a thin shell over `nasch_figs::cli`.

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // The repository root, wherever cargo is run from inside it.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the repository root");
    nasch_figs::cli::main(&args, root)
}
