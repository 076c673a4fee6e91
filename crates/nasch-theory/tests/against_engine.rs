//! The theory against the `nasch-core` engine, NaSch `vmax = 1`, `p = 0.5`.
//!
//! Tolerance: `5 σ + 1/L`. σ is the standard error over 16 independent replicas. `1/L` allows
//! for the finite-ring difference: the example `finite_size` measures `L × (MC − theory)` at
//! L = 50…400 and finds it constant (an O(1/L) difference), at most 0.56 in size for the flux,
//! P(j = 0) and P̃(k = 1) at c = 0.1, 0.5, 0.9.

use nasch_core::{histogram_estimates, run, Estimate, Histogram, Model, RunParams, RunResult};
use nasch_theory::{jams::JamDistance, two_cluster};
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
            })
            .unwrap()
        })
        .collect();
    (n as f64 / L as f64, runs)
}

fn assert_agrees(what: &str, mc: Estimate, theory: f64) {
    let tol = 5.0 * mc.stderr + 1.0 / L as f64;
    assert!(
        (mc.mean - theory).abs() <= tol,
        "{what}: MC {:.6} ± {:.6}, theory {theory:.6}, |diff| {:.2e} > tolerance {tol:.2e}",
        mc.mean,
        mc.stderr,
        (mc.mean - theory).abs()
    );
}

fn scalar(runs: &[RunResult], f: impl Fn(&RunResult) -> f64) -> Estimate {
    Estimate::from_replicas(&runs.iter().map(f).collect::<Vec<_>>())
}

#[test]
fn vmax1_gap_jam_flux_and_jammed_fraction_agree_with_two_cluster_theory() {
    for c in [0.1, 0.3, 0.5, 0.7, 0.9] {
        let (c, runs) = replicas(c);
        assert_agrees(
            &format!("flux c={c}"),
            scalar(&runs, |r| r.flux()),
            two_cluster::flux(c, P).unwrap(),
        );
        assert_agrees(
            &format!("jammed fraction c={c}"),
            scalar(&runs, |r| r.jammed_fraction()),
            two_cluster::jammed_fraction(c, P).unwrap(),
        );
        let gaps: Vec<&Histogram> = runs.iter().map(|r| &r.gap).collect();
        for (j, e) in histogram_estimates(&gaps, 40).into_iter().enumerate() {
            assert_agrees(
                &format!("P(gap={j}) c={c}"),
                e,
                two_cluster::gap(c, P, j as u64).unwrap(),
            );
        }
        let jams: Vec<&Histogram> = runs.iter().map(|r| &r.jam).collect();
        let d = JamDistance::new(c, P).unwrap();
        for (k, e) in histogram_estimates(&jams, 40).into_iter().enumerate() {
            assert_agrees(&format!("P~(k={k}) c={c}"), e, d.probability(k as u64));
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
    assert_agrees("ASEP flux", f, c * (1.0 - c));
}
