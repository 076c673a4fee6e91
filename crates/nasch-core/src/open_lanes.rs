//! Open roads of several lanes: each lane an [`OpenRoad`] with its own entry and exit
//! ([`crate::open`] has the boundary rules), the lane-change sub-step of [`crate::lanes`] on
//! the vehicles' sites before the lanes' forward steps.
//!
//! **What the lane change sees at the ends.** A vehicle with no vehicle ahead in its lane has
//! an unbounded gap (the road goes on past the exit; whether it may leave is decided in the
//! forward sub-step, by `β`), and so has a target site with none ahead; a target site with no
//! vehicle behind it meets any `look_back` (vehicles enter at site 1 only after the move).
//! Without passing on the right, a vehicle with no vehicle of the lane to its left at or
//! after its site keeps its own gap; with one, the front vehicle leaves through an open exit
//! only if its speed slowed to that gap carries it past site `L`.
//!
//! **Random words.** Lane `k` draws from the unit's stream at word `k · 2^64`
//! ([`crate::lanes::lane_rng`]) what a road of one lane draws from word 0 each step (the exit
//! and entry words, then its brake words, vehicle `n` the `n`-th from its exit); the lane
//! changes draw one `p_change` bit per vehicle with a target from word `15 · 2^64`, in lane
//! order and within a lane front first. So lane 0 with `p_change = 0` is the road of one lane
//! of the same seed, byte for byte. Steps are counted from 0 at the start of the warm-up.

use crate::lanes::{change_rng, lane_rng, Beside, Decisions, LaneChange, LaneMeasure};
use crate::lanes::{LaneRule, LanesMeasure, Move};
use crate::open::{OpenBoundary, OpenDetectors, OpenMeasure, OpenRoad, OpenSampler, FREE};
use crate::{BrakeMasks, RunParams, RunResult, SlowStart};
use rand_chacha::ChaCha8Rng;

/// An open road of several lanes as it runs.
pub struct OpenLanes {
    lanes: Vec<OpenRoad>,
    rngs: Vec<ChaCha8Rng>,
    change_rng: ChaCha8Rng,
    change: LaneChange,
    vmax: u32,
    decisions: Decisions,
    /// Per lane, the indices of the vehicles leaving it and the arrivals (site, speed).
    leaving: Vec<Vec<usize>>,
    arriving: Vec<Vec<(u32, u8)>>,
    /// Without passing on the right: the gaps a lane's vehicles may read (scratch).
    caps: Vec<u64>,
    /// Changes out of each lane in the last step.
    out: Vec<u64>,
    t: u64,
}

/// Where `site` stands among the vehicles at `x` (front first).
fn beside(x: &[u32], site: u32) -> Beside {
    let i = x.partition_point(|&s| s > site);
    if x.get(i) == Some(&site) {
        return Beside::OCCUPIED;
    }
    Beside {
        occupied: false,
        ahead: if i == 0 {
            FREE
        } else {
            (x[i - 1] - site - 1) as u64
        },
        behind: x.get(i).map_or(FREE, |&b| (site - b - 1) as u64),
    }
}

impl OpenLanes {
    /// The empty road of `params` (an open road of `lanes.count` lanes).
    pub fn new(params: &RunParams) -> OpenLanes {
        let k = params.lanes.count as usize;
        let vmax = params.model.vmax();
        OpenLanes {
            lanes: (0..k).map(|_| OpenRoad::new(params.length, vmax)).collect(),
            rngs: (0..k as u32)
                .map(|j| lane_rng(params.seed, params.stream, j))
                .collect(),
            change_rng: change_rng(params.seed, params.stream),
            change: params.lanes.change,
            vmax,
            decisions: Decisions::new(params.lanes.change.p_change),
            leaving: vec![Vec::new(); k],
            arriving: vec![Vec::new(); k],
            caps: Vec::new(),
            out: vec![0; k],
            t: 0,
        }
    }

    /// The lanes, lane 0 the right-hand one.
    pub fn lanes(&self) -> &[OpenRoad] {
        &self.lanes
    }

    /// The lane-change sub-step; the changes out of each lane into `self.out`.
    fn change_lanes(&mut self) {
        self.out.iter_mut().for_each(|o| *o = 0);
        let k_lanes = self.lanes.len();
        if self.change.p_change == 0.0 || k_lanes < 2 {
            return;
        }
        let (lanes, change, vmax, t) = (&self.lanes, &self.change, self.vmax, self.t);
        let keep_right = change.rule == LaneRule::KeepRight;
        let wanted = &mut self.decisions.wanted;
        wanted.clear();
        for (k, lane) in lanes.iter().enumerate() {
            let (x, v) = (lane.positions(), lane.speeds());
            for i in 0..x.len() {
                let l = (v[i] as u64 + 1).min(vmax as u64);
                let gap = if i == 0 {
                    FREE
                } else {
                    (x[i - 1] - x[i] - 1) as u64
                };
                let short = gap < l;
                let may_want = short || (keep_right && k > 0);
                if !may_want {
                    continue;
                }
                let safe = |j: usize| change.safe(beside(lanes[j].positions(), x[i]), l, vmax);
                if let Some(to) = change.target((t, k, k_lanes), short, safe) {
                    wanted.push(Move {
                        from: k,
                        vehicle: i,
                        to,
                        site: x[i] as u64,
                    });
                }
            }
        }
        self.decisions.settle(t, &mut self.change_rng);
        if self.decisions.wanted.is_empty() {
            return;
        }
        self.leaving.iter_mut().for_each(Vec::clear);
        self.arriving.iter_mut().for_each(Vec::clear);
        // `wanted` is in lane order and within a lane front first: the leavers come sorted.
        for m in &self.decisions.wanted {
            self.out[m.from] += 1;
            self.leaving[m.from].push(m.vehicle);
            let speed = self.lanes[m.from].speeds()[m.vehicle];
            self.arriving[m.to].push((m.site as u32, speed));
        }
        for (j, lane) in self.lanes.iter_mut().enumerate() {
            if !self.leaving[j].is_empty() || !self.arriving[j].is_empty() {
                lane.exchange(&self.leaving[j], &mut self.arriving[j]);
            }
        }
    }

    /// The forward sub-step of every lane, from the right-hand one on (so that without passing
    /// on the right each lane reads its left neighbour before it moved); `crossed(k, a, b)` for
    /// every vehicle of lane `k` that moved from site `a` to `b`. `left[k]`: whether a vehicle
    /// left lane `k`.
    fn forward(
        &mut self,
        slow: &SlowStart,
        ends: (&BrakeMasks, &BrakeMasks),
        left: &mut [bool],
        crossed: &mut dyn FnMut(usize, u64, u64),
    ) {
        for k in 0..self.lanes.len() {
            let (here, beyond) = self.lanes.split_at_mut(k + 1);
            let lane = &mut here[k];
            let caps = match beyond.first() {
                Some(to_the_left) if !self.change.pass_on_right => {
                    caps_behind(lane.positions(), to_the_left, &mut self.caps);
                    Some(&self.caps[..])
                }
                _ => None,
            };
            let rng = &mut self.rngs[k];
            left[k] = lane.step_capped(slow, ends, caps, rng, |a, b| crossed(k, a, b));
        }
        self.t += 1;
    }
}

/// No passing on the right: for each vehicle at `x` (front first) the gap it may read, `y −
/// x − 1 + w` (at least 0) for the first vehicle of `left` at or after its site, at `y` with
/// speed `w` ([`FREE`] without one), into `caps`.
fn caps_behind(x: &[u32], left: &OpenRoad, caps: &mut Vec<u64>) {
    let (y, w) = (left.positions(), left.speeds());
    caps.clear();
    caps.extend(x.iter().map(|&s| {
        // Front first: the vehicles `..i` of `left` are at or after `s`, the nearest is `i − 1`.
        match y.partition_point(|&u| u >= s) {
            0 => FREE,
            i => (y[i - 1] as u64 - s as u64 + w[i - 1] as u64).saturating_sub(1),
        }
    }));
}

/// Steps the open road of several lanes of `params` `steps` times from empty, showing `each`
/// the lanes after every step: the engine's trajectory, for the lockstep test against
/// [`crate::reference::ReferenceOpenLanes`].
pub fn trace(params: &RunParams, steps: u64, each: &mut dyn FnMut(&[OpenRoad])) {
    let (crate::Boundary::Open(b), crate::Update::Parallel { p, p0, .. }) =
        (params.boundary, params.model.update())
    else {
        return;
    };
    let slow = SlowStart::new(p, p0);
    let (exit, entry) = (BrakeMasks::new(b.beta), BrakeMasks::new(b.alpha));
    let mut road = OpenLanes::new(params);
    let mut left = vec![false; road.lanes.len()];
    for _ in 0..steps {
        road.change_lanes();
        road.forward(&slow, (&exit, &entry), &mut left, &mut |_, _, _| {});
        each(&road.lanes);
    }
}

/// A run of an open road of several lanes from empty (as [`crate::open`]'s run, lane by lane).
pub(crate) fn run(
    params: &RunParams,
    b: &OpenBoundary,
    slow: SlowStart,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Option<RunResult> {
    let k = params.lanes.count as usize;
    let (exit, entry) = (BrakeMasks::new(b.beta), BrakeMasks::new(b.alpha));
    let mut road = OpenLanes::new(params);
    let half = params.steps / params.sample_every / 2;
    let mut samplers: Vec<OpenSampler> = (0..k)
        .map(|_| OpenSampler::new(params.length, b, half, params.steps))
        .collect();
    let mut detectors: Vec<OpenDetectors> = match params.detectors {
        Some(n) => (0..k).map(|_| OpenDetectors::new(b, n)).collect(),
        None => Vec::new(),
    };
    let mut measure = LanesMeasure {
        steps: params.steps,
        lanes: vec![LaneMeasure::default(); k],
        open: true,
        ..LanesMeasure::default()
    };
    let mut report = crate::progress::Reporter::new(params.length * k as u64);
    let (mut car_updates, mut left) = (0u128, vec![false; k]);
    for t in 0..params.warmup + params.steps {
        let measuring = t >= params.warmup;
        let tm = t.wrapping_sub(params.warmup);
        for (m, lane) in measure.lanes.iter_mut().zip(&road.lanes) {
            let n = lane.positions().len() as u128;
            car_updates += n;
            m.vehicle_steps += if measuring { n } else { 0 };
        }
        road.change_lanes();
        match detectors.is_empty() || !measuring {
            true => road.forward(&slow, (&exit, &entry), &mut left, &mut |_, _, _| {}),
            false => road.forward(&slow, (&exit, &entry), &mut left, &mut |j, a, c| {
                detectors[j].crossed(a, c, tm)
            }),
        }
        if !measuring {
            continue_or_stop(&mut report, progress)?;
            continue;
        }
        for (j, s) in samplers.iter_mut().enumerate() {
            let m = &mut measure.lanes[j];
            m.changes_out += road.out[j];
            measure.changes += road.out[j];
            m.exits += left[j] as u64;
            s.measure.exits += left[j] as u64;
            if tm < params.steps / 2 {
                s.measure.exits_first_half += left[j] as u64;
            }
            if (tm + 1).is_multiple_of(params.sample_every) {
                s.sample(&road.lanes[j]);
            }
        }
        continue_or_stop(&mut report, progress)?;
    }
    report.finish(progress);
    Some(total(
        params,
        samplers,
        detectors,
        measure,
        car_updates,
        slow,
    ))
}

/// `None` if `progress` stopped the run.
fn continue_or_stop(
    report: &mut crate::progress::Reporter,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Option<()> {
    report.step(progress).then_some(())
}

/// The road's result: the lanes' counts added, each lane's kept in [`RunResult::lanes`], the
/// lanes' profiles summed site by site.
fn total(
    params: &RunParams,
    samplers: Vec<OpenSampler>,
    detectors: Vec<OpenDetectors>,
    mut measure: LanesMeasure,
    car_updates: u128,
    slow: SlowStart,
) -> RunResult {
    let l = params.length as usize;
    let mut open = OpenMeasure {
        steps: params.steps,
        occupied: vec![0; l],
        speed_sum: vec![0; l],
        car_updates,
        ..OpenMeasure::default()
    };
    let length = params.length * params.lanes.count as u64;
    let samples = samplers.first().map_or(0, |s| s.samples);
    let mut r = RunResult::empty(length, 0, samples, slow.effective_p());
    let mut detectors = detectors.into_iter();
    for (s, m) in samplers.into_iter().zip(&mut measure.lanes) {
        r.gap.merge(&s.gap);
        r.jam.merge(&s.jam);
        r.speed.merge(&s.speed);
        r.displacement += s.displacement;
        r.jammed += s.jammed;
        r.displacement_first_half += s.displacement_first_half;
        open.exits += s.measure.exits;
        open.exits_first_half += s.measure.exits_first_half;
        open.window_vehicles += s.measure.window_vehicles;
        for (site, (&o, &v)) in s
            .measure
            .occupied
            .iter()
            .zip(&s.measure.speed_sum)
            .enumerate()
        {
            open.occupied[site] += o;
            open.speed_sum[site] += v;
        }
        if let Some(d) = detectors.next() {
            r.time_headway.merge(&d.headways);
            m.time_headway = d.headways;
        }
        m.vehicles = s.measure.window_vehicles;
        (m.gap, m.jam, m.speed) = (s.gap, s.jam, s.speed);
        (m.displacement, m.jammed) = (s.displacement, s.jammed);
    }
    r.open = Some(Box::new(open));
    r.lanes = Some(Box::new(measure));
    r
}
