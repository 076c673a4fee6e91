//! The engine without the vectorised kernels (two passes, words drawn one by one): kept so that `cargo xtask bench`
//! can time it side by side with [`crate::run`], and as a second oracle: for the same parameters
//! it gives the same [`RunResult`], bit for bit (tests/engine.rs).
//!
//! Two passes per step over the whole ring (speeds, then gaps) with brake bits spread by a table,
//! the braking words drawn one by one from the ChaCha8 stream, and samples taken by adding
//! every gap, speed and distance between jams to its histogram one at a time.

use crate::observe::Accumulator;
use crate::run::drive;
use crate::simd::EXPAND;
use crate::{BrakeMasks, Model, ParamError, Ring, RunParams, RunResult};
use rand::RngCore;

/// One NaSch time step, steps 1-2-3-4 of §2.2 for all vehicles in parallel.
pub fn nasch_step(
    ring: &mut Ring,
    vmax: u8,
    brake: &BrakeMasks,
    rng: &mut impl RngCore,
    masks: &mut Vec<u64>,
) {
    let n = ring.gaps.len();
    masks.resize(n.div_ceil(64), 0);
    for w in masks.iter_mut() {
        *w = brake.mask(rng);
    }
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
    ring.move_origin();
}

/// One sample, every observation added to its histogram on its own.
fn sample(acc: &mut Accumulator, ring: &Ring, displacement: Option<u64>) {
    acc.samples += 1;
    for &g in &ring.gaps {
        acc.gap.add(g as u64);
    }
    let mut x = 0u64;
    let mut first = None;
    let mut last = 0u64;
    let mut speeds = [0u64; 256];
    for (&g, &v) in ring.gaps.iter().zip(&ring.speeds) {
        speeds[v as usize] += 1;
        if v == 0 {
            match first {
                None => first = Some(x),
                Some(_) => acc.jam.add(x - last - 1),
            }
            last = x;
        }
        x += g as u64 + 1;
    }
    let jammed = speeds[0];
    let mut speed_sum = 0u64;
    for (v, &n) in speeds.iter().enumerate().filter(|(_, &n)| n > 0) {
        speed_sum += v as u64 * n;
        acc.speed.add_count(v as u64, n);
    }
    if let Some(f) = first {
        acc.jam.add(f + ring.length - last - 1);
    }
    acc.jammed += jammed as u128;
    acc.add_displacement(displacement.unwrap_or(speed_sum));
}

/// A whole NaSch run on the baseline engine; same result as [`crate::run`].
pub fn run(params: &RunParams) -> Result<RunResult, ParamError> {
    params.validate()?;
    let Model::Nasch { vmax, p } = params.model else {
        return Err(ParamError {
            field: "model",
            message: "the baseline engine is NaSch only".into(),
        });
    };
    if !params.zones.is_empty() {
        return Err(ParamError {
            field: "zone",
            message: "the baseline engine runs the road alike everywhere: no zones".into(),
        });
    }
    let brake = BrakeMasks::new(p);
    let mut masks = Vec::new();
    let r = drive(params, &mut |_| true, sample, |ring, rng| {
        nasch_step(ring, vmax as u8, &brake, rng, &mut masks);
        None
    });
    let r = r.expect("a run that is never stopped ends");
    Ok(RunResult {
        effective_p: brake.effective_p(),
        ..r
    })
}
