//! The engine of a road of several lanes ([`crate::lanes`] has the rules): the lane-change
//! sub-step (candidates, targets, contested sites, the `p_change` draws, the splice of each
//! lane's vehicles) and the forward update of every lane on the single-lane kernels;
//! [`trace`] steps a road for the tests.

use crate::dynamics::ZonedSteps;
use crate::kinds::{self, KindMeasure, SlowRule, SLOW};
use crate::lanes::{change_rng, lane_rng, vehicles_in_lane, Beside, Decisions, LaneChange};
use crate::lanes::{LaneMeasure, LaneRule, LanesMeasure, Move};
use crate::observe::{Accumulator, Detectors};
use crate::progress::Reporter;
use crate::{Histogram, Initial, Isa, Ring, RunParams, RunResult, SlowStart, Update};
use rand_chacha::ChaCha8Rng;

/// A ring of `length` sites with no vehicle on it.
fn empty_lane(length: u64) -> Ring {
    Ring {
        length,
        gaps: Vec::new(),
        speeds: Vec::new(),
        origin: 0,
    }
}

/// Lane `k`'s ring at the start ([`RunParams::initial`], the lane's own share of vehicles).
pub(crate) fn initial_lane(params: &RunParams, k: u32, rng: &mut ChaCha8Rng) -> Ring {
    let n = vehicles_in_lane(params.vehicles, params.lanes.count, k);
    let l = params.length;
    if n == 0 {
        return empty_lane(l);
    }
    match params.initial {
        Initial::Random => Ring::random(l, n, rng),
        Initial::Homogeneous => Ring::homogeneous(l, n, params.model.vmax() as u8),
        Initial::Megajam => Ring::megajam(l, n),
    }
}

/// The lane-change sub-step with its scratch space, kept between steps.
pub(crate) struct Changer {
    change: LaneChange,
    vmax: u32,
    /// The slow vehicles' `vmax`, if there are any.
    slow_vmax: Option<u32>,
    /// Per lane, each vehicle's site relative to the lane's vehicle 0.
    rel: Vec<Vec<u64>>,
    decisions: Decisions,
    /// Per lane, the vehicles that may want to change ([`candidates`]).
    candidates: Vec<Vec<u32>>,
    /// Per lane, the indices of the vehicles leaving it, and the arrivals (site relative to
    /// the lane's vehicle 0, speed, kind).
    leaving: Vec<Vec<usize>>,
    arriving: Vec<Vec<(u64, u8, u8)>>,
    /// A lane after the changes, sites, speeds and kinds ([`splice`]).
    merged: Merged,
    /// With slow vehicles, the changes of each kind in the last sub-step.
    kind_changes: [u64; 2],
}

/// A lane's vehicles as [`splice`] writes them: sites, speeds and (with slow vehicles) kinds.
#[derive(Default)]
struct Merged {
    sites: Vec<u64>,
    speeds: Vec<u8>,
    kinds: Vec<u8>,
}

/// A walk along one lane's vehicles for sites met in increasing order (relative to the lane's
/// vehicle 0, with one wrap past its end): each lookup moves on from the last, so a lane is
/// walked once per sub-step instead of searched per vehicle.
#[derive(Clone, Copy, Debug, Default)]
struct Cursor {
    next: usize,
    last: u64,
}

impl Cursor {
    /// Where `site` stands among the vehicles of `lane`, whose sites relative to its vehicle 0
    /// are `rel`.
    fn beside(&mut self, lane: &Ring, rel: &[u64], site: u64) -> Beside {
        let l = lane.length;
        let n = rel.len();
        if n == 0 {
            return Beside {
                occupied: false,
                ahead: l - 1,
                behind: l - 1,
            };
        }
        let r = wrap(site + l - lane.origin, l);
        if r < self.last {
            self.next = 0;
        }
        self.last = r;
        let mut i = self.next;
        while i < n && rel[i] < r {
            i += 1;
        }
        self.next = i;
        if i < n && rel[i] == r {
            return Beside::OCCUPIED;
        }
        let next = if i < n { rel[i] } else { rel[0] + l };
        let prev = if i > 0 { rel[i - 1] } else { rel[n - 1] };
        Beside {
            occupied: false,
            ahead: next - r - 1,
            behind: (r + l - prev) % l - 1,
        }
    }
}

impl Changer {
    pub fn new(change: LaneChange, vmax: u32, slow_vmax: Option<u32>) -> Changer {
        Changer {
            change,
            vmax,
            slow_vmax,
            rel: Vec::new(),
            decisions: Decisions::new(change.p_change),
            candidates: Vec::new(),
            leaving: Vec::new(),
            arriving: Vec::new(),
            merged: Merged::default(),
            kind_changes: [0; 2],
        }
    }

    /// The lane vehicle `i` of lane `k` (of largest speed `vmax`) targets at step `t`, if
    /// any; `cursors` walk the lanes to the right and to the left of `k`.
    fn target(
        &self,
        road: &[Ring],
        (k, i, site, vmax): (usize, usize, u64, u32),
        t: u64,
        cursors: &mut [Cursor; 2],
    ) -> Option<usize> {
        let lane = &road[k];
        let l = (lane.speeds[i] as u64 + 1).min(vmax as u64);
        let short = (lane.gaps[i] as u64) < l;
        let change = &self.change;
        change.target((t, k, road.len()), short, |j| {
            let c = &mut cursors[(j > k) as usize];
            change.safe(c.beside(&road[j], &self.rel[j], site), l, self.vmax)
        })
    }

    /// The lane-change sub-step of step `t`; returns the changes out of each lane into `out`.
    /// `kinds`, each lane's vehicles' kinds with slow vehicles, move with them.
    pub fn step(
        &mut self,
        road: &mut [Ring],
        kinds: Option<&mut [Vec<u8>]>,
        t: u64,
        rng: &mut ChaCha8Rng,
        out: &mut [u64],
    ) {
        self.kind_changes = [0; 2];
        if self.change.p_change == 0.0 || road.len() < 2 {
            return;
        }
        let (vmax, slow_vmax) = (self.vmax, self.slow_vmax.unwrap_or(self.vmax));
        let own_vmax = |kinds: Option<&[u8]>, i: usize| match kinds {
            Some(k) if k[i] == SLOW => slow_vmax,
            _ => vmax,
        };
        self.rel.resize_with(road.len(), Vec::new);
        self.candidates.resize_with(road.len(), Vec::new);
        self.decisions.wanted.clear();
        let keep_right = self.change.rule == LaneRule::KeepRight;
        for (k, lane) in road.iter().enumerate() {
            // Under the keep-right rule every vehicle off the right lane may move right; else
            // only those whose gap is short of `l` want to change.
            let everyone = keep_right && k > 0;
            let (rel, out) = (&mut self.rel[k], &mut self.candidates[k]);
            match kinds.as_deref() {
                Some(kinds) => {
                    let of = &kinds[k][..];
                    candidates(lane, |i| own_vmax(Some(of), i), everyone, rel, out)
                }
                None => candidates(lane, |_| vmax, everyone, rel, out),
            }
        }
        for k in 0..road.len() {
            let (length, origin) = (road[k].length, road[k].origin);
            let mut cursors = [Cursor::default(); 2];
            for c in 0..self.candidates[k].len() {
                let i = self.candidates[k][c] as usize;
                let site = wrap(origin + self.rel[k][i], length);
                let v = own_vmax(kinds.as_deref().map(|of| &of[k][..]), i);
                if let Some(to) = self.target(road, (k, i, site, v), t, &mut cursors) {
                    self.decisions.wanted.push(Move {
                        from: k,
                        vehicle: i,
                        to,
                        site,
                    });
                }
            }
        }
        self.decisions.settle(t, rng);
        if self.decisions.wanted.is_empty() {
            return;
        }
        for m in &self.decisions.wanted {
            out[m.from] += 1;
            if let Some(kinds) = kinds.as_deref() {
                self.kind_changes[kinds[m.from][m.vehicle] as usize] += 1;
            }
        }
        self.apply(road, kinds);
    }

    /// Moves the vehicles of the settled decisions (and their kinds) and rebuilds each lane's gaps in
    /// its order.
    fn apply(&mut self, road: &mut [Ring], mut kinds: Option<&mut [Vec<u8>]>) {
        let k = road.len();
        self.leaving.resize_with(k, Vec::new);
        self.arriving.resize_with(k, Vec::new);
        self.leaving.iter_mut().for_each(Vec::clear);
        self.arriving.iter_mut().for_each(Vec::clear);
        // `wanted` is in lane order and, within a lane, in vehicle order: each lane's leavers
        // come sorted.
        for m in &self.decisions.wanted {
            self.leaving[m.from].push(m.vehicle);
            let to = &road[m.to];
            let r = wrap(m.site + to.length - to.origin, to.length);
            let kind = kinds.as_deref().map_or(0, |k| k[m.from][m.vehicle]);
            self.arriving[m.to].push((r, road[m.from].speeds[m.vehicle], kind));
        }
        for (j, lane) in road.iter_mut().enumerate() {
            if self.arriving[j].is_empty() && self.leaving[j].is_empty() {
                continue;
            }
            self.arriving[j].sort_unstable();
            let of = kinds.as_deref_mut().map(|k| &mut k[j]);
            splice(
                (&self.rel[j], &lane.speeds, of.as_deref().map(|k| &k[..])),
                &self.leaving[j],
                &self.arriving[j],
                &mut self.merged,
            );
            rebuild(lane, &self.merged);
            if let Some(of) = of {
                std::mem::swap(of, &mut self.merged.kinds);
            }
        }
    }
}

/// Each vehicle's site relative to the lane's vehicle 0 into `rel`, and into `out` the
/// vehicles that may want to change: all of them if `everyone`, else those whose gap is short
/// of `l = min(v + 1, vmax(i))`. One pass without branches (most vehicles are not candidates,
/// and which are is not predictable).
fn candidates(
    lane: &Ring,
    vmax: impl Fn(usize) -> u32,
    everyone: bool,
    rel: &mut Vec<u64>,
    out: &mut Vec<u32>,
) {
    let n = lane.gaps.len();
    // Every entry is written below: growing without clearing first zeroes only new ones.
    rel.resize(n, 0);
    out.resize(n + 1, 0);
    let mut x = 0u64;
    let mut k = 0usize;
    for (i, ((&g, &v), r)) in lane
        .gaps
        .iter()
        .zip(&lane.speeds)
        .zip(rel.iter_mut())
        .enumerate()
    {
        *r = x;
        x += g as u64 + 1;
        out[k] = i as u32;
        k += (everyone || g < (v as u32 + 1).min(vmax(i))) as usize;
    }
    out.truncate(k);
}

/// `x` reduced into `0..l` for `x < 2 l`.
fn wrap(x: u64, l: u64) -> u64 {
    if x >= l {
        x - l
    } else {
        x
    }
}

/// A lane's vehicles after the changes into `out` (sites relative to its old vehicle 0, speeds
/// and, if `kinds`, kinds), sorted by site: the vehicles at `rel` with `speeds` but those
/// `leaving` (sorted indices), and the `arriving` ones (sorted by site; never on a site the lane
/// holds). Runs of vehicles that stay are copied whole.
fn splice(
    (rel, speeds, kinds): (&[u64], &[u8], Option<&[u8]>),
    leaving: &[usize],
    arriving: &[(u64, u8, u8)],
    out: &mut Merged,
) {
    out.sites.clear();
    out.speeds.clear();
    out.kinds.clear();
    let n = rel.len();
    let (mut i, mut a) = (0, 0);
    let copy = |from: usize, to: usize, out: &mut Merged| {
        out.sites.extend_from_slice(&rel[from..to]);
        out.speeds.extend_from_slice(&speeds[from..to]);
        if let Some(k) = kinds {
            out.kinds.extend_from_slice(&k[from..to]);
        }
    };
    let push = |(r, v, k): (u64, u8, u8), out: &mut Merged| {
        out.sites.push(r);
        out.speeds.push(v);
        if kinds.is_some() {
            out.kinds.push(k);
        }
    };
    for end in leaving.iter().copied().chain(std::iter::once(n)) {
        // Stayers `i..end`, with the arrivals that come before the last of them.
        while i < end && a < arriving.len() && arriving[a].0 < rel[end - 1] {
            let at = i + rel[i..end].partition_point(|&r| r < arriving[a].0);
            copy(i, at, out);
            push(arriving[a], out);
            a += 1;
            i = at;
        }
        copy(i, end, out);
        i = end + 1;
    }
    for &arrival in &arriving[a..] {
        push(arrival, out);
    }
}

/// `lane` holding the vehicles of `merged` (sites relative to its old vehicle 0, speeds),
/// sorted by site.
fn rebuild(lane: &mut Ring, merged: &Merged) {
    let (sites, speeds) = (&merged.sites, &merged.speeds);
    let l = lane.length;
    lane.gaps.clear();
    lane.speeds.clear();
    let Some(&first) = sites.first() else {
        return;
    };
    lane.gaps
        .extend(sites.windows(2).map(|w| (w[1] - w[0] - 1) as u32));
    lane.gaps
        .push((first + l - sites[sites.len() - 1] - 1) as u32);
    lane.speeds.extend_from_slice(speeds);
    lane.origin = (lane.origin + first) % l;
}

/// A road of several lanes as it runs: its lanes, their generators and the lane changer.
struct Road<'a> {
    lanes: Vec<Ring>,
    rngs: Vec<ChaCha8Rng>,
    change_rng: ChaCha8Rng,
    changer: Changer,
    steps: Vec<ZonedSteps<'a>>,
    /// Changes out of each lane in the last step.
    out: Vec<u64>,
    t: u64,
    /// Without passing on the right: how much each vehicle's gap was shortened for the
    /// forward sub-step (scratch).
    shortened: Option<Vec<u32>>,
    /// With slow vehicles: who they are and how they drive.
    kinds: Option<Kinds>,
}

/// The slow vehicles of a road as it runs.
struct Kinds {
    /// Their rule (`None`: they drive as the others do).
    rule: Option<SlowRule>,
    /// Each lane's vehicles' kinds, in the lane's order.
    of: Vec<Vec<u8>>,
    /// Each lane's slow vehicles, one word per block ([`kinds::members`]).
    members: Vec<Vec<u64>>,
}

impl<'a> Road<'a> {
    /// The road at the start of `params` (lanes placed from their own generators).
    fn new(params: &RunParams, slow: &'a SlowStart) -> Road<'a> {
        let lanes = params.lanes;
        let (vmax, p) = (params.model.vmax(), params.model.p().unwrap_or(0.0));
        let mut rngs: Vec<ChaCha8Rng> = (0..lanes.count)
            .map(|j| lane_rng(params.seed, params.stream, j))
            .collect();
        let road: Vec<Ring> = (0..lanes.count)
            .map(|j| initial_lane(params, j, &mut rngs[j as usize]))
            .collect();
        let kinds = params.slow_vehicles.map(|slow| {
            let counts: Vec<usize> = road.iter().map(|l| l.gaps.len()).collect();
            let of = kinds::choose(&slow, &counts, params.seed, params.stream);
            let mut members = vec![Vec::new(); of.len()];
            for (m, k) in members.iter_mut().zip(&of) {
                kinds::members(k, m);
            }
            let rule = SlowRule::new(&slow, vmax, p);
            Kinds {
                rule: (!rule.changes_nothing()).then_some(rule),
                of,
                members,
            }
        });
        let slow_vmax = params.slow_vehicles.map(|s| s.vmax.min(vmax));
        Road {
            lanes: road,
            rngs,
            change_rng: change_rng(params.seed, params.stream),
            changer: Changer::new(lanes.change, vmax, slow_vmax),
            steps: (0..lanes.count)
                .map(|_| ZonedSteps::new(&[], vmax, p, slow))
                .collect(),
            out: vec![0; lanes.count as usize],
            t: 0,
            shortened: (!lanes.change.pass_on_right).then(Vec::new),
            kinds,
        }
    }

    /// One step: the lane changes, then every lane's forward update (from the right-hand
    /// lane on, so that without passing on the right each lane reads its left neighbour as it
    /// was at the start of the forward sub-step).
    fn step(&mut self, isa: Isa) {
        self.out.iter_mut().for_each(|o| *o = 0);
        let t = self.t;
        let of = self.kinds.as_mut().map(|k| &mut k.of[..]);
        self.changer
            .step(&mut self.lanes, of, t, &mut self.change_rng, &mut self.out);
        if let Some(kinds) = self
            .kinds
            .as_mut()
            .filter(|_| self.out.iter().any(|&o| o > 0))
        {
            for (m, k) in kinds.members.iter_mut().zip(&kinds.of) {
                kinds::members(k, m);
            }
        }
        for k in 0..self.lanes.len() {
            let (here, left) = self.lanes.split_at_mut(k + 1);
            let lane = &mut here[k];
            if lane.gaps.is_empty() {
                continue;
            }
            let short = match (&mut self.shortened, left.first()) {
                (Some(short), Some(left)) if !left.gaps.is_empty() => {
                    shorten_behind(lane, left, short);
                    Some(short)
                }
                _ => None,
            };
            let kinds = self.kinds.as_ref().and_then(|kinds| {
                let rule = kinds.rule.as_ref()?;
                Some((rule, &kinds.members[k][..]))
            });
            self.steps[k].step_kinds(lane, isa, &mut self.rngs[k], false, kinds);
            if let Some(short) = short {
                // The kernel moved the gaps on from the shortened ones: add back what was cut.
                for (g, &d) in lane.gaps.iter_mut().zip(short.iter()) {
                    *g += d;
                }
            }
        }
        self.t += 1;
    }
}

impl Road<'_> {
    /// One measured step's vehicles, lane by lane and kind by kind, before the step.
    fn count_vehicles(&self, measure: &mut LanesMeasure) {
        for (m, lane) in measure.lanes.iter_mut().zip(&self.lanes) {
            m.vehicle_steps += lane.gaps.len() as u128;
        }
        if let Some(kinds) = &self.kinds {
            for (of, members) in kinds.of.iter().zip(&kinds.members) {
                let slow: u128 = members.iter().map(|w| w.count_ones() as u128).sum();
                measure.kinds[0].vehicle_steps += of.len() as u128 - slow;
                measure.kinds[1].vehicle_steps += slow;
            }
        }
    }

    /// One sample of each kind's vehicles, lane by lane (nothing with one kind).
    fn sample_kinds(&self, measures: &mut [KindMeasure]) {
        let Some(kinds) = &self.kinds else { return };
        for (j, (lane, of)) in self.lanes.iter().zip(&kinds.of).enumerate() {
            kinds::sample(measures, j, lane, of);
        }
    }
}

/// No passing on the right ([`crate::lanes`] states the rule): each gap of `lane` cut to
/// `d + w − 1` (at least 0) for the first vehicle of `left` at or after the vehicle's site, `d`
/// sites ahead with speed `w`; what was cut into `short`. One walk along both lanes.
fn shorten_behind(lane: &mut Ring, left: &Ring, short: &mut Vec<u32>) {
    let (l, n, x0) = (lane.length, left.gaps.len(), lane.origin);
    short.clear();
    // Sites relative to this lane's vehicle 0; `first` the left vehicle nearest at or after it.
    let rel = |y: u64| wrap(y + l - x0, l);
    let (mut first, mut nearest, mut y) = ((0, left.origin), u64::MAX, left.origin);
    for (j, &g) in left.gaps.iter().enumerate() {
        if rel(y) < nearest {
            (first, nearest) = ((j, y), rel(y));
        }
        y = wrap(y + g as u64 + 1, l);
    }
    let ((mut j, mut y), mut r, mut passed) = (first, nearest, 0);
    let mut s = 0u64;
    for g in lane.gaps.iter_mut() {
        // From `first` on the left vehicles' relative sites grow; after all of them, `first`
        // again one lap on.
        while r < s {
            y = wrap(y + left.gaps[j] as u64 + 1, l);
            j = if j + 1 == n { 0 } else { j + 1 };
            passed += 1;
            r = rel(y) + if passed >= n { l } else { 0 };
        }
        let cap = (r - s + left.speeds[j] as u64).saturating_sub(1);
        let cut = (*g as u64).saturating_sub(cap) as u32;
        short.push(cut);
        s += *g as u64 + 1;
        *g -= cut;
    }
}

/// What [`trace`] shows after every step: the lanes and each lane's vehicles' kinds.
pub type Watch<'a> = dyn FnMut(&[Ring], &[Vec<u8>]) + 'a;

/// Steps the road of `params` (several lanes, or slow vehicles) `steps` times on kernel `isa`
/// from its start, showing `each` the lanes and each lane's vehicles' kinds (none without slow
/// vehicles) after every step: the engine's trajectory, for the lockstep test against
/// [`crate::reference::ReferenceLanes`].
pub fn trace(params: &RunParams, isa: Isa, steps: u64, each: &mut Watch<'_>) {
    let Update::Parallel { p, p0, .. } = params.model.update() else {
        return;
    };
    let slow = SlowStart::new(p, p0);
    let mut road = Road::new(params, &slow);
    for _ in 0..steps {
        road.step(isa);
        each(&road.lanes, road.kinds.as_ref().map_or(&[], |k| &k.of[..]));
    }
}

/// A run of a road of several lanes: `slow` is the forward step's brake draw.
pub(crate) fn run(
    params: &RunParams,
    isa: Isa,
    slow: SlowStart,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Option<RunResult> {
    let k = params.lanes.count as usize;
    let mut road = Road::new(params, &slow);
    let half = params.steps / params.sample_every / 2;
    let mut acc: Vec<Accumulator> = (0..k).map(|_| Accumulator::new(half)).collect();
    let mut measure = LanesMeasure {
        lanes: vec![LaneMeasure::default(); k],
        kinds: match road.kinds {
            Some(_) => vec![KindMeasure::default(); 2],
            None => Vec::new(),
        },
        ..LanesMeasure::default()
    };
    let mut report = Reporter::new(params.vehicles);
    // Time headways: each lane's detectors at the road's sites `k L / n`, and each kind's.
    let mut detectors: Option<Vec<Detectors>> = None;
    let mut kind_headways = vec![Histogram::new(); measure.kinds.len()];
    for t in 0..params.warmup + params.steps {
        let measuring = t >= params.warmup;
        if measuring {
            road.count_vehicles(&mut measure);
        }
        if let (true, Some(n)) = (t == params.warmup, params.detectors) {
            detectors = Some(
                (0..k)
                    .map(|_| Detectors::new(params.length, n, 0))
                    .collect(),
            );
        }
        road.step(isa);
        if measuring {
            for (m, &o) in measure.lanes.iter_mut().zip(&road.out) {
                m.changes_out += o;
                measure.changes += o;
            }
            for (kind, m) in measure.kinds.iter_mut().enumerate() {
                m.changes += road.changer.kind_changes[kind];
            }
            let of = road.kinds.as_ref().map(|k| &k.of[..]);
            for (j, (d, lane)) in detectors.iter_mut().flatten().zip(&road.lanes).enumerate() {
                let kinds = of.map(|of| &of[j][..]);
                d.after_lane_step(lane, kinds, &mut kind_headways, t - params.warmup);
            }
        }
        if measuring && (t - params.warmup + 1).is_multiple_of(params.sample_every) {
            for ((a, lane), m) in acc.iter_mut().zip(&road.lanes).zip(&mut measure.lanes) {
                a.sample(isa, lane, None);
                m.vehicles += lane.gaps.len() as u128;
            }
            road.sample_kinds(&mut measure.kinds);
        }
        if !report.step(progress) {
            return None;
        }
    }
    report.finish(progress);
    measure.steps = params.steps;
    for (m, h) in measure.kinds.iter_mut().zip(kind_headways) {
        m.time_headway = h;
        m.lane_vehicles.resize(k, 0);
    }
    for (m, d) in measure
        .lanes
        .iter_mut()
        .zip(detectors.into_iter().flatten())
    {
        m.time_headway = d.headways;
    }
    Some(total(params, acc, measure, slow.effective_p()))
}

/// The road's result: every lane's counts added, each lane's kept in [`RunResult::lanes`].
fn total(
    params: &RunParams,
    acc: Vec<Accumulator>,
    mut measure: LanesMeasure,
    effective_p: f64,
) -> RunResult {
    let length = params.length * params.lanes.count as u64;
    let samples = acc.first().map_or(0, |a| a.samples);
    let mut r = RunResult::empty(length, params.vehicles, samples, effective_p);
    for (a, m) in acc.into_iter().zip(&mut measure.lanes) {
        r.gap.merge(&a.gap);
        r.jam.merge(&a.jam);
        r.speed.merge(&a.speed);
        r.displacement += a.displacement;
        r.jammed += a.jammed;
        r.displacement_first_half += a.displacement_first_half;
        m.gap = a.gap;
        m.jam = a.jam;
        m.speed = a.speed;
        m.displacement = a.displacement;
        m.jammed = a.jammed;
        r.time_headway.merge(&m.time_headway);
    }
    r.lanes = Some(Box::new(measure));
    r
}
