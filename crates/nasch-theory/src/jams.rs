//! Distance between jams for NaSch with `vmax = 1` (§4.1), exact for an infinite ring.
//!
//! With the update order 4-1-2-3 (states after step 3) a site is `−1` (empty), `0` (a jammed
//! vehicle: speed 0 in the coming move) or `+1` (a vehicle about to move). The 2-cluster
//! probabilities `p2(s, s')` of this picture follow from those of the 2-3-4-1 picture
//! ([`crate::two_cluster::p2`]), Eqs. (16)–(24), with the 3-cluster ones factorised as in
//! Eq. (27), `P3(s,s',s'') = P2(s,s') P2(s',s'') / P(s')`. The distance `k` between a jammed
//! vehicle and the next jammed vehicle ahead (sites in between) then has, Eqs. (14)–(15),
//!
//! `P̃(0) = p2(0|0)`, `P̃(k) = Σ p2(0|s1) p2(s1|s2) ⋯ p2(sk|0)` over `s_i ∈ {+1, −1}`,
//!
//! a product of the 2×2 transfer matrix `T` of Eqs. (37)–(40) (rows and columns `+1, −1`):
//! `T = [[0, 1], [qy²/(c(1−c)), 1 − y/(1−c)]]`. With its eigenvalues `λ1,2` (Eqs. 46–47), the
//! closed form is Eq. (49):
//!
//! `P̃(k) = [p y² c (λ1^k − λ2^k) + q y² (c − y)(λ1^(k−1) − λ2^(k−1))] / [c² (1−c)(λ1 − λ2)]`,
//! `k ≥ 1`, and Eq. (50): `P̃(0) = 1 − y/c`.
//!
//! [`JamDistance::probability`] evaluates Eqs. (49)–(50); [`JamDistance::by_transfer_matrix`]
//! computes the same numbers independently, from the cluster probabilities of Eqs. (16)–(27)
//! multiplied out step by step, without Eqs. (28)–(50).
//!
//! `P̃(0) = 1 − y/c` is the probability that the vehicle in front of a jammed vehicle is
//! jammed too, which equals the zero-gap probability of Eq. (12); it is **not** the fraction of
//! vehicles that are jammed (`1 − qy/c`), as §4.1 states (see the crate docs).

use crate::two_cluster::{self, Site};
use crate::DomainError;

/// Site states after step 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// `s = +1`: a vehicle that moves in the coming step.
    Moving,
    /// `s = −1`: an empty site.
    Empty,
    /// `s = 0`: a vehicle with speed 0.
    Jammed,
}

const STATES: [State; 3] = [State::Moving, State::Empty, State::Jammed];

/// The jam-distance distribution at one `(c, p)`, with its constants precomputed.
#[derive(Clone, Debug)]
pub struct JamDistance {
    c: f64,
    p: f64,
    y: f64,
    lambda1: f64,
    lambda2: f64,
}

impl JamDistance {
    /// Domain: `0 < c < 1`, `0 ≤ p ≤ 1`, and some vehicles jammed, i.e. not (`p = 0` and
    /// `c ≤ 1/2`), where the deterministic flow has no jams and the distribution is undefined.
    pub fn new(c: f64, p: f64) -> Result<Self, DomainError> {
        let y = two_cluster::y(c, p)?;
        if two_cluster::jammed_density(c, p)? <= 0.0 {
            return Err(DomainError::Outside {
                parameter: "p",
                value: p,
                allowed: "jams exist only for p > 0 or c > 1/2",
            });
        }
        let q = 1.0 - p;
        // Eqs. (37)-(40) and (46)-(47); T[2,1] = qy²/(c(1−c)) (the paper's y/(c(1−c)) − 1).
        let t21 = q * y * y / (c * (1.0 - c));
        let t22 = (1.0 - y / (1.0 - c)).max(0.0);
        let lambda1 = 0.5 * (t22 + (t22 * t22 + 4.0 * t21).sqrt());
        // λ1 λ2 = −T[2,1]: no cancellation when T[2,1] is small.
        let lambda2 = if lambda1 > 0.0 { -t21 / lambda1 } else { 0.0 };
        Ok(JamDistance {
            c,
            p,
            y,
            lambda1,
            lambda2,
        })
    }

    /// The eigenvalues `(λ1, λ2)` of `T`, Eqs. (46)–(47).
    pub fn eigenvalues(&self) -> (f64, f64) {
        (self.lambda1, self.lambda2)
    }

    /// `(λ1^n − λ2^n) / (λ1 − λ2)`, the matrix elements of Eqs. (43)–(46).
    fn spread(&self, n: u64) -> f64 {
        let pow = |x: f64| match i32::try_from(n) {
            Ok(n) => x.powi(n),
            Err(_) => x.powf(n as f64),
        };
        (pow(self.lambda1) - pow(self.lambda2)) / (self.lambda1 - self.lambda2)
    }

    /// `P̃(k)`, Eqs. (49)–(50).
    pub fn probability(&self, k: u64) -> f64 {
        let (c, p, y) = (self.c, self.p, self.y);
        let q = 1.0 - p;
        if k == 0 {
            return 1.0 - y / c;
        }
        (p * y * y * c * self.spread(k) + q * y * y * (c - y) * self.spread(k - 1))
            / (c * c * (1.0 - c))
    }

    /// The conditional probability `p2(s_next | s)` that the site after one in state `s` is in
    /// state `s_next`, from Eqs. (16)–(27) (joint cluster probabilities, then Eq. 26).
    pub fn conditional(&self, s: State, s_next: State) -> f64 {
        let row: f64 = STATES.iter().map(|&t| self.joint(s, t)).sum();
        // A state that never occurs (moving vehicles at p = 1) has no conditionals; 0 keeps the
        // products of Eq. (14) finite.
        if row > 0.0 {
            self.joint(s, s_next) / row
        } else {
            0.0
        }
    }

    /// The same conditional probabilities in closed form, Eqs. (28)–(36).
    pub fn conditional_closed_form(&self, s: State, s_next: State) -> f64 {
        use State::*;
        let (c, p, y) = (self.c, self.p, self.y);
        let q = 1.0 - p;
        let cqy = two_cluster::jammed_density(c, p).unwrap_or(c - q * y);
        match (s, s_next) {
            (Jammed, Empty) => p * y / cqy,
            (Jammed, Jammed) => 1.0 - y / c,
            (Jammed, Moving) => q * y * (c - y) / (c * cqy),
            (Empty, Empty) => (1.0 - c - y) / (1.0 - c),
            (Empty, Jammed) => y * cqy / (c * (1.0 - c)),
            (Empty, Moving) => q * y * y / (c * (1.0 - c)),
            (Moving, Empty) => 1.0,
            (Moving, Jammed) | (Moving, Moving) => 0.0,
        }
    }

    /// Joint `p2(s, s')` after step 3, Eqs. (16)–(24) with Eq. (27).
    pub fn joint(&self, s: State, s_next: State) -> f64 {
        use State::*;
        let (c, p) = (self.c, self.p);
        let q = 1.0 - p;
        let pp = |a, b| two_cluster::p2(c, p, a, b).expect("domain checked in new");
        let single = |a| if a == Site::Vehicle { c } else { 1.0 - c };
        let p3 = |a, b, d| pp(a, b) * pp(b, d) / single(b);
        let (v, e) = (Site::Vehicle, Site::Empty);
        match (s, s_next) {
            (Empty, Empty) => pp(e, e),
            (Empty, Jammed) => p * p3(e, v, e) + p3(e, v, v),
            (Empty, Moving) => q * p3(e, v, e),
            (Jammed, Empty) => p * pp(v, e),
            (Jammed, Jammed) => p * p3(v, v, e) + p3(v, v, v),
            (Jammed, Moving) => q * p3(v, v, e),
            (Moving, Empty) => q * pp(v, e),
            (Moving, Jammed) | (Moving, Moving) => 0.0,
        }
    }

    /// `P̃(k)` for `k = 0..=k_max` by multiplying out Eq. (14) with the conditional
    /// probabilities of [`Self::conditional`], one transfer-matrix step per site.
    pub fn by_transfer_matrix(&self, k_max: u64) -> Vec<f64> {
        use State::*;
        let cond = |a, b| self.conditional(a, b);
        let mut out = vec![cond(Jammed, Jammed)];
        // w[s]: probability of a path 0 → s_1 … s_i = s through non-jammed sites.
        let mut w = [cond(Jammed, Moving), cond(Jammed, Empty)];
        let free = [Moving, Empty];
        for _ in 1..=k_max {
            out.push(w[0] * cond(Moving, Jammed) + w[1] * cond(Empty, Jammed));
            let next =
                [0, 1].map(|j| w[0] * cond(free[0], free[j]) + w[1] * cond(free[1], free[j]));
            w = next;
        }
        out
    }
}

/// `P̃(k)`, Eqs. (49)–(50); see [`JamDistance`].
pub fn distance(c: f64, p: f64, k: u64) -> Result<f64, DomainError> {
    Ok(JamDistance::new(c, p)?.probability(k))
}
