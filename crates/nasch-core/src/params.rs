//! Plain run parameters and their validation.

use crate::{Boundary, Initial, Lanes, Model, Observe, SlowVehicles, Update, Zone};
use std::fmt;

/// Largest ring length: gaps are stored as `u32`, so `L − 1` must fit in one.
pub const MAX_LENGTH: u64 = u32::MAX as u64;
/// Largest `vmax`: speeds are stored as `u8`.
pub const MAX_VMAX: u32 = 255;

/// Everything that defines one unit of work: one ring, one random stream.
#[derive(Clone, Debug, PartialEq)]
pub struct RunParams {
    /// The update rule and its parameters.
    pub model: Model,
    /// Number of sites `L` of the ring.
    pub length: u64,
    /// Number of vehicles `N`, `0 < N ≤ L`.
    pub vehicles: u64,
    /// Steps (time units for the ASEP) discarded before measuring.
    pub warmup: u64,
    /// Steps measured after the warm-up.
    pub steps: u64,
    /// Observables are sampled after every `sample_every`-th measured step.
    pub sample_every: u64,
    /// Seed of the run; with `stream` it names the ChaCha8 stream ([`crate::unit_rng`]).
    pub seed: u64,
    /// Stream index, one per independent unit of work (series × replica).
    pub stream: u64,
    /// Time headways: the number of detectors, on the bonds `k·L/n → k·L/n + 1` (`n` must
    /// divide `L`); `None` measures none. Every step of the measurement is observed. On a
    /// road of several lanes (or with slow vehicles) each lane has its detectors at the road's
    /// own sites, and a vehicle crosses from its site less its speed (lane changes are
    /// sideways); on one lane of one kind in vehicle 0's frame, as published.
    pub detectors: Option<u64>,
    /// The configuration the ring starts from.
    pub initial: Initial,
    /// A ring, or an open road (then `vehicles` is 0 and `initial` random: the road starts
    /// empty; `detectors` divide the bulk window instead of the ring).
    pub boundary: Boundary,
    /// Stretches of road with their own `p` and/or `vmax` ([`Zone`]), in any order, not
    /// overlapping; empty for a road alike everywhere. NaSch and slow-to-start only.
    pub zones: Vec<Zone>,
    /// A ring's windows, named detector sites and site profile ([`Observe`]); the default
    /// observes nothing site by site.
    pub observe: Observe,
    /// The road's lanes and lane changes ([`Lanes`]; [`Lanes::ONE`]: one lane). With several,
    /// `vehicles` counts all lanes' (`N ≤ K · L`), `length` is one lane's.
    pub lanes: Lanes,
    /// Slow vehicles among the road's ([`SlowVehicles`]; `None`: one kind). NaSch and
    /// slow-to-start on a ring, with one lane or several.
    pub slow_vehicles: Option<SlowVehicles>,
}

/// Most zones one road may have.
pub const MAX_ZONES: usize = 255;

/// Most time-headway detectors one ring may have (8 bytes each).
pub const MAX_DETECTORS: u64 = 1 << 24;

/// A parameter outside the engine's domain; the message says what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name, as in [`RunParams`] (`"length"`, `"p"`, …).
    pub field: &'static str,
    /// What is wrong with it and what is allowed.
    pub message: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for ParamError {}

fn err(field: &'static str, message: String) -> Result<(), ParamError> {
    Err(ParamError { field, message })
}

impl RunParams {
    /// Checks every parameter; the engine runs only on parameters that pass.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.length == 0 || self.length > MAX_LENGTH {
            return err(
                "length",
                format!(
                    "ring length must be between 1 and {MAX_LENGTH}, got {}",
                    self.length
                ),
            );
        }
        if let Boundary::Open(b) = self.boundary {
            if self.slow_vehicles.is_some() {
                return err(
                    "slow_vehicles",
                    "slow vehicles run on a ring (an open road has one kind of vehicle)".into(),
                );
            }
            if self.lanes != Lanes::ONE {
                self.validate_lanes()?;
            }
            return self.validate_open(&b);
        }
        if self.lanes != Lanes::ONE {
            self.validate_lanes()?;
        }
        if let Some(slow) = &self.slow_vehicles {
            self.validate_slow(slow)?;
        }
        let room = self.length * self.lanes.count.max(1) as u64;
        if self.vehicles == 0 || self.vehicles > room {
            if self.lanes.count > 1 {
                return err(
                    "vehicles",
                    format!(
                        "number of vehicles must be between 1 and the sites of all {} lanes \
                         ({room}), got {}",
                        self.lanes.count, self.vehicles
                    ),
                );
            }
            return err(
                "vehicles",
                format!(
                    "number of vehicles must be between 1 and the ring length {}, got {}",
                    self.length, self.vehicles
                ),
            );
        }
        self.validate_common()
    }

    /// What rings and open roads share: the model's parameters, the zones and the schedule.
    fn validate_common(&self) -> Result<(), ParamError> {
        self.validate_zones()?;
        if let Update::Parallel { vmax, p, .. } = self.model.update() {
            if vmax == 0 || vmax > MAX_VMAX {
                return err(
                    "vmax",
                    format!("vmax must be between 1 and {MAX_VMAX}, got {vmax}"),
                );
            }
            if !(0.0..=1.0).contains(&p) {
                return err(
                    "p",
                    format!("braking probability p must be in [0, 1], got {p}"),
                );
            }
        }
        if let Some(p0) = self.model.p0() {
            if !(0.0..=1.0).contains(&p0) {
                return err(
                    "p0",
                    format!(
                        "braking probability p0 of a vehicle at rest must be in [0, 1], got {p0}"
                    ),
                );
            }
        }
        if self.sample_every == 0 {
            return err("sample_every", "must be at least 1".into());
        }
        if self.steps < self.sample_every {
            return err(
                "steps",
                format!(
                    "at least one sample is needed: steps ({}) must be >= sample_every ({})",
                    self.steps, self.sample_every
                ),
            );
        }
        if let (Some(n), Boundary::Ring) = (self.detectors, self.boundary) {
            if n == 0 {
                return err(
                    "detectors",
                    "the detector set is empty: give at least 1 detector".into(),
                );
            }
            if n > self.length.min(MAX_DETECTORS) || !self.length.is_multiple_of(n) {
                return err(
                    "detectors",
                    format!(
                        "the number of detectors must divide the ring length {} (equal spacing) \
                         and be at most {}, got {n}",
                        self.length,
                        self.length.min(MAX_DETECTORS)
                    ),
                );
            }
        }
        self.validate_observe()?;
        if self.warmup.checked_add(self.steps).is_none() {
            return err("warmup", "warmup + steps overflows a 64-bit counter".into());
        }
        Ok(())
    }

    /// An open road's parameters ([`crate::open`]).
    fn validate_open(&self, b: &crate::model::OpenBoundary) -> Result<(), ParamError> {
        use crate::model::MAX_OPEN_LENGTH;
        if self.model.update() == Update::RandomSequential {
            return err(
                "boundary",
                "an open road runs NaSch or the slow-to-start model, not the ASEP".into(),
            );
        }
        if self.length < 2 || self.length > MAX_OPEN_LENGTH {
            return err(
                "length",
                format!(
                    "an open road has 2 to {MAX_OPEN_LENGTH} sites, got {}",
                    self.length
                ),
            );
        }
        for (field, x, what) in [("alpha", b.alpha, "entry"), ("beta", b.beta, "exit")] {
            if !(0.0..=1.0).contains(&x) {
                return err(
                    field,
                    format!("the {what} probability {field} must be in [0, 1], got {x}"),
                );
            }
        }
        if self.vehicles != 0 || self.initial != Initial::Random {
            return err(
                "vehicles",
                "an open road starts empty: no vehicles and no initial state to give".into(),
            );
        }
        if b.first_site == 0
            || b.sites == 0
            || b.first_site.saturating_add(b.sites) > self.length + 1
        {
            return err(
                "window",
                format!(
                    "the bulk window (first_site {}, {} sites) must lie within sites 1..={} \
                     of the road",
                    b.first_site, b.sites, self.length
                ),
            );
        }
        if let Some(n) = self.detectors {
            if n == 0 || n > b.sites.min(MAX_DETECTORS) || !b.sites.is_multiple_of(n) {
                return err(
                    "detectors",
                    format!(
                        "the number of detectors must divide the window's {} sites (equal \
                         spacing) and be 1 to {}, got {n}",
                        b.sites,
                        b.sites.min(MAX_DETECTORS)
                    ),
                );
            }
        }
        self.validate_common()
    }

    /// A road of several lanes ([`Lanes`]): NaSch or slow-to-start, on a ring or an open road,
    /// the lane change's parameters in range, and what one lane observes only on one lane.
    fn validate_lanes(&self) -> Result<(), ParamError> {
        use crate::MAX_LANES;
        let l = &self.lanes;
        if l.count == 0 || l.count > MAX_LANES {
            return err(
                "lanes",
                format!("lanes must be between 1 and {MAX_LANES}, got {}", l.count),
            );
        }
        let p = l.change.p_change;
        if !(0.0..=1.0).contains(&p) {
            return err(
                "p_change",
                format!("the lane-change probability p_change must be in [0, 1], got {p}"),
            );
        }
        if self.model.update() == Update::RandomSequential {
            return err(
                "lanes",
                "lanes and lane changes are for NaSch and the slow-to-start model, not the ASEP"
                    .into(),
            );
        }
        if let Some(what) = self.one_lane_of_one_kind() {
            return err(
                "lanes",
                format!("{what} are measured on one lane only (lanes = 1), not on several"),
            );
        }
        Ok(())
    }

    /// What the road has that is for one lane of one kind of vehicle only (the first of zones
    /// and windows it has).
    fn one_lane_of_one_kind(&self) -> Option<&'static str> {
        [
            (!self.zones.is_empty(), "zones"),
            (
                !self.observe.is_empty(),
                "windows, detector sites and profiles",
            ),
        ]
        .into_iter()
        .find_map(|(on, what)| on.then_some(what))
    }

    /// Slow vehicles: a fraction in `[0, 1]`, a `vmax` in `1..=` the road's, a `p` in
    /// `[0, 1]`; NaSch or slow-to-start, without zones or what one kind observes only.
    fn validate_slow(&self, slow: &SlowVehicles) -> Result<(), ParamError> {
        let f = slow.fraction;
        if !(0.0..=1.0).contains(&f) {
            return err(
                "slow_fraction",
                format!("the fraction of slow vehicles must be in [0, 1], got {f}"),
            );
        }
        let Update::Parallel { vmax, .. } = self.model.update() else {
            return err(
                "slow_vehicles",
                "slow vehicles are for NaSch and the slow-to-start model, not the ASEP".into(),
            );
        };
        if slow.vmax == 0 || slow.vmax > vmax {
            return err(
                "slow_vmax",
                format!(
                    "the slow vehicles' vmax must be between 1 and the road's vmax = {vmax}, got {}",
                    slow.vmax
                ),
            );
        }
        if let Some(p) = slow.p.filter(|p| !(0.0..=1.0).contains(p)) {
            return err(
                "slow_p",
                format!("the slow vehicles' braking probability must be in [0, 1], got {p}"),
            );
        }
        if let Some(what) = self.one_lane_of_one_kind() {
            return err(
                "slow_vehicles",
                format!("{what} are for a road of one kind of vehicle, not with slow vehicles"),
            );
        }
        Ok(())
    }

    /// The zones: on the road, not overlapping, with `p` in `[0, 1]` and `vmax` in
    /// `1..=` the road's; the ASEP has none.
    fn validate_zones(&self) -> Result<(), ParamError> {
        if self.zones.is_empty() {
            return Ok(());
        }
        let Update::Parallel { vmax, .. } = self.model.update() else {
            return err(
                "zone",
                "zones are for NaSch and the slow-to-start model, not the ASEP".into(),
            );
        };
        if self.zones.len() > MAX_ZONES {
            return err(
                "zone",
                format!(
                    "at most {MAX_ZONES} zones on a road, got {}",
                    self.zones.len()
                ),
            );
        }
        for (i, z) in self.zones.iter().enumerate() {
            let name = i + 1;
            if z.first_site == 0
                || z.sites == 0
                || z.first_site.saturating_add(z.sites) > self.length + 1
            {
                return err(
                    "zone",
                    format!(
                        "zone {name} (first_site {}, {} sites) must lie within sites 1..={} of \
                         the road, at least 1 site long",
                        z.first_site, z.sites, self.length
                    ),
                );
            }
            if let Some(p) = z.p.filter(|p| !(0.0..=1.0).contains(p)) {
                return err(
                    "zone",
                    format!("zone {name}: braking probability p must be in [0, 1], got {p}"),
                );
            }
            if let Some(v) = z.vmax.filter(|&v| v == 0 || v > vmax) {
                return err(
                    "zone",
                    format!(
                        "zone {name}: vmax must be between 1 and the road's vmax {vmax}, got {v}"
                    ),
                );
            }
        }
        let mut order: Vec<(usize, &Zone)> = self.zones.iter().enumerate().collect();
        order.sort_by_key(|(_, z)| z.first_site);
        for w in order.windows(2) {
            let ((i, a), (j, b)) = (w[0], w[1]);
            if a.first_site + a.sites > b.first_site {
                return err(
                    "zone",
                    format!(
                        "zones {} (sites {}..={}) and {} (sites {}..={}) overlap: a site \
                         belongs to one zone at most",
                        i + 1,
                        a.first_site,
                        a.first_site + a.sites - 1,
                        j + 1,
                        b.first_site,
                        b.first_site + b.sites - 1
                    ),
                );
            }
        }
        Ok(())
    }

    /// The windows, detector sites and profile of [`RunParams::observe`]: on a ring, within
    /// its sites.
    fn validate_observe(&self) -> Result<(), ParamError> {
        use crate::sites::{MAX_DETECTOR_SITES, MAX_PROFILE_LENGTH, MAX_WINDOWS};
        let o = &self.observe;
        if o.is_empty() {
            return Ok(());
        }
        if let (Boundary::Open(_), true) = (self.boundary, o.profile) {
            return err(
                "observe",
                "an open road records its site profile in every run (RunResult::open): \
                 ask for windows and detector sites only"
                    .into(),
            );
        }
        let (l, road) = match self.boundary {
            Boundary::Ring => (self.length, "ring"),
            Boundary::Open(_) => (self.length, "road"),
        };
        if o.windows.len() > MAX_WINDOWS || o.detectors.len() > MAX_DETECTOR_SITES {
            return err(
                "observe",
                format!(
                    "at most {MAX_WINDOWS} windows and {MAX_DETECTOR_SITES} detector sites, got \
                     {} and {}",
                    o.windows.len(),
                    o.detectors.len()
                ),
            );
        }
        for (i, w) in o.windows.iter().enumerate() {
            if w.first_site == 0 || w.sites == 0 || w.first_site.saturating_add(w.sites) > l + 1 {
                return err(
                    "observe",
                    format!(
                        "window {} (first_site {}, {} sites) must lie within sites 1..={l} of \
                         the {road}, at least 1 site long",
                        i + 1,
                        w.first_site,
                        w.sites
                    ),
                );
            }
        }
        if let Some(s) = o.detectors.iter().find(|&&s| s == 0 || s > l) {
            return err(
                "observe",
                format!("detector site {s} is off the {road}: sites are 1..={l}"),
            );
        }
        if o.profile && l > MAX_PROFILE_LENGTH {
            return err(
                "observe",
                format!(
                    "a site profile keeps two counters per site: at most {MAX_PROFILE_LENGTH} \
                     sites, got {l}"
                ),
            );
        }
        Ok(())
    }

    /// Vehicle updates per step, for progress: `N` on a ring; on an open road, whose vehicles
    /// come and go, half its sites (the count it reports is exact, this is a guess).
    pub fn work_per_step(&self) -> u64 {
        match self.boundary {
            Boundary::Ring => self.vehicles.max(1),
            Boundary::Open(_) => (self.length / 2).max(1),
        }
    }

    /// Vehicle updates this run performs (warm-up included).
    pub fn car_updates(&self) -> u128 {
        (self.warmup as u128 + self.steps as u128) * self.vehicles as u128
    }
}
