//! Roads of several lanes (`RunParams::lanes`): the rules, the random streams and what is
//! measured lane by lane. Each step a lane-change sub-step, then the NaSch (or slow-to-start)
//! forward update in every lane, on the single-lane kernels; the engine that steps such a road
//! is [`crate::road`].
//!
//! **The rules.** `K` lanes of `L` sites each, lane 0 the right-hand one, lane `K − 1` the
//! left. Each step has two sub-steps, each in parallel over all vehicles from the
//! configuration at the start of the sub-step:
//!
//! 1. *Lane change* (after Rickert, Nagel, Schreckenberg & Latour, Physica A 231 (1996) 534).
//!    For a vehicle with speed `v` at the start of the step, `l = min(v + 1, vmax)`, its gap
//!    `d` in its own lane, and a neighbouring lane `j`, the move to `j` is *safe* when the site
//!    beside it in `j` is empty, the gap ahead from there in `j` is `≥ l`
//!    ([`AheadRule::GapAtLeast`]; `> l` with [`AheadRule::GapAbove`], Rickert's strict form),
//!    and the gap behind that site in `j` is `≥ look_back` (default `vmax`).
//!    * [`LaneRule::Symmetric`]: a vehicle with `d < l` targets a safe neighbouring lane; where
//!      both are safe, the left one on even steps and the right one on odd steps.
//!    * [`LaneRule::KeepRight`]: a vehicle with `d < l` targets the left lane if it is safe;
//!      otherwise any vehicle targets the right lane if it is safe (keep right unless
//!      overtaking).
//!
//!    Each vehicle with a target changes with probability `p_change`. Two vehicles can target
//!    one site only from both sides (three lanes or more): on even steps the one moving left
//!    takes it, on odd steps the one moving right; the other stays. A vehicle changes lane at
//!    its site with its speed.
//! 2. *Forward*: every lane makes one NaSch step (steps 1–4 of §2.2) or slow-to-start step,
//!    exactly as a single-lane ring does. Without passing on the right
//!    ([`LaneChange::pass_on_right`] `false`), a vehicle at site `x` of lane `k < K − 1` counts
//!    as its gap the smaller of its own and `y − x − 1 + w`, where `y` is the site of the first
//!    vehicle of lane `k + 1` at or after `x` and `w` its speed, both at the start of the
//!    forward sub-step (`y = x`: `w − 1`, at least 0): it stays behind where that vehicle
//!    would be without braking, so it never draws level with it. Everything of the step that
//!    reads a gap (slowing to it, the slow-to-start model's "can start") reads this one.
//!
//! Steps are counted from 0 at the start of the warm-up. On an open road every lane has its
//! own entry and exit ([`crate::open`]'s rules, the same `α` and `β`); what the lane change
//! sees at the road's ends, and its draws there, are [`crate::open_lanes`]'s.
//!
//! **Random words.** Lane `k` has its own generator, the unit's ChaCha8 stream from word
//! `k · 2^64` on ([`lane_rng`]): it places the lane's vehicles at the start and draws the
//! lane's brake words, one per 64 vehicles in the lane's order (from its vehicle 0, as on one
//! lane). The lane changes draw from the same stream at word `15 · 2^64`: one Bernoulli
//! (`p_change`) bit per vehicle with a target, 64 at a time ([`BrakeMasks`]), in lane order
//! and, within a lane, in vehicle order; none when `p_change` is 0 or 1. So lane 0 with
//! `p_change = 0` is the single-lane ring of its vehicles, byte for byte.
//!
//! **Vehicle order.** A lane's vehicle 0 stays vehicle 0 while it is in the lane; when it
//! leaves, the first vehicle at or after its site (cyclically, after the changes) takes over.
//! Vehicle `N_k` of lane `k` at the start is `⌊(k + 1) N / K⌋ − ⌊k N / K⌋`.

use crate::{BrakeMasks, Histogram};
use rand_chacha::ChaCha8Rng;

/// Most lanes a road may have.
pub const MAX_LANES: u32 = 8;

/// Segment of the unit's stream the lane changes draw from (lanes use segments `0..MAX_LANES`).
const CHANGE_SEGMENT: u128 = 15;

/// A road's lanes and how vehicles change between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes {
    /// Lanes `K`, `1..=`[`MAX_LANES`]; 1 is the single-lane road.
    pub count: u32,
    /// The lane-change sub-step.
    pub change: LaneChange,
}

impl Lanes {
    /// One lane: the road of every run before lanes existed.
    pub const ONE: Lanes = Lanes {
        count: 1,
        change: LaneChange::NONE,
    };
}

impl Default for Lanes {
    fn default() -> Self {
        Lanes::ONE
    }
}

/// The lane-change sub-step's parameters (the module docs state the rules).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneChange {
    /// Probability that a vehicle with a target changes, `[0, 1]`.
    pub p_change: f64,
    /// Symmetric or keep-right.
    pub rule: LaneRule,
    /// How the gap ahead in the target lane compares with `l`.
    pub ahead: AheadRule,
    /// Empty sites needed behind the target site; `None`: `vmax`.
    pub look_back: Option<u32>,
    /// Whether a vehicle may pass the vehicles of the lane to its left (`false`: no passing on
    /// the right, the forward rule of the module docs).
    pub pass_on_right: bool,
}

impl LaneChange {
    /// No lane changes.
    pub const NONE: LaneChange = LaneChange {
        p_change: 0.0,
        rule: LaneRule::Symmetric,
        ahead: AheadRule::GapAtLeast,
        look_back: None,
        pass_on_right: true,
    };
}

impl LaneChange {
    /// Whether a move of a vehicle wanting `l` sites to a site described by `b` is safe, for
    /// a road of largest speed `vmax` (the default `look_back`).
    pub(crate) fn safe(&self, b: Beside, l: u64, vmax: u32) -> bool {
        let ahead = match self.ahead {
            AheadRule::GapAtLeast => b.ahead >= l,
            AheadRule::GapAbove => b.ahead > l,
        };
        !b.occupied && ahead && b.behind >= self.look_back.unwrap_or(vmax) as u64
    }

    /// The lane a vehicle of lane `k` of `lanes` targets at step `t`, its own gap being short
    /// of `l` or not; `safe(j)` says whether the move to lane `j` is safe (asked only about
    /// lanes the vehicle wants).
    pub(crate) fn target(
        &self,
        (t, k, lanes): (u64, usize, usize),
        short: bool,
        mut safe: impl FnMut(usize) -> bool,
    ) -> Option<usize> {
        // Left only to overtake; right to overtake (symmetric) or whenever safe (keep right).
        let wants_left = short;
        let wants_right = short || self.rule == LaneRule::KeepRight;
        let left = (wants_left && k + 1 < lanes && safe(k + 1)).then_some(k + 1);
        let right = (wants_right && k > 0 && safe(k - 1)).then(|| k - 1);
        match self.rule {
            LaneRule::Symmetric if t.is_multiple_of(2) => left.or(right),
            LaneRule::Symmetric => right.or(left),
            LaneRule::KeepRight => left.or(right),
        }
    }
}

/// Where a site of a lane stands among the lane's vehicles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Beside {
    pub occupied: bool,
    /// Empty sites ahead of the site.
    pub ahead: u64,
    /// Empty sites behind it.
    pub behind: u64,
}

impl Beside {
    /// An occupied site.
    pub const OCCUPIED: Beside = Beside {
        occupied: true,
        ahead: 0,
        behind: 0,
    };
}

/// A vehicle's move to another lane, decided for this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Move {
    pub from: usize,
    /// Index in its lane.
    pub vehicle: usize,
    pub to: usize,
    /// Its site.
    pub site: u64,
}

/// The moves of one lane-change sub-step: those wanted, in lane order and within a lane in
/// vehicle order, then [`Decisions::settle`]d.
pub(crate) struct Decisions {
    pub wanted: Vec<Move>,
    draw: BrakeMasks,
    p_change: f64,
    masks: Vec<u64>,
}

impl Decisions {
    pub fn new(p_change: f64) -> Decisions {
        Decisions {
            wanted: Vec::new(),
            draw: BrakeMasks::new(p_change),
            p_change,
            masks: Vec::new(),
        }
    }

    /// Keeps the wanted moves that draw a change (one `p_change` bit each, in order, from
    /// `rng`; none drawn at `p_change = 1`) and win their site at step `t` (two moves onto one
    /// site: on even steps the one to the left).
    pub fn settle(&mut self, t: u64, rng: &mut ChaCha8Rng) {
        if self.p_change < 1.0 {
            self.masks.clear();
            self.masks.resize(self.wanted.len().div_ceil(64), 0);
            self.draw.fill(rng, &mut self.masks);
            let masks = &self.masks;
            let mut n = 0;
            self.wanted.retain(|_| {
                let keep = masks[n / 64] >> (n % 64) & 1 == 1;
                n += 1;
                keep
            });
        }
        self.resolve(t);
    }

    /// Drops the losers of two moves onto one site.
    fn resolve(&mut self, t: u64) {
        // Moves onto one site come from both sides of its lane: sort by (lane, site).
        if self.wanted.len() < 2 || !self.wanted.iter().any(|m| m.to != m.from + 1) {
            return;
        }
        let w = &self.wanted;
        let mut order: Vec<usize> = (0..w.len()).collect();
        order.sort_by_key(|&i| (w[i].to, w[i].site, w[i].from));
        let mut lose = vec![false; w.len()];
        for pair in order.windows(2) {
            let (a, b) = (w[pair[0]], w[pair[1]]);
            if a.to == b.to && a.site == b.site {
                // `a` comes from the lane on the right (moving left), `b` from the left.
                let loser = if t.is_multiple_of(2) {
                    pair[1]
                } else {
                    pair[0]
                };
                lose[loser] = true;
            }
        }
        let mut n = 0;
        self.wanted.retain(|_| {
            let keep = !lose[n];
            n += 1;
            keep
        });
    }
}

/// Which lanes a vehicle targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneRule {
    /// Either neighbouring lane, when the own gap is short.
    Symmetric,
    /// Left to overtake, right whenever safe.
    KeepRight,
}

/// The condition on the gap ahead in the target lane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AheadRule {
    /// `gap ≥ l`.
    GapAtLeast,
    /// `gap > l` (Rickert et al.).
    GapAbove,
}

/// Lane `lane`'s generator: the unit's stream ([`crate::unit_rng`]) from word `lane · 2^64`.
pub fn lane_rng(seed: u64, stream: u64, lane: u32) -> ChaCha8Rng {
    segment_rng(seed, stream, lane as u128)
}

fn segment_rng(seed: u64, stream: u64, segment: u128) -> ChaCha8Rng {
    let mut rng = crate::unit_rng(seed, stream);
    rng.set_word_pos(segment << 64);
    rng
}

/// The lane-change generator of a unit.
pub(crate) fn change_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    segment_rng(seed, stream, CHANGE_SEGMENT)
}

/// Vehicles of lane `k` at the start: `⌊(k + 1) N / K⌋ − ⌊k N / K⌋`.
pub fn vehicles_in_lane(vehicles: u64, lanes: u32, k: u32) -> u64 {
    let at = |k: u64| (k as u128 * vehicles as u128 / lanes as u128) as u64;
    at(k as u64 + 1) - at(k as u64)
}

/// What a road of several lanes measured lane by lane (exact integers).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LanesMeasure {
    /// Measured steps.
    pub steps: u64,
    /// Lane changes during the measured steps.
    pub changes: u64,
    /// Lane `k`'s observables, lanes in order.
    pub lanes: Vec<LaneMeasure>,
    /// With slow vehicles ([`crate::kinds`]), each kind's observables over all lanes: the
    /// road's vehicles, then the slow ones; empty for a road of one kind.
    pub kinds: Vec<crate::KindMeasure>,
    /// An open road ([`crate::open_lanes`]): each lane's histograms and sums are of its
    /// window, its flux the current through its exit.
    pub open: bool,
}

/// One lane's observables, over the samples (histograms, sums) or the measured steps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LaneMeasure {
    /// Gaps in the lane, one count per vehicle per sample.
    pub gap: Histogram,
    /// Distances between jams within the lane.
    pub jam: Histogram,
    /// Speeds.
    pub speed: Histogram,
    /// Time headways at the lane's detectors (`RunParams::detectors`, at the road's sites
    /// `k L / n`), every measured step.
    pub time_headway: Histogram,
    /// Σ over samples of the sites moved by the lane's vehicles.
    pub displacement: u128,
    /// Σ over samples of the lane's vehicles at speed 0.
    pub jammed: u128,
    /// Σ over samples of the vehicles in the lane.
    pub vehicles: u128,
    /// Σ over measured steps of the vehicles in the lane (before the lane changes).
    pub vehicle_steps: u128,
    /// Vehicles that left the lane during the measured steps.
    pub changes_out: u64,
    /// On an open road, the lane's vehicles through its exit during the measured steps.
    pub exits: u64,
}

impl LanesMeasure {
    /// Lane `k`'s flux: on a ring `Σ v / L` per sample ([`LaneMeasure::flux`], lanes of
    /// `length` sites, `samples` samples), on an open road the vehicles through its exit per
    /// step.
    pub fn flux(&self, k: usize, length: u64, samples: u64) -> f64 {
        let lane = &self.lanes[k];
        match self.open {
            true => lane.exits as f64 / self.steps as f64,
            false => lane.flux(length, samples),
        }
    }

    /// Lane changes per vehicle per step.
    pub fn change_rate(&self) -> f64 {
        let v: u128 = self.lanes.iter().map(|l| l.vehicle_steps).sum();
        self.changes as f64 / v as f64
    }
}

impl LaneMeasure {
    /// The lane's flux `Σ v / L` per sample, for a lane of `length` sites and `samples` samples.
    pub fn flux(&self, length: u64, samples: u64) -> f64 {
        self.displacement as f64 / (length as f64 * samples as f64)
    }

    /// The lane's density `N_k / L`, averaged over samples (on an open road, `length` is its
    /// window's sites).
    pub fn density(&self, length: u64, samples: u64) -> f64 {
        self.vehicles as f64 / (length as f64 * samples as f64)
    }

    /// Lane changes out of the lane per vehicle in it per step.
    pub fn change_rate(&self) -> f64 {
        self.changes_out as f64 / self.vehicle_steps as f64
    }
}
