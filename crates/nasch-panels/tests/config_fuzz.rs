//! Random and mutated TOML fed to the config loader: it must answer with a value or an error,
//! never a panic. A hand-rolled generator (seeded ChaCha8) mutates the shipped configs.

use nasch_panels::config::Panel;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

const PIECES: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'",
    "\n",
    "#",
    ",",
    "{",
    "}",
    "0",
    "-1",
    "1e400",
    "nan",
    "inf",
    "-inf",
    "0.0",
    "1.0",
    "2",
    "18446744073709551616",
    "4294967296",
    "true",
    "\"x\"",
    "[]",
    "series",
    "expect",
    "density",
    "source",
    "\"two_cluster\"",
    "\"mean_field\"",
    "\"mc\"",
    "vmax",
    "p",
    "x_max",
    "length",
    "replicas",
    "steps",
    "sample_every",
    "warmup",
    "label",
    "peaks",
    "mass_below",
    "\u{0}",
    "é",
    "🚗",
    " ",
    "\t",
];

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..rng.random_range(1..6) {
        let at = rng.random_range(0..=s.len());
        match rng.random_range(0..4) {
            0 if !s.is_empty() => {
                let end = (at + rng.random_range(1..20)).min(s.len());
                s.drain(at.min(s.len())..end);
            }
            1 => {
                let piece = PIECES[rng.random_range(0..PIECES.len())];
                s.splice(at..at, piece.chars());
            }
            2 => {
                // Replace the next number with a random, often absurd, one.
                if let Some(i) = s[at.min(s.len())..].iter().position(|c| c.is_ascii_digit()) {
                    let i = at + i;
                    let end = s[i..]
                        .iter()
                        .position(|c| !c.is_ascii_digit() && *c != '.')
                        .map_or(s.len(), |e| i + e);
                    let v = match rng.random_range(0..5) {
                        0 => "0".to_string(),
                        1 => format!("{}", rng.random::<u64>()),
                        2 => format!("{}", rng.random::<f64>() * 3.0 - 1.0),
                        3 => "-7".to_string(),
                        _ => "1".to_string(),
                    };
                    s.splice(i..end, v.chars());
                }
            }
            _ => {
                // Duplicate a line somewhere else.
                let t: String = s.iter().collect();
                let lines: Vec<&str> = t.lines().collect();
                if !lines.is_empty() {
                    let l = lines[rng.random_range(0..lines.len())].to_string() + "\n";
                    s.splice(at..at, l.chars());
                }
            }
        }
    }
    s.into_iter().collect()
}

#[test]
fn config_loader_never_panics_on_mutated_or_random_input() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut seeds: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap())
        .collect();
    seeds.sort();
    assert!(seeds.len() >= 9);
    let mut rng = ChaCha8Rng::seed_from_u64(1997);
    let mut accepted = 0;
    for i in 0..4000 {
        let input = if i % 10 == 9 {
            // Pure noise from the piece list.
            (0..rng.random_range(0..60))
                .map(|_| PIECES[rng.random_range(0..PIECES.len())])
                .collect()
        } else {
            mutate(&seeds[i % seeds.len()], &mut rng)
        };
        let result =
            std::panic::catch_unwind(|| Panel::from_toml(Path::new("fuzz.toml"), &input).is_ok());
        match result {
            Ok(ok) => accepted += ok as usize,
            Err(_) => panic!("the config loader panicked on input #{i}:\n{input}"),
        }
    }
    // The mutations are mild enough that some inputs stay valid: both paths are exercised.
    assert!(
        accepted > 100,
        "only {accepted} mutated configs were accepted"
    );
}

#[test]
fn every_shipped_config_is_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "toml") {
            let p = Panel::load(&e.path()).unwrap_or_else(|err| panic!("{err}"));
            assert_eq!(e.path().file_stem().unwrap().to_string_lossy(), p.id);
        }
    }
}
