//! `cargo xtask bench`: engine throughput in car-updates per second.

use super::{Options, Status};
use crate::readme::update_block;
use std::path::Path;

/// `bench`: engine throughput.
pub(super) fn bench(opts: &Options, root: &Path, status: &mut Status) {
    let length = opts.length.unwrap_or(1_000_000);
    let steps = opts.steps.unwrap_or(10_000);
    let threads = rayon::current_num_threads();
    let mut progress = |row: &str| eprintln!("bench: timing {row}");
    let rows = match crate::bench::run_bench(length, steps, threads, &mut progress) {
        Ok(rows) => rows,
        Err(e) => return status.fail(e),
    };
    let table = format!(
        "{}\n{}",
        crate::bench::markdown(&rows),
        crate::bench::summary_markdown(&rows)
    );
    print!("{table}");
    let scaling = crate::bench::run_scaling(9, 500_000_000).and_then(|rows| {
        let bandwidth = crate::bench::copy_bandwidth(512 << 20);
        let observe = crate::bench::observation_cost(steps / 10)?;
        Ok(crate::bench::scaling_markdown(&rows, bandwidth, &observe))
    });
    let scaling = match scaling {
        Ok(s) => s,
        Err(e) => return status.fail(e),
    };
    println!("\n{scaling}");
    if opts.update_readme {
        let text = format!(
            "Measured by `cargo xtask bench --update-readme` ({steps} steps per ring, sample every 10 steps, each row the best of {} rounds that time every engine in turn; portable release build, kernels chosen at run time: this CPU's best is `{}`):\n\n{table}",
            crate::bench::ROUNDS,
            nasch_core::Isa::detect().name()
        );
        let scale = format!(
            "Measured by `cargo xtask bench --update-readme`: NaSch `vmax = 5`, `p = 0.5`, `c = 0.1`, about 5×10^8 car-updates per ring length, one thread, the step alone (no samples, not the initial state), best of 3.\n\n{scaling}"
        );
        let written = update_block(root, "bench", &text)
            .and_then(|_| update_block(root, "bench-scaling", &scale));
        if let Err(e) = written {
            status.fail(e);
        }
    }
}
