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
//! Steps are counted from 0 at the start of the warm-up.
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

use crate::Histogram;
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
}

impl LanesMeasure {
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

    /// The lane's density `N_k / L`, averaged over samples.
    pub fn density(&self, length: u64, samples: u64) -> f64 {
        self.vehicles as f64 / (length as f64 * samples as f64)
    }

    /// Lane changes out of the lane per vehicle in it per step.
    pub fn change_rate(&self) -> f64 {
        self.changes_out as f64 / self.vehicle_steps as f64
    }
}
