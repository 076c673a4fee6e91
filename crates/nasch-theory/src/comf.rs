//! Car-oriented mean field (COMF), the formalism the paper's conclusion names: the state of a
//! vehicle is its gap `n` and speed `v` after the move; in one step it applies the NaSch rules
//! to its own gap, and the vehicle ahead moves by a displacement drawn, independently, from the
//! stationary distribution of speeds. The fixed point of that chain, with the speed distribution
//! taken from the chain itself, is the COMF stationary state.
//!
//! For `vmax = 1` the COMF gap distribution is Eq. (12) exactly (tested): the 2-cluster theory
//! and COMF are two exact descriptions of the same stationary state. For `vmax ≥ 2` COMF is an
//! approximation: it neglects the correlation between a vehicle's move and that of the vehicle
//! ahead (accuracy against Monte Carlo in docs/theory.md).
//!
//! The mean gap `(1 − c)/c` is conserved by the update once the speed distribution is
//! self-consistent, so the fixed point reached from a geometric start of that mean is the state
//! at density `c`. Plain iteration gets there slowly on a dilute road (the gap tail relaxes like
//! a random walk); the solver iterates instead the exact stationary law of one vehicle's chain
//! with the move ahead frozen (banded, [`crate::fixed_point::BandedChain`]), mixed by Anderson
//! acceleration, the mean gap pinned between steps, and accepts the point on the plain update's
//! residual. Gaps are kept up to a bound where the geometric tail of the start is below 1e-16;
//! the mass one step pushes beyond it at the fixed point is reported ([`Comf::lost_mass`]).

use crate::error::{check_density, check_p};
use crate::fixed_point::{self, Anderson, BandedChain};
use crate::DomainError;
use std::sync::atomic::{AtomicBool, Ordering};

/// `max |G(x) − x|` at which a solve stops.
const TOLERANCE: f64 = 1e-14;

/// Evaluations of the update before a solve gives up.
const MAX_ITERATIONS: u64 = 2_000;

/// The change per step at which plain iteration, the fallback, stops, and its longest run.
const PLAIN_TOLERANCE: f64 = 1e-15;
const PLAIN_ITERATIONS: u64 = 2_000_000;

/// `max |G(x) − x|` of the plain update at which a solved point is accepted.
const ACCEPTED: f64 = 1e-13;

/// Largest `vmax` COMF is solved for (the state space grows as `vmax²`).
pub const MAX_VMAX: u32 = 20;

/// The COMF stationary state at one `(vmax, c, p)`.
#[derive(Clone, Debug)]
pub struct Comf {
    /// `P(n)`, `n = 0..gaps.len()`.
    gaps: Vec<f64>,
    /// The distribution of speeds after the move.
    speeds: Vec<f64>,
    c: f64,
    iterations: u64,
    lost: f64,
}

fn domain(parameter: &'static str, value: f64, allowed: &'static str) -> DomainError {
    DomainError::Outside {
        parameter,
        value,
        allowed,
    }
}

/// The speeds vehicles move with in the coming step (steps 1–3), `state` the (gap, speed)
/// distribution after the last move, `vmax + 1` speeds per gap.
fn speeds_moved(state: &[f64], vmax: usize, p: f64) -> Vec<f64> {
    let mut moved = vec![0.0; vmax + 1];
    for (n, row) in state.chunks(vmax + 1).enumerate() {
        for (v, &w) in row.iter().enumerate() {
            for (v3, pv) in outcomes(n, v, vmax, p) {
                moved[v3] += w * pv;
            }
        }
    }
    moved
}

/// Steps 1–3 for a vehicle with gap `n` and speed `v`: the speeds it may move with, and their
/// probabilities (any gap `n ≥ vmax` gives the same).
pub(crate) fn outcomes(n: usize, v: usize, vmax: usize, p: f64) -> [(usize, f64); 2] {
    let v2 = (v + 1).min(vmax).min(n);
    if v2 == 0 {
        [(0, 1.0), (0, 0.0)]
    } else {
        [(v2, 1.0 - p), (v2 - 1, p)]
    }
}

/// The law of the move of the vehicle ahead: the speeds vehicles move with in the coming step,
/// normalised.
fn law_ahead(state: &[f64], vmax: usize, p: f64) -> Vec<f64> {
    let moved = speeds_moved(state, vmax, p);
    let total: f64 = moved.iter().sum();
    moved.iter().map(|m| m / total).collect()
}

/// One step of every vehicle's (gap, speed) chain into `next`, the vehicle ahead moving like
/// every vehicle does in this very step (so the mean gap is conserved and the iteration stays
/// at density c).
fn step(state: &[f64], next: &mut [f64], vmax: usize, p: f64) {
    let row = vmax + 1;
    let ahead = law_ahead(state, vmax, p);
    let n_max = state.len() / row;
    next.fill(0.0);
    for (n, r) in state.chunks(row).enumerate() {
        for (v, &w) in r.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            for (v3, pv) in outcomes(n, v, vmax, p) {
                if pv == 0.0 {
                    continue;
                }
                for (d, &pd) in ahead.iter().enumerate() {
                    let n2 = n - v3 + d;
                    if n2 < n_max {
                        next[n2 * row + v3] += w * pv * pd;
                    }
                }
            }
        }
    }
}

/// Whether `state` is the fixed point at density `c`: the plain update (written to `plain`)
/// moves it by less than [`ACCEPTED`], at the mean gap `(1 − c)/c`.
fn solved(state: &[f64], plain: &mut [f64], vmax: usize, c: f64, p: f64) -> bool {
    step(state, plain, vmax, p);
    let residual = plain
        .iter()
        .zip(state)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let row = vmax + 1;
    let (mass, gaps) = state
        .chunks(row)
        .enumerate()
        .fold((0.0, 0.0), |(m, g), (n, r)| {
            let w: f64 = r.iter().sum();
            (m + w, g + n as f64 * w)
        });
    let density = mass / (mass + gaps);
    residual < ACCEPTED && (density - c).abs() < 1e-8 * c
}

/// The preconditioned update into `next`: the stationary law of one vehicle's (gap, speed)
/// chain with the vehicle ahead moving by the law `state` gives, computed exactly (a gap
/// changes by at most `vmax` per step, so the chain is banded). Gaps beyond the last kept stay
/// at it, so the chain loses no mass.
fn step_preconditioned(state: &[f64], next: &mut [f64], vmax: usize, p: f64) {
    let row = vmax + 1;
    let ahead = law_ahead(state, vmax, p);
    let n_max = state.len() / row;
    let mut chain = BandedChain::new(state.len(), (vmax + 1) * row);
    for n in 0..n_max {
        for v in 0..row {
            for (v3, pv) in outcomes(n, v, vmax, p) {
                for (d, &pd) in ahead.iter().enumerate() {
                    if pv * pd > 0.0 {
                        chain.add(n * row + v, (n - v3 + d).min(n_max - 1) * row + v3, pv * pd);
                    }
                }
            }
        }
    }
    // Solved from the state the iterate holds most of, which the chain reaches: gap 0 may not
    // be (in free flow the law ahead can hold no standing vehicle).
    let reference = (0..state.len()).fold(0, |m, i| if state[i] > state[m] { i } else { m });
    match chain.into_stationary_from(reference) {
        Some(law) => next.copy_from_slice(&law),
        None => next.copy_from_slice(state),
    }
}

/// Whether COMF is defined at `(vmax, c, p)`.
pub fn check(vmax: u32, c: f64, p: f64) -> Result<(), DomainError> {
    check_density(c)?;
    check_p(p)?;
    if vmax == 0 || vmax > MAX_VMAX {
        return Err(domain("vmax", vmax as f64, "1 <= vmax <= 20 for COMF"));
    }
    if p == 0.0 || p == 1.0 {
        return Err(domain(
            "p",
            p,
            "0 < p < 1 for COMF (p = 0 is deterministic, at p = 1 nothing moves)",
        ));
    }
    Ok(())
}

impl Comf {
    /// Solves COMF for NaSch with `vmax` at density `c` and braking probability `p`.
    pub fn solve(vmax: u32, c: f64, p: f64) -> Result<Comf, DomainError> {
        Comf::solve_until(vmax, c, p, &AtomicBool::new(false))
    }

    /// [`Comf::solve`], ended with [`DomainError::Stopped`] when `stop` is set.
    pub fn solve_until(vmax: u32, c: f64, p: f64, stop: &AtomicBool) -> Result<Comf, DomainError> {
        check(vmax, c, p)?;
        let vmax = vmax as usize;
        // Geometric start with the right mean: P(n) = c (1 − c)^n.
        let n_max = ((-16.0 * std::f64::consts::LN_10) / (1.0 - c).ln()).ceil() as usize + 4 * vmax;
        let row = vmax + 1;
        let mut state = vec![0.0; n_max * row];
        for (n, r) in state.chunks_mut(row).enumerate() {
            r[n.min(vmax)] = c * (1.0 - c).powi(n as i32);
        }
        // Plain iteration relaxes the gap tail diffusively (10^5 steps at c = 0.05). The
        // preconditioned update replaces that by the exact stationary law of one vehicle's
        // chain, the move ahead frozen; what is left to iterate is the law of the move ahead,
        // which the mixing settles in tens of steps. Its fixed points are the plain update's;
        // the mean gap, which the frozen chain leaves free, is pinned between steps.
        let mean_gap = (1.0 - c) / c;
        let settings = Anderson {
            depth: 8,
            tolerance: TOLERANCE,
            max_iterations: MAX_ITERATIONS,
        };
        let pin = |x: &mut [f64]| fixed_point::pin_mean_gap(x, row, mean_gap);
        // Far from the fixed point the frozen law ahead can put the chain anywhere (from the
        // start, every vehicle at speed 0, it collapses into one jam with no gaps): plain
        // steps first.
        let near = Anderson {
            tolerance: 1e-5,
            max_iterations: 500,
            ..settings
        };
        let o = fixed_point::solve(&mut state, near, stop, |x, out| step(x, out, vmax, p), pin);
        let mut iterations = o.iterations;
        let warm = state.clone();
        let o = fixed_point::solve(
            &mut state,
            settings,
            stop,
            |x, out| step_preconditioned(x, out, vmax, p),
            pin,
        );
        iterations += o.iterations;
        if o.stopped {
            return Err(DomainError::Stopped);
        }
        let mut plain = vec![0.0; state.len()];
        if !solved(&state, &mut plain, vmax, c, p) {
            // Where the warm-up ended far off (p = 0.9, vmax = 5, c = 0.02) the frozen chain
            // can collapse into one jam, a fixed point at another density, and the mixed plain
            // update stalls: plain iteration, slow and sure, takes over from the warm-up's point.
            state = warm;
            let mut next = vec![0.0; state.len()];
            let mut change = f64::INFINITY;
            while change >= PLAIN_TOLERANCE && iterations < PLAIN_ITERATIONS {
                if stop.load(Ordering::Relaxed) {
                    return Err(DomainError::Stopped);
                }
                step(&state, &mut next, vmax, p);
                change = next
                    .iter()
                    .zip(&state)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                std::mem::swap(&mut state, &mut next);
                iterations += 1;
            }
            if !solved(&state, &mut plain, vmax, c, p) {
                return Err(domain(
                    "c",
                    c,
                    "densities where the COMF fixed point converges (residual below 1e-13)",
                ));
            }
        }
        let lost = 1.0 - plain.iter().sum::<f64>();
        let total: f64 = state.iter().sum();
        let gaps: Vec<f64> = state
            .chunks(row)
            .map(|r| r.iter().sum::<f64>() / total)
            .collect();
        let speeds: Vec<f64> = (0..=vmax)
            .map(|v| state.chunks(row).map(|r| r[v]).sum::<f64>() / total)
            .collect();
        Ok(Comf {
            gaps,
            speeds,
            c,
            iterations,
            lost,
        })
    }

    /// `P(n)`: the probability of a gap of `n` empty sites.
    pub fn gap(&self, n: u64) -> f64 {
        self.gaps.get(n as usize).copied().unwrap_or(0.0)
    }

    /// `P(n)` for `n = 0..=x_max`.
    pub fn gap_distribution(&self, x_max: u64) -> Vec<f64> {
        (0..=x_max).map(|n| self.gap(n)).collect()
    }

    /// The distribution of speeds after the move, `v = 0..=vmax`.
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }

    /// Flux `J = c · E[v]`.
    pub fn flux(&self) -> f64 {
        self.c
            * self
                .speeds
                .iter()
                .enumerate()
                .map(|(v, w)| v as f64 * w)
                .sum::<f64>()
    }

    /// The fraction of vehicles with speed 0 after the move.
    pub fn jammed_fraction(&self) -> f64 {
        self.speeds[0]
    }

    /// Iterations to the fixed point.
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// Probability mass one step at the fixed point pushes beyond the largest gap kept.
    pub fn lost_mass(&self) -> f64 {
        self.lost
    }
}
