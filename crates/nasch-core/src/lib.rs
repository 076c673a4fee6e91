//! Simulation engine for particle-hopping models of traffic on a ring (and on an open road).
//!
//! `nasch-core` runs the two models of §2 of Chowdhury, Ghosh, Majumdar, Sinha & Stinchcombe
//! (1997), and the slow-to-start variant that followed them, on a periodic lane of `L` sites
//! holding `N` vehicles (density `c = N/L`):
//!
//! * the Nagel–Schreckenberg (NaSch) model with any `vmax ≥ 1` and braking probability `p`,
//!   updated in parallel in the paper's order 1 accelerate, 2 brake to the gap, 3 random brake,
//!   4 move ([`Model::Nasch`]);
//! * the slow-to-start variant of NaSch (velocity-dependent randomisation, VDR: a vehicle at
//!   rest at the start of the step brakes with `p0` instead of `p`; [`Model::Vdr`], its random
//!   draws documented at [`SlowStart`]);
//! * the asymmetric simple exclusion process (ASEP) with random-sequential update, one time unit
//!   being `N` random picks ([`Model::Asep`]);
//!
//! and measures the observables of §2.3: the distance-headway (gap) histogram, the
//! distance-between-jams histogram, the flux, the jammed fraction and the mean speed; on request
//! also the time headways at fixed detectors ([`RunParams::detectors`]). A run starts from a
//! random, a homogeneous or a megajam configuration ([`Initial`]).
//!
//! ```
//! use nasch_core::{run, Initial, Model, RunParams};
//! let params = RunParams {
//!     model: Model::Nasch { vmax: 5, p: 0.5 },
//!     length: 1000,
//!     vehicles: 100,
//!     warmup: 1000,
//!     steps: 1000,
//!     sample_every: 10,
//!     seed: 1997,
//!     stream: 0,
//!     detectors: None,
//!     initial: Initial::Random,
//!     boundary: nasch_core::Boundary::Ring,
//!     zones: vec![],
//!     observe: Default::default(),
//!     lanes: Default::default(),
//!     slow_vehicles: None,
//! };
//! let result = run(&params).unwrap();
//! assert_eq!(result.samples, 100);
//! assert_eq!(result.gap.total(), 100 * 100);
//! assert!(result.flux() > 0.0);
//! ```
//!
//! [`open`] is an open road (vehicles enter at one end and leave at the other,
//! [`RunParams::boundary`] = [`Boundary::Open`]), NaSch with any `vmax` or the slow-to-start
//! model, with the rules of the exact solution at `vmax = 1`; its histograms are measured in a
//! bulk window, with the density profile and the current beside them ([`RunResult::open`]).
//!
//! A ring may have several lanes ([`RunParams::lanes`], [`Lanes`]): a lane-change sub-step
//! (symmetric or keep-right rules) before the forward update of every lane.
//!
//! A ring or an open road may carry zones ([`RunParams::zones`], [`Zone`]): stretches with a
//! braking probability and/or a largest speed of their own, run on the same kernels.
//!
//! [`multispin`] is a second engine for NaSch `vmax = 1` only, 64 sites per word with its own
//! random draws (checked against the exact finite ring statistically, not in lockstep).
//!
//! The crate is a pure library: no I/O, no printing, no global state. Invalid parameters come
//! back as a [`ParamError`], never as a panic. Randomness comes only from the ChaCha8 stream
//! named by `(seed, stream)` ([`unit_rng`]), so a run is a pure function of its parameters.

#![deny(missing_docs)]

pub mod baseline;
mod dynamics;
mod histogram;
mod keystream;
pub mod kinds;
pub mod lanes;
mod model;
pub mod multispin;
mod observe;
pub mod open;
pub mod open_lanes;
mod params;
mod progress;
pub mod reference;
mod result;
mod ring;
mod rng;
pub mod road;
mod run;
mod simd;
mod sites;
mod space_time;
mod stats;
mod zones;

pub use histogram::Histogram;
pub use kinds::{KindMeasure, SlowVehicles};
pub use lanes::{
    lane_rng, vehicles_in_lane, AheadRule, LaneChange, LaneMeasure, LaneRule, Lanes, LanesMeasure,
    MAX_LANES,
};
pub use model::{Boundary, Initial, Model, Update, Zone};
pub use params::{ParamError, RunParams, MAX_DETECTORS, MAX_LENGTH, MAX_VMAX, MAX_ZONES};
pub use result::RunResult;
pub use ring::Ring;
pub use rng::{unit_rng, BrakeMasks, SlowStart, P_RESOLUTION_BITS};
pub use run::{run, run_on, run_until, run_with_progress};
pub use simd::Isa;
pub use sites::{
    Observe, SiteMeasure, Window, WindowMeasure, MAX_DETECTOR_SITES, MAX_PROFILE_LENGTH,
    MAX_WINDOWS,
};
pub use space_time::{space_time, space_time_lanes, SpaceTime, MAX_SPACE_TIME_CELLS};
pub use stats::{histogram_estimates, Estimate};
