//! Bad lane keys in a config are errors naming the file, the line, the field and what is
//! allowed; good ones give the engine the lanes asked for.

use nasch_panels::config::Panel;
use std::path::Path;

const HEAD: &str = "[figure]\nid = \"t\"\nobservable = \"gap\"\nx_max = 20\n[run]\nlength = 100\nwarmup = 10\nsteps = 100\nreplicas = 2\n";

fn panel(model: &str, series: &str) -> Result<Panel, String> {
    let text = format!("{HEAD}[model]\n{model}\n[[series]]\ndensity = 0.2\n{series}\n");
    Panel::from_toml(Path::new("lanes.toml"), &text).map_err(|e| e.to_string())
}

#[test]
fn bad_lane_keys_name_line_field_and_what_is_allowed() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "vmax = 5\np = 0.5\nlanes = 0",
            "",
            "lanes",
            "between 1 and 8, got 0",
        ),
        (
            "vmax = 5\np = 0.5\nlanes = 9",
            "",
            "lanes",
            "between 1 and 8, got 9",
        ),
        (
            "vmax = 5\np = 0.5\nlanes = 2\np_change = 1.5",
            "",
            "model.p_change",
            "[0, 1], got 1.5",
        ),
        (
            "vmax = 5\np = 0.5\nlanes = 2\np_change = -0.1",
            "",
            "model.p_change",
            "[0, 1]",
        ),
        (
            "vmax = 5\np = 0.5\nlanes = 2\nlane_rule = \"left\"",
            "",
            "model.lane_rule",
            "`symmetric` or `keep_right`",
        ),
        (
            "vmax = 5\np = 0.5\nlanes = 2\nlane_ahead = \"far\"",
            "",
            "model.lane_ahead",
            "gap_ge_l",
        ),
        (
            "vmax = 5\np = 0.5\np_change = 0.5",
            "",
            "p_change",
            "set lanes",
        ),
        (
            "vmax = 5\np = 0.5\nlanes = 2",
            "lane = 3",
            "series[0].lane",
            "lanes are 1..=2",
        ),
        ("vmax = 5\np = 0.5", "lane = 1", "series[0].lane", "lanes"),
        (
            "kind = \"asep\"\nlanes = 2",
            "",
            "lanes",
            "the ASEP has none",
        ),
        (
            "vmax = 5\np = 0.5",
            "source = \"mean_field\"\nlanes = 2",
            "lanes",
            "no theory has lanes",
        ),
    ];
    for (model, series, field, why) in cases {
        let e = panel(model, series).map(|_| ()).expect_err(model);
        assert!(e.starts_with("lanes.toml:"), "{model}: {e}");
        let line = e["lanes.toml:".len()..].chars().next();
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
fn lane_keys_reach_the_engine() {
    let p = panel(
        "vmax = 5\np = 0.5\nlanes = 3\np_change = 0.5\nlane_rule = \"keep_right\"\nlane_ahead = \"gap_gt_l\"\nlook_back = 2",
        "lane = 2",
    )
    .unwrap();
    let run = p.series[0].mc().unwrap();
    let lanes = run.lanes.engine();
    assert_eq!(lanes.count, 3);
    assert_eq!(lanes.change.p_change, 0.5);
    assert_eq!(lanes.change.rule, nasch_core::LaneRule::KeepRight);
    assert_eq!(lanes.change.ahead, nasch_core::AheadRule::GapAbove);
    assert_eq!(lanes.change.look_back, Some(2));
    assert_eq!(run.lane, Some(1));
    // Density per lane: round(c K L) vehicles.
    assert_eq!(p.series[0].vehicles(), Some(60));
}

#[test]
fn a_space_time_panel_shows_the_lanes_of_one_run() {
    let text = |series: &str| {
        format!(
            "[figure]\nid = \"st\"\nobservable = \"space_time\"\n[model]\nvmax = 5\np = 0.25\nlanes = 2\n\
             [run]\nlength = 200\nwarmup = 100\nseed = 4\n[space_time]\nfirst_site = 0\nsites = 200\nsteps = 30\n{series}"
        )
    };
    let two = "[[series]]\ndensity = 0.2\nlane = 1\n[[series]]\ndensity = 0.2\nlane = 2\n[[series]]\ndensity = 0.3\nlane = 2\n";
    let p = Panel::from_toml(Path::new("st.toml"), &text(two)).unwrap();
    assert_eq!(nasch_panels::runner::space_time_runs(&p), vec![0, 0, 2]);
    let r = nasch_panels::runner::run_space_time(&p).unwrap();
    let d = r.diagrams();
    // The first two series are the two lanes of one road of 80 vehicles: every row holds them
    // all between the two lanes.
    let occupied = |k: usize, t: u64| {
        d[k].row(t)
            .iter()
            .filter(|&&c| c != nasch_core::SpaceTime::EMPTY)
            .count()
    };
    for t in 0..30 {
        assert_eq!(occupied(0, t) + occupied(1, t), 80, "row {t}");
    }
    let json = nasch_panels::output::space_time_json(&r, None);
    assert!(json.contains("\"stream\": \"0 << 32\""), "{json}");
    assert!(json.contains("\"stream\": \"2 << 32\""), "{json}");
    // Without `lane` a space-time series of several lanes is an error naming it.
    let e = Panel::from_toml(Path::new("st.toml"), &text("[[series]]\ndensity = 0.2\n"))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("st.toml:") && e.contains("series[0].lane"),
        "{e}"
    );
}

/// An open road of two lanes: each lane's series reads its own current, the road's the mean
/// of the lanes' (the current reads per lane); the `alpha` and `beta` filters of an
/// `[[expect]]` table are checked intervals.
#[test]
fn an_open_road_of_two_lanes_reads_per_lane() {
    let text = format!(
        "{HEAD}sample_every = 5\n[model]\nvmax = 5\np = 0.25\nboundary = \"open\"\nlanes = 2\n\
         p_change = 1.0\nlane_rule = \"keep_right\"\n\
         [[series]]\nalpha = 0.3\nbeta = 0.9\n\
         [[series]]\nalpha = 0.3\nbeta = 0.9\nlane = 1\n\
         [[series]]\nalpha = 0.3\nbeta = 0.9\nlane = 2\n"
    );
    let p = Panel::from_toml(Path::new("open.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
    let run = p.series[0].mc().unwrap();
    assert_eq!(run.lanes.count, 2);
    assert!(run.open.is_some());
    let r = nasch_panels::runner::run_panel(&p, &nasch_panels::progress::Silent).unwrap();
    // Each series is its own run: rerun the engine on each one's replicas and read the lanes.
    for (j, lane) in [(0, None), (1, Some(0)), (2, Some(1))] {
        let mc = p.series[j].mc().unwrap();
        let each: Vec<f64> = (0..p.run.replicas)
            .map(|replica| {
                let unit = nasch_panels::runner::Unit { series: j, replica };
                let params = nasch_panels::runner::unit_params(&p, mc, unit);
                let got = nasch_core::run(&params).unwrap();
                let m = got.lanes.as_deref().unwrap();
                assert!(m.open);
                let exits = |k: usize| m.lanes[k].exits as f64 / m.steps as f64;
                match lane {
                    Some(k) => exits(k),
                    None => (exits(0) + exits(1)) / 2.0,
                }
            })
            .collect();
        let mean = each.iter().sum::<f64>() / each.len() as f64;
        let flux = r.series[j].mc.as_ref().unwrap().flux.mean;
        assert!(
            (flux - mean).abs() < 1e-12,
            "series {j}: {flux} against {mean}"
        );
    }
    for (filter, why) in [
        (
            "alpha = { min = 0.6, max = 0.5 }",
            "min = 0.6 is above max = 0.5",
        ),
        ("beta = {}", "give min, max or both"),
        ("alpha = { max = 0.1 }", "no series has"),
    ] {
        let bad = format!("{text}[[expect]]\n{filter}\nlanes_alike = true\n");
        let e = Panel::from_toml(Path::new("open.toml"), &bad)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("open.toml:") && e.contains("expect[0]."),
            "{e}"
        );
        assert!(e.contains(why), "{filter}: {e}");
    }
}

/// Beside series of several lanes a one-lane series says "1 lane" in its label (as a sweep's
/// one-lane curves do); on a panel of one lane it says nothing of lanes.
#[test]
fn a_one_lane_series_says_so_beside_several() {
    let text = |second: &str| {
        format!("{HEAD}[model]\nvmax = 5\np = 0.5\n[[series]]\ndensity = 0.2\n{second}")
    };
    let beside =
        text("[[series]]\ndensity = 0.2\nlanes = 2\n[[series]]\ndensity = 0.3\nlanes = 1\n");
    let p = Panel::from_toml(Path::new("l.toml"), &beside).unwrap_or_else(|e| panic!("{e}"));
    let labels: Vec<&str> = p.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(
        labels,
        ["c = 0.2 (1 lane)", "c = 0.2 (2 lanes)", "c = 0.3 (1 lane)"]
    );
    let alone = text("[[series]]\ndensity = 0.3\n");
    let p = Panel::from_toml(Path::new("l.toml"), &alone).unwrap_or_else(|e| panic!("{e}"));
    let labels: Vec<&str> = p.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["c = 0.2", "c = 0.3"]);
    // A panel of two lanes (named in its title) with one series of one lane.
    let one = format!(
        "{HEAD}[model]\nvmax = 5\np = 0.5\nlanes = 2\n[[series]]\ndensity = 0.2\n\
         [[series]]\ndensity = 0.2\nlanes = 1\n"
    );
    let p = Panel::from_toml(Path::new("l.toml"), &one).unwrap_or_else(|e| panic!("{e}"));
    let labels: Vec<&str> = p.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["c = 0.2", "c = 0.2 (1 lane)"]);
}
