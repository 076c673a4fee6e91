//! A road of several lanes (or with slow vehicles) site by site, straight from the rules of
//! [`crate::lanes`] and [`crate::kinds`]: the oracle of its engine. Each lane is a lattice of sites holding a speed or nothing; a lane
//! change is found by walking the lattice, and each lane's forward step is
//! [`ReferenceRing`]'s.

use super::ReferenceRing;
use crate::lanes::{change_rng, lane_rng};
use crate::road::initial_lane;
use crate::{kinds::SLOW, SlowVehicles};
use crate::{AheadRule, BrakeMasks, LaneChange, LaneRule, Ring, RunParams, SlowStart, Update};
use rand_chacha::ChaCha8Rng;

/// Lanes of sites, each with the site of its vehicle 0 (where its brake words start).
#[derive(Clone, Debug)]
pub struct ReferenceLanes {
    sites: Vec<Vec<Option<u8>>>,
    /// Each site's vehicle's kind (where `sites` holds one).
    kind: Vec<Vec<u8>>,
    origin: Vec<u64>,
    change: LaneChange,
    vmax: u32,
    /// The road's braking probability and its slow vehicles.
    p: f64,
    slow_vehicles: Option<SlowVehicles>,
    slow: SlowStart,
    rngs: Vec<ChaCha8Rng>,
    change_rng: ChaCha8Rng,
    t: u64,
}

impl ReferenceLanes {
    /// The road of `params` at its start (the same lanes as the engine's, from the same words).
    /// `None` for the ASEP.
    pub fn new(params: &RunParams) -> Option<ReferenceLanes> {
        let Update::Parallel { vmax, p, p0 } = params.model.update() else {
            return None;
        };
        let k = params.lanes.count;
        let mut rngs: Vec<ChaCha8Rng> = (0..k)
            .map(|j| lane_rng(params.seed, params.stream, j))
            .collect();
        let mut sites = Vec::new();
        let mut origin = Vec::new();
        let rings: Vec<Ring> = (0..k)
            .map(|j| initial_lane(params, j, &mut rngs[j as usize]))
            .collect();
        let counts: Vec<usize> = rings.iter().map(|r| r.vehicles()).collect();
        let kinds = match &params.slow_vehicles {
            Some(s) => crate::kinds::choose(s, &counts, params.seed, params.stream),
            None => counts.iter().map(|&n| vec![0; n]).collect(),
        };
        let mut kind = Vec::new();
        for (ring, kinds) in rings.iter().zip(&kinds) {
            let mut lane = vec![None; params.length as usize];
            let mut of = vec![0; params.length as usize];
            for ((x, &v), &k) in ring.positions().iter().zip(ring.speeds()).zip(kinds) {
                lane[*x as usize] = Some(v);
                of[*x as usize] = k;
            }
            sites.push(lane);
            kind.push(of);
            origin.push(ring.origin());
        }
        Some(ReferenceLanes {
            sites,
            kind,
            origin,
            change: params.lanes.change,
            vmax,
            p,
            slow_vehicles: params.slow_vehicles,
            slow: SlowStart::new(p, p0),
            rngs,
            change_rng: change_rng(params.seed, params.stream),
            t: 0,
        })
    }

    fn length(&self) -> u64 {
        self.sites[0].len() as u64
    }

    /// Lane `k`'s vehicles' sites in its order: from its vehicle 0's site on, cyclically.
    fn order(&self, k: usize) -> Vec<u64> {
        let l = self.length();
        (0..l)
            .map(|d| (self.origin[k] + d) % l)
            .filter(|&x| self.sites[k][x as usize].is_some())
            .collect()
    }

    /// Empty sites ahead of site `x` in lane `k` (at most `L − 1`).
    fn ahead(&self, k: usize, x: u64) -> u64 {
        let l = self.length();
        (1..l)
            .take_while(|d| self.sites[k][((x + d) % l) as usize].is_none())
            .count() as u64
    }

    /// Empty sites behind site `x` in lane `k`.
    fn behind(&self, k: usize, x: u64) -> u64 {
        let l = self.length();
        (1..l)
            .take_while(|d| self.sites[k][((x + l - d) % l) as usize].is_none())
            .count() as u64
    }

    /// Whether a vehicle at site `x` wanting `l` sites may move to lane `j`.
    fn safe(&self, j: usize, x: u64, l: u64) -> bool {
        let empty = self.sites[j][x as usize].is_none();
        safe(
            &self.change,
            self.vmax,
            l,
            (empty, self.ahead(j, x), self.behind(j, x)),
        )
    }

    /// The largest speed of the vehicle at site `x` of lane `k`.
    fn vmax_of(&self, k: usize, x: u64) -> u32 {
        match &self.slow_vehicles {
            Some(s) if self.kind[k][x as usize] == SLOW => s.vmax.min(self.vmax),
            _ => self.vmax,
        }
    }

    /// The lane the vehicle at site `x` of lane `k` targets this step.
    fn target(&self, k: usize, x: u64) -> Option<usize> {
        let v = self.sites[k][x as usize]? as u64;
        let l = (v + 1).min(self.vmax_of(k, x) as u64);
        let short = self.ahead(k, x) < l;
        let lanes = self.sites.len();
        let left = (k + 1 < lanes && self.safe(k + 1, x, l)).then_some(k + 1);
        let right = (k > 0 && self.safe(k - 1, x, l)).then(|| k - 1);
        choose(self.change.rule, self.t, short, (left, right))
    }

    /// The lane-change sub-step; returns the number of vehicles that changed.
    fn change_lanes(&mut self) -> usize {
        if self.change.p_change == 0.0 {
            return 0;
        }
        let lanes = self.sites.len();
        // (from, site, to) of every vehicle with a target, in lane order, then vehicle order.
        let mut wanted: Vec<(usize, u64, usize)> = Vec::new();
        for k in 0..lanes {
            for x in self.order(k) {
                if let Some(j) = self.target(k, x) {
                    wanted.push((k, x, j));
                }
            }
        }
        let taken = settle(wanted, self.change.p_change, &mut self.change_rng, self.t);
        let l = self.length();
        for &(k, x, j) in &taken {
            let v = self.sites[k][x as usize].take();
            assert!(
                self.sites[j][x as usize].is_none(),
                "two vehicles on lane {j} site {x}"
            );
            self.sites[j][x as usize] = v;
            self.kind[j][x as usize] = self.kind[k][x as usize];
        }
        // A lane's vehicle 0: the first vehicle at or after the old one's site.
        for k in 0..lanes {
            if let Some(d) =
                (0..l).find(|d| self.sites[k][((self.origin[k] + d) % l) as usize].is_some())
            {
                self.origin[k] = (self.origin[k] + d) % l;
            }
        }
        taken.len()
    }

    /// One step: the lane changes, then each lane's forward step (its own words).
    pub fn step(&mut self) -> usize {
        let changed = self.change_lanes();
        let l = self.length();
        for k in 0..self.sites.len() {
            let order = self.order(k);
            if order.is_empty() {
                continue;
            }
            let kinds: Vec<u8> = order.iter().map(|&x| self.kind[k][x as usize]).collect();
            let is_slow: Vec<bool> = kinds.iter().map(|&c| c == SLOW).collect();
            let mut lane = ReferenceRing {
                speeds: order
                    .iter()
                    .map(|&x| self.sites[k][x as usize].unwrap_or(0))
                    .collect(),
                occupied: self.sites[k].iter().map(|s| s.is_some()).collect(),
                positions: order,
            };
            let limits = self.limits(k);
            let slow_vehicles = self
                .slow_vehicles
                .as_ref()
                .map(|s| (self.p, s, &is_slow[..]));
            let rng = &mut self.rngs[k];
            lane.step_road(self.vmax, &self.slow, limits.as_deref(), slow_vehicles, rng);
            self.sites[k] = vec![None; l as usize];
            for ((&x, &v), &c) in lane.positions.iter().zip(&lane.speeds).zip(&kinds) {
                assert!(
                    self.sites[k][x as usize].is_none(),
                    "two vehicles on site {x}"
                );
                self.sites[k][x as usize] = Some(v);
                self.kind[k][x as usize] = c;
            }
            self.origin[k] = lane.positions[0];
        }
        self.t += 1;
        changed
    }

    /// Without passing on the right, the gap each vehicle of lane `k` (in its order) may read:
    /// `d + w − 1` (at least 0) for the first vehicle of lane `k + 1` at or `d` sites after its
    /// site, with speed `w`, site by site as the forward sub-step starts.
    fn limits(&self, k: usize) -> Option<Vec<u64>> {
        let left = self.sites.get(k + 1)?;
        if self.change.pass_on_right || left.iter().all(|s| s.is_none()) {
            return None;
        }
        let l = self.length();
        let limits = self
            .order(k)
            .iter()
            .map(|&x| {
                let (d, w) = (0..l)
                    .find_map(|d| left[((x + d) % l) as usize].map(|w| (d, w as u64)))
                    .unwrap_or((l, 0));
                (d + w).saturating_sub(1)
            })
            .collect();
        Some(limits)
    }

    /// Lane `k` as the engine stores it: a [`Ring`] from its vehicle 0.
    pub fn lane(&self, k: usize) -> Ring {
        let l = self.length();
        let order = self.order(k);
        let n = order.len();
        Ring {
            length: l,
            gaps: (0..n)
                .map(|i| ((order[(i + 1) % n] + 2 * l - order[i] - 1) % l) as u32)
                .collect(),
            speeds: order
                .iter()
                .map(|&x| self.sites[k][x as usize].unwrap_or(0))
                .collect(),
            origin: self.origin[k],
        }
    }

    /// Lane `k`'s vehicles' kinds in its order (as [`ReferenceLanes::lane`]'s).
    pub fn kinds(&self, k: usize) -> Vec<u8> {
        self.order(k)
            .iter()
            .map(|&x| self.kind[k][x as usize])
            .collect()
    }

    /// Vehicles per lane.
    pub fn counts(&self) -> Vec<usize> {
        self.sites
            .iter()
            .map(|s| s.iter().filter(|x| x.is_some()).count())
            .collect()
    }
}

/// Whether a move of a vehicle wanting `l` sites to a site is safe: the site `empty`, `ahead`
/// and `behind` empty sites beside it in the target lane.
pub(super) fn safe(
    change: &LaneChange,
    vmax: u32,
    l: u64,
    (empty, ahead, behind): (bool, u64, u64),
) -> bool {
    let look_back = change.look_back.unwrap_or(vmax) as u64;
    let room = match change.ahead {
        AheadRule::GapAtLeast => ahead >= l,
        AheadRule::GapAbove => ahead > l,
    };
    empty && room && behind >= look_back
}

/// The lane a vehicle targets at step `t` under `rule`, its own gap `short` of `l` or not,
/// given the safe lanes to its left and right.
pub(super) fn choose(
    rule: LaneRule,
    t: u64,
    short: bool,
    (left, right): (Option<usize>, Option<usize>),
) -> Option<usize> {
    match rule {
        LaneRule::Symmetric if !short => None,
        LaneRule::Symmetric if t.is_multiple_of(2) => left.or(right),
        LaneRule::Symmetric => right.or(left),
        LaneRule::KeepRight => left.filter(|_| short).or(right),
    }
}

/// Of the `wanted` moves `(from, site, to)` (in lane order, then vehicle order), those that draw
/// a change (`p_change`, one bit each from `rng`, none at 1) and win their site at step `t`
/// (two onto one site: the one moving left on even steps).
pub(super) fn settle(
    mut wanted: Vec<(usize, u64, usize)>,
    p_change: f64,
    rng: &mut ChaCha8Rng,
    t: u64,
) -> Vec<(usize, u64, usize)> {
    if p_change < 1.0 {
        let mut masks = vec![0u64; wanted.len().div_ceil(64)];
        BrakeMasks::new(p_change).fill(rng, &mut masks);
        let mut i = 0;
        wanted.retain(|_| {
            i += 1;
            super::bit(&masks, i - 1)
        });
    }
    let even = t.is_multiple_of(2);
    wanted
        .iter()
        .copied()
        .filter(|&(k, x, j)| {
            let rival = wanted
                .iter()
                .any(|&(k2, x2, j2)| j2 == j && x2 == x && k2 != k);
            let moving_left = j == k + 1;
            !rival || moving_left == even
        })
        .collect()
}
