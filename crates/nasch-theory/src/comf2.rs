//! Pair car-oriented mean field (`comf2`): COMF with the leader's move conditioned on the
//! leader's own state, the car-space analogue of the 2-cluster approximation.
//!
//! The state is a pair of successive vehicles after the move: the follower's gap `g` and speed
//! `v`, and the leader's gap, kept up to a cap `G_c ≥ vmax` (`ĝ = min(g', G_c)`), and speed
//! `v'`. The cap loses nothing for the coming move, which depends on `min(v' + 1, vmax, g')`
//! only. One parallel update moves both: the follower by its own rule, the gap between them by
//! the leader's move, and the leader's gap by the move of the vehicle ahead of it, drawn from
//! what the pair measure says a vehicle in the leader's state sees ahead. The one closure is
//! there: the vehicle two ahead is independent of the follower given the leader's state, and
//! a leader's exact gap above the cap is drawn from the single-vehicle law given its speed.
//!
//! For `vmax = 1` the exact stationary state has exactly this structure (a vehicle's state
//! depends on the vehicles ahead only through the next one's last move), so the fixed point is
//! exact: gaps Eq. (12), jam distances Eqs. (49)–(50) (tested). For `vmax ≥ 2` it keeps what
//! the naive COMF drops, that a vehicle close behind another mostly follows a slow one.
//!
//! Successive vehicles form a Markov chain (vehicle → its leader's capped state → its full state
//! by the closure), whose first passages give the distance between jams.
//!
//! **Solver.** Plain iteration of the update relaxes the gap tail of a dilute road like a random
//! walk over hundreds of sites. The solver iterates a preconditioned update instead (the
//! follower's marginal replaced by the exact stationary vector of its chain, computed by state
//! reduction, [`crate::fixed_point::BandedChain`]), mixed by Anderson acceleration
//! ([`crate::fixed_point`]) with the mean gap pinned between steps, and accepts a point on the
//! plain update's residual (below 1e-9, mostly 1e-13 – 1e-12). Where the preconditioned mixing
//! stalls (p = 0.9, vmax ≥ 3, c around 0.3 – 0.5) the plain one takes over. The gaps are kept
//! up to a range widened by half until its last gaps hold nothing; a range that an iterate near
//! the fixed point already shows too short (mass at its edge, a real tail behind it) is given
//! up at once instead of converged on first. Cost per density
//! (`cargo run --release -p nasch-theory --example comf2 -- VMAX P C...`, 2-core machine,
//! c = 0.05 – 0.9): vmax = 2: at most 0.6 s (p = 0.9); vmax = 3: 0.1 s at p ≤ 0.5, 1.7 s at
//! p = 0.9; vmax = 5: 0.5 s at p = 0.25, 1.6 s at p = 0.5, 13 s at p = 0.9, c = 0.05 (the table
//! in docs/theory.md). A point that does not converge is refused, not shown.

use crate::comf::outcomes as moves;
use crate::error::{check_density, check_p};
use crate::fixed_point::{self, Anderson, BandedChain};
use crate::DomainError;
use std::sync::atomic::AtomicBool;

/// Largest `vmax` the pair theory is solved for (its state space grows as `vmax⁴`).
pub const MAX_VMAX: u32 = 10;

/// Largest residual `max |G(π) − π|` a solution may have (the mixing stops at 1e-13 where it
/// can).
pub const ACCEPTED: f64 = 1e-9;

/// Most pair states a solve keeps (about 16 bytes each per mixing depth).
pub const MAX_STATES: usize = 1 << 22;

/// The pair-COMF stationary state at one `(vmax, c, p)`.
#[derive(Clone, Debug)]
pub struct Comf2 {
    vmax: usize,
    cap: usize,
    /// Gaps kept, `0..gaps`.
    gaps: usize,
    c: f64,
    /// `π(x, ŷ)`, index `x · ny + ŷ`, `x = g (vmax + 1) + v`, `ŷ = ĝ (vmax + 1) + v'`.
    pi: Vec<f64>,
    iterations: u64,
    /// `max |G(π) − π|` at the solution.
    residual: f64,
}

fn domain(parameter: &'static str, value: f64, allowed: &'static str) -> DomainError {
    DomainError::Outside {
        parameter,
        value,
        allowed,
    }
}

/// The gaps kept at density `c`: where the geometric start's tail falls below 1e-16, as COMF.
fn gaps_kept(vmax: usize, c: f64) -> usize {
    ((-16.0 * std::f64::consts::LN_10) / (1.0 - c).ln()).ceil() as usize + 4 * vmax
}

/// Whether the pair theory is defined at `(vmax, c, p)`, without solving it.
pub fn check(vmax: u32, c: f64, p: f64) -> Result<(), DomainError> {
    check_density(c)?;
    check_p(p)?;
    if vmax == 0 || vmax > MAX_VMAX {
        return Err(domain("vmax", vmax as f64, "1 <= vmax <= 10 for comf2"));
    }
    if p == 0.0 || p == 1.0 {
        return Err(domain(
            "p",
            p,
            "0 < p < 1 for comf2 (p = 0 is deterministic, at p = 1 nothing moves)",
        ));
    }
    let v = vmax as usize + 1;
    let states = gaps_kept(vmax as usize, c) * v * (vmax as usize + 1) * v;
    if states > MAX_STATES {
        return Err(domain(
            "c",
            c,
            "densities where the gaps kept fit the state bound (2^22 pair states): \
             c >= 0.00024 for vmax = 2, c >= 0.0019 for vmax = 5, c >= 0.012 for vmax = 10",
        ));
    }
    Ok(())
}

/// One move a vehicle can make and its probabilities: one, or two where both outcomes of its
/// rule give this move (their products are then added one after the other).
#[derive(Clone, Copy)]
struct Move {
    /// Sites moved.
    by: usize,
    /// Its probabilities, the first `count` of them.
    p: [f64; 2],
    count: usize,
}

impl Move {
    fn probabilities(&self) -> &[f64] {
        &self.p[..self.count]
    }
}

/// A vehicle's outcomes `(move, probability)` with the impossible ones dropped and equal moves
/// together, and how many distinct moves are left.
fn grouped(outcomes: [(usize, f64); 2]) -> ([Move; 2], usize) {
    let mut out = [Move {
        by: usize::MAX,
        p: [0.0; 2],
        count: 0,
    }; 2];
    let mut kinds = 0;
    for (by, p) in outcomes {
        if p == 0.0 {
            continue;
        }
        match out[..kinds].iter_mut().find(|m| m.by == by) {
            Some(m) => {
                m.p[m.count] = p;
                m.count += 1;
            }
            None => {
                out[kinds] = Move {
                    by,
                    p: [p, 0.0],
                    count: 1,
                };
                kinds += 1;
            }
        }
    }
    (out, kinds)
}

/// What [`Layout::converge`] ended with: evaluations, the plain update's residual (the
/// mixing's own where `short`) and whether the range was given up as too short.
struct Converged {
    iterations: u64,
    residual: f64,
    short: bool,
}

/// The mixing's residual below which [`Layout::converge`] watches the last gaps of a range that
/// can still be widened, and the mass there that gives the range up. A range that holds less
/// at the edge is converged on first (it is often long enough, or nearly: a range given up
/// with 1e-12 there costs a full solve on the next, widest one, and ends a few 1e-10 further
/// from the fixed point, docs/speed.md).
const WATCH_RESIDUAL: f64 = 1e-6;
const WATCH_EDGE: f64 = 1e-10;
const WATCH_TAIL: f64 = 10.0;

/// The sizes and the leader's side of one update.
struct Layout {
    vmax: usize,
    cap: usize,
    gaps: usize,
    p: f64,
    /// `vmax + 1` speeds.
    v: usize,
    /// Leader states `(cap + 1) (vmax + 1)`.
    ny: usize,
    /// Each leader state's two outcomes of the coming move, `(move, probability)`, decoded
    /// once (the inner loops would divide by `v` per follower state).
    leader: Vec<[(usize, f64); 2]>,
    /// A follower's moves at gap `min(g, vmax)` and speed `v`, index `min(g, vmax) · v + v`
    /// (a gap beyond `vmax` does not limit the move).
    follower: Vec<([Move; 2], usize)>,
}

impl Layout {
    fn new(vmax: usize, cap: usize, gaps: usize, p: f64) -> Layout {
        Layout {
            vmax,
            cap,
            gaps,
            p,
            v: vmax + 1,
            ny: (cap + 1) * (vmax + 1),
            leader: (0..(cap + 1) * (vmax + 1))
                .map(|y| moves(y / (vmax + 1), y % (vmax + 1), vmax, p))
                .collect(),
            follower: (0..(vmax + 1) * (vmax + 1))
                .map(|x| grouped(moves(x / (vmax + 1), x % (vmax + 1), vmax, p)))
                .collect(),
        }
    }

    /// The product start at density `c`: every vehicle at speed 0 with a geometric gap of mean
    /// `(1 − c)/c`.
    fn product_start(&self, c: f64) -> Vec<f64> {
        let (v, ny, cap) = (self.v, self.ny, self.cap);
        let follower = |g: usize| c * (1.0 - c).powi(g as i32);
        let leader = |g: usize| {
            if g < cap {
                follower(g)
            } else {
                (1.0 - c).powi(cap as i32)
            }
        };
        let mut pi = vec![0.0; self.nx() * ny];
        for g in 0..self.gaps {
            for gc in 0..=cap {
                pi[(g * v) * ny + gc * v] = follower(g) * leader(gc);
            }
        }
        pi
    }

    /// Iterates `pi` to the fixed point on the gaps kept (plain steps first when `first`):
    /// the evaluations taken and the plain update's residual, or why the solve is refused.
    fn converge(
        &self,
        pi: &mut Vec<f64>,
        c: f64,
        (first, watch): (bool, bool),
        stop: &AtomicBool,
    ) -> Result<Converged, DomainError> {
        // The preconditioned update's own residual bottoms out near 1e-12 (rounding in the
        // elimination), below which the plain update's decides.
        let settings = Anderson {
            depth: 8,
            tolerance: 1e-12,
            max_iterations: 5_000,
        };
        let mean_gap = (1.0 - c) / c;
        let row = self.v * self.ny;
        let pin = |x: &mut [f64]| fixed_point::pin_mean_gap(x, row, mean_gap);
        let mut iterations = 0;
        // Far from the fixed point the preconditioned update is far from linear (a frozen
        // law of the leader's move can put the stationary gap anywhere): plain steps first.
        if first {
            let near = Anderson {
                tolerance: 1e-5,
                max_iterations: 500,
                ..settings
            };
            let o = fixed_point::solve(pi, near, stop, |x, out| self.update(x, out), pin);
            iterations += o.iterations;
        }
        // With `watch`, a range whose last gaps already hold mass once the mixing is near its
        // fixed point is given up at once: converging on it first (a stall of a thousand
        // evaluations where the tail presses on the last gap) only to widen it after is most
        // of a slow solve.
        let short = |x: &[f64], r: f64| {
            if !watch || r >= WATCH_RESIDUAL || self.edge(x) <= WATCH_EDGE {
                return false;
            }
            // Mass far out that the iteration's own error could hold (a dense road's iterates
            // spread some 1e-8 over a short range, flat) is no tail: the third quarter of the
            // range must hold far more than the residual.
            let row = self.v * self.ny;
            let g = self.gaps;
            let third: f64 = x[g / 2 * row..3 * g / 4 * row].iter().sum();
            third > WATCH_TAIL * r
        };
        let o = fixed_point::solve_watching(
            pi,
            settings,
            stop,
            |x, out| self.update_preconditioned(x, out),
            pin,
            short,
        );
        iterations += o.iterations;
        if o.stopped {
            return Err(DomainError::Stopped);
        }
        if o.gave_up {
            return Ok(Converged {
                iterations,
                residual: o.residual,
                short: true,
            });
        }
        let mut residual = self.residual(pi);
        if residual.is_nan() || residual >= ACCEPTED {
            // At p = 0.9 and high density (vmax >= 3) the preconditioned mixing stalls near
            // 1e-8 where the plain one, slower, goes on: it takes over from the best point.
            let plain = Anderson {
                tolerance: 1e-13,
                max_iterations: 10_000,
                depth: 16,
            };
            let o = fixed_point::solve(pi, plain, stop, |x, out| self.update(x, out), pin);
            iterations += o.iterations;
            if o.stopped {
                return Err(DomainError::Stopped);
            }
            residual = self.residual(pi);
        }
        if residual.is_nan() || residual >= ACCEPTED {
            return Err(domain(
                "c",
                c,
                "densities where the comf2 fixed point converges (residual below 1e-9)",
            ));
        }
        Ok(Converged {
            iterations,
            residual,
            short: false,
        })
    }

    fn nx(&self) -> usize {
        self.gaps * self.v
    }

    /// The mass on the last `vmax + 1` gaps kept, which a range long enough leaves empty.
    fn edge(&self, pi: &[f64]) -> f64 {
        pi[(self.gaps - self.vmax - 1) * self.v * self.ny..]
            .iter()
            .sum()
    }

    /// `π1(x) = Σ_ŷ π(x, ŷ)`.
    fn marginal(&self, pi: &[f64]) -> Vec<f64> {
        pi.chunks(self.ny).map(|row| row.iter().sum()).collect()
    }

    /// For every full state `x`, the distribution of the move of the vehicle ahead of it,
    /// `h[x · v + d]` (zero where `π1(x) = 0`).
    fn moves_ahead(&self, pi: &[f64], one: &[f64]) -> Vec<f64> {
        let (v, ny) = (self.v, self.ny);
        let mut h = vec![0.0; self.nx() * v];
        for (x, row) in pi.chunks(ny).enumerate() {
            if one[x] <= 0.0 {
                continue;
            }
            let out = &mut h[x * v..x * v + v];
            for (y, &w) in row.iter().enumerate().filter(|(_, &w)| w > 0.0) {
                for &(d, pd) in &self.leader[y] {
                    out[d] += w * pd;
                }
            }
            out.iter_mut().for_each(|o| *o /= one[x]);
        }
        h
    }

    /// `lead[(ŷ · v + u') · (cap + 1) + ĝ'']`: the leader's new capped gap given its state and
    /// its move `u'`.
    fn leader_moves(&self, one: &[f64], h: &[f64]) -> Vec<f64> {
        let (v, cap) = (self.v, self.cap);
        let mut lead = vec![0.0; self.ny * v * (cap + 1)];
        for y in 0..self.ny {
            let (gc, vl) = (y / v, y % v);
            // The leader's exact gaps and their weights: ĝ itself below the cap, the
            // single-vehicle law above it.
            let exact: Vec<(usize, f64)> = if gc < cap {
                vec![(gc, 1.0)]
            } else {
                let tail: f64 = (cap..self.gaps).map(|g| one[g * v + vl]).sum();
                if tail <= 0.0 {
                    continue;
                }
                (cap..self.gaps)
                    .map(|g| (g, one[g * v + vl] / tail))
                    .filter(|&(_, w)| w > 0.0)
                    .collect()
            };
            for &(u, pu) in &self.leader[y] {
                if pu == 0.0 {
                    continue;
                }
                let out = &mut lead[(y * v + u) * (cap + 1)..(y * v + u + 1) * (cap + 1)];
                for &(g, w) in &exact {
                    let x = g * v + vl;
                    for d in 0..v {
                        let pd = h[x * v + d];
                        if pd > 0.0 {
                            out[(g - u + d).min(cap)] += w * pd;
                        }
                    }
                }
            }
        }
        lead
    }

    /// `max |G(π) − π|` of the plain update.
    fn residual(&self, pi: &[f64]) -> f64 {
        let mut next = vec![0.0; pi.len()];
        self.update(pi, &mut next);
        next.iter()
            .zip(pi)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
    }

    /// One parallel update of the pair measure.
    fn update(&self, pi: &[f64], next: &mut [f64]) {
        let one = self.marginal(pi);
        let h = self.moves_ahead(pi, &one);
        self.update_with(pi, next, &one, &h);
    }

    /// The update with the marginal `one` and the moves ahead `h` of `pi` computed.
    fn update_with(&self, pi: &[f64], next: &mut [f64], one: &[f64], h: &[f64]) {
        // The leader's capped gaps, `cap + 1 = vmax + 1`, as a constant of the inner loop.
        match self.cap + 1 {
            2 => self.update_with_n::<2>(pi, next, one, h),
            3 => self.update_with_n::<3>(pi, next, one, h),
            4 => self.update_with_n::<4>(pi, next, one, h),
            5 => self.update_with_n::<5>(pi, next, one, h),
            6 => self.update_with_n::<6>(pi, next, one, h),
            7 => self.update_with_n::<7>(pi, next, one, h),
            8 => self.update_with_n::<8>(pi, next, one, h),
            9 => self.update_with_n::<9>(pi, next, one, h),
            10 => self.update_with_n::<10>(pi, next, one, h),
            _ => self.update_with_n::<11>(pi, next, one, h),
        }
    }

    /// [`Layout::update_with`] with `N = cap + 1` leader gaps.
    ///
    /// Every entry of `next` receives the same products in the same order as a loop over the
    /// follower's states (gap, speed), then the leader's, then the follower's move, then the
    /// leader's: a follower state's moves `u` and the leader's moves `u'` go to disjoint
    /// entries (the new state holds both), so the loop takes one `(u, u')` at a time, its
    /// leader states in order, and sums the `N` entries it reaches in registers.
    fn update_with_n<const N: usize>(&self, pi: &[f64], next: &mut [f64], one: &[f64], h: &[f64]) {
        let (v, ny) = (self.v, self.ny);
        debug_assert_eq!(self.cap + 1, N);
        let lead = self.leader_moves(one, h);
        // For each leader move u', the leader states that make it, in order, with their
        // probabilities of it (two when both its outcomes are u') and their rows of `lead`.
        let mut by_move: Vec<Vec<(usize, Move, &[f64; N])>> = vec![Vec::new(); v];
        for y in 0..ny {
            let (moves, kinds) = grouped(self.leader[y]);
            for m in &moves[..kinds] {
                let at = (y * v + m.by) * N;
                let Ok(table) = <&[f64; N]>::try_from(&lead[at..at + N]) else {
                    continue;
                };
                by_move[m.by].push((y, *m, table));
            }
        }
        next.fill(0.0);
        let mut rows = pi.chunks(ny);
        for g in 0..self.gaps {
            for vf in 0..v {
                let Some(row) = rows.next() else { return };
                let (follower, kinds) = &self.follower[g.min(self.vmax) * v + vf];
                for m in &follower[..*kinds] {
                    let (u, pus) = (m.by, m.probabilities());
                    for (ul, leaders) in by_move.iter().enumerate() {
                        if leaders.is_empty() {
                            continue;
                        }
                        // Gaps beyond the last kept one stay there: mass is conserved, and
                        // the solve widens the range until that last gap holds nothing.
                        let g2 = (g - u + ul).min(self.gaps - 1);
                        let base = (g2 * v + u) * ny + ul;
                        let out = &mut next[base..=base + (N - 1) * v];
                        let mut acc: [f64; N] = std::array::from_fn(|gl| out[gl * v]);
                        for (y, lm, table) in leaders {
                            let w = row[*y];
                            if w > 0.0 {
                                for &pu in pus {
                                    for &pl in lm.probabilities() {
                                        let wt = w * pu * pl;
                                        // A zero entry adds +0.0 to a non-negative sum.
                                        for gl in 0..N {
                                            acc[gl] += wt * table[gl];
                                        }
                                    }
                                }
                            }
                        }
                        for (gl, a) in acc.into_iter().enumerate() {
                            out[gl * v] = a;
                        }
                    }
                }
            }
        }
    }

    /// The update the solver iterates, with the fixed points of [`Layout::update`] but without
    /// its slowest mode: the follower's (gap, speed) marginal, which the plain update relaxes
    /// diffusively (a random walk of the gap over hundreds of sites at low density), is
    /// replaced by the exact stationary vector of the follower's chain with the leader's move
    /// given the follower's state frozen at `pi`'s; each follower state keeps the plain update's
    /// distribution of the leader's state. The mean gap is left free here, so that a fixed point
    /// of this map is one of the plain update (pinning it inside the map made false fixed points
    /// at p = 0.9); the solver pins it between steps.
    fn update_preconditioned(&self, pi: &[f64], next: &mut [f64]) {
        let (v, ny, cap, vmax) = (self.v, self.ny, self.cap, self.vmax);
        let one = self.marginal(pi);
        let h = self.moves_ahead(pi, &one);
        self.update_with(pi, next, &one, &h);
        // Follower states `pi` does not hold see the average leader's move.
        let total: f64 = one.iter().sum();
        let mut average = vec![0.0; v];
        for (x, &w) in one.iter().enumerate() {
            for d in 0..v {
                average[d] += w * h[x * v + d] / total;
            }
        }
        let mut chain = BandedChain::new(self.nx(), (vmax + 1) * v);
        for x in 0..self.nx() {
            let (g, vf) = (x / v, x % v);
            let ahead = if one[x] > 0.0 {
                &h[x * v..x * v + v]
            } else {
                &average[..]
            };
            for (u, pu) in moves(g, vf, vmax, self.p) {
                for (ul, &pl) in ahead.iter().enumerate() {
                    if pu * pl > 0.0 {
                        chain.add(x, (g - u + ul).min(self.gaps - 1) * v + u, pu * pl);
                    }
                }
            }
        }
        let Some(marginal) = chain.into_stationary_from(0) else {
            return;
        };
        // The leader's capped state for a follower state the plain update does not reach.
        let mut capped = vec![0.0; ny];
        for (x, &w) in marginal.iter().enumerate() {
            capped[(x / v).min(cap) * v + x % v] += w;
        }
        for (row, &want) in next.chunks_mut(ny).zip(&marginal) {
            let have: f64 = row.iter().sum();
            if have > 0.0 {
                row.iter_mut().for_each(|r| *r *= want / have);
            } else if want > 0.0 {
                row.copy_from_slice(&capped);
                row.iter_mut().for_each(|r| *r *= want);
            }
        }
    }
}

impl Comf2 {
    /// Solves the pair theory for NaSch with `vmax` at density `c`, braking probability `p`.
    pub fn solve(vmax: u32, c: f64, p: f64) -> Result<Comf2, DomainError> {
        Comf2::solve_until(vmax, c, p, &AtomicBool::new(false))
    }

    /// [`Comf2::solve`], ended with [`DomainError::Stopped`] when `stop` is set.
    pub fn solve_until(vmax: u32, c: f64, p: f64, stop: &AtomicBool) -> Result<Comf2, DomainError> {
        Comf2::solve_watching(vmax, c, p, stop, true)
    }

    /// [`Comf2::solve_until`], giving up short gap ranges early if `watch`.
    fn solve_watching(
        vmax: u32,
        c: f64,
        p: f64,
        stop: &AtomicBool,
        watch: bool,
    ) -> Result<Comf2, DomainError> {
        check(vmax, c, p)?;
        let vmax = vmax as usize;
        // The leader's gap is kept up to vmax, all its coming move depends on.
        let cap = vmax;
        let mut layout = Layout::new(vmax, cap, gaps_kept(vmax, c), p);
        let ny = layout.ny;
        let mut pi = layout.product_start(c);
        let mut iterations = 0;
        let mut residual;
        loop {
            let wider = layout.nx() * ny * 3 / 2 <= MAX_STATES;
            let first = iterations == 0;
            let done = layout.converge(&mut pi, c, (first, watch && wider), stop)?;
            iterations += done.iterations;
            residual = done.residual;
            // The last gaps kept must hold (almost) nothing, or the range was too short for
            // this tail: widen it by half, padding the solution with empty rows, and go on.
            if !done.short && (layout.edge(&pi) < 1e-15 || !wider) {
                break;
            }
            layout.gaps += layout.gaps / 2;
            pi.resize(layout.nx() * ny, 0.0);
        }
        let solved = Comf2 {
            vmax,
            cap,
            gaps: layout.gaps,
            c,
            pi,
            iterations,
            residual,
        };
        // The solver pins the mean gap between steps; a point that is off it anyway (the pin
        // failing on a degenerate vector) is refused rather than shown at the wrong density.
        if (solved.density() - c).abs() > 1e-8 * c {
            return Err(domain(
                "c",
                c,
                "densities where the comf2 fixed point converges at its density (the solve \
                 stalled and drifted here; see the module docs)",
            ));
        }
        Ok(solved)
    }

    fn speeds_count(&self) -> usize {
        self.vmax + 1
    }

    fn ny(&self) -> usize {
        (self.cap + 1) * self.speeds_count()
    }

    /// `π1(g, v)`, normalised.
    fn one(&self) -> Vec<f64> {
        let one: Vec<f64> = self.pi.chunks(self.ny()).map(|r| r.iter().sum()).collect();
        let total: f64 = one.iter().sum();
        one.into_iter().map(|x| x / total).collect()
    }

    /// `P(g)` for `g = 0..=x_max`.
    pub fn gap_distribution(&self, x_max: u64) -> Vec<f64> {
        let one = self.one();
        let v = self.speeds_count();
        (0..=x_max as usize)
            .map(|g| {
                if g < self.gaps {
                    one[g * v..g * v + v].iter().sum()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The distribution of the speeds vehicles moved with in the last step.
    pub fn speeds(&self) -> Vec<f64> {
        let one = self.one();
        let v = self.speeds_count();
        (0..v)
            .map(|s| one.iter().skip(s).step_by(v).sum())
            .collect()
    }

    /// Flux `J = c · E[v]`.
    pub fn flux(&self) -> f64 {
        self.c
            * self
                .speeds()
                .iter()
                .enumerate()
                .map(|(v, w)| v as f64 * w)
                .sum::<f64>()
    }

    /// The fraction of vehicles with speed 0 after the move.
    pub fn jammed_fraction(&self) -> f64 {
        self.speeds()[0]
    }

    /// The density of the fixed point, `1/(1 + mean gap)` (the update conserves it; a check
    /// on the solve).
    pub fn density(&self) -> f64 {
        let mean: f64 = self
            .gap_distribution(self.gaps as u64)
            .iter()
            .enumerate()
            .map(|(g, &x)| g as f64 * x)
            .sum();
        1.0 / (1.0 + mean)
    }

    /// `max |G(π) − π|` at the solution (below 1e-13 unless the solve stalled, and at most
    /// [`ACCEPTED`]).
    pub fn residual(&self) -> f64 {
        self.residual
    }

    /// Evaluations of the update to the fixed point.
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// `P̃(k)` for `k = 0..=k_max`: sites between a jammed vehicle and the next jammed vehicle
    /// ahead, a first passage of the chain over successive vehicles. Its mean is
    /// `1/(c P(v = 0)) − 1`.
    pub fn jam_distance_distribution(&self, k_max: u64) -> Vec<f64> {
        let (v, ny, cap) = (self.speeds_count(), self.ny(), self.cap);
        let k_max = k_max as usize;
        let one = self.one();
        let raw: Vec<f64> = self.pi.chunks(ny).map(|r| r.iter().sum()).collect();
        // The closure's full state of a leader in capped state ŷ: P(x | ŷ).
        let tails: Vec<f64> = (0..v)
            .map(|s| (cap..self.gaps).map(|g| one[g * v + s]).sum())
            .collect();
        // ahead[s][ŷ]: vehicles at distance s, known by their capped state, none jammed before.
        let mut ahead = vec![vec![0.0; ny]; k_max + 1];
        let jammed: f64 = (0..self.gaps).map(|g| one[g * v]).sum();
        let push = |ahead: &mut Vec<Vec<f64>>, x: usize, s: usize, w: f64| {
            if s <= k_max && raw[x] > 0.0 {
                let row = &self.pi[x * ny..x * ny + ny];
                for (y, &pxy) in row.iter().enumerate() {
                    ahead[s][y] += w * pxy / raw[x];
                }
            }
        };
        for g in 0..self.gaps {
            push(&mut ahead, g * v, g, one[g * v] / jammed);
        }
        let mut out = vec![0.0; k_max + 1];
        for s in 0..=k_max {
            let here = std::mem::take(&mut ahead[s]);
            for (y, &w) in here.iter().enumerate().filter(|(_, &w)| w > 0.0) {
                let (gc, vl) = (y / v, y % v);
                if vl == 0 {
                    out[s] += w;
                    continue;
                }
                if gc < cap {
                    push(&mut ahead, gc * v + vl, s + gc + 1, w);
                } else if tails[vl] > 0.0 {
                    for g in cap..self.gaps.min(k_max.saturating_sub(s)) {
                        let x = g * v + vl;
                        push(&mut ahead, x, s + g + 1, w * one[x] / tails[vl]);
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{jams, two_cluster};

    /// For vmax = 1 the pair theory is exact: Eq. (12), the flux `qy`, Eqs. (49)–(50), to 1e-10
    /// (down to `c = 0.05`, where the plain update's slow tail once made errors of 1e-8).
    #[test]
    fn vmax_1_is_exact() {
        for (c, p) in [
            (0.3, 0.5),
            (0.5, 0.25),
            (0.8, 0.9),
            (0.2, 0.1),
            (0.5, 0.5),
            (0.05, 0.5),
            (0.1, 0.9),
        ] {
            let m = Comf2::solve(1, c, p).unwrap();
            let j = two_cluster::flux(c, p).unwrap();
            assert!((m.flux() - j).abs() < 1e-10, "c = {c}: {} vs {j}", m.flux());
            for (g, &x) in m.gap_distribution(40).iter().enumerate() {
                let e = two_cluster::gap(c, p, g as u64).unwrap();
                assert!(
                    (x - e).abs() < 1e-10,
                    "c = {c}, p = {p}, gap {g}: {x} vs {e}"
                );
            }
            let d = jams::JamDistance::new(c, p).unwrap();
            for (k, &x) in m.jam_distance_distribution(40).iter().enumerate() {
                let e = d.probability(k as u64);
                assert!(
                    (x - e).abs() < 1e-10,
                    "c = {c}, p = {p}, k = {k}: {x} vs {e}"
                );
            }
        }
    }

    #[test]
    fn conserves_density_and_normalises() {
        for (vmax, c, p) in [(2, 0.2, 0.5), (2, 0.5, 0.5), (3, 0.3, 0.25), (5, 0.15, 0.5)] {
            let m = Comf2::solve(vmax, c, p).unwrap();
            let gaps = m.gap_distribution(10_000);
            let total: f64 = gaps.iter().sum();
            let mean: f64 = gaps.iter().enumerate().map(|(g, &x)| g as f64 * x).sum();
            assert!((total - 1.0).abs() < 1e-12, "Σ P(g) = {total}");
            assert!((mean - (1.0 - c) / c).abs() < 1e-9, "mean gap {mean}");
            let d = m.jam_distance_distribution(4000);
            let total: f64 = d.iter().sum();
            let mean: f64 = d.iter().enumerate().map(|(k, &x)| k as f64 * x).sum();
            let expect = 1.0 / (c * m.jammed_fraction()) - 1.0;
            assert!((total - 1.0).abs() < 1e-9, "{vmax} {c}: Σ P̃ = {total}");
            assert!((mean - expect).abs() < 1e-6 * expect, "{mean} vs {expect}");
        }
    }

    /// Giving a gap range up as soon as it shows too short saves most of a slow solve's
    /// evaluations (3 727 before at this point) and ends at the same point within the theory
    /// rows' tolerance (1e-9); the flat iteration noise a dense road's iterates leave at the edge
    /// of its short range is no tail: that solve is the one without the watch, to the bit.
    #[test]
    fn a_short_range_is_given_up_at_once_and_noise_is_no_tail() {
        let never = AtomicBool::new(false);
        let watched = Comf2::solve_watching(3, 0.3, 0.9, &never, true).unwrap();
        let converged = Comf2::solve_watching(3, 0.3, 0.9, &never, false).unwrap();
        assert!(
            watched.iterations() < converged.iterations() / 2,
            "{} evaluations watched, {} not",
            watched.iterations(),
            converged.iterations()
        );
        let (a, b) = (
            watched.gap_distribution(400),
            converged.gap_distribution(400),
        );
        let (ja, jb) = (
            watched.jam_distance_distribution(400),
            converged.jam_distance_distribution(400),
        );
        let moved = a
            .iter()
            .chain(&ja)
            .zip(b.iter().chain(&jb))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(moved < 1e-9, "moved by {moved}");
        let dense = Comf2::solve_watching(5, 0.94, 0.9, &never, true).unwrap();
        let plain = Comf2::solve_watching(5, 0.94, 0.9, &never, false).unwrap();
        let same = dense.pi == plain.pi && dense.iterations() == plain.iterations();
        assert!(
            same,
            "c = 0.94 gave a range up: {} evaluations",
            dense.iterations()
        );
    }
}
