//! The analytic results of Chowdhury, Ghosh, Majumdar, Sinha & Stinchcombe (1997), §3.2 and §4.1.
//!
//! Every function is a pure function of the density `c`, the braking probability `p` (`q = 1 − p`)
//! and the gap `j` or jam distance `k`; each states its domain and returns a [`DomainError`]
//! outside it. No I/O, no global state.
//!
//! | module | what | paper |
//! |---|---|---|
//! | [`mean_field`] | gap distribution `c(1−c)^j`; exact for the ASEP as `L → ∞` | Eq. (2) |
//! | [`two_cluster`] | `y = P2(+1,−1)`, the 2-cluster probabilities, gap distribution, flux, jammed fraction, NaSch `vmax = 1` | Eqs. (6)–(12) |
//! | [`jams`] | distance-between-jams distribution, closed form and transfer-matrix product | Eqs. (14)–(50) |
//! | [`asep`] | exact gap distribution of the ASEP on a finite ring of `L` sites (not in the paper) | — |
//! | [`comf`] | car-oriented mean field: (gap, speed) of a vehicle, the vehicle ahead moving by the stationary speed distribution; any `vmax`, equal to Eq. (12) for `vmax = 1` | — |
//! | [`comf2`] | pair car-oriented mean field: the leader's move conditioned on the leader's own state (a pair closure over successive vehicles); gaps, speeds, flux, jam distances; exact for `vmax = 1`; `source = "comf2"`; its solver's limits in its docs | — |
//! | [`n_cluster`] | the n-cluster approximation over site states; gaps, speeds and (a first passage of its Markov measure) jam distances | — |
//! | [`fixed_point`] | Anderson mixing and exact stationary vectors of banded chains, for the theories' fixed points | — |
//! | [`time_headway`] | time headways at a fixed bond, NaSch `vmax = 1`: a chain on (gap, hops still needed) built on Eq. (12) (not in the paper) | — |
//! | [`finite_ring`] | NaSch `vmax = 1` on a ring of `L` sites, exactly: stationary measure, gaps, jam distances, flux, jammed fraction (not in the paper) | — |
//! | [`open_road`] | NaSch `vmax = 1` on an open road (entry `α`, exit `β`): the exact phase diagram's current and bulk density, and the exact stationary state of roads up to 12 sites (not in the paper's figures) | §2 |
//!
//! # Conventions
//!
//! * A *gap* `j` is the number of empty sites in front of a vehicle (`j = 0` for a vehicle right
//!   behind another). The paper's prose speaks of a peak "at unit lattice spacing" and of a δ
//!   "at unity" as `c → 1`; in its own formulas (Eq. 12) that peak is at `j = 0`.
//! * The gap results use the update order 2-3-4-1 (states after step 1, every vehicle at speed 1
//!   for `vmax = 1`); the positions are those after step 4 of the usual order 1-2-3-4, so they are
//!   what the engine measures.
//! * The jam results use the order 4-1-2-3 (states after step 3): a *jammed* vehicle has speed 0
//!   in the coming move. Jammed vehicles do not move, so distances between them are the same after
//!   step 4.
//! * All results are for an infinite ring. A ring of `L` sites differs by `O(1/L)`.
//!
//! # Where the paper's text and its mathematics part
//!
//! The code follows the mathematics; these are the statements that do not hold as written.
//!
//! 1. **`P̃(k = 0)` is not the jammed fraction.** §4.1 says that Eq. (15) "clearly shows that
//!    `P̃2c(k=0)` is the total fraction of the vehicles which are simultaneously in the jammed
//!    state". Eq. (15) is `p2(0|0) = 1 − y/c`: the probability that the site in front of a jammed
//!    vehicle holds another jammed vehicle. It equals the probability `P2c(0)` of a zero gap
//!    (Eq. 12), not the fraction of vehicles with speed 0, which is
//!    `p2(0)/c = 1 − qy/c = 1 − J/c` ([`two_cluster::jammed_fraction`]); the two differ by
//!    `py/c` (at `c = 0.5, p = 0.5`: 0.4142 against 0.7071). The Monte Carlo confirms the
//!    mathematics (tests in `tests/against_engine.rs`).
//! 2. **Eqs. (4) and (5) overlap at `j = 1`.** Eq. (4) gives `P2c(1)` and Eq. (5) is stated for
//!    `j ≥ 1`; at `j = 1` Eq. (5) reduces to Eq. (4) because `{P2(−1|−1)}^0 = 1`, so they agree
//!    and Eq. (12) is consistent. Eq. (5) could read `j ≥ 2`, or Eq. (4) could be dropped.
//! 3. **Eq. (1) versus Eq. (2).** §3.2 says "the right hand side of equation (1) is the exact
//!    analytical expression for gap distribution between the particles in the ASEP"; the exact
//!    expression meant is the right-hand side of Eq. (2), `c(1−c)^j`, which holds as `L → ∞`.
//!    On a finite ring the exact result is [`asep::gap_finite_ring`].
//! 4. **Step 2 of §2.2** reads "if `d ≤ V_n` … `V_n → d − 1`" and calls `d` the gap. That is
//!    right when `d` is the front-to-front distance (empty sites + 1); with `d` the number of
//!    empty sites, as §2.3 defines the gap, the same rule reads `V_n → min(V_n, d)`, which is
//!    what the engine does.
//! 5. **Eq. (47)** writes the eigenvalues with `4{y/(c(1−c)) − 1}`; that equals
//!    `4 T[2,1] = 4qy²/(c(1−c))` because `y` solves `qy² − y + c(1−c) = 0`. The code uses the
//!    second form, which does not cancel for small `c`.
//! 6. **Exactness of Eqs. (49)–(50).** §4.1 presents them "within the 2-cluster approximation".
//!    Given that the 2-cluster measure is exact for the states after step 1 (`vmax = 1`), the
//!    states after step 3 form an exact Markov chain in space: a site's state `s ∈ {−1, 0, +1}`
//!    fixes the occupation of that site, and the next site's occupation depends on the past only
//!    through it. So Eqs. (49)–(50) are exact for `L → ∞`, which the Monte Carlo confirms to
//!    within its error bars.

#![deny(missing_docs)]

mod error;
pub mod fixed_point;

pub mod asep;
pub mod comf;
pub mod comf2;
pub mod finite_ring;
pub mod jams;
pub mod mean_field;
pub mod n_cluster;
pub mod open_road;
pub mod time_headway;
pub mod two_cluster;
pub mod zoned_ring;

pub use error::{check_two_cluster_vmax, DomainError};

/// A theory curve a figure can draw, with the parameters it depends on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Theory {
    /// Eq. (2), any `vmax`, no dependence on `p`; gaps only.
    MeanField,
    /// Eq. (12) for gaps, Eqs. (49)–(50) for jam distances; NaSch `vmax = 1` with braking
    /// probability `p`.
    TwoCluster {
        /// Random braking probability.
        p: f64,
    },
    /// NaSch `vmax = 1` on a ring of `length` sites with `vehicles` vehicles, exactly
    /// ([`finite_ring`]); `c` is then `vehicles / length`.
    ExactRing {
        /// Sites of the ring.
        length: u64,
        /// Vehicles on it.
        vehicles: u64,
        /// Random braking probability.
        p: f64,
        /// Stretches with a braking probability of their own (empty: none). With zones the
        /// ring has at most 14 sites and gives the flux and the density profile
        /// ([`zoned_ring::ZonedRing`]).
        zones: zoned_ring::ZonedP,
    },
    /// Car-oriented mean field ([`comf`]), any `vmax ≤ 20`; gaps and speeds.
    Comf {
        /// Random braking probability.
        p: f64,
    },
    /// Pair car-oriented mean field ([`comf2`]), `vmax ≤ 10`; gaps, jam distances and speeds.
    /// Its solve can fail where [`check`] passes (see its solver limits).
    Comf2 {
        /// Random braking probability.
        p: f64,
    },
    /// The n-cluster approximation ([`n_cluster`]) with clusters of `n` sites; gaps, jam
    /// distances and speeds.
    NCluster {
        /// Random braking probability.
        p: f64,
        /// Sites per cluster.
        n: u32,
    },
    /// NaSch `vmax = 1` on an open road with entry `alpha` and exit `beta`, exactly in the
    /// bulk ([`open_road::bulk`]): the current, and as a density profile the bulk density at
    /// every site (the whole exact profile on the line `(1 − α)(1 − β) = p`, the bulk away
    /// from the ends elsewhere). The road fixes the density (`c` is unused).
    ExactOpen {
        /// Random braking probability.
        p: f64,
        /// Entry probability.
        alpha: f64,
        /// Exit probability.
        beta: f64,
        /// Stretches with a braking probability of their own (empty: none). With zones the
        /// road is the zones' road of at most 12 sites, its whole profile exact
        /// ([`open_road::OpenChain::zoned`]).
        zones: zoned_ring::ZonedP,
    },
}

/// A theory's distribution and, where the theory gives them, its flux and jammed fraction.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// `P(x)`, `x = 0..=x_max`.
    pub p: Vec<f64>,
    /// Flux `J`, vehicles per site and step.
    pub flux: Option<f64>,
    /// Fraction of vehicles at speed 0.
    pub jammed_fraction: Option<f64>,
}

/// What a distribution is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Observable {
    /// Empty sites in front of a vehicle.
    Gap,
    /// Sites between a jammed vehicle and the next jammed vehicle ahead.
    JamDistance,
    /// The speed of a vehicle's last move, `0..=vmax`.
    Speed,
    /// Steps between two successive vehicles crossing a fixed bond.
    TimeHeadway,
    /// The occupation of site `x` of an open road (sites `1..=L`; `x = 0` is not a site).
    DensityProfile,
}

impl Observable {
    /// The observable in words, for messages ("jam-distance").
    pub fn name(self) -> &'static str {
        match self {
            Observable::Gap => "gap",
            Observable::JamDistance => "jam-distance",
            Observable::Speed => "speed",
            Observable::TimeHeadway => "time-headway",
            Observable::DensityProfile => "density-profile",
        }
    }
}

/// `values` on `0..=x_max`, zeros beyond their end.
fn padded(values: &[f64], x_max: u64) -> Vec<f64> {
    (0..=x_max as usize)
        .map(|x| values.get(x).copied().unwrap_or(0.0))
        .collect()
}

/// Whether `theory` is defined for `observable` at density `c` and `vmax`, without computing it
/// (COMF is solved by iteration).
pub fn check(theory: Theory, observable: Observable, vmax: u32, c: f64) -> Result<(), DomainError> {
    match theory {
        Theory::Comf { p } => {
            if matches!(
                observable,
                Observable::JamDistance | Observable::TimeHeadway
            ) {
                return Err(DomainError::Unsupported {
                    observable,
                    allowed: "COMF gives gap and speed distributions only",
                });
            }
            comf::check(vmax, c, p)
        }
        Theory::Comf2 { p } => {
            if observable == Observable::TimeHeadway {
                return Err(DomainError::Unsupported {
                    observable,
                    allowed: "the pair COMF gives gap, jam-distance and speed distributions only",
                });
            }
            comf2::check(vmax, c, p)
        }
        Theory::NCluster { p, n } => {
            if observable == Observable::TimeHeadway {
                return Err(DomainError::Unsupported {
                    observable,
                    allowed: "the n-cluster approximation gives gap, jam-distance and speed \
                              distributions only",
                });
            }
            n_cluster::check(vmax, n, c, p)
        }
        Theory::ExactOpen {
            p,
            alpha,
            beta,
            zones,
        } => {
            check_two_cluster_vmax(vmax)?;
            if observable != Observable::DensityProfile {
                return Err(DomainError::Unsupported {
                    observable,
                    allowed: "the exact open road gives the current and the density profile; \
                              compare the bulk's gaps with two_cluster at the bulk density",
                });
            }
            if zones.length() > open_road::MAX_CHAIN_SITES as u64 {
                return Err(DomainError::Outside {
                    parameter: "length",
                    value: zones.length() as f64,
                    allowed: "the exact open road with zones has at most 12 sites",
                });
            }
            open_road::bulk(alpha, beta, p).map(|_| ())
        }
        Theory::ExactRing { zones, .. }
            if !zones.is_empty() || observable == Observable::DensityProfile =>
        {
            check_two_cluster_vmax(vmax)?;
            if observable != Observable::DensityProfile {
                return Err(DomainError::Unsupported {
                    observable,
                    allowed: "the exact ring with zones gives the flux and the density at each \
                              site (observable = \"density_profile\")",
                });
            }
            Ok(())
        }
        _ if observable == Observable::DensityProfile => Err(DomainError::Unsupported {
            observable,
            allowed: "only exact_open gives a density profile (of an open road)",
        }),
        _ => distribution(theory, observable, vmax, c, 0).map(|_| ()),
    }
}

/// The distribution of `theory` for `x = 0..=x_max`, with its flux and jammed fraction.
pub fn evaluate(
    theory: Theory,
    observable: Observable,
    vmax: u32,
    c: f64,
    x_max: u64,
) -> Result<Curve, DomainError> {
    if observable == Observable::DensityProfile {
        check(theory, observable, vmax, c)?;
    }
    let scalars = match theory {
        Theory::MeanField => None,
        Theory::TwoCluster { p } => Some((
            two_cluster::flux(c, p)?,
            two_cluster::jammed_fraction(c, p)?,
        )),
        Theory::ExactRing {
            length,
            vehicles,
            p,
            zones,
        } => {
            if !zones.is_empty() || observable == Observable::DensityProfile {
                check(theory, observable, vmax, c)?;
                return exact_profile(theory, vmax, x_max);
            }
            check_two_cluster_vmax(vmax)?;
            if observable == Observable::TimeHeadway {
                return Err(DomainError::Unsupported {
                    observable,
                    allowed: "the exact finite ring gives gaps, jam distances and speeds; \
                              time headways come from two_cluster (infinite ring)",
                });
            }
            let r = finite_ring::FiniteRing::new(length, vehicles, p)?;
            let jammed = r.jammed_fraction();
            return Ok(Curve {
                p: match observable {
                    Observable::Gap => r.gap_distribution(x_max),
                    Observable::JamDistance => r.jam_distance_distribution(x_max),
                    Observable::Speed | Observable::TimeHeadway | Observable::DensityProfile => {
                        padded(&[jammed, 1.0 - jammed], x_max)
                    }
                },
                flux: Some(r.flux()),
                jammed_fraction: Some(jammed),
            });
        }
        Theory::ExactOpen { zones, .. } if !zones.is_empty() => {
            check(theory, observable, vmax, c)?;
            return exact_profile(theory, vmax, x_max);
        }
        Theory::ExactOpen { p, alpha, beta, .. } => {
            check(theory, observable, vmax, c)?;
            let b = open_road::bulk(alpha, beta, p)?;
            return Ok(Curve {
                p: vec![b.density; x_max as usize + 1],
                flux: Some(b.current),
                jammed_fraction: None,
            });
        }
        Theory::Comf { .. } | Theory::Comf2 { .. } | Theory::NCluster { .. } => {
            check(theory, observable, vmax, c)?;
            let solved = solve(theory, vmax, c)?.expect("an iterated theory");
            return Ok(solved.curve(observable, x_max));
        }
    };
    Ok(Curve {
        p: distribution(theory, observable, vmax, c, x_max)?,
        flux: scalars.map(|s| s.0),
        jammed_fraction: scalars.map(|s| s.1),
    })
}

/// The stationary state of a theory that is solved by iteration (COMF, pair COMF, n-cluster),
/// from which every observable it has is read: one solve serves a gap panel and a jam-distance
/// panel alike.
#[derive(Clone, Debug)]
pub enum Solved {
    /// The car-oriented mean field's.
    Comf(comf::Comf),
    /// The pair car-oriented mean field's.
    Comf2(comf2::Comf2),
    /// The n-cluster approximation's.
    NCluster(n_cluster::NCluster),
}

impl Solved {
    /// `P(x)` of `observable` for `x = 0..=x_max`, with the flux and jammed fraction; the
    /// observable must be one the theory has ([`check`]: COMF reads gaps for jam distances).
    pub fn curve(&self, observable: Observable, x_max: u64) -> Curve {
        let (p, flux, jammed) = match self {
            Solved::Comf(m) => (
                match observable {
                    Observable::Speed => padded(m.speeds(), x_max),
                    _ => m.gap_distribution(x_max),
                },
                m.flux(),
                m.jammed_fraction(),
            ),
            Solved::Comf2(m) => (
                match observable {
                    Observable::Speed => padded(&m.speeds(), x_max),
                    Observable::JamDistance => m.jam_distance_distribution(x_max),
                    _ => m.gap_distribution(x_max),
                },
                m.flux(),
                m.jammed_fraction(),
            ),
            Solved::NCluster(m) => (
                match observable {
                    Observable::Speed => padded(&m.speeds(), x_max),
                    Observable::JamDistance => m.jam_distance_distribution(x_max),
                    _ => m.gap_distribution(x_max),
                },
                m.flux(),
                m.jammed_fraction(),
            ),
        };
        Curve {
            p,
            flux: Some(flux),
            jammed_fraction: Some(jammed),
        }
    }
}

/// What identifies an iterated theory's solve: the theory with its parameters, `vmax` and the
/// density, `f64`s by their bits (equal keys give equal solves, bit for bit).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SolveKey {
    theory: SolveKind,
    vmax: u32,
    density: u64,
}

/// The iterated theories, with their parameters by their bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum SolveKind {
    Comf { p: u64 },
    Comf2 { p: u64 },
    NCluster { p: u64, n: u32 },
}

impl Theory {
    /// The key of this theory's solve at `(vmax, c)`; `None` for the closed forms, the exact
    /// results and anything else [`evaluate`] computes directly.
    pub fn solve_key(self, vmax: u32, c: f64) -> Option<SolveKey> {
        let theory = match self {
            Theory::Comf { p } => SolveKind::Comf { p: p.to_bits() },
            Theory::Comf2 { p } => SolveKind::Comf2 { p: p.to_bits() },
            Theory::NCluster { p, n } => SolveKind::NCluster { p: p.to_bits(), n },
            Theory::MeanField
            | Theory::TwoCluster { .. }
            | Theory::ExactRing { .. }
            | Theory::ExactOpen { .. } => return None,
        };
        Some(SolveKey {
            theory,
            vmax,
            density: c.to_bits(),
        })
    }
}

/// Solves `theory` at `(vmax, c)` where it is iterated (`Ok(None)` for the closed forms and
/// the finite ring, which [`evaluate`] computes directly), or the reason it is not defined or
/// did not converge there. Pure: callers may keep a solve and read several observables off it.
pub fn solve(theory: Theory, vmax: u32, c: f64) -> Result<Option<Solved>, DomainError> {
    solve_until(theory, vmax, c, &std::sync::atomic::AtomicBool::new(false))
}

/// [`solve`], ended with [`DomainError::Stopped`] at the solver's next step once `stop` is set
/// (by another thread: a caller's Ctrl-C).
pub fn solve_until(
    theory: Theory,
    vmax: u32,
    c: f64,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<Option<Solved>, DomainError> {
    Ok(Some(match theory {
        Theory::Comf { p } => Solved::Comf(comf::Comf::solve_until(vmax, c, p, stop)?),
        Theory::Comf2 { p } => Solved::Comf2(comf2::Comf2::solve_until(vmax, c, p, stop)?),
        Theory::NCluster { p, n } => {
            Solved::NCluster(n_cluster::NCluster::solve_until(vmax, n, c, p, stop)?)
        }
        Theory::MeanField
        | Theory::TwoCluster { .. }
        | Theory::ExactRing { .. }
        | Theory::ExactOpen { .. } => return Ok(None),
    }))
}

/// The exact density profile (`x = 1..=L`, 0 at `x = 0`, padded to `x_max`) and flux or current
/// of a small road: a ring (with zones or without), or an open road with zones.
fn exact_profile(theory: Theory, vmax: u32, x_max: u64) -> Result<Curve, DomainError> {
    check(theory, Observable::DensityProfile, vmax, 0.5)?;
    let (profile, flux) = match theory {
        Theory::ExactRing {
            length,
            vehicles,
            p,
            zones,
        } if zones.is_empty() => {
            // Alike everywhere: every site is occupied with probability N/L.
            let r = finite_ring::FiniteRing::new(length, vehicles, p)?;
            let c = vehicles as f64 / length as f64;
            (vec![c; length as usize], r.flux())
        }
        Theory::ExactRing {
            vehicles, p, zones, ..
        } => {
            let r = zoned_ring::ZonedRing::solve(vehicles as usize, &zones.per_site(p))?;
            let l = zones.length() as usize;
            ((0..l).map(|x| r.density(x)).collect(), r.flux())
        }
        Theory::ExactOpen {
            p,
            alpha,
            beta,
            zones,
        } => {
            let chain = open_road::OpenChain::zoned(alpha, beta, &zones.per_site(p))?;
            (chain.profile(), chain.current())
        }
        _ => {
            return Err(DomainError::Unsupported {
                observable: Observable::DensityProfile,
                allowed: "exact_ring and exact_open give a density profile",
            })
        }
    };
    let mut p = vec![0.0];
    p.extend(profile);
    Ok(Curve {
        p: padded(&p, x_max),
        flux: Some(flux),
        jammed_fraction: None,
    })
}

/// `P(x)` for `x = 0..=x_max` of `theory` at density `c` (unused by [`Theory::ExactRing`], whose
/// ring fixes it) for a model with `vmax`, or the reason it is not defined there.
pub fn distribution(
    theory: Theory,
    observable: Observable,
    vmax: u32,
    c: f64,
    x_max: u64,
) -> Result<Vec<f64>, DomainError> {
    match (theory, observable) {
        (Theory::ExactOpen { .. }, _) | (_, Observable::DensityProfile) => {
            Err(DomainError::Unsupported {
                observable,
                allowed: "a density profile is exact_open's, which has no distributions",
            })
        }
        (Theory::MeanField, Observable::Gap) => {
            (0..=x_max).map(|j| mean_field::gap(c, j)).collect()
        }
        (
            Theory::MeanField,
            Observable::JamDistance | Observable::Speed | Observable::TimeHeadway,
        ) => Err(DomainError::Unsupported {
            observable,
            allowed: "the mean-field result (Eq. 2) is a gap distribution only",
        }),
        (Theory::TwoCluster { p }, Observable::TimeHeadway) => {
            check_two_cluster_vmax(vmax)?;
            time_headway::distribution(c, p, x_max)
        }
        (Theory::TwoCluster { p }, Observable::Speed) => {
            check_two_cluster_vmax(vmax)?;
            let jammed = two_cluster::jammed_fraction(c, p)?;
            Ok(padded(&[jammed, 1.0 - jammed], x_max))
        }
        (Theory::TwoCluster { p }, Observable::Gap) => {
            check_two_cluster_vmax(vmax)?;
            (0..=x_max).map(|j| two_cluster::gap(c, p, j)).collect()
        }
        (Theory::TwoCluster { p }, Observable::JamDistance) => {
            check_two_cluster_vmax(vmax)?;
            let d = jams::JamDistance::new(c, p)?;
            Ok((0..=x_max).map(|k| d.probability(k)).collect())
        }
        (Theory::ExactRing { .. }, _) => evaluate(theory, observable, vmax, c, x_max).map(|k| k.p),
        (Theory::Comf { .. } | Theory::Comf2 { .. } | Theory::NCluster { .. }, _) => {
            evaluate(theory, observable, vmax, c, x_max).map(|k| k.p)
        }
    }
}
