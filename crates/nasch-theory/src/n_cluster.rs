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
//! it. Two ways to sum over that window, with the same result (tested to 1e-13):
//!
//! * **listed** (`vmax ≤ 2`): the transitions of every window configuration are listed once
//!   and an iteration weighs them with the current measure. The window has
//!   `(vmax + 2)^(n + 2 vmax)` configurations ([`MAX_WINDOW`]): `n ≤ 11` for `vmax = 1`,
//!   `n ≤ 6` for `vmax = 2` (n = 5: 1-5 s per density).
//! * **scanned** (`vmax ≥ 3`): the window is read site by site, keeping only what the rest of
//!   the sum needs — the last `n − 1` sites (the measure's context), the nearest vehicle behind
//!   whose gap is still open, and the new states of the target sites decided so far; a transfer
//!   matrix over `(vmax + 2)^(2n − 1) (1 + vmax (vmax + 1))` states ([`MAX_SCAN`],
//!   [`MAX_SCAN_WORK`]): `n ≤ 4` for `vmax = 3`, `n ≤ 3` for `vmax = 4 … 6`, `n ≤ 2` up to
//!   `vmax = 16`, `n = 1` up to `vmax = 62`. Per density at p = 0.5 (0.9): vmax = 3, n = 3
//!   0.2 s, n = 4 10 s (38 s); vmax = 5, n = 2 0.03 s, n = 3 3.5 s (10 s).
//!
//! Parallel-update states that no configuration leads to (Garden of Eden states) get weight 0
//! after the first step, as they should.

use crate::error::{check_density, check_p};
use crate::fixed_point::{self, Anderson};
use crate::DomainError;
use std::sync::atomic::AtomicBool;

/// Most window configurations `(vmax + 2)^(n + 2 vmax)` a solve may list (memory about 40
/// bytes each, seconds per thousand iterations).
pub const MAX_WINDOW: u64 = 1 << 21;

/// Most transfer-matrix states `(vmax + 2)^(2n − 1) (1 + vmax (vmax + 1))` a scanned solve may
/// keep (two layers of 8 bytes each) where the window cannot be listed.
pub const MAX_SCAN: u64 = 1 << 21;

/// Most state moves one scanned update may make, `(n + 2 vmax) (vmax + 2)` per state (about
/// 0.1 s per iteration at this bound; an iteration over the states with weight is faster).
pub const MAX_SCAN_WORK: u64 = 1 << 31;

/// The allowed `n`, in words, for the error that refuses one.
const ALLOWED_N: &str = "n ≤ 11 for vmax = 1, n ≤ 6 for vmax = 2, n ≤ 4 for vmax = 3, \
     n ≤ 3 for vmax = 4 … 6, n ≤ 2 for vmax = 7 … 16, n = 1 for vmax = 17 … 62, none above \
     (the window sum lists at most 2^21 configurations or keeps at most 2^21 states)";

/// Iterations before the solver gives up.
const MAX_ITERATIONS: u64 = 100_000;

/// Largest change of any cluster probability under one update at the solution (the update is
/// iterated with Anderson mixing, `fixed_point`).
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
    DomainError::Outside {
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
    if method(vmax, n).is_none() {
        return Err(domain("n", n as f64, ALLOWED_N));
    }
    Ok(())
}

/// How the window is summed over.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    Listed,
    Scanned,
}

/// The faster way to sum over the window at `(vmax, n)`, or `None` if neither fits: the list
/// for `vmax ≤ 2` (vmax = 2, n = 5: 0.9 s against 18 s scanned at c = 0.2, p = 0.5), the scan
/// above (vmax = 3, n = 3: 0.2 s against 4 s listed).
fn method(vmax: u32, n: u32) -> Option<Method> {
    let k = vmax as u64 + 2;
    let window = k.checked_pow(n + 2 * vmax);
    if vmax <= 2 && window.is_some_and(|w| w <= MAX_WINDOW) {
        return Some(Method::Listed);
    }
    let states = k
        .checked_pow(2 * n - 1)
        .and_then(|s| s.checked_mul(1 + vmax as u64 * (vmax as u64 + 1)));
    // Each of the n + 2 vmax sites read moves every state by one of k site states.
    let work = states.and_then(|s| s.checked_mul((n as u64 + 2 * vmax as u64) * k));
    (states.is_some_and(|s| s <= MAX_SCAN) && work.is_some_and(|w| w <= MAX_SCAN_WORK))
        .then_some(Method::Scanned)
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

/// Sums one parallel update over the window: the listed transitions or the scan.
enum Update {
    Listed {
        transitions: Transitions,
        /// Scratch: the measure of every window configuration.
        window: Vec<f64>,
    },
    Scanned(Scan),
}

/// The n-cluster fixed point at one `(vmax, n, p)` for any density: the window's transitions
/// (which depend on `vmax`, `n`, `p` only) are built once and reused by every [`Solver::solve`].
pub struct Solver {
    vmax: usize,
    n: usize,
    update: Update,
}

impl Solver {
    /// Builds the window sum for `(vmax, n, p)`; errors as [`check`].
    pub fn new(vmax: u32, n: u32, p: f64) -> Result<Solver, DomainError> {
        // The density is the solve's; any valid one checks the rest.
        check(vmax, n, 0.5, p)?;
        let update = match method(vmax, n) {
            Some(Method::Listed) => {
                let (vmax, n) = (vmax as usize, n as usize);
                Update::Listed {
                    transitions: transitions(vmax, n, p),
                    window: vec![0.0; (vmax + 2).pow((n + 2 * vmax) as u32)],
                }
            }
            Some(Method::Scanned) => Update::Scanned(Scan::new(vmax as usize, n as usize, p)),
            None => unreachable!("check refused (vmax, n) without a method"),
        };
        Ok(Solver {
            vmax: vmax as usize,
            n: n as usize,
            update,
        })
    }

    /// Iterates the update from a product measure of vehicles at speed 0 with density `c` to
    /// its fixed point.
    pub fn solve(&mut self, c: f64) -> Result<NCluster, DomainError> {
        self.solve_until(c, &AtomicBool::new(false))
    }

    /// [`Solver::solve`], ended with [`DomainError::Stopped`] when `stop` is set.
    pub fn solve_until(&mut self, c: f64, stop: &AtomicBool) -> Result<NCluster, DomainError> {
        check_density(c)?;
        let (vmax, n) = (self.vmax, self.n);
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
        // Vehicles in each cluster state: the update keeps their mean, n·c; the mixing's
        // positivity floor can break it, which a tilt by that count restores.
        let cars: Vec<usize> = (0..size)
            .map(|i| (0..n).filter(|&j| (i / k.pow(j as u32)) % k != 0).count())
            .collect();
        let settings = Anderson {
            depth: 8,
            tolerance: TOLERANCE,
            max_iterations: MAX_ITERATIONS,
        };
        let update = &mut self.update;
        let outcome = fixed_point::solve(
            &mut probs,
            settings,
            stop,
            |x, next| {
                next.fill(0.0);
                match &mut *update {
                    Update::Listed {
                        transitions,
                        window,
                    } => {
                        window_measure(x, k, n, w, window);
                        for &(from, to, pr) in &transitions.list {
                            next[to as usize] += window[from as usize] * pr;
                        }
                    }
                    Update::Scanned(scan) => scan.apply(x, next),
                }
            },
            |x| fixed_point::pin_mean_count(x, &cars, n as f64 * c),
        );
        match outcome {
            o if o.stopped => Err(DomainError::Stopped),
            o if o.converged => Ok(NCluster {
                vmax,
                n,
                c,
                probs,
                iterations: o.iterations,
            }),
            _ => Err(domain(
                "c",
                c,
                "densities where the n-cluster iteration converges within 100000 steps",
            )),
        }
    }
}

/// The window summed site by site (a transfer matrix). After site `x` a state holds the last
/// `min(x + 1, n − 1)` sites (the measure's context), the nearest vehicle behind whose gap is
/// still open (none, or its distance `d < vmax` behind site `x` and its speed), and the new
/// states of the target sites that vehicles have landed on (the others stay empty). The gap
/// of the open vehicle closes at the next vehicle or `vmax` sites on; then its move, in both
/// braking branches, is known, and where it lands is added to the target's new states.
struct Scan {
    vmax: usize,
    n: usize,
    p: f64,
    /// `1 + vmax (vmax + 1)`: no open vehicle, or `(d, v)`.
    opens: usize,
    /// `(vmax + 2)^(n − 1)`.
    contexts: usize,
    /// `(vmax + 2)^n`.
    outs: usize,
    /// The layer after the last site read, and the one being built; index
    /// `(context · opens + open) · outs + out`.
    layer: Vec<f64>,
    next: Vec<f64>,
    /// `cond[j][context · k + s]`: `P(s | the j sites before)` from the leading marginals.
    cond: Vec<Vec<f64>>,
}

impl Scan {
    /// `cond[j]`: `P(s | the j sites before)`, from the leading marginals of `probs` of length
    /// `j` and `j + 1`.
    fn conditionals(&mut self, probs: &[f64]) {
        let (n, k) = (self.n, self.vmax + 2);
        for j in 0..n {
            let below = k.pow((n - j - 1) as u32);
            let cond = &mut self.cond[j];
            cond.fill(0.0);
            for (i, &pr) in probs.iter().enumerate() {
                cond[i / below] += pr;
            }
            for row in cond.chunks_mut(k) {
                let m: f64 = row.iter().sum();
                if m > 0.0 {
                    row.iter_mut().for_each(|x| *x /= m);
                }
            }
        }
    }

    fn new(vmax: usize, n: usize, p: f64) -> Scan {
        let k = vmax + 2;
        let opens = 1 + vmax * (vmax + 1);
        let contexts = k.pow(n as u32 - 1);
        let outs = k.pow(n as u32);
        let states = contexts * opens * outs;
        Scan {
            vmax,
            n,
            p,
            opens,
            contexts,
            outs,
            layer: vec![0.0; states],
            next: vec![0.0; states],
            cond: (0..n).map(|j| vec![0.0; k.pow(j as u32 + 1)]).collect(),
        }
    }

    /// `next[τ]`: the measure after one update of the target configuration `τ`.
    fn apply(&mut self, probs: &[f64], next: &mut [f64]) {
        let (vmax, n, k) = (self.vmax, self.n, self.vmax + 2);
        self.conditionals(probs);
        let (opens, outs, contexts, p) = (self.opens, self.outs, self.contexts, self.p);
        // Where a vehicle at window site y with speed v and gap g lands, and in which state,
        // in each braking branch; as the change of the target index and its probability.
        let resolve = |y: usize, v: usize, g: usize| -> [(usize, f64); 2] {
            let u = (v + 1).min(vmax).min(g);
            let digit = |at: usize, state: usize| {
                if (vmax..vmax + n).contains(&at) {
                    state * k.pow((n - 1 - (at - vmax)) as u32)
                } else {
                    0
                }
            };
            if u == 0 {
                [(digit(y, 1), 1.0), (0, 0.0)]
            } else {
                [(digit(y + u, 1 + u), 1.0 - p), (digit(y + u - 1, u), p)]
            }
        };
        let open = |d: usize, v: usize| 1 + d * (vmax + 1) + v;
        self.layer.fill(0.0);
        self.layer[0] = 1.0;
        for x in 0..n + 2 * vmax {
            self.next.fill(0.0);
            let cond = &self.cond[x.min(n - 1)];
            for (idx, &wt) in self.layer.iter().enumerate() {
                if wt == 0.0 {
                    continue;
                }
                let out = idx % outs;
                let o = (idx / outs) % opens;
                let context = idx / (outs * opens);
                for s in 0..k {
                    let pr = cond[context * k + s];
                    if pr == 0.0 {
                        continue;
                    }
                    let wt = wt * pr;
                    let context = (context * k + s) % contexts;
                    let at = |o: usize, out: usize| (context * opens + o) * outs + out;
                    // The open vehicle at y = x − 1 − d, speed v.
                    let behind = (o > 0).then(|| ((o - 1) / (vmax + 1), (o - 1) % (vmax + 1)));
                    if s > 0 {
                        // A vehicle at x: it closes the open gap (d empty sites) and opens
                        // its own if it may still land on a target site.
                        let o2 = if x < vmax + n { open(0, s - 1) } else { 0 };
                        match behind {
                            Some((d, v)) => {
                                for (add, bp) in resolve(x - 1 - d, v, d) {
                                    if bp > 0.0 {
                                        self.next[at(o2, out + add)] += wt * bp;
                                    }
                                }
                            }
                            None => self.next[at(o2, out)] += wt,
                        }
                    } else {
                        match behind {
                            Some((d, v)) if d + 1 == vmax => {
                                for (add, bp) in resolve(x - 1 - d, v, vmax) {
                                    if bp > 0.0 {
                                        self.next[at(0, out + add)] += wt * bp;
                                    }
                                }
                            }
                            Some((d, v)) => self.next[at(open(d + 1, v), out)] += wt,
                            None => self.next[at(0, out)] += wt,
                        }
                    }
                }
            }
            std::mem::swap(&mut self.layer, &mut self.next);
        }
        // Every vehicle that may land on a target site has moved by now.
        for (idx, &wt) in self.layer.iter().enumerate() {
            next[idx % outs] += wt;
        }
    }
}

impl NCluster {
    /// Iterates the update from a product measure of vehicles at speed 0 with density `c` to
    /// its fixed point. [`Solver`] reuses the window sum across densities.
    pub fn solve(vmax: u32, n: u32, c: f64, p: f64) -> Result<NCluster, DomainError> {
        NCluster::solve_until(vmax, n, c, p, &AtomicBool::new(false))
    }

    /// [`NCluster::solve`], ended with [`DomainError::Stopped`] when `stop` is set.
    pub fn solve_until(
        vmax: u32,
        n: u32,
        c: f64,
        p: f64,
        stop: &AtomicBool,
    ) -> Result<NCluster, DomainError> {
        check(vmax, n, c, p)?;
        Solver::new(vmax, n, p)?.solve_until(c, stop)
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

    /// Probability that a site holds a jammed vehicle (speed 0 in the last move).
    pub fn jammed_density(&self) -> f64 {
        self.site()[1]
    }

    /// `P̃(k)` for `k = 0..=k_max`: the distance from a jammed vehicle to the next jammed
    /// vehicle ahead (sites in between), a first passage of the measure's Markov chain in
    /// space. Jammed vehicles do not move, so the distance after the move is the paper's
    /// (§4.1, states after step 3). The chain starts from the last `n − 1` sites ending in a
    /// jammed one and is absorbed at the next; its mean is `1/ρ0 − 1` with `ρ0` the
    /// [`Self::jammed_density`] (Kac's lemma), and for `n = 1` it is geometric.
    pub fn jam_distance_distribution(&self, k_max: u64) -> Vec<f64> {
        const JAMMED: usize = 1;
        let (k, n) = (self.vmax + 2, self.n);
        let suffixes = k.pow(n as u32 - 1);
        let cond = conditionals(&self.probs, k, n);
        let jammed = self.jammed_density();
        let mut weight = vec![0.0; suffixes];
        if n == 1 {
            weight[0] = 1.0;
        } else {
            // Contexts whose last site is jammed, weighted by the measure given that site.
            for (suffix, w) in weight.iter_mut().enumerate() {
                if suffix % k == JAMMED {
                    let string = digits(suffix, k, n - 1);
                    *w = self.marginal(&string) / jammed;
                }
            }
        }
        let mut out = Vec::with_capacity(k_max as usize + 1);
        let mut next = vec![0.0; suffixes];
        for _ in 0..=k_max {
            let mut absorbed = 0.0;
            next.fill(0.0);
            for (suffix, &wt) in weight.iter().enumerate().filter(|(_, &w)| w > 0.0) {
                let row = &cond[suffix * k..suffix * k + k];
                absorbed += wt * row[JAMMED];
                for (s, &pr) in row.iter().enumerate().filter(|&(s, _)| s != JAMMED) {
                    next[(suffix * k + s) % suffixes] += wt * pr;
                }
            }
            out.push(absorbed);
            std::mem::swap(&mut weight, &mut next);
        }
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

/// The `len` site states of configuration `index`, first site first.
fn digits(index: usize, k: usize, len: usize) -> Vec<usize> {
    (0..len)
        .rev()
        .map(|j| (index / k.pow(j as u32)) % k)
        .collect()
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

    /// One update of the same measure, summed both ways: every window configuration listed,
    /// and the window scanned site by site. The measure is an arbitrary positive one (not a
    /// fixed point), so that every transition carries weight.
    #[test]
    fn the_scan_sums_the_window_as_the_list_does() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (vmax, n) in [
            (1usize, 1usize),
            (1, 2),
            (1, 4),
            (2, 1),
            (2, 2),
            (2, 3),
            (3, 1),
            (3, 2),
        ] {
            for p in [0.0, 0.3, 0.9, 1.0] {
                let k = vmax + 2;
                let size = k.pow(n as u32);
                let mut probs: Vec<f64> = (0..size).map(|_| 0.05 + uniform()).collect();
                let total: f64 = probs.iter().sum();
                probs.iter_mut().for_each(|x| *x /= total);
                let w = n + 2 * vmax;
                let mut window = vec![0.0; k.pow(w as u32)];
                window_measure(&probs, k, n, w, &mut window);
                let mut listed = vec![0.0; size];
                for &(from, to, pr) in &transitions(vmax, n, p).list {
                    listed[to as usize] += window[from as usize] * pr;
                }
                let mut scanned = vec![0.0; size];
                Scan::new(vmax, n, p).apply(&probs, &mut scanned);
                for (t, (a, b)) in listed.iter().zip(&scanned).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-15 + 1e-12 * a.abs(),
                        "vmax {vmax}, n {n}, p {p}, target {t}: listed {a}, scanned {b}"
                    );
                }
            }
        }
    }

    /// Where the list does not fit (vmax = 5), the scanned solve conserves density and its gap
    /// distribution sums to 1.
    #[test]
    fn scanned_solves_conserve_density() {
        let mut solver = Solver::new(5, 2, 0.5).unwrap();
        assert!(matches!(solver.update, Update::Scanned(_)));
        for c in [0.05, 0.1, 0.3] {
            let m = solver.solve(c).unwrap();
            assert!((m.density() - c).abs() < 1e-12, "c = {c}: {}", m.density());
            let gaps: f64 = m.gap_distribution(5000).iter().sum();
            assert!((gaps - 1.0).abs() < 1e-9, "c = {c}: Σ P(g) = {gaps}");
        }
    }

    /// For vmax = 1 the n-cluster jam distance from n = 2 on is Eqs. (49)–(50), and for n = 1
    /// it is the geometric law of the product measure.
    #[test]
    fn jam_distance_is_eqs_49_50_for_vmax_1() {
        for (c, p) in [(0.1, 0.5), (0.3, 0.5), (0.5, 0.25), (0.8, 0.9), (0.05, 0.1)] {
            let exact = crate::jams::JamDistance::new(c, p).unwrap();
            for n in [2, 3, 4] {
                let m = NCluster::solve(1, n, c, p).unwrap();
                for (k, &x) in m.jam_distance_distribution(60).iter().enumerate() {
                    let e = exact.probability(k as u64);
                    assert!(
                        (x - e).abs() < 1e-10,
                        "n = {n}, c = {c}, p = {p}, k = {k}: {x} vs {e}"
                    );
                }
            }
            let m = NCluster::solve(1, 1, c, p).unwrap();
            let rho = m.jammed_density();
            for (k, &x) in m.jam_distance_distribution(60).iter().enumerate() {
                let geometric = rho * (1.0 - rho).powi(k as i32);
                assert!((x - geometric).abs() < 1e-14, "n = 1, k = {k}");
            }
        }
    }

    /// Normalised, and its mean is `1/ρ0 − 1` (a jam every `1/ρ0` sites on average).
    #[test]
    fn jam_distance_is_normalised_with_the_jammed_density_as_its_mean() {
        for (vmax, n, c, p) in [
            (2, 3, 0.2, 0.5),
            (2, 4, 0.1, 0.9),
            (3, 2, 0.15, 0.25),
            (5, 2, 0.1, 0.5),
        ] {
            let m = NCluster::solve(vmax, n, c, p).unwrap();
            let rho = m.jammed_density();
            let d = m.jam_distance_distribution(40_000);
            let total: f64 = d.iter().sum();
            let mean: f64 = d.iter().enumerate().map(|(k, &x)| k as f64 * x).sum();
            assert!(
                (total - 1.0).abs() < 1e-9,
                "{vmax} {n} {c} {p}: Σ = {total}"
            );
            let expect = 1.0 / rho - 1.0;
            assert!(
                (mean - expect).abs() < 1e-7 * expect,
                "{vmax} {n} {c} {p}: mean {mean} vs {expect}"
            );
        }
    }

    #[test]
    fn too_large_a_cluster_is_an_error_not_a_hang() {
        assert!(check(2, 6, 0.2, 0.5).is_ok());
        let e = check(2, 7, 0.2, 0.5).unwrap_err();
        assert_eq!(e.parameter(), "n");
        assert!(check(5, 3, 0.2, 0.5).is_ok());
        assert!(check(5, 4, 0.2, 0.5).is_err());
        assert!(check(4, 3, 0.2, 0.5).is_ok());
        assert!(check(4, 4, 0.2, 0.5).is_err());
        assert!(check(1, 11, 0.2, 0.5).is_ok());
        assert!(check(3, 3, 0.2, 0.5).is_ok());
        assert!(check(3, 4, 0.2, 0.5).is_ok());
        assert!(check(3, 5, 0.2, 0.5).is_err());
        assert!(check(16, 2, 0.2, 0.5).is_ok());
        assert!(check(17, 2, 0.2, 0.5).is_err());
        assert!(check(62, 1, 0.2, 0.5).is_ok());
        assert!(check(63, 1, 0.2, 0.5).is_err());
        assert!(check(255, 1, 0.2, 0.5).is_err());
        assert!(check(2, 0, 0.2, 0.5).is_err());
        assert!(check(2, 3, 1.0, 0.5).is_err());
    }
}
