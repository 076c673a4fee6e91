//! Zones on a ring ([`crate::Zone`]): which vehicles stand in each zone at the start of a step,
//! the correction of their brake bits and their speed limit.
//!
//! A zone's vehicles are a cyclic range of vehicle indices (vehicles keep their order), between
//! the first vehicle at or after the zone's first site and the first at or after the site past
//! its end. Both are followed from step to step (each moves by its speed, and vehicles behind
//! it that crossed the site take its place), so a zone costs work in proportion to its vehicles,
//! not a pass over the ring.

use crate::keystream::{correct, BULK_MASKS};
use crate::{Isa, Ring, SlowStart, Zone};
use rand_chacha::ChaCha8Rng;

/// The first vehicle at or after a site, and how far ahead of the site it stands.
#[derive(Clone, Copy, Debug)]
struct Marker {
    index: usize,
    ahead: u64,
}

impl Marker {
    fn new(ring: &Ring, positions: &[u64], site: u64) -> Marker {
        let l = ring.length;
        let (index, ahead) = positions
            .iter()
            .enumerate()
            .map(|(i, &x)| (i, (x + l - site) % l))
            .min_by_key(|&(_, d)| d)
            .unwrap_or((0, 0));
        Marker { index, ahead }
    }

    /// After a step (speeds are the moves just made, gaps the new ones).
    fn follow(&mut self, ring: &Ring) {
        let n = ring.gaps.len();
        self.ahead = (self.ahead + ring.speeds[self.index] as u64) % ring.length;
        for _ in 1..n {
            let behind = if self.index == 0 {
                n - 1
            } else {
                self.index - 1
            };
            let back = ring.gaps[behind] as u64 + 1;
            if back > self.ahead {
                break;
            }
            self.ahead -= back;
            self.index = behind;
        }
    }
}

/// One zone as the engine runs it.
#[derive(Clone, Debug)]
struct Running {
    sites: u64,
    /// From the road's `p` to the zone's (`None`: the road's).
    correction: Option<SlowStart>,
    /// The zone's `vmax` where it is below the road's.
    cap: Option<u8>,
    start: Marker,
    end: Marker,
}

impl Running {
    /// The zone's vehicles as a cyclic range `from..to` of indices, or all of them.
    fn members(&self, n: usize) -> (usize, usize) {
        if self.start.index != self.end.index {
            (self.start.index, self.end.index)
        } else if self.start.ahead < self.sites {
            (0, n)
        } else {
            (0, 0)
        }
    }
}

/// The lanes of block `k` (vehicles `64 k ..`) in the cyclic range `from..to` of `n` vehicles.
fn lanes(k: usize, (from, to): (usize, usize), n: usize) -> u64 {
    let bits = |lo: usize, hi: usize| -> u64 {
        let (lo, hi) = (lo.max(64 * k), hi.min(64 * k + 64));
        if lo >= hi {
            return 0;
        }
        let width = hi - lo;
        let ones = if width == 64 {
            u64::MAX
        } else {
            (1u64 << width) - 1
        };
        ones << (lo - 64 * k)
    };
    if from <= to {
        bits(from, to)
    } else {
        bits(from, n) | bits(0, to)
    }
}

/// The blocks that hold a vehicle of the cyclic range `from..to`, in increasing order.
fn blocks((from, to): (usize, usize), n: usize) -> impl Iterator<Item = usize> {
    let m = n.div_ceil(64);
    let (wrap, low_end, high_start) = if from <= to {
        (false, 0, 0)
    } else {
        (true, to.div_ceil(64), from / 64)
    };
    let (first, last) = match from.cmp(&to) {
        std::cmp::Ordering::Less => (from / 64, to.div_ceil(64)),
        std::cmp::Ordering::Greater => (0, m),
        std::cmp::Ordering::Equal => (0, 0),
    };
    (first..last).filter(move |&k| !wrap || k < low_end || k >= high_start)
}

/// The zones of one ring run, those that change anything.
#[derive(Clone, Debug)]
pub(crate) struct Zones {
    running: Vec<Running>,
    /// Scratch: a long zone's vehicles, one word per block of the ring, and random words.
    lanes: Vec<u64>,
    words: Vec<u64>,
}

/// What zone `z` changes on a road of largest speed `vmax` and braking probability `p`: the
/// correction of its brake words and the cap of its speeds (`None`, `None`: nothing).
fn effect(z: &Zone, vmax: u32, p: f64) -> (Option<SlowStart>, Option<u8>) {
    let correction =
        z.p.map(|pz| SlowStart::new(p, pz))
            .filter(|c| !c.is_nasch());
    (correction, z.vmax.filter(|&v| v < vmax).map(|v| v as u8))
}

/// Whether any of `zones` changes the road of largest speed `vmax` and braking probability
/// `p` (a road whose zones change nothing is the homogeneous road, word for word).
pub(crate) fn change_anything(zones: &[Zone], vmax: u32, p: f64) -> bool {
    zones
        .iter()
        .any(|z| !matches!(effect(z, vmax, p), (None, None)))
}

impl Zones {
    /// The zones of a road of largest speed `vmax` and braking probability `p`, on `ring` at
    /// the start; `None` when no zone changes anything (the homogeneous road's run, word for
    /// word).
    pub(crate) fn new(zones: &[Zone], vmax: u32, p: f64, ring: &Ring) -> Option<Zones> {
        let positions = ring.positions();
        let l = ring.length;
        let running: Vec<Running> = zones
            .iter()
            .filter_map(|z| {
                let (correction, cap) = effect(z, vmax, p);
                if correction.is_none() && cap.is_none() {
                    return None;
                }
                let start = z.first_site - 1;
                Some(Running {
                    sites: z.sites,
                    correction,
                    cap,
                    start: Marker::new(ring, &positions, start),
                    end: Marker::new(ring, &positions, (start + z.sites) % l),
                })
            })
            .collect();
        (!running.is_empty()).then_some(Zones {
            running,
            lanes: Vec::new(),
            words: Vec::new(),
        })
    }

    /// Before steps 1–4: corrects `masks` (the step's brake words, one per block) for each
    /// zone's vehicles, except those in `starters` (the slow-to-start model's vehicles that can
    /// start, which brake with `p0`), drawing from `rng` (a zone of many blocks from the
    /// keystream of kernel `isa`, the same words); then caps the speeds of the vehicles in a
    /// speed-limit zone at one below its `vmax`, so that step 1 accelerates them to it.
    pub(crate) fn before_step(
        &mut self,
        ring: &mut Ring,
        isa: Isa,
        masks: &mut [u64],
        starters: Option<&[u64]>,
        rng: &mut ChaCha8Rng,
    ) {
        let n = ring.gaps.len();
        for z in &self.running {
            let members = z.members(n);
            if let Some(c) = &z.correction {
                let lanes = |k: usize| {
                    let keep = starters.map_or(u64::MAX, |s| !s[k]);
                    lanes(k, members, n) & keep
                };
                if blocks(members, n).nth(BULK_MASKS).is_some() {
                    self.lanes.clear();
                    self.lanes.resize(masks.len(), 0);
                    for k in blocks(members, n) {
                        self.lanes[k] = lanes(k);
                    }
                    correct(c, &self.lanes, isa, masks, rng, &mut self.words);
                } else {
                    for k in blocks(members, n) {
                        c.apply(&mut masks[k], c.correction.mask_among(lanes(k), rng));
                    }
                }
            }
            if let Some(cap) = z.cap {
                let (from, to) = members;
                let mut limit = |i: usize| {
                    let v = &mut ring.speeds[i];
                    *v = (*v).min(cap - 1);
                };
                if from <= to {
                    (from..to).for_each(&mut limit);
                } else {
                    (from..n).chain(0..to).for_each(&mut limit);
                }
            }
        }
    }

    /// After steps 1–4: follows each zone's vehicles.
    pub(crate) fn after_step(&mut self, ring: &Ring) {
        for z in &mut self.running {
            z.start.follow(ring);
            z.end.follow(ring);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_and_blocks_of_cyclic_ranges() {
        let n = 200;
        for (from, to) in [
            (0, 0),
            (3, 70),
            (70, 3),
            (0, 200),
            (130, 129),
            (64, 128),
            (199, 1),
        ] {
            let expect: Vec<bool> = (0..n)
                .map(|i| {
                    if from <= to {
                        (from..to).contains(&i)
                    } else {
                        i >= from || i < to
                    }
                })
                .collect();
            let got: Vec<bool> = (0..n)
                .map(|i| lanes(i / 64, (from, to), n) >> (i % 64) & 1 == 1)
                .collect();
            assert_eq!(got, expect, "{from}..{to}");
            let want: Vec<usize> = (0..n.div_ceil(64))
                .filter(|&k| lanes(k, (from, to), n) != 0)
                .collect();
            let have: Vec<usize> = blocks((from, to), n)
                .filter(|&k| lanes(k, (from, to), n) != 0)
                .collect();
            assert_eq!(have, want, "{from}..{to}");
            // Every block the range reaches is listed.
            assert!(want.iter().all(|k| blocks((from, to), n).any(|b| b == *k)));
        }
    }
}
