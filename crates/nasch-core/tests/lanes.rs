//! Roads of several lanes ([`Lanes`]): every kernel in lockstep with the site-by-site
//! reference, lanes without lane changes are single-lane rings to the byte, no two vehicles
//! ever share a site, and bad lane parameters are errors.

use nasch_core::reference::ReferenceLanes;
use nasch_core::road::trace;
use nasch_core::{
    lane_rng, run, vehicles_in_lane, AheadRule, BrakeMasks, Initial, Isa, LaneChange, LaneRule,
    Lanes, Model, Ring, RunParams, SlowVehicles,
};

fn params(model: Model, length: u64, vehicles: u64, lanes: Lanes) -> RunParams {
    RunParams {
        model,
        length,
        vehicles,
        warmup: 100,
        steps: 200,
        sample_every: 1,
        seed: 37,
        stream: 3,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: vec![],
        observe: Default::default(),
        lanes,
        slow_vehicles: None,
    }
}

fn lanes(
    count: u32,
    p_change: f64,
    rule: LaneRule,
    ahead: AheadRule,
    look_back: Option<u32>,
) -> Lanes {
    Lanes {
        count,
        change: LaneChange {
            p_change,
            rule,
            ahead,
            look_back,
            pass_on_right: true,
        },
    }
}

/// Each lane of the engine equals the reference's lane after every step.
fn lockstep(p: &RunParams, steps: u64) {
    for isa in Isa::available() {
        let mut reference = ReferenceLanes::new(p).unwrap();
        let mut t = 0;
        trace(p, isa, steps, &mut |road: &[Ring], kinds: &[Vec<u8>]| {
            reference.step();
            t += 1;
            for (k, lane) in road.iter().enumerate() {
                assert_eq!(
                    *lane,
                    reference.lane(k),
                    "{isa:?}, lane {k} after step {t}: {p:?}"
                );
            }
            // With slow vehicles each one keeps its kind.
            assert_eq!(kinds.is_empty(), p.slow_vehicles.is_none());
            for (k, of) in kinds.iter().enumerate() {
                assert_eq!(
                    *of,
                    reference.kinds(k),
                    "{isa:?}, lane {k}'s kinds, step {t}"
                );
            }
        });
        assert_eq!(t, steps);
    }
}

#[test]
fn every_kernel_steps_as_the_reference() {
    use AheadRule::*;
    use LaneRule::*;
    let nasch = |vmax, p| Model::Nasch { vmax, p };
    let cases = [
        (
            nasch(5, 0.5),
            100,
            30,
            lanes(2, 1.0, Symmetric, GapAtLeast, None),
        ),
        (
            nasch(5, 0.3),
            150,
            120,
            lanes(2, 0.5, Symmetric, GapAbove, None),
        ),
        (
            nasch(5, 0.25),
            200,
            330,
            lanes(3, 0.8, Symmetric, GapAtLeast, Some(2)),
        ),
        (
            nasch(2, 0.5),
            90,
            200,
            lanes(4, 1.0, Symmetric, GapAtLeast, Some(0)),
        ),
        (
            nasch(5, 0.5),
            120,
            70,
            lanes(2, 1.0, KeepRight, GapAtLeast, None),
        ),
        (
            nasch(3, 0.1),
            100,
            150,
            lanes(3, 0.7, KeepRight, GapAbove, Some(1)),
        ),
        (
            nasch(1, 0.5),
            80,
            100,
            lanes(2, 1.0, Symmetric, GapAtLeast, None),
        ),
        (
            nasch(5, 0.5),
            300,
            5,
            lanes(3, 1.0, Symmetric, GapAtLeast, None),
        ),
        (
            nasch(5, 0.5),
            50,
            149,
            lanes(3, 1.0, Symmetric, GapAtLeast, Some(0)),
        ),
        (
            Model::Vdr {
                vmax: 5,
                p: 0.1,
                p0: 0.6,
            },
            200,
            160,
            lanes(2, 0.9, Symmetric, GapAtLeast, None),
        ),
    ];
    for (model, length, vehicles, lanes) in cases {
        for initial in [Initial::Random, Initial::Homogeneous, Initial::Megajam] {
            let p = RunParams {
                initial,
                ..params(model, length, vehicles, lanes)
            };
            lockstep(&p, 300);
        }
    }
}

/// Without passing on the right every kernel still steps as the reference, and no vehicle
/// ever draws level with the vehicle ahead of it in the lane to its left.
#[test]
fn no_passing_on_the_right_steps_as_the_reference() {
    use LaneRule::*;
    let no_pass = |count, rule| Lanes {
        change: LaneChange {
            pass_on_right: false,
            ..lanes(count, 1.0, rule, AheadRule::GapAtLeast, None).change
        },
        ..lanes(count, 1.0, rule, AheadRule::GapAtLeast, None)
    };
    let cases = [
        (
            Model::Nasch { vmax: 5, p: 0.25 },
            200,
            40,
            no_pass(2, KeepRight),
        ),
        (
            Model::Nasch { vmax: 5, p: 0.5 },
            150,
            120,
            no_pass(2, Symmetric),
        ),
        (
            Model::Nasch { vmax: 3, p: 0.25 },
            120,
            150,
            no_pass(3, KeepRight),
        ),
        (
            Model::Vdr {
                vmax: 5,
                p: 0.1,
                p0: 0.6,
            },
            200,
            100,
            no_pass(2, KeepRight),
        ),
    ];
    for (model, length, vehicles, lanes) in cases {
        for initial in [Initial::Random, Initial::Homogeneous, Initial::Megajam] {
            let p = RunParams {
                initial,
                ..params(model, length, vehicles, lanes)
            };
            lockstep(&p, 300);
            // The rule binds: the same road with passing allowed goes elsewhere.
            let free = RunParams {
                lanes: Lanes {
                    change: LaneChange {
                        pass_on_right: true,
                        ..p.lanes.change
                    },
                    ..p.lanes
                },
                ..p.clone()
            };
            let last = |q: &RunParams| {
                let mut out = Vec::new();
                trace(q, Isa::detect(), 300, &mut |road: &[Ring], _| {
                    out = road.to_vec()
                });
                out
            };
            assert_ne!(last(&p), last(&free), "{model:?} {initial:?}");
        }
    }
}

/// Three lanes and more: two vehicles target one site of the middle lane from both sides, and
/// the rule (the left-mover on even steps) decides, as the reference does.
#[test]
fn a_contested_site_goes_by_the_documented_rule() {
    let p = RunParams {
        initial: Initial::Megajam,
        ..params(
            Model::Nasch { vmax: 5, p: 0.5 },
            40,
            60,
            lanes(3, 1.0, LaneRule::Symmetric, AheadRule::GapAtLeast, Some(0)),
        )
    };
    lockstep(&p, 400);
}

/// Without lane changes lane `k` is the single-lane ring of its vehicles, drawn from the
/// lane's own generator: to the byte, step by step; lane 0's generator is the unit's own, so
/// lane 0's run is `run` of one lane.
#[test]
fn lanes_without_changes_are_single_lane_rings() {
    let model = Model::Nasch { vmax: 5, p: 0.3 };
    let (length, vehicles, count) = (500, 371, 3);
    let p = params(
        model,
        length,
        vehicles,
        lanes(count, 0.0, LaneRule::Symmetric, AheadRule::GapAtLeast, None),
    );
    let brake = BrakeMasks::new(0.3);
    let mut single: Vec<(Ring, rand_chacha::ChaCha8Rng)> = (0..count)
        .map(|k| {
            let mut rng = lane_rng(p.seed, p.stream, k);
            let n = vehicles_in_lane(vehicles, count, k);
            (Ring::random(length, n, &mut rng), rng)
        })
        .collect();
    let mut masks = Vec::new();
    trace(&p, Isa::detect(), 300, &mut |road: &[Ring], _| {
        for ((ring, rng), lane) in single.iter_mut().zip(road) {
            ring.step_nasch(5, &brake, rng, &mut masks);
            assert_eq!(ring, lane);
        }
    });
    let several = run(&p).unwrap();
    let one = run(&RunParams {
        vehicles: vehicles_in_lane(vehicles, count, 0),
        lanes: Lanes::ONE,
        ..p.clone()
    })
    .unwrap();
    let lane0 = &several.lanes.as_ref().unwrap().lanes[0];
    assert_eq!(lane0.gap, one.gap);
    assert_eq!(lane0.jam, one.jam);
    assert_eq!(lane0.speed, one.speed);
    assert_eq!(lane0.displacement, one.displacement);
    assert_eq!(several.lanes.as_ref().unwrap().changes, 0);
}

/// A long run of three lanes: every step each lane's sites are distinct (its gaps add up to
/// the ring) and no vehicle is lost or made; the run's totals are its lanes' sums.
#[test]
fn no_collision_and_no_vehicle_lost_on_a_long_run() {
    let p = params(
        Model::Nasch { vmax: 5, p: 0.25 },
        1000,
        900,
        lanes(3, 1.0, LaneRule::Symmetric, AheadRule::GapAtLeast, None),
    );
    let mut steps = 0;
    trace(&p, Isa::detect(), 20_000, &mut |road: &[Ring], _| {
        steps += 1;
        let mut vehicles = 0;
        for lane in road {
            let sites: u64 = lane.gaps().iter().map(|&g| g as u64 + 1).sum();
            assert!(
                lane.vehicles() == 0 || sites == lane.length(),
                "step {steps}"
            );
            vehicles += lane.vehicles();
        }
        assert_eq!(vehicles, 900, "step {steps}");
    });
    let r = run(&p).unwrap();
    let m = r.lanes.as_ref().unwrap();
    let gaps: u64 = m.lanes.iter().map(|l| l.gap.total()).sum();
    assert_eq!(gaps, r.gap.total());
    assert_eq!(r.gap.total(), 900 * r.samples);
    let moved: u128 = m.lanes.iter().map(|l| l.displacement).sum();
    assert_eq!(moved, r.displacement);
    assert!(m.changes > 0);
    assert!((r.flux() - moved as f64 / (3000.0 * r.samples as f64)).abs() < 1e-15);
}

/// Changes counted by the run are the changes the reference makes.
#[test]
fn the_run_counts_the_reference_changes() {
    let p = RunParams {
        warmup: 0,
        steps: 300,
        ..params(
            Model::Nasch { vmax: 5, p: 0.5 },
            200,
            180,
            lanes(2, 0.6, LaneRule::KeepRight, AheadRule::GapAtLeast, None),
        )
    };
    let mut reference = ReferenceLanes::new(&p).unwrap();
    let changes: usize = (0..300).map(|_| reference.step()).sum();
    let r = run(&p).unwrap();
    assert_eq!(r.lanes.unwrap().changes, changes as u64);
}

#[test]
fn bad_lanes_are_errors() {
    let ok = params(
        Model::Nasch { vmax: 5, p: 0.5 },
        100,
        150,
        lanes(2, 0.5, LaneRule::Symmetric, AheadRule::GapAtLeast, None),
    );
    assert!(ok.validate().is_ok());
    let with = |f: &dyn Fn(&mut RunParams)| {
        let mut p = ok.clone();
        f(&mut p);
        p.validate().unwrap_err()
    };
    assert_eq!(with(&|p| p.lanes.count = 0).field, "lanes");
    assert_eq!(with(&|p| p.lanes.count = 9).field, "lanes");
    assert_eq!(with(&|p| p.lanes.change.p_change = 1.5).field, "p_change");
    assert_eq!(
        with(&|p| p.lanes.change.p_change = f64::NAN).field,
        "p_change"
    );
    assert_eq!(with(&|p| p.model = Model::Asep).field, "lanes");
    assert_eq!(with(&|p| p.vehicles = 201).field, "vehicles");
    let zone = nasch_core::Zone {
        first_site: 1,
        sites: 10,
        p: Some(0.9),
        vmax: None,
    };
    assert_eq!(with(&|p| p.zones = vec![zone]).field, "lanes");
    // An open road of several lanes is a road (tests/open_lanes.rs), with its own checks.
    let mut open = ok.clone();
    open.vehicles = 0;
    open.boundary = nasch_core::Boundary::Open(nasch_core::open::OpenBoundary {
        alpha: 0.5,
        beta: 0.5,
        first_site: 1,
        sites: 10,
    });
    assert!(open.validate().is_ok());
    open.lanes.change.p_change = 2.0;
    assert_eq!(open.validate().unwrap_err().field, "p_change");
    let full = RunParams {
        vehicles: 200,
        ..ok.clone()
    };
    assert!(full.validate().is_ok());
}

#[test]
fn the_space_time_of_lanes_is_their_trajectory_at_the_road_sites() {
    let p = RunParams {
        warmup: 50,
        ..params(
            Model::Nasch { vmax: 5, p: 0.25 },
            300,
            150,
            lanes(2, 1.0, LaneRule::Symmetric, AheadRule::GapAtLeast, None),
        )
    };
    let steps = 40;
    let diagrams = nasch_core::space_time_lanes(&p, 0, p.length, steps).unwrap();
    assert_eq!(diagrams.len(), 2);
    // The same road stepped by the engine: every row is its lanes after that step, each
    // vehicle at its own site (from the lane's vehicle 0 at `Ring::origin`) with its speed.
    let mut t = 0u64;
    trace(
        &p,
        Isa::detect(),
        p.warmup + steps,
        &mut |road: &[Ring], _| {
            t += 1;
            let Some(row) = t.checked_sub(p.warmup + 1) else {
                return;
            };
            for (lane, d) in road.iter().zip(&diagrams) {
                let mut want = vec![nasch_core::SpaceTime::EMPTY; p.length as usize];
                let mut x = lane.origin();
                for (&g, &v) in lane.gaps().iter().zip(lane.speeds()) {
                    want[(x % p.length) as usize] = v;
                    x += g as u64 + 1;
                }
                assert_eq!(d.row(row), &want[..], "row {row}");
            }
        },
    );
    // Every vehicle is in one lane's row, every row.
    for row in 0..steps {
        let n: usize = diagrams
            .iter()
            .map(|d| {
                d.row(row)
                    .iter()
                    .filter(|&&c| c != nasch_core::SpaceTime::EMPTY)
                    .count()
            })
            .sum();
        assert_eq!(n as u64, p.vehicles, "row {row}");
    }
    // A road of several lanes has one diagram per lane: the single-lane call refuses it.
    assert!(nasch_core::space_time(&p, 0, 10, 10).is_err());
    assert!(nasch_core::space_time_lanes(&p, 0, 0, 10).is_err());
}

/// Slow vehicles ([`nasch_core::kinds`]): `fraction` of them with `vmax_s` and `p_s`.
fn with_slow(p: RunParams, fraction: f64, vmax: u32, ps: Option<f64>) -> RunParams {
    RunParams {
        slow_vehicles: Some(SlowVehicles {
            fraction,
            vmax,
            p: ps,
        }),
        ..p
    }
}

#[test]
fn slow_vehicles_step_as_the_reference() {
    use AheadRule::*;
    use LaneRule::*;
    let nasch = |vmax, p| Model::Nasch { vmax, p };
    let vdr = |vmax, p, p0| Model::Vdr { vmax, p, p0 };
    let cases = [
        // One lane: platoons behind the slow vehicles.
        (nasch(5, 0.5), 200, 30, Lanes::ONE, (0.2, 2, None)),
        (nasch(5, 0.25), 300, 60, Lanes::ONE, (0.1, 1, Some(0.8))),
        // Several lanes, each rule, own p above and below the road's.
        (
            nasch(5, 0.5),
            150,
            80,
            lanes(2, 1.0, Symmetric, GapAtLeast, None),
            (0.3, 3, Some(0.1)),
        ),
        (
            nasch(4, 0.3),
            120,
            150,
            lanes(3, 0.7, KeepRight, GapAbove, Some(2)),
            (0.5, 2, Some(0.6)),
        ),
        (
            vdr(5, 0.2, 0.6),
            200,
            150,
            lanes(2, 1.0, KeepRight, GapAtLeast, None),
            (0.25, 3, Some(0.4)),
        ),
        // Long lanes: the brake corrections from the keystream (64 blocks and more).
        (
            nasch(5, 0.5),
            6000,
            8400,
            lanes(2, 1.0, Symmetric, GapAtLeast, None),
            (0.3, 2, Some(0.2)),
        ),
        (nasch(3, 0.25), 6000, 4500, Lanes::ONE, (0.4, 1, Some(0.75))),
    ];
    for (model, length, vehicles, l, (f, vs, ps)) in cases {
        let p = with_slow(params(model, length, vehicles, l), f, vs, ps);
        lockstep(&p, if length > 1000 { 30 } else { 300 });
    }
    // Without passing on the right too.
    let mut l = lanes(2, 1.0, KeepRight, GapAtLeast, None);
    l.change.pass_on_right = false;
    let p = with_slow(params(nasch(5, 0.25), 150, 60, l), 0.3, 2, None);
    lockstep(&p, 300);
}

#[test]
fn slow_vehicles_that_drive_as_the_others_change_nothing() {
    // No slow vehicle, or slow vehicles with the road's vmax and p: the road's run, byte for
    // byte, on one lane and on two.
    for l in [
        Lanes::ONE,
        lanes(2, 1.0, LaneRule::Symmetric, AheadRule::GapAtLeast, None),
    ] {
        let plain = params(Model::Nasch { vmax: 5, p: 0.5 }, 300, 120, l);
        let base = run(&plain).unwrap();
        for (f, vs, ps) in [(0.0, 2, Some(0.1)), (1.0, 5, None), (0.5, 5, Some(0.5))] {
            let r = run(&with_slow(plain.clone(), f, vs, ps)).unwrap();
            assert_eq!(r.gap, base.gap, "{f} {vs} {ps:?}");
            assert_eq!(r.jam, base.jam);
            assert_eq!(r.speed, base.speed);
            assert_eq!(r.displacement, base.displacement);
            let kinds = &r.lanes.as_ref().unwrap().kinds;
            assert_eq!(kinds.len(), 2);
            let slow = (f * 120.0) as u128 * r.samples as u128;
            assert_eq!(kinds[1].vehicles, slow);
            assert_eq!(
                kinds[0].vehicles + kinds[1].vehicles,
                120 * r.samples as u128
            );
        }
    }
}

#[test]
fn on_one_lane_every_kind_has_the_same_mean_speed() {
    // No vehicle passes another on one lane: over T steps two vehicles' displacements differ
    // by less than L, so the kinds' mean speeds (every step sampled) by less than L / T.
    let mut p = params(Model::Nasch { vmax: 5, p: 0.25 }, 400, 40, Lanes::ONE);
    p.steps = 4000;
    let p = with_slow(p, 0.1, 2, Some(0.1));
    let r = run(&p).unwrap();
    let kinds = &r.lanes.as_ref().unwrap().kinds;
    let (fast, slow) = (kinds[0].mean_speed(), kinds[1].mean_speed());
    let bound = p.length as f64 / p.steps as f64;
    assert!(
        (fast - slow).abs() < bound,
        "{fast} vs {slow}, bound {bound}"
    );
    // And the slow vehicles cap everyone: at most their free speed 2 − 0.1.
    assert!(slow <= 1.9 + bound, "{slow}");
    // On two lanes the fast vehicles pass: well above the slow ones' largest speed.
    let l = lanes(2, 1.0, LaneRule::Symmetric, AheadRule::GapAtLeast, None);
    let two = with_slow(
        RunParams {
            lanes: l,
            ..p.clone()
        },
        0.1,
        2,
        Some(0.1),
    );
    let r = run(&two).unwrap();
    let kinds = &r.lanes.as_ref().unwrap().kinds;
    assert!(kinds[1].mean_speed() <= 2.0);
    assert!(kinds[0].mean_speed() > 3.0, "{}", kinds[0].mean_speed());
}

#[test]
fn bad_slow_vehicles_are_errors() {
    let base = params(Model::Nasch { vmax: 3, p: 0.5 }, 100, 30, Lanes::ONE);
    let field = |p: RunParams| run(&p).unwrap_err().field;
    assert_eq!(
        field(with_slow(base.clone(), 1.5, 2, None)),
        "slow_fraction"
    );
    assert_eq!(
        field(with_slow(base.clone(), -0.1, 2, None)),
        "slow_fraction"
    );
    assert_eq!(field(with_slow(base.clone(), 0.2, 4, None)), "slow_vmax");
    assert_eq!(field(with_slow(base.clone(), 0.2, 0, None)), "slow_vmax");
    assert_eq!(field(with_slow(base.clone(), 0.2, 2, Some(1.2))), "slow_p");
    let asep = RunParams {
        model: Model::Asep,
        ..base.clone()
    };
    assert_eq!(field(with_slow(asep, 0.2, 1, None)), "slow_vehicles");
    let zoned = RunParams {
        zones: vec![nasch_core::Zone {
            first_site: 1,
            sites: 10,
            p: Some(0.9),
            vmax: None,
        }],
        ..base.clone()
    };
    assert_eq!(field(with_slow(zoned, 0.2, 2, None)), "slow_vehicles");
    let err = run(&with_slow(base.clone(), 0.2, 4, None)).unwrap_err();
    assert!(err.message.contains("vmax = 3"), "{}", err.message);
}

#[test]
fn each_lane_times_its_own_detectors() {
    // Two lanes (and one lane with slow vehicles): every measured step, each vehicle crossed
    // the bonds from its site less its speed to its site, in its lane; each of a lane's
    // detectors, at the road's sites k L / n, records the steps since its last crossing.
    let l2 = lanes(2, 1.0, LaneRule::KeepRight, AheadRule::GapAtLeast, None);
    let two = params(Model::Nasch { vmax: 5, p: 0.3 }, 200, 70, l2);
    let slow = with_slow(
        params(Model::Nasch { vmax: 4, p: 0.3 }, 200, 30, Lanes::ONE),
        0.2,
        2,
        None,
    );
    for p in [two, slow] {
        let p = RunParams {
            detectors: Some(8),
            ..p
        };
        let r = run(&p).unwrap();
        let (spacing, length) = (p.length / 8, p.length);
        let mut last = vec![vec![None::<u64>; 8]; p.lanes.count as usize];
        let mut want = vec![nasch_core::Histogram::new(); p.lanes.count as usize];
        // With slow vehicles, each kind's: the headways its vehicles' crossings end.
        let mut by_kind = vec![nasch_core::Histogram::new(); 2];
        let mut t = 0u64;
        trace(
            &p,
            Isa::detect(),
            p.warmup + p.steps,
            &mut |road: &[Ring], kinds: &[Vec<u8>]| {
                if t >= p.warmup {
                    for (k, lane) in road.iter().enumerate() {
                        let speeds = lane.positions().into_iter().zip(lane.speeds());
                        for (j, (x, &v)) in speeds.enumerate() {
                            for d in 1..=v as u64 {
                                // Bond b joins sites b and b + 1; the vehicle left x - v.
                                let b = (x + length - v as u64 + d - 1) % length;
                                if b.is_multiple_of(spacing) {
                                    let i = (b / spacing) as usize;
                                    if let Some(prev) = last[k][i].replace(t - p.warmup) {
                                        want[k].add(t - p.warmup - prev);
                                        if let Some(of) = kinds.get(k) {
                                            by_kind[of[j] as usize].add(t - p.warmup - prev);
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
                t += 1;
            },
        );
        if let Some(m) = r.lanes.as_ref().filter(|m| !m.kinds.is_empty()) {
            assert!(by_kind[1].total() > 20, "{}", by_kind[1].total());
            assert_eq!(
                m.kinds[0].time_headway, by_kind[0],
                "the road's own vehicles'"
            );
            assert_eq!(m.kinds[1].time_headway, by_kind[1], "the slow vehicles'");
        }
        let lanes = r.lanes.as_ref().unwrap();
        let mut all = nasch_core::Histogram::new();
        for (k, h) in want.iter().enumerate() {
            assert!(h.total() > 100, "lane {k}: {} headways", h.total());
            assert_eq!(lanes.lanes[k].time_headway, *h, "lane {k}");
            all.merge(h);
        }
        assert_eq!(r.time_headway, all);
    }
}

/// Each kind's counts add up to the road's: distances between jams and time headways bin by
/// bin (every stopped vehicle and every crossing counted for its own kind), lane changes,
/// vehicle-steps and lane usage; and the slow vehicles' lane changes are counted as the
/// reference makes them.
#[test]
fn the_kinds_add_up_to_the_road() {
    let base = RunParams {
        warmup: 200,
        steps: 2000,
        sample_every: 5,
        detectors: Some(5),
        ..params(
            Model::Nasch { vmax: 5, p: 0.25 },
            500,
            150,
            lanes(2, 1.0, LaneRule::Symmetric, AheadRule::GapAtLeast, None),
        )
    };
    let p = with_slow(base, 0.2, 2, None);
    let r = run(&p).unwrap();
    let m = r.lanes.as_deref().unwrap();
    let [fast, slow] = &m.kinds[..] else {
        panic!("two kinds")
    };
    let merged = |a: &nasch_core::Histogram, b: &nasch_core::Histogram| {
        let mut h = a.clone();
        h.merge(b);
        h
    };
    assert_eq!(merged(&fast.jam, &slow.jam), r.jam);
    assert_eq!(
        merged(&fast.time_headway, &slow.time_headway),
        r.time_headway
    );
    assert!(slow.jam.total() > 0 && slow.time_headway.total() > 0);
    assert_eq!(fast.changes + slow.changes, m.changes);
    assert!(slow.changes > 0 && fast.changes > 0);
    let steps: u128 = m.lanes.iter().map(|l| l.vehicle_steps).sum();
    assert_eq!(fast.vehicle_steps + slow.vehicle_steps, steps);
    assert_eq!(slow.vehicle_steps, 30 * 2000);
    for (k, lane) in m.lanes.iter().enumerate() {
        assert_eq!(fast.lane_vehicles[k] + slow.lane_vehicles[k], lane.vehicles);
    }
    // The slow vehicles' distances between jams, from the trajectory: every sample, each
    // stopped slow vehicle's empty sites to the next stopped vehicle ahead in its lane.
    let mut want = nasch_core::Histogram::new();
    let mut t = 0u64;
    trace(&p, Isa::detect(), p.warmup + p.steps, &mut |road, kinds| {
        if t >= p.warmup && (t - p.warmup + 1).is_multiple_of(p.sample_every) {
            for (lane, of) in road.iter().zip(kinds) {
                let x = lane.positions();
                let stopped: Vec<usize> = (0..x.len()).filter(|&i| lane.speeds()[i] == 0).collect();
                for (j, &i) in stopped.iter().enumerate() {
                    let next = stopped[(j + 1) % stopped.len()];
                    let d = (x[next] + 2 * p.length - x[i] - 1) % p.length;
                    if of[i] == nasch_core::kinds::SLOW {
                        want.add(if stopped.len() == 1 { p.length - 1 } else { d });
                    }
                }
            }
        }
        t += 1;
    });
    assert_eq!(slow.jam, want);
    let share: f64 = (0..2).map(|k| slow.lane_share(k)).sum();
    assert!((share - 1.0).abs() < 1e-12);
    // Slow vehicles (vmax 2) are rarely short of their l: they change less than the others.
    assert!(slow.change_rate() < fast.change_rate(), "{slow:?}");
}
