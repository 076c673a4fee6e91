//! Flux, jammed fraction, zero-gap probability and cost of the pair car-oriented mean field
//! beside the naive COMF: `cargo run --release -p nasch-theory --example comf2 -- VMAX P C...`;
//! with `GAPS` set in the environment also the gap distribution; with `DUMP` set the flux and
//! `P(gap = 0..=100)` to every digit, one line each (to compare two builds' solves); with
//! `NAIVE=0` without the naive COMF (its plain iteration takes minutes below c = 0.05).
use nasch_theory::{comf::Comf, comf2::Comf2};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: comf2 VMAX P C [C ...]");
        std::process::exit(2);
    }
    let vmax: u32 = args[0].parse().expect("VMAX");
    let p: f64 = args[1].parse().expect("P");
    for c in &args[2..] {
        let c: f64 = c.parse().expect("C");
        let t = Instant::now();
        let pair = match Comf2::solve(vmax, c, p) {
            Ok(m) => m,
            Err(e) => {
                println!("c = {c}: {e}");
                continue;
            }
        };
        let took = t.elapsed().as_secs_f64();
        let naive = if std::env::var("NAIVE").is_ok_and(|v| v == "0") {
            None
        } else {
            Comf::solve(vmax, c, p).ok()
        };
        println!(
            "vmax = {vmax}, p = {p}, c = {c}: comf2 J = {:.6}, jammed = {:.6}, P(0) = {:.6}, {} iterations (residual {:.0e}), {took:.3} s, density {:.10}; comf J = {}",
            pair.flux(),
            pair.jammed_fraction(),
            pair.gap_distribution(0)[0],
            pair.iterations(),
            pair.residual(),
            pair.density(),
            naive.map_or("-".into(), |m| format!("{:.6}", m.flux())),
        );
        if std::env::var("DUMP").is_ok() {
            let g: Vec<String> = pair
                .gap_distribution(100)
                .iter()
                .map(|x| format!("{x:e}"))
                .collect();
            println!("dump {vmax} {p} {c} {:e} {}", pair.flux(), g.join(" "));
        }
        if std::env::var("GAPS").is_ok() {
            let g: Vec<String> = pair
                .gap_distribution(14)
                .iter()
                .map(|x| format!("{x:.4}"))
                .collect();
            println!("  P(gap = 0..14) = {}", g.join(" "));
        }
    }
}
