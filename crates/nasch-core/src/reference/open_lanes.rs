//! An open road of several lanes site by site, straight from the rules of [`crate::lanes`] and
//! [`crate::open_lanes`]: the oracle of its engine. Each lane is a [`ReferenceRoad`]; a lane
//! change is found by walking the lanes' sites.

use super::lanes::{choose, safe, settle};
use super::ReferenceRoad;
use crate::lanes::{change_rng, lane_rng};
use crate::{Boundary, BrakeMasks, LaneChange, RunParams, SlowStart, Update};
use rand_chacha::ChaCha8Rng;

/// A gap that no speed reaches: no vehicle ahead (or behind) to the road's end.
const UNBOUNDED: u64 = u64::MAX / 2;

/// The lanes of an open road, lane 0 the right-hand one.
#[derive(Clone, Debug)]
pub struct ReferenceOpenLanes {
    roads: Vec<ReferenceRoad>,
    change: LaneChange,
    vmax: u32,
    slow: SlowStart,
    exit: BrakeMasks,
    entry: BrakeMasks,
    rngs: Vec<ChaCha8Rng>,
    change_rng: ChaCha8Rng,
    t: u64,
}

impl ReferenceOpenLanes {
    /// The empty road of `params`; `None` unless it is an open road of NaSch or slow-to-start.
    pub fn new(params: &RunParams) -> Option<ReferenceOpenLanes> {
        let (Boundary::Open(b), Update::Parallel { vmax, p, p0 }) =
            (params.boundary, params.model.update())
        else {
            return None;
        };
        let k = params.lanes.count;
        Some(ReferenceOpenLanes {
            roads: (0..k)
                .map(|_| ReferenceRoad::new(params.length as usize))
                .collect(),
            change: params.lanes.change,
            vmax,
            slow: SlowStart::new(p, p0),
            exit: BrakeMasks::new(b.beta),
            entry: BrakeMasks::new(b.alpha),
            rngs: (0..k)
                .map(|j| lane_rng(params.seed, params.stream, j))
                .collect(),
            change_rng: change_rng(params.seed, params.stream),
            t: 0,
        })
    }

    /// Lane `k`'s vehicles (site `1..=L`, speed), front first.
    pub fn lane(&self, k: usize) -> Vec<(u64, u8)> {
        self.roads[k].vehicles()
    }

    fn length(&self) -> u64 {
        self.roads[0].sites.len() as u64
    }

    fn at(&self, k: usize, x: u64) -> Option<u8> {
        self.roads[k].sites[x as usize - 1]
    }

    /// Empty sites ahead of site `x` of lane `k`; unbounded if none is occupied up to site `L`.
    fn ahead(&self, k: usize, x: u64) -> u64 {
        match (x + 1..=self.length()).find(|&y| self.at(k, y).is_some()) {
            Some(y) => y - x - 1,
            None => UNBOUNDED,
        }
    }

    /// Empty sites behind site `x` of lane `k`; unbounded if none is occupied down to site 1.
    fn behind(&self, k: usize, x: u64) -> u64 {
        match (1..x).rev().find(|&y| self.at(k, y).is_some()) {
            Some(y) => x - y - 1,
            None => UNBOUNDED,
        }
    }

    fn safe(&self, j: usize, x: u64, l: u64) -> bool {
        let empty = self.at(j, x).is_none();
        safe(
            &self.change,
            self.vmax,
            l,
            (empty, self.ahead(j, x), self.behind(j, x)),
        )
    }

    /// The lane the vehicle at site `x` of lane `k` targets this step.
    fn target(&self, k: usize, x: u64) -> Option<usize> {
        let v = self.at(k, x)? as u64;
        let l = (v + 1).min(self.vmax as u64);
        let short = self.ahead(k, x) < l;
        let lanes = self.roads.len();
        let left = (k + 1 < lanes && self.safe(k + 1, x, l)).then_some(k + 1);
        let right = (k > 0 && self.safe(k - 1, x, l)).then(|| k - 1);
        choose(self.change.rule, self.t, short, (left, right))
    }

    /// The lane-change sub-step; returns the number of vehicles that changed.
    fn change_lanes(&mut self) -> usize {
        if self.change.p_change == 0.0 {
            return 0;
        }
        let mut wanted = Vec::new();
        for k in 0..self.roads.len() {
            for (x, _) in self.lane(k) {
                if let Some(j) = self.target(k, x) {
                    wanted.push((k, x, j));
                }
            }
        }
        let taken = settle(wanted, self.change.p_change, &mut self.change_rng, self.t);
        for &(k, x, j) in &taken {
            let v = self.roads[k].sites[x as usize - 1].take();
            let to = &mut self.roads[j].sites[x as usize - 1];
            assert!(to.is_none(), "two vehicles on lane {j} site {x}");
            *to = v;
        }
        taken.len()
    }

    /// Without passing on the right, the gap each vehicle of lane `k` (front first) may read:
    /// `d + w − 1` (at least 0) for the first vehicle of lane `k + 1` at or `d` sites after its
    /// site, with speed `w`; unbounded without one.
    fn limits(&self, k: usize) -> Option<Vec<u64>> {
        if self.change.pass_on_right || k + 1 >= self.roads.len() {
            return None;
        }
        let l = self.length();
        let limits = self
            .lane(k)
            .iter()
            .map(|&(x, _)| {
                (x..=l)
                    .find_map(|y| {
                        self.at(k + 1, y)
                            .map(|w| (y - x + w as u64).saturating_sub(1))
                    })
                    .unwrap_or(UNBOUNDED)
            })
            .collect();
        Some(limits)
    }

    /// One step: the lane changes, then each lane's forward step from the right-hand lane on
    /// (its own words). Returns the lane changes and whether a vehicle left each lane.
    pub fn step(&mut self) -> (usize, Vec<bool>) {
        let changed = self.change_lanes();
        let mut left = Vec::new();
        for k in 0..self.roads.len() {
            let limits = self.limits(k);
            let ends = (&self.exit, &self.entry);
            let rng = &mut self.rngs[k];
            let road = &mut self.roads[k];
            left.push(road.step_limited(self.vmax, &self.slow, ends, limits.as_deref(), rng));
        }
        self.t += 1;
        (changed, left)
    }
}
