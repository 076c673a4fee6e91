//! Bad keys of slow vehicles in a config are errors naming the file, the line, the field and
//! what is allowed; good ones give the engine the slow vehicles asked for.

use nasch_panels::config::Panel;
use std::path::Path;

const HEAD: &str = "[figure]\nid = \"t\"\nobservable = \"gap\"\nx_max = 20\n[run]\nlength = 100\nwarmup = 10\nsteps = 100\nreplicas = 2\n";

fn panel(model: &str, series: &str) -> Result<Panel, String> {
    let text = format!("{HEAD}[model]\n{model}\n[[series]]\ndensity = 0.2\n{series}\n");
    Panel::from_toml(Path::new("kinds.toml"), &text).map_err(|e| e.to_string())
}

#[test]
fn bad_slow_keys_name_line_field_and_what_is_allowed() {
    let road = "vmax = 5\np = 0.5";
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "slow_fraction = 1.5\nslow_vmax = 2",
            "",
            "model.slow_fraction",
            "[0, 1], got 1.5",
        ),
        (
            "slow_fraction = 0.1\nslow_vmax = 6",
            "",
            "model.slow_vmax",
            "between 1 and the road's vmax = 5, got 6",
        ),
        (
            "slow_fraction = 0.1\nslow_vmax = 0",
            "",
            "model.slow_vmax",
            "between 1",
        ),
        (
            "slow_fraction = 0.1",
            "slow_p = 1.2",
            "series[0].slow_p",
            "[0, 1], got 1.2",
        ),
        ("slow_vmax = 2", "", "model.slow_vmax", "set slow_fraction"),
        (
            "",
            "vehicles = \"slow\"",
            "series[0].vehicles",
            "set slow_fraction",
        ),
        (
            "slow_fraction = 0.1",
            "vehicles = \"slower\"",
            "series[0].vehicles",
            "`fast` or `slow`",
        ),
        (
            "slow_fraction = 0.1\nlanes = 2",
            "vehicles = \"slow\"\nlane = 1",
            "series[0].vehicles",
            "remove lane or vehicles",
        ),
    ];
    for (model, series, field, why) in cases {
        let model = format!("{road}\n{model}");
        let e = panel(&model, series).map(|_| ()).expect_err(&model);
        assert!(e.starts_with("kinds.toml:"), "{model}: {e}");
        let line = e["kinds.toml:".len()..].chars().next();
        assert!(
            line.is_some_and(|c| c.is_ascii_digit()),
            "{model}: no line: {e}"
        );
        assert!(
            e.contains(field),
            "{model} / {series}: no field {field}: {e}"
        );
        assert!(e.contains(why), "{model} / {series}: no `{why}`: {e}");
    }
}

#[test]
fn slow_vehicles_refuse_what_is_for_one_kind() {
    let road = "vmax = 5\np = 0.5";
    // Beside what is for one kind of vehicle only, and on the ASEP.
    let zone = format!(
        "{HEAD}[model]\n{road}\nslow_fraction = 0.1\n[[zone]]\nfirst_site = 1\nsites = 10\np = 0.9\n[[series]]\ndensity = 0.2\n"
    );
    let asep =
        format!("{HEAD}[model]\nkind = \"asep\"\nslow_fraction = 0.1\n[[series]]\ndensity = 0.2\n");
    let plot =
        format!("{HEAD}plot = \"slow_fraction\"\n[model]\n{road}\n[[sweep]]\ndensity = [0.1]\n")
            .replacen("[run]", "plot = \"slow_fraction\"\n[run]", 1)
            .replacen("\nplot = \"slow_fraction\"\n[model]", "\n[model]", 1);
    let open = format!(
        "{HEAD}[model]\n{road}\nboundary = \"open\"\nalpha = 0.5\nbeta = 0.5\nslow_fraction = 0.1\n[[series]]\nlabel = \"o\"\n"
    );
    for (text, field, why) in [
        (
            open,
            "model.slow_fraction",
            "an open road has one kind of vehicle",
        ),
        (
            zone,
            "model.slow_fraction",
            "zones are for one kind of vehicle",
        ),
        (asep, "model.slow_fraction", "the ASEP has one"),
        (plot, "figure.plot", "set slow_fraction"),
    ] {
        let e = Panel::from_toml(Path::new("kinds.toml"), &text)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("kinds.toml:") && e.contains(field) && e.contains(why),
            "{e}"
        );
    }
}

/// A kind's distances between jams and time headways are shown (its own: the engine's test
/// `the_kinds_add_up_to_the_road` counts them), beside its lane changes and lane usage.
#[test]
fn each_kind_shows_its_jams_and_time_headways() {
    for observable in ["jam_distance", "time_headway"] {
        let text = HEAD.replace("\"gap\"", &format!("\"{observable}\""))
            + if observable == "time_headway" {
                "detectors = 5\n"
            } else {
                ""
            }
            + "[model]\nvmax = 5\np = 0.5\nslow_fraction = 0.2\nslow_vmax = 2\n\
               [[series]]\ndensity = 0.3\nvehicles = \"slow\"\n\
               [[series]]\ndensity = 0.3\nvehicles = \"fast\"\n[[series]]\ndensity = 0.3\n";
        let p = Panel::from_toml(Path::new("kinds.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
        let r = nasch_panels::runner::run_panel(&p, &nasch_panels::progress::Silent).unwrap();
        assert_eq!(r.series.len(), 3, "{observable}");
        let mass = |j: usize| r.series[j].points.iter().map(|e| e.mean).sum::<f64>();
        assert!(
            mass(0) > 0.5 && mass(1) > 0.5,
            "{observable}: {} {}",
            mass(0),
            mass(1)
        );
        assert_ne!(r.series[0].points, r.series[1].points, "{observable}");
        let kinds = r.series[0].mc.as_ref().unwrap().kinds.as_ref().unwrap();
        // Slow vehicles on one lane never change lanes, and all are in lane 1.
        assert_eq!(kinds.change_rate[1].mean, 0.0);
        assert_eq!(kinds.share[0][1].mean, 1.0);
    }
}

#[test]
fn slow_keys_reach_the_engine() {
    let p = panel(
        "vmax = 5\np = 0.5\nslow_fraction = 0.25\nslow_vmax = 3",
        "slow_p = 0.1\nvehicles = \"slow\"",
    )
    .unwrap();
    let run = p.series[0].mc().unwrap();
    let slow = run.slow.unwrap().engine();
    assert_eq!((slow.fraction, slow.vmax, slow.p), (0.25, 3, Some(0.1)));
    assert_eq!(run.kind_shown.map(|k| k.as_str()), Some("slow"));
    assert!(
        p.series[0].label.contains("slow vehicles"),
        "{}",
        p.series[0].label
    );
    // A sweep's slow fraction is an axis: a grid point per fraction.
    let text = format!(
        "{HEAD}[model]\nvmax = 5\np = 0.5\nslow_vmax = 2\n[[sweep]]\ndensity = [0.1, 0.2]\nslow_fraction = {{ from = 0.0, to = 0.5, step = 0.25 }}\n"
    );
    let p = Panel::from_toml(Path::new("kinds.toml"), &text).unwrap();
    let fractions: Vec<f64> = p
        .series
        .iter()
        .filter_map(|s| Some(s.mc()?.slow?.fraction))
        .collect();
    assert_eq!(fractions, vec![0.0, 0.0, 0.25, 0.25, 0.5, 0.5]);
}
