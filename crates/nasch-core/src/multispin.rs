//! NaSch `vmax = 1` at the bit level ("multi-spin coding"): a ring of `L` sites as `⌈L/64⌉`
//! words, bit `i` of word `w` the occupation of site `64w + i`. With `vmax = 1` a vehicle's
//! speed before the step does not matter (step 1 always brings it to 1), so one step is
//! Boolean algebra on whole words: a vehicle moves iff the site ahead is empty and its brake bit
//! is 0,
//!
//! `move = occupied & !ahead & !brake`, `occupied' = (occupied & !move) | (move shifted one site on)`,
//!
//! 64 sites per word and no per-vehicle state. The brake bits are one [`BrakeMasks`] word per 64
//! *sites* (a bit under an empty site is drawn and unused), so the random draws, and with them
//! the trajectory, differ from the car-oriented engine's: this engine is checked against the
//! exact finite-ring results statistically (`nasch-theory/tests/against_engine.rs`), not in
//! lockstep.

use crate::dynamics::draw_masks;
use crate::{unit_rng, BrakeMasks, Histogram, Isa, Model, ParamError, Ring, RunParams};

/// The occupation of a ring of `L` sites, 64 sites per word.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BitRing {
    length: u64,
    words: Vec<u64>,
}

/// What a multi-spin run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct BitRunResult {
    /// Sites of the ring.
    pub length: u64,
    /// Vehicles on it.
    pub vehicles: u64,
    /// Measured steps.
    pub steps: u64,
    /// Hops during the measured steps.
    pub moves: u64,
    /// Gaps (empty sites in front of each vehicle), every `sample_every` measured steps.
    pub gap: Histogram,
    /// Samples taken.
    pub samples: u64,
}

impl BitRunResult {
    /// Flux: hops per site and step.
    pub fn flux(&self) -> f64 {
        self.moves as f64 / (self.steps as f64 * self.length as f64)
    }

    /// Fraction of vehicles that did not move, over all measured steps.
    pub fn jammed_fraction(&self) -> f64 {
        1.0 - self.moves as f64 / (self.steps as f64 * self.vehicles as f64)
    }
}

impl BitRing {
    /// The vehicles of `ring`, vehicle 0 at site 0.
    pub fn from_ring(ring: &Ring) -> BitRing {
        let mut words = vec![0u64; ring.length.div_ceil(64) as usize];
        let mut site = 0u64;
        for &g in &ring.gaps {
            words[(site / 64) as usize] |= 1 << (site % 64);
            site += g as u64 + 1;
        }
        BitRing {
            length: ring.length,
            words,
        }
    }

    /// Occupied sites, in increasing order.
    pub fn positions(&self) -> Vec<u64> {
        let mut out = Vec::new();
        for (w, &word) in self.words.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                out.push(w as u64 * 64 + bits.trailing_zeros() as u64);
                bits &= bits - 1;
            }
        }
        out
    }

    /// Adds every vehicle's gap to `h`; gaps below `small.len()` are counted in `small` first
    /// (a dense array is cheaper per vehicle than the histogram).
    fn gaps_into(&self, h: &mut Histogram, small: &mut [u64]) {
        let mut first = None;
        let mut prev = 0u64;
        for (w, &word) in self.words.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let x = w as u64 * 64 + bits.trailing_zeros() as u64;
                bits &= bits - 1;
                match first {
                    None => first = Some(x),
                    Some(_) => count(x - prev - 1, h, small),
                }
                prev = x;
            }
        }
        if let Some(f) = first {
            count(f + self.length - prev - 1, h, small);
        }
        for (g, n) in small.iter_mut().enumerate().filter(|(_, n)| **n > 0) {
            h.add_count(g as u64, *n);
            *n = 0;
        }
    }

    /// One parallel step with `brake[w]` the brake bits of sites `64w … 64w + 63`; returns the
    /// number of hops. `brake` has one word per word of the ring.
    pub fn step(&mut self, brake: &[u64]) -> u64 {
        let words = &mut self.words;
        let last = words.len() - 1;
        // Sites in the last word: r = 1 … 64.
        let r = (self.length - 64 * last as u64) as u32;
        let valid = if r == 64 { u64::MAX } else { (1 << r) - 1 };
        // The last word's site r − 1 has site 0 ahead; its moves are needed before word 0 is
        // overwritten (site L − 1 hops onto site 0).
        let ahead_last = (words[last] >> 1) | ((words[0] & 1) << (r - 1));
        let move_last = words[last] & !ahead_last & !brake[last];
        let mut carry = (move_last >> (r - 1)) & 1;
        let mut moves = 0u64;
        for w in 0..last {
            let ahead = (words[w] >> 1) | (words[w + 1] << 63);
            let mv = words[w] & !ahead & !brake[w];
            words[w] = (words[w] & !mv) | (mv << 1) | carry;
            carry = mv >> 63;
            moves += mv.count_ones() as u64;
        }
        // With one word the carry is still site L − 1's hop onto site 0.
        words[last] = ((words[last] & !move_last) | (move_last << 1) | carry) & valid;
        moves + move_last.count_ones() as u64
    }
}

fn count(gap: u64, h: &mut Histogram, small: &mut [u64]) {
    match small.get_mut(gap as usize) {
        Some(n) => *n += 1,
        None => h.add(gap),
    }
}

/// Runs `params` (NaSch with `vmax = 1`, no detectors) on the multi-spin engine: the start is
/// [`RunParams::initial`] (a random one drawn from the unit's stream), the brake words come from
/// the same stream after it.
pub fn run(params: &RunParams) -> Result<BitRunResult, ParamError> {
    params.validate()?;
    let Model::Nasch { vmax: 1, p } = params.model else {
        return Err(ParamError {
            field: "model",
            message: "the multi-spin engine runs NaSch with vmax = 1 only".into(),
        });
    };
    if !params.zones.is_empty() {
        return Err(ParamError {
            field: "zone",
            message: "the multi-spin engine runs the road alike everywhere: no zones".into(),
        });
    }
    if params.detectors.is_some() {
        return Err(ParamError {
            field: "detectors",
            message: "the multi-spin engine has no time-headway detectors".into(),
        });
    }
    let mut rng = unit_rng(params.seed, params.stream);
    let mut ring = BitRing::from_ring(&crate::run::initial_ring(params, &mut rng));
    let brake = BrakeMasks::new(p);
    let isa = Isa::detect();
    let m = ring.words.len();
    let mut masks = Vec::with_capacity(m);
    let mut small = vec![0u64; 256];
    let mut result = BitRunResult {
        length: params.length,
        vehicles: params.vehicles,
        steps: params.steps,
        moves: 0,
        gap: Histogram::new(),
        samples: 0,
    };
    for _ in 0..params.warmup {
        draw_masks(&brake, &mut rng, isa, &mut masks, m);
        ring.step(&masks);
    }
    for t in 1..=params.steps {
        draw_masks(&brake, &mut rng, isa, &mut masks, m);
        result.moves += ring.step(&masks);
        if params.sample_every > 0 && t % params.sample_every == 0 {
            ring.gaps_into(&mut result.gap, &mut small);
            result.samples += 1;
        }
    }
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The word-level step against the rule applied site by site, on rings that end inside a
    /// word, on a word boundary, and inside the first word.
    #[test]
    fn a_step_is_the_rule_applied_site_by_site() {
        let mut rng = unit_rng(3, 0);
        for (length, vehicles) in [
            (1, 1),
            (2, 1),
            (5, 3),
            (64, 30),
            (65, 33),
            (130, 100),
            (1000, 500),
        ] {
            let mut ring = BitRing::from_ring(&Ring::random(length, vehicles, &mut rng));
            let brake = BrakeMasks::new(0.3);
            for _ in 0..50 {
                let mut masks = vec![0; ring.words.len()];
                brake.fill(&mut rng, &mut masks);
                let occ: Vec<bool> = (0..length)
                    .map(|x| ring.words[(x / 64) as usize] >> (x % 64) & 1 == 1)
                    .collect();
                let braking = |x: u64| masks[(x / 64) as usize] >> (x % 64) & 1 == 1;
                let mut want = vec![false; length as usize];
                let mut hops = 0;
                for x in 0..length {
                    if !occ[x as usize] {
                        continue;
                    }
                    let ahead = (x + 1) % length;
                    if !occ[ahead as usize] && !braking(x) {
                        want[ahead as usize] = true;
                        hops += 1;
                    } else {
                        want[x as usize] = true;
                    }
                }
                assert_eq!(ring.step(&masks), hops, "L = {length}");
                let got: Vec<bool> = (0..length)
                    .map(|x| ring.words[(x / 64) as usize] >> (x % 64) & 1 == 1)
                    .collect();
                assert_eq!(got, want, "L = {length}");
                assert_eq!(ring.positions().len() as u64, vehicles);
            }
        }
    }
}
