//! The slow-to-start (VDR) model and the initial states: every kernel in lockstep with the
//! reference, `p0 = p` word for word NaSch, the brake probabilities at rest and in motion, and
//! the homogeneous and megajam starts.

use nasch_core::reference::{self, ReferenceRing};
use nasch_core::{run, run_on, unit_rng, Initial, Isa, Model, Ring, RunParams, SlowStart};

fn params(model: Model, length: u64, vehicles: u64, initial: Initial) -> RunParams {
    RunParams {
        model,
        length,
        vehicles,
        warmup: 40,
        steps: 150,
        sample_every: 3,
        seed: 7,
        stream: 2,
        detectors: None,
        initial,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

fn start(initial: Initial, length: u64, vehicles: u64, vmax: u8, seed: u64) -> Ring {
    match initial {
        Initial::Random => Ring::random(length, vehicles, &mut unit_rng(seed, 1)),
        Initial::Homogeneous => Ring::homogeneous(length, vehicles, vmax),
        Initial::Megajam => Ring::megajam(length, vehicles),
    }
}

/// The fast engine's VDR step and the reference's, side by side from the same state and stream.
#[allow(clippy::too_many_arguments)]
fn lockstep(isa: Isa, vmax: u32, p: f64, p0: f64, length: u64, vehicles: u64, initial: Initial) {
    let slow = SlowStart::new(p, p0);
    let mut ring = start(initial, length, vehicles, vmax as u8, 11);
    let mut reference = ReferenceRing::from_ring(&ring);
    let (mut rng, mut ref_rng) = (unit_rng(3, 4), unit_rng(3, 4));
    let mut masks = Default::default();
    for t in 0..120 {
        ring.step_vdr_on(isa, vmax as u8, &slow, &mut rng, &mut masks);
        reference.step_vdr(vmax, &slow, &mut ref_rng);
        assert_eq!(
            ring,
            reference.to_ring(),
            "{isa:?}, vmax {vmax}, p {p}, p0 {p0}, L {length}, N {vehicles}, {initial:?}: \
             trajectories differ at step {t}"
        );
        let sites: u64 = ring.gaps().iter().map(|&g| g as u64 + 1).sum();
        assert_eq!(sites, length);
    }
    // Both drew the same words.
    use rand::RngCore;
    assert_eq!(rng.next_u64(), ref_rng.next_u64());
}

#[test]
fn every_kernel_follows_the_reference() {
    let cases = [
        (5, 1.0 / 64.0, 0.75),
        (5, 0.01, 0.5),
        (3, 0.5, 0.75),
        (2, 0.3, 0.1),
        (5, 0.5, 0.0),
        (1, 0.2, 1.0),
        (4, 0.0, 0.6),
        (2, 1.0, 0.4),
        (5, 0.3, 0.3),
    ];
    let rings = [
        (100, 37),
        (1000, 150),
        (9000, 4100),
        (64 * 70, 64 * 21),
        (50, 50),
    ];
    for isa in Isa::available() {
        for &(vmax, p, p0) in &cases {
            for &(l, n) in &rings {
                for initial in [Initial::Random, Initial::Homogeneous, Initial::Megajam] {
                    lockstep(isa, vmax, p, p0, l, n, initial);
                }
            }
        }
    }
}

#[test]
fn whole_runs_equal_the_reference_on_every_kernel() {
    for (vmax, p, p0) in [(5, 0.015625, 0.75), (3, 0.4, 0.05)] {
        for initial in [Initial::Random, Initial::Megajam, Initial::Homogeneous] {
            // Under and over the 64 blocks from which words come from the keystream.
            for (l, n) in [(3000, 450), (30_000, 6000)] {
                let q = params(Model::Vdr { vmax, p, p0 }, l, n, initial);
                let expected = reference::run(&q).unwrap();
                for isa in Isa::available() {
                    assert_eq!(run_on(&q, isa, &mut |_| {}).unwrap(), expected, "{isa:?}");
                }
            }
        }
    }
}

#[test]
fn p0_equal_to_p_is_nasch_word_for_word() {
    // Dyadic (short draw) and non-dyadic (long draw, masks decided a step ahead) p; rings
    // under and over the keystream's threshold of 64 blocks.
    for p in [0.5, 0.75, 0.3, 0.01, 0.0, 1.0] {
        for (l, n) in [(500, 60), (100_000, 10_000)] {
            for initial in [Initial::Random, Initial::Homogeneous, Initial::Megajam] {
                let nasch = params(Model::Nasch { vmax: 5, p }, l, n, initial);
                let vdr = RunParams {
                    model: Model::Vdr { vmax: 5, p, p0: p },
                    ..nasch.clone()
                };
                assert_eq!(run(&vdr).unwrap(), run(&nasch).unwrap(), "p = {p}, L = {l}");
            }
        }
    }
    assert!(SlowStart::new(0.3, 0.3).is_nasch());
    assert!(!SlowStart::new(0.3, 0.31).is_nasch());
}

#[test]
fn realised_probabilities() {
    for (p, p0) in [
        (1.0 / 64.0, 0.75),
        (0.01, 0.5),
        (0.3, 0.1),
        (0.5, 0.0),
        (0.2, 1.0),
    ] {
        let s = SlowStart::new(p, p0);
        assert_eq!(s.effective_p(), p);
        assert!((s.effective_p0() - p0).abs() < 1e-15, "p0 = {p0}");
    }
}

/// Counts, over many steps of a ring at moderate density, the vehicles that could move and
/// braked, apart for those at rest and those moving at the start of the step: the fractions are
/// `p0` and `p` within 5 binomial standard errors.
#[test]
fn vehicles_at_rest_brake_with_p0_the_others_with_p() {
    for isa in Isa::available() {
        for (p, p0) in [(0.1, 0.6), (0.5, 0.2), (0.01, 0.5)] {
            let (vmax, slow) = (3u8, SlowStart::new(p, p0));
            let mut ring = Ring::random(20_000, 4_000, &mut unit_rng(5, 5));
            let mut rng = unit_rng(5, 6);
            let mut masks = Default::default();
            // [at rest, moving] × [could move, braked].
            let mut counts = [[0u64; 2]; 2];
            for _ in 0..300 {
                let (gaps, speeds) = (ring.gaps().to_vec(), ring.speeds().to_vec());
                ring.step_vdr_on(isa, vmax, &slow, &mut rng, &mut masks);
                for i in 0..gaps.len() {
                    let w = (speeds[i] + 1).min(vmax).min(gaps[i].min(255) as u8);
                    if w == 0 {
                        continue;
                    }
                    let k = (speeds[i] != 0) as usize;
                    counts[k][0] += 1;
                    counts[k][1] += (ring.speeds()[i] == w - 1) as u64;
                }
            }
            for (k, q) in [(0, p0), (1, p)] {
                let [n, braked] = counts[k];
                let se = (q * (1.0 - q) / n as f64).sqrt();
                let frac = braked as f64 / n as f64;
                assert!(n > 10_000, "too few vehicles in class {k}: {n}");
                assert!(
                    (frac - q).abs() <= 5.0 * se,
                    "{isa:?}, p {p}, p0 {p0}: class {k} braked {frac}, expected {q} ± {se}"
                );
            }
        }
    }
}

#[test]
fn homogeneous_start_is_as_even_as_the_ring_allows() {
    for (l, n) in [
        (1000, 100),
        (1000, 333),
        (7, 7),
        (10, 1),
        (100_003, 9_999),
        (64, 63),
    ] {
        let r = Ring::homogeneous(l, n, 5);
        assert_eq!(r.vehicles() as u64, n);
        let sites: u64 = r.gaps().iter().map(|&g| g as u64 + 1).sum();
        assert_eq!(sites, l);
        let lo = *r.gaps().iter().min().unwrap();
        let hi = *r.gaps().iter().max().unwrap();
        assert!(hi - lo <= 1, "L {l}, N {n}: gaps {lo}..{hi}");
        assert_eq!(lo as u64, l / n - 1);
        assert!(r.speeds().iter().all(|&v| v == 5));
    }
}

#[test]
fn megajam_start_is_one_block_at_rest() {
    let r = Ring::megajam(1000, 150);
    assert!(r.gaps()[..149].iter().all(|&g| g == 0));
    assert_eq!(r.gaps()[149], 850);
    assert!(r.speeds().iter().all(|&v| v == 0));
}

#[test]
fn a_jam_whose_front_never_starts_never_moves() {
    // p0 = 1: a vehicle at rest always brakes back to 0, so the megajam is frozen.
    let q = params(
        Model::Vdr {
            vmax: 5,
            p: 0.2,
            p0: 1.0,
        },
        500,
        100,
        Initial::Megajam,
    );
    let r = run(&q).unwrap();
    assert_eq!(r.displacement, 0);
    assert_eq!(r.jammed_fraction(), 1.0);
}

#[test]
fn deterministic_starts_draw_no_words_for_the_start() {
    // p = 0 and p0 = 0: no random word at all; the homogeneous start at a density below
    // 1/(vmax + 1) moves at vmax from the first step.
    let q = params(
        Model::Vdr {
            vmax: 5,
            p: 0.0,
            p0: 0.0,
        },
        1200,
        100,
        Initial::Homogeneous,
    );
    let r = run(&q).unwrap();
    assert_eq!(r.mean_speed(), 5.0);
    let other_seed = RunParams { seed: 8, ..q };
    assert_eq!(run(&other_seed).unwrap(), r);
}

#[test]
fn a_bad_p0_is_an_error_not_a_panic() {
    for p0 in [-0.1, 1.5, f64::NAN] {
        let q = params(
            Model::Vdr {
                vmax: 5,
                p: 0.1,
                p0,
            },
            100,
            10,
            Initial::Random,
        );
        let e = run(&q).unwrap_err();
        assert_eq!(e.field, "p0");
        assert!(e.message.contains("[0, 1]"), "{}", e.message);
    }
}
