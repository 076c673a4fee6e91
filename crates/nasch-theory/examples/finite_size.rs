//! Measures the finite-ring difference between NaSch vmax = 1 Monte Carlo and the L → ∞ theory:
//! `L × (MC − theory)` for the flux, P(gap = 0) and P̃(k = 1) at several L. A constant column
//! means an O(1/L) difference (and an exact theory as L → ∞); its size bounds the allowance the
//! engine-vs-theory tests add to their error bars.
//!
//! `cargo run --release -p nasch-theory --example finite_size`
use nasch_core::*;
use nasch_theory::*;
fn main() {
    for &l in &[50u64, 100, 200, 400] {
        for &c in &[0.1, 0.5, 0.9] {
            let n = (c * l as f64).round() as u64;
            let c = n as f64 / l as f64;
            let reps: Vec<RunResult> = (0..16)
                .map(|s| {
                    run(&RunParams {
                        model: Model::Nasch { vmax: 1, p: 0.5 },
                        length: l,
                        vehicles: n,
                        warmup: 10000,
                        steps: 2_000_000,
                        sample_every: 1,
                        seed: 3,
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
            let f = Estimate::from_replicas(&reps.iter().map(|r| r.flux()).collect::<Vec<_>>());
            let g: Vec<&Histogram> = reps.iter().map(|r| &r.gap).collect();
            let j: Vec<&Histogram> = reps.iter().map(|r| &r.jam).collect();
            let ge = histogram_estimates(&g, 5);
            let je = histogram_estimates(&j, 5);
            let tg = two_cluster::gap(c, 0.5, 0).unwrap();
            let tj = jams::distance(c, 0.5, 1).unwrap();
            let tf = two_cluster::flux(c, 0.5).unwrap();
            println!("L={l} c={c}: flux L*dev={:.3} (se*L {:.3}) gap0 L*dev={:.3} (se*L {:.3}) jam1 L*dev={:.3} (se*L {:.3})",
                (f.mean - tf) * l as f64, f.stderr * l as f64, (ge[0].mean - tg) * l as f64, ge[0].stderr * l as f64, (je[1].mean - tj) * l as f64, je[1].stderr * l as f64);
        }
    }
}
