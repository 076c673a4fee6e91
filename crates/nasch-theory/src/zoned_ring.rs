//! NaSch `vmax = 1` on a small ring whose braking probability depends on the site (zones,
//! hindrances): the exact stationary state, every configuration of `N` vehicles on `L ≤ 14`
//! sites.
//!
//! For `vmax = 1` the state after a step is the set of occupied sites (every vehicle's speed is
//! 1 before braking, whatever it was), and in one parallel step each vehicle with an empty site
//! ahead moves with probability `1 − p(x)`, `x` its site, independently of the others (no two
//! vehicles can reach the same site). The chain on the `C(L, N)` configurations has no product
//! measure once `p` depends on the site, so it is solved as it stands: its transitions listed
//! (`2^k` for `k` vehicles free to move) and its stationary vector found by Anderson-mixed power
//! iteration ([`crate::fixed_point`]) to a residual below 1e-14. Flux and the density at each
//! site are read off it, after the move, as the engine samples them.

use crate::fixed_point::{self, Anderson};
use crate::DomainError;
use std::sync::atomic::AtomicBool;

/// Largest ring (`C(14, 7) = 3432` configurations, at most `2^7` moves each).
pub const MAX_LENGTH: usize = 14;

/// Most zones of a [`ZonedP`].
pub const MAX_EXACT_ZONES: usize = 8;

/// A small road's braking probability site by site: the road's own `p`, and up to
/// [`MAX_EXACT_ZONES`] stretches with their own (the exact solutions of rings and open roads
/// with zones, [`ZonedRing`] and [`crate::open_road::OpenChain::zoned`]). Empty: the road is
/// alike everywhere. A plain value (`Copy`), so that a [`crate::Theory`] can carry it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ZonedP {
    /// Sites of the road (0 when there are no zones).
    length: u8,
    count: u8,
    /// `(first site 1..=L, sites, p)`.
    zones: [(u8, u8, f64); MAX_EXACT_ZONES],
}

impl ZonedP {
    /// The zones `(first_site, sites, p)` (sites numbered `1..=length`) of a road of `length`
    /// sites, at most 14 of them: on the road, not overlapping, `p` in `[0, 1]`.
    pub fn new(length: u64, zones: &[(u64, u64, f64)]) -> Result<ZonedP, DomainError> {
        let mut out = ZonedP::default();
        if zones.is_empty() {
            return Ok(out);
        }
        if !(2..=MAX_LENGTH as u64).contains(&length) {
            return Err(domain(
                "length",
                length as f64,
                "the exact solutions of a road with zones have 2 to 14 sites",
            ));
        }
        if zones.len() > MAX_EXACT_ZONES {
            return Err(domain(
                "zones",
                zones.len() as f64,
                "at most 8 zones for the exact solutions",
            ));
        }
        let mut taken = 0u32;
        for (i, &(first, sites, p)) in zones.iter().enumerate() {
            if first == 0 || sites == 0 || first + sites > length + 1 {
                return Err(domain(
                    "first_site",
                    first as f64,
                    "a zone lies on the road, sites 1..=L, at least 1 site long",
                ));
            }
            if !(0.0..=1.0).contains(&p) {
                return Err(domain("p", p, "0 <= p <= 1 in a zone"));
            }
            let mask = ((1u32 << sites) - 1) << (first - 1);
            if taken & mask != 0 {
                return Err(domain("first_site", first as f64, "zones do not overlap"));
            }
            taken |= mask;
            out.zones[i] = (first as u8, sites as u8, p);
        }
        out.length = length as u8;
        out.count = zones.len() as u8;
        Ok(out)
    }

    /// Whether the road is alike everywhere.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Sites of the road (0 without zones).
    pub fn length(&self) -> u64 {
        self.length as u64
    }

    /// The braking probability of each site (0-based) of the road whose own is `p`.
    pub fn per_site(&self, p: f64) -> Vec<f64> {
        let mut out = vec![p; self.length as usize];
        for &(first, sites, q) in &self.zones[..self.count as usize] {
            let start = first as usize - 1;
            out[start..start + sites as usize].fill(q);
        }
        out
    }
}

/// The stationary state of one ring with a braking probability per site.
#[derive(Clone, Debug)]
pub struct ZonedRing {
    length: usize,
    /// The configurations, as bit sets of occupied sites.
    states: Vec<u32>,
    /// Their stationary probabilities.
    pi: Vec<f64>,
    /// Expected hops per step in each configuration.
    hops: Vec<f64>,
}

fn domain(parameter: &'static str, value: f64, allowed: &'static str) -> DomainError {
    DomainError::Outside {
        parameter,
        value,
        allowed,
    }
}

impl ZonedRing {
    /// Solves the ring of `p.len()` sites with `vehicles` vehicles, `p[x]` the braking
    /// probability on site `x` (0-based, the engine's sites; site 1 of a config is site 0).
    pub fn solve(vehicles: usize, p: &[f64]) -> Result<ZonedRing, DomainError> {
        let l = p.len();
        if !(2..=MAX_LENGTH).contains(&l) {
            return Err(domain(
                "length",
                l as f64,
                "2 <= L <= 14 sites for the exact zoned ring",
            ));
        }
        if vehicles == 0 || vehicles > l {
            return Err(domain("vehicles", vehicles as f64, "1 <= N <= L"));
        }
        if let Some(&bad) = p.iter().find(|x| !(0.0..1.0).contains(*x)) {
            return Err(domain(
                "p",
                bad,
                "0 <= p < 1 on every site (at p = 1 a vehicle there never moves and the chain \
                 has no single stationary state)",
            ));
        }
        let states: Vec<u32> = (0u32..1 << l)
            .filter(|s| s.count_ones() as usize == vehicles)
            .collect();
        let mut index = vec![usize::MAX; 1 << l];
        for (i, &s) in states.iter().enumerate() {
            index[s as usize] = i;
        }
        let ahead = |x: usize| (x + 1) % l;
        // Transitions (from, to, probability) and the expected hops of each configuration.
        let mut moves: Vec<(usize, usize, f64)> = Vec::new();
        let mut hops = vec![0.0; states.len()];
        for (i, &s) in states.iter().enumerate() {
            let free: Vec<usize> = (0..l)
                .filter(|&x| s >> x & 1 == 1 && s >> ahead(x) & 1 == 0)
                .collect();
            hops[i] = free.iter().map(|&x| 1.0 - p[x]).sum();
            for subset in 0u32..1 << free.len() {
                let (mut to, mut w) = (s, 1.0);
                for (k, &x) in free.iter().enumerate() {
                    if subset >> k & 1 == 1 {
                        to = to & !(1 << x) | 1 << ahead(x);
                        w *= 1.0 - p[x];
                    } else {
                        w *= p[x];
                    }
                }
                if w > 0.0 {
                    moves.push((i, index[to as usize], w));
                }
            }
        }
        let n = states.len();
        let mut pi = vec![1.0 / n as f64; n];
        let settings = Anderson {
            depth: 8,
            tolerance: 1e-14,
            max_iterations: 200_000,
        };
        let step = |x: &[f64], out: &mut [f64]| {
            out.fill(0.0);
            for &(i, j, w) in &moves {
                out[j] += x[i] * w;
            }
        };
        let normalise = |x: &mut [f64]| {
            let total: f64 = x.iter().sum();
            x.iter_mut().for_each(|e| *e /= total);
        };
        let o = fixed_point::solve(&mut pi, settings, &AtomicBool::new(false), step, normalise);
        if !o.converged {
            return Err(domain(
                "p",
                p.iter().cloned().fold(0.0, f64::max),
                "braking probabilities for which the exact zoned ring converges (residual 1e-14)",
            ));
        }
        Ok(ZonedRing {
            length: l,
            states,
            pi,
            hops,
        })
    }

    /// Flux `J`: hops per site and step.
    pub fn flux(&self) -> f64 {
        let h: f64 = self.pi.iter().zip(&self.hops).map(|(a, b)| a * b).sum();
        h / self.length as f64
    }

    /// The probability that site `x` (0-based) is occupied after the move.
    pub fn density(&self, x: usize) -> f64 {
        self.states
            .iter()
            .zip(&self.pi)
            .filter(|(s, _)| *s >> x & 1 == 1)
            .map(|(_, w)| w)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::finite_ring::FiniteRing;

    /// The zones of a small road site by site, and a `Theory` that carries them: its profile
    /// is the zoned chain's, site 1 at `x = 1`; bad zones are domain errors.
    #[test]
    fn zones_become_a_p_per_site_and_a_theory_s_profile() {
        let z = ZonedP::new(12, &[(4, 4, 0.8), (10, 2, 0.05)]).unwrap();
        let per_site = z.per_site(0.25);
        assert_eq!(per_site[..4], [0.25, 0.25, 0.25, 0.8]);
        assert_eq!(per_site[9..], [0.05, 0.05, 0.25]);
        let ring = crate::Theory::ExactRing {
            length: 12,
            vehicles: 5,
            p: 0.25,
            zones: z,
        };
        let curve =
            crate::evaluate(ring, crate::Observable::DensityProfile, 1, 5.0 / 12.0, 12).unwrap();
        let exact = ZonedRing::solve(5, &per_site).unwrap();
        assert_eq!(curve.p[0], 0.0);
        for x in 0..12 {
            assert_eq!(curve.p[x + 1], exact.density(x));
        }
        assert_eq!(curve.flux, Some(exact.flux()));
        let gaps = crate::evaluate(ring, crate::Observable::Gap, 1, 5.0 / 12.0, 12);
        assert!(gaps.is_err(), "a zoned ring has no gap distribution here");
        for bad in [
            ZonedP::new(20, &[(1, 2, 0.5)]),
            ZonedP::new(12, &[(11, 3, 0.5)]),
            ZonedP::new(12, &[(1, 4, 0.5), (4, 2, 0.1)]),
            ZonedP::new(12, &[(1, 4, 1.5)]),
        ] {
            assert!(bad.is_err(), "{bad:?}");
        }
        assert!(ZonedP::new(500, &[]).unwrap().is_empty());
    }

    /// With the same `p` everywhere it is the homogeneous finite ring's closed form.
    #[test]
    fn homogeneous_p_is_the_finite_ring() {
        for (l, n, p) in [(10, 4, 0.25), (12, 7, 0.5), (9, 2, 0.75), (14, 7, 0.3)] {
            let z = ZonedRing::solve(n, &vec![p; l]).unwrap();
            let f = FiniteRing::new(l as u64, n as u64, p).unwrap();
            assert!((z.flux() - f.flux()).abs() < 1e-12, "{l} {n} {p}");
            for x in 0..l {
                assert!((z.density(x) - n as f64 / l as f64).abs() < 1e-12);
            }
        }
    }

    /// A slow site caps the flux: vehicles queue behind it (density high upstream, low
    /// downstream), and the flux falls as its `p` rises.
    #[test]
    fn a_slippery_site_queues_vehicles_behind_it() {
        let mut p = vec![0.25; 12];
        p[6] = 0.9;
        let z = ZonedRing::solve(6, &p).unwrap();
        assert!(
            z.density(6) > 0.5 && z.density(7) < 0.5,
            "{} {}",
            z.density(6),
            z.density(7)
        );
        let plain = ZonedRing::solve(6, &[0.25; 12]).unwrap();
        assert!(z.flux() < plain.flux());
        let total: f64 = (0..12).map(|x| z.density(x)).sum();
        assert!((total - 6.0).abs() < 1e-12);
    }

    #[test]
    fn bad_rings_are_errors() {
        assert!(ZonedRing::solve(3, &[0.5; 15]).is_err());
        assert!(ZonedRing::solve(0, &[0.5; 10]).is_err());
        assert!(ZonedRing::solve(11, &[0.5; 10]).is_err());
        assert!(ZonedRing::solve(3, &[0.5, 1.0, 0.5, 0.5]).is_err());
    }
}
