//! Open roads of several lanes (`nasch_core::open_lanes`): the engine in lockstep with the
//! site-oriented reference, lane 0 without lane changes as the road of one lane, whole runs'
//! counts, and bad parameters.

use nasch_core::open::OpenBoundary;
use nasch_core::reference::ReferenceOpenLanes;
use nasch_core::{run, AheadRule, Boundary, Initial, LaneChange, LaneRule, Lanes, Model};
use nasch_core::{RunParams, Zone};

fn params(model: Model, length: u64, (alpha, beta): (f64, f64), lanes: Lanes) -> RunParams {
    let (first_site, sites) = OpenBoundary::middle_half(length);
    RunParams {
        model,
        length,
        vehicles: 0,
        warmup: 500,
        steps: 4000,
        sample_every: 2,
        seed: 41,
        stream: 7,
        detectors: Some(5),
        initial: Initial::Random,
        boundary: Boundary::Open(OpenBoundary {
            alpha,
            beta,
            first_site,
            sites,
        }),
        zones: Vec::new(),
        observe: Default::default(),
        lanes,
        slow_vehicles: None,
    }
}

fn lanes(count: u32, p_change: f64, rule: LaneRule, pass_on_right: bool) -> Lanes {
    Lanes {
        count,
        change: LaneChange {
            p_change,
            rule,
            ahead: AheadRule::GapAtLeast,
            look_back: None,
            pass_on_right,
        },
    }
}

/// The engine's lanes after every step are the reference's, vehicle by vehicle; returns the
/// lane changes the reference counted.
fn lockstep(p: &RunParams, steps: u64) -> usize {
    let mut reference = ReferenceOpenLanes::new(p).expect("an open road of NaSch");
    let (mut t, mut changes, mut most) = (0, 0, 0);
    nasch_core::open_lanes::trace(p, steps, &mut |lanes| {
        changes += reference.step().0;
        for (k, lane) in lanes.iter().enumerate() {
            let got: Vec<(u64, u8)> = lane
                .positions()
                .iter()
                .zip(lane.speeds())
                .map(|(&x, &v)| (x as u64, v))
                .collect();
            most = most.max(got.len());
            assert_eq!(got, reference.lane(k), "lane {k} after step {t} of {p:?}");
        }
        t += 1;
    });
    assert_eq!(t, steps);
    assert!(most > 0, "the road stayed empty: {p:?}");
    changes
}

#[test]
fn open_lanes_step_as_the_reference() {
    use LaneRule::*;
    let nasch = |vmax, p| Model::Nasch { vmax, p };
    let cases = [
        (nasch(5, 0.25), (0.6, 0.8), lanes(2, 1.0, Symmetric, true)),
        (nasch(5, 0.5), (1.0, 0.3), lanes(2, 0.5, Symmetric, true)),
        (nasch(3, 0.2), (0.8, 1.0), lanes(3, 1.0, Symmetric, true)),
        (nasch(5, 0.25), (0.9, 0.6), lanes(2, 1.0, KeepRight, true)),
        (nasch(5, 0.25), (0.9, 0.6), lanes(3, 0.7, KeepRight, false)),
        (nasch(4, 0.1), (1.0, 0.9), lanes(2, 1.0, Symmetric, false)),
        (nasch(1, 0.3), (0.7, 0.7), lanes(2, 1.0, Symmetric, true)),
        (
            Model::Vdr {
                vmax: 5,
                p: 0.1,
                p0: 0.6,
            },
            (0.8, 0.8),
            lanes(2, 1.0, KeepRight, false),
        ),
    ];
    for (model, ends, lanes) in cases {
        // 150 sites hold more than 64 vehicles a lane when jammed: several brake words a step.
        let changes = lockstep(&params(model, 150, ends, lanes), 2000);
        assert!(changes > 0, "no lane change in {model:?} {lanes:?}");
    }
    let strict = Lanes {
        change: LaneChange {
            ahead: AheadRule::GapAbove,
            look_back: Some(2),
            ..lanes(2, 1.0, Symmetric, true).change
        },
        ..lanes(2, 1.0, Symmetric, true)
    };
    lockstep(&params(nasch(5, 0.3), 90, (1.0, 0.5), strict), 2000);
}

/// Without lane changes lane 0 is the road of one lane with the same seed, count for count.
#[test]
fn lane_0_without_changes_is_the_road_of_one_lane() {
    let model = Model::Nasch { vmax: 5, p: 0.25 };
    let one = run(&params(model, 200, (0.7, 0.8), Lanes::ONE)).unwrap();
    let two = run(&params(
        model,
        200,
        (0.7, 0.8),
        lanes(2, 0.0, LaneRule::Symmetric, true),
    ))
    .unwrap();
    let m = two.lanes.as_deref().expect("each lane's counts");
    let (o1, lane) = (one.open.as_deref().unwrap(), &m.lanes[0]);
    assert!(m.open);
    assert_eq!(lane.gap, one.gap);
    assert_eq!(lane.jam, one.jam);
    assert_eq!(lane.speed, one.speed);
    assert_eq!(lane.time_headway, one.time_headway);
    assert_eq!(lane.displacement, one.displacement);
    assert_eq!(lane.exits, o1.exits);
    assert_eq!(lane.vehicles, o1.window_vehicles);
    assert_eq!(m.changes, 0);
    // The road's current reads per lane: the two lanes' exits over two lanes' steps.
    let o2 = two.open.as_deref().unwrap();
    assert_eq!(o2.exits, m.lanes[0].exits + m.lanes[1].exits);
    assert_eq!(two.flux(), o2.exits as f64 / (2.0 * o2.steps as f64));
    assert_eq!(m.flux(0, 200, two.samples), one.flux());
    assert_ne!(m.lanes[1].gap, one.gap, "lane 1 draws its own words");
}

/// A whole run with lane changes: its counts add up lane by lane, and no vehicle is lost.
#[test]
fn an_open_run_of_two_lanes_counts_what_it_sees() {
    let model = Model::Nasch { vmax: 5, p: 0.25 };
    let p = params(
        model,
        300,
        (0.8, 0.9),
        lanes(2, 1.0, LaneRule::Symmetric, true),
    );
    let r = run(&p).unwrap();
    let m = r.lanes.as_deref().unwrap();
    let o = r.open.as_deref().unwrap();
    assert!(m.changes > 0);
    assert_eq!(
        m.changes,
        m.lanes.iter().map(|l| l.changes_out).sum::<u64>()
    );
    let total = |f: &dyn Fn(&nasch_core::LaneMeasure) -> u128| m.lanes.iter().map(f).sum::<u128>();
    assert_eq!(r.displacement, total(&|l| l.displacement));
    assert_eq!(o.window_vehicles, total(&|l| l.vehicles));
    assert_eq!(
        r.gap.total(),
        m.lanes.iter().map(|l| l.gap.total()).sum::<u64>()
    );
    let occupied: u64 = o.occupied.iter().sum();
    assert!(occupied as u128 >= o.window_vehicles);
    // Symmetric rules: both lanes carry about the same current (loose: 3 000 steps).
    let (a, b) = (m.flux(0, 300, r.samples), m.flux(1, 300, r.samples));
    assert!((a - b).abs() < 0.05 * (a + b), "{a} {b}");
    assert!(r.flux() > 0.0 && (r.flux() - (a + b) / 2.0).abs() < 1e-12);
}

#[test]
fn bad_open_lanes_are_refused() {
    let model = Model::Nasch { vmax: 5, p: 0.25 };
    let sym = |p_change| lanes(2, p_change, LaneRule::Symmetric, true);
    let asep = params(Model::Asep, 100, (0.5, 0.5), sym(1.0));
    assert!(run(&asep).is_err());
    for p_change in [-0.1, 1.5] {
        let e = run(&params(model, 100, (0.5, 0.5), sym(p_change))).unwrap_err();
        assert_eq!(e.field, "p_change");
    }
    let many = params(
        model,
        100,
        (0.5, 0.5),
        lanes(99, 1.0, LaneRule::Symmetric, true),
    );
    assert_eq!(run(&many).unwrap_err().field, "lanes");
    let zoned = RunParams {
        zones: vec![Zone {
            first_site: 10,
            sites: 10,
            vmax: Some(2),
            p: None,
        }],
        ..params(model, 100, (0.5, 0.5), sym(1.0))
    };
    assert_eq!(run(&zoned).unwrap_err().field, "lanes");
}
