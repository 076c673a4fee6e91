//! Time headways of NaSch vmax = 1: the chain of `nasch_theory::time_headway` against the engine
//! (16 replicas, detectors on every bond), bin by bin in standard errors.
//! `cargo run --release -p nasch-theory --example time_headway [L [c p]]` (default L = 10^4 and
//! four (c, p)).

use nasch_core::{run, Estimate, Initial, Model, RunParams};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("numbers: L [c p]"))
        .collect();
    let length = args.first().map_or(10_000, |&l| l as u64);
    let cases = match args.as_slice() {
        [_, c, p] => vec![(*c, *p)],
        _ => vec![(0.1, 0.5), (0.5, 0.5), (0.9, 0.5), (0.3, 0.25)],
    };
    for (c, p) in cases {
        let runs: Vec<_> = (0..16)
            .map(|s| {
                run(&RunParams {
                    model: Model::Nasch { vmax: 1, p },
                    length,
                    vehicles: (c * length as f64) as u64,
                    warmup: 5_000,
                    steps: 20_000,
                    sample_every: 10,
                    seed: 42,
                    stream: s,
                    detectors: Some(length),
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
        let theory = nasch_theory::time_headway::distribution(c, p, 40).unwrap();
        let flux = Estimate::from_replicas(&runs.iter().map(|r| r.flux()).collect::<Vec<_>>());
        let mean: Vec<f64> = runs
            .iter()
            .map(|r| {
                let h = &r.time_headway;
                h.iter().map(|(x, n)| x as f64 * n as f64).sum::<f64>() / h.total() as f64
            })
            .collect();
        let mean = Estimate::from_replicas(&mean);
        println!(
            "L = {length}, c = {c}, p = {p}: J = {:.5} ± {:.5}, mean headway {:.4} ± {:.4}, J·mean = {:.5}",
            flux.mean,
            flux.stderr,
            mean.mean,
            mean.stderr,
            flux.mean * mean.mean
        );
        for t in 0..16u64 {
            let v: Vec<f64> = runs.iter().map(|r| r.time_headway.probability(t)).collect();
            let e = Estimate::from_replicas(&v);
            let z = if e.stderr > 0.0 {
                (e.mean - theory[t as usize]) / e.stderr
            } else {
                0.0
            };
            println!(
                "  t = {t:2}: MC {:.6} ± {:.6}  chain {:.6}  ({z:+.1}σ)",
                e.mean, e.stderr, theory[t as usize]
            );
        }
    }
}
