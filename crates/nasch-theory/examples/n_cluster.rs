//! Flux, jammed fraction and cost of the n-cluster approximation:
//! `cargo run --release -p nasch-theory --example n_cluster -- VMAX C P N...`; with `GAPS` set
//! in the environment also the gap distribution, with `JAMS` the distance between jams.
use nasch_theory::n_cluster::NCluster;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        eprintln!("usage: n_cluster VMAX C P N [N ...]");
        std::process::exit(2);
    }
    let vmax: u32 = args[0].parse().expect("VMAX");
    let c: f64 = args[1].parse().expect("C");
    let p: f64 = args[2].parse().expect("P");
    for n in &args[3..] {
        let n: u32 = n.parse().expect("N");
        let t = Instant::now();
        match NCluster::solve(vmax, n, c, p) {
            Ok(m) => println!(
                "vmax = {vmax}, c = {c}, p = {p}, n = {n}: J = {:.6}, jammed = {:.6}, P(0) = {:.6}, {} iterations, {:.2} s",
                m.flux(),
                m.jammed_fraction(),
                m.gap_distribution(0)[0],
                m.iterations(),
                t.elapsed().as_secs_f64()
            ),
            Err(e) => {
                println!("n = {n}: {e}");
                continue;
            }
        }
        if std::env::var("GAPS").is_ok() {
            let m = NCluster::solve(vmax, n, c, p).unwrap();
            let g: Vec<String> = m
                .gap_distribution(14)
                .iter()
                .map(|x| format!("{x:.4}"))
                .collect();
            println!("  P(gap = 0..14) = {}", g.join(" "));
        }
        if std::env::var("JAMS").is_ok() {
            let m = NCluster::solve(vmax, n, c, p).unwrap();
            let k: Vec<String> = m
                .jam_distance_distribution(30)
                .iter()
                .map(|x| format!("{x:.4}"))
                .collect();
            println!("  P(k = 0..30) = {}", k.join(" "));
        }
    }
}
