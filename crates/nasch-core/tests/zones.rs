//! Roads with zones ([`Zone`]): every kernel in lockstep with the site-by-site reference, a
//! zone with the road's own values gives the homogeneous road's run to the byte, and bad zones
//! are errors.

use nasch_core::open::{OpenBoundary, OpenRoad};
use nasch_core::reference::ReferenceRoad;
use nasch_core::{
    reference, run, run_on, unit_rng, Boundary, BrakeMasks, Initial, Isa, Model, RunParams,
    SlowStart, Zone,
};

fn params(model: Model, length: u64, vehicles: u64, zones: Vec<Zone>) -> RunParams {
    RunParams {
        model,
        length,
        vehicles,
        warmup: 150,
        steps: 200,
        sample_every: 1,
        seed: 36,
        stream: 2,
        detectors: Some(4),
        initial: Initial::Random,
        boundary: Boundary::Ring,
        zones,
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

fn zone(first_site: u64, sites: u64, p: Option<f64>, vmax: Option<u32>) -> Zone {
    Zone {
        first_site,
        sites,
        p,
        vmax,
    }
}

/// Slippery, speed-limited and both, at the start, in the middle and at the end of the ring.
fn zones(length: u64) -> Vec<Zone> {
    vec![
        zone(length / 2, length / 5, Some(0.8), None),
        zone(1, length / 10, None, Some(2)),
        zone(length - length / 8 + 1, length / 8, Some(0.1), Some(3)),
    ]
}

#[test]
fn every_kernel_follows_the_reference_on_a_road_with_zones() {
    let models = [
        Model::Nasch { vmax: 5, p: 0.5 },
        Model::Nasch { vmax: 5, p: 0.3 },
        Model::Vdr {
            vmax: 5,
            p: 0.25,
            p0: 0.6,
        },
        Model::Vdr {
            vmax: 3,
            p: 0.5,
            p0: 0.1,
        },
    ];
    // Fewer vehicles than one brake word, a few words, enough for the ring's bulk draws, and
    // enough for the zones' own (a zone over 64 blocks and more).
    for (length, vehicles) in [(100, 30), (1000, 250), (24_000, 6000), (100_000, 25_000)] {
        for model in models {
            let p = params(model, length, vehicles, zones(length));
            let expect = reference::run(&p).unwrap();
            for isa in Isa::available() {
                let got = run_on(&p, isa, &mut |_| {}).unwrap();
                assert_eq!(got, expect, "{model:?}, L = {length}, {isa:?}");
            }
        }
    }
}

#[test]
fn a_zone_that_changes_nothing_is_the_homogeneous_road_to_the_byte() {
    for model in [
        Model::Nasch { vmax: 5, p: 0.3 },
        Model::Vdr {
            vmax: 4,
            p: 0.25,
            p0: 0.5,
        },
    ] {
        let plain = run(&params(model, 3000, 900, vec![])).unwrap();
        let same = vec![
            zone(10, 500, model.p(), Some(model.vmax())),
            zone(1000, 100, None, None),
        ];
        assert_eq!(run(&params(model, 3000, 900, same)).unwrap(), plain);
        // And a zone that does change something changes the run (the test can fail).
        let slippery = vec![zone(10, 500, Some(0.9), None)];
        assert_ne!(run(&params(model, 3000, 900, slippery)).unwrap(), plain);
    }
}

#[test]
fn a_speed_limit_holds_inside_its_zone() {
    // One zone covering the whole ring at vmax 2: the road is a vmax = 2 road, word for word.
    let model = Model::Nasch { vmax: 5, p: 0.5 };
    let limited = run(&params(
        model,
        2000,
        300,
        vec![zone(1, 2000, None, Some(2))],
    ))
    .unwrap();
    let slow = params(Model::Nasch { vmax: 2, p: 0.5 }, 2000, 300, vec![]);
    let expect = run(&slow).unwrap();
    assert_eq!(limited.speed, expect.speed);
    assert_eq!(limited.gap, expect.gap);
}

#[test]
fn bad_zones_are_errors_naming_the_zone() {
    let model = Model::Nasch { vmax: 5, p: 0.5 };
    let cases = [
        (vec![zone(0, 10, Some(0.5), None)], "zone 1 (first_site 0"),
        (vec![zone(95, 10, Some(0.5), None)], "within sites 1..=100"),
        (vec![zone(5, 0, Some(0.5), None)], "at least 1 site"),
        (
            vec![zone(5, 10, Some(1.5), None)],
            "p must be in [0, 1], got 1.5",
        ),
        (
            vec![zone(5, 10, None, Some(6))],
            "vmax must be between 1 and the road's vmax 5",
        ),
        (vec![zone(5, 10, None, Some(0))], "got 0"),
        (
            vec![zone(50, 10, Some(0.5), None), zone(5, 46, None, Some(2))],
            "zones 2 (sites 5..=50) and 1 (sites 50..=59) overlap",
        ),
    ];
    for (zones, want) in cases {
        let e = run(&params(model, 100, 10, zones)).unwrap_err();
        assert_eq!(e.field, "zone");
        assert!(e.message.contains(want), "{}", e.message);
    }
    let asep = run(&params(
        Model::Asep,
        100,
        10,
        vec![zone(5, 10, Some(0.5), None)],
    ));
    assert!(asep.unwrap_err().message.contains("not the ASEP"));
}

/// The open road with zones, step by step against the site-by-site reference: positions,
/// speeds, exits and the random words used.
#[test]
fn the_open_road_with_zones_follows_the_reference() {
    let length = 300u64;
    let zones = vec![
        zone(40, 60, Some(0.8), None),
        zone(150, 50, None, Some(2)),
        zone(250, 51, Some(0.05), Some(3)),
    ];
    for (vmax, p, p0) in [
        (5, 0.25, 0.25),
        (5, 0.3, 0.6),
        (3, 0.5, 0.1),
        (1, 0.25, 0.25),
    ] {
        for (alpha, beta) in [(0.9, 0.9), (0.3, 0.8), (0.9, 0.2)] {
            let slow = SlowStart::new(p, p0);
            let (exit, entry) = (BrakeMasks::new(beta), BrakeMasks::new(alpha));
            let mut fast = OpenRoad::new(length, vmax).with_zones(&zones, p);
            let mut slow_road = ReferenceRoad::new(length as usize).with_zones(&zones, p);
            let (mut a, mut b) = (unit_rng(7, 3), unit_rng(7, 3));
            for t in 0..2000 {
                let left_fast = fast.step(&slow, &exit, &entry, &mut a, |_, _| {});
                let left_ref = slow_road.step(vmax, &slow, &exit, &entry, &mut b);
                let got: Vec<(u64, u8)> = fast
                    .positions()
                    .iter()
                    .zip(fast.speeds())
                    .map(|(&x, &v)| (x as u64, v))
                    .collect();
                let at = format!("vmax {vmax} p {p} p0 {p0} alpha {alpha} beta {beta} t {t}");
                assert_eq!(got, slow_road.vehicles(), "{at}");
                assert_eq!(left_fast, left_ref, "{at}");
                assert_eq!(a.get_word_pos(), b.get_word_pos(), "{at}");
            }
        }
    }
}

/// On an open road too, a zone of the road's own values changes no number, and a slippery
/// one does.
#[test]
fn an_open_road_zone_of_the_road_s_values_changes_nothing() {
    let model = Model::Nasch { vmax: 5, p: 0.25 };
    let open = |zones| RunParams {
        vehicles: 0,
        detectors: None,
        boundary: Boundary::Open(OpenBoundary {
            alpha: 0.8,
            beta: 0.8,
            first_site: 101,
            sites: 200,
        }),
        ..params(model, 400, 0, zones)
    };
    let plain = run(&open(vec![])).unwrap();
    assert_eq!(
        run(&open(vec![zone(50, 100, Some(0.25), Some(5))])).unwrap(),
        plain
    );
    assert_ne!(
        run(&open(vec![zone(50, 100, Some(0.9), None)])).unwrap(),
        plain
    );
}
