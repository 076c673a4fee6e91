//! Pictures from configs: a space-time panel drawn bit-identically whatever the thread count,
//! and a faceted panel naming every density and source.

use nasch_panels::config::Panel;
use nasch_panels::progress::Silent;
use nasch_panels::runner::run_panel;
use std::path::Path;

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

const FACETS: &str = r#"[figure]
id = "f"
observable = "gap"
x_max = 40
layout = "facets"
[model]
vmax = 2
p = 0.5
[run]
length = 1000
warmup = 2000
steps = 10000
sample_every = 10
replicas = 8
seed = 4
[[series]]
density = 0.1
[[series]]
density = 0.2
[[series]]
density = 0.1
source = "comf"
vmax = 2
"#;

#[test]
fn space_time_pictures_are_the_same_on_any_thread_count() {
    let panel = Panel::from_toml(Path::new("st.toml"), SPACE_TIME).unwrap();
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let r = pool.install(|| run_panel(&panel, &Silent).unwrap());
        nasch_plot::space_time::render(&r).unwrap()
    };
    assert_eq!(on(1), on(2));
}

#[test]
fn a_faceted_panel_names_every_density_and_source() {
    let p = Panel::from_toml(Path::new("f.toml"), FACETS).unwrap();
    let r = run_panel(&p, &Silent).unwrap();
    let (_, svg) = nasch_plot::render_panel(&r).unwrap();
    for caption in ["c = 0.1", "c = 0.2", "Monte Carlo", "COMF"] {
        assert!(svg.contains(caption), "no {caption}");
    }
}
