//! Time headways of NaSch `vmax = 1` on the infinite ring: the distribution of the number of
//! steps between two successive vehicles crossing a fixed bond (not in the paper; Ghosh,
//! Majumdar & Chowdhury 1998 studied it next).
//!
//! # The chain
//!
//! Let the leader cross the bond in step 0. Just before that step the follower's gap `j` has the
//! stationary distribution `P(j)` of Eq. (12), independent of the leader's state (the 2-cluster
//! measure is a Markov chain in space, so consecutive gaps are independent). In step 0 the
//! leader hops and the follower hops with probability `q` if `j ≥ 1`, so after it the
//! follower's gap is `k` with
//!
//! `Q(1) = P(0) + q P(1)`, `Q(k) = q P(k) + p P(k − 1)` for `k ≥ 2`
//!
//! and it needs `k + 1` hops to cross. In each later step the follower hops with probability `q`
//! if its gap is at least 1, and the leader hops, independently, with the stationary hop
//! probability `g = J/c`; the headway is the step in which the follower's hops reach `k + 1`.
//! This is a two-variable chain (gap, hops still needed), computed exactly here step by step.
//!
//! Everything up to the leader's hops is exact. Treating the leader's hops as independent of
//! its past is the approximation: the leader has just hopped, so its own gap is smaller than a
//! stationary one. The chain keeps `P(1) = 0`, the mean `Σ t P(t) = 1/J` (to 1e-12) and the
//! symmetry `c ↔ 1 − c` (to 1e-16) exactly (tests below), but it is **not exact**: against the
//! Monte Carlo on rings of 10^5 sites (16 replicas, `examples/time_headway.rs`) it differs by up
//! to 6.7e-5 at `c = 0.3, p = 0.25` and 3.4e-5 at `c = 0.5, p = 0.5` (4–6σ), the same size and
//! sign as on rings of 10^4, so not a finite-ring effect. The true distribution is broader
//! (more very short and more long headways): the leader's hops are correlated in time. Where
//! it fails is therefore in the second moment and the tails, at the 1e-4 level; panels compare
//! with it within their error bars plus `1/L`, which that covers at `L ≤ 10^4`.

use crate::error::{check_density, check_p};
use crate::{two_cluster, DomainError};

/// Mass left unresolved at which the chain stops (the tail beyond is geometric and tiny).
const TAIL: f64 = 1e-15;

/// `P(t)` for `t = 0..=t_max`, the time-headway distribution (`P(0) = P(1) = 0`).
pub fn distribution(c: f64, p: f64, t_max: u64) -> Result<Vec<f64>, DomainError> {
    check_density(c)?;
    check_p(p)?;
    if p == 1.0 {
        return Err(DomainError::Outside {
            parameter: "p",
            value: p,
            allowed: "p < 1 for time headways (at p = 1 no vehicle moves)",
        });
    }
    let q = 1.0 - p;
    let g = two_cluster::flux(c, p)? / c;
    // Gaps that matter: where Eq. (12) still has mass above the tail.
    let mut k_max = 1usize;
    while two_cluster::gap(c, p, k_max as u64)? > TAIL * 1e-3 && k_max < 1_000_000 {
        k_max += 1;
    }
    let gaps: Vec<f64> = (0..=k_max + 1)
        .map(|j| two_cluster::gap(c, p, j as u64))
        .collect::<Result<_, _>>()?;
    // state[k][r]: gap k, r hops still needed (r >= 1); the gap can grow by one per step.
    let width = k_max + 2 + t_max as usize;
    let hops = k_max + 2;
    let mut state = vec![vec![0.0f64; hops + 1]; width + 1];
    for k in 1..=k_max + 1 {
        let qk = if k == 1 {
            gaps[0] + q * gaps[1]
        } else {
            q * gaps[k] + p * gaps[k - 1]
        };
        state[k][k + 1] += qk;
    }
    let mut out = vec![0.0; t_max as usize + 1];
    let mut next = state.clone();
    for (t, out_t) in out.iter_mut().enumerate().skip(1) {
        next.iter_mut().for_each(|row| row.fill(0.0));
        let mut left = 0.0;
        // The gap grows by at most one per step, and a follower never needs more hops than its
        // gap + 1.
        for (k, row) in state.iter().enumerate().take((k_max + 2 + t).min(width)) {
            for (r, &w) in row.iter().enumerate().take(hops.min(k + 1) + 1).skip(1) {
                if w == 0.0 {
                    continue;
                }
                let f = if k >= 1 { q } else { 0.0 };
                // Follower hops (f) or not, leader hops (g) or not, independently.
                for (df, pf) in [(1usize, f), (0, 1.0 - f)] {
                    if pf == 0.0 {
                        continue;
                    }
                    for (dl, pl) in [(1usize, g), (0, 1.0 - g)] {
                        let wt = w * pf * pl;
                        if wt == 0.0 {
                            continue;
                        }
                        if df == 1 && r == 1 {
                            *out_t += wt;
                        } else {
                            let k2 = k + dl - df;
                            next[k2.min(width)][r - df] += wt;
                            left += wt;
                        }
                    }
                }
            }
        }
        std::mem::swap(&mut state, &mut next);
        if left < TAIL {
            break;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_headway_of_one_step_and_all_the_mass() {
        for (c, p) in [(0.1, 0.5), (0.3, 0.25), (0.5, 0.5), (0.8, 0.1)] {
            let d = distribution(c, p, 20_000).unwrap();
            assert_eq!(d[0], 0.0);
            assert_eq!(d[1], 0.0);
            let total: f64 = d.iter().sum();
            assert!((total - 1.0).abs() < 1e-9, "c = {c}, p = {p}: {total}");
        }
    }
}

#[cfg(test)]
mod identities {
    use super::*;

    #[test]
    fn mean_is_one_over_flux_and_c_mirrors_one_minus_c() {
        for (c, p) in [(0.1, 0.5), (0.3, 0.25), (0.5, 0.75), (0.7, 0.1)] {
            let d = distribution(c, p, 20_000).unwrap();
            let mean: f64 = d.iter().enumerate().map(|(t, w)| t as f64 * w).sum();
            let j = crate::two_cluster::flux(c, p).unwrap();
            assert!(
                (mean * j - 1.0).abs() < 1e-12,
                "c = {c}, p = {p}: {mean} vs 1/J {}",
                1.0 / j
            );
            let mirror = distribution(1.0 - c, p, 20_000).unwrap();
            let diff = d
                .iter()
                .zip(&mirror)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                diff < 1e-15,
                "c = {c}, p = {p}: P_c and P_(1-c) differ by {diff}"
            );
        }
    }
}
