//! Which dynamics a run uses, and the state it starts from.

/// The update rule of a run (§2.1 and §2.2 of the paper, and the slow-to-start rule after it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Model {
    /// Nagel–Schreckenberg: parallel update, speeds `0..=vmax`, random braking probability `p`.
    Nasch {
        /// Largest speed, in sites per step.
        vmax: u32,
        /// Random braking probability.
        p: f64,
    },
    /// Velocity-dependent randomisation (Barlovic, Santen, Schadschneider & Schreckenberg,
    /// Eur. Phys. J. B 5 (1998) 793): NaSch, except that a vehicle whose speed was 0 at the
    /// start of the step brakes with probability `p0` instead of `p`. `p0 = p` is NaSch, with
    /// the same random words and so the same trajectory ([`crate::SlowStart`]).
    Vdr {
        /// Largest speed, in sites per step.
        vmax: u32,
        /// Random braking probability of a moving vehicle.
        p: f64,
        /// Braking probability of a vehicle at rest.
        p0: f64,
    },
    /// Asymmetric simple exclusion process, random-sequential update; effective `vmax = 1`.
    Asep,
}

/// How a model moves its vehicles: what the engine's kernels and the reference dispatch on, so
/// that a model which is a NaSch parallel update with its own braking is one arm of
/// [`Model::update`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Update {
    /// The NaSch parallel update with largest speed `vmax` and braking probability `p`, `p0`
    /// for a vehicle at rest at the start of the step (`p0 = p`: NaSch, word for word).
    Parallel {
        /// Largest speed.
        vmax: u32,
        /// Braking probability of a moving vehicle.
        p: f64,
        /// Braking probability of a vehicle at rest.
        p0: f64,
    },
    /// Random-sequential hops of the ASEP.
    RandomSequential,
}

impl Model {
    /// How the model moves its vehicles.
    pub fn update(&self) -> Update {
        match *self {
            Model::Nasch { vmax, p } => Update::Parallel { vmax, p, p0: p },
            Model::Vdr { vmax, p, p0 } => Update::Parallel { vmax, p, p0 },
            Model::Asep => Update::RandomSequential,
        }
    }

    /// The largest speed a vehicle can have (1 for the ASEP).
    pub fn vmax(&self) -> u32 {
        match self.update() {
            Update::Parallel { vmax, .. } => vmax,
            Update::RandomSequential => 1,
        }
    }

    /// The braking probability; the ASEP has none.
    pub fn p(&self) -> Option<f64> {
        match self.update() {
            Update::Parallel { p, .. } => Some(p),
            Update::RandomSequential => None,
        }
    }

    /// The braking probability at rest, where the model has one of its own.
    pub fn p0(&self) -> Option<f64> {
        match *self {
            Model::Vdr { p0, .. } => Some(p0),
            Model::Nasch { .. } | Model::Asep => None,
        }
    }
}

/// The configuration a run starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Initial {
    /// `N` vehicles on `N` sites chosen uniformly among all `C(L, N)` configurations, speeds 0
    /// ([`crate::Ring::random`]; the only start that draws random words).
    #[default]
    Random,
    /// Equally spaced vehicles at speed `vmax`: gaps `⌊(n + 1) L / N⌋ − ⌊n L / N⌋ − 1`, which
    /// differ by at most one ([`crate::Ring::homogeneous`]). The start of the free-flow branch.
    Homogeneous,
    /// All vehicles in one block at speed 0, the whole empty road ahead of the first
    /// ([`crate::Ring::megajam`]). The start of the jammed branch.
    Megajam,
}

/// The road's ends: a ring (periodic), or an open road with an entry and an exit
/// ([`crate::open`] has the rules).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Boundary {
    #[default]
    /// A ring: site `L` is followed by site 1.
    Ring,
    /// An open road: vehicles enter at site 1 and leave after site `L`.
    Open(OpenBoundary),
}

/// A stretch of road with a braking probability and/or a largest speed of its own: a slippery
/// stretch, a speed limit, a bottleneck. Sites are numbered `1..=L` (on a ring, site 1 is the
/// engine's site 0; on an open road, the entry). A vehicle uses the values of the site it stands
/// on at the start of the step: step 1 accelerates it to at most the zone's `vmax`, step 3 brakes
/// it with the zone's `p`. On the slow-to-start model (`p0 ≠ p`) a vehicle that can start brakes
/// with `p0` wherever it is (`p0` is the driver's, the zone's `p` the road's); at `p0 = p` the
/// model is NaSch and every vehicle in the zone brakes with the zone's `p`.
///
/// Random words: after the step's brake words (and the slow-to-start correction), each zone
/// with a `p` of its own, in the order the zones are listed, corrects the brake bits of its vehicles
/// block by block as [`crate::SlowStart`] corrects those of the vehicles at rest (from the
/// road's `p` to the zone's); blocks with no vehicle in the zone draw no word, and a zone with
/// the road's own `p` and `vmax` changes no word and no trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zone {
    /// First site of the zone, `1..=L`.
    pub first_site: u64,
    /// Sites in the zone, at least 1; the zone ends at site `first_site + sites − 1 ≤ L`.
    pub sites: u64,
    /// Braking probability in the zone (`None`: the road's).
    pub p: Option<f64>,
    /// Largest speed in the zone, `1..=` the road's (`None`: the road's).
    pub vmax: Option<u32>,
}

impl Zone {
    /// Whether the 0-based site `x` lies in the zone.
    pub fn holds(&self, x: u64) -> bool {
        x + 1 >= self.first_site && x < self.first_site - 1 + self.sites
    }
}

/// Longest open road (positions are `u32`; the density profile keeps a counter per site).
pub const MAX_OPEN_LENGTH: u64 = 1 << 26;

/// An open road's boundaries and the window its bulk observables are measured in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenBoundary {
    /// Entry probability `α`.
    pub alpha: f64,
    /// Exit probability `β`.
    pub beta: f64,
    /// The bulk window, sites `first_site ..= first_site + sites − 1` (sites are numbered
    /// `1..=L` from the entry). The gap, jam-distance, speed and time-headway histograms, the
    /// jammed fraction and the mean speed are measured there.
    pub first_site: u64,
    /// Sites in the window.
    pub sites: u64,
}

impl OpenBoundary {
    /// The default window of a road of `length` sites: its middle half.
    pub fn middle_half(length: u64) -> (u64, u64) {
        let sites = (length / 2).max(1);
        (length.saturating_sub(sites) / 2 + 1, sites)
    }
}
