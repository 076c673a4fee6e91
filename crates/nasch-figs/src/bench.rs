//! `cargo xtask bench`: engine throughput in car-updates per second.
//!
//! Two cases from the engine issue, on a ring of `L = 10^6` sites with a sample every 10 steps
//! (gap and jam histograms, flux): NaSch `vmax = 5, p = 0.5, c = 0.1` and `vmax = 1, p = 0.5,
//! c = 0.5`. Each is timed on one thread (one ring), on all threads (one ring per thread, as the
//! figure runner uses them), and for the reference implementation on one thread. Then the
//! engine over ring lengths `10^3 … 10^8` (from cache to DRAM) beside a STREAM-like copy
//! bandwidth converted to car-updates/s, and the cost of sampling every step.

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

/// Bytes the engine moves per car-update once the ring is out of cache: the speed pass reads a
/// gap (4 B) and a speed (1 B) and writes the speed (1 B); the move pass reads two speeds (the
/// second is the neighbour's, already in cache: 1 B) and a gap (4 B) and writes the gap (4 B).
pub const BYTES_PER_CAR_UPDATE: f64 = 15.0;

/// One row of the scaling table: the engine on one thread at ring length `length`.
#[derive(Clone, Debug)]
pub struct ScaleRow {
    pub length: u64,
    /// Bytes of ring state (5 per vehicle).
    pub ring_bytes: u64,
    pub row: BenchRow,
}

/// The engine on one thread for ring lengths `10^3 … 10^max_exp` at `vmax = 5, p = 0.5,
/// c = 0.1`, each with about `car_updates` car-updates, from in-cache to DRAM-sized rings.
pub fn run_scaling(max_exp: u32, car_updates: u64) -> Result<Vec<ScaleRow>, Error> {
    let bad = |e: nasch_core::ParamError| Error::Input(format!("bench: {e}"));
    let mut out = Vec::new();
    for e in 3..=max_exp {
        let length = 10u64.pow(e);
        let vehicles = length / 10;
        let steps = (car_updates / vehicles).max(10);
        let p = params(5, 0.1, length, steps, 0);
        run(&params(5, 0.1, length, 10, 99)).map_err(bad)?;
        let t = Instant::now();
        run(&p).map_err(bad)?;
        out.push(ScaleRow {
            length,
            ring_bytes: 5 * vehicles,
            row: BenchRow {
                case: format!("L = 10^{e}"),
                engine: "engine",
                threads: 1,
                car_updates: p.car_updates(),
                seconds: t.elapsed().as_secs_f64(),
            },
        });
    }
    Ok(out)
}

/// Memory bandwidth in bytes per second, STREAM-copy style: the best of 5 copies of a buffer of
/// `bytes` into another, counting the bytes read and written.
pub fn copy_bandwidth(bytes: usize) -> f64 {
    let n = bytes / 8;
    let src: Vec<u64> = (0..n as u64).collect();
    let mut dst = vec![0u64; n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        dst.copy_from_slice(&src);
        best = best.min(t.elapsed().as_secs_f64());
        std::hint::black_box(&dst);
    }
    2.0 * (n * 8) as f64 / best
}

/// The cost of observing: the `L = 10^6` case with a sample every step and every 10 steps.
pub fn observation_cost(steps: u64) -> Result<Vec<BenchRow>, Error> {
    let bad = |e: nasch_core::ParamError| Error::Input(format!("bench: {e}"));
    [1u64, 10]
        .iter()
        .map(|&every| {
            let p = RunParams {
                sample_every: every,
                ..params(5, 0.1, 1_000_000, steps, 0)
            };
            let t = Instant::now();
            run(&p).map_err(bad)?;
            Ok(BenchRow {
                case: format!("sample every {every} step(s)"),
                engine: "engine",
                threads: 1,
                car_updates: p.car_updates(),
                seconds: t.elapsed().as_secs_f64(),
            })
        })
        .collect()
}

/// The scaling table with the bandwidth limit beside it, as Markdown.
pub fn scaling_markdown(rows: &[ScaleRow], bandwidth: f64, observe: &[BenchRow]) -> String {
    let limit = bandwidth / BYTES_PER_CAR_UPDATE;
    let in_cache = rows.iter().map(|r| r.row.rate()).fold(0.0, f64::max);
    let mut s = String::from(
        "| ring | ring state | car-updates / s (1 thread) | of the in-cache best | of the DRAM limit |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {:.1} MB | {:.3e} | {:.0} % | {:.0} % |\n",
            r.row.case,
            r.ring_bytes as f64 / 1e6,
            r.row.rate(),
            100.0 * r.row.rate() / in_cache,
            100.0 * r.row.rate() / limit
        );
    }
    s += &format!(
        "\nMemory bandwidth (copy of 512 MB, read + write, best of 5): {:.2} GB/s; at {BYTES_PER_CAR_UPDATE} bytes per car-update out of cache that is a limit of {limit:.3e} car-updates/s on one thread.\n",
        bandwidth / 1e9
    );
    s += "\nThe cost of observing (`L = 10^6`, one thread):\n\n| sampling | car-updates / s |\n|---|---|\n";
    for r in observe {
        s += &format!("| {} | {:.3e} |\n", r.case, r.rate());
    }
    s
}
