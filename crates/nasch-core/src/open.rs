//! An open road of `L` sites: vehicles enter at site 1 and leave after site `L` (#24). So far
//! NaSch `vmax = 1` only, on a plain site-oriented engine that is meant to become the reference
//! oracle of a fast one.
//!
//! The rules are those of the exact solution (Evans, Rajewsky & Speer 1999; de Gier & Nienhuis
//! 1999; `nasch_theory::open_road`), all in parallel in one step, decided on the configuration
//! at the start of the step: a vehicle on site `i < L` moves to `i + 1` with probability
//! `q = 1 − p` if `i + 1` is empty; the vehicle on site `L` leaves with probability `β`; if
//! site 1 is empty, a vehicle is inserted there with probability `α` (it moves from the next
//! step on).
//!
//! Random words, per step, from the unit's stream ([`crate::unit_rng`]): one [`BrakeMasks`] word
//! at `p` per 64 vehicles, vehicle `n` being the `n`-th from the exit (bit `n mod 64` of word
//! `n / 64`; a set bit brakes: the vehicle does not move), then one word at `β` (bit 0 decides
//! the exit), then one word at `α` (bit 0 decides the entry); each probability realised to 64
//! binary digits as `p` is.

use crate::params::ParamError;
use crate::{unit_rng, BrakeMasks};

/// One open road, one random stream.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenParams {
    /// Largest speed; 1 (the exact solution's rules) is the only one so far.
    pub vmax: u32,
    /// Braking probability.
    pub p: f64,
    /// Entry probability `α`, exit probability `β`.
    pub alpha: f64,
    pub beta: f64,
    /// Sites `L` of the road, which starts empty.
    pub length: u64,
    /// Steps discarded, then steps measured (every one).
    pub warmup: u64,
    pub steps: u64,
    pub seed: u64,
    pub stream: u64,
}

/// What an open road measured, in exact integers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OpenResult {
    pub steps: u64,
    /// Vehicles that left the road during the measured steps.
    pub exits: u64,
    /// Per site, the measured steps after which it was occupied.
    pub occupied: Vec<u64>,
}

impl OpenResult {
    /// Vehicles per step through the exit (by stationarity, through every bond).
    pub fn current(&self) -> f64 {
        self.exits as f64 / self.steps as f64
    }

    /// Occupation of sites `1..=L`.
    pub fn profile(&self) -> Vec<f64> {
        let n = self.steps as f64;
        self.occupied.iter().map(|&k| k as f64 / n).collect()
    }
}

/// Longest road of [`run_open`] (one byte per site).
pub const MAX_OPEN_LENGTH: u64 = 1 << 30;

impl OpenParams {
    /// Checks every parameter; a road runs only on parameters that pass.
    pub fn validate(&self) -> Result<(), ParamError> {
        let bad = |field, message: String| Err(ParamError { field, message });
        if self.vmax != 1 {
            return bad(
                "vmax",
                format!("the open road has vmax = 1 only so far, got {}", self.vmax),
            );
        }
        for (field, x) in [("p", self.p), ("alpha", self.alpha), ("beta", self.beta)] {
            if !(0.0..=1.0).contains(&x) {
                return bad(field, format!("{field} must be in [0, 1], got {x}"));
            }
        }
        if self.length < 2 || self.length > MAX_OPEN_LENGTH {
            return bad(
                "length",
                format!(
                    "an open road has 2 to {MAX_OPEN_LENGTH} sites, got {}",
                    self.length
                ),
            );
        }
        if self.steps == 0 || self.warmup.checked_add(self.steps).is_none() {
            return bad(
                "steps",
                "at least one measured step, and warmup + steps within 64 bits".into(),
            );
        }
        Ok(())
    }
}

/// Runs an open road from empty: `warmup` steps, then `steps` measured ones.
pub fn run_open(params: &OpenParams) -> Result<OpenResult, ParamError> {
    params.validate()?;
    let l = params.length as usize;
    let mut rng = unit_rng(params.seed, params.stream);
    let (brake, exit, entry) = (
        BrakeMasks::new(params.p),
        BrakeMasks::new(params.beta),
        BrakeMasks::new(params.alpha),
    );
    let mut road = vec![false; l];
    let mut next = vec![false; l];
    let mut masks = Vec::new();
    let mut out = OpenResult {
        steps: params.steps,
        exits: 0,
        occupied: vec![0; l],
    };
    for t in 0..params.warmup + params.steps {
        let vehicles = road.iter().filter(|&&o| o).count();
        masks.resize(vehicles.div_ceil(64), 0);
        brake.fill(&mut rng, &mut masks);
        // Both words are drawn every step, whatever the road holds.
        let (exit_bit, entry_bit) = (exit.mask(&mut rng) & 1, entry.mask(&mut rng) & 1);
        let leaves = road[l - 1] && exit_bit == 1;
        let enters = !road[0] && entry_bit == 1;
        next.fill(false);
        // Vehicles from the exit backwards: vehicle n is the n-th from the exit.
        let mut n = 0;
        for i in (0..l).rev() {
            if !road[i] {
                continue;
            }
            let moves = if i == l - 1 {
                leaves
            } else {
                !road[i + 1] && (masks[n / 64] >> (n % 64)) & 1 == 0
            };
            match (moves, i == l - 1) {
                (true, true) => {}
                (true, false) => next[i + 1] = true,
                (false, _) => next[i] = true,
            }
            n += 1;
        }
        if enters {
            next[0] = true;
        }
        std::mem::swap(&mut road, &mut next);
        if t >= params.warmup {
            out.exits += leaves as u64;
            for (k, &o) in out.occupied.iter_mut().zip(&road) {
                *k += o as u64;
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(alpha: f64, beta: f64, p: f64) -> OpenParams {
        OpenParams {
            vmax: 1,
            p,
            alpha,
            beta,
            length: 20,
            warmup: 100,
            steps: 1000,
            seed: 1,
            stream: 0,
        }
    }

    #[test]
    fn a_deterministic_road_carries_one_vehicle_every_other_step() {
        // alpha = beta = 1, p = 0: a vehicle enters whenever site 1 is empty, which it is every
        // other step; the road fills with alternate vehicles and empty sites.
        let r = run_open(&params(1.0, 1.0, 0.0)).unwrap();
        assert_eq!(r.current(), 0.5);
        assert!(r.profile().iter().all(|&x| x == 0.5));
    }

    #[test]
    fn no_entry_no_traffic_and_a_closed_exit_fills_the_road() {
        let r = run_open(&params(0.0, 0.5, 0.3)).unwrap();
        assert_eq!((r.exits, r.occupied.iter().sum::<u64>()), (0, 0));
        let full = run_open(&OpenParams {
            warmup: 2000,
            ..params(0.5, 0.0, 0.3)
        })
        .unwrap();
        assert!(full.profile().iter().all(|&x| x == 1.0));
        assert_eq!(full.exits, 0);
    }

    #[test]
    fn bad_parameters_are_errors_not_panics() {
        let field = |q: OpenParams| run_open(&q).unwrap_err().field;
        assert_eq!(
            field(OpenParams {
                vmax: 2,
                ..params(0.5, 0.5, 0.5)
            }),
            "vmax"
        );
        assert_eq!(field(params(1.5, 0.5, 0.5)), "alpha");
        assert_eq!(field(params(0.5, -0.1, 0.5)), "beta");
        assert_eq!(field(params(0.5, 0.5, f64::NAN)), "p");
        assert_eq!(
            field(OpenParams {
                length: 1,
                ..params(0.5, 0.5, 0.5)
            }),
            "length"
        );
        assert_eq!(
            field(OpenParams {
                steps: 0,
                ..params(0.5, 0.5, 0.5)
            }),
            "steps"
        );
    }
}
