//! How far a road of `L` sites is from the infinite road's current, `L · (J_L − J)`, from the
//! exact stationary state of every road up to 12 sites: the `1/L` slack the open-road claims
//! allow (`cargo run --release -p nasch-theory --example open_finite_size`).

use nasch_theory::open_road::{bulk, OpenChain};

fn main() {
    let p = 0.25;
    println!("alpha beta  phase            L·(J_L − J) for L = 4, 6, 8, 10, 12");
    for (alpha, beta) in [
        (0.2, 0.8),
        (0.8, 0.3),
        (0.8, 0.8),
        (0.5, 0.5),
        (0.4, 0.4),
        (1.0, 1.0),
        (0.5, 1.0),
    ] {
        let b = bulk(alpha, beta, p).unwrap();
        let row: Vec<String> = [4, 6, 8, 10, 12]
            .iter()
            .map(|&l| {
                let j = OpenChain::new(l, alpha, beta, p).unwrap().current();
                format!("{:+.4}", l as f64 * (j - b.current))
            })
            .collect();
        println!(
            "{alpha:5} {beta:4}  {:16} {}",
            format!("{:?}", b.phase),
            row.join("  ")
        );
    }
}
