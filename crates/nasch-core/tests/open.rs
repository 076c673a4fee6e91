//! The open road (`nasch_core::open`): the fast engine in lockstep with the site-oriented
//! reference, whole runs' invariants, and bad parameters.

use nasch_core::open::{OpenBoundary, OpenRoad};
use nasch_core::reference::ReferenceRoad;
use nasch_core::{run, unit_rng, Boundary, BrakeMasks, Initial, Model, RunParams, SlowStart};

fn lockstep(vmax: u32, p: f64, p0: f64, alpha: f64, beta: f64, length: u64, steps: u64) {
    let slow = SlowStart::new(p, p0);
    let (exit, entry) = (BrakeMasks::new(beta), BrakeMasks::new(alpha));
    let mut fast = OpenRoad::new(length, vmax);
    let mut slow_road = ReferenceRoad::new(length as usize);
    let (mut a, mut b) = (unit_rng(5, 1), unit_rng(5, 1));
    let mut max_n = 0;
    for t in 0..steps {
        let mut moved = 0u64;
        let left_fast = fast.step(&slow, &exit, &entry, &mut a, |x, y| moved += y - x);
        let left_ref = slow_road.step(vmax, &slow, &exit, &entry, &mut b);
        let got: Vec<(u64, u8)> = fast
            .positions()
            .iter()
            .zip(fast.speeds())
            .map(|(&x, &v)| (x as u64, v))
            .collect();
        let at = format!("vmax {vmax} p {p} p0 {p0} alpha {alpha} beta {beta} L {length} t {t}");
        assert_eq!(got, slow_road.vehicles(), "{at}");
        assert_eq!(left_fast, left_ref, "{at}");
        max_n = max_n.max(got.len());
        // The words drawn are the same: the two generators are in the same place.
        assert_eq!(a.get_word_pos(), b.get_word_pos(), "{at}");
    }
    assert!(max_n > 0);
}

#[test]
fn the_fast_open_road_follows_the_reference_step_by_step() {
    for vmax in [1, 2, 3, 5] {
        for (p, p0) in [(0.25, 0.25), (0.5, 0.5), (0.1, 0.6), (0.6, 0.2), (0.0, 0.0)] {
            for (alpha, beta) in [(0.2, 0.8), (0.8, 0.3), (1.0, 1.0), (0.6, 0.6), (0.9, 0.05)] {
                // 150 sites hold more than 64 vehicles when the road is jammed: several
                // brake words per step.
                lockstep(vmax, p, p0, alpha, beta, 150, 3000);
            }
        }
    }
    lockstep(1, 0.3, 0.3, 0.7, 0.7, 2, 2000);
    lockstep(7, 0.2, 0.7, 0.9, 0.9, 12_000, 300);
}

fn params(vmax: u32, alpha: f64, beta: f64, p: f64, length: u64) -> RunParams {
    let (first_site, sites) = OpenBoundary::middle_half(length);
    RunParams {
        model: Model::Nasch { vmax, p },
        length,
        vehicles: 0,
        warmup: 2000,
        steps: 20_000,
        sample_every: 5,
        seed: 9,
        stream: 3,
        detectors: Some(10),
        initial: Initial::Random,
        boundary: Boundary::Open(OpenBoundary {
            alpha,
            beta,
            first_site,
            sites,
        }),
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

#[test]
fn an_open_run_counts_what_it_sees() {
    let r = run(&params(5, 0.6, 0.7, 0.3, 400)).unwrap();
    let o = r.open.as_ref().unwrap();
    assert_eq!(r.samples, 4000);
    assert_eq!(o.occupied.len(), 400);
    // The window's vehicles are the gap, speed and jammed counts' population.
    assert_eq!(r.speed.total() as u128, o.window_vehicles);
    assert!(r.gap.total() as u128 <= o.window_vehicles);
    let window: u64 = o.occupied[100..300].iter().sum();
    assert_eq!(window as u128, o.window_vehicles);
    assert!(r.flux() > 0.1 && r.flux() < 0.6, "{}", r.flux());
    assert!(r.time_headway.total() > 0);
    // The same parameters give the same integers.
    assert_eq!(run(&params(5, 0.6, 0.7, 0.3, 400)).unwrap(), r);
}

#[test]
fn a_deterministic_road_carries_one_vehicle_every_other_step() {
    // alpha = beta = 1, p = 0, vmax = 1: a vehicle enters whenever site 1 is empty, which it
    // is every other step; the road fills with alternate vehicles and empty sites.
    let r = run(&RunParams {
        sample_every: 1,
        ..params(1, 1.0, 1.0, 0.0, 20)
    })
    .unwrap();
    let o = r.open.unwrap();
    assert_eq!(o.current(), 0.5);
    assert!(o.occupied.iter().all(|&k| 2 * k == r.samples));
}

#[test]
fn no_entry_no_traffic_and_a_closed_exit_fills_the_road() {
    let params = |vmax, alpha, beta, p, length| RunParams {
        detectors: None,
        ..params(vmax, alpha, beta, p, length)
    };
    let r = run(&params(2, 0.0, 0.5, 0.3, 50)).unwrap();
    let o = r.open.unwrap();
    assert_eq!((o.exits, o.occupied.iter().sum::<u64>()), (0, 0));
    let full = run(&params(3, 0.5, 0.0, 0.3, 50)).unwrap();
    let o = full.open.as_ref().unwrap();
    assert!(o.occupied.iter().all(|&k| k == full.samples));
    assert_eq!(o.exits, 0);
    assert_eq!(full.jammed_fraction(), 1.0);
}

#[test]
fn bad_open_parameters_are_errors_not_panics() {
    let field = |q: RunParams| run(&q).unwrap_err().field;
    let with = |b: OpenBoundary| RunParams {
        boundary: Boundary::Open(b),
        ..params(2, 0.5, 0.5, 0.5, 100)
    };
    let ok = OpenBoundary {
        alpha: 0.5,
        beta: 0.5,
        first_site: 1,
        sites: 100,
    };
    assert_eq!(field(with(OpenBoundary { alpha: 1.5, ..ok })), "alpha");
    assert_eq!(field(with(OpenBoundary { beta: -0.1, ..ok })), "beta");
    assert_eq!(
        field(with(OpenBoundary {
            alpha: f64::NAN,
            ..ok
        })),
        "alpha"
    );
    assert_eq!(
        field(with(OpenBoundary {
            first_site: 0,
            ..ok
        })),
        "window"
    );
    assert_eq!(
        field(with(OpenBoundary {
            first_site: 2,
            ..ok
        })),
        "window"
    );
    assert_eq!(field(with(OpenBoundary { sites: 0, ..ok })), "window");
    assert_eq!(
        field(RunParams {
            detectors: Some(3),
            ..with(ok)
        }),
        "detectors"
    );
    assert_eq!(
        field(RunParams {
            model: Model::Asep,
            ..with(ok)
        }),
        "boundary"
    );
    assert_eq!(
        field(RunParams {
            vehicles: 10,
            ..with(ok)
        }),
        "vehicles"
    );
    assert_eq!(
        field(RunParams {
            length: 1,
            ..with(ok)
        }),
        "length"
    );
    assert_eq!(
        field(RunParams {
            model: Model::Vdr {
                vmax: 2,
                p: 0.2,
                p0: 2.0
            },
            ..with(ok)
        }),
        "p0"
    );
}
