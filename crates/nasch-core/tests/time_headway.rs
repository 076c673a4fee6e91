//! Time headways at fixed detectors: the identities they must satisfy (mean headway × flux = 1,
//! no one-step headway for vmax = 1, particle–hole symmetry for vmax = 1), independence of the
//! detector set within the error bars, and no effect on the trajectory.

use nasch_core::{run, Estimate, Initial, Model, RunParams, RunResult};

fn params(model: Model, length: u64, c: f64, detectors: Option<u64>, stream: u64) -> RunParams {
    RunParams {
        model,
        length,
        vehicles: (c * length as f64).round() as u64,
        warmup: 2000,
        steps: 10_000,
        sample_every: 10,
        seed: 99,
        stream,
        detectors,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

fn replicas(model: Model, c: f64, detectors: Option<u64>) -> Vec<RunResult> {
    (0..12)
        .map(|s| run(&params(model, 1000, c, detectors, s)).unwrap())
        .collect()
}

fn mean_headway(r: &RunResult) -> f64 {
    let h = &r.time_headway;
    h.iter().map(|(t, n)| t as f64 * n as f64).sum::<f64>() / h.total() as f64
}

fn estimate(rs: &[RunResult], f: impl Fn(&RunResult) -> f64) -> Estimate {
    Estimate::from_replicas(&rs.iter().map(f).collect::<Vec<_>>())
}

#[test]
fn mean_headway_times_flux_is_one() {
    for (model, c) in [
        (Model::Nasch { vmax: 1, p: 0.5 }, 0.3),
        (Model::Nasch { vmax: 5, p: 0.5 }, 0.1),
        (Model::Nasch { vmax: 2, p: 0.9 }, 0.07),
        (Model::Asep, 0.4),
    ] {
        let rs = replicas(model, c, Some(1000));
        // Per run, mean headway × flux = 1 up to the two incomplete headways at the ends of the
        // measurement at each detector: a relative bias of order mean / steps.
        let product = estimate(&rs, |r| mean_headway(r) * r.flux());
        let m = estimate(&rs, mean_headway).mean;
        let bias = 2.0 * m / 10_000.0;
        assert!(
            (product.mean - 1.0).abs() < 5.0 * product.stderr + bias,
            "{model:?}, c = {c}: mean headway × flux = {} ± {}",
            product.mean,
            product.stderr
        );
    }
}

#[test]
fn vmax_1_has_no_one_step_headway_and_is_particle_hole_symmetric() {
    let model = Model::Nasch { vmax: 1, p: 0.25 };
    let low = replicas(model, 0.2, Some(1000));
    let high = replicas(model, 0.8, Some(1000));
    for r in low.iter().chain(&high) {
        assert_eq!(r.time_headway.count(1), 0);
        assert_eq!(r.time_headway.count(0), 0);
        assert!(r.time_headway.total() > 0);
    }
    for t in 2..30 {
        let a = estimate(&low, |r| r.time_headway.probability(t));
        let b = estimate(&high, |r| r.time_headway.probability(t));
        let z = (a.mean - b.mean).abs() / (a.stderr.hypot(b.stderr)).max(1e-12);
        // A finite ring is symmetric too: N vehicles and L − N holes.
        assert!(z < 5.0, "t = {t}: {a:?} at c = 0.2 vs {b:?} at c = 0.8");
    }
    // A vmax = 5 vehicle can follow one step behind: the identity is vmax = 1's.
    let five = run(&params(
        Model::Nasch { vmax: 5, p: 0.5 },
        1000,
        0.1,
        Some(1000),
        0,
    ))
    .unwrap();
    assert!(five.time_headway.count(1) > 0);
}

#[test]
fn the_detector_set_changes_nothing_beyond_the_error_bars_and_not_the_trajectory() {
    let model = Model::Nasch { vmax: 3, p: 0.5 };
    let every = replicas(model, 0.15, Some(1000));
    let few = replicas(model, 0.15, Some(10));
    let none = replicas(model, 0.15, None);
    for ((a, b), c) in every.iter().zip(&few).zip(&none) {
        // Detectors observe; they draw no random numbers.
        assert_eq!((&a.gap, &a.jam, &a.speed), (&c.gap, &c.jam, &c.speed));
        assert_eq!(a.displacement, b.displacement);
        assert_eq!(c.time_headway.total(), 0);
        assert!(b.time_headway.total() * 50 < a.time_headway.total());
    }
    for t in 0..15 {
        let a = estimate(&every, |r| r.time_headway.probability(t));
        let b = estimate(&few, |r| r.time_headway.probability(t));
        let z = (a.mean - b.mean).abs() / (a.stderr.hypot(b.stderr)).max(1e-12);
        assert!(z < 5.0, "t = {t}: every bond {a:?}, 10 detectors {b:?}");
    }
}

#[test]
fn an_empty_or_uneven_detector_set_is_refused() {
    let m = Model::Nasch { vmax: 1, p: 0.5 };
    for (n, why) in [(0, "empty"), (7, "divide"), (2000, "divide")] {
        let e = run(&params(m, 1000, 0.3, Some(n), 0)).unwrap_err();
        assert_eq!(e.field, "detectors");
        assert!(e.message.contains(why), "{n}: {e}");
    }
}
