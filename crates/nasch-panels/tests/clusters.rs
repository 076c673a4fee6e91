//! n-cluster series from configs: the cluster size `n` is required, checked and named in every
//! error; the curve is tabulated with its flux and labelled by its `n`.

use nasch_panels::config::{Panel, SeriesSource};
use std::path::Path;

const PANEL: &str = r#"[figure]
id = "nc"
observable = "gap"
x_max = 20
[model]
vmax = 2
p = 0.5
[run]
length = 1000
warmup = 100
steps = 200
replicas = 2
[[series]]
density = 0.2
[[series]]
density = 0.2
source = "n_cluster"
n = 3
"#;

fn error(text: &str) -> String {
    Panel::from_toml(Path::new("nc.toml"), text)
        .map(|_| ())
        .expect_err(text)
        .to_string()
}

#[test]
fn bad_cluster_sizes_say_what_is_allowed() {
    let cases = [
        (
            PANEL.replace("n = 3", "n = 7"),
            "series[1].source",
            "n ≤ 6 for vmax = 2",
        ),
        (PANEL.replace("n = 3", "n = 0"), "series[1].n", "at least 1"),
        (PANEL.replace("n = 3\n", ""), "series[1].source", "needs n"),
        (
            PANEL.replace("source = \"n_cluster\"", "source = \"comf\""),
            "series[1].n",
            "remove the key",
        ),
        (
            PANEL
                .replace("vmax = 2", "vmax = 5")
                .replace("n = 3", "n = 4"),
            "series[1].source",
            "n ≤ 3 for vmax = 4 … 6",
        ),
        (
            PANEL.replace("observable = \"gap\"", "observable = \"time_headway\""),
            "series[1].source",
            "gap, jam-distance and speed",
        ),
        (
            PANEL
                .replace("observable = \"gap\"", "observable = \"jam_distance\"")
                .replace("source = \"n_cluster\"\nn = 3", "source = \"comf\""),
            "series[1].source",
            "COMF gives gap and speed distributions only",
        ),
        (
            PANEL
                .replace("observable = \"gap\"", "observable = \"time_headway\"")
                .replace("source = \"n_cluster\"\nn = 3", "source = \"comf2\""),
            "series[1].source",
            "source = \"comf2\" gives gap, jam-distance and speed",
        ),
        (
            PANEL
                .replace("vmax = 2", "vmax = 11")
                .replace("source = \"n_cluster\"\nn = 3", "source = \"comf2\""),
            "series[1].source",
            "1 <= vmax <= 10 for comf2",
        ),
        (
            format!("{PANEL}[[expect]]\nagrees_with = \"n_cluster\"\n"),
            "agrees_with",
            "cluster size",
        ),
    ];
    for (text, field, why) in cases {
        let e = error(&text);
        assert!(e.contains("nc.toml:"), "no file and line in: {e}");
        assert!(e.contains(field), "{field} not named in: {e}");
        assert!(e.contains(why), "'{why}' not in: {e}");
    }
}

#[test]
fn an_n_cluster_series_is_labelled_and_tabulated_with_its_flux() {
    let panel = Panel::from_toml(Path::new("nc.toml"), PANEL).unwrap();
    let s = &panel.series[1];
    assert_eq!(s.label, "c = 0.2 (3-cluster)");
    let SeriesSource::Theory(t) = &s.source else {
        panic!("not a theory series")
    };
    assert_eq!(t.n, Some(3));
    let curve = t.evaluate(panel.observable, 20).unwrap();
    let total: f64 = curve.p.iter().sum();
    assert!(total > 0.99 && total <= 1.0 + 1e-12, "{total}");
    let flux = curve.flux.unwrap();
    // 3-cluster at c = 0.2, p = 0.5: a flux between the mean-field-like n = 1 and Monte Carlo.
    assert!(flux > 0.2 && flux < 0.25, "{flux}");
}

#[test]
fn a_pair_comf_series_gives_gaps_and_jam_distances_with_its_flux() {
    for observable in ["gap", "jam_distance"] {
        let text = PANEL
            .replace(
                "observable = \"gap\"",
                &format!("observable = \"{observable}\""),
            )
            .replace("source = \"n_cluster\"\nn = 3", "source = \"comf2\"");
        let panel = Panel::from_toml(Path::new("nc.toml"), &text).unwrap();
        let s = &panel.series[1];
        assert_eq!(s.label, "c = 0.2 (pair COMF)");
        let SeriesSource::Theory(t) = &s.source else {
            panic!("not a theory series")
        };
        let curve = t.evaluate(panel.observable, 20).unwrap();
        let total: f64 = curve.p.iter().sum();
        assert!(total > 0.5 && total <= 1.0 + 1e-12, "{observable}: {total}");
        // vmax = 2, p = 0.5, c = 0.2: the Monte Carlo flux is 0.2386 (README accuracy table).
        let flux = curve.flux.unwrap();
        assert!((flux - 0.2390).abs() < 0.0005, "{flux}");
    }
}
