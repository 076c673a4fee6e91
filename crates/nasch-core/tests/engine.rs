//! The engine against its reference implementation, its invariants, and exact results.

use nasch_core::baseline;
use nasch_core::reference::{self, ReferenceRing};
use nasch_core::{run, run_on, unit_rng, BrakeMasks, Initial, Isa, Model, Ring, RunParams};

fn params(vmax: u32, p: f64, length: u64, vehicles: u64) -> RunParams {
    RunParams {
        model: Model::Nasch { vmax, p },
        length,
        vehicles,
        warmup: 50,
        steps: 200,
        sample_every: 3,
        seed: 42,
        stream: 0,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

/// Runs fast and reference engines side by side from the same state and stream and checks,
/// after every step, identical trajectories and the model's invariants.
fn lockstep(vmax: u32, p: f64, length: u64, vehicles: u64, steps: usize, seed: u64) {
    for isa in Isa::available() {
        lockstep_on(isa, vmax, p, length, vehicles, steps, seed);
    }
}

fn lockstep_on(isa: Isa, vmax: u32, p: f64, length: u64, vehicles: u64, steps: usize, seed: u64) {
    let mut rng = unit_rng(seed, 9);
    let mut ring = Ring::random(length, vehicles, &mut rng);
    let mut reference = ReferenceRing::from_ring(&ring);
    let mut ref_rng = rng.clone();
    let brake = BrakeMasks::new(p);
    for t in 0..steps {
        let before = ring.gaps().to_vec();
        let positions_before = reference.positions().to_vec();
        ring.step_nasch_on(isa, vmax as u8, &brake, &mut rng, &mut Vec::new());
        reference.step(vmax, &brake, &mut ref_rng);
        assert_eq!(
            ring,
            reference.to_ring(),
            "{isa:?}: trajectories differ at step {t}"
        );
        // Conservation and exclusion: N gaps whose sites add up to the ring.
        let sites: u64 = ring.gaps().iter().map(|&g| g as u64 + 1).sum();
        assert_eq!(sites, length, "step {t}");
        assert_eq!(ring.vehicles() as u64, vehicles);
        for (i, (&v, &g)) in ring.speeds().iter().zip(&before).enumerate() {
            assert!(v as u32 <= vmax, "speed {v} > vmax at step {t}");
            assert!(
                v as u32 <= g,
                "vehicle {i}: speed {v} > gap {g} before the move, step {t}"
            );
        }
        // Cyclic order: nobody overtakes, so each vehicle moves less than its old gap + 1 and
        // the positions relative to vehicle 0 stay increasing.
        let l = length;
        for (i, (&x0, &x1)) in positions_before
            .iter()
            .zip(reference.positions())
            .enumerate()
        {
            let moved = (x1 + l - x0) % l;
            assert_eq!(moved, ring.speeds()[i] as u64);
        }
        let rel: Vec<u64> = reference
            .positions()
            .iter()
            .map(|&x| (x + l - reference.positions()[0]) % l)
            .collect();
        assert!(
            rel.windows(2).all(|w| w[0] < w[1]),
            "order broken at step {t}"
        );
    }
}

#[test]
fn fast_engine_follows_reference_trajectory() {
    for (i, &(vmax, p, l, n)) in [
        (5, 0.5, 200, 20),
        (5, 0.5, 200, 90),
        (3, 0.25, 150, 40),
        (2, 0.9, 100, 7),
        (1, 0.5, 64, 32),
        (1, 0.3, 300, 299),
        (8, 0.1, 1000, 130),
        (255, 0.5, 700, 3),
    ]
    .iter()
    .enumerate()
    {
        lockstep(vmax, p, l, n, 300, i as u64);
    }
}

/// Rings of several blocks of 64 vehicles, whole and partial, with gaps beyond 255 (saturated
/// to a byte in the vector kernels), on every kernel the CPU has.
#[test]
fn every_kernel_follows_reference_on_many_blocks() {
    for (i, &(vmax, p, l, n)) in [
        (5, 0.5, 5000, 500),
        (5, 0.3, 2000, 1000),
        (1, 0.5, 1024, 512),
        (2, 0.9, 3000, 193),
        (3, 0.7, 900, 64),
        (4, 0.6, 900, 128),
        (4, 0.6, 900, 127),
        (4, 0.6, 900, 129),
        (255, 0.1, 100_000, 200),
        (200, 0.5, 40_000, 130),
        (5, 0.3, 40_000, 4_500),
        (2, 0.9, 10_000, 5_000),
    ]
    .iter()
    .enumerate()
    {
        lockstep(vmax, p, l, n, 200, 100 + i as u64);
    }
}

/// On every kernel, with a ring short of and a ring past 64 brake words per step (from there on,
/// at non-dyadic `p`, the next step's masks are decided inside the update), and equal to the
/// reference run.
#[test]
fn whole_run_is_the_same_on_every_kernel() {
    for (vmax, prob, l, n, steps) in [(5, 0.3, 20_000, 2_100, 500), (2, 0.9, 60_000, 9_001, 40)] {
        let mut p = params(vmax, prob, l, n);
        p.steps = steps;
        let best = run(&p).unwrap();
        for isa in Isa::available() {
            assert_eq!(run_on(&p, isa, &mut |_| {}).unwrap(), best, "{isa:?}");
        }
        assert_eq!(reference::run(&p).unwrap(), best);
    }
}

#[test]
fn edge_cases_keep_invariants() {
    for &(vmax, p, l, n) in &[
        (5, 0.5, 50, 1),
        (5, 0.5, 50, 50),
        (5, 0.5, 50, 49),
        (4, 0.0, 50, 10),
        (4, 1.0, 50, 10),
        (1, 0.5, 1, 1),
        (1, 0.0, 2, 1),
    ] {
        lockstep(vmax, p, l, n, 100, 3);
    }
}

#[test]
fn whole_run_equals_reference_run() {
    for p in [
        params(5, 0.5, 300, 40),
        params(1, 0.3, 100, 50),
        params(2, 0.9, 97, 9),
    ] {
        assert_eq!(run(&p).unwrap(), reference::run(&p).unwrap());
    }
}

/// The scalar engine kept as the bench's baseline gives the same run, bit for bit: over
/// dyadic and non-dyadic `p`, rings with fewer and more vehicles than gap values (both ways of
/// counting gaps), gaps beyond the histogram's dense range, and every vehicle count modulo 64.
#[test]
fn whole_run_equals_baseline_run() {
    let mut cases = vec![
        params(5, 0.5, 300, 40),
        params(1, 0.3, 100, 50),
        params(2, 0.9, 97, 9),
        params(5, 0.5, 20_000, 2_000),
        params(5, 0.3, 20_000, 1_999),
        params(1, 0.5, 10_000, 5_000),
        params(3, 0.1, 9_000, 8_100),
        params(255, 0.25, 300_000, 3),
        params(2, 0.75, 200_000, 130),
        // From 64 brake words per step on, the words come from the vectorised keystream.
        params(5, 0.3, 100_000, 10_000),
        params(2, 0.9, 60_000, 30_001),
        params(1, 0.5, 20_000, 10_000),
        params(3, 0.123456789, 50_000, 4_096),
    ];
    for n in 60..=70 {
        cases.push(params(4, 0.6, 3 * n + 17, n));
    }
    for (i, mut p) in cases.into_iter().enumerate() {
        p.stream = i as u64;
        assert_eq!(run(&p).unwrap(), baseline::run(&p).unwrap(), "{p:?}");
    }
}

#[test]
fn deterministic_flow_after_relaxation_p0() {
    // p = 0: every initial state relaxes to J = min(vmax·c, 1 − c) exactly.
    for &(vmax, l, n) in &[
        (5u32, 1000u64, 100u64),
        (5, 1000, 500),
        (3, 600, 60),
        (1, 500, 100),
        (2, 999, 700),
    ] {
        let mut p = params(vmax, 0.0, l, n);
        p.warmup = 5 * l;
        p.steps = 1000;
        p.sample_every = 1;
        let r = run(&p).unwrap();
        let c = n as f64 / l as f64;
        let expect = (vmax as f64 * c).min(1.0 - c);
        assert!(
            (r.flux() - expect).abs() < 1e-12,
            "vmax {vmax} c {c}: {} vs {expect}",
            r.flux()
        );
    }
}

#[test]
fn full_ring_never_moves() {
    let r = run(&params(5, 0.5, 40, 40)).unwrap();
    assert_eq!(r.flux(), 0.0);
    assert_eq!(r.jammed_fraction(), 1.0);
    assert_eq!(r.gap.count(0), r.gap.total());
    assert_eq!(r.jam.count(0), r.jam.total());
    assert_eq!(r.jam.total(), 40 * r.samples);
}

#[test]
fn certain_braking_freezes_the_initial_state() {
    // p = 1: speed 1 after step 1, 0 after step 3; nobody moves, every vehicle is jammed and the
    // distance to the next jammed vehicle is its gap.
    let r = run(&params(3, 1.0, 200, 37)).unwrap();
    assert_eq!(r.flux(), 0.0);
    assert_eq!(r.jammed_fraction(), 1.0);
    assert_eq!(r.gap, r.jam);
}

#[test]
fn lone_vehicle_sees_whole_ring() {
    // N = 1: the gap is always L − 1, and when it brakes to 0 its jam distance is L − 1 too.
    let r = run(&params(1, 0.5, 77, 1)).unwrap();
    assert_eq!(r.gap.count(76), r.samples);
    assert!(r.jam.total() > 0);
    assert_eq!(r.jam.count(76), r.jam.total());
    // Speed 1 with probability 1 − p in every step after the first.
    assert!((r.jammed_fraction() - 0.5).abs() < 5.0 * (0.25 / r.samples as f64).sqrt());
}

#[test]
fn one_hole_moves_backwards() {
    // N = L − 1 with p = 0: exactly one vehicle moves per step.
    let mut p = params(5, 0.0, 30, 29);
    p.sample_every = 1;
    let r = run(&p).unwrap();
    assert_eq!(r.displacement, r.samples as u128);
    assert_eq!(r.gap.count(1), r.samples);
}

#[test]
fn same_seed_same_result_other_seed_other_result() {
    let p = params(5, 0.5, 2000, 300);
    assert_eq!(run(&p).unwrap(), run(&p).unwrap());
    let mut q = p.clone();
    q.seed += 1;
    assert_ne!(run(&p).unwrap().gap, run(&q).unwrap().gap);
    let mut s = p.clone();
    s.stream += 1;
    assert_ne!(run(&p).unwrap().gap, run(&s).unwrap().gap);
}

#[test]
fn results_do_not_depend_on_thread_count() {
    use rayon::prelude::*;
    let units: Vec<RunParams> = (0..6)
        .map(|s| RunParams {
            stream: s,
            detectors: None,
            initial: Initial::Random,
            boundary: nasch_core::Boundary::Ring,
            ..params(3, 0.5, 3000, 400)
        })
        .collect();
    let in_pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                units
                    .par_iter()
                    .map(|p| run(p).unwrap())
                    .collect::<Vec<_>>()
            })
    };
    assert_eq!(in_pool(1), in_pool(2));
}

/// An edit that makes good parameters bad.
type Edit = fn(&mut RunParams);

/// Parameters a user can get wrong, each an edit of good ones, and the field its error names.
const BAD_PARAMS: [(Edit, &str); 12] = [
    (|q| q.length = 0, "length"),
    (|q| q.length = 1 << 40, "length"),
    (|q| q.vehicles = 0, "vehicles"),
    (|q| q.vehicles = 101, "vehicles"),
    (|q| q.model = Model::Nasch { vmax: 0, p: 0.5 }, "vmax"),
    (|q| q.model = Model::Nasch { vmax: 256, p: 0.5 }, "vmax"),
    (
        |q| {
            q.model = Model::Nasch {
                vmax: 2,
                p: f64::NAN,
            }
        },
        "p",
    ),
    (|q| q.model = Model::Nasch { vmax: 2, p: -0.1 }, "p"),
    (|q| q.model = Model::Nasch { vmax: 2, p: 1.5 }, "p"),
    (|q| q.sample_every = 0, "sample_every"),
    (|q| q.steps = 0, "steps"),
    (|q| q.warmup = u64::MAX, "warmup"),
];

#[test]
fn invalid_parameters_are_errors_not_panics() {
    for (edit, field) in BAD_PARAMS {
        let mut p = params(5, 0.5, 100, 10);
        edit(&mut p);
        let e = run(&p).unwrap_err();
        assert_eq!(e.field, field, "{e}");
    }
}

#[test]
fn asep_conserves_vehicles_and_order() {
    let mut rng = unit_rng(5, 5);
    let mut ring = Ring::random(500, 120, &mut rng);
    for _ in 0..200 {
        let hops = ring.step_asep(&mut rng);
        assert!(hops <= 120);
        let sites: u64 = ring.gaps().iter().map(|&g| g as u64 + 1).sum();
        assert_eq!(sites, 500);
        for (&v, &g) in ring.speeds().iter().zip(ring.gaps()) {
            assert_eq!(v, (g > 0) as u8);
        }
    }
}

#[test]
fn jam_distances_of_a_hand_made_ring() {
    // Sites 0..10, vehicles at 0, 1, 5 with p = 1: all jammed after one step, distances = gaps.
    let mut ring = Ring::from_positions(10, &[0, 1, 5]);
    assert_eq!(ring.gaps(), &[0, 3, 4]);
    let mut rng = unit_rng(0, 0);
    ring.step_nasch(2, &BrakeMasks::new(1.0), &mut rng, &mut Vec::new());
    assert_eq!(ring.speeds(), &[0, 0, 0]);
    let p = RunParams {
        model: Model::Nasch { vmax: 1, p: 1.0 },
        length: 10,
        vehicles: 1,
        warmup: 0,
        steps: 1,
        sample_every: 1,
        seed: 0,
        stream: 0,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    };
    // A lone jammed vehicle: distance L − 1 = 9.
    let r = run(&p).unwrap();
    assert_eq!(r.jam.count(9), 1);
}

#[test]
fn speed_histogram_counts_every_vehicle_and_sums_to_the_displacement() {
    for p in [
        params(5, 0.5, 300, 40),
        params(1, 0.3, 100, 50),
        params(3, 0.0, 200, 150),
    ] {
        let r = run(&p).unwrap();
        assert_eq!(r.speed.total(), r.samples * p.vehicles);
        let moved: u128 = r.speed.iter().map(|(v, n)| v as u128 * n as u128).sum();
        assert_eq!(
            moved, r.displacement,
            "the NaSch displacement is the sum of the speeds"
        );
        assert_eq!(r.speed.count(0) as u128, r.jammed, "speed 0 is jammed");
        assert!(r.speed.iter().all(|(v, _)| v <= p.model.vmax() as u64));
    }
}

#[test]
fn a_run_can_be_stopped_and_an_unstopped_one_is_the_same_run() {
    let params = RunParams {
        warmup: 500,
        steps: 5000,
        sample_every: 10,
        seed: 4,
        stream: 1,
        ..params(5, 0.5, 2000, 200)
    };
    let whole = nasch_core::run(&params).unwrap();
    let mut told = 0;
    let same = nasch_core::run_until(&params, &mut |n| {
        told += n;
        true
    })
    .unwrap();
    assert_eq!(same, Some(whole));
    assert_eq!(told, 5500);
    // Stopped at the first report: no result, and no more steps run after it.
    let mut calls = 0;
    let stopped = nasch_core::run_until(&params, &mut |_| {
        calls += 1;
        false
    })
    .unwrap();
    assert_eq!((stopped, calls), (None, 1));
    let open = RunParams {
        vehicles: 0,
        boundary: nasch_core::Boundary::Open(nasch_core::open::OpenBoundary {
            alpha: 0.5,
            beta: 0.5,
            first_site: 1,
            sites: 2000,
        }),
        ..params
    };
    assert_eq!(nasch_core::run_until(&open, &mut |_| false).unwrap(), None);
}
