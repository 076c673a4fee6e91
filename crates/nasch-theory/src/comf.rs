//! Car-oriented mean field (COMF), the formalism the paper's conclusion names: the state of a
//! vehicle is its gap `n` and speed `v` after the move; in one step it applies the NaSch rules
//! to its own gap, and the vehicle ahead moves by a displacement drawn, independently, from the
//! stationary distribution of speeds. The fixed point of that chain, with the speed distribution
//! taken from the chain itself, is the COMF stationary state.
//!
//! For `vmax = 1` the COMF gap distribution is Eq. (12) exactly (tested): the 2-cluster theory
//! and COMF are two exact descriptions of the same stationary state. For `vmax ≥ 2` COMF is an
//! approximation: it neglects the correlation between a vehicle's move and that of the vehicle
//! ahead (accuracy against Monte Carlo in the README).
//!
//! The mean gap `(1 − c)/c` is conserved by the update once the speed distribution is
//! self-consistent, so iterating from a geometric start of that mean converges to the state at
//! density `c`. Gaps are kept up to a bound where the geometric tail of the start is below 1e-16;
//! the mass the iteration pushes beyond it is reported ([`Comf::lost_mass`]).

use crate::error::{check_density, check_p};
use crate::DomainError;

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
    DomainError {
        parameter,
        value,
        allowed,
    }
}

/// The speeds vehicles move with in the coming step (steps 1–3), `state[n][v]` the (gap,
/// speed) distribution after the last move.
fn speeds_moved(state: &[Vec<f64>], vmax: usize, p: f64) -> Vec<f64> {
    let mut moved = vec![0.0; vmax + 1];
    for (n, row) in state.iter().enumerate() {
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

/// One step of every vehicle's (gap, speed) chain, the vehicle ahead moving by `ahead[d]`.
fn step(state: &[Vec<f64>], ahead: &[f64], vmax: usize, p: f64) -> Vec<Vec<f64>> {
    let n_max = state.len();
    let mut next = vec![vec![0.0; vmax + 1]; n_max];
    for (n, row) in state.iter().enumerate() {
        for (v, &w) in row.iter().enumerate() {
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
                        next[n2][v3] += w * pv * pd;
                    }
                }
            }
        }
    }
    next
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
        check(vmax, c, p)?;
        let vmax = vmax as usize;
        // Geometric start with the right mean: P(n) = c (1 − c)^n.
        let n_max = ((-16.0 * std::f64::consts::LN_10) / (1.0 - c).ln()).ceil() as usize + 4 * vmax;
        let mut state = vec![vec![0.0; vmax + 1]; n_max];
        for (n, row) in state.iter_mut().enumerate() {
            row[0] = c * (1.0 - c).powi(n as i32);
        }
        let mut iterations = 0u64;
        loop {
            // The vehicle ahead moves like every vehicle does in this very step: so the mean gap
            // is conserved and the iteration stays at density c.
            let moved = speeds_moved(&state, vmax, p);
            let total: f64 = moved.iter().sum();
            let ahead: Vec<f64> = moved.iter().map(|m| m / total).collect();
            let next = step(&state, &ahead, vmax, p);
            iterations += 1;
            let change = next
                .iter()
                .zip(&state)
                .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
                .fold(0.0, f64::max);
            state = next;
            if change < 1e-15 && iterations > 10 {
                break;
            }
            if iterations > 2_000_000 {
                return Err(domain(
                    "c",
                    c,
                    "COMF did not converge in 2·10^6 iterations here",
                ));
            }
        }
        let total: f64 = state.iter().flatten().sum();
        let gaps: Vec<f64> = state
            .iter()
            .map(|r| r.iter().sum::<f64>() / total)
            .collect();
        let speeds: Vec<f64> = (0..=vmax)
            .map(|v| state.iter().map(|r| r[v]).sum::<f64>() / total)
            .collect();
        Ok(Comf {
            gaps,
            speeds,
            c,
            iterations,
            lost: 1.0 - total,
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

    /// Probability mass lost beyond the largest gap kept.
    pub fn lost_mass(&self) -> f64 {
        self.lost
    }
}
