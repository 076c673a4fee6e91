//! Sweep panels: the grid a `[sweep]` expands into, every way a grid can be wrong (each a
//! config error naming file, line and field), the sweep claims passing when true and failing
//! when false, and the flux maximum of `vmax = 1` against the exact one.

use nasch_figs::checks::{evaluate_panel, report_line};
use nasch_figs::config::{Panel, SeriesSource};
use nasch_figs::runner::run_panel;
use std::path::Path;

const HEAD: &str = r#"[figure]
id = "s"
observable = "gap"
x_max = 40
[model]
p = 0.5
[run]
length = 1000
warmup = 2000
steps = 10000
sample_every = 10
replicas = 8
seed = 4
"#;

fn panel(body: &str) -> Result<Panel, String> {
    Panel::from_toml(Path::new("sweep.toml"), &format!("{HEAD}{body}")).map_err(|e| e.to_string())
}

#[test]
fn a_grid_is_every_combination_in_order_with_the_decimals_written() {
    let p = panel(
        "[[sweep]]\nvmax = [2, 3]\np = [0.25, 0.5]\ndensity = { from = 0.01, to = 0.07, step = 0.03 }\n\
         [[sweep]]\nvmax = 5\ndensity = 0.3\nlength = 2000\nsteps = 50000\n",
    )
    .unwrap();
    let got: Vec<(u32, Option<f64>, f64, u64, u64)> = p
        .series
        .iter()
        .map(|s| match &s.source {
            SeriesSource::MonteCarlo(m) => (
                m.model.vmax(),
                m.model.p(),
                s.density_requested,
                m.length,
                m.steps,
            ),
            SeriesSource::Theory(_) => panic!("a sweep is Monte Carlo"),
        })
        .collect();
    let mut want = Vec::new();
    for v in [2, 3] {
        for q in [0.25, 0.5] {
            for c in [0.01, 0.04, 0.07] {
                want.push((v, Some(q), c, 1000, 10000));
            }
        }
    }
    want.push((5, Some(0.5), 0.3, 2000, 50000));
    assert_eq!(got, want);
    assert_eq!(p.series[0].label, "vmax = 2, p = 0.25, c = 0.01");
    let sweep = p.sweep.as_ref().unwrap();
    assert_eq!(sweep.grids.len(), 2);
    assert_eq!(sweep.grids[1].vmax, vec![5]);
    // The panel JSON carries the grid, not a copy per point.
    assert_eq!(sweep.grids[0].density, vec![0.01, 0.04, 0.07]);
}

#[test]
fn bad_grids_are_config_errors_naming_line_and_field() {
    let cases: [(&str, &str, &str); 15] = [
        (
            "[sweep]\nvmax = 2\ndensity = []\n",
            "sweep[0].density",
            "the list is empty",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = { from = 0.1, to = 0.5, step = 0 }\n",
            "sweep[0].density",
            "step must be positive",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = { from = 0.1, to = 0.55, step = 0.1 }\n",
            "sweep[0].density",
            "not a multiple of step",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = { from = 0.5, to = 0.1, step = 0.1 }\n",
            "sweep[0].density",
            "below `from`",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = { from = 0.1, to = 0.5 }\n",
            "sweep[0].density",
            "`step` is missing",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = { from = 0.1, to = 0.5, stop = 0.1 }\n",
            "sweep[0].density",
            "unknown key `stop`",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = [0.1, 1.5]\n",
            "sweep[0].density",
            "0 < c <= 1",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = \"low\"\n",
            "sweep[0].density",
            "expected a number",
        ),
        (
            "[sweep]\nvmax = 2.5\ndensity = 0.1\n",
            "sweep[0].vmax",
            "whole number",
        ),
        (
            "[sweep]\nvmax = 300\ndensity = 0.1\n",
            "sweep[0].vmax",
            "between 1 and",
        ),
        (
            "[sweep]\nvmax = 2\np = [0.5, 1.2]\ndensity = 0.1\n",
            "sweep[0].p",
            "[0, 1]",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = { from = 0.000001, to = 1, step = 0.000001 }\n",
            "sweep[0].density",
            "at most 100000 grid points",
        ),
        (
            "[sweep]\nvmax = 2\np = { from = 0, to = 1, step = 0.1 }\n\
             density = { from = 0.0001, to = 1, step = 0.0001 }\n",
            "sweep[0]",
            "more than 100000 grid points",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = 0.1\n[[series]]\ndensity = 0.2\n",
            "series",
            "not both",
        ),
        (
            "[sweep]\nvmax = 2\ndensity = [0.1, 0.1]\n",
            "sweep[0].label",
            "two series have the label",
        ),
    ];
    for (body, field, why) in cases {
        let e = panel(body).expect_err(body);
        assert!(e.starts_with("sweep.toml:"), "{body}: {e}");
        let line = e["sweep.toml:".len()..].chars().next();
        assert!(
            line.is_some_and(|c| c.is_ascii_digit()),
            "{body}: no line: {e}"
        );
        assert!(e.contains(field), "{body}: no field {field}: {e}");
        assert!(e.contains(why), "{body}: no `{why}`: {e}");
    }
    // Sweep-only keys in a panel of distributions, and a sweep of another observable.
    let series = "[[series]]\ndensity = 0.2\nvmax = 2\n";
    let with = |key: &str| {
        Panel::from_toml(
            Path::new("sweep.toml"),
            &format!(
                "{}{series}",
                HEAD.replace("x_max = 40", &format!("x_max = 40\n{key}"))
            ),
        )
        .map_err(|e| e.to_string())
    };
    assert!(with("plot = \"coexistence\"")
        .unwrap_err()
        .contains("figure.plot"));
    assert!(with("fit_half_width = 3")
        .unwrap_err()
        .contains("figure.fit_half_width"));
    let speed = Panel::from_toml(
        Path::new("sweep.toml"),
        &format!(
            "{}[sweep]\nvmax = 2\ndensity = 0.1\n",
            HEAD.replace("\"gap\"", "\"speed\"")
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(
        speed.contains("figure.observable") && speed.contains("\"gap\""),
        "{speed}"
    );
}

fn outcomes(body: &str) -> Vec<(bool, String)> {
    let p = panel(body).unwrap();
    let r = run_panel(&p, false).unwrap();
    evaluate_panel(&r)
        .into_iter()
        .map(|(e, o)| (o.passed, report_line(&r, &e, &o)))
        .collect()
}

#[test]
fn sweep_claims_hold_when_true_and_fail_when_false() {
    let grid = "[sweep]\nvmax = 5\ndensity = [0.04, 0.12]\n";
    let claims = "[[expect]]\nseries = 0.04\ncoexistence = false\n\
                  [[expect]]\nseries = 0.12\ncoexistence = true\n\
                  [[expect]]\ncoexistence_somewhere = true\n\
                  [[expect]]\nseries = 0.04\ncoexistence = true\n\
                  [[expect]]\nseries = 0.12\ncoexistence = false\n\
                  [[expect]]\ncoexistence_somewhere = false\n";
    let o = outcomes(&format!("{grid}{claims}"));
    assert_eq!(o.len(), 6);
    for (k, (ok, line)) in o.iter().enumerate() {
        assert_eq!(*ok, k < 3, "{line}");
    }
    assert!(o[5].1.contains("two-peak densities c = 0.12"), "{}", o[5].1);
}

#[test]
fn flux_claims_and_the_flux_maximum_of_vmax_1_are_exact() {
    // vmax = 1 against its exact ring passes; vmax = 2 against COMF, 9 % off near the maximum,
    // fails.
    let body = "[[sweep]]\nvmax = 1\ndensity = { from = 0.40, to = 0.60, step = 0.02 }\n\
                [[sweep]]\nvmax = 2\ndensity = 0.25\n\
                [[expect]]\nvmax = 1\nflux_agrees_with = \"exact_ring\"\n\
                [[expect]]\nvmax = 2\nflux_agrees_with = \"comf\"\n";
    let o = outcomes(body);
    assert!(o[0].0, "{}", o[0].1);
    assert!(!o[1].0 && o[1].1.contains("c = 0.25: MC"), "{}", o[1].1);
    // The fitted maximum of vmax = 1: c_m = 1/2 by particle-hole symmetry, J_max within its
    // error of the exact ring's flux at c = 1/2 (the ring's own, not the infinite one's).
    let p = panel(body).unwrap();
    let r = run_panel(&p, false).unwrap();
    let sw = nasch_figs::sweep::analyse(&r).unwrap();
    let m = sw.curves[0].maximum.as_ref().unwrap();
    let exact = nasch_theory::finite_ring::FiniteRing::new(1000, 500, 0.5)
        .unwrap()
        .flux();
    let z = |e: nasch_core::Estimate, truth: f64| (e.mean - truth).abs() / e.stderr;
    assert!(z(m.c_m, 0.5) < 4.0, "c_m {:?}", m.c_m);
    assert!(z(m.j_max, exact) < 4.0, "J_max {:?} vs {exact}", m.j_max);
}
