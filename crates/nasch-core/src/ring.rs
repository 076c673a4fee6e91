//! The state of a ring: vehicles in cyclic order, each with its gap and speed.
//!
//! The engine is car-oriented: vehicle `n` (in cyclic order, vehicle 0 being the one on the
//! lowest-numbered site at the start) stores `gap[n]`, the number of empty sites in front of it,
//! and `speed[n]`. Positions are never stored: the lattice is translation invariant and every
//! observable of §2.3 is a function of gaps and speeds. Memory is 5 bytes per vehicle.

use rand::Rng;

/// `N` vehicles on a ring of `L` sites.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ring {
    pub(crate) length: u64,
    pub(crate) gaps: Vec<u32>,
    pub(crate) speeds: Vec<u8>,
    /// Site of vehicle 0, `0..length`.
    pub(crate) origin: u64,
}

impl Ring {
    /// `N` vehicles on `N` distinct sites chosen uniformly among all `C(L, N)` configurations
    /// (Knuth's selection sampling, one exact integer draw per site), all at speed 0.
    /// Callers guarantee `0 < vehicles ≤ length ≤ MAX_LENGTH`.
    pub fn random(length: u64, vehicles: u64, rng: &mut impl Rng) -> Ring {
        // Gaps are built as sites are chosen, so no position array is ever held: the ring costs
        // its 5 bytes per vehicle from the start.
        let mut gaps = Vec::with_capacity(vehicles as usize);
        let mut needed = vehicles;
        let (mut first, mut last) = (None, 0u64);
        for site in 0..length {
            if needed == 0 {
                break;
            }
            // Select this site with probability needed / (sites left).
            if rng.random_range(0..length - site) < needed {
                if first.is_none() {
                    first = Some(site);
                } else {
                    gaps.push((site - last - 1) as u32);
                }
                last = site;
                needed -= 1;
            }
        }
        gaps.push((first.unwrap_or(0) + length - last - 1) as u32);
        Ring {
            length,
            speeds: vec![0; gaps.len()],
            gaps,
            origin: first.unwrap_or(0),
        }
    }

    /// `N` vehicles as equally spaced as `L` sites allow, all at speed `vmax`: vehicle `n` on
    /// site `⌊n L / N⌋`, so the gaps are `⌊L / N⌋ − 1` or one more ([`crate::Initial::Homogeneous`]).
    /// Callers guarantee `0 < vehicles ≤ length ≤ MAX_LENGTH`.
    pub fn homogeneous(length: u64, vehicles: u64, vmax: u8) -> Ring {
        let site = |n: u64| (n as u128 * length as u128 / vehicles as u128) as u64;
        let gaps = (0..vehicles)
            .map(|n| (site(n + 1) - site(n) - 1) as u32)
            .collect();
        Ring {
            length,
            gaps,
            speeds: vec![vmax; vehicles as usize],
            origin: 0,
        }
    }

    /// `N` vehicles on sites `0..N`, all at speed 0: one jam with the empty road of `L − N`
    /// sites ahead of its front vehicle `N − 1` ([`crate::Initial::Megajam`]). Callers guarantee
    /// `0 < vehicles ≤ length ≤ MAX_LENGTH`.
    pub fn megajam(length: u64, vehicles: u64) -> Ring {
        let mut gaps = vec![0u32; vehicles as usize];
        gaps[vehicles as usize - 1] = (length - vehicles) as u32;
        Ring {
            length,
            gaps,
            speeds: vec![0; vehicles as usize],
            origin: 0,
        }
    }

    /// A ring from sorted, distinct site indices in `0..length`; speeds 0.
    pub fn from_positions(length: u64, positions: &[u64]) -> Ring {
        let n = positions.len();
        let gaps = (0..n)
            .map(|i| {
                let next = if i + 1 < n {
                    positions[i + 1]
                } else {
                    positions[0] + length
                };
                (next - positions[i] - 1) as u32
            })
            .collect();
        Ring {
            length,
            gaps,
            speeds: vec![0; n],
            origin: positions.first().copied().unwrap_or(0),
        }
    }

    /// Sites of the ring.
    pub fn length(&self) -> u64 {
        self.length
    }

    /// Vehicles on the ring.
    pub fn vehicles(&self) -> usize {
        self.gaps.len()
    }

    /// Empty sites in front of each vehicle, in cyclic order.
    pub fn gaps(&self) -> &[u32] {
        &self.gaps
    }

    /// The speed each vehicle used in the last move.
    pub fn speeds(&self) -> &[u8] {
        &self.speeds
    }

    /// Site of vehicle 0 (`0..L`).
    pub fn origin(&self) -> u64 {
        self.origin
    }

    /// Moves vehicle 0's site on by its speed: after every step of a parallel update.
    pub(crate) fn move_origin(&mut self) {
        if let Some(&v) = self.speeds.first() {
            self.origin = (self.origin + v as u64) % self.length;
        }
    }

    /// Site of every vehicle (`0..L`), in cyclic order from vehicle 0.
    pub fn positions(&self) -> Vec<u64> {
        self.relative_positions()
            .into_iter()
            .map(|x| (x + self.origin) % self.length)
            .collect()
    }

    /// Site of each vehicle relative to vehicle 0 (which is put at site 0).
    pub fn relative_positions(&self) -> Vec<u64> {
        let mut x = 0u64;
        self.gaps
            .iter()
            .map(|&g| {
                let here = x;
                x += g as u64 + 1;
                here
            })
            .collect()
    }
}
