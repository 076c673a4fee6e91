//! The finite-ring results against the full Markov chain: for every ring of `L ≤ 10` sites,
//! every `N` and several `p`, the exact transition matrix of the parallel update on all `C(L, N)`
//! configurations, its stationary vector by Gaussian elimination, and from it the gap and
//! jam-distance distributions, the flux and the jammed fraction, to 1e-12.

use nasch_theory::finite_ring::FiniteRing;

/// Configurations of `n` vehicles on `l` sites, as bit masks.
fn configurations(l: u32, n: u32) -> Vec<u32> {
    (0u32..1 << l).filter(|c| c.count_ones() == n).collect()
}

/// Site `i`'s neighbour ahead on the ring.
fn ahead(i: u32, l: u32) -> u32 {
    (i + 1) % l
}

/// The vehicles that can move (the site ahead is empty).
fn movable(c: u32, l: u32) -> Vec<u32> {
    (0..l)
        .filter(|&i| c >> i & 1 == 1 && c >> ahead(i, l) & 1 == 0)
        .collect()
}

/// Every outcome of one step from `c`: (probability, moved vehicles' old sites, new config).
fn outcomes(c: u32, l: u32, p: f64) -> Vec<(f64, Vec<u32>, u32)> {
    let a = movable(c, l);
    (0u32..1 << a.len())
        .map(|s| {
            let moved: Vec<u32> = (0..a.len())
                .filter(|&j| s >> j & 1 == 1)
                .map(|j| a[j])
                .collect();
            let k = moved.len() as i32;
            let prob = (1.0 - p).powi(k) * p.powi(a.len() as i32 - k);
            let mut d = c;
            for &i in &moved {
                d &= !(1 << i);
            }
            for &i in &moved {
                d |= 1 << ahead(i, l);
            }
            (prob, moved, d)
        })
        .collect()
}

/// The stationary vector of the chain on `configs`: `π (T − I) = 0`, `Σ π = 1`.
fn stationary(configs: &[u32], l: u32, p: f64) -> Vec<f64> {
    let n = configs.len();
    let index = |c: u32| configs.binary_search(&c).unwrap();
    // Row i of `a` is the balance equation of state i: Σ_j π_j T[j][i] − π_i = 0.
    let mut a = vec![vec![0.0; n + 1]; n];
    for (j, &c) in configs.iter().enumerate() {
        for (prob, _, d) in outcomes(c, l, p) {
            a[index(d)][j] += prob;
        }
        a[j][j] -= 1.0;
    }
    // One balance equation is redundant: replace it by the normalisation.
    a[n - 1] = vec![1.0; n + 1];
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, pivot);
        let pivot_row = a[col].clone();
        for (row, r) in a.iter_mut().enumerate() {
            let f = r[col] / pivot_row[col];
            if row != col && f != 0.0 {
                for (x, y) in r[col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * y;
                }
            }
        }
    }
    (0..n).map(|i| a[i][n] / a[i][i]).collect()
}

/// Empty sites ahead of the vehicle at `i`.
fn gap(c: u32, i: u32, l: u32) -> u32 {
    let mut g = 0;
    let mut j = ahead(i, l);
    while c >> j & 1 == 0 && g < l {
        g += 1;
        j = ahead(j, l);
    }
    g
}

/// What the chain says: gap distribution, jam-distance distribution, flux, jammed fraction.
struct Brute {
    gap: Vec<f64>,
    jam: Vec<f64>,
    flux: f64,
    jammed: f64,
}

fn brute(l: u32, n: u32, p: f64) -> Brute {
    let configs = configurations(l, n);
    let pi = stationary(&configs, l, p);
    let (mut gap_h, mut jam_h) = (vec![0.0; l as usize], vec![0.0; l as usize]);
    let (mut moves, mut jammed) = (0.0, 0.0);
    for (&c, &w) in configs.iter().zip(&pi) {
        for i in (0..l).filter(|&i| c >> i & 1 == 1) {
            gap_h[gap(c, i, l) as usize] += w / n as f64;
        }
        for (prob, moved, _) in outcomes(c, l, p) {
            let weight = w * prob;
            moves += weight * moved.len() as f64;
            // Jammed vehicles do not move: their distances are read off `c`.
            let jam: Vec<u32> = (0..l)
                .filter(|&i| c >> i & 1 == 1 && !moved.contains(&i))
                .collect();
            jammed += weight * jam.len() as f64;
            for (k, &i) in jam.iter().enumerate() {
                let next = jam[(k + 1) % jam.len()];
                let d = if jam.len() == 1 {
                    l - 1
                } else {
                    (next + l - i) % l - 1
                };
                jam_h[d as usize] += weight;
            }
        }
    }
    let jam_total: f64 = jam_h.iter().sum();
    Brute {
        gap: gap_h,
        jam: jam_h
            .iter()
            .map(|x| if jam_total > 0.0 { x / jam_total } else { 0.0 })
            .collect(),
        flux: moves / l as f64,
        jammed: jammed / n as f64,
    }
}

#[test]
fn every_ring_up_to_10_sites_matches_its_full_markov_chain() {
    let mut worst = 0.0f64;
    for l in 1..=10u32 {
        for n in 1..=l {
            // (p = 1: every configuration is absorbing, the chain has no unique answer.)
            for p in [0.1, 0.25, 0.5, 0.75, 0.9] {
                let b = brute(l, n, p);
                let r = FiniteRing::new(l as u64, n as u64, p).unwrap();
                let mut check = |what: &str, x: f64, exact: f64| {
                    let d = (x - exact).abs();
                    worst = worst.max(d);
                    assert!(d < 1e-12, "L={l} N={n} p={p} {what}: {x} vs chain {exact}");
                };
                for k in 0..l as u64 {
                    check("gap", r.gap(k), b.gap[k as usize]);
                    check("jam distance", r.jam_distance(k), b.jam[k as usize]);
                }
                check("flux", r.flux(), b.flux);
                check("jammed fraction", r.jammed_fraction(), b.jammed);
            }
        }
    }
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn the_stationary_weight_is_p_to_minus_the_number_of_car_clusters() {
    for (l, n, p) in [(9u32, 4u32, 0.3), (10, 5, 0.7), (8, 2, 0.5)] {
        let configs = configurations(l, n);
        let pi = stationary(&configs, l, p);
        let w: Vec<f64> = configs
            .iter()
            .map(|&c| p.powi(-(movable(c, l).len() as i32)))
            .collect();
        let z: f64 = w.iter().sum();
        for (a, b) in pi.iter().zip(&w) {
            assert!((a - b / z).abs() < 1e-13, "L={l} N={n}: {a} vs {}", b / z);
        }
    }
}

#[test]
fn large_rings_are_normalised_and_tend_to_the_infinite_ring() {
    // L = 10^5: the distributions sum to 1, and differ from Eqs. (12), (49)-(50) by O(1/L).
    let (l, n, p) = (100_000u64, 30_000u64, 0.5);
    let r = FiniteRing::new(l, n, p).unwrap();
    let gaps: f64 = r.gap_distribution(200).iter().sum();
    assert!((gaps - 1.0).abs() < 1e-9, "{gaps}");
    let jams: f64 = r.jam_distance_distribution(400).iter().sum();
    assert!((jams - 1.0).abs() < 1e-9, "{jams}");
    let c = n as f64 / l as f64;
    let flux_inf = nasch_theory::two_cluster::flux(c, p).unwrap();
    let d = (r.flux() - flux_inf).abs();
    assert!(
        d > 0.0 && d < 1.0 / l as f64,
        "flux {} vs {flux_inf}",
        r.flux()
    );
    let jd = nasch_theory::jams::JamDistance::new(c, p).unwrap();
    for k in 0..20 {
        assert!(
            (r.jam_distance(k) - jd.probability(k)).abs() < 2.0 / l as f64,
            "k = {k}"
        );
        let g = nasch_theory::two_cluster::gap(c, p, k).unwrap();
        assert!((r.gap(k) - g).abs() < 2.0 / l as f64, "j = {k}");
    }
    // The example of theory-notes.md: L = 1000, N = 300, p = 0.5.
    let small = FiniteRing::new(1000, 300, 0.5).unwrap();
    assert!((small.flux() - 0.119302).abs() < 1e-6, "{}", small.flux());
}

#[test]
fn bad_parameters_are_domain_errors() {
    assert_eq!(
        FiniteRing::new(0, 1, 0.5).unwrap_err().parameter(),
        "length"
    );
    assert_eq!(
        FiniteRing::new(10, 0, 0.5).unwrap_err().parameter(),
        "vehicles"
    );
    assert_eq!(
        FiniteRing::new(10, 11, 0.5).unwrap_err().parameter(),
        "vehicles"
    );
    for p in [0.0, -0.1, 1.5, f64::NAN] {
        assert_eq!(FiniteRing::new(10, 3, p).unwrap_err().parameter(), "p");
    }
}
