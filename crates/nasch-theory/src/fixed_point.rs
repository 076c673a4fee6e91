//! The fixed points the theories solve for, `x = G(x)` with `x` a probability vector, by
//! Anderson mixing (Walker & Ni, SIAM J. Numer. Anal. 49, 1715 (2011)): each step takes the
//! combination of the last few `G(x)` whose residuals cancel best. Plain iteration relaxes a
//! long gap tail diffusively (thousands of steps at low density); the mixing needs tens.
//!
//! The combination's weights sum to 1, so every linear constraint that `G` keeps (total mass,
//! mean gap) is kept by the mixed point too, until positivity is imposed: no entry of the mixed
//! point falls below a fraction of `G(x)`'s, and a caller's projection restores what that
//! broke (the mean gap, by an exponential tilt in `comf2`).
//!
//! [`BandedChain`] is the other half: the exact stationary vector of a chain whose states move
//! by a bounded amount (a vehicle's gap changes by at most `vmax` per step), by state
//! reduction, for preconditioners that replace the diffusive part of `G` by its exact answer.

use std::sync::atomic::{AtomicBool, Ordering};

/// The smallest fraction of an entry of `G(x)` the mixed point keeps.
const FLOOR: f64 = 0.01;

/// Evaluations without halving the best residual after which a solve is stalled.
const STALL: u64 = 1000;

/// A residual this many times the best one so far sends the solve back to the best point.
const RESET: f64 = 1e3;

/// Returns to the best point before giving up.
const MAX_RESETS: u32 = 20;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Whether the residual went below the tolerance.
    pub converged: bool,
    /// Whether the caller's stop flag ended the solve.
    pub stopped: bool,
    /// Whether the caller's watch ended it ([`solve_watching`]).
    pub gave_up: bool,
    /// Evaluations of `G`.
    pub iterations: u64,
    /// `max |G(x) − x|` at the returned `x`.
    pub residual: f64,
}

impl Outcome {
    /// A solve that ended after `iterations` at `residual`, not converged.
    fn ended(iterations: u64, residual: f64) -> Outcome {
        Outcome {
            converged: false,
            stopped: false,
            gave_up: false,
            iterations,
            residual,
        }
    }
}

/// Settings of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct Anderson {
    /// Residuals kept (the mixing's depth).
    pub depth: usize,
    /// Stop when `max |G(x) − x|` is below this.
    pub tolerance: f64,
    /// Give up after this many evaluations of `G`.
    pub max_iterations: u64,
}

impl Default for Anderson {
    fn default() -> Self {
        Anderson {
            depth: 8,
            tolerance: 1e-14,
            max_iterations: 20_000,
        }
    }
}

/// Iterates `map(x, out)` (which writes `G(x)` into `out`) from `x` to its fixed point, applying
/// `project` to every mixed point (to restore the constraints the positivity bound broke). On
/// success `x` holds the last `G(x)`; when the tolerance was not reached (too many evaluations,
/// or no progress: the residual not halved in 1000 evaluations) `x` holds the best point seen
/// and the outcome its residual, not converged, for the caller to accept or refuse. `stop`
/// set (by another thread) ends the solve at the next evaluation, `x` at the best point.
pub fn solve(
    x: &mut Vec<f64>,
    settings: Anderson,
    stop: &AtomicBool,
    map: impl FnMut(&[f64], &mut [f64]),
    project: impl FnMut(&mut [f64]),
) -> Outcome {
    solve_watching(x, settings, stop, map, project, |_, _| false)
}

/// [`solve`], ended early when `give_up(G(x), residual)` says the problem itself must change
/// (a `comf2` gap range that the iterates already show too short): `x` then holds that `G(x)`,
/// not converged.
pub fn solve_watching(
    x: &mut Vec<f64>,
    settings: Anderson,
    stop: &AtomicBool,
    mut map: impl FnMut(&[f64], &mut [f64]),
    mut project: impl FnMut(&mut [f64]),
    mut give_up: impl FnMut(&[f64], f64) -> bool,
) -> Outcome {
    let mut g = vec![0.0; x.len()];
    let mut f = vec![0.0; x.len()];
    let mut history = History::new(settings.depth.max(1), x.len());
    let mut best = f64::INFINITY;
    let mut best_x = x.clone();
    let mut resets = 0;
    let mut improved = 0;
    let mut iterations = 0;
    loop {
        if stop.load(Ordering::Relaxed) {
            x.clone_from(&best_x);
            return Outcome {
                stopped: true,
                ..Outcome::ended(iterations, best)
            };
        }
        map(x, &mut g);
        iterations += 1;
        f.iter_mut()
            .zip(g.iter().zip(x.iter()))
            .for_each(|(r, (a, b))| *r = a - b);
        let residual = max_abs(&f);
        if residual < settings.tolerance {
            std::mem::swap(x, &mut g);
            return Outcome {
                converged: true,
                ..Outcome::ended(iterations, residual)
            };
        }
        if give_up(&g, residual) {
            std::mem::swap(x, &mut g);
            return Outcome {
                gave_up: true,
                ..Outcome::ended(iterations, residual)
            };
        }
        let stalled = iterations - improved > STALL;
        if iterations >= settings.max_iterations || stalled || !residual.is_finite() {
            x.clone_from(&best_x);
            return Outcome::ended(iterations, best);
        }
        if residual > RESET * best {
            // The mixing went astray (near convergence its differences are rounding): go back
            // to the best point and start again from a plain step there.
            history.clear();
            x.clone_from(&best_x);
            resets += 1;
            if resets > MAX_RESETS {
                x.clone_from(&best_x);
                return Outcome::ended(iterations, best);
            }
            continue;
        }
        if residual < best {
            if residual < 0.5 * best {
                improved = iterations;
            }
            best = residual;
            best_x.clone_from(x);
        }
        let b = history.push(&mut f, &mut g);
        history.mix(&b, x);
        project(x);
    }
}

/// What the mixing remembers: the differences of successive residuals `f = G(x) − x` (`df`)
/// and of successive `G(x)` (`dg`), at most `depth` of each, the inner products of the `df`
/// (`gram`, updated as columns come and go), and the previous step's `f` and `G(x)`.
struct History {
    depth: usize,
    len: usize,
    df: Vec<Vec<f64>>,
    dg: Vec<Vec<f64>>,
    gram: Vec<Vec<f64>>,
    f_prev: Vec<f64>,
    g_prev: Vec<f64>,
}

impl History {
    fn new(depth: usize, len: usize) -> History {
        History {
            depth,
            len,
            df: Vec::with_capacity(depth),
            dg: Vec::with_capacity(depth),
            gram: Vec::new(),
            f_prev: Vec::new(),
            g_prev: Vec::new(),
        }
    }

    /// Forgets every column: the next step is a plain one.
    fn clear(&mut self) {
        self.df.clear();
        self.dg.clear();
        self.gram.clear();
        self.f_prev.clear();
    }

    /// Takes this step's residual `f` and `G(x)` `g` in (they become the previous ones; `f` and
    /// `g` are left holding storage to be rewritten in full) and returns `b_j = ⟨ΔF_j, f⟩` over
    /// the columns kept. The inner products are taken together ([`dots`]), each in index order:
    /// the iterates are bit for bit those of one loop per product.
    fn push(&mut self, f: &mut Vec<f64>, g: &mut Vec<f64>) -> Vec<f64> {
        let len = self.len;
        let b;
        if self.f_prev.is_empty() {
            b = Vec::new();
            self.f_prev = vec![0.0; len];
            self.g_prev = vec![0.0; len];
        } else {
            // The oldest columns' storage is reused for the new ones.
            let (mut column, mut gcol) = if self.df.len() == self.depth {
                self.gram.remove(0);
                self.gram.iter_mut().for_each(|row| {
                    row.remove(0);
                });
                (self.df.remove(0), self.dg.remove(0))
            } else {
                (vec![0.0; len], vec![0.0; len])
            };
            column
                .iter_mut()
                .zip(f.iter().zip(&self.f_prev))
                .for_each(|(c, (a, b))| *c = a - b);
            gcol.iter_mut()
                .zip(g.iter().zip(&self.g_prev))
                .for_each(|(c, (a, b))| *c = a - b);
            let m = self.df.len();
            let mut pairs: Vec<(&[f64], &[f64])> =
                self.df.iter().map(|d| (&d[..], &column[..])).collect();
            pairs.push((&column, &column));
            pairs.extend(self.df.iter().map(|d| (&d[..], &f[..])));
            pairs.push((&column, f));
            let mut sums = dots(&pairs);
            b = sums.split_off(m + 1);
            let products = sums;
            for (row, &pr) in self.gram.iter_mut().zip(&products[..m]) {
                row.push(pr);
            }
            self.gram.push(products);
            self.df.push(column);
            self.dg.push(gcol);
        }
        std::mem::swap(&mut self.f_prev, f);
        std::mem::swap(&mut self.g_prev, g);
        b
    }

    /// Writes the mixed point into `x`: `G(x) − Σ γ_j ΔG_j` with `γ` the least-squares
    /// coefficients of `b`, no entry below a fraction of `G(x)`'s. Limiting the whole step so
    /// that no entry goes negative instead stalls the mixing wherever a tail entry near zero
    /// wants to; clipping at zero empties states `G(x)` holds, which a map defined by
    /// conditional laws then sees as unreached (a jump the mixing cannot follow). The caller
    /// restores the constraints that bound broke.
    fn mix(&mut self, b: &[f64], x: &mut [f64]) {
        let gamma = least_squares(&mut self.gram, b);
        x.copy_from_slice(&self.g_prev);
        for (d, c) in self.dg.iter().zip(&gamma) {
            x.iter_mut().zip(d).for_each(|(xi, di)| *xi -= c * di);
        }
        x.iter_mut()
            .zip(&self.g_prev)
            .for_each(|(xi, gi)| *xi = xi.max(FLOOR * gi));
    }
}

/// Tilts `x` (entries in rows of `row` per gap, `0, 1, …`) to total 1 and mean gap `mean`,
/// `x_g ∝ x_g e^{λ g}`: it keeps zeros and signs, and is the identity on a vector that has both.
pub fn pin_mean_gap(x: &mut [f64], row: usize, mean: f64) {
    let by_gap: Vec<f64> = x.chunks(row).map(|r| r.iter().sum()).collect();
    let factors = tilt(&by_gap, mean);
    for (r, f) in x.chunks_mut(row).zip(factors) {
        r.iter_mut().for_each(|e| *e *= f);
    }
}

/// Tilts `x` to total 1 and mean `mean` of `count` (entry `i` counting `count[i]`, an integer
/// `0, 1, …`), `x_i ∝ x_i e^{λ count_i}`: the n-cluster measure's vehicles per cluster.
pub fn pin_mean_count(x: &mut [f64], count: &[usize], mean: f64) {
    let groups = count.iter().max().map_or(0, |m| m + 1);
    let mut by_count = vec![0.0; groups];
    for (&w, &k) in x.iter().zip(count) {
        by_count[k] += w;
    }
    let factors = tilt(&by_count, mean);
    for (e, &k) in x.iter_mut().zip(count) {
        *e *= factors[k];
    }
}

/// The factors `e^{λ g} / Z` that give weights `by_group` (group `g = 0, 1, …`) total 1 and
/// mean group `mean`.
fn tilt(by_group: &[f64], mean: f64) -> Vec<f64> {
    // e^{0 · g} is exactly 1: the first Newton step (and a vector already at its mean) needs
    // no exponentials.
    let factor = |lambda: f64, g: f64| {
        if lambda == 0.0 {
            1.0
        } else {
            (lambda * g).exp()
        }
    };
    let moments = |lambda: f64| {
        let (mut z, mut m1, mut m2) = (0.0, 0.0, 0.0);
        for (g, &w) in by_group.iter().enumerate() {
            let (g, e) = (g as f64, w * factor(lambda, g as f64));
            z += e;
            m1 += e * g;
            m2 += e * g * g;
        }
        (z, m1 / z, m2 / z - (m1 / z) * (m1 / z))
    };
    // Newton on λ: the mean is increasing in λ with slope the variance.
    let mut lambda = 0.0f64;
    for _ in 0..50 {
        let (_, m, var) = moments(lambda);
        if var.is_nan() || var <= 0.0 {
            break;
        }
        let step = ((mean - m) / var).clamp(-0.5, 0.5);
        lambda += step;
        if step.abs() < 1e-17 {
            break;
        }
    }
    let (z, _, _) = moments(lambda);
    (0..by_group.len())
        .map(|g| factor(lambda, g as f64) / z)
        .collect()
}

/// A Markov chain on states `0..n` whose transitions move a state by at most `band` places
/// (a vehicle's (gap, speed) chain, the gap changing by at most `vmax` per step), with its
/// stationary vector computed exactly, not by iteration: a diffusive gap tail that iteration
/// relaxes over thousands of steps costs one elimination here.
#[derive(Clone, Debug)]
pub struct BandedChain {
    n: usize,
    band: usize,
    /// Row `i`, column `j` at `i · (2 band + 1) + j + band − i`.
    weights: Vec<f64>,
}

impl BandedChain {
    /// The chain on `n` states with no transitions yet.
    pub fn new(n: usize, band: usize) -> BandedChain {
        BandedChain {
            n,
            band,
            weights: vec![0.0; n * (2 * band + 1)],
        }
    }

    fn at(&self, i: usize, j: usize) -> usize {
        i * (2 * self.band + 1) + j + self.band - i
    }

    /// Adds `w` to the rate from `from` to `to` (`|to − from| ≤ band`); rows need not be
    /// normalised, only their proportions matter.
    pub fn add(&mut self, from: usize, to: usize, w: f64) {
        debug_assert!(from.abs_diff(to) <= self.band);
        let k = self.at(from, to);
        self.weights[k] += w;
    }

    /// The stationary distribution by state reduction (Grassmann, Taksar & Heyman, Oper. Res.
    /// 33, 1107 (1985)): states are eliminated from the last down, each one's weight spread over
    /// the paths through it. Only sums of non-negative numbers appear, so it is accurate to
    /// rounding however slowly the chain mixes, and the band does not fill. A state from which
    /// the chain cannot come back below it (a trap of a truncated chain) gets weight 0: the
    /// vector is the stationary law of the class of state 0. `None` for an empty chain.
    pub fn stationary(&self) -> Option<Vec<f64>> {
        self.stationary_from(0)
    }

    /// As [`BandedChain::stationary`], the law of the class of state `reference` instead of
    /// state 0: states above it are eliminated from the last down, then those below it from
    /// state 0 up, both keeping the band. A chain whose low states are out of reach (a gap of
    /// 0 in free flow) is solved from a state it does reach. `None` for an empty chain or a
    /// reference outside it.
    pub fn stationary_from(&self, reference: usize) -> Option<Vec<f64>> {
        self.clone().into_stationary_from(reference)
    }

    /// [`BandedChain::stationary_from`], eliminating in the chain's own storage (a solver
    /// builds a chain per step, megabytes, and needs it once).
    pub fn into_stationary_from(mut self, reference: usize) -> Option<Vec<f64>> {
        let (n, b) = (self.n, self.band);
        if reference >= n {
            return None;
        }
        let mut a = std::mem::take(&mut self.weights);
        // A row's weights are its transition probabilities once normalised (state reduction on
        // raw weights would give the continuous-time chain with those rates instead).
        for row in a.chunks_mut(2 * b + 1) {
            let total: f64 = row.iter().sum();
            if total > 0.0 {
                row.iter_mut().for_each(|w| *w /= total);
            }
        }
        // `out[k]`: k's weight into the states left when it was eliminated.
        let mut out = vec![0.0; n];
        for k in (reference + 1..n).rev() {
            self.eliminate(&mut a, &mut out, k, k.saturating_sub(b)..k);
        }
        for k in 0..reference {
            self.eliminate(&mut a, &mut out, k, k + 1..(k + b + 1).min(reference + 1));
        }
        let mut pi = vec![0.0; n];
        pi[reference] = 1.0;
        for k in (0..reference).rev() {
            if out[k] > 0.0 {
                let left = k + 1..(k + b + 1).min(reference + 1);
                pi[k] = left.map(|i| pi[i] * a[self.at(i, k)]).sum::<f64>() / out[k];
            }
        }
        for k in reference + 1..n {
            if out[k] > 0.0 {
                let lo = k.saturating_sub(b);
                pi[k] = (lo..k).map(|i| pi[i] * a[self.at(i, k)]).sum::<f64>() / out[k];
            }
        }
        let total: f64 = pi.iter().sum();
        pi.iter_mut().for_each(|x| *x /= total);
        Some(pi)
    }

    /// Eliminates state `k`, the states `left` remaining around it: its weight into each is
    /// spread over the paths through it.
    fn eliminate(&self, a: &mut [f64], out: &mut [f64], k: usize, left: std::ops::Range<usize>) {
        let s: f64 = left.clone().map(|j| a[self.at(k, j)]).sum();
        out[k] = s;
        if s <= 0.0 {
            // k leads nowhere left: it and what it leads to are not reached from the reference
            // and back, and get no weight.
            return;
        }
        let width = left.len();
        // Row k's weights into `left`, contiguous in the band.
        let from_k = self.at(k, left.start);
        let kj: Vec<f64> = a[from_k..from_k + width].to_vec();
        for i in left.clone() {
            let into = a[self.at(i, k)];
            if into == 0.0 {
                continue;
            }
            let f = into / s;
            let from_i = self.at(i, left.start);
            // A zero weight of k adds +0.0 to a non-negative one: no change, no branch.
            for (ij, &w) in a[from_i..from_i + width].iter_mut().zip(&kj) {
                *ij += f * w;
            }
        }
    }
}

/// `max_i |x_i|` (0 for an empty `x`), in four interleaved lanes: the maximum does not depend
/// on the order, and one running maximum waits on the last.
fn max_abs(x: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for (l, v) in lanes.iter_mut().zip(c) {
            *l = l.max(v.abs());
        }
    }
    let tail = chunks
        .remainder()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    lanes.iter().fold(tail, |m, &l| m.max(l))
}

/// `Σ_i a_i b_i` of every pair, each summed in index order from −0.0 as `Iterator::sum` does
/// (so bit for bit the same), eight sums in one pass: a single sum waits on its last addition
/// at every entry, eight independent ones keep the adders busy.
fn dots(pairs: &[(&[f64], &[f64])]) -> Vec<f64> {
    let mut out = Vec::with_capacity(pairs.len());
    for group in pairs.chunks(8) {
        // The last group's sums by the smallest width that holds them.
        match group.len() {
            1 => out.extend_from_slice(&dots_of::<1>(group)),
            2 => out.extend_from_slice(&dots_of::<2>(group)),
            3 | 4 => out.extend_from_slice(&dots_of::<4>(group)[..group.len()]),
            _ => out.extend_from_slice(&dots_of::<8>(group)[..group.len()]),
        }
    }
    out
}

fn dots_of<const N: usize>(group: &[(&[f64], &[f64])]) -> [f64; N] {
    let mut acc = [-0.0f64; N];
    let Some(len) = group.iter().map(|(a, b)| a.len().min(b.len())).min() else {
        return acc;
    };
    // Pairs beyond the group's own are a copy of its first, whose sums are dropped.
    let pick = |k: usize| group.get(k).unwrap_or(&group[0]);
    let a: [&[f64]; N] = std::array::from_fn(|k| &pick(k).0[..len]);
    let b: [&[f64]; N] = std::array::from_fn(|k| &pick(k).1[..len]);
    for i in 0..len {
        for k in 0..N {
            acc[k] += a[k][i] * b[k][i];
        }
    }
    acc
}

/// `γ = argmin ‖f − Σ γ_j df_j‖₂` by the normal equations with the kept inner products `gram`
/// and `b_j = ⟨df_j, f⟩` (Cholesky with a small ridge: the columns are few and nearly
/// dependent near convergence).
fn least_squares(gram: &mut [Vec<f64>], b: &[f64]) -> Vec<f64> {
    let m = b.len();
    if m == 0 {
        return Vec::new();
    }
    let mut a: Vec<Vec<f64>> = gram.to_vec();
    let scale = (0..m).map(|i| a[i][i]).fold(0.0f64, f64::max);
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += 1e-12 * scale;
    }
    // Cholesky a = L Lᵀ, then two triangular solves.
    let mut l = vec![vec![0.0; m]; m];
    for i in 0..m {
        for j in 0..=i {
            let s = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 0.0 {
                    return vec![0.0; m];
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = vec![0.0; m];
    for i in 0..m {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut gamma = vec![0.0; m];
    for i in (0..m).rev() {
        gamma[i] = (y[i] - (i + 1..m).map(|k| l[k][i] * gamma[k]).sum::<f64>()) / l[i][i];
    }
    gamma
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A birth–death chain on 2000 states with up/down rates 0.3/0.31 (it mixes over ~10^7
    /// steps): its stationary law is geometric, `π_i ∝ (0.3/0.31)^i`, to rounding.
    #[test]
    fn banded_chain_stationary_is_exact_however_slow_the_chain() {
        let (n, up, down) = (2000, 0.3, 0.31);
        let mut chain = BandedChain::new(n, 1);
        for i in 0..n {
            // Reflecting ends: a move off the chain stays put.
            chain.add(i, (i + 1).min(n - 1), up);
            chain.add(i, i.saturating_sub(1), down);
            chain.add(i, i, 1.0 - up - down);
        }
        let pi = chain.stationary().unwrap();
        let r: f64 = up / down;
        let z: f64 = (1.0 - r.powi(n as i32)) / (1.0 - r);
        for (i, &x) in pi.iter().enumerate() {
            let e = r.powi(i as i32) / z;
            assert!((x - e).abs() <= 1e-12 * e, "state {i}: {x} vs {e}");
        }
    }

    /// A chain with jumps of up to 3 places and random rates: its stationary vector is left
    /// unchanged by one step; a state that leads nowhere below gets no weight.
    #[test]
    fn banded_chain_stationary_is_stationary() {
        let (n, band) = (300, 3);
        let mut chain = BandedChain::new(n, band);
        let mut rates = vec![vec![0.0; n]; n];
        let mut seed = 12345u64;
        for (i, row) in rates.iter_mut().enumerate() {
            let lo = i.saturating_sub(band);
            let hi = (i + band + 1).min(n);
            for (j, r) in row.iter_mut().enumerate().take(hi).skip(lo) {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let w = (seed >> 11) as f64 / (1u64 << 53) as f64;
                chain.add(i, j, w);
                *r = w;
            }
        }
        let pi = chain.stationary().unwrap();
        // From any reference state of this irreducible chain: the same vector.
        for reference in [1, 150, n - 1] {
            let other = chain.stationary_from(reference).unwrap();
            let diff = pi
                .iter()
                .zip(&other)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff < 1e-15, "reference {reference}: {diff}");
        }
        for j in 0..n {
            let inflow: f64 = (0..n)
                .map(|i| pi[i] * rates[i][j] / rates[i].iter().sum::<f64>())
                .sum();
            assert!(
                (inflow - pi[j]).abs() < 1e-14,
                "state {j}: {inflow} vs {}",
                pi[j]
            );
        }
        // State 2 is entered from 1 and leads only to itself.
        let mut trap = BandedChain::new(3, 1);
        trap.add(0, 0, 1.0);
        trap.add(1, 2, 1.0);
        trap.add(2, 2, 1.0);
        assert_eq!(trap.stationary().unwrap(), vec![1.0, 0.0, 0.0]);
        // Solved from the trap instead: all its weight; a state out of the chain is refused.
        assert_eq!(trap.stationary_from(2).unwrap(), vec![0.0, 0.0, 1.0]);
        assert_eq!(trap.stationary_from(3), None);
        // State 0 transient (it leads to 1, which never comes back): from state 1, the law
        // of the class {1, 2}.
        let mut drain = BandedChain::new(3, 1);
        drain.add(0, 1, 1.0);
        drain.add(1, 2, 1.0);
        drain.add(2, 1, 1.0);
        assert_eq!(drain.stationary_from(1).unwrap(), vec![0.0, 0.5, 0.5]);
    }

    /// A slowly mixing linear chain (a lazy random walk on 40 states with a drift back to 0):
    /// plain iteration needs thousands of steps, the mixing far fewer, to the same point. (On
    /// 200 states the mixing of depth 8 stalls near 1e-8: a diffusive tail that long needs a
    /// preconditioner, which is what limits `comf2` at low density.)
    #[test]
    fn mixing_reaches_the_plain_fixed_point_in_fewer_steps() {
        let n = 40;
        let map = |x: &[f64], out: &mut [f64]| {
            out.fill(0.0);
            for i in 0..n {
                let (down, up) = (0.55 * 0.05, 0.45 * 0.05);
                out[i] += x[i] * (1.0 - down - up);
                out[i.saturating_sub(1)] += x[i] * down;
                out[(i + 1).min(n - 1)] += x[i] * up;
            }
        };
        let start: Vec<f64> = vec![1.0 / n as f64; n];
        let mut plain = start.clone();
        let mut next = vec![0.0; n];
        let mut steps = 0;
        loop {
            map(&plain, &mut next);
            steps += 1;
            let r = next
                .iter()
                .zip(&plain)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            std::mem::swap(&mut plain, &mut next);
            if r < 1e-15 {
                break;
            }
        }
        let mut mixed = start;
        // The bound on the mixed point can break the total, which the projection restores.
        let normalise = |x: &mut [f64]| {
            let total: f64 = x.iter().sum();
            x.iter_mut().for_each(|v| *v /= total);
        };
        let out = solve(
            &mut mixed,
            Anderson::default(),
            &AtomicBool::new(false),
            map,
            normalise,
        );
        assert!(out.converged, "{out:?}");
        assert!(out.iterations * 20 < steps, "{} vs {steps}", out.iterations);
        for (a, b) in mixed.iter().zip(&plain) {
            // A residual of 1e-14 on a chain this slow leaves errors up to ~1e-10.
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        let total: f64 = mixed.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
}
