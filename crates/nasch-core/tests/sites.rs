//! A ring observed site by site ([`Observe`]): windows, named detector sites and the site
//! profile agree with a count made independently from the reference's positions, a window of
//! the whole ring is the ring's own histograms, and bad windows are errors.

use nasch_core::reference::ReferenceRing;
use nasch_core::{
    run, unit_rng, Boundary, Histogram, Initial, Model, Observe, Ring, RunParams, RunResult,
    SiteMeasure, SlowStart, Window, WindowMeasure, Zone,
};

const P: f64 = 0.25;

fn params(length: u64, vehicles: u64, zones: Vec<Zone>, observe: Observe) -> RunParams {
    RunParams {
        model: Model::Nasch { vmax: 5, p: P },
        length,
        vehicles,
        warmup: 300,
        steps: 600,
        sample_every: 3,
        seed: 37,
        stream: 5,
        detectors: None,
        initial: Initial::Random,
        boundary: Boundary::Ring,
        zones,
        observe,
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

fn slippery(length: u64) -> Vec<Zone> {
    vec![Zone {
        first_site: length / 2 + 1,
        sites: length / 4,
        p: Some(0.75),
        vmax: Some(3),
    }]
}

/// Upstream of the zone, inside it, downstream, and one window that wraps past no end.
fn observe(length: u64) -> Observe {
    Observe {
        windows: vec![
            Window {
                first_site: length / 4 + 1,
                sites: length / 4,
            },
            Window {
                first_site: length / 2 + 1,
                sites: length / 4,
            },
            Window {
                first_site: 3 * length / 4 + 1,
                sites: length / 4,
            },
            Window {
                first_site: 1,
                sites: 1,
            },
        ],
        detectors: vec![1, length / 2, length / 2 + 1, 3 * length / 4, length],
        profile: true,
    }
}

/// The measure counted from scratch: the reference ring stepped with the run's words, every
/// vehicle placed on its site, its gap and the distance to the next stopped vehicle walked on
/// the lattice.
fn counted(p: &RunParams) -> SiteMeasure {
    let (l, o) = (p.length, &p.observe);
    let mut rng = unit_rng(p.seed, p.stream);
    let mut state = ReferenceRing::from_ring(&Ring::random(l, p.vehicles, &mut rng));
    let slow = SlowStart::new(P, P);
    let mut m = SiteMeasure {
        windows: vec![WindowMeasure::default(); o.windows.len()],
        detectors: vec![Histogram::new(); o.detectors.len()],
        occupied: vec![0; l as usize],
        speed_sum: vec![0; l as usize],
    };
    let mut last = vec![None; o.detectors.len()];
    for t in 0..p.warmup + p.steps {
        let before = state.positions().to_vec();
        state.step_zoned(5, &slow, P, &p.zones, &mut rng);
        let Some(t) = t.checked_sub(p.warmup) else {
            continue;
        };
        for (a, &b) in before.iter().zip(state.positions()) {
            // Site by site from a to b: leaving site s (1-based) is a crossing of detector s.
            let mut x = *a;
            while x != b {
                for (i, &s) in o.detectors.iter().enumerate() {
                    if x + 1 == s {
                        if let Some(prev) = last[i].replace(t) {
                            m.detectors[i].add(t - prev);
                        }
                    }
                }
                x = (x + 1) % l;
            }
        }
        if !(t + 1).is_multiple_of(p.sample_every) {
            continue;
        }
        let (x, v) = (state.positions(), state.speeds());
        let n = x.len();
        let occupied: Vec<bool> = (0..l).map(|s| x.contains(&s)).collect();
        for k in 0..n {
            m.occupied[x[k] as usize] += 1;
            m.speed_sum[x[k] as usize] += v[k] as u64;
            let gap = (1..l)
                .take_while(|d| !occupied[((x[k] + d) % l) as usize])
                .count() as u64;
            let stopped_ahead = (1..=n)
                .map(|j| (k + j) % n)
                .find(|&j| v[j] == 0)
                .map(|j| (x[j] + l - x[k] - 1) % l);
            for (w, wm) in o.windows.iter().zip(&mut m.windows) {
                if x[k] + 1 < w.first_site || x[k] + 1 >= w.first_site + w.sites {
                    continue;
                }
                wm.gap.add(gap);
                wm.speed.add(v[k] as u64);
                wm.vehicles += 1;
                wm.displacement += v[k] as u128;
                if v[k] == 0 {
                    wm.jam.add(stopped_ahead.unwrap());
                    wm.jammed += 1;
                }
            }
        }
    }
    m
}

#[test]
fn windows_detectors_and_profile_agree_with_a_count_on_the_lattice() {
    for (length, vehicles) in [(200, 30), (200, 70), (1000, 180)] {
        for zones in [Vec::new(), slippery(length)] {
            let p = params(length, vehicles, zones, observe(length));
            let r = run(&p).unwrap();
            let m = r.sites.as_deref().expect("observed site by site");
            assert_eq!(*m, counted(&p), "L = {length}, N = {vehicles}");
            assert!(m.detectors.iter().all(|h| h.total() > 0));
            // Upstream of the zone a queue: stopped vehicles to count.
            assert!(m.windows[0].jammed > 0);
        }
    }
}

#[test]
fn a_window_of_the_whole_ring_is_the_ring_itself() {
    let (length, vehicles) = (300, 60);
    let all = Observe {
        windows: vec![Window {
            first_site: 1,
            sites: length,
        }],
        detectors: (1..=length).collect(),
        profile: true,
    };
    for zones in [Vec::new(), slippery(length)] {
        let mut p = params(length, vehicles, zones, all.clone());
        p.detectors = Some(length);
        let r = run(&p).unwrap();
        let m = r.sites.as_deref().unwrap();
        let w = &m.windows[0];
        assert_eq!(
            (&w.gap, &w.jam, &w.speed, w.displacement, w.jammed),
            (&r.gap, &r.jam, &r.speed, r.displacement, r.jammed)
        );
        assert_eq!(w.vehicles, (vehicles * r.samples) as u128);
        let mut pooled = Histogram::new();
        for h in &m.detectors {
            for (x, c) in h.iter() {
                pooled.add_count(x, c);
            }
        }
        assert_eq!(pooled, r.time_headway);
        assert_eq!(m.occupied.iter().sum::<u64>(), vehicles * r.samples);
        assert_eq!(m.speed_sum.iter().sum::<u64>() as u128, r.displacement);
        // Observing changes nothing else.
        let plain = run(&RunParams {
            observe: Observe::default(),
            ..p.clone()
        })
        .unwrap();
        assert_eq!(plain.sites, None);
        assert_eq!(
            RunResult {
                sites: None,
                lanes: None,
                ..r.clone()
            },
            plain
        );
    }
}

#[test]
fn windows_and_detectors_off_the_ring_are_errors() {
    let l = 100;
    let window = |first_site, sites| Observe {
        windows: vec![Window { first_site, sites }],
        ..Observe::default()
    };
    let bad = [
        (window(0, 10), "window 1"),
        (window(95, 10), "within sites 1..=100"),
        (window(5, 0), "at least 1 site"),
        (
            Observe {
                detectors: vec![101],
                ..Observe::default()
            },
            "detector site 101",
        ),
        (
            Observe {
                windows: vec![
                    Window {
                        first_site: 1,
                        sites: 1
                    };
                    65
                ],
                ..Observe::default()
            },
            "at most 64 windows",
        ),
    ];
    for (o, what) in bad {
        let e = run(&params(l, 10, Vec::new(), o)).unwrap_err();
        assert_eq!(e.field, "observe");
        assert!(e.message.contains(what), "{e}");
    }
}

#[test]
fn on_a_road_with_zones_the_equally_spaced_detectors_stand_at_fixed_sites() {
    // `detectors = n` counts on the bonds k·L/n → k·L/n + 1, which are left from the sites
    // k·L/n + 1: on a road with zones, those sites of the road.
    let (length, n) = (400, 4);
    let named = Observe {
        detectors: (0..n).map(|k| k * length / n + 1).collect(),
        ..Observe::default()
    };
    let mut p = params(length, 90, slippery(length), named);
    p.detectors = Some(n);
    let r = run(&p).unwrap();
    let mut pooled = Histogram::new();
    for h in &r.sites.as_deref().unwrap().detectors {
        for (x, c) in h.iter() {
            pooled.add_count(x, c);
        }
    }
    assert_eq!(pooled, r.time_headway);
}

/// An open road's windows and named detectors count as its bulk window and its equally spaced
/// detectors do (two independent implementations): a window on the bulk window's sites is the
/// bulk window, detectors on its bonds pooled are its time headways, with zones or without.
#[test]
fn an_open_road_s_windows_are_its_bulk_window_s_counts() {
    use nasch_core::open::OpenBoundary;
    let (length, n) = (240u64, 4u64);
    let bulk = OpenBoundary {
        alpha: 0.6,
        beta: 0.7,
        first_site: 61,
        sites: 120,
    };
    let spacing = bulk.sites / n;
    let observe = Observe {
        windows: vec![
            Window {
                first_site: bulk.first_site,
                sites: bulk.sites,
            },
            Window {
                first_site: 1,
                sites: 30,
            },
        ],
        // Detector k of the bulk window: the bond leaving site first_site − 1 + k·spacing.
        detectors: (0..n).map(|k| bulk.first_site - 1 + k * spacing).collect(),
        profile: false,
    };
    for zones in [Vec::new(), slippery(length)] {
        let p = RunParams {
            vehicles: 0,
            boundary: Boundary::Open(bulk),
            detectors: Some(n),
            ..params(length, 0, zones, observe.clone())
        };
        let r = run(&p).unwrap();
        let m = r.sites.as_deref().expect("observed site by site");
        let (w, o) = (&m.windows[0], r.open.as_deref().unwrap());
        assert_eq!(
            (&w.gap, &w.jam, &w.speed, w.displacement, w.jammed),
            (&r.gap, &r.jam, &r.speed, r.displacement, r.jammed)
        );
        assert_eq!(w.vehicles, o.window_vehicles);
        assert!(m.windows[1].vehicles > 0 && m.windows[1].gap != w.gap);
        let mut pooled = Histogram::new();
        for h in &m.detectors {
            for (x, c) in h.iter() {
                pooled.add_count(x, c);
            }
        }
        assert!(pooled.total() > 0);
        assert_eq!(pooled, r.time_headway);
        let plain = run(&RunParams {
            observe: Observe::default(),
            ..p.clone()
        })
        .unwrap();
        assert_eq!(RunResult { sites: None, ..r }, plain);
    }
    let profile = RunParams {
        vehicles: 0,
        boundary: Boundary::Open(bulk),
        ..params(
            length,
            0,
            Vec::new(),
            Observe {
                profile: true,
                ..Observe::default()
            },
        )
    };
    assert_eq!(run(&profile).unwrap_err().field, "observe");
}
