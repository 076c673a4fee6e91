//! Where a run's theory time goes: every theory curve of every `configs/*.toml` solved alone,
//! timed per panel and per source, with how much of it repeats a solve another panel makes
//! (which `runner::Solves` shares within a run).
//! `cargo run --release -p nasch-panels --example theory_cost` from the repository root.
use nasch_panels::config::{Panel, SeriesSource};
use std::collections::HashMap;
use std::time::Instant;

fn main() {
    let mut paths: Vec<_> = std::fs::read_dir("configs")
        .expect("run from the repository root")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    // Seconds of each distinct solve, and how many curves ask for it.
    let mut solves: HashMap<String, (u32, f64)> = HashMap::new();
    println!("| panel | theory seconds |\n|---|---|");
    for path in paths {
        let panel = match Panel::load(&path) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("{e}");
                continue;
            }
        };
        let mut seconds = 0.0;
        for s in &panel.series {
            if let SeriesSource::Theory(t) = &s.source {
                let start = Instant::now();
                let _ = t.evaluate(panel.observable, panel.x_max);
                let dt = start.elapsed().as_secs_f64();
                seconds += dt;
                let key = format!("{:?} vmax {} c {}", t.computed(), t.vmax, t.density);
                solves.entry(key).or_insert((0, dt)).0 += 1;
            }
        }
        println!("| {} | {seconds:.2} |", panel.id);
    }
    let mut by_source: HashMap<String, (f64, f64)> = HashMap::new();
    for (key, (asks, dt)) in &solves {
        let source = key.split([' ', '{']).next().unwrap_or("").to_string();
        let e = by_source.entry(source).or_default();
        e.0 += dt * *asks as f64;
        e.1 += dt;
    }
    let mut rows: Vec<_> = by_source.into_iter().collect();
    rows.sort_by(|a, b| b.1 .0.total_cmp(&a.1 .0));
    println!("\n| source | seconds, every curve | seconds, each solve once |\n|---|---|---|");
    for (source, (all, once)) in rows {
        println!("| {source} | {all:.1} | {once:.1} |");
    }
    let mut slowest: Vec<_> = solves.into_iter().collect();
    slowest.sort_by(|a, b| b.1 .1.total_cmp(&a.1 .1));
    println!("\nslowest solves:");
    for (key, (asks, dt)) in slowest.iter().take(10) {
        println!("  {dt:6.2} s  ×{asks}  {key}");
    }
}
