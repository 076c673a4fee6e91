use nasch_core::*;
use std::time::Instant;
fn main() {
    for (vmax, c, p, l) in [(2u32, 0.04, 0.9, 50_000u64), (2, 0.04, 0.5, 50_000), (2, 0.04, 0.9, 1_000_000), (5, 0.1, 0.5, 1_000_000), (5, 0.1, 0.3, 1_000_000)] {
        let params = RunParams { model: Model::Nasch { vmax, p }, length: l, vehicles: (c * l as f64) as u64, warmup: 0, steps: 2_000_000_000 / l, sample_every: 10, seed: 1, stream: 0 };
        let t = Instant::now();
        run(&params).unwrap();
        let dt = t.elapsed().as_secs_f64();
        println!("vmax {vmax} c {c} p {p} L {l}: {:.3e} car-updates/s", params.car_updates() as f64 / dt);
    }
}
