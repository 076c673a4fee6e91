//! The theory against the `nasch-core` engine, NaSch `vmax = 1`, `p = 0.5`.
//!
//! The vmax = 1 results are compared with the exact result for the engine's own ring
//! ([`nasch_theory::finite_ring`]) within `5 σ` alone, σ being the standard error over 16
//! independent replicas, floored at the counting error `sqrt(P/n)` of `n` observations for bins
//! the replicas (almost) never saw. The infinite-ring results (Eqs. 12, 49–50) are checked
//! against the finite ring in `tests/finite_ring.rs`. The ASEP is compared with `c(1 − c)^j`
//! within `5 σ + 1/L` (its finite-ring difference is O(1/L)).

use nasch_core::{
    histogram_estimates, run, Estimate, Histogram, Initial, Model, RunParams, RunResult,
};
use nasch_theory::finite_ring::FiniteRing;
use rayon::prelude::*;

const L: u64 = 10_000;
const REPLICAS: u64 = 16;
const P: f64 = 0.5;

fn replicas(c: f64) -> (f64, Vec<RunResult>) {
    let n = (c * L as f64).round() as u64;
    let runs = (0..REPLICAS)
        .into_par_iter()
        .map(|s| {
            run(&RunParams {
                model: Model::Nasch { vmax: 1, p: P },
                length: L,
                vehicles: n,
                warmup: 2_000,
                steps: 20_000,
                sample_every: 10,
                seed: 11,
                stream: s,
                detectors: None,
                initial: Initial::Random,
                boundary: nasch_core::Boundary::Ring,
                zones: Vec::new(),
                observe: Default::default(),
                lanes: Default::default(),
                slow_vehicles: None,
            })
            .unwrap()
        })
        .collect();
    (n as f64 / L as f64, runs)
}

/// `|MC − exact| ≤ 5 σ`, σ the replicas' standard error floored at the counting error of
/// `observations` independent observations.
fn assert_agrees(what: &str, mc: Estimate, exact: f64, observations: u64) {
    let sigma = mc
        .stderr
        .max((exact.max(0.0) / observations.max(1) as f64).sqrt());
    let tol = 5.0 * sigma;
    assert!(
        (mc.mean - exact).abs() <= tol,
        "{what}: MC {:.6} ± {:.6}, exact {exact:.6}, |diff| {:.2e} > tolerance {tol:.2e}",
        mc.mean,
        mc.stderr,
        (mc.mean - exact).abs()
    );
}

fn scalar(runs: &[RunResult], f: impl Fn(&RunResult) -> f64) -> Estimate {
    Estimate::from_replicas(&runs.iter().map(f).collect::<Vec<_>>())
}

#[test]
fn vmax1_gap_jam_flux_and_jammed_fraction_agree_with_the_exact_finite_ring() {
    for c in [0.1, 0.3, 0.5, 0.7, 0.9] {
        let (c, runs) = replicas(c);
        let n = (c * L as f64).round() as u64;
        let exact = FiniteRing::new(L, n, P).unwrap();
        // Scalars are means over all samples: their replica spread is the error.
        assert_agrees(
            &format!("flux c={c}"),
            scalar(&runs, |r| r.flux()),
            exact.flux(),
            1,
        );
        assert_agrees(
            &format!("jammed fraction c={c}"),
            scalar(&runs, |r| r.jammed_fraction()),
            exact.jammed_fraction(),
            1,
        );
        let gaps: Vec<&Histogram> = runs.iter().map(|r| &r.gap).collect();
        let n_gaps = gaps.iter().map(|h| h.total()).sum();
        for (j, e) in histogram_estimates(&gaps, 40).into_iter().enumerate() {
            assert_agrees(&format!("P(gap={j}) c={c}"), e, exact.gap(j as u64), n_gaps);
        }
        let jams: Vec<&Histogram> = runs.iter().map(|r| &r.jam).collect();
        let n_jams = jams.iter().map(|h| h.total()).sum();
        for (k, e) in histogram_estimates(&jams, 40).into_iter().enumerate() {
            let want = exact.jam_distance(k as u64);
            assert_agrees(&format!("P~(k={k}) c={c}"), e, want, n_jams);
        }
        // §4.1's claim, tested: the jammed fraction is not P̃(0).
        let p0 = histogram_estimates(&jams, 0)[0];
        let frac = scalar(&runs, |r| r.jammed_fraction());
        assert!(
            (frac.mean - p0.mean).abs() > 10.0 * (frac.stderr + p0.stderr),
            "c={c}"
        );
    }
}

#[test]
fn asep_gap_distribution_is_geometric() {
    // Exact on the finite ring (uniform measure), and c(1−c)^j within O(1/L) of it.
    use nasch_theory::{asep::gap_finite_ring, mean_field};
    let (l, n) = (20_000u64, 6_000u64);
    let runs: Vec<RunResult> = (0..REPLICAS)
        .into_par_iter()
        .map(|s| {
            run(&RunParams {
                model: Model::Asep,
                length: l,
                vehicles: n,
                warmup: 200,
                steps: 2_000,
                sample_every: 20,
                seed: 5,
                stream: s,
                detectors: None,
                initial: Initial::Random,
                boundary: nasch_core::Boundary::Ring,
                zones: Vec::new(),
                observe: Default::default(),
                lanes: Default::default(),
                slow_vehicles: None,
            })
            .unwrap()
        })
        .collect();
    let gaps: Vec<&Histogram> = runs.iter().map(|r| &r.gap).collect();
    for (j, e) in histogram_estimates(&gaps, 25).into_iter().enumerate() {
        let exact = gap_finite_ring(l, n, j as u64).unwrap();
        assert!(
            (e.mean - exact).abs() <= 5.0 * e.stderr,
            "j={j}: {e:?} vs {exact}"
        );
        let mf = mean_field::gap(0.3, j as u64).unwrap();
        assert!(
            (e.mean - mf).abs() <= 5.0 * e.stderr + 1.0 / l as f64,
            "j={j}: {e:?} vs {mf}"
        );
    }
    // ASEP flux on a ring: c(1−c) L/(L−1) per time unit.
    let f = scalar(&runs, |r| r.flux());
    let c = 0.3;
    assert_agrees("ASEP flux", f, c * (1.0 - c), 1);
}

/// The multi-spin engine (bit-level NaSch `vmax = 1`, its own random draws) against the exact
/// finite ring, as the car-oriented engine above: flux, jammed fraction and gap distribution
/// within 5 σ of 16 replicas, at dyadic and non-dyadic `p`, on a ring that ends inside a word.
#[test]
fn multispin_vmax1_agrees_with_the_exact_finite_ring() {
    use nasch_core::multispin;
    let l = 10_001;
    for (c, p) in [(0.1, 0.5), (0.5, 0.5), (0.5, 0.3), (0.8, 0.75)] {
        let n = (c * l as f64).round() as u64;
        let runs: Vec<_> = (0..REPLICAS)
            .into_par_iter()
            .map(|s| {
                multispin::run(&RunParams {
                    model: Model::Nasch { vmax: 1, p },
                    length: l,
                    vehicles: n,
                    warmup: 2_000,
                    steps: 20_000,
                    sample_every: 10,
                    seed: 12,
                    stream: s,
                    detectors: None,
                    initial: Initial::Random,
                    boundary: nasch_core::Boundary::Ring,
                    zones: Vec::new(),
                    observe: Default::default(),
                    lanes: Default::default(),
                    slow_vehicles: None,
                })
                .unwrap()
            })
            .collect();
        let exact = FiniteRing::new(l, n, p).unwrap();
        let est = |f: &dyn Fn(&multispin::BitRunResult) -> f64| {
            Estimate::from_replicas(&runs.iter().map(f).collect::<Vec<_>>())
        };
        assert_agrees(
            &format!("flux c={c} p={p}"),
            est(&|r| r.flux()),
            exact.flux(),
            1,
        );
        assert_agrees(
            &format!("jammed fraction c={c} p={p}"),
            est(&|r| r.jammed_fraction()),
            exact.jammed_fraction(),
            1,
        );
        let gaps: Vec<&Histogram> = runs.iter().map(|r| &r.gap).collect();
        let n_gaps = gaps.iter().map(|h| h.total()).sum();
        for (j, e) in histogram_estimates(&gaps, 40).into_iter().enumerate() {
            let what = format!("P(gap={j}) c={c} p={p}");
            assert_agrees(&what, e, exact.gap(j as u64), n_gaps);
        }
    }
}

/// The open road of `nasch_core::open` against the exact stationary state of its own road of 8
/// sites (`nasch_theory::open_road::OpenChain`, every configuration): current and the occupation
/// of every site within `5 σ` over 16 replicas, in each phase and on the first-order line.
#[test]
fn the_open_road_agrees_with_its_exact_stationary_state() {
    use nasch_core::open::OpenBoundary;
    use nasch_core::Boundary;
    use nasch_theory::open_road::OpenChain;
    const SITES: usize = 8;
    const STEPS: u64 = 50_000;
    for (alpha, beta, p) in [
        (0.2, 0.8, 0.25),
        (0.8, 0.3, 0.25),
        (0.8, 0.8, 0.25),
        (0.3, 0.3, 0.5),
    ] {
        let exact = OpenChain::new(SITES, alpha, beta, p).unwrap();
        let runs: Vec<_> = (0..REPLICAS)
            .into_par_iter()
            .map(|s| {
                let r = nasch_core::run(&RunParams {
                    model: Model::Nasch { vmax: 1, p },
                    length: SITES as u64,
                    vehicles: 0,
                    warmup: 1_000,
                    steps: STEPS,
                    sample_every: 1,
                    seed: 3,
                    stream: s,
                    detectors: None,
                    initial: Initial::Random,
                    boundary: Boundary::Open(OpenBoundary {
                        alpha,
                        beta,
                        first_site: 1,
                        sites: SITES as u64,
                    }),
                    zones: Vec::new(),
                    observe: Default::default(),
                    lanes: Default::default(),
                    slow_vehicles: None,
                })
                .unwrap();
                *r.open.unwrap()
            })
            .collect();
        let at = format!("alpha {alpha}, beta {beta}, p {p}");
        let observations = REPLICAS * STEPS;
        let current =
            Estimate::from_replicas(&runs.iter().map(|r| r.current()).collect::<Vec<_>>());
        assert_agrees(
            &format!("{at}: current"),
            current,
            exact.current(),
            observations,
        );
        for (i, &rho) in exact.profile().iter().enumerate() {
            let site: Vec<f64> = runs
                .iter()
                .map(|r| r.occupied[i] as f64 / r.steps as f64)
                .collect();
            let mc = Estimate::from_replicas(&site);
            assert_agrees(&format!("{at}: site {}", i + 1), mc, rho, observations);
        }
    }
}

/// A small ring with zones of their own `p` (a slippery stretch and a dry one) against its
/// exact stationary state ([`nasch_theory::zoned_ring`]): the flux within `5 σ`, σ the
/// standard error over 16 replicas; the exact fluxes of the same ring without zones, and with
/// the zones' `p` swapped, lie far outside that (so the check can tell a zone's `p` apart).
#[test]
fn a_ring_with_zones_agrees_with_its_exact_stationary_state() {
    use nasch_core::Zone;
    use nasch_theory::zoned_ring::ZonedRing;
    let (l, n, p) = (12u64, 5u64, 0.25);
    let zones = vec![
        Zone {
            first_site: 4,
            sites: 4,
            p: Some(0.8),
            vmax: None,
        },
        Zone {
            first_site: 10,
            sites: 2,
            p: Some(0.05),
            vmax: Some(1),
        },
    ];
    let mut sites = vec![p; l as usize];
    for z in &zones {
        for x in z.first_site - 1..z.first_site - 1 + z.sites {
            sites[x as usize] = z.p.unwrap();
        }
    }
    let exact = ZonedRing::solve(n as usize, &sites).unwrap();
    let runs: Vec<RunResult> = (0..REPLICAS)
        .into_par_iter()
        .map(|s| {
            run(&RunParams {
                model: Model::Nasch { vmax: 1, p },
                length: l,
                vehicles: n,
                warmup: 1_000,
                steps: 100_000,
                sample_every: 1,
                seed: 36,
                stream: s,
                detectors: None,
                initial: Initial::Random,
                boundary: nasch_core::Boundary::Ring,
                zones: zones.clone(),
                observe: Default::default(),
                lanes: Default::default(),
                slow_vehicles: None,
            })
            .unwrap()
        })
        .collect();
    let mc = scalar(&runs, |r| r.flux());
    // A flux is seen every step by every replica: its standard error needs no counting floor.
    let diff = (mc.mean - exact.flux()).abs();
    assert!(
        diff <= 5.0 * mc.stderr,
        "flux of the zoned ring: MC {:.6} ± {:.6}, exact {:.6}, {:.1} σ",
        mc.mean,
        mc.stderr,
        exact.flux(),
        diff / mc.stderr
    );
    let plain = ZonedRing::solve(n as usize, &vec![p; l as usize]).unwrap();
    let mut swapped = sites.clone();
    for x in swapped.iter_mut() {
        if *x == 0.8 {
            *x = 0.05;
        } else if *x == 0.05 {
            *x = 0.8;
        }
    }
    let swapped = ZonedRing::solve(n as usize, &swapped).unwrap();
    for other in [plain.flux(), swapped.flux()] {
        assert!(
            (other - exact.flux()).abs() > 20.0 * mc.stderr,
            "{other} vs {}",
            exact.flux()
        );
    }
}

/// An open road with a slippery zone against its exact chain ([`OpenChain::zoned`], every
/// configuration of 10 sites): the current and the occupation of every site within `5 σ`
/// over 16 replicas, in the entry-limited and the zone-limited regime; the road without its
/// zone has a current far outside that.
///
/// [`OpenChain::zoned`]: nasch_theory::open_road::OpenChain::zoned
#[test]
fn an_open_road_with_a_zone_agrees_with_its_exact_stationary_state() {
    use nasch_core::open::OpenBoundary;
    use nasch_core::{Boundary, Zone};
    use nasch_theory::open_road::OpenChain;
    const SITES: usize = 10;
    const STEPS: u64 = 50_000;
    let p = 0.25;
    let zone = Zone {
        first_site: 4,
        sites: 4,
        p: Some(0.8),
        vmax: None,
    };
    let mut sites = vec![p; SITES];
    sites[3..7].fill(0.8);
    for (alpha, beta) in [(0.1, 0.9), (0.9, 0.9)] {
        let exact = OpenChain::zoned(alpha, beta, &sites).unwrap();
        let runs: Vec<_> = (0..REPLICAS)
            .into_par_iter()
            .map(|s| {
                let r = nasch_core::run(&RunParams {
                    model: Model::Nasch { vmax: 1, p },
                    length: SITES as u64,
                    vehicles: 0,
                    warmup: 1_000,
                    steps: STEPS,
                    sample_every: 1,
                    seed: 36,
                    stream: s,
                    detectors: None,
                    initial: Initial::Random,
                    boundary: Boundary::Open(OpenBoundary {
                        alpha,
                        beta,
                        first_site: 1,
                        sites: SITES as u64,
                    }),
                    zones: vec![zone],
                    observe: Default::default(),
                    lanes: Default::default(),
                    slow_vehicles: None,
                })
                .unwrap();
                *r.open.unwrap()
            })
            .collect();
        let at = format!("alpha {alpha}, beta {beta}, zone at p 0.8");
        let observations = REPLICAS * STEPS;
        let current =
            Estimate::from_replicas(&runs.iter().map(|r| r.current()).collect::<Vec<_>>());
        assert_agrees(
            &format!("{at}: current"),
            current,
            exact.current(),
            observations,
        );
        let plain = OpenChain::new(SITES, alpha, beta, p).unwrap().current();
        assert!(
            (plain - exact.current()).abs() > 20.0 * current.stderr,
            "{at}: {plain}"
        );
        for (i, &rho) in exact.profile().iter().enumerate() {
            let site: Vec<f64> = runs
                .iter()
                .map(|r| r.occupied[i] as f64 / r.steps as f64)
                .collect();
            let mc = Estimate::from_replicas(&site);
            assert_agrees(&format!("{at}: site {}", i + 1), mc, rho, observations);
        }
    }
}
