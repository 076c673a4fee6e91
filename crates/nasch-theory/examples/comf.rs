//! COMF against nothing in particular: iterations, time, flux and the gap distribution's first
//! values for a few `(vmax, c, p)`. `cargo run --release -p nasch-theory --example comf`.
use nasch_theory::comf::Comf;

fn main() {
    for (vmax, c, p) in [
        (1, 0.05, 0.1),
        (1, 0.5, 0.5),
        (2, 0.06, 0.9),
        (2, 0.25, 0.5),
        (5, 0.1, 0.5),
    ] {
        let t = std::time::Instant::now();
        let m = Comf::solve(vmax, c, p).unwrap();
        let g: Vec<String> = (0..10).map(|n| format!("{:.4}", m.gap(n))).collect();
        println!(
            "vmax={vmax} c={c} p={p}: {} iterations, {:.2} s, J = {:.5}, P(n) = {}",
            m.iterations(),
            t.elapsed().as_secs_f64(),
            m.flux(),
            g.join(" ")
        );
    }
}
