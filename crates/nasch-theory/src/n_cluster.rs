//! The n-cluster approximation for the NaSch model (Schreckenberg, Schadschneider, Nagel & Ito,
//! PRE 51, 2939 (1995)): a site is empty or holds a vehicle with the speed of its last move,
//! `0..=vmax`; the stationary state is approximated by a measure in which a site depends on the
//! `n − 1` sites behind it only,
//! `P(σ1 … σm) = P(σ1 … σn) Π_k P(σk | σ(k−n+1) … σ(k−1))`,
//! and the `n`-site probabilities are the fixed point of one parallel update applied to that
//! measure.
//!
//! The new state of `n` sites depends on the old state of `n + 2 vmax` sites: vehicles up to
//! `vmax` sites behind can move in, and a vehicle's move depends on the `vmax` sites ahead of
//! it. The transitions of every window configuration are listed once; an iteration weighs them
//! with the current measure. The window has `(vmax + 2)^(n + 2 vmax)` configurations, which
//! bounds `n` ([`MAX_WINDOW`]): `n ≤ 11` for `vmax = 1`, `n ≤ 6` for `vmax = 2` (about 6 s),
//! `n ≤ 3` for `vmax = 3` (about 4 s), and not even `n = 1` for `vmax ≥ 4` (`6^9`
//! configurations; `7^11` for `vmax = 5`).
//!
//! Parallel-update states that no configuration leads to (Garden of Eden states) get weight 0
//! after the first step, as they should.

use crate::error::{check_density, check_p};
use crate::DomainError;

/// Most window configurations `(vmax + 2)^(n + 2 vmax)` a solve may enumerate (memory about
/// 40 bytes each, seconds per thousand iterations).
pub const MAX_WINDOW: u64 = 1 << 21;

/// Iterations before the solver gives up.
const MAX_ITERATIONS: u64 = 100_000;

/// Largest change of any cluster probability in the last iteration when converged.
const TOLERANCE: f64 = 1e-13;

/// The n-cluster stationary state at one `(vmax, n, c, p)`.
#[derive(Clone, Debug)]
pub struct NCluster {
    vmax: usize,
    n: usize,
    c: f64,
    /// `P(σ1 … σn)`, index `Σ σk (vmax + 2)^(n − k)`; state 0 is empty, `1 + v` a vehicle that
    /// moved `v`.
    probs: Vec<f64>,
    iterations: u64,
}

fn domain(parameter: &'static str, value: f64, allowed: &'static str) -> DomainError {
    DomainError {
        parameter,
        value,
        allowed,
    }
}

/// Whether the n-cluster approximation can be solved at these parameters, without solving it.
pub fn check(vmax: u32, n: u32, c: f64, p: f64) -> Result<(), DomainError> {
    check_density(c)?;
    check_p(p)?;
    if vmax == 0 {
        return Err(domain("vmax", 0.0, "vmax ≥ 1"));
    }
    if n == 0 {
        return Err(domain("n", 0.0, "n ≥ 1"));
    }
    let window = (vmax as u64 + 2).checked_pow(n + 2 * vmax);
    if window.is_none_or(|w| w > MAX_WINDOW) {
        return Err(domain(
            "n",
            n as f64,
            "(vmax + 2)^(n + 2 vmax) ≤ 2^21 window configurations: n ≤ 11 for vmax = 1, \
             n ≤ 6 for vmax = 2, n ≤ 3 for vmax = 3; for vmax ≥ 4 not even n = 1 fits \
             (6^9 configurations)",
        ));
    }
    Ok(())
}

/// One window configuration's possible results on the `n` target sites.
struct Transitions {
    /// `(window configuration, target configuration, probability)`, by window configuration.
    list: Vec<(u32, u32, f64)>,
}

/// Every window configuration's transitions: sites `0..w` of the window are the `n` target
/// sites with `vmax` sites on either side.
fn transitions(vmax: usize, n: usize, p: f64) -> Transitions {
    let k = vmax + 2;
    let w = n + 2 * vmax;
    let configs = k.pow(w as u32);
    let mut list = Vec::new();
    let mut sigma = vec![0usize; w];
    // (landing site, state) options of each vehicle that may land on a target site.
    let mut movers: Vec<[(usize, usize, f64); 2]> = Vec::new();
    for index in 0..configs {
        let mut rest = index;
        for s in sigma.iter_mut().rev() {
            *s = rest % k;
            rest /= k;
        }
        movers.clear();
        // Vehicles beyond the target's last site never land on it.
        for x in 0..vmax + n {
            if sigma[x] == 0 {
                continue;
            }
            let v = sigma[x] - 1;
            let gap = (1..=vmax).take_while(|&d| sigma[x + d] == 0).count();
            let v2 = (v + 1).min(vmax).min(gap);
            let options = if v2 == 0 {
                [(x, 1, 1.0), (x, 1, 0.0)]
            } else {
                [(x + v2, 1 + v2, 1.0 - p), (x + v2 - 1, v2, p)]
            };
            let lands =
                |&(at, _, pr): &(usize, usize, f64)| pr > 0.0 && (vmax..vmax + n).contains(&at);
            if options.iter().any(lands) {
                movers.push(options);
            }
        }
        // Every combination of the movers' outcomes.
        let m = movers.len();
        for outcome in 0..1u32 << m {
            let mut prob = 1.0;
            let mut tau = vec![0usize; n];
            for (i, options) in movers.iter().enumerate() {
                let (at, state, pr) = options[((outcome >> i) & 1) as usize];
                prob *= pr;
                if (vmax..vmax + n).contains(&at) {
                    tau[at - vmax] = state;
                }
            }
            if prob > 0.0 {
                let t = tau.iter().fold(0usize, |a, &s| a * k + s);
                list.push((index as u32, t as u32, prob));
            }
        }
    }
    Transitions { list }
}

impl NCluster {
    /// Iterates the update from a product measure of vehicles at speed 0 with density `c` to
    /// its fixed point.
    pub fn solve(vmax: u32, n: u32, c: f64, p: f64) -> Result<NCluster, DomainError> {
        check(vmax, n, c, p)?;
        let (vmax, n) = (vmax as usize, n as usize);
        let k = vmax + 2;
        let w = n + 2 * vmax;
        let size = k.pow(n as u32);
        let mut probs: Vec<f64> = (0..size)
            .map(|i| {
                (0..n).fold(1.0, |a, j| match (i / k.pow(j as u32)) % k {
                    0 => a * (1.0 - c),
                    1 => a * c,
                    _ => 0.0,
                })
            })
            .collect();
        let t = transitions(vmax, n, p);
        let mut window = vec![0.0; k.pow(w as u32)];
        let mut next = vec![0.0; size];
        for iteration in 1..=MAX_ITERATIONS {
            window_measure(&probs, k, n, w, &mut window);
            next.fill(0.0);
            for &(from, to, pr) in &t.list {
                next[to as usize] += window[from as usize] * pr;
            }
            let change = next
                .iter()
                .zip(&probs)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            std::mem::swap(&mut probs, &mut next);
            if change < TOLERANCE {
                return Ok(NCluster {
                    vmax,
                    n,
                    c,
                    probs,
                    iterations: iteration,
                });
            }
        }
        Err(domain(
            "c",
            c,
            "densities where the n-cluster iteration converges within 100000 steps",
        ))
    }

    /// Iterations the solve took.
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// Single-site probabilities: `[empty, speed 0, …, speed vmax]`.
    fn site(&self) -> Vec<f64> {
        let k = self.vmax + 2;
        let mut one = vec![0.0; k];
        let below = k.pow(self.n as u32 - 1);
        for (i, &pr) in self.probs.iter().enumerate() {
            one[i / below] += pr;
        }
        one
    }

    /// The distribution of the speeds vehicles moved with in the last step.
    pub fn speeds(&self) -> Vec<f64> {
        let one = self.site();
        let cars: f64 = one[1..].iter().sum();
        one[1..].iter().map(|&x| x / cars).collect()
    }

    /// Flux `J = Σ v P(vehicle with speed v)` per site and step.
    pub fn flux(&self) -> f64 {
        self.site()[1..]
            .iter()
            .enumerate()
            .map(|(v, &x)| v as f64 * x)
            .sum()
    }

    /// Density of the fixed point (the update conserves it; a check on the solve).
    pub fn density(&self) -> f64 {
        self.site()[1..].iter().sum()
    }

    /// Fraction of vehicles at speed 0.
    pub fn jammed_fraction(&self) -> f64 {
        self.speeds()[0]
    }

    /// `P(gap = g)` for `g = 0..=x_max`: the measure of "a vehicle, `g` empty sites, a vehicle"
    /// over the density.
    pub fn gap_distribution(&self, x_max: u64) -> Vec<f64> {
        let (k, n) = (self.vmax + 2, self.n);
        let mut out = Vec::with_capacity(x_max as usize + 1);
        // Short strings (at most n − 1 sites) straight from the marginals of the n-site
        // probabilities.
        let start = n.saturating_sub(2);
        for g in 0..start.min(x_max as usize + 1) {
            let mut sum = 0.0;
            for a in 1..k {
                for b in 1..k {
                    let mut string = vec![a];
                    string.extend(std::iter::repeat_n(0, g));
                    string.push(b);
                    sum += self.marginal(&string);
                }
            }
            out.push(sum / self.c);
        }
        // Longer ones by extending "vehicle, g empty sites" one site at a time, keeping its
        // last n − 1 sites (a single state when n = 1).
        let suffixes = k.pow(n as u32 - 1);
        let cond = conditionals(&self.probs, k, n);
        let mut weight = vec![0.0; suffixes];
        if n == 1 {
            weight[0] = self.c;
        } else {
            for a in 1..k {
                let mut string = vec![a];
                string.extend(std::iter::repeat_n(0, n - 2));
                let suffix = string.iter().fold(0, |x, &s| x * k + s);
                weight[suffix] += self.marginal(&string);
            }
        }
        for _ in start..=x_max as usize {
            let mut closed = 0.0;
            let mut next = vec![0.0; suffixes];
            for (suffix, &wt) in weight.iter().enumerate().filter(|(_, &w)| w > 0.0) {
                closed += wt * (1..k).map(|s| cond[suffix * k + s]).sum::<f64>();
                next[(suffix * k) % suffixes] += wt * cond[suffix * k];
            }
            out.push(closed / self.c);
            weight = next;
        }
        out.truncate(x_max as usize + 1);
        out
    }

    /// Probability of the string `states` (at most `n` sites) on consecutive sites.
    fn marginal(&self, states: &[usize]) -> f64 {
        let k = self.vmax + 2;
        let free = (self.n - states.len()) as u32;
        let base = states.iter().fold(0, |x, &s| x * k + s) * k.pow(free);
        self.probs[base..base + k.pow(free)].iter().sum()
    }
}

/// `P(σ | previous n − 1 sites)` for every n-site configuration (0 after an impossible prefix).
fn conditionals(probs: &[f64], k: usize, n: usize) -> Vec<f64> {
    let mut cond = vec![0.0; probs.len()];
    for prefix in 0..k.pow(n as u32 - 1) {
        let row = &probs[prefix * k..prefix * k + k];
        let m: f64 = row.iter().sum();
        if m > 0.0 {
            for s in 0..k {
                cond[prefix * k + s] = row[s] / m;
            }
        }
    }
    cond
}

/// `window[σ]`: the cluster measure of every `w`-site configuration.
fn window_measure(probs: &[f64], k: usize, n: usize, w: usize, window: &mut [f64]) {
    let prefixes = k.pow(n as u32 - 1);
    let cond = conditionals(probs, k, n);
    // Extend the n-site probabilities one site at a time, in place: configuration `idx` of
    // length L becomes `idx·k + s` of length L + 1, at or above `idx`, so walking down never
    // overwrites an entry still to be read.
    window[..probs.len()].copy_from_slice(probs);
    let mut current = probs.len();
    for _ in n..w {
        for idx in (0..current).rev() {
            let wt = window[idx];
            let last = idx % prefixes;
            for s in 0..k {
                window[idx * k + s] = wt * cond[last * k + s];
            }
        }
        current *= k;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::two_cluster;

    #[test]
    fn conserves_density_and_normalises() {
        for (vmax, n, c, p) in [
            (1, 2, 0.3, 0.5),
            (2, 3, 0.2, 0.5),
            (2, 4, 0.5, 0.9),
            (3, 2, 0.1, 0.25),
        ] {
            let m = NCluster::solve(vmax, n, c, p).unwrap();
            assert!(
                (m.density() - c).abs() < 1e-12,
                "{vmax} {n}: {}",
                m.density()
            );
            let gaps = m.gap_distribution(4000);
            let total: f64 = gaps.iter().sum();
            assert!((total - 1.0).abs() < 1e-9, "{vmax} {n}: Σ P(g) = {total}");
            let mean: f64 = gaps.iter().enumerate().map(|(g, &x)| g as f64 * x).sum();
            assert!((mean - (1.0 - c) / c).abs() < 1e-8, "mean gap {mean}");
            let speeds: f64 = m.speeds().iter().sum();
            assert!((speeds - 1.0).abs() < 1e-12);
        }
    }

    /// For vmax = 1 the 2-cluster result (Eq. 12) is the exact stationary state.
    #[test]
    fn vmax_1_gives_eq_12_from_n_2_on() {
        for (c, p) in [(0.1, 0.5), (0.3, 0.5), (0.5, 0.25), (0.8, 0.9)] {
            for n in [2, 3] {
                let m = NCluster::solve(1, n, c, p).unwrap();
                let j = two_cluster::flux(c, p).unwrap();
                assert!(
                    (m.flux() - j).abs() < 1e-10,
                    "n = {n}, c = {c}: {} vs {j}",
                    m.flux()
                );
                for (g, &x) in m.gap_distribution(30).iter().enumerate() {
                    let exact = two_cluster::gap(c, p, g as u64).unwrap();
                    assert!(
                        (x - exact).abs() < 1e-10,
                        "n = {n}, c = {c}, gap {g}: {x} vs {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn too_large_a_cluster_is_an_error_not_a_hang() {
        assert!(check(2, 6, 0.2, 0.5).is_ok());
        let e = check(2, 7, 0.2, 0.5).unwrap_err();
        assert_eq!(e.parameter, "n");
        assert!(check(5, 1, 0.2, 0.5).is_err());
        assert!(check(4, 1, 0.2, 0.5).is_err());
        assert!(check(1, 11, 0.2, 0.5).is_ok());
        assert!(check(3, 3, 0.2, 0.5).is_ok());
        assert!(check(3, 4, 0.2, 0.5).is_err());
        assert!(check(2, 0, 0.2, 0.5).is_err());
        assert!(check(2, 3, 1.0, 0.5).is_err());
    }
}
