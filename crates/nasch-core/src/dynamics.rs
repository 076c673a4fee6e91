//! The update rules: NaSch parallel update and ASEP random-sequential update, on [`Ring`].

use crate::{BrakeMasks, Ring};
use rand::{Rng, RngCore};

/// `EXPAND[b]` holds bit j of `b` in byte j: turns 8 brake bits into 8 byte-lanes at once.
const EXPAND: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut b = 0;
    while b < 256 {
        let mut j = 0;
        while j < 8 {
            t[b] |= (((b >> j) & 1) as u64) << (8 * j);
            j += 1;
        }
        b += 1;
    }
    t
};

/// One NaSch time step, steps 1-2-3-4 of §2.2 for all vehicles in parallel.
///
/// Brake bits are drawn first, as one [`BrakeMasks::mask`] per block of 64 vehicles in vehicle
/// order, into `masks` (kept by the caller between steps); [`crate::reference`] draws the same
/// words in the same order, so both give the same trajectory. Drawing them apart from the update
/// keeps the branchy drawing out of the vectorised loop.
pub(crate) fn nasch_step(
    ring: &mut Ring,
    vmax: u8,
    brake: &BrakeMasks,
    rng: &mut impl RngCore,
    masks: &mut Vec<u64>,
) {
    let n = ring.gaps.len();
    masks.resize(n.div_ceil(64), 0);
    brake.fill(rng, masks);
    for ((g, v), &m) in ring
        .gaps
        .chunks(64)
        .zip(ring.speeds.chunks_mut(64))
        .zip(masks.iter())
    {
        let mut bits = [0u8; 64];
        for (k, b) in bits.chunks_exact_mut(8).enumerate() {
            b.copy_from_slice(&EXPAND[((m >> (8 * k)) & 0xff) as usize].to_le_bytes());
        }
        for ((s, &gap), &b) in v.iter_mut().zip(g).zip(&bits) {
            // 1 accelerate, 2 brake to the gap; gaps above 255 never limit a u8 speed.
            let w = s.saturating_add(1).min(vmax).min(gap.min(255) as u8);
            // 3 random brake, only when moving.
            *s = w - (b & (w != 0) as u8);
        }
    }
    // 4 move: vehicle i closes its own gap by v_i and the one ahead opens it by v_{i+1}.
    let first = ring.speeds[0] as u32;
    let (head, tail) = ring.gaps.split_at_mut(n - 1);
    for ((g, &s), &ahead) in head
        .iter_mut()
        .zip(&ring.speeds[..n - 1])
        .zip(&ring.speeds[1..])
    {
        *g = *g - s as u32 + ahead as u32;
    }
    tail[0] = tail[0] - ring.speeds[n - 1] as u32 + first;
}

/// One ASEP time unit: `N` times, a vehicle picked uniformly at random hops one site if the site
/// ahead is empty (§2.1). Returns the number of hops. Afterwards `speeds` holds the effective
/// speed, 1 if the site ahead is empty and 0 if the vehicle is blocked (jammed).
pub(crate) fn asep_time_unit(ring: &mut Ring, rng: &mut impl Rng) -> u64 {
    let n = ring.gaps.len() as u32;
    let mut hops = 0;
    for _ in 0..n {
        let i = rng.random_range(0..n) as usize;
        if ring.gaps[i] > 0 {
            ring.gaps[i] -= 1;
            let behind = if i == 0 { n as usize - 1 } else { i - 1 };
            ring.gaps[behind] += 1;
            hops += 1;
        }
    }
    for (s, &g) in ring.speeds.iter_mut().zip(&ring.gaps) {
        *s = (g > 0) as u8;
    }
    hops
}
