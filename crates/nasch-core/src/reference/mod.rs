//! A plain, obviously-correct NaSch (and slow-to-start) implementation: the test oracle for the
//! fast engine.
//!
//! Site-oriented: an occupancy lattice plus each vehicle's position and speed, updated literally
//! as §2.2 states the four steps, with gaps found by walking the lattice. It draws its random
//! brake bits exactly as the fast engine does (one [`BrakeMasks::mask`] per 64 vehicles, in
//! vehicle order), so for the same `(seed, stream)` both produce the same trajectory.

mod lanes;
mod open_lanes;

pub use lanes::ReferenceLanes;
pub use open_lanes::ReferenceOpenLanes;

use crate::run::{drive, fast_sampler};
use crate::Zone;
use crate::{BrakeMasks, ParamError, Ring, RunParams, RunResult, SlowStart, SlowVehicles, Update};
use rand::RngCore;

/// Vehicles on a lattice of sites, vehicle `n` keeping its identity.
#[derive(Clone, Debug)]
pub struct ReferenceRing {
    positions: Vec<u64>,
    speeds: Vec<u8>,
    occupied: Vec<bool>,
}

impl ReferenceRing {
    /// The same configuration as `ring`, on the same sites.
    pub fn from_ring(ring: &Ring) -> Self {
        let positions = ring.positions();
        let mut occupied = vec![false; ring.length() as usize];
        for &x in &positions {
            occupied[x as usize] = true;
        }
        ReferenceRing {
            positions,
            speeds: ring.speeds().to_vec(),
            occupied,
        }
    }

    /// The vehicles' sites, in cyclic order.
    pub fn positions(&self) -> &[u64] {
        &self.positions
    }

    /// The vehicles' speeds, in the order of [`ReferenceRing::positions`].
    pub fn speeds(&self) -> &[u8] {
        &self.speeds
    }

    /// Empty sites in front of vehicle `n`, counted up to `limit`.
    pub fn gap_up_to(&self, n: usize, limit: u64) -> u64 {
        let l = self.occupied.len() as u64;
        let mut d = 0;
        while d < limit && d + 1 < l && !self.occupied[((self.positions[n] + d + 1) % l) as usize] {
            d += 1;
        }
        d
    }

    /// One time step: steps 1 to 4 of §2.2, each for every vehicle before the next step.
    pub fn step(&mut self, vmax: u32, brake: &BrakeMasks, rng: &mut impl RngCore) {
        let n = self.positions.len();
        let mut masks = vec![0u64; n.div_ceil(64)];
        brake.fill(rng, &mut masks);
        let bits: Vec<bool> = (0..n).map(|i| bit(&masks, i)).collect();
        self.update(&vec![vmax; n], &bits, None);
    }

    /// One slow-to-start (VDR) time step: a vehicle at rest before step 1 brakes in step 3
    /// with `p0`, the others with `p`; the words as [`SlowStart`] documents them: NaSch's
    /// brake words at `p`, then block by block the correction for the block's vehicles at rest
    /// with an empty site ahead (the others' brake bits do not matter).
    pub fn step_vdr(&mut self, vmax: u32, slow: &SlowStart, rng: &mut impl RngCore) {
        self.step_zoned(vmax, slow, 0.0, &[], rng)
    }

    /// [`ReferenceRing::step_vdr`] on a road with `zones` (the road's braking probability
    /// `p`): a vehicle on a zone's site at the start of the step accelerates to at most the
    /// zone's `vmax` and brakes with the zone's `p` (with `p0` if it can start, when `p0 ≠ p`);
    /// the words as [`Zone`] documents them.
    pub fn step_zoned(
        &mut self,
        vmax: u32,
        slow: &SlowStart,
        p: f64,
        zones: &[Zone],
        rng: &mut impl RngCore,
    ) {
        self.step_limited(vmax, slow, (p, zones), (None, None), rng)
    }

    /// [`ReferenceRing::step_vdr`] on a road of several lanes or with slow vehicles: with
    /// vehicle `i`'s gap read as at most `limits[i]` if given (the forward rule without
    /// passing on the right, [`crate::lanes`]; slowing to the gap and "can start" both read
    /// the smaller), and with `kinds`, the road's `p`, the slow vehicles and which vehicles
    /// are slow ([`crate::kinds`]).
    pub fn step_road(
        &mut self,
        vmax: u32,
        slow: &SlowStart,
        limits: Option<&[u64]>,
        kinds: Option<Slow<'_>>,
        rng: &mut impl RngCore,
    ) {
        self.step_limited(vmax, slow, (0.0, &[]), (limits, kinds), rng)
    }

    fn step_limited(
        &mut self,
        vmax: u32,
        slow: &SlowStart,
        (p, zones): (f64, &[Zone]),
        (limits, kinds): (Option<&[u64]>, Option<Slow<'_>>),
        rng: &mut impl RngCore,
    ) {
        let n = self.positions.len();
        let limit = |i: usize| limits.map_or(u64::MAX, |l| l[i]);
        // At rest and with an empty site ahead: the vehicles whose start p0 decides.
        let can_start: Vec<bool> = (0..n)
            .map(|i| self.speeds[i] == 0 && self.gap_up_to(i, 1).min(limit(i)) == 1)
            .collect();
        let mut masks = vec![0u64; n.div_ceil(64)];
        slow.brake.fill(rng, &mut masks);
        let mut bits: Vec<bool> = (0..n).map(|i| bit(&masks, i)).collect();
        correct(&mut bits, slow, |i| can_start[i], rng);
        // Each vehicle's largest speed: the zone's where it stands now.
        let mut caps = vec![vmax; n];
        for z in zones {
            let inside: Vec<bool> = self.positions.iter().map(|&x| z.holds(x)).collect();
            if let Some(pz) = z.p {
                let eligible = |i: usize| inside[i] && (slow.is_nasch() || !can_start[i]);
                correct(&mut bits, &SlowStart::new(p, pz), eligible, rng);
            }
            if let Some(v) = z.vmax {
                for (cap, _) in caps.iter_mut().zip(&inside).filter(|(_, &y)| y) {
                    *cap = v.min(vmax);
                }
            }
        }
        // The slow vehicles: their own p (but p0 where they can start), their own vmax.
        if let Some((p, sv, is_slow)) = kinds {
            if let Some(c) =
                sv.p.map(|ps| SlowStart::new(p, ps))
                    .filter(|c| !c.is_nasch())
            {
                let eligible = |i: usize| is_slow[i] && (slow.is_nasch() || !can_start[i]);
                correct(&mut bits, &c, eligible, rng);
            }
            for (cap, _) in caps.iter_mut().zip(is_slow).filter(|(_, &y)| y) {
                *cap = sv.vmax.min(vmax);
            }
        }
        self.update(&caps, &bits, limits);
    }

    /// Steps 1 to 4 with the largest speed and the brake bit of each vehicle given (and the
    /// largest gap it may read, if `limits`).
    fn update(&mut self, caps: &[u32], brake_bits: &[bool], limits: Option<&[u64]>) {
        let n = self.positions.len();
        let l = self.occupied.len() as u64;
        // Step 1: acceleration.
        for (v, &vmax) in self.speeds.iter_mut().zip(caps) {
            if (*v as u32) < vmax {
                *v += 1;
            } else {
                *v = vmax as u8;
            }
        }
        // Step 2: deceleration due to the vehicle ahead.
        for i in 0..n {
            let gap = self.gap_up_to(i, self.speeds[i] as u64);
            let gap = limits.map_or(gap, |l| gap.min(l[i]));
            if (self.speeds[i] as u64) > gap {
                self.speeds[i] = gap as u8;
            }
        }
        // Step 3: randomisation.
        for (v, &brake) in self.speeds.iter_mut().zip(brake_bits) {
            if *v > 0 && brake {
                *v -= 1;
            }
        }
        // Step 4: movement.
        for x in &self.positions {
            self.occupied[*x as usize] = false;
        }
        for (x, &v) in self.positions.iter_mut().zip(&self.speeds) {
            *x = (*x + v as u64) % l;
            assert!(!self.occupied[*x as usize], "two vehicles on site {x}");
            self.occupied[*x as usize] = true;
        }
    }

    /// The state as a car-oriented [`Ring`] (vehicle order by identity).
    pub fn to_ring(&self) -> Ring {
        let l = self.occupied.len() as u64;
        let n = self.positions.len();
        let gaps = (0..n)
            .map(|i| ((self.positions[(i + 1) % n] + 2 * l - self.positions[i] - 1) % l) as u32)
            .collect();
        Ring {
            length: l,
            gaps,
            speeds: self.speeds.clone(),
            origin: self.positions.first().copied().unwrap_or(0),
        }
    }
}

/// Brake bit `i` of the words `w`, one bit per vehicle.
fn bit(w: &[u64], i: usize) -> bool {
    (w[i / 64] >> (i % 64)) & 1 == 1
}

/// The [`SlowStart`] correction of the brake `bits` of the vehicles `eligible` says, block of
/// 64 by block in order, one [`BrakeMasks::mask_among`] each (no word for a block without
/// one): the slow-to-start model's vehicles at rest, a zone's vehicles (from the road's `p` to
/// the zone's).
fn correct(
    bits: &mut [bool],
    slow: &SlowStart,
    eligible: impl Fn(usize) -> bool,
    rng: &mut impl RngCore,
) {
    let n = bits.len();
    for k in 0..n.div_ceil(64) {
        let block = 64 * k..(64 * k + 64).min(n);
        let lanes = block
            .clone()
            .filter(|&i| eligible(i))
            .fold(0u64, |m, i| m | 1 << (i % 64));
        let x = slow.correction.mask_among(lanes, rng);
        for i in block.filter(|&i| lanes >> (i % 64) & 1 == 1) {
            let xi = (x >> (i % 64)) & 1 == 1;
            bits[i] = if slow.adds {
                bits[i] || xi
            } else {
                bits[i] && !xi
            };
        }
    }
}

/// A road's slow vehicles as a step sees them: the road's `p`, their parameters and which
/// vehicles (in the ring's order) are slow.
pub type Slow<'a> = (f64, &'a SlowVehicles, &'a [bool]);

/// A whole NaSch or slow-to-start run on the reference implementation; same result as
/// [`crate::run`] for the same parameters. Returns an error for the ASEP (it has no parallel
/// update to check).
pub fn run(params: &RunParams) -> Result<RunResult, ParamError> {
    params.validate()?;
    let (vmax, p, slow) = match params.model.update() {
        Update::Parallel { vmax, p, p0 } => (vmax, p, SlowStart::new(p, p0)),
        Update::RandomSequential => {
            return Err(ParamError {
                field: "model",
                message: "the reference implementation is NaSch and VDR only".into(),
            })
        }
    };
    let mut state: Option<ReferenceRing> = None;
    let r = drive(
        params,
        &mut |_| true,
        fast_sampler(crate::Isa::Portable),
        |ring, rng| {
            let s = state.get_or_insert_with(|| ReferenceRing::from_ring(ring));
            s.step_zoned(vmax, &slow, p, &params.zones, rng);
            *ring = s.to_ring();
            None
        },
    );
    let r = r.expect("a run that is never stopped ends");
    Ok(RunResult {
        effective_p: slow.effective_p(),
        ..r
    })
}

/// An open road site by site ([`crate::open`] has the rules and the random words): the oracle
/// of [`crate::open::OpenRoad`]. `sites[i]` is the speed of the vehicle on site `i + 1`.
#[derive(Clone, Debug)]
pub struct ReferenceRoad {
    sites: Vec<Option<u8>>,
    zones: Vec<Zone>,
    /// The road's braking probability, from which the zones' corrections start.
    p: f64,
}

impl ReferenceRoad {
    /// An empty road of `length` sites.
    pub fn new(length: usize) -> Self {
        ReferenceRoad {
            sites: vec![None; length],
            zones: Vec::new(),
            p: 0.0,
        }
    }

    /// The road with `zones`, its own braking probability being `p`: a vehicle on a zone's
    /// site accelerates to at most the zone's `vmax` and brakes with its `p`.
    pub fn with_zones(mut self, zones: &[Zone], p: f64) -> Self {
        self.zones = zones.to_vec();
        self.p = p;
        self
    }

    /// Sites (`1..=L`) and speeds of the vehicles, front (nearest the exit) first.
    pub fn vehicles(&self) -> Vec<(u64, u8)> {
        (0..self.sites.len())
            .rev()
            .filter_map(|i| self.sites[i].map(|v| (i as u64 + 1, v)))
            .collect()
    }

    /// One step; returns whether a vehicle left.
    pub fn step(
        &mut self,
        vmax: u32,
        slow: &SlowStart,
        exit: &BrakeMasks,
        entry: &BrakeMasks,
        rng: &mut impl RngCore,
    ) -> bool {
        self.step_limited(vmax, slow, (exit, entry), None, rng)
    }

    /// [`ReferenceRoad::step`] with the gap of the `i`-th vehicle from the exit at most
    /// `limits[i]`, if given (no passing on the right); the front vehicle leaves through an
    /// open exit if its speed slowed to its gap carries it past site `L`.
    pub fn step_limited(
        &mut self,
        vmax: u32,
        slow: &SlowStart,
        (exit, entry): (&BrakeMasks, &BrakeMasks),
        limits: Option<&[u64]>,
        rng: &mut impl RngCore,
    ) -> bool {
        let l = self.sites.len();
        let exit_open = exit.mask(rng) & 1 == 1;
        let may_enter = entry.mask(rng) & 1 == 1;
        let cars = self.vehicles();
        let n = cars.len();
        // Empty sites ahead of the vehicle on site x, up to the exit (L − x), or unbounded
        // (l + vmax, beyond any speed) for the front vehicle through an open exit.
        let gap = |x: u64, front: bool| -> u64 {
            let mut d = 0;
            while (x + d) < l as u64 && self.sites[(x + d) as usize].is_none() {
                d += 1;
            }
            if front && exit_open {
                l as u64 + vmax as u64
            } else {
                d
            }
        };
        let limit = |i: usize| limits.map_or(u64::MAX, |m| m[i]);
        let gaps: Vec<u64> = (0..n)
            .map(|i| gap(cars[i].0, i == 0).min(limit(i)))
            .collect();
        let mut masks = vec![0u64; n.div_ceil(64)];
        slow.brake.fill(rng, &mut masks);
        let mut bits: Vec<bool> = (0..n).map(|i| bit(&masks, i)).collect();
        let can_start = |i: usize| cars[i].1 == 0 && gaps[i] >= 1;
        correct(&mut bits, slow, can_start, rng);
        let zone_of = |x: u64| self.zones.iter().find(|z| z.holds(x - 1));
        for z in &self.zones {
            if let Some(pz) = z.p {
                let eligible =
                    |i: usize| zone_of(cars[i].0) == Some(z) && (slow.is_nasch() || !can_start(i));
                correct(&mut bits, &SlowStart::new(self.p, pz), eligible, rng);
            }
        }
        let mut next = vec![None; l];
        let mut left = false;
        for (i, &(x, v)) in cars.iter().enumerate() {
            let cap = zone_of(x)
                .and_then(|z| z.vmax)
                .map_or(vmax, |c| c.min(vmax));
            let v1 = (v as u32 + 1).min(cap) as u64;
            if i == 0 && exit_open && x + v1.min(gaps[0]) > l as u64 {
                left = true;
                continue;
            }
            let mut v2 = v1.min(gaps[i]);
            if v2 > 0 && bits[i] {
                v2 -= 1;
            }
            let to = (x + v2) as usize;
            assert!(next[to - 1].is_none(), "two vehicles on site {to}");
            next[to - 1] = Some(v2 as u8);
        }
        if may_enter && self.sites[0].is_none() {
            let g = next
                .iter()
                .position(|s| s.is_some())
                .map_or(u64::MAX, |j| j as u64 - 1);
            next[0] = Some(g.min(vmax as u64) as u8);
        }
        self.sites = next;
        left
    }
}
