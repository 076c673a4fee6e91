use nasch_core::*;
use std::time::Instant;
fn main() {
    for (p, p0) in [
        (0.5, 0.5),
        (0.5, 0.75),
        (1.0 / 64.0, 1.0 / 64.0),
        (1.0 / 64.0, 0.75),
        (0.01, 0.01),
        (0.01, 0.5),
        (0.3, 0.3),
        (0.3, 0.6),
    ] {
        for init in [Initial::Random] {
            let q = RunParams {
                model: Model::Vdr { vmax: 5, p, p0 },
                length: 1_000_000,
                vehicles: 100_000,
                warmup: 0,
                steps: 3000,
                sample_every: 1000,
                seed: 1,
                stream: 0,
                detectors: None,
                initial: init,
            };
            let mut best = f64::INFINITY;
            for _ in 0..3 {
                let t = Instant::now();
                run(&q).unwrap();
                best = best.min(t.elapsed().as_secs_f64());
            }
            println!(
                "p {p} p0 {p0}: {:.3e} car-updates/s",
                q.car_updates() as f64 / best
            );
        }
    }
}
