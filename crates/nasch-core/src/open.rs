//! Open roads: `L` sites, vehicles enter at site 1 and leave after site `L`, for NaSch
//! with any `vmax` and the slow-to-start model ([`crate::Boundary::Open`]).
//!
//! # The boundary rules
//!
//! Every step is decided on the configuration at the start of the step, all in parallel:
//!
//! * **Exit.** With probability `β` the exit is open for this step. The front vehicle (the one
//!   nearest the exit) then sees a free road; if its speed after step 1, `min(v + 1, vmax)`,
//!   would carry it past site `L`, it leaves the road (no random brake: `β` decides that move).
//!   With probability `1 − β` the exit is closed: the front vehicle sees a standing vehicle on
//!   site `L + 1` (gap `L − x`) and goes through steps 2 to 4 as any vehicle.
//! * **Bulk.** Every other vehicle follows steps 1 to 4 of NaSch (or of the slow-to-start
//!   model) with its gap to the vehicle ahead.
//! * **Entry.** If site 1 was empty at the start of the step, a vehicle is inserted there with
//!   probability `α`, after the move, with speed `min(vmax, gap)` (its gap to the vehicle ahead
//!   after the move; `vmax` on an empty road), as if it had driven in: it counts as having
//!   moved that far.
//!
//! For `vmax = 1` these are exactly the rules of the exact solution (Evans, Rajewsky & Speer,
//! J. Stat. Phys. 95 (1999) 45; de Gier & Nienhuis, Phys. Rev. E 59 (1999) 4899;
//! `nasch_theory::open_road`): the vehicle on site `L` leaves with probability `β`, one on site
//! `i < L` hops with probability `1 − p` if site `i + 1` is empty, and a vehicle is inserted on
//! an empty site 1 with probability `α` (a `vmax = 1` vehicle's speed does not enter its
//! dynamics). For `vmax > 1` they are a generalisation in the spirit of the buffer-site rules
//! of Cheybani, Kertész & Schreckenberg (Phys. Rev. E 63 (2001) 016107/016108): the exit is a
//! site `L + 1` that is free with probability `β`, the entry a vehicle arriving at speed. At
//! most one vehicle leaves per step, and the inflow is at most 1/2 (site 1 is occupied in the
//! step after each entry).
//!
//! # Random words
//!
//! Per step, from the unit's stream ([`crate::unit_rng`]): one [`BrakeMasks`] word at `β` (bit
//! 0: the exit is open), one at `α` (bit 0: a vehicle may enter), then the brake words of the
//! `N` vehicles on the road as [`SlowStart`] documents them for the ring, vehicle `n` being
//! the `n`-th from the exit (bit `n mod 64` of word `n / 64`): NaSch's words at `p`, then, for
//! the slow-to-start model, block by block the correction for the vehicles at rest with an
//! empty site ahead (the front vehicle's gap as the exit word left it), then each zone's
//! correction for its vehicles ([`crate::Zone`], vehicle order front first). Both boundary
//! words are drawn every step, whatever the road holds.
//!
//! # The engine
//!
//! [`OpenRoad`] keeps the vehicles front first, positions and speeds, as a window over a queue:
//! a vehicle that leaves moves the window's start, one that enters is pushed at its end, and
//! the storage is compacted now and then. `reference::ReferenceRoad` is the site-oriented
//! oracle it is tested against step by step. Several lanes, each an [`OpenRoad`], are
//! [`crate::open_lanes`]'s.

pub use crate::model::{OpenBoundary, MAX_OPEN_LENGTH};
pub use crate::result::OpenMeasure;
use crate::{unit_rng, BrakeMasks, Histogram, RunParams, RunResult, SlowStart};
use rand::RngCore;

/// Vehicles on an open road, front (nearest the exit) first.
#[derive(Clone, Debug)]
pub struct OpenRoad {
    length: u64,
    vmax: u8,
    /// Sites `1..=L` of the vehicles in `head..`, front first; the slots before `head` are
    /// vehicles that left.
    x: Vec<u32>,
    v: Vec<u8>,
    head: usize,
    masks: Vec<u64>,
    /// The zones that change anything ([`OpenRoad::with_zones`]): each one's brake correction
    /// (`None`: the road's `p`) and largest speed.
    zones: Vec<(Option<SlowStart>, u8)>,
    /// The zone of each site `1..=L` (index into `zones`), empty without zones.
    zone_of: Vec<u8>,
    /// Where [`OpenRoad::exchange`] writes the road anew (kept to reuse its storage).
    spare: (Vec<u32>, Vec<u8>),
}

/// No zone on a site of [`OpenRoad::zone_of`].
const NO_ZONE: u8 = u8::MAX;

/// A vehicle's gap when nothing is ahead of it: no speed reaches it.
pub(crate) const FREE: u64 = u64::MAX / 2;

impl OpenRoad {
    /// An empty road of `length` sites (2 to [`MAX_OPEN_LENGTH`], checked by the caller).
    pub fn new(length: u64, vmax: u32) -> OpenRoad {
        OpenRoad {
            length,
            vmax: vmax.min(255) as u8,
            x: Vec::new(),
            v: Vec::new(),
            head: 0,
            masks: Vec::new(),
            zones: Vec::new(),
            zone_of: Vec::new(),
            spare: (Vec::new(), Vec::new()),
        }
    }

    /// The road with `zones` (at most 255, checked by the caller, on sites `1..=L`), the road's
    /// braking probability being `p`: zones that change nothing are left out, so that they
    /// draw no word.
    pub fn with_zones(mut self, zones: &[crate::Zone], p: f64) -> OpenRoad {
        self.zones.clear();
        self.zone_of.clear();
        for z in zones {
            let correction =
                z.p.map(|pz| SlowStart::new(p, pz))
                    .filter(|c| !c.is_nasch());
            let cap = z.vmax.map_or(self.vmax, |v| v.min(self.vmax as u32) as u8);
            if correction.is_none() && cap == self.vmax {
                continue;
            }
            if self.zone_of.is_empty() {
                self.zone_of = vec![NO_ZONE; self.length as usize];
            }
            let k = self.zones.len() as u8;
            for site in z.first_site..z.first_site + z.sites {
                self.zone_of[site as usize - 1] = k;
            }
            self.zones.push((correction, cap));
        }
        self
    }

    /// The zone of the vehicle on site `x`, if any.
    fn zone_at(zone_of: &[u8], x: u32) -> Option<usize> {
        zone_of
            .get(x as usize - 1)
            .filter(|&&k| k != NO_ZONE)
            .map(|&k| k as usize)
    }

    /// Sites of the vehicles, front first.
    pub fn positions(&self) -> &[u32] {
        &self.x[self.head..]
    }

    /// Speeds of the vehicles (their last move), front first.
    pub fn speeds(&self) -> &[u8] {
        &self.v[self.head..]
    }

    /// The road after a lane-change sub-step: without the vehicles at indices `leaving`
    /// (front first, ascending), with those `arriving` (site, speed; on sites the road does not
    /// hold, in any order).
    pub(crate) fn exchange(&mut self, leaving: &[usize], arriving: &mut [(u32, u8)]) {
        arriving.sort_unstable_by_key(|a| std::cmp::Reverse(a.0));
        let (x, v) = (&self.x[self.head..], &self.v[self.head..]);
        let mut stay = (0..x.len())
            .filter(|i| leaving.binary_search(i).is_err())
            .peekable();
        let mut come = arriving.iter().peekable();
        let (nx, nv) = &mut self.spare;
        nx.clear();
        nv.clear();
        loop {
            // Front first: the larger site goes next.
            let from_stay = match (stay.peek(), come.peek()) {
                (Some(&i), Some(a)) => x[i] > a.0,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            if from_stay {
                let i = stay.next().expect("peeked");
                nx.push(x[i]);
                nv.push(v[i]);
            } else {
                let &(s, u) = come.next().expect("peeked");
                nx.push(s);
                nv.push(u);
            }
        }
        std::mem::swap(&mut self.x, nx);
        std::mem::swap(&mut self.v, nv);
        self.head = 0;
    }

    /// One step with the words [`crate::open`] documents; `crossed(a, b)` is called for every
    /// vehicle that moved from site `a` to site `b > a` (`L + 1` for the one that left).
    /// Returns whether a vehicle left.
    pub fn step(
        &mut self,
        slow: &SlowStart,
        exit: &BrakeMasks,
        entry: &BrakeMasks,
        rng: &mut impl RngCore,
        crossed: impl FnMut(u64, u64),
    ) -> bool {
        self.step_capped(slow, (exit, entry), None, rng, crossed)
    }

    /// [`OpenRoad::step`] with each vehicle's gap (front first) at most `caps[i]`, if given:
    /// no passing on the right on a road of several lanes ([`crate::lanes`]). The front
    /// vehicle leaves through an open exit if its speed, slowed to its gap, carries it past
    /// site `L` (without a cap: always, the open exit being a free road).
    pub(crate) fn step_capped(
        &mut self,
        slow: &SlowStart,
        (exit, entry): (&BrakeMasks, &BrakeMasks),
        caps: Option<&[u64]>,
        rng: &mut impl RngCore,
        mut crossed: impl FnMut(u64, u64),
    ) -> bool {
        let exit_open = exit.mask(rng) & 1 == 1;
        let entry_word = entry.mask(rng) & 1 == 1;
        let l = self.length;
        let (x, v) = (&mut self.x[self.head..], &mut self.v[self.head..]);
        let n = x.len();
        let site_one_empty = x.last().is_none_or(|&b| b > 1);
        let cap = |i: usize, g: u64| caps.map_or(g, |c| g.min(c[i]));
        let gap = |i: usize, x: &[u32]| -> u64 {
            let g = match i {
                0 if exit_open => FREE,
                0 => l - x[0] as u64,
                _ => (x[i - 1] - x[i] - 1) as u64,
            };
            cap(i, g)
        };
        self.masks.clear();
        self.masks.resize(n.div_ceil(64), 0);
        slow.brake.fill(rng, &mut self.masks);
        let can_start = |i: usize| v[i] == 0 && gap(i, x) >= 1;
        if !slow.is_nasch() {
            correct_among(&mut self.masks, slow, n, can_start, rng);
        }
        for (z, (correction, _)) in self.zones.iter().enumerate() {
            if let Some(c) = correction {
                let inside = |i: usize| Self::zone_at(&self.zone_of, x[i]) == Some(z);
                let eligible = |i: usize| inside(i) && (slow.is_nasch() || !can_start(i));
                correct_among(&mut self.masks, c, n, eligible, rng);
            }
        }
        let vmax = self.vmax;
        let mut left = false;
        // Front to back: each gap is to the leader's position at the start of the step.
        let mut ahead = 0u32;
        for i in 0..n {
            let g = if i == 0 {
                gap(0, x)
            } else {
                cap(i, (ahead - x[i] - 1) as u64)
            };
            ahead = x[i];
            let cap = match Self::zone_at(&self.zone_of, x[i]) {
                Some(z) => self.zones[z].1,
                None => vmax,
            };
            let v1 = v[i].saturating_add(1).min(cap) as u64;
            if i == 0 && exit_open && x[0] as u64 + v1.min(g) > l {
                left = true;
                v[0] = v1 as u8;
                crossed(x[0] as u64, l + 1);
                continue;
            }
            let mut v2 = v1.min(g);
            if v2 > 0 && (self.masks[i / 64] >> (i % 64)) & 1 == 1 {
                v2 -= 1;
            }
            v[i] = v2 as u8;
            if v2 > 0 {
                crossed(x[i] as u64, x[i] as u64 + v2);
                x[i] += v2 as u32;
            }
        }
        if left {
            self.head += 1;
        }
        if entry_word && site_one_empty {
            let g = self.x[self.head..].last().map_or(FREE, |&b| (b - 2) as u64);
            self.x.push(1);
            self.v.push(g.min(vmax as u64) as u8);
        }
        // Amortised O(1) per exit; nothing observable depends on where the window starts.
        if self.head >= 4096 && 2 * self.head >= self.x.len() {
            self.x.drain(..self.head);
            self.v.drain(..self.head);
            self.head = 0;
        }
        left
    }
}

/// The [`SlowStart`] correction `c` of the brake words `masks` of `n` vehicles for those
/// `eligible` says, block by block in order, one [`BrakeMasks::mask_among`] each.
fn correct_among(
    masks: &mut [u64],
    c: &SlowStart,
    n: usize,
    eligible: impl Fn(usize) -> bool,
    rng: &mut impl RngCore,
) {
    for (k, mask) in masks.iter_mut().enumerate() {
        let lanes = (64 * k..(64 * k + 64).min(n))
            .filter(|&i| eligible(i))
            .fold(0u64, |m, i| m | 1 << (i % 64));
        c.apply(mask, c.correction.mask_among(lanes, rng));
    }
}

/// The bulk observables of one open road, sampled in its window.
pub(crate) struct OpenSampler {
    first: u32,
    end: u32,
    pub gap: Histogram,
    pub jam: Histogram,
    pub speed: Histogram,
    pub samples: u64,
    pub half: u64,
    pub displacement: u128,
    pub displacement_first_half: u128,
    pub jammed: u128,
    pub measure: OpenMeasure,
}

impl OpenSampler {
    pub fn new(length: u64, b: &OpenBoundary, half: u64, steps: u64) -> OpenSampler {
        OpenSampler {
            first: b.first_site as u32,
            end: (b.first_site + b.sites) as u32,
            gap: Histogram::new(),
            jam: Histogram::new(),
            speed: Histogram::new(),
            samples: 0,
            half,
            displacement: 0,
            displacement_first_half: 0,
            jammed: 0,
            measure: OpenMeasure {
                steps,
                occupied: vec![0; length as usize],
                speed_sum: vec![0; length as usize],
                ..OpenMeasure::default()
            },
        }
    }

    /// One sample of `road` after a step: the window's histograms and sums, the profile.
    pub fn sample(&mut self, road: &OpenRoad) {
        self.samples += 1;
        let (x, v) = (road.positions(), road.speeds());
        for (&s, &u) in x.iter().zip(v) {
            self.measure.occupied[s as usize - 1] += 1;
            self.measure.speed_sum[s as usize - 1] += u as u64;
        }
        // Front first, so the window is the index range of sites in first .. end.
        let lo = x.partition_point(|&s| s >= self.end);
        let hi = x.partition_point(|&s| s >= self.first);
        let mut moved = 0u64;
        // Site of the nearest stopped vehicle ahead of the one looked at.
        let mut stopped_ahead = x[..lo]
            .iter()
            .zip(&v[..lo])
            .rev()
            .find(|(_, &s)| s == 0)
            .map(|(&s, _)| s);
        for i in lo..hi {
            self.speed.add(v[i] as u64);
            moved += v[i] as u64;
            if i > 0 {
                self.gap.add((x[i - 1] - x[i] - 1) as u64);
            }
            if v[i] == 0 {
                self.jammed += 1;
                if let Some(a) = stopped_ahead {
                    self.jam.add((a - x[i] - 1) as u64);
                }
                stopped_ahead = Some(x[i]);
            }
        }
        self.measure.window_vehicles += (hi - lo) as u128;
        self.displacement += moved as u128;
        if self.samples <= self.half {
            self.displacement_first_half += moved as u128;
        }
    }
}

/// Time headways at `n` equally spaced bonds of the window: bond `first_site − 1 + k·sites/n
/// → + 1` for `k = 0..n` (the first is the window's entrance).
pub(crate) struct OpenDetectors {
    offset: u64,
    spacing: u64,
    last: Vec<u64>,
    pub headways: Histogram,
}

impl OpenDetectors {
    pub fn new(b: &OpenBoundary, n: u64) -> OpenDetectors {
        OpenDetectors {
            offset: b.first_site - 1,
            spacing: b.sites / n,
            last: vec![u64::MAX; n as usize],
            headways: Histogram::new(),
        }
    }

    /// A vehicle moved from site `a` to site `b` in measured step `t`.
    pub fn crossed(&mut self, a: u64, b: u64, t: u64) {
        let n = self.last.len() as u64;
        // Detector k sits on bond offset + k·spacing; crossed if a ≤ bond < b.
        let (a, b) = (a.saturating_sub(self.offset), b.saturating_sub(self.offset));
        let mut k = a.div_ceil(self.spacing);
        while k < n && k * self.spacing < b {
            let prev = std::mem::replace(&mut self.last[k as usize], t);
            if prev != u64::MAX {
                self.headways.add(t - prev);
            }
            k += 1;
        }
    }
}

/// Runs an open road from empty: `warmup` steps, then `steps` measured ones, sampled after
/// every `sample_every`-th; `progress` as for a ring, in steps (`None` if it stopped the run).
pub(crate) fn run(
    params: &RunParams,
    b: &OpenBoundary,
    slow: SlowStart,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Option<RunResult> {
    let mut rng = unit_rng(params.seed, params.stream);
    let (exit, entry) = (BrakeMasks::new(b.beta), BrakeMasks::new(b.alpha));
    let p = params.model.p().unwrap_or(0.0);
    let mut road = OpenRoad::new(params.length, params.model.vmax()).with_zones(&params.zones, p);
    let mut sampler = OpenSampler::new(
        params.length,
        b,
        params.steps / params.sample_every / 2,
        params.steps,
    );
    let mut detectors = params.detectors.map(|n| OpenDetectors::new(b, n));
    let mut sites = (!params.observe.is_empty())
        .then(|| crate::sites::SiteObserver::new(&params.observe, params.length));
    let mut report = crate::progress::Reporter::new(params.length);
    let mut car_updates = 0u128;
    for t in 0..params.warmup + params.steps {
        car_updates += road.positions().len() as u128;
        let measuring = t >= params.warmup;
        let tm = t.wrapping_sub(params.warmup);
        let observer = sites.as_mut().filter(|_| measuring);
        let left = match (detectors.as_mut().filter(|_| measuring), observer) {
            (Some(d), None) => {
                road.step(&slow, &exit, &entry, &mut rng, |a, c| d.crossed(a, c, tm))
            }
            (None, None) => road.step(&slow, &exit, &entry, &mut rng, |_, _| {}),
            (mut d, Some(o)) => road.step(&slow, &exit, &entry, &mut rng, |a, c| {
                if let Some(d) = d.as_deref_mut() {
                    d.crossed(a, c, tm);
                }
                o.crossed_open(a, c, tm);
            }),
        };
        if measuring {
            sampler.measure.exits += left as u64;
            if tm < params.steps / 2 {
                sampler.measure.exits_first_half += left as u64;
            }
            if (tm + 1).is_multiple_of(params.sample_every) {
                sampler.sample(&road);
                if let Some(o) = sites.as_mut() {
                    o.sample_open(road.positions(), road.speeds());
                }
            }
        }
        if !report.step(progress) {
            return None;
        }
    }
    report.finish(progress);
    sampler.measure.car_updates = car_updates;
    Some(RunResult {
        length: params.length,
        vehicles: 0,
        samples: sampler.samples,
        gap: sampler.gap,
        jam: sampler.jam,
        speed: sampler.speed,
        time_headway: detectors.map(|d| d.headways).unwrap_or_default(),
        displacement: sampler.displacement,
        jammed: sampler.jammed,
        displacement_first_half: sampler.displacement_first_half,
        effective_p: slow.effective_p(),
        open: Some(Box::new(sampler.measure)),
        sites: sites.map(|o| Box::new(o.measure)),
        lanes: None,
    })
}
