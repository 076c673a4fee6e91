//! NaSch `vmax = 1` with parallel update on an open road of `L` sites (§2 of the paper mentions
//! open boundaries; the exact solution is Evans, Rajewsky & Speer, J. Stat. Phys. 95 (1999) 45,
//! and de Gier & Nienhuis, Phys. Rev. E 59 (1999) 4899). Not in the paper's figures.
//!
//! The rules of the exact solution, all in parallel in one step: a vehicle is inserted on site
//! 1 with probability `α` if site 1 was empty at the start of the step; a vehicle on site
//! `i < L` moves to `i + 1` with probability `q = 1 − p` if `i + 1` was empty; the vehicle on site
//! `L` leaves with probability `β`.
//!
//! [`bulk`] gives the current and the bulk density of the infinite road in each phase
//! (`α_c = 1 − √p`): low density (`α < β`, `α < α_c`) `J = α(q − α)/(q − α²)`,
//! `ρ = α(1 − α)/(q − α²)`; high density (`β < α`, `β < α_c`) the same with `β`, and
//! `ρ = (q − β)/(q − β²)`; maximal current (`α, β ≥ α_c`) `J = (1 − √p)/2`, `ρ = 1/2`; on the
//! first-order line `α = β < α_c` the two densities coexist (a domain wall wanders over the road).
//! [`OpenChain`] is the exact stationary state of a road of `L ≤ 12` sites, from the Markov chain
//! of all `2^L` configurations, against which the formulas are checked (`tests`: every
//! configuration's chain, the approach to the infinite road with `L`, and the flat profile on the
//! line `(1 − α)(1 − β) = p`).

use crate::DomainError;

/// The phase of the open road.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenPhase {
    /// The entry limits the current (`α < β`, `α < α_c`).
    LowDensity,
    /// The exit limits the current (`β < α`, `β < α_c`).
    HighDensity,
    /// The bulk limits the current (`α, β ≥ α_c`).
    MaximalCurrent,
    /// `α = β < α_c`: low- and high-density domains coexist.
    Coexistence,
}

/// Current and bulk density of the infinite open road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenBulk {
    /// Which phase of the exact diagram `(α, β)` lies in.
    pub phase: OpenPhase,
    /// Vehicles per step through any bond.
    pub current: f64,
    /// Bulk density (on the coexistence line: the mean of the two coexisting densities).
    pub density: f64,
}

/// `α_c = 1 − √p`: above it (in both `α` and `β`) the bulk limits the current.
pub fn alpha_c(p: f64) -> f64 {
    1.0 - p.sqrt()
}

fn check(
    parameter: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), DomainError> {
    if ok {
        Ok(())
    } else {
        Err(DomainError::Outside {
            parameter,
            value,
            allowed,
        })
    }
}

/// The infinite road's current and bulk density at entry `α`, exit `β` and braking `p`.
pub fn bulk(alpha: f64, beta: f64, p: f64) -> Result<OpenBulk, DomainError> {
    check(
        "alpha",
        alpha,
        alpha > 0.0 && alpha <= 1.0,
        "0 < alpha <= 1",
    )?;
    check("beta", beta, beta > 0.0 && beta <= 1.0, "0 < beta <= 1")?;
    check("p", p, (0.0..1.0).contains(&p), "0 <= p < 1")?;
    let (q, ac) = (1.0 - p, alpha_c(p));
    let current = |a: f64| a * (q - a) / (q - a * a);
    let low = |a: f64| a * (1.0 - a) / (q - a * a);
    let high = |b: f64| (q - b) / (q - b * b);
    Ok(if alpha >= ac && beta >= ac {
        OpenBulk {
            phase: OpenPhase::MaximalCurrent,
            current: ac / 2.0,
            density: 0.5,
        }
    } else if alpha < beta {
        OpenBulk {
            phase: OpenPhase::LowDensity,
            current: current(alpha),
            density: low(alpha),
        }
    } else if beta < alpha {
        OpenBulk {
            phase: OpenPhase::HighDensity,
            current: current(beta),
            density: high(beta),
        }
    } else {
        OpenBulk {
            phase: OpenPhase::Coexistence,
            current: current(alpha),
            density: (low(alpha) + high(beta)) / 2.0,
        }
    })
}

/// Largest road [`OpenChain`] solves (`2^L` configurations, a dense solve of that size).
pub const MAX_CHAIN_SITES: usize = 12;

/// The exact stationary state of a road of `L` sites: the probability of each of the `2^L`
/// configurations (bit `i` of the index for site `i + 1`, set if occupied).
#[derive(Clone, Debug)]
pub struct OpenChain {
    sites: usize,
    beta: f64,
    pi: Vec<f64>,
}

impl OpenChain {
    /// The chain of a road of `sites` sites with entry `alpha`, exit `beta` and braking `p`.
    pub fn new(sites: usize, alpha: f64, beta: f64, p: f64) -> Result<OpenChain, DomainError> {
        OpenChain::zoned(alpha, beta, &vec![p; sites])
    }

    /// The chain of a road whose braking probability depends on the site (zones): `p[i]` on
    /// site `i + 1`, `p.len()` sites; a vehicle on site `i + 1 < L` hops with `1 − p[i]`.
    pub fn zoned(alpha: f64, beta: f64, p: &[f64]) -> Result<OpenChain, DomainError> {
        let sites = p.len();
        check(
            "length",
            sites as f64,
            (1..=MAX_CHAIN_SITES).contains(&sites),
            "1 <= L <= 12 for the exact chain",
        )?;
        check(
            "alpha",
            alpha,
            (0.0..=1.0).contains(&alpha),
            "0 <= alpha <= 1",
        )?;
        check("beta", beta, (0.0..=1.0).contains(&beta), "0 <= beta <= 1")?;
        if let Some(&bad) = p.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            check("p", bad, false, "0 <= p <= 1")?;
        }
        let n = 1usize << sites;
        let q: Vec<f64> = p.iter().map(|p| 1.0 - p).collect();
        // a[to][from]: the transition matrix, transposed, so that pi = a pi.
        let mut a = vec![0.0; n * n];
        for from in 0..n {
            for (to, w) in successors(from, sites, alpha, beta, &q) {
                a[to * n + from] += w;
            }
        }
        Ok(OpenChain {
            sites,
            beta,
            pi: stationary(&mut a, n),
        })
    }

    /// Probability of each configuration.
    pub fn measure(&self) -> &[f64] {
        &self.pi
    }

    /// Occupation of sites `1..=L`.
    pub fn profile(&self) -> Vec<f64> {
        (0..self.sites)
            .map(|i| {
                self.pi
                    .iter()
                    .enumerate()
                    .filter(|(c, _)| c >> i & 1 == 1)
                    .map(|(_, w)| w)
                    .sum()
            })
            .collect()
    }

    /// Vehicles leaving per step (the current through every bond, by stationarity).
    pub fn current(&self) -> f64 {
        self.beta * self.profile()[self.sites - 1]
    }
}

/// Every configuration one parallel step leads to from `from`, with its probability: each
/// possible event (entry, a hop with `q[i]` from site `i + 1`, exit) happens independently.
fn successors(from: usize, sites: usize, alpha: f64, beta: f64, q: &[f64]) -> Vec<(usize, f64)> {
    let occupied = |i: usize| from >> i & 1 == 1;
    // (probability, configuration bits it flips)
    let mut events: Vec<(f64, usize)> = Vec::new();
    if !occupied(0) {
        events.push((alpha, 1));
    }
    for (i, &qi) in q.iter().enumerate().take(sites - 1) {
        if occupied(i) && !occupied(i + 1) {
            events.push((qi, 0b11 << i));
        }
    }
    if occupied(sites - 1) {
        events.push((beta, 1 << (sites - 1)));
    }
    (0..1usize << events.len())
        .map(|which| {
            events
                .iter()
                .enumerate()
                .fold((from, 1.0), |(c, w), (k, &(prob, flip))| {
                    if which >> k & 1 == 1 {
                        (c ^ flip, w * prob)
                    } else {
                        (c, w * (1.0 - prob))
                    }
                })
        })
        .collect()
}

/// The normalised solution of `pi = a pi` (`a` column-stochastic, `n × n`, destroyed), by
/// Gaussian elimination with partial pivoting on `(a − I) pi = 0` with one equation replaced by
/// the normalisation.
fn stationary(a: &mut [f64], n: usize) -> Vec<f64> {
    for i in 0..n {
        a[i * n + i] -= 1.0;
    }
    let mut b = vec![0.0; n];
    for j in 0..n {
        a[(n - 1) * n + j] = 1.0;
    }
    b[n - 1] = 1.0;
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&x, &y| a[x * n + col].abs().total_cmp(&a[y * n + col].abs()))
            .unwrap_or(col);
        if pivot != col {
            for j in 0..n {
                a.swap(col * n + j, pivot * n + j);
            }
            b.swap(col, pivot);
        }
        let d = a[col * n + col];
        if d == 0.0 {
            continue;
        }
        for row in col + 1..n {
            let f = a[row * n + col] / d;
            if f != 0.0 {
                for j in col..n {
                    a[row * n + j] -= f * a[col * n + j];
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|j| a[row * n + j] * x[j]).sum();
        let d = a[row * n + row];
        x[row] = if d == 0.0 { 0.0 } else { (b[row] - s) / d };
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_formulas_give_the_values_an_independent_simulation_reproduced() {
        let q = 0.75;
        let p = 1.0 - q;
        let ld = bulk(0.2, 0.8, p).unwrap();
        assert_eq!(ld.phase, OpenPhase::LowDensity);
        assert!((ld.current - 0.154930).abs() < 1e-6 && (ld.density - 0.22535).abs() < 1e-5);
        let hd = bulk(0.8, 0.3, p).unwrap();
        assert_eq!(hd.phase, OpenPhase::HighDensity);
        assert!((hd.current - 0.204545).abs() < 1e-6 && (hd.density - 0.68182).abs() < 1e-5);
        let mc = bulk(0.8, 0.8, p).unwrap();
        assert_eq!(mc.phase, OpenPhase::MaximalCurrent);
        assert!((mc.current - 0.25).abs() < 1e-12 && mc.density == 0.5);
        assert!((bulk(0.1, 0.9, 0.5).unwrap().current - 0.08163).abs() < 1e-5);
    }

    #[test]
    fn the_phases_meet_continuously() {
        let p = 0.25;
        let ac = alpha_c(p);
        let below = bulk(ac - 1e-9, 0.9, p).unwrap();
        let above = bulk(ac + 1e-9, 0.9, p).unwrap();
        assert!((below.current - above.current).abs() < 1e-8);
        assert!((below.density - 0.5).abs() < 1e-8);
        // Low and high density carry the same current on the line alpha = beta.
        let (l, h) = (
            bulk(0.3, 0.3 + 1e-12, p).unwrap(),
            bulk(0.3 + 1e-12, 0.3, p).unwrap(),
        );
        assert!((l.current - h.current).abs() < 1e-10);
        assert!(h.density > 0.5 && l.density < 0.5);
    }

    #[test]
    fn bad_parameters_are_domain_errors() {
        assert_eq!(bulk(0.0, 0.5, 0.5).unwrap_err().parameter(), "alpha");
        assert_eq!(bulk(0.5, 1.5, 0.5).unwrap_err().parameter(), "beta");
        assert_eq!(bulk(0.5, 0.5, 1.0).unwrap_err().parameter(), "p");
        assert_eq!(
            OpenChain::new(13, 0.5, 0.5, 0.5).unwrap_err().parameter(),
            "length"
        );
    }

    #[test]
    fn the_chain_is_a_probability_measure_and_conserves_the_current() {
        let c = OpenChain::new(6, 0.3, 0.6, 0.25).unwrap();
        let total: f64 = c.measure().iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
        assert!(c.measure().iter().all(|&w| w > -1e-14));
        // Entry current alpha (1 − rho_1) equals the exit current beta rho_L.
        let prof = c.profile();
        assert!((0.3 * (1.0 - prof[0]) - c.current()).abs() < 1e-12);
    }

    #[test]
    fn small_roads_approach_the_infinite_road_in_each_phase() {
        // Deep in each phase the current of a road of L sites converges geometrically; at
        // L = 10 it is within 1e-3 of the infinite road's.
        let p = 0.25;
        for (alpha, beta) in [(0.2, 0.8), (0.8, 0.3), (0.1, 0.9)] {
            let exact = bulk(alpha, beta, p).unwrap().current;
            let err: Vec<f64> = (4..=10)
                .map(|l| (OpenChain::new(l, alpha, beta, p).unwrap().current() - exact).abs())
                .collect();
            assert!(
                err.windows(2).all(|w| w[1] <= w[0] * 1.0001),
                "{alpha}, {beta}: {err:?}"
            );
            assert!(err[err.len() - 1] < 1e-3, "{alpha}, {beta}: {err:?}");
        }
    }

    /// On the line `(1 − α)(1 − β) = p` every road, however short, is the infinite road: its
    /// profile is flat at the bulk density and its current is the bulk current, exactly (in
    /// the low-density phase below `α = β`, in the high-density phase above). Off the line the
    /// profile bends.
    #[test]
    fn on_the_flat_line_every_road_is_the_infinite_road() {
        for p in [0.25, 0.5] {
            for alpha in [0.2, 0.4, 0.6] {
                let beta = 1.0 - p / (1.0 - alpha);
                if beta <= 0.0 {
                    continue;
                }
                let b = bulk(alpha, beta, p).unwrap();
                for l in 2..=8 {
                    let c = OpenChain::new(l, alpha, beta, p).unwrap();
                    let at = format!("p {p}, alpha {alpha}, L {l}");
                    assert!((c.current() - b.current).abs() < 1e-12, "{at}");
                    for (i, rho) in c.profile().iter().enumerate() {
                        assert!((rho - b.density).abs() < 1e-12, "{at}, site {}", i + 1);
                    }
                }
                let off = OpenChain::new(6, alpha, beta + 0.1, p).unwrap().profile();
                assert!(off[0] - off[5] > 1e-3, "p {p}, alpha {alpha}: {off:?}");
            }
        }
    }

    #[test]
    fn a_finite_road_is_within_one_over_l_of_the_infinite_roads_current() {
        // The open-road claims allow J ± 1/L for a road of L sites. Measured (L = 4 … 12,
        // example open_finite_size): L·(J_L − J) → +0.28 … +0.31 in the maximal-current phase,
        // −0.08 … −0.11 on the coexistence line (slowly growing), exponentially small deep in
        // the low- and high-density phases.
        for p in [0.25, 0.5] {
            for (alpha, beta) in [(0.2, 0.8), (0.8, 0.3), (0.8, 0.8), (0.3, 0.3), (1.0, 1.0)] {
                let j = bulk(alpha, beta, p).unwrap().current;
                for l in [4, 7, 10] {
                    let d = l as f64 * (OpenChain::new(l, alpha, beta, p).unwrap().current() - j);
                    assert!(d.abs() < 0.5, "p {p}, ({alpha}, {beta}), L {l}: L·ΔJ = {d}");
                }
            }
        }
    }
}
