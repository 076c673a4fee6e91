//! NaSch `vmax = 1` on a finite ring of `L` sites with `N` vehicles: exact stationary results
//! (not in the paper, whose results are for `L → ∞`).
//!
//! For `vmax = 1` every vehicle's speed is 1 before braking, so the state after a step is the set
//! of occupied sites and the parallel update is a Markov chain on the `C(L, N)` configurations.
//! Its stationary measure is `P(C) ∝ p^(−B(C))`, `B(C)` the number of vehicles with a gap ≥ 1:
//! a product over vehicles of `w(0) = 1`, `w(n ≥ 1) = 1/p`, conditioned on the gaps adding up to
//! `M = L − N` (checked against the full chain, every configuration, in `tests/finite_ring.rs`).
//! With `Z_K(S) = Σ_b C(K, b) C(S − 1, b − 1) p^(−b)`, the weight of `K` gaps holding `S` empty
//! sites (`b` of them non-zero),
//!
//! * the gap of a vehicle: `P_L(n) = w(n) Z_{N−1}(M − n) / Z_N(M)`;
//! * the flux `J = q (N/L) (1 − P_L(0))`, a vehicle moving when its gap is ≥ 1 and it does not brake;
//! * the jammed fraction (speed 0 in the move) `1 − q (1 − P_L(0))`;
//! * the distance between jams: given the configuration, each vehicle with a gap ≥ 1 moves with
//!   probability `q`, so a vehicle is *jammed* with weight 1 whatever its gap and *moving* with
//!   weight `q/p` (gap ≥ 1). Between a jammed vehicle and the next jammed one ahead at distance
//!   `k` there are `r` moving vehicles, and the `k − r` empty sites split into `C(k − r, r)` ways;
//!   with `Σ_{s ≤ S} Z_K(s) = Σ_b C(K, b) C(S, b) p^(−b)` =: `Y_K(S)`,
//!   `P̃_L(k) = Σ_r C(k − r, r) (q/p)^r Y_{N−2−r}(M − k + r) / Y_{N−1}(M)`, and a lone jammed
//!   vehicle has distance `L − 1` (weight `(q/p)^(N−1) C(M, N − 1)`), as the engine counts it.
//!
//! All sums are done in log space over a table of `ln n!`, from the peak of each sum outwards, so
//! rings of `L = 10^6` sites and more are exact to about `1e-10` relative.
//!
//! Domain: `0 < p ≤ 1`. At `p = 1` nothing moves and every configuration is stationary; the
//! results are those of the uniform measure, the engine's initial state, which it then keeps.

use crate::DomainError;

/// Largest ring: the table of `ln n!` holds `L + 1` numbers.
pub const MAX_LENGTH: u64 = 100_000_000;

/// The stationary state of one ring.
#[derive(Clone, Debug)]
pub struct FiniteRing {
    length: u64,
    vehicles: u64,
    p: f64,
    /// `ln n!` for `n = 0..=L`.
    ln_fact: Vec<f64>,
}

fn domain(parameter: &'static str, value: f64, allowed: &'static str) -> DomainError {
    DomainError::Outside {
        parameter,
        value,
        allowed,
    }
}

/// `ln Σ_{b = lo..=hi} e^term(b)` for a log-concave `term` (binomial coefficients times a power
/// are): from the peak outwards, stopping where terms fall below `e^-60` of it. So a sum over
/// `10^5` values of `b` costs a few hundred terms.
fn peaked_log_sum(lo: i64, hi: i64, term: impl Fn(i64) -> f64) -> f64 {
    if lo > hi {
        return f64::NEG_INFINITY;
    }
    // The first b whose successor is not larger: the peak of a unimodal sequence.
    let (mut a, mut z) = (lo, hi);
    while a < z {
        let mid = a + (z - a) / 2;
        if term(mid + 1) > term(mid) {
            a = mid + 1;
        } else {
            z = mid;
        }
    }
    let top = term(a);
    if top == f64::NEG_INFINITY {
        return top;
    }
    let mut sum = 1.0;
    for dir in [-1i64, 1] {
        let mut b = a + dir;
        while (lo..=hi).contains(&b) {
            let t = term(b) - top;
            if t < -60.0 {
                break;
            }
            sum += t.exp();
            b += dir;
        }
    }
    top + sum.ln()
}

impl FiniteRing {
    /// The ring of `length` sites with `vehicles` vehicles and braking probability `p`.
    pub fn new(length: u64, vehicles: u64, p: f64) -> Result<FiniteRing, DomainError> {
        if length == 0 || length > MAX_LENGTH {
            return Err(domain("length", length as f64, "1 <= L <= 10^8"));
        }
        if vehicles == 0 || vehicles > length {
            return Err(domain("vehicles", vehicles as f64, "1 <= N <= L"));
        }
        if !(p > 0.0 && p <= 1.0) {
            return Err(domain(
                "p",
                p,
                "0 < p <= 1 (at p = 0 the dynamics is deterministic: no unique stationary state)",
            ));
        }
        // Neumaier-compensated running sum: ln n! to full precision even for n = 10^8.
        let mut ln_fact = Vec::with_capacity(length as usize + 1);
        let (mut sum, mut comp) = (0.0f64, 0.0f64);
        ln_fact.push(0.0);
        for n in 1..=length {
            let x = (n as f64).ln();
            let t = sum + x;
            comp += if sum.abs() >= x.abs() {
                (sum - t) + x
            } else {
                (x - t) + sum
            };
            sum = t;
            ln_fact.push(sum + comp);
        }
        Ok(FiniteRing {
            length,
            vehicles,
            p,
            ln_fact,
        })
    }

    fn empty(&self) -> u64 {
        self.length - self.vehicles
    }

    /// `ln C(n, k)`, `−∞` outside `0 <= k <= n`.
    fn ln_choose(&self, n: i64, k: i64) -> f64 {
        if k < 0 || n < 0 || k > n {
            return f64::NEG_INFINITY;
        }
        let f = |i: i64| self.ln_fact[i as usize];
        f(n) - f(k) - f(n - k)
    }

    /// `ln Z_K(S)`.
    fn ln_z(&self, k: i64, s: i64) -> f64 {
        if k < 0 || s < 0 {
            return f64::NEG_INFINITY;
        }
        if s == 0 {
            return 0.0;
        }
        let lx = -self.p.ln();
        peaked_log_sum(1, k.min(s), |b| {
            self.ln_choose(k, b) + self.ln_choose(s - 1, b - 1) + b as f64 * lx
        })
    }

    /// `ln Y_K(S) = ln Σ_{s ≤ S} Z_K(s)`.
    fn ln_y(&self, k: i64, s: i64) -> f64 {
        if k < 0 || s < 0 {
            return f64::NEG_INFINITY;
        }
        let lx = -self.p.ln();
        peaked_log_sum(0, k.min(s), |b| {
            self.ln_choose(k, b) + self.ln_choose(s, b) + b as f64 * lx
        })
    }

    /// `P_L(n)`: the probability that a vehicle has `n` empty sites ahead.
    pub fn gap(&self, n: u64) -> f64 {
        let (nv, m) = (self.vehicles as i64, self.empty() as i64);
        if n as i64 > m {
            return 0.0;
        }
        let lw = if n == 0 { 0.0 } else { -self.p.ln() };
        (lw + self.ln_z(nv - 1, m - n as i64) - self.ln_z(nv, m)).exp()
    }

    /// `P_L(n)` for `n = 0..=x_max`.
    pub fn gap_distribution(&self, x_max: u64) -> Vec<f64> {
        (0..=x_max).map(|n| self.gap(n)).collect()
    }

    /// Vehicles moved per site and step.
    pub fn flux(&self) -> f64 {
        let c = self.vehicles as f64 / self.length as f64;
        (1.0 - self.p) * c * (1.0 - self.gap(0))
    }

    /// The fraction of vehicles with speed 0 in the move.
    pub fn jammed_fraction(&self) -> f64 {
        1.0 - (1.0 - self.p) * (1.0 - self.gap(0))
    }

    /// `P̃_L(k)`: given a jammed vehicle, the probability that the next jammed vehicle ahead is
    /// `k` sites away (`L − 1` for a lone jammed vehicle). 0 when no vehicle can be jammed.
    pub fn jam_distance(&self, k: u64) -> f64 {
        let (nv, m, l) = (self.vehicles as i64, self.empty() as i64, self.length);
        let q = 1.0 - self.p;
        let ln_ratio = (q / self.p).ln();
        let per_moving = |r: i64| if r == 0 { 0.0 } else { r as f64 * ln_ratio };
        let denominator = self.ln_y(nv - 1, m);
        let numerator = if k == l - 1 {
            // A lone jammed vehicle: every other vehicle moves (N = 1 is always lone).
            per_moving(nv - 1) + self.ln_choose(m, nv - 1)
        } else {
            self.ln_pair(k as i64)
        };
        (numerator - denominator).exp()
    }

    /// `ln Σ_r C(k − r, r) (q/p)^r Y_{N−2−r}(M − k + r)`: the next jammed vehicle ahead is another
    /// one, `k` sites away.
    fn ln_pair(&self, k: i64) -> f64 {
        let (nv, m) = (self.vehicles as i64, self.empty() as i64);
        let q = 1.0 - self.p;
        let ln_ratio = (q / self.p).ln();
        let terms: Vec<f64> = (0..=(k / 2).min(nv - 2))
            .map(|r| {
                let moving = if r == 0 { 0.0 } else { r as f64 * ln_ratio };
                self.ln_choose(k - r, r) + moving + self.ln_y(nv - 2 - r, m - k + r)
            })
            .collect();
        let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if top == f64::NEG_INFINITY {
            return top;
        }
        top + terms.iter().map(|t| (t - top).exp()).sum::<f64>().ln()
    }

    /// `P̃_L(k)` for `k = 0..=x_max`.
    pub fn jam_distance_distribution(&self, x_max: u64) -> Vec<f64> {
        (0..=x_max).map(|k| self.jam_distance(k)).collect()
    }
}
