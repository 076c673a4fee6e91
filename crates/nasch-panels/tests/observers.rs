//! Time-headway and space-time panels from configs: every bad input named by file, line and
//! field, and a space-time panel's data bit-identical whatever the thread count.

use nasch_panels::config::Panel;
use nasch_panels::output::space_time_csv;
use nasch_panels::progress::Silent;
use nasch_panels::rows::{Row, SpaceTimeRow};
use nasch_panels::runner::run_panel;
use std::path::Path;

const HEADWAY: &str = r#"[figure]
id = "th"
observable = "time_headway"
x_max = 30
[model]
vmax = 1
p = 0.5
[run]
length = 1000
warmup = 1000
steps = 2000
replicas = 4
[[series]]
density = 0.3
"#;

const SPACE_TIME: &str = r#"[figure]
id = "st"
observable = "space_time"
[model]
vmax = 5
p = 0.5
[run]
length = 2000
warmup = 500
[space_time]
sites = 300
steps = 200
[[series]]
density = 0.1
[[series]]
density = 0.2
"#;

fn error(text: &str) -> String {
    Panel::from_toml(Path::new("obs.toml"), text)
        .map(|_| ())
        .expect_err(text)
        .to_string()
}

#[test]
fn bad_time_headway_and_space_time_inputs_say_what_is_allowed() {
    let cases = [
        (
            HEADWAY.replace("[[series]]\ndensity = 0.3", "[[series]]\ndensity = 0.3\nvmax = 2\nsource = \"two_cluster\""),
            "series[0].source",
            "time-headway theory",
        ),
        (
            HEADWAY.replace("replicas = 4", "replicas = 4\ndetectors = 0"),
            "run.detectors",
            "the detector set is empty",
        ),
        (
            HEADWAY.replace("replicas = 4", "replicas = 4\ndetectors = 7"),
            "run.detectors",
            "must divide",
        ),
        (
            HEADWAY.replace("\"time_headway\"", "\"gap\"").replace("replicas = 4", "replicas = 4\ndetectors = 10"),
            "run.detectors",
            "only a panel with figure.observable = \"time_headway\"",
        ),
        (
            HEADWAY.replace("[[series]]\ndensity = 0.3", "[[series]]\ndensity = 0.3\nsource = \"exact_ring\""),
            "series[0].source",
            "time headways come from two_cluster",
        ),
        (
            SPACE_TIME.replace("sites = 300", "sites = 3000"),
            "space_time.sites",
            "larger than series[0]'s ring",
        ),
        (
            SPACE_TIME.replace("steps = 200", "steps = 2000000"),
            "space_time.sites",
            "bytes per diagram",
        ),
        (
            SPACE_TIME.replace("sites = 300", "sites = 0"),
            "space_time.sites",
            "at least 1",
        ),
        (
            SPACE_TIME.replace("[space_time]\nsites = 300\nsteps = 200\n", ""),
            "space_time",
            "needs a [space_time] table",
        ),
        (
            SPACE_TIME.replace("\"space_time\"", "\"gap\"\nx_max = 10"),
            "space_time",
            "only a panel with figure.observable = \"space_time\"",
        ),
        (
            format!("{SPACE_TIME}[[series]]\ndensity = 0.1\nsource = \"two_cluster\"\nvmax = 1\nlabel = \"t\"\n"),
            "series[2].source",
            "no theory draws a space-time diagram",
        ),
        (
            format!("{SPACE_TIME}[[expect]]\npeaks = 1\n"),
            "expect",
            "no claims",
        ),
        (
            HEADWAY.replace("x_max = 30\n", ""),
            "figure.x_max",
            "missing field `x_max`",
        ),
    ];
    for (text, field, why) in cases {
        let e = error(&text);
        assert!(e.starts_with("obs.toml:"), "{e}");
        assert!(e.contains(field), "no field {field}: {e}");
        assert!(e.contains(why), "no `{why}`: {e}");
    }
}

#[test]
fn space_time_panels_are_the_same_on_any_thread_count() {
    let panel = Panel::from_toml(Path::new("st.toml"), SPACE_TIME).unwrap();
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| run_panel(&panel, &Silent).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.diagrams(), two.diagrams());
    let csv = space_time_csv(&one);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(SpaceTimeRow::COLUMNS.join(",").as_str()));
    assert_eq!(csv.lines().count(), 1 + 2 * 200);
    let first = lines.next().unwrap();
    let cells = first.rsplit(',').next().unwrap();
    assert_eq!(cells.len(), 300);
    assert!(cells.chars().all(|ch| ch == '.' || ch.is_ascii_digit()));
}
