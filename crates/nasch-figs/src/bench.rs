//! `cargo xtask bench`: engine throughput in car-updates per second.
//!
//! Two cases from the engine issue, on a ring of `L = 10^6` sites with a sample every 10 steps
//! (gap and jam histograms, flux): NaSch `vmax = 5, p = 0.5, c = 0.1` and `vmax = 1, p = 0.5,
//! c = 0.5`. Each is timed on one thread (one ring), on all threads (one ring per thread, as the
//! figure runner uses them), and for the reference implementation on one thread.

use crate::Error;
use nasch_core::{reference, run, Model, RunParams};
use rayon::prelude::*;
use std::time::Instant;

/// One measured case.
#[derive(Clone, Debug)]
pub struct BenchRow {
    pub case: String,
    pub engine: &'static str,
    pub threads: usize,
    pub car_updates: u128,
    pub seconds: f64,
}

impl BenchRow {
    pub fn rate(&self) -> f64 {
        self.car_updates as f64 / self.seconds
    }
}

fn params(vmax: u32, c: f64, length: u64, steps: u64, stream: u64) -> RunParams {
    RunParams {
        model: Model::Nasch { vmax, p: 0.5 },
        length,
        vehicles: (c * length as f64).round() as u64,
        warmup: 0,
        steps,
        sample_every: 10,
        seed: 2024,
        stream,
        detectors: None,
    }
}

/// Runs the benchmark; `steps` per ring for the engine (the reference does `steps / 20`).
pub fn run_bench(length: u64, steps: u64, threads: usize) -> Result<Vec<BenchRow>, Error> {
    let bad = |e: nasch_core::ParamError| Error::Input(format!("bench: {e}"));
    let mut rows = Vec::new();
    for (vmax, c) in [(5u32, 0.1), (1, 0.5)] {
        let case = format!("NaSch vmax = {vmax}, p = 0.5, c = {c}, L = {length}");
        let p = params(vmax, c, length, steps, 0);
        // Untimed warm-up of caches and page tables.
        run(&params(vmax, c, length, 20, 99)).map_err(bad)?;
        let t = Instant::now();
        run(&p).map_err(bad)?;
        rows.push(BenchRow {
            case: case.clone(),
            engine: "engine",
            threads: 1,
            car_updates: p.car_updates(),
            seconds: t.elapsed().as_secs_f64(),
        });
        let units: Vec<RunParams> = (0..threads as u64)
            .map(|s| params(vmax, c, length, steps, s))
            .collect();
        let t = Instant::now();
        units
            .par_iter()
            .map(|u| run(u).map(|_| ()))
            .collect::<Result<Vec<()>, _>>()
            .map_err(bad)?;
        rows.push(BenchRow {
            case: case.clone(),
            engine: "engine",
            threads,
            car_updates: units.iter().map(|u| u.car_updates()).sum(),
            seconds: t.elapsed().as_secs_f64(),
        });
        let rp = params(vmax, c, length, (steps / 20).max(10), 0);
        let t = Instant::now();
        reference::run(&rp).map_err(bad)?;
        rows.push(BenchRow {
            case,
            engine: "reference",
            threads: 1,
            car_updates: rp.car_updates(),
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    Ok(rows)
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| case | engine | threads | car-updates | seconds | car-updates / s |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {:.3e} | {:.3} | {:.3e} |\n",
            r.case,
            r.engine,
            r.threads,
            r.car_updates as f64,
            r.seconds,
            r.rate()
        );
    }
    s
}
