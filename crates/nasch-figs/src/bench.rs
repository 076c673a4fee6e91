//! `cargo xtask bench`: engine throughput in car-updates per second.
//!
//! Three cases, on a ring of `L = 10^6` sites with a sample every 10 steps
//! (gap, jam and speed histograms, flux): NaSch `vmax = 5` at `p = 0.5` and at the non-dyadic
//! `p = 0.3` (`c = 0.1`), and `vmax = 1, p = 0.5, c = 0.5`. Each is timed side by side in one run:
//! the engine on the best kernel of this CPU on one thread and on all threads (one ring per
//! thread, as the figure runner uses them), the engine on every other kernel the CPU has, the
//! scalar engine kept as `nasch_core::baseline`, the reference implementation and, for
//! `vmax = 1`, the bit-level engine `nasch_core::multispin`; and in every round a machine
//! control (a ChaCha8 keystream in L1 on one and on all threads), whose speed-up is what this
//! machine gives parallel work at that moment, to read the engine's against. Then the
//! engine over ring lengths `10^3 … 10^8` (from cache to DRAM) beside a STREAM-like copy
//! bandwidth converted to car-updates/s, and the cost of sampling every step.

use nasch_core::{
    baseline, multispin, reference, run, run_on, unit_rng, BrakeMasks, Initial, Isa, Model, Ring,
    RunParams,
};
use nasch_panels::Error;
use rand::RngCore;
use rayon::prelude::*;
use std::time::Instant;

/// One measured case.
#[derive(Clone, Debug)]
pub struct BenchRow {
    /// The case: model, parameters and ring.
    pub case: String,
    /// The engine or control timed.
    pub engine: String,
    /// Threads it ran on.
    pub threads: usize,
    /// Car-updates done.
    pub car_updates: u128,
    /// Seconds they took.
    pub seconds: f64,
}

impl BenchRow {
    /// Car-updates per second.
    pub fn rate(&self) -> f64 {
        self.car_updates as f64 / self.seconds
    }
}

fn params(vmax: u32, p: f64, c: f64, length: u64, steps: u64, stream: u64) -> RunParams {
    RunParams {
        model: Model::Nasch { vmax, p },
        length,
        vehicles: (c * length as f64).round() as u64,
        warmup: 0,
        steps,
        sample_every: 10,
        seed: 2024,
        stream,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

/// The row name of the bit-level `vmax = 1` engine ([`nasch_core::multispin`]), timed in the
/// `vmax = 1` case (same ring, steps and gap samples; its own random draws).
pub const MULTISPIN: &str = "multi-spin (64 sites per word)";

/// The row name of the machine control: [`control`] on one thread and on all threads, timed in
/// every round of every case, so "all threads / 1 thread" of the engine can be read against
/// what this machine gives at that moment for work that shares nothing.
pub const CONTROL: &str = "control (ChaCha8 keystream in L1)";

/// The row name of the brake draw timed alone ([`BrakeMasks::draw_step`], one step's masks for
/// the case's vehicles, `steps` times): the part of a step that depends on `p`.
pub const DRAW: &str = "brake draw alone";

/// Random words per 64 vehicles of the early-stopping draw of a `p` with many binary digits:
/// the expected number of digits until all 64 lanes are decided, `Σ_k P(some lane needs more
/// than k) = Σ_k 1 − (1 − 2^−k)^64` (each digit decides a lane with probability 1/2).
pub fn long_draw_words() -> f64 {
    (0..64).map(|k| 1.0 - (1.0 - 0.5f64.powi(k)).powi(64)).sum()
}

/// Bytes of keystream per thread in one [`control`] run.
const CONTROL_BYTES: u64 = 256 << 20;

/// The machine control: each of `threads` threads fills a 16 KB buffer (in L1) with its own
/// ChaCha8 keystream until it has made [`CONTROL_BYTES`]. Pure arithmetic in vector registers,
/// no memory traffic and nothing shared: its speed-up over one thread is what the machine's
/// cores give (a shared host's other load and a lower clock with every core busy show up here
/// as in the engine).
fn control(threads: usize) {
    (0..threads as u64).into_par_iter().for_each(|t| {
        let mut rng = unit_rng(7, t);
        let mut buf = vec![0u8; 16 << 10];
        for _ in 0..CONTROL_BYTES / buf.len() as u64 {
            rng.fill_bytes(&mut buf);
            std::hint::black_box(&buf);
        }
    });
}

/// The cases timed by [`run_bench`]: `(vmax, p, c)`.
pub const CASES: [(u32, f64, f64); 3] = [(5, 0.5, 0.1), (5, 0.3, 0.1), (1, 0.5, 0.5)];

/// The slow-to-start cases timed by [`run_bench`], each beside NaSch at the same `(vmax, p, c)`
/// from the same start: `(vmax, p, p0, c, start)`. The first two are the runs of
/// `configs/vdr-gaps.toml` and of the jammed branch of `configs/vdr-hysteresis.toml`, the
/// others random starts at a `p` whose own draw is cheap (`p = 0.5`) or long (`p = 0.3`), where
/// the vehicles that can start are many and their correction costs most.
pub const VDR_CASES: [(u32, f64, f64, f64, Initial); 4] = [
    (5, 0.01, 0.5, 0.15, Initial::Megajam),
    (5, 0.015625, 0.75, 0.2, Initial::Megajam),
    (5, 0.5, 0.75, 0.1, Initial::Random),
    (5, 0.3, 0.6, 0.1, Initial::Random),
];

/// A ring with one zone, timed beside the same ring without it.
#[derive(Clone, Copy, Debug)]
pub struct ZoneCase {
    /// The road's largest speed (NaSch).
    pub vmax: u32,
    /// The road's braking probability.
    pub p: f64,
    /// Density.
    pub c: f64,
    /// The zone's own braking probability.
    pub zone_p: Option<f64>,
    /// The zone's own largest speed.
    pub zone_vmax: Option<u32>,
    /// The share of the ring the zone covers.
    pub share: f64,
}

const fn zone_case(p: f64, zone_p: Option<f64>, zone_vmax: Option<u32>, share: f64) -> ZoneCase {
    ZoneCase {
        vmax: 5,
        p,
        c: 0.1,
        zone_p,
        zone_vmax,
        share,
    }
}

/// A slippery zone at a dyadic and at a non-dyadic `p` (its correction draws words for the
/// blocks it holds), a speed limit, and a slippery half of the ring.
pub const ZONE_CASES: [ZoneCase; 4] = [
    zone_case(0.5, Some(0.75), None, 0.1),
    zone_case(0.3, Some(0.6), None, 0.1),
    zone_case(0.5, None, Some(2), 0.1),
    zone_case(0.3, Some(0.6), None, 0.5),
];

/// The row name of the homogeneous ring beside a ring with a zone.
pub const ZONE_BESIDE: &str = "the same ring without the zone";

/// Roads of several lanes `(lanes, rule)` at NaSch `vmax = 5`, `p = 0.5`, `c = 0.1` per lane,
/// every lane change taken (`p_change = 1`), each beside one lane of the same length and
/// density.
pub const LANE_CASES: [(u32, nasch_core::LaneRule); 3] = [
    (2, nasch_core::LaneRule::Symmetric),
    (2, nasch_core::LaneRule::KeepRight),
    (3, nasch_core::LaneRule::Symmetric),
];

/// The row name of one lane beside a road of several lanes.
pub const LANE_BESIDE: &str = "one lane at the same density";

/// Roads with slow vehicles `(lanes, fraction, slow vmax)` at NaSch `vmax = 5`, `p = 0.5`,
/// `c = 0.1` per lane (two lanes: symmetric, `p_change = 1`), each beside the same road
/// without them.
pub const KIND_CASES: [(u32, f64, u32); 2] = [(1, 0.1, 2), (2, 0.1, 2)];

/// The row name of a road without slow vehicles beside one with them.
pub const KIND_BESIDE: &str = "the same road without slow vehicles";

/// The row name of one lane beside an open road of several lanes.
pub const OPEN_LANE_BESIDE: &str = "the open road of one lane";

/// Open-road cases `(vmax, p, alpha, beta)`: the exact solution's maximal-current phase at
/// `vmax = 1`, and `vmax = 5` fed as fast as the entry can. A road of [`OPEN_LENGTH`] sites,
/// warmed up for `2 L` steps from empty, then the bench's steps.
pub const OPEN_CASES: [(u32, f64, f64, f64); 2] = [(1, 0.25, 0.8, 0.8), (5, 0.5, 1.0, 1.0)];

/// The open roads' length: long enough for a bulk, short enough to fill in the warm-up.
pub const OPEN_LENGTH: u64 = 10_000;

/// The row name of the ring beside an open road: same model, at the road's window density.
pub const RING_BESIDE: &str = "ring at the open road's bulk density";

/// The row name of NaSch beside a slow-to-start case: same `(vmax, p, c)`, start and stream.
pub const NASCH_BESIDE: &str = "NaSch at the same p";

fn bad(e: nasch_core::ParamError) -> Error {
    Error::Input(format!("bench: {e}"))
}

/// Seconds for the best of `tries` runs of `f` (the machine is shared; the best is the least
/// disturbed).
fn best_of(tries: usize, mut f: impl FnMut() -> Result<(), Error>) -> Result<f64, Error> {
    let mut best = f64::INFINITY;
    for _ in 0..tries {
        let t = Instant::now();
        f()?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// Rounds over all engines of a case: each engine is timed once per round and keeps its best,
/// so a slow spell of the machine hits every engine alike instead of one row.
pub const ROUNDS: usize = 5;

/// One engine of a case: its row name, threads, car-updates and how to run it.
type Contender<'a> = (String, usize, u128, Box<dyn Fn() -> Result<(), Error> + 'a>);

/// What is timed for one case: the engine on one thread and on all, on every other kernel the
/// machine has, the baseline, the brake-bit draw alone, the memory-bandwidth control, and (for
/// `vmax = 1`) the multi-spin engine.
fn contenders<'a>(
    one: &'a RunParams,
    units: &'a [RunParams],
    (vmax, p): (u32, f64),
    steps: u64,
    threads: usize,
    best: Isa,
) -> Vec<Contender<'a>> {
    let updates = one.car_updates();
    let mut contenders: Vec<Contender> = vec![
        (
            format!("engine ({})", best.name()),
            1,
            updates,
            Box::new(move || run(one).map(|_| ()).map_err(bad)),
        ),
        (
            format!("engine ({})", best.name()),
            threads,
            updates * threads as u128,
            Box::new(move || {
                units
                    .par_iter()
                    .map(|u| run(u).map(|_| ()))
                    .collect::<Result<Vec<()>, _>>()
                    .map(|_| ())
                    .map_err(bad)
            }),
        ),
    ];
    for isa in Isa::available().into_iter().rev().filter(|&i| i != best) {
        contenders.push((
            format!("engine ({})", isa.name()),
            1,
            updates,
            Box::new(move || run_on(one, isa, &mut |_| {}).map(|_| ()).map_err(bad)),
        ));
    }
    contenders.push((
        "baseline".into(),
        1,
        updates,
        Box::new(move || baseline::run(one).map(|_| ()).map_err(bad)),
    ));
    let blocks = (one.vehicles as usize).div_ceil(64);
    contenders.push((
        DRAW.into(),
        1,
        updates,
        Box::new(move || {
            let brake = BrakeMasks::new(p);
            let (mut rng, mut masks) = (unit_rng(2024, 0), Vec::new());
            for _ in 0..steps {
                brake.draw_step(&mut rng, best, &mut masks, blocks);
            }
            std::hint::black_box(&masks);
            Ok(())
        }),
    ));
    for n in [1, threads] {
        contenders.push((
            CONTROL.into(),
            n,
            (CONTROL_BYTES * n as u64) as u128,
            Box::new(move || {
                control(n);
                Ok(())
            }),
        ));
    }
    if vmax == 1 {
        contenders.push((
            MULTISPIN.into(),
            1,
            updates,
            Box::new(move || multispin::run(one).map(|_| ()).map_err(bad)),
        ));
    }
    contenders
}

/// Times `contenders` of `case` in [`ROUNDS`] rounds, each engine once per round, keeping its
/// best: a slow spell of the machine hits every engine alike instead of one row.
fn in_rounds(
    case: &str,
    contenders: Vec<Contender>,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let mut seconds = vec![f64::INFINITY; contenders.len()];
    for round in 1..=ROUNDS {
        progress(&format!("{case}: round {round} of {ROUNDS}"));
        for (t, (_, _, _, f)) in seconds.iter_mut().zip(&contenders) {
            *t = t.min(best_of(1, f)?);
        }
    }
    Ok(contenders
        .into_iter()
        .zip(seconds)
        .map(|((engine, threads, car_updates, _), seconds)| BenchRow {
            case: case.to_string(),
            engine,
            threads,
            car_updates,
            seconds,
        })
        .collect())
}

/// Runs the benchmark; `steps` per ring for the engines (the reference does `steps / 20`).
/// `progress` hears what is being timed.
pub fn run_bench(
    length: u64,
    steps: u64,
    threads: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let best = Isa::detect();
    let mut rows = Vec::new();
    for (vmax, p, c) in CASES {
        let case = format!("NaSch vmax = {vmax}, p = {p}, c = {c}, L = {length}");
        let one = params(vmax, p, c, length, steps, 0);
        let units: Vec<RunParams> = (0..threads as u64)
            .map(|s| params(vmax, p, c, length, steps, s))
            .collect();
        // Untimed warm-up of caches and page tables.
        run(&params(vmax, p, c, length, 20, 99)).map_err(bad)?;
        let contenders = contenders(&one, &units, (vmax, p), steps, threads, best);
        rows.extend(in_rounds(&case, contenders, progress)?);
        let rp = params(vmax, p, c, length, (steps / 20).max(10), 0);
        progress(&format!("{case}: reference"));
        let seconds = best_of(1, || reference::run(&rp).map(|_| ()).map_err(bad))?;
        rows.push(BenchRow {
            case: case.clone(),
            engine: "reference".into(),
            threads: 1,
            car_updates: rp.car_updates(),
            seconds,
        });
    }
    rows.extend(vdr_rows(length, steps, threads, best, progress)?);
    rows.extend(zone_rows(length, steps, threads, best, progress)?);
    rows.extend(lane_rows(length, steps, threads, best, progress)?);
    rows.extend(open_rows(steps, threads, best, progress)?);
    rows.extend(open_lane_rows(steps, threads, best, progress)?);
    Ok(rows)
}

/// `count` lanes under `rule`, every change taken (`p_change = 1`).
fn lanes_of(count: u32, rule: nasch_core::LaneRule) -> nasch_core::Lanes {
    nasch_core::Lanes {
        count,
        change: nasch_core::LaneChange {
            p_change: 1.0,
            rule,
            ..nasch_core::LaneChange::NONE
        },
    }
}

/// An open road of two lanes (vmax 5, p 0.5, fed as fast as its entries can, symmetric lane
/// change) on one thread and on all, beside the same open road of one lane: both counted by
/// the engine, their vehicles coming and going.
fn open_lane_rows(
    steps: u64,
    threads: usize,
    best: Isa,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let (length, vmax, p) = (OPEN_LENGTH, 5, 0.5);
    let case = format!("open road vmax = {vmax}, p = {p}, α = 1, β = 1, 2 lanes (symmetric, p_change = 1), L = {length}");
    let road = |stream, count| RunParams {
        lanes: lanes_of(count, nasch_core::LaneRule::Symmetric),
        ..open_road((vmax, p), (1.0, 1.0), steps, stream)
    };
    let counted = |r: &RunParams| -> Result<u128, Error> {
        let got = run(r).map_err(bad)?;
        Ok(got.open.as_ref().map_or(0, |o| o.car_updates))
    };
    let (one, lone) = (road(0, 2), road(0, 1));
    let units: Vec<RunParams> = (0..threads as u64).map(|s| road(s, 2)).collect();
    let all = units.iter().map(counted).sum::<Result<u128, Error>>()?;
    let mut contenders = Vec::from(engine_pair(best, &one, &units, (counted(&one)?, all)));
    contenders.push((
        format!("{OPEN_LANE_BESIDE} ({})", best.name()),
        1,
        counted(&lone)?,
        Box::new(|| run(&lone).map(|_| ()).map_err(bad)),
    ));
    in_rounds(&case, contenders, progress)
}

/// An open road of [`OPEN_LENGTH`] sites with entry `alpha` and exit `beta`, its bulk window
/// the middle half, warmed up for `2 L` steps from empty.
fn open_road(
    (vmax, p): (u32, f64),
    (alpha, beta): (f64, f64),
    steps: u64,
    stream: u64,
) -> RunParams {
    let length = OPEN_LENGTH;
    let (first_site, sites) = nasch_core::open::OpenBoundary::middle_half(length);
    RunParams {
        vehicles: 0,
        warmup: 2 * length,
        boundary: nasch_core::Boundary::Open(nasch_core::open::OpenBoundary {
            alpha,
            beta,
            first_site,
            sites,
        }),
        ..params(vmax, p, 0.5, length, steps, stream)
    }
}

/// [`OPEN_CASES`]: the open road on one thread and on all, and a ring of the same length at
/// the road's measured bulk density on one thread, in rounds. An open road's car-updates are
/// the engine's own count (its vehicles come and go).
fn open_rows(
    steps: u64,
    threads: usize,
    best: Isa,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let mut rows = Vec::new();
    let length = OPEN_LENGTH;
    for (vmax, p, alpha, beta) in OPEN_CASES {
        let case =
            format!("open road vmax = {vmax}, p = {p}, α = {alpha}, β = {beta}, L = {length}");
        let sites = nasch_core::open::OpenBoundary::middle_half(length).1;
        let road = |stream| open_road((vmax, p), (alpha, beta), steps, stream);
        let one = road(0);
        let units: Vec<RunParams> = (0..threads as u64).map(road).collect();
        // One untimed run for the engine's count of car-updates and the bulk density.
        let r = run(&one).map_err(bad)?;
        let counted = |r: &nasch_core::RunResult| r.open.as_ref().map_or(0, |o| o.car_updates);
        let updates = counted(&r);
        let density = r.open.as_ref().map_or(0.5, |o| {
            o.window_vehicles as f64 / (sites as f64 * r.samples as f64)
        });
        let ring = RunParams {
            warmup: 2 * length,
            ..params(vmax, p, density, length, steps, 0)
        };
        let all: u128 = units
            .iter()
            .map(|u| run(u).map(|r| counted(&r)).unwrap_or(0))
            .sum();
        let mut contenders = Vec::from(engine_pair(best, &one, &units, (updates, all)));
        contenders.push((
            format!("{RING_BESIDE} c = {density:.3} ({})", best.name()),
            1,
            ring.car_updates(),
            Box::new(|| run(&ring).map(|_| ()).map_err(bad)),
        ));
        rows.extend(in_rounds(&case, contenders, progress)?);
    }
    Ok(rows)
}

/// The engine on one thread (`one`) and on all (`units`, one ring per thread, as the figure
/// runner uses them), with the car-updates of each.
fn engine_pair<'a>(
    best: Isa,
    one: &'a RunParams,
    units: &'a [RunParams],
    (updates_one, updates_all): (u128, u128),
) -> [Contender<'a>; 2] {
    [
        (
            format!("engine ({})", best.name()),
            1,
            updates_one,
            Box::new(move || run(one).map(|_| ()).map_err(bad)),
        ),
        (
            format!("engine ({})", best.name()),
            units.len(),
            updates_all,
            Box::new(move || {
                units
                    .par_iter()
                    .try_for_each(|u| run(u).map(|_| ()))
                    .map_err(bad)
            }),
        ),
    ]
}

/// [`VDR_CASES`]: the slow-to-start engine on one thread and on all, and NaSch at the same
/// `(vmax, p, c)` and start on one thread, in rounds as [`run_bench`] times its cases.
fn vdr_rows(
    length: u64,
    steps: u64,
    threads: usize,
    best: Isa,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let mut rows = Vec::new();
    for (vmax, p, p0, c, initial) in VDR_CASES {
        let start = format!("{initial:?}").to_lowercase();
        let case =
            format!("VDR vmax = {vmax}, p = {p}, p0 = {p0}, c = {c}, {start} start, L = {length}");
        let with = |model, stream| RunParams {
            model,
            initial,
            ..params(vmax, p, c, length, steps, stream)
        };
        let vdr = Model::Vdr { vmax, p, p0 };
        let units: Vec<RunParams> = (0..threads as u64).map(|s| with(vdr, s)).collect();
        let nasch = with(Model::Nasch { vmax, p }, 0);
        rows.extend(beside(&case, best, &units, NASCH_BESIDE, &nasch, progress)?);
    }
    Ok(rows)
}

/// [`ZONE_CASES`]: a ring with one zone on one thread and on all, and the same ring without
/// it on one thread, in rounds.
fn zone_rows(
    length: u64,
    steps: u64,
    threads: usize,
    best: Isa,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let mut rows = Vec::new();
    for ZoneCase {
        vmax,
        p,
        c,
        zone_p,
        zone_vmax,
        share,
    } in ZONE_CASES
    {
        let sites = ((length as f64 * share) as u64).max(1);
        let zone = nasch_core::Zone {
            first_site: length / 2,
            sites,
            p: zone_p,
            vmax: zone_vmax,
        };
        let what = match (zone_p, zone_vmax) {
            (Some(zp), _) => format!("p = {zp}"),
            (None, Some(zv)) => format!("vmax = {zv}"),
            (None, None) => "no change".into(),
        };
        let case = format!(
            "NaSch vmax = {vmax}, p = {p}, c = {c}, zone of {sites} sites at {what}, L = {length}"
        );
        let units: Vec<RunParams> = (0..threads as u64)
            .map(|s| RunParams {
                zones: vec![zone],
                observe: Default::default(),
                ..params(vmax, p, c, length, steps, s)
            })
            .collect();
        let plain = params(vmax, p, c, length, steps, 0);
        rows.extend(beside(&case, best, &units, ZONE_BESIDE, &plain, progress)?);
    }
    Ok(rows)
}

/// [`LANE_CASES`]: a road of `K` lanes of `length` sites on one thread and on all, and one
/// lane at the same density on one thread; [`KIND_CASES`]: a road with slow vehicles on one
/// thread and on all, and the same road without them on one thread; each in rounds.
fn lane_rows(
    length: u64,
    steps: u64,
    threads: usize,
    best: Isa,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let (vmax, p, c) = (5, 0.5, 0.1);
    let road = |count: u32, rule, stream| {
        let one = params(vmax, p, c, length, steps, stream);
        RunParams {
            vehicles: one.vehicles * count as u64,
            lanes: lanes_of(count, rule),
            ..one
        }
    };
    let mut rows = Vec::new();
    for (count, rule) in LANE_CASES {
        let name = match rule {
            nasch_core::LaneRule::Symmetric => "symmetric",
            nasch_core::LaneRule::KeepRight => "keep-right",
        };
        let case = format!(
            "NaSch vmax = {vmax}, p = {p}, c = {c}, {count} lanes ({name}, p_change = 1), L = {length}"
        );
        let units: Vec<RunParams> = (0..threads as u64).map(|s| road(count, rule, s)).collect();
        let plain = params(vmax, p, c, length, steps, 0);
        rows.extend(beside(&case, best, &units, LANE_BESIDE, &plain, progress)?);
    }
    for (count, fraction, slow_vmax) in KIND_CASES {
        let case = format!(
            "NaSch vmax = {vmax}, p = {p}, c = {c}, {count} lane(s), slow fraction {fraction} (vmax {slow_vmax}), L = {length}"
        );
        let symmetric = nasch_core::LaneRule::Symmetric;
        let slow = Some(nasch_core::SlowVehicles {
            fraction,
            vmax: slow_vmax,
            p: None,
        });
        let units: Vec<RunParams> = (0..threads as u64)
            .map(|s| RunParams {
                slow_vehicles: slow,
                ..road(count, symmetric, s)
            })
            .collect();
        let plain = road(count, symmetric, 0);
        rows.extend(beside(&case, best, &units, KIND_BESIDE, &plain, progress)?);
    }
    Ok(rows)
}

/// The engine on `units` (the first on one thread, all on all threads) and, on one thread,
/// the run `other` it is read against (`name`), in rounds.
fn beside(
    case: &str,
    best: Isa,
    units: &[RunParams],
    name: &str,
    other: &RunParams,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<BenchRow>, Error> {
    let one = &units[0];
    let updates = one.car_updates();
    let all = updates * units.len() as u128;
    let mut contenders = Vec::from(engine_pair(best, one, units, (updates, all)));
    contenders.push((
        format!("{name} ({})", best.name()),
        1,
        other.car_updates(),
        Box::new(|| run(other).map(|_| ()).map_err(bad)),
    ));
    in_rounds(case, contenders, progress)
}

/// The rate of `engine` on `case`, on one thread or on all.
fn rate_of(rows: &[BenchRow], case: &str, engine: &str, one_thread: bool) -> Option<f64> {
    rows.iter()
        .find(|r| r.case == case && r.engine == engine && (r.threads == 1) == one_thread)
        .map(|r| r.rate())
}

/// Cases timed beside a plainer road: which cases, the row beside them, and the summary line
/// from the case's and that row's one-thread rates and the case's all-threads ratio.
struct Beside {
    is: fn(&str) -> bool,
    row: &'static str,
    say: fn(&str, f64, f64, &str) -> String,
}

const BESIDES: [Beside; 5] = [
    Beside {
        is: |c| c.starts_with("VDR"),
        row: NASCH_BESIDE,
        say: |case, v, n, all| {
            format!(
                "\n{case}: time per car-update against NaSch at the same `p`, `c` and start, one thread: {:.2}×; all threads / 1 thread: {all}.\n",
                n / v
            )
        },
    },
    Beside {
        is: |c| c.contains("zone of"),
        row: ZONE_BESIDE,
        say: |case, z, h, all| {
            format!(
                "\n{case}: car-updates/s against the ring without the zone, one thread: {:.2}; all threads / 1 thread: {all}.\n",
                z / h
            )
        },
    },
    Beside {
        is: |c| c.contains("slow fraction"),
        row: KIND_BESIDE,
        say: |case, z, h, all| {
            format!(
                "\n{case}: {z:.3e} car-updates/s on one thread, {:.2} of the same road's without slow vehicles; all threads / 1 thread: {all}.\n",
                z / h
            )
        },
    },
    Beside {
        is: |c| c.starts_with("open road") && c.contains(" lanes ("),
        row: OPEN_LANE_BESIDE,
        say: |case, z, h, all| {
            format!(
                "\n{case}: {z:.3e} car-updates/s on one thread, {:.2} of the open road of one lane's; all threads / 1 thread: {all}.\n",
                z / h
            )
        },
    },
    Beside {
        is: |c| c.contains(" lanes (") && !c.starts_with("open road"),
        row: LANE_BESIDE,
        say: |case, z, h, all| {
            format!(
                "\n{case}: {z:.3e} car-updates/s on one thread, {:.2} of one lane's; all threads / 1 thread: {all}.\n",
                z / h
            )
        },
    },
];

/// The speed-ups that say how the engine does, from the rows of one [`run_bench`]: per case
/// the engine over the baseline and all threads over one, then the non-dyadic case's time per
/// car-update over the dyadic one's.
pub fn summary_markdown(rows: &[BenchRow]) -> String {
    let find = |case: &str, engine: &str, one_thread: bool| rate_of(rows, case, engine, one_thread);
    let best = format!("engine ({})", Isa::detect().name());
    let mut cases: Vec<&str> = Vec::new();
    for r in rows {
        if !cases.contains(&r.case.as_str()) {
            cases.push(&r.case);
        }
    }
    let mut s = String::from(
        "| case | engine / baseline (1 thread) | all threads / 1 thread | control: all threads / 1 thread |\n|---|---|---|---|\n",
    );
    let ratio =
        |case: &str, engine: &str| match (find(case, engine, false), find(case, engine, true)) {
            (Some(all), Some(one)) => format!("{:.2}", all / one),
            _ => "–".into(),
        };
    for case in &cases {
        let (Some(e), Some(b)) = (find(case, &best, true), find(case, "baseline", true)) else {
            continue;
        };
        s += &format!(
            "| {case} | {:.2} | {} | {} |\n",
            e / b,
            ratio(case, &best),
            ratio(case, CONTROL)
        );
    }
    if let (Some(d), Some(n)) = (cases.first(), cases.get(1)) {
        s += &non_dyadic(rows, d, n, &best);
    }
    for b in &BESIDES {
        let plain = format!("{} ({})", b.row, Isa::detect().name());
        for case in cases.iter().filter(|c| (b.is)(c)) {
            if let (Some(x), Some(y)) = (find(case, &best, true), find(case, &plain, true)) {
                s += &(b.say)(case, x, y, &ratio(case, &best));
            }
        }
    }
    for case in &cases {
        if let (Some(m), Some(e)) = (find(case, MULTISPIN, true), find(case, &best, true)) {
            let c = rows
                .iter()
                .find(|r| r.case == *case && r.engine == MULTISPIN)
                .and_then(|r| r.case.split("c = ").nth(1))
                .and_then(|t| t.split(',').next())
                .and_then(|t| t.parse::<f64>().ok())
                .unwrap_or(1.0);
            s += &format!(
                "\nMulti-spin `vmax = 1` ({case}): {m:.3e} car-updates/s = {:.3e} site-updates/s, {:.2}× the engine on one thread.\n",
                m / c,
                m / e
            );
        }
    }
    s
}

/// The non-dyadic case `n` against the dyadic one `d`: time per car-update, and what the brake
/// draw alone costs in each.
fn non_dyadic(rows: &[BenchRow], d: &str, n: &str, best: &str) -> String {
    let find = |case: &str, engine: &str, one_thread: bool| rate_of(rows, case, engine, one_thread);
    let mut s = String::new();
    for engine in [best, "baseline"] {
        if let (Some(rd), Some(rn)) = (find(d, engine, true), find(n, engine, true)) {
            s += &format!(
                "\nNon-dyadic `p = 0.3` against `p = 0.5` (`vmax = 5`), time per car-update, {engine}: {:.2}×",
                rd / rn
            );
        }
    }
    s.push('\n');
    // Why the non-dyadic case costs what it does: the draw is the only part of a step that
    // depends on p (time per 64 vehicles: 64 / rate).
    let per64 = |r: f64| 64.0 / r * 1e9;
    if let (Some(e), Some(dd), Some(dn)) = (
        find(d, best, true),
        find(d, DRAW, true),
        find(n, DRAW, true),
    ) {
        let (e, dd, dn) = (per64(e), per64(dd), per64(dn));
        let words = long_draw_words();
        s += &format!(
            "\nThe brake draw alone (`BrakeMasks::draw_step`, time per 64 vehicles): {dd:.1} ns at `p = 0.5` (one random word), {dn:.1} ns at `p = 0.3` ({words:.2} words on average); the engine's whole step with its samples at `p = 0.5`: {e:.1} ns. Drawn apart from the update, `p = 0.3` would take {:.2}× as long (the engine decides the next step's masks inside the update, hence the ratio above); with its words costing what the dyadic one does and the deciding hidden entirely, {:.2}×: the floor this draw sets.\n",
            (e + dn - dd) / e,
            (e + (words - 1.0) * dd) / e
        );
    }
    s
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| case | engine | threads | car-updates | seconds | car-updates / s |\n|---|---|---|---|---|---|\n",
    );
    for r in rows.iter().filter(|r| r.engine != CONTROL) {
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

/// Bytes the engine moves per car-update once the ring is out of cache: its one pass per step
/// reads a vehicle's gap (4 B) and speed (1 B) and writes both back (5 B); the second look at
/// the gaps, for step 4, finds them in the L1 cache.
pub const BYTES_PER_CAR_UPDATE: f64 = 10.0;

/// One row of the scaling table: the engine on one thread at ring length `length`.
#[derive(Clone, Debug)]
pub struct ScaleRow {
    /// Ring length.
    pub length: u64,
    /// Bytes of ring state (5 per vehicle).
    pub ring_bytes: u64,
    /// Its timing.
    pub row: BenchRow,
}

/// The engine's step on one thread for ring lengths `10^3 … 10^max_exp` at `vmax = 5, p = 0.5,
/// c = 0.1`, each with about `car_updates` car-updates, from in-cache to DRAM-sized rings: steps
/// only (no samples, not the initial state), best of 3.
pub fn run_scaling(max_exp: u32, car_updates: u64) -> Result<Vec<ScaleRow>, Error> {
    let isa = Isa::detect();
    let brake = BrakeMasks::new(0.5);
    let mut out = Vec::new();
    for e in 3..=max_exp {
        let length = 10u64.pow(e);
        let vehicles = length / 10;
        let steps = (car_updates / vehicles).max(10);
        let mut rng = unit_rng(2024, 0);
        let mut ring = Ring::random(length, vehicles, &mut rng);
        let mut masks = Vec::new();
        for _ in 0..10 {
            ring.step_nasch_on(isa, 5, &brake, &mut rng, &mut masks);
        }
        let seconds = best_of(3, || {
            for _ in 0..steps {
                ring.step_nasch_on(isa, 5, &brake, &mut rng, &mut masks);
            }
            Ok(())
        })?;
        out.push(ScaleRow {
            length,
            ring_bytes: 5 * vehicles,
            row: BenchRow {
                case: format!("L = 10^{e}"),
                engine: format!("engine ({})", isa.name()),
                threads: 1,
                car_updates: (vehicles * steps) as u128,
                seconds,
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

/// The cost of observing: the `L = 10^6` case with a sample every step and every 10 steps, best
/// of 3.
pub fn observation_cost(steps: u64) -> Result<Vec<BenchRow>, Error> {
    [1u64, 10]
        .iter()
        .map(|&every| {
            let p = RunParams {
                sample_every: every,
                ..params(5, 0.5, 0.1, 1_000_000, steps, 0)
            };
            let seconds = best_of(3, || run(&p).map(|_| ()).map_err(bad))?;
            Ok(BenchRow {
                case: format!("sample every {every} step(s)"),
                engine: "engine".into(),
                threads: 1,
                car_updates: p.car_updates(),
                seconds,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn row(case: &str, engine: &str, threads: usize, seconds: f64) -> BenchRow {
        BenchRow {
            case: case.into(),
            engine: engine.into(),
            threads,
            car_updates: 1000 * threads as u128,
            seconds,
        }
    }

    #[test]
    fn summary_reads_the_engine_against_the_baseline_and_the_control() {
        let best = format!("engine ({})", Isa::detect().name());
        let (a, b) = ("NaSch p = 0.5", "NaSch p = 0.3");
        let rows = vec![
            row(a, &best, 1, 1.0),
            row(a, &best, 2, 1.25),
            row(a, "baseline", 1, 3.0),
            row(a, CONTROL, 1, 1.0),
            row(a, CONTROL, 2, 1.05),
            row(b, &best, 1, 2.0),
            row(b, "baseline", 1, 4.0),
        ];
        let s = summary_markdown(&rows);
        // p = 0.5: 3.00x the baseline, 2 threads 1.60x, the control 1.90x.
        assert!(s.contains("| NaSch p = 0.5 | 3.00 | 1.60 | 1.90 |"), "{s}");
        // No multi-thread rows for p = 0.3: dashes, not a made-up ratio.
        assert!(s.contains("| NaSch p = 0.3 | 2.00 | – | – |"), "{s}");
        assert!(s.contains("time per car-update, baseline: 1.33×"), "{s}");
        // The control's bytes are not car-updates: it stays out of the engine table.
        assert!(!markdown(&rows).contains(CONTROL));
    }
}
