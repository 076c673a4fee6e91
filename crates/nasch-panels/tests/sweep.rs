//! Sweep panels: the grid a `[sweep]` expands into, every way a grid can be wrong (each a
//! config error naming file, line and field), the sweep claims passing when true and failing
//! when false, and the flux maximum of `vmax = 1` against the exact one.

use nasch_panels::checks::{evaluate_panel, report_line};
use nasch_panels::config::{Panel, SeriesSource};
use nasch_panels::progress::Silent;
use nasch_panels::runner::run_panel;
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
    let sweep = p.kind.sweep().unwrap();
    assert_eq!(sweep.grids.len(), 2);
    assert_eq!(sweep.grids[1].vmax, vec![5]);
    // The panel JSON carries the grid, not a copy per point.
    assert_eq!(sweep.grids[0].density, vec![0.01, 0.04, 0.07]);
}

/// Grids that are refused: the `[[sweep]]` text, the field named and what the message says.
const BAD_GRIDS: [(&str, &str, &str); 15] = [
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

#[test]
fn bad_grids_are_config_errors_naming_line_and_field() {
    for (body, field, why) in BAD_GRIDS {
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
    assert!(with("zoom = 0.1").unwrap_err().contains("figure.zoom"));
    // A zoom inside the grid's densities, of a fundamental diagram only.
    let zoomed = |zoom: &str, plot: &str| {
        Panel::from_toml(
            Path::new("sweep.toml"),
            &format!(
                "{}[sweep]\nvmax = 2\ndensity = [0.1, 0.2, 0.3]\n",
                HEAD.replace("x_max = 40", &format!("x_max = 40\nzoom = {zoom}\n{plot}"))
            ),
        )
        .map_err(|e| e.to_string())
    };
    assert_eq!(
        zoomed("0.15", "").unwrap().kind.sweep().unwrap().zoom,
        Some(0.15)
    );
    for bad in ["0.0", "0.3", "-1.0", "nan"] {
        let e = zoomed(bad, "").unwrap_err();
        assert!(
            e.contains("figure.zoom") && e.contains("below the grid's"),
            "{bad}: {e}"
        );
    }
    let e = zoomed("0.15", "plot = \"coexistence\"").unwrap_err();
    assert!(
        e.contains("figure.zoom") && e.contains("only a fundamental diagram"),
        "{e}"
    );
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
    let r = run_panel(&p, &Silent).unwrap();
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
    let r = run_panel(&p, &Silent).unwrap();
    let sw = r.sweep().unwrap();
    let m = sw.curves[0].maximum.as_ref().unwrap();
    let exact = nasch_theory::finite_ring::FiniteRing::new(1000, 500, 0.5)
        .unwrap()
        .flux();
    let z = |e: nasch_core::Estimate, truth: f64| (e.mean - truth).abs() / e.stderr;
    assert!(z(m.c_m, 0.5) < 4.0, "c_m {:?}", m.c_m);
    assert!(z(m.j_max, exact) < 4.0, "J_max {:?} vs {exact}", m.j_max);
}

#[test]
fn theory_lines_follow_the_grid_points_and_keep_their_streams() {
    let grid = "[[sweep]]\nvmax = [2, 3]\ndensity = [0.1, 0.2, 0.3]\n";
    let lines = "theory = [{ source = \"comf\" }, \
                 { source = \"n_cluster\", n = 2, density = [0.15, 0.25] }]\n";
    let plain = panel(grid).unwrap();
    let with = panel(&format!("{grid}{lines}")).unwrap();
    // The grid points are the same series, in the same places (so the same random streams);
    // the theory series come after them.
    assert_eq!(with.series[..6], plain.series[..]);
    let theory: Vec<(&str, u32, f64, Option<u32>)> = with.series[6..]
        .iter()
        .map(|s| match &s.source {
            SeriesSource::Theory(t) => (s.label.as_str(), t.vmax, t.density, t.n),
            SeriesSource::MonteCarlo(_) => panic!("{}: not a theory series", s.label),
        })
        .collect();
    assert_eq!(theory.len(), 2 * 3 + 2 * 2);
    assert_eq!(
        theory[0],
        ("COMF, vmax = 2, p = 0.5, c = 0.1", 2, 0.1, None)
    );
    assert_eq!(
        theory[6],
        ("2-cluster, vmax = 2, p = 0.5, c = 0.15", 2, 0.15, Some(2))
    );
    assert_eq!(theory[9].1, 3);
    let g = &with.kind.sweep().unwrap().grids[0];
    assert_eq!(g.theory.len(), 2);
    assert_eq!(g.theory[1].density, vec![0.15, 0.25]);
}

#[test]
fn bad_theory_lines_are_config_errors_naming_line_and_field() {
    let grid = "[[sweep]]\nvmax = 2\ndensity = [0.1, 0.2]\n";
    let cases = [
        (
            "theory = [{ source = \"mc\" }]\n",
            "sweep[0].theory[0].source",
            "needs a theory",
        ),
        (
            "theory = [{ source = \"mean_field\" }]\n",
            "sweep[0].theory[0].source",
            "no flux",
        ),
        (
            "theory = [{ source = \"two_cluster\" }]\n",
            "sweep[0].theory[0].source",
            "exact_ring_flux",
        ),
        (
            "theory = [{ source = \"comf\" }, { source = \"n_cluster\", n = 7 }]\n",
            "sweep[0].theory[1].source",
            "n ≤ 6 for vmax = 2",
        ),
        (
            "theory = [{ source = \"n_cluster\" }]\n",
            "sweep[0].theory[0].source",
            "needs n",
        ),
        (
            "theory = [{ source = \"comf\", density = { from = 0.1, to = 0.25, step = 0.1 } }]\n",
            "sweep[0].theory[0].density",
            "not a multiple",
        ),
        (
            "theory = [{ source = \"comf\", steps = 10 }]\n",
            "sweep",
            "steps",
        ),
    ];
    for (line, field, why) in cases {
        let e = panel(&format!("{grid}{line}")).unwrap_err();
        assert!(e.starts_with("sweep.toml:"), "{line}: {e}");
        assert!(e.contains(field), "{line}: no field {field}: {e}");
        assert!(e.contains(why), "{line}: no `{why}`: {e}");
    }
    let map = panel(&format!("{grid}theory = [{{ source = \"comf\" }}]\n"));
    assert!(map.is_ok());
    // A coexistence map takes theory entries too (drawn as frames where the theory has a
    // jammed and a free peak): one theory series per grid point.
    let coexistence = Panel::from_toml(
        Path::new("sweep.toml"),
        &format!(
            "{}{grid}theory = [{{ source = \"comf\" }}]\n",
            HEAD.replace("x_max = 40", "x_max = 40\nplot = \"coexistence\"")
        ),
    )
    .unwrap();
    let theory = coexistence.series.iter().filter(|s| !s.is_mc()).count();
    let mc = coexistence.series.iter().filter(|s| s.is_mc()).count();
    assert_eq!(theory, mc, "one theory point per grid point");
}

#[test]
fn theory_lines_are_written_beside_the_grid_and_claims_ignore_them() {
    let body = "[[sweep]]\nvmax = 2\ndensity = [0.1, 0.2, 0.3]\n\
                theory = [{ source = \"n_cluster\", n = 3 }, { source = \"comf\", density = 0.2 }]\n\
                [[expect]]\nvmax = 2\ncoexistence_somewhere = false\n\
                [[expect]]\nstationary = true\n";
    let p = panel(body).unwrap();
    let r = run_panel(&p, &Silent).unwrap();
    // The claims select the three grid points only (theory series have no flux drift, and a
    // selection of theory series would be an error).
    let o = evaluate_panel(&r);
    assert_eq!(o.len(), 1 + 3, "{o:?}");
    assert!(o.iter().all(|(_, o)| o.passed), "{o:?}");
    assert!(
        o[0].1.summary.starts_with("3 series (c = 0.1 … 0.3)"),
        "{}",
        o[0].1.summary
    );
    let sw = r.sweep().unwrap();
    assert_eq!(sw.points.len(), 3);
    assert_eq!(sw.lines.len(), 2);
    assert_eq!(sw.lines[0].label(), "3-cluster, vmax = 2, p = 0.5");
    // The n-cluster flux is the theory's own, within a few per cent of the Monte Carlo's.
    for (pt, mc) in sw.lines[0].points.iter().zip(&sw.points) {
        let own = nasch_theory::n_cluster::NCluster::solve(2, 3, pt.density, 0.5).unwrap();
        assert_eq!(pt.flux, own.flux());
        assert!(
            (pt.flux / mc.flux.mean - 1.0).abs() < 0.1,
            "{pt:?} vs {mc:?}"
        );
    }
    let csv = nasch_panels::output::sweep_csv(&r, sw);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 1 + 3 + 3 + 1);
    let columns = rows[0].split(',').count();
    assert!(
        rows.iter().all(|l| l.split(',').count() == columns),
        "{csv}"
    );
    assert!(
        rows[1].starts_with("mc,,nasch,2,0.5,0.1,1000,100,"),
        "{}",
        rows[1]
    );
    assert!(
        rows[4].starts_with("n_cluster,3,nasch,2,0.5,0.1,,,"),
        "{}",
        rows[4]
    );
    assert!(
        rows[7].starts_with("comf,,nasch,2,0.5,0.2,,,"),
        "{}",
        rows[7]
    );
    let json: serde_json::Value =
        serde_json::from_str(&nasch_panels::output::sweep_json(&r, sw, None)).unwrap();
    let lines = json["theory_lines"].as_array().unwrap();
    assert_eq!(lines[0]["densities_shared_with_mc"], 3);
    assert_eq!(lines[1]["points"], 1);
}

/// The theory-lines table's numbers: per shared density the relative flux and P(0) errors and
/// the gap TV to the grid point, and the count of densities where the line beats the naive
/// COMF. Each is recomputed here from the grid points and theory points it is made of.
#[test]
fn theory_line_errors_are_those_of_their_points() {
    let body = "[[sweep]]\nvmax = 2\ndensity = [0.2, 0.3]\n\
                theory = [{ source = \"comf\" }, { source = \"comf2\" }]\n";
    let p = panel(body).unwrap();
    let r = run_panel(&p, &Silent).unwrap();
    let sw = r.sweep().unwrap();
    let rows = nasch_panels::accuracy::line_rows("t", sw);
    assert_eq!(rows.len(), 2);
    let (naive, pair) = (&rows[0], &rows[1]);
    assert_eq!(naive.beats_comf, None, "COMF is not compared with itself");
    let mut flux_wins = 0;
    let mut tv_wins = 0;
    for (k, mc) in sw.points.iter().enumerate() {
        let (a, b) = (&sw.lines[0].points[k], &sw.lines[1].points[k]);
        let row = pair.points[k];
        assert_eq!(row.density, mc.density);
        assert_eq!(row.flux, b.flux / mc.flux.mean - 1.0);
        assert_eq!(
            row.gap_zero,
            Some(b.gap_zero / mc.gap_zero.mean - 1.0),
            "P(0) >= 0.01 here"
        );
        let tv = row.tv.unwrap();
        assert!(tv.mean > 0.0 && tv.mean < 0.1, "{tv:?}");
        flux_wins +=
            usize::from((b.flux / mc.flux.mean - 1.0).abs() < (a.flux / mc.flux.mean - 1.0).abs());
        tv_wins += usize::from(b.tv.unwrap().mean < a.tv.unwrap().mean);
    }
    let beats = nasch_panels::accuracy::BeatsComf {
        flux: flux_wins,
        tv: tv_wins,
        of: 2,
    };
    assert_eq!(pair.beats_comf, Some(beats));
    // At vmax = 2, p = 0.5, c = 0.2 and 0.3 the pair theory is the closer one in TV.
    assert_eq!(tv_wins, 2);
    let table = nasch_panels::accuracy::lines_markdown(&rows);
    assert!(
        table.contains("| t | pair COMF | 2 | 0.5 | 0.2 … 0.3 (2) |"),
        "{table}"
    );
}

/// A theory point whose solve does not converge (the pair COMF at vmax = 2, p = 0.9,
/// c = 0.01) leaves a gap in its sweep line, listed with its reason in the JSON, instead of
/// stopping a sweep of hundreds of points; the same series in a panel of [[series]] is a run
/// error naming it.
#[test]
fn a_refused_theory_point_is_a_gap_in_its_sweep_line_and_an_error_elsewhere() {
    let body = "[[sweep]]\nvmax = 2\np = 0.9\ndensity = [0.01, 0.05]\nsteps = 2000\n\
                theory = [{ source = \"comf2\" }]\n";
    let r = run_panel(&panel(body).unwrap(), &Silent).unwrap();
    let sw = r.sweep().unwrap();
    assert_eq!(sw.lines.len(), 1);
    let densities: Vec<f64> = sw.lines[0].points.iter().map(|p| p.density).collect();
    assert_eq!(densities, vec![0.05]);
    let csv = nasch_panels::output::sweep_csv(&r, sw);
    assert_eq!(csv.lines().filter(|l| l.starts_with("comf2,")).count(), 1);
    let json: serde_json::Value =
        serde_json::from_str(&nasch_panels::output::sweep_json(&r, sw, None)).unwrap();
    let refused = json["refused_theory_points"].as_array().unwrap();
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert!(refused[0]["series"].as_str().unwrap().contains("0.01"));
    assert!(refused[0]["reason"].as_str().unwrap().contains("converge"));
    let single = "[[series]]\ndensity = 0.01\nsource = \"comf2\"\n";
    let text = HEAD.replace("p = 0.5", "vmax = 2\np = 0.9") + single;
    let p = Panel::from_toml(Path::new("s.toml"), &text).unwrap();
    let e = run_panel(&p, &Silent).unwrap_err().to_string();
    assert!(e.contains("c = 0.01") && e.contains("converge"), "{e}");
}

/// `figure.layout = "facets"` splits a panel of distributions by density and is refused, naming
/// the field, for a sweep.
#[test]
fn facets_are_for_distributions_only() {
    let grid = "[[sweep]]\nvmax = 2\ndensity = [0.1, 0.2]\n";
    let e = Panel::from_toml(
        Path::new("sweep.toml"),
        &format!(
            "{}{grid}",
            HEAD.replace("x_max = 40", "x_max = 40\nlayout = \"facets\"")
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("sweep.toml:") && e.contains("figure.layout"),
        "{e}"
    );
}

#[test]
fn a_sparse_ring_whose_gaps_pass_x_max_is_undecided() {
    // vmax = 5, p = 0.5 on 1000 sites with x_max = 40: at c = 0.01 (mean gap 99) most gaps lie
    // beyond the range, so its one peak decides nothing; at c = 0.12 jams and free flow both show
    // in range, and at c = 0.3 nearly every gap is within it.
    let body = "[sweep]\nvmax = 5\ndensity = [0.01, 0.12, 0.3]\n";
    let p = panel(body).unwrap();
    let r = run_panel(&p, &Silent).unwrap();
    let sw = r.sweep().unwrap();
    let at = |c: f64| sw.points.iter().find(|pt| pt.density == c).unwrap();
    let sparse = at(0.01);
    assert!(sparse.mass_in_range < 0.6, "{}", sparse.mass_in_range);
    assert_eq!(sparse.verdict(), None);
    assert!(
        !sparse.peaks.contains(&40),
        "a cut histogram's last bin: {:?}",
        sparse.peaks
    );
    assert_eq!(
        at(0.12).verdict(),
        Some(nasch_panels::config::Regime::JammedAndFree)
    );
    assert!(at(0.3).mass_in_range > 0.999, "{}", at(0.3).mass_in_range);
    assert!(at(0.3).verdict().is_some());
    let curve = &sw.curves[0];
    assert_eq!(curve.verdict_densities(&sw.points, None), vec![0.01]);
    let csv = nasch_panels::output::sweep_csv(&r, sw);
    assert!(
        csv.lines().next().unwrap().ends_with(",mass_in_range"),
        "{csv}"
    );
}
