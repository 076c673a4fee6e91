//! A plain, obviously-correct NaSch implementation: the test oracle for the fast engine.
//!
//! Site-oriented: an occupancy lattice plus each vehicle's position and speed, updated literally
//! as §2.2 states the four steps, with gaps found by walking the lattice. It draws its random
//! brake bits exactly as the fast engine does (one [`BrakeMasks::mask`] per 64 vehicles, in
//! vehicle order), so for the same `(seed, stream)` both produce the same trajectory.

use crate::run::{drive, fast_sampler};
use crate::{BrakeMasks, Model, ParamError, Ring, RunParams, RunResult};
use rand::RngCore;

/// Vehicles on a lattice of sites, vehicle `n` keeping its identity.
#[derive(Clone, Debug)]
pub struct ReferenceRing {
    positions: Vec<u64>,
    speeds: Vec<u8>,
    occupied: Vec<bool>,
}

impl ReferenceRing {
    /// The same configuration as `ring`, vehicle 0 on site 0.
    pub fn from_ring(ring: &Ring) -> Self {
        let positions = ring.relative_positions();
        let mut occupied = vec![false; ring.length() as usize];
        for &x in &positions {
            occupied[x as usize] = true;
        }
        ReferenceRing {
            positions,
            speeds: ring.speeds().to_vec(),
            occupied,
        }
    }

    pub fn positions(&self) -> &[u64] {
        &self.positions
    }

    pub fn speeds(&self) -> &[u8] {
        &self.speeds
    }

    /// Empty sites in front of vehicle `n`, counted up to `limit`.
    pub fn gap_up_to(&self, n: usize, limit: u64) -> u64 {
        let l = self.occupied.len() as u64;
        let mut d = 0;
        while d < limit && d + 1 < l && !self.occupied[((self.positions[n] + d + 1) % l) as usize] {
            d += 1;
        }
        d
    }

    /// One time step: steps 1 to 4 of §2.2, each for every vehicle before the next step.
    pub fn step(&mut self, vmax: u32, brake: &BrakeMasks, rng: &mut impl RngCore) {
        let n = self.positions.len();
        let mut masks = vec![0u64; n.div_ceil(64)];
        brake.fill(rng, &mut masks);
        let l = self.occupied.len() as u64;
        // Step 1: acceleration.
        for v in &mut self.speeds {
            if (*v as u32) < vmax {
                *v += 1;
            }
        }
        // Step 2: deceleration due to the vehicle ahead.
        for i in 0..n {
            let gap = self.gap_up_to(i, self.speeds[i] as u64);
            if (self.speeds[i] as u64) > gap {
                self.speeds[i] = gap as u8;
            }
        }
        // Step 3: randomisation.
        for i in 0..n {
            if self.speeds[i] > 0 && (masks[i / 64] >> (i % 64)) & 1 == 1 {
                self.speeds[i] -= 1;
            }
        }
        // Step 4: movement.
        for x in &self.positions {
            self.occupied[*x as usize] = false;
        }
        for (x, &v) in self.positions.iter_mut().zip(&self.speeds) {
            *x = (*x + v as u64) % l;
            assert!(!self.occupied[*x as usize], "two vehicles on site {x}");
            self.occupied[*x as usize] = true;
        }
    }

    /// The state as a car-oriented [`Ring`] (vehicle order by identity).
    pub fn to_ring(&self) -> Ring {
        let l = self.occupied.len() as u64;
        let n = self.positions.len();
        let gaps = (0..n)
            .map(|i| ((self.positions[(i + 1) % n] + 2 * l - self.positions[i] - 1) % l) as u32)
            .collect();
        Ring {
            length: l,
            gaps,
            speeds: self.speeds.clone(),
        }
    }
}

/// A whole NaSch run on the reference implementation; same result as [`crate::run`] for the
/// same parameters. Returns an error for the ASEP (it has no parallel update to check).
pub fn run(params: &RunParams) -> Result<RunResult, ParamError> {
    params.validate()?;
    let Model::Nasch { vmax, p } = params.model else {
        return Err(ParamError {
            field: "model",
            message: "the reference implementation is NaSch only".into(),
        });
    };
    let brake = BrakeMasks::new(p);
    let mut state: Option<ReferenceRing> = None;
    let r = drive(
        params,
        &mut |_| {},
        fast_sampler(crate::Isa::Portable),
        |ring, rng| {
            let s = state.get_or_insert_with(|| ReferenceRing::from_ring(ring));
            s.step(vmax, &brake, rng);
            *ring = s.to_ring();
            None
        },
    );
    Ok(RunResult {
        effective_p: brake.effective_p(),
        ..r
    })
}
