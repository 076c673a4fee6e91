//! Large rings and long runs: memory stays at 5 bytes per vehicle, counters stay exact.

use nasch_core::{run, Initial, Model, RunParams};

/// Σ_x count(x) · (x + 1) over the gap histogram: every sample covers the ring once.
fn sites_covered(r: &nasch_core::RunResult) -> u128 {
    r.gap.iter().map(|(x, c)| (x as u128 + 1) * c as u128).sum()
}

#[test]
fn ring_of_10_to_8_sites_runs() {
    // 10^7 vehicles: 5 bytes each (u32 gap + u8 speed), 50 MB of state.
    let p = RunParams {
        model: Model::Nasch { vmax: 5, p: 0.5 },
        length: 100_000_000,
        vehicles: 10_000_000,
        warmup: 5,
        steps: 10,
        sample_every: 5,
        seed: 8,
        stream: 0,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    };
    let r = run(&p).unwrap();
    assert_eq!(r.samples, 2);
    assert_eq!(r.gap.total(), 2 * 10_000_000);
    assert_eq!(sites_covered(&r), 2 * 100_000_000);
    assert_eq!(r.jam.total() as u128, r.jammed);
}

#[test]
fn ten_to_the_ten_car_updates_keep_exact_counts() {
    // L = 10^6, N = 5·10^5, 2·10^4 steps: 10^10 car-updates, 10^9 gap observations.
    let p = RunParams {
        model: Model::Nasch { vmax: 1, p: 0.5 },
        length: 1_000_000,
        vehicles: 500_000,
        warmup: 0,
        steps: 20_000,
        sample_every: 10,
        seed: 10,
        stream: 0,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    };
    assert_eq!(p.car_updates(), 10_000_000_000);
    let r = run(&p).unwrap();
    assert_eq!(r.samples, 2_000);
    assert_eq!(r.gap.total(), 1_000_000_000);
    assert_eq!(sites_covered(&r), 2_000 * 1_000_000);
    assert_eq!(r.jam.total() as u128, r.jammed);
    // Flux near J = (1 − sqrt(1 − 4qc(1−c)))/2 = 0.146447 (relaxation from a random start and
    // one replica: a loose bound; the precise comparison is in nasch-theory's tests).
    assert!((r.flux() - 0.146_446_6).abs() < 2e-3, "{}", r.flux());
}
