//! The analytic results against each other and against their defining identities.

use nasch_theory::jams::{JamDistance, State};
use nasch_theory::{distribution, mean_field, two_cluster, Observable, Theory};

const DENSITIES: [f64; 9] = [0.02, 0.1, 0.2, 0.33, 0.5, 0.6, 0.75, 0.9, 0.98];
const PS: [f64; 7] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.9, 1.0];

/// Terms until the geometric tail is below 1e-17 of the total: (1 − c)^j < 1e-17.
fn terms(c: f64) -> u64 {
    (17.0 * std::f64::consts::LN_10 / c.min(1.0 - c)).ceil() as u64 + 10
}

fn sum_and_mean(f: impl Fn(u64) -> f64, n: u64) -> (f64, f64) {
    let (mut s, mut m) = (0.0, 0.0);
    for k in 0..n {
        let v = f(k);
        s += v;
        m += k as f64 * v;
    }
    (s, m)
}

#[test]
fn gap_distributions_sum_to_one_with_mean_gap_1_minus_c_over_c() {
    for &c in &DENSITIES {
        let n = terms(c) * 3;
        let (s, m) = sum_and_mean(|j| mean_field::gap(c, j).unwrap(), n);
        assert!((s - 1.0).abs() < 1e-12, "mean field c={c}: sum {s}");
        assert!(
            (m - (1.0 - c) / c).abs() < 1e-10 * (1.0 - c) / c,
            "mean field c={c}: mean {m}"
        );
        for &p in &PS {
            let (s, m) = sum_and_mean(|j| two_cluster::gap(c, p, j).unwrap(), n);
            assert!((s - 1.0).abs() < 1e-12, "2-cluster c={c} p={p}: sum {s}");
            assert!(
                (m - (1.0 - c) / c).abs() < 1e-10 * (1.0 - c) / c,
                "c={c} p={p}: {m}"
            );
        }
    }
}

#[test]
fn jam_distances_sum_to_one_with_mean_spacing_of_jammed_vehicles() {
    // The mean distance between successive jammed vehicles is 1/ρ_jam − 1, ρ_jam = c − J.
    for &c in &DENSITIES {
        for &p in &PS {
            let Ok(d) = JamDistance::new(c, p) else {
                assert!(p == 0.0 && c <= 0.5, "only the jam-free case is excluded");
                continue;
            };
            let rho = two_cluster::jammed_density(c, p).unwrap();
            let (l1, _) = d.eigenvalues();
            let n = ((17.0 * std::f64::consts::LN_10 / -(l1.ln())).ceil() as u64 + 10).max(100);
            let (s, m) = sum_and_mean(|k| d.probability(k), n * 2);
            assert!((s - 1.0).abs() < 1e-12, "c={c} p={p}: sum {s}");
            let expect = 1.0 / rho - 1.0;
            assert!(
                (m - expect).abs() < 1e-9 * expect.max(1.0),
                "c={c} p={p}: {m} vs {expect}"
            );
        }
    }
}

#[test]
fn closed_form_equals_transfer_matrix_product() {
    for &c in &DENSITIES {
        for &p in &[0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0] {
            let d = JamDistance::new(c, p).unwrap();
            let by_t = d.by_transfer_matrix(500);
            for (k, &t) in by_t.iter().enumerate() {
                let closed = d.probability(k as u64);
                assert!(
                    (closed - t).abs() < 1e-12,
                    "c={c} p={p} k={k}: {closed} vs {t}"
                );
            }
        }
    }
}

#[test]
fn closed_form_conditionals_eqs_28_to_36_match_cluster_products() {
    use State::*;
    for &c in &DENSITIES {
        for &p in &[0.05, 0.5, 0.95, 1.0] {
            let d = JamDistance::new(c, p).unwrap();
            for a in [Moving, Empty, Jammed] {
                if p == 1.0 && a == Moving {
                    continue; // no vehicle moves at p = 1
                }
                let row: f64 = [Moving, Empty, Jammed]
                    .iter()
                    .map(|&b| d.conditional(a, b))
                    .sum();
                assert!((row - 1.0).abs() < 1e-14);
                for b in [Moving, Empty, Jammed] {
                    let (x, y) = (d.conditional(a, b), d.conditional_closed_form(a, b));
                    assert!(
                        (x - y).abs() < 1e-12,
                        "c={c} p={p} {a:?}->{b:?}: {x} vs {y}"
                    );
                }
            }
            let joint_sum: f64 = [Moving, Empty, Jammed]
                .iter()
                .flat_map(|&a| [Moving, Empty, Jammed].map(|b| d.joint(a, b)))
                .sum();
            assert!((joint_sum - 1.0).abs() < 1e-14);
        }
    }
}

/// Number of strict local maxima of a sequence (plateaus count once).
fn maxima(v: &[f64]) -> usize {
    let mut count = 0;
    let mut rising = true;
    for w in v.windows(2) {
        if w[1] < w[0] && rising {
            count += 1;
            rising = false;
        } else if w[1] > w[0] {
            rising = true;
        }
    }
    count + rising as usize
}

#[test]
fn gap_distributions_have_one_maximum_for_every_c_and_p() {
    // §3.2: neither Eq. (2) nor Eq. (12) has two peaks, at any c or p.
    for i in 1..100 {
        let c = i as f64 / 100.0;
        let n = 400;
        let mf: Vec<f64> = (0..n).map(|j| mean_field::gap(c, j).unwrap()).collect();
        assert_eq!(maxima(&mf), 1, "mean field c={c}");
        for k in 0..=20 {
            let p = k as f64 / 20.0;
            let tc: Vec<f64> = (0..n).map(|j| two_cluster::gap(c, p, j).unwrap()).collect();
            assert_eq!(maxima(&tc), 1, "2-cluster c={c} p={p}");
        }
    }
}

#[test]
fn jammed_fraction_is_not_the_zero_distance_probability() {
    // §4.1 claims P̃(0) is the jammed fraction; it is P(gap = 0) instead (crate docs, item 1).
    let (c, p) = (0.5, 0.5);
    let d = JamDistance::new(c, p).unwrap();
    let frac = two_cluster::jammed_fraction(c, p).unwrap();
    assert!((d.probability(0) - two_cluster::gap(c, p, 0).unwrap()).abs() < 1e-15);
    assert!((frac - d.probability(0) - p * two_cluster::y(c, p).unwrap() / c).abs() < 1e-15);
    assert!((d.probability(0) - 0.414_213_562_373_095).abs() < 1e-12);
    assert!((frac - 0.707_106_781_186_547_5).abs() < 1e-12);
}

#[test]
fn limits_give_numbers_not_nan() {
    for &c in &[1e-12, 1e-6, 0.5, 1.0 - 1e-6, 1.0 - 1e-12] {
        for &p in &[0.0, 1e-15, 1e-6, 0.5, 1.0 - 1e-9, 1.0] {
            let y = two_cluster::y(c, p).unwrap();
            assert!(y.is_finite() && y >= 0.0);
            assert!(two_cluster::flux(c, p).unwrap().is_finite());
            assert!(two_cluster::jammed_fraction(c, p).unwrap().is_finite());
            for j in [0, 1, 5, 1000] {
                assert!(
                    two_cluster::gap(c, p, j).unwrap().is_finite(),
                    "c={c} p={p} j={j}"
                );
                assert!(mean_field::gap(c, j).unwrap().is_finite());
            }
            if let Ok(d) = JamDistance::new(c, p) {
                for k in [0, 1, 2, 50, 100_000] {
                    let v = d.probability(k);
                    assert!(v.is_finite() && v >= -1e-15, "c={c} p={p} k={k}: {v}");
                }
            }
        }
    }
    // p → 1: no correlations left, Eq. (12) → Eq. (2).
    for j in 0..20 {
        let a = two_cluster::gap(0.3, 1.0, j).unwrap();
        let b = mean_field::gap(0.3, j).unwrap();
        assert!((a - b).abs() < 1e-15);
    }
}

#[test]
fn outside_the_domain_is_an_error() {
    for c in [0.0, 1.0, -0.1, 1.1, f64::NAN] {
        assert_eq!(mean_field::gap(c, 0).unwrap_err().parameter(), "c");
        assert_eq!(two_cluster::y(c, 0.5).unwrap_err().parameter(), "c");
    }
    for p in [-0.01, 1.01, f64::NAN] {
        assert_eq!(two_cluster::gap(0.3, p, 0).unwrap_err().parameter(), "p");
    }
    assert_eq!(JamDistance::new(0.3, 0.0).unwrap_err().parameter(), "p");
    let e = distribution(Theory::TwoCluster { p: 0.5 }, Observable::Gap, 5, 0.1, 10).unwrap_err();
    assert_eq!(e.parameter(), "vmax");
    assert!(e.to_string().contains("vmax = 1"));
    assert!(distribution(Theory::MeanField, Observable::JamDistance, 1, 0.1, 10).is_err());
    assert_eq!(
        distribution(Theory::MeanField, Observable::Gap, 5, 0.1, 10)
            .unwrap()
            .len(),
        11
    );
}

#[test]
fn asep_finite_ring_tends_to_mean_field() {
    use nasch_theory::asep::gap_finite_ring;
    let (l, n) = (200u64, 50u64);
    let s: f64 = (0..l).map(|j| gap_finite_ring(l, n, j).unwrap()).sum();
    assert!((s - 1.0).abs() < 1e-12);
    let m: f64 = (0..l)
        .map(|j| j as f64 * gap_finite_ring(l, n, j).unwrap())
        .sum();
    assert!((m - (l - n) as f64 / n as f64).abs() < 1e-10);
    let (l, n) = (1_000_000u64, 300_000u64);
    for j in 0..30 {
        let a = gap_finite_ring(l, n, j).unwrap();
        let b = mean_field::gap(0.3, j).unwrap();
        // Finite-ring correction: relative O(j²/L) for the tail, O(1/L) at small j.
        let tol = 5.0 * (1.0 + (j * j) as f64) / l as f64 * b;
        assert!((a - b).abs() < tol, "j={j}: {a} vs {b}");
    }
}

#[test]
fn comf_for_vmax_1_is_eq_12() {
    use nasch_theory::comf::Comf;
    // (Low density with small p converges slowly: c = 0.05, p = 0.1 takes 2·10^5 iterations.)
    for c in [0.2, 0.5, 0.8] {
        for p in [0.25, 0.5, 0.9] {
            let m = Comf::solve(1, c, p).unwrap();
            for j in 0..40 {
                let eq12 = two_cluster::gap(c, p, j).unwrap();
                assert!(
                    (m.gap(j) - eq12).abs() < 1e-10,
                    "c={c} p={p} j={j}: COMF {} vs Eq. 12 {eq12}",
                    m.gap(j)
                );
            }
            let j = two_cluster::flux(c, p).unwrap();
            assert!(
                (m.flux() - j).abs() < 1e-10,
                "c={c} p={p}: {} vs {j}",
                m.flux()
            );
            assert!(m.lost_mass().abs() < 1e-9, "{}", m.lost_mass());
        }
    }
}

#[test]
fn a_stopped_solve_ends_with_stopped_and_an_unstopped_one_is_solve() {
    use nasch_theory::{solve, solve_until, DomainError, Theory};
    use std::sync::atomic::AtomicBool;
    let stopped = AtomicBool::new(true);
    for theory in [
        Theory::Comf { p: 0.5 },
        Theory::Comf2 { p: 0.5 },
        Theory::NCluster { p: 0.5, n: 3 },
    ] {
        let e = solve_until(theory, 2, 0.2, &stopped).unwrap_err();
        assert_eq!(e, DomainError::Stopped, "{theory:?}");
        let free = solve_until(theory, 2, 0.2, &AtomicBool::new(false))
            .unwrap()
            .unwrap();
        let plain = solve(theory, 2, 0.2).unwrap().unwrap();
        let curve = |s: &nasch_theory::Solved| s.curve(nasch_theory::Observable::Gap, 20).p;
        assert_eq!(curve(&free), curve(&plain), "{theory:?}");
    }
}
