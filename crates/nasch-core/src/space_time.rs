//! Space–time diagrams: a window of the ring recorded step by step after the warm-up.

use crate::observe::Frame;
use crate::run::initial_ring;
use crate::{unit_rng, Isa, ParamError, Ring, RunParams, SlowStart, Update};
use rand_chacha::ChaCha8Rng;

/// Most cells a space–time window may have (one byte each).
pub const MAX_SPACE_TIME_CELLS: u64 = 1 << 27;

/// A window of the ring over time: `steps` rows of `sites` cells, row `t` the state after
/// measured step `t + 1`, cell `x` the speed of the vehicle on site `first_site + x` (its
/// move in that step) or [`SpaceTime::EMPTY`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpaceTime {
    /// The window's first site.
    pub first_site: u64,
    /// Sites in the window.
    pub sites: u64,
    /// Steps recorded.
    pub steps: u64,
    /// `steps × sites` cells, step by step: a vehicle's speed, or [`SpaceTime::EMPTY`].
    pub cells: Vec<u8>,
}

impl SpaceTime {
    /// An empty site.
    pub const EMPTY: u8 = u8::MAX;

    /// Row `t`.
    pub fn row(&self, t: u64) -> &[u8] {
        let w = self.sites as usize;
        &self.cells[t as usize * w..(t as usize + 1) * w]
    }
}

/// Runs `params`' warm-up, then records sites `first_site .. first_site + sites` for `steps`
/// steps (`params.steps` and the observables are not used). Sites are counted in the frame that
/// puts vehicle 0 at site 0 when the recording starts, as the time-headway detectors do; on a
/// road with zones, from the road's own site 0 (`first_site = 0` is the zones' site 1).
pub fn space_time(
    params: &RunParams,
    first_site: u64,
    sites: u64,
    steps: u64,
) -> Result<SpaceTime, ParamError> {
    check_window(params, first_site, sites, steps, 1)?;
    if params.lanes.count > 1 {
        return Err(ParamError {
            field: "lanes",
            message: "a road of several lanes has one diagram per lane: space_time_lanes".into(),
        });
    }
    if params.slow_vehicles.is_some() {
        return Err(ParamError {
            field: "slow_vehicles",
            message: "a road with slow vehicles is drawn by space_time_lanes".into(),
        });
    }
    let window = (first_site, sites, steps);
    let fixed = crate::zones::change_anything(
        &params.zones,
        params.model.vmax(),
        params.model.p().unwrap_or(0.0),
    );
    Ok(match params.model.update() {
        Update::Parallel { vmax, p, p0 } if fixed => {
            let slow = SlowStart::new(p, p0);
            let mut steps = crate::dynamics::ZonedSteps::new(&params.zones, vmax, p, &slow);
            record(params, window, true, |ring, rng| {
                steps.step(ring, Isa::detect(), rng, false);
                None
            })
        }
        Update::Parallel { vmax, p, p0 } => {
            let slow = SlowStart::new(p, p0);
            let mut masks = Default::default();
            record(params, window, false, |ring, rng| {
                ring.step_vdr_on(Isa::detect(), vmax as u8, &slow, rng, &mut masks);
                None
            })
        }
        Update::RandomSequential => {
            record(params, window, false, |ring, rng| Some(ring.step_asep(rng)))
        }
    })
}

/// The parameters are valid and the window of `sites × steps` cells on each of `lanes` lanes
/// lies on the road and fits in memory.
fn check_window(
    params: &RunParams,
    first_site: u64,
    sites: u64,
    steps: u64,
    lanes: u64,
) -> Result<(), ParamError> {
    params.validate()?;
    let bad = |message: String| ParamError {
        field: "space_time",
        message,
    };
    if sites == 0 || steps == 0 {
        return Err(bad("the window needs at least one site and one step".into()));
    }
    if first_site
        .checked_add(sites)
        .is_none_or(|end| end > params.length)
    {
        return Err(bad(format!(
            "the window (sites {first_site} to {}) is larger than the ring of {} sites",
            first_site as u128 + sites as u128 - 1,
            params.length
        )));
    }
    if sites
        .checked_mul(steps)
        .and_then(|n| n.checked_mul(lanes))
        .is_none_or(|n| n > MAX_SPACE_TIME_CELLS)
    {
        let of_lanes = match lanes {
            1 => String::new(),
            k => format!(" × {k} lanes"),
        };
        return Err(bad(format!(
            "a window of {sites} sites × {steps} steps{of_lanes} takes {} bytes; at most \
             {MAX_SPACE_TIME_CELLS} (one byte per cell)",
            sites as u128 * steps as u128 * lanes as u128
        )));
    }
    Ok(())
}

/// A road of several lanes (`RunParams::lanes`), or one with slow vehicles: after the warm-up,
/// each lane's diagram of
/// sites `first_site .. first_site + sites` for `steps` steps, lane 0 (the right-hand one)
/// first. The lanes lie side by side, so the sites are the road's own (from each lane's
/// `Ring::origin`), the same for every lane; row `t` is the state after measured step `t + 1`.
pub fn space_time_lanes(
    params: &RunParams,
    first_site: u64,
    sites: u64,
    steps: u64,
) -> Result<Vec<SpaceTime>, ParamError> {
    let k = params.lanes.count.max(1);
    check_window(params, first_site, sites, steps, k as u64)?;
    if k == 1 && params.slow_vehicles.is_none() {
        return Ok(vec![space_time(params, first_site, sites, steps)?]);
    }
    let blank = SpaceTime {
        first_site,
        sites,
        steps,
        cells: vec![SpaceTime::EMPTY; (sites * steps) as usize],
    };
    let mut out = vec![blank; k as usize];
    let (w, l) = (sites as usize, params.length);
    let mut t = 0u64;
    crate::road::trace(
        params,
        Isa::detect(),
        params.warmup + steps,
        &mut |lanes, _| {
            if let Some(row) = t.checked_sub(params.warmup) {
                for (lane, d) in lanes.iter().zip(&mut out) {
                    let cells = &mut d.cells[row as usize * w..(row as usize + 1) * w];
                    let mut x = lane.origin();
                    for (&g, &v) in lane.gaps.iter().zip(&lane.speeds) {
                        let site = x % l;
                        if site >= first_site && site < first_site + sites {
                            cells[(site - first_site) as usize] = v;
                        }
                        x += g as u64 + 1;
                    }
                }
            }
            t += 1;
        },
    );
    Ok(out)
}

/// The diagram of `params` stepped by `step`, in the road's own sites if `fixed` (a road
/// with zones), else in vehicle 0's frame.
fn record(
    params: &RunParams,
    (first_site, sites, steps): (u64, u64, u64),
    fixed: bool,
    mut step: impl FnMut(&mut Ring, &mut ChaCha8Rng) -> Option<u64>,
) -> SpaceTime {
    let mut rng = unit_rng(params.seed, params.stream);
    let mut ring = initial_ring(params, &mut rng);
    for _ in 0..params.warmup {
        step(&mut ring, &mut rng);
    }
    let mut cells = vec![SpaceTime::EMPTY; (sites * steps) as usize];
    let mut frame = Frame::default();
    if fixed {
        frame.x0 = ring.origin();
    }
    for row in cells.chunks_exact_mut(sites as usize) {
        frame.before_step(&ring);
        let moved = step(&mut ring, &mut rng)
            .unwrap_or_else(|| ring.speeds.iter().map(|&v| v as u64).sum());
        frame.advance(&ring, moved, params.length);
        let mut x = frame.x0;
        for (&g, &v) in ring.gaps.iter().zip(&ring.speeds) {
            let site = x % params.length;
            if site >= first_site && site < first_site + sites {
                row[(site - first_site) as usize] = v;
            }
            x += g as u64 + 1;
        }
    }
    SpaceTime {
        first_site,
        sites,
        steps,
        cells,
    }
}
