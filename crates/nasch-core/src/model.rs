//! Which dynamics a run uses, and the state it starts from.

/// The update rule of a run (§2.1 and §2.2 of the paper, and the slow-to-start rule after it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Model {
    /// Nagel–Schreckenberg: parallel update, speeds `0..=vmax`, random braking probability `p`.
    Nasch { vmax: u32, p: f64 },
    /// Velocity-dependent randomisation (Barlovic, Santen, Schadschneider & Schreckenberg,
    /// Eur. Phys. J. B 5 (1998) 793): NaSch, except that a vehicle whose speed was 0 at the
    /// start of the step brakes with probability `p0` instead of `p`. `p0 = p` is NaSch, with
    /// the same random words and so the same trajectory ([`crate::SlowStart`]).
    Vdr { vmax: u32, p: f64, p0: f64 },
    /// Asymmetric simple exclusion process, random-sequential update; effective `vmax = 1`.
    Asep,
}

impl Model {
    /// The largest speed a vehicle can have (1 for the ASEP).
    pub fn vmax(&self) -> u32 {
        match *self {
            Model::Nasch { vmax, .. } | Model::Vdr { vmax, .. } => vmax,
            Model::Asep => 1,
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
    Ring,
    Open(crate::open::OpenBoundary),
}
