//! Titles and legends follow the model: every shipped config, copied with other `[model]`
//! values, renders a title and legend that state the new values and none of the old ones.

use nasch_panels::config::{Panel, PanelKind, SeriesSource};
use nasch_panels::runner::{self, PanelResult};
use std::path::{Path, PathBuf};

fn configs() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// The config text with `key = …` in `[model]` replaced (or added) by `key = value`.
fn set_model_key(text: &str, key: &str, value: &str) -> String {
    let mut out = Vec::new();
    let (mut in_model, mut done) = (false, false);
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            if in_model && !done {
                out.push(format!("{key} = {value}"));
                done = true;
            }
            in_model = t.starts_with("[model]");
        }
        if in_model && t.split('=').next().is_some_and(|k| k.trim() == key) {
            out.push(format!("{key} = {value}"));
            done = true;
        } else {
            out.push(line.to_string());
        }
    }
    out.join("\n") + "\n"
}

/// The panel at the smallest statistics that still render: two replicas, no warm-up, one
/// sample; a sweep without its theory lines (their legend entries are not what is tested, and
/// solving them takes most of a debug build's time).
fn tiny(mut p: Panel) -> Panel {
    if p.kind.sweep().is_some() {
        p.series.retain(|s| s.is_mc());
    }
    p.run.replicas = 2;
    p.run.steps = p.run.sample_every;
    for s in &mut p.series {
        if let SeriesSource::MonteCarlo(m) = &mut s.source {
            m.warmup = 0;
            m.steps = p.run.sample_every;
        }
    }
    p
}

/// `vmax = 1` 2-cluster curves that inherit `model.vmax` pin it to 1.
fn theory_pins_vmax(text: &str) -> bool {
    text.split("[[series]]").skip(1).any(|s| {
        let s = s.split("[[expect]]").next().unwrap_or("");
        (s.contains("\"two_cluster\"")
            || s.contains("\"exact_open\"")
            || s.contains("\"exact_ring\""))
            && !s.lines().any(|l| l.trim_start().starts_with("vmax"))
    })
}

/// Each series of an edited panel is drawn under its name (a diagram's title, or its density
/// and source in the legend), and its label states vmax or p only when the series sets them.
fn assert_series_named(r: &PanelResult, svg: &str, original: &Panel, asep: bool) {
    let name = r.panel.path.display();
    for (s, o) in r.series.iter().zip(&original.series) {
        let label = &s.series.label;
        if let PanelKind::SpaceTime(_) = r.panel.kind {
            // Each diagram is titled by its series' label.
            assert!(svg.contains(label.as_str()), "{name}: no title {label}");
        } else {
            // The legend names each density and each source once (nasch-plot's encoding).
            // An open road is named by its Monte Carlo series' label (entry and exit),
            // which its theory curve shares, not by a density.
            let density = match s.series.source.open() {
                Some(_) if s.series.is_mc() => Some(s.series.label.clone()),
                Some(_) => None,
                None => Some(format!("c = {}", s.series.density_requested)),
            };
            if let Some(density) = density {
                assert!(svg.contains(&density), "{name}: legend lacks {density}");
            }
            let source = match &s.series.source {
                SeriesSource::MonteCarlo(_) => "Monte Carlo".to_string(),
                SeriesSource::Theory(t) => nasch_panels::config::theory_label(t.theory, t.n),
            };
            assert!(svg.contains(&source), "{name}: legend lacks {source}");
        }
        // A label states vmax or p only when the series sets them itself.
        if o.label.contains("vmax = ") || o.label.contains("p = ") {
            assert_eq!(label, &o.label);
        } else {
            assert!(
                !label.contains("vmax = ") && !label.contains("p = "),
                "{label}"
            );
        }
        assert!(!(asep && label.contains("ASEP")), "{name}: {label}");
    }
}

#[test]
fn copied_configs_with_new_model_values_say_so_in_title_and_legend() {
    for path in configs() {
        let text = std::fs::read_to_string(&path).unwrap();
        let original = Panel::from_toml(&path, &text).unwrap();
        let asep = text.contains("kind = \"asep\"");
        // n-cluster curves need vmax <= 3 (n <= 6 at vmax = 2): keep those panels at 2.
        let vmax = if theory_pins_vmax(&text) {
            "1"
        } else if text.contains("\"n_cluster\"") {
            "2"
        } else {
            "4"
        };
        let edited = if asep {
            // The ASEP has no vmax or p: turn the panel into a NaSch one.
            let t = set_model_key(&text, "kind", "\"nasch\"");
            set_model_key(&set_model_key(&t, "vmax", "4"), "p", "0.25")
        } else {
            set_model_key(&set_model_key(&text, "vmax", vmax), "p", "0.25")
        };
        let mut panel = Panel::from_toml(&path, &edited).unwrap_or_else(|e| panic!("{e}"));
        // The same series, whatever lines the edit moved them to.
        let same = |a: &Panel| {
            a.series.len() == original.series.len()
                && a.series.iter().zip(&original.series).all(|(x, y)| {
                    (&x.label, &x.source, x.density_requested.to_bits())
                        == (&y.label, &y.source, y.density_requested.to_bits())
                })
        };
        let mut new_p = "0.25";
        if same(&panel) && !asep {
            // A panel pinned to vmax = 1 that already has p = 0.25: another p.
            new_p = "0.3";
            let edited = set_model_key(&set_model_key(&text, "vmax", vmax), "p", new_p);
            panel = Panel::from_toml(&path, &edited).unwrap_or_else(|e| panic!("{e}"));
        }
        let new_p = format!("p = {new_p}");
        if same(&panel) {
            // A sweep whose tables set vmax and p runs no [model] value: nothing to restate.
            assert!(
                panel.kind.sweep().is_some(),
                "{}: edit had no effect",
                path.display()
            );
            continue;
        }
        let r = runner::run_panel(&tiny(panel), &nasch_panels::progress::Silent).unwrap();
        let (_, svg) = nasch_plot::render_panel(&r).unwrap();
        let title = &r.panel.title;
        let name = path.display();
        assert!(svg.contains(title.as_str()), "{name}: title not drawn");
        assert_ne!(title, &original.title, "{name}: title did not change");
        assert!(
            title.contains("NS model") || title.contains(&new_p),
            "{name}: {title}"
        );
        if title.contains("vmax") {
            assert!(title.contains(&format!("vmax = {}", if asep { "4" } else { vmax })));
        }
        if title.contains("p = ") {
            assert!(title.contains(&new_p), "{name}: {title}");
            assert!(!title.contains("p = 0.5"), "{name}: {title}");
        }
        if r.panel.kind.sweep().is_some() {
            // A sweep's legend names its curves, each with its p.
            assert!(svg.contains(&new_p), "{name}: legend lacks the new p");
            continue;
        }
        assert_series_named(&r, &svg, &original, asep);
    }
}

#[test]
fn bad_placeholders_are_config_errors_naming_the_title() {
    let base = "[figure]\nid = \"t\"\nobservable = \"gap\"\nx_max = 5\ntitle = \"TITLE\"\n\
                [model]\nkind = \"asep\"\n[run]\nlength = 100\n[[series]]\ndensity = 0.1\n";
    for (title, want) in [
        ("{q}", "unknown placeholder {q}"),
        ("{p}", "the ASEP has no braking probability"),
        ("{vmax}", "the ASEP has no vmax"),
        ("open {model", "without its `}`"),
    ] {
        let e = Panel::from_toml(Path::new("t.toml"), &base.replace("TITLE", title)).unwrap_err();
        assert_eq!(e.field, "figure.title", "{e}");
        assert!(e.to_string().contains(want), "{e}");
        assert_eq!(e.line.map(|l| l.0), Some(5), "{e}");
    }
    let ok = Panel::from_toml(
        Path::new("t.toml"),
        &base.replace("TITLE", "{observable} of the {model} {{L = 100}}"),
    )
    .unwrap();
    assert_eq!(
        ok.title,
        "Distance-headway distribution of the ASEP {L = 100}"
    );
}
