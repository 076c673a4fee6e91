//! Every kind of expectation reports a deliberately false claim as a failure, with the numbers
//! that decided, and passes the true version of the claim.

use nasch_panels::checks::{evaluate_panel, report_line};
use nasch_panels::config::Panel;
use nasch_panels::runner::run_panel;
use std::path::Path;

fn outcomes(toml: &str) -> Vec<(bool, String)> {
    let panel = Panel::from_toml(Path::new("test.toml"), toml).unwrap_or_else(|e| panic!("{e}"));
    let r = run_panel(&panel, &nasch_panels::progress::Silent).unwrap();
    evaluate_panel(&r)
        .into_iter()
        .map(|(e, o)| (o.passed, report_line(&r, &e, &o)))
        .collect()
}

const VMAX5: &str = r#"
[figure]
id = "t"
observable = "gap"
x_max = 30
[model]
vmax = 5
p = 0.5
[run]
length = 4000
warmup = 4000
steps = 4000
sample_every = 10
replicas = 8
seed = 3
[[series]]
density = 0.05
[[series]]
density = 0.30
"#;

fn single(claims: &str) -> Vec<(bool, String)> {
    outcomes(&format!("{VMAX5}\n{claims}"))
}

#[test]
fn peaks_mode_and_mass_claims_fail_when_false() {
    let true_claims = single(
        "[[expect]]\nseries = 0.05\npeaks = 1\nmode_at_least = 5\nmass_below = { x = 5, max = 0.02 }\nmass_at = { x = 0, max = 0.01 }\n[[expect]]\nseries = 0.30\nmode_at = 0\npeak_at = 0\nmode_at_most = 0\n[[expect]]\nincreasing_at = 0",
    );
    for (ok, line) in &true_claims {
        assert!(ok, "{line}");
        assert!(line.starts_with("PASS t (test.toml:"), "{line}");
    }
    let false_claims = single(
        "[[expect]]\nseries = 0.05\npeaks = 2\nmode_at = 0\nmode_at_most = 2\nmass_below = { x = 5, min = 0.5 }\nmass_at = { x = 9, max = 0.001 }\npeak_at = 0\n[[expect]]\nseries = 0.30\nmode_at_least = 3\n[[expect]]\nincreasing_at = 20",
    );
    let expect = [
        "peaks = 2: found 1",
        "peak_at = 0: significant peaks at x = [",
        "mode_at = 0: most probable x =",
        "mode_at_most = 2",
        "P(x < 5) =",
        "P(9) =",
        "mode_at_least = 3: most probable x = 0",
        "increasing_at = 20",
    ];
    assert_eq!(false_claims.len(), expect.len());
    for ((ok, line), want) in false_claims.iter().zip(expect) {
        assert!(!ok, "should fail: {line}");
        assert!(line.starts_with("FAIL t (test.toml:"), "{line}");
        assert!(line.contains(want), "{line} lacks {want}");
        assert!(
            line.contains('\n'),
            "a failure shows the deciding numbers: {line}"
        );
    }
    // The peak list shows positions, heights, prominences and their errors.
    assert!(
        false_claims[0].1.contains("prominence"),
        "{}",
        false_claims[0].1
    );
}

const VMAX1: &str = r#"
[figure]
id = "t1"
observable = "jam_distance"
x_max = 20
[model]
vmax = 1
p = 0.5
[run]
length = 4000
warmup = 2000
steps = 4000
sample_every = 10
replicas = 8
seed = 5
[[series]]
density = 0.3
[[series]]
density = 0.6
"#;

#[test]
fn agreement_and_ordering_claims_fail_when_false() {
    let good = outcomes(&format!(
        "{VMAX1}\n[[expect]]\nagrees_with = \"two_cluster\"\n[[expect]]\nstationary = true"
    ));
    for (ok, line) in &good {
        assert!(ok, "{line}");
    }
    // Same data against the wrong theory, for gaps: the mean-field curve is not NaSch vmax = 1.
    let wrong_theory = outcomes(
        &format!("{VMAX1}\n[[expect]]\nagrees_with = \"mean_field\"")
            .replace("jam_distance", "gap"),
    );
    assert!(wrong_theory.iter().all(|(ok, _)| !ok));
    assert!(
        wrong_theory[0].1.contains("theory"),
        "{}",
        wrong_theory[0].1
    );
    // vmax = 1 data are the vmax = 1 theory at every density: no ordering of distances.
    let no_order = outcomes(&format!(
        "{VMAX1}\n[[expect]]\ndiffers_more_at_lower_density = \"two_cluster\""
    ));
    assert!(!no_order[0].0, "{}", no_order[0].1);
    assert!(
        no_order[0].1.contains("not significantly smaller"),
        "{}",
        no_order[0].1
    );
}

#[test]
fn a_peak_that_does_not_move_fails_outer_peak_decreasing() {
    // Eq. (2) peaks at j = 0 for every c: the outermost peak does not move.
    let o = outcomes(
        "[figure]\nid = \"th\"\nobservable = \"gap\"\nx_max = 20\n[[series]]\ndensity = 0.1\nsource = \"mean_field\"\n[[series]]\ndensity = 0.4\nsource = \"mean_field\"\n[[expect]]\nouter_peak_decreasing = true\n[[expect]]\npeaks = 1",
    );
    assert!(!o[0].0, "{}", o[0].1);
    assert!(
        o[0].1
            .contains("outermost significant peak at x = 0, 0 for"),
        "{}",
        o[0].1
    );
    assert!(o[1].0 && o[2].0, "{o:?}");
}

#[test]
fn the_exact_ring_tells_a_state_that_has_not_relaxed() {
    // Strict agreement: the run's own ring, within the standard errors alone.
    let good = outcomes(&format!(
        "{VMAX1}\n[[expect]]\nagrees_with = \"exact_ring\""
    ));
    assert!(good.iter().all(|(ok, _)| *ok), "{good:?}");
    assert!(good[0].1.contains("within 5σ (largest"), "{}", good[0].1);
    // Sampled right after the uniformly random start, the gaps are not yet stationary.
    let early = VMAX1
        .replace("warmup = 2000", "warmup = 0")
        .replace("steps = 4000", "steps = 3")
        .replace("sample_every = 10", "sample_every = 1")
        .replace("jam_distance", "gap");
    let o = outcomes(&format!(
        "{early}\n[[expect]]\nagrees_with = \"exact_ring\""
    ));
    assert!(o.iter().any(|(ok, _)| !ok), "{o:?}");
}

#[test]
fn a_run_without_warmup_is_not_stationary() {
    // From speeds 0, the first steps are spent accelerating: without warm-up the flux of the
    // first half of a short run is lower than that of the second.
    let text = VMAX5
        .replace("warmup = 4000", "warmup = 0")
        .replace("steps = 4000", "steps = 40")
        .replace("sample_every = 10", "sample_every = 1")
        + "\n[[expect]]\nseries = 0.05\nstationary = true";
    let o = outcomes(&text);
    assert!(!o[0].0, "{}", o[0].1);
    assert!(o[0].1.contains("warm-up is too short"), "{}", o[0].1);
}

#[test]
fn a_regime_claim_fails_when_the_peaks_say_otherwise() {
    // Eq. (2) has its one peak at j = 0 at every density.
    let base = "[figure]\nid = \"th\"\nobservable = \"gap\"\nx_max = 20\n[[series]]\ndensity = 0.2\nsource = \"mean_field\"\n";
    let o = outcomes(&format!(
        "{base}[[expect]]\nregime = \"one_peak\"\n[[expect]]\nregime = \"jammed_and_free\"\n[[expect]]\nregime = \"two_peaks_off_zero\""
    ));
    assert!(o[0].0, "{}", o[0].1);
    for (ok, line) in &o[1..] {
        assert!(!ok, "{line}");
        assert!(
            line.contains("significant peaks at x = [0], one peak"),
            "{line}"
        );
    }
    let e = Panel::from_toml(
        Path::new("test.toml"),
        &format!("{base}[[expect]]\nregime = \"two_peaks\""),
    )
    .map(|_| ())
    .unwrap_err()
    .to_string();
    assert!(e.contains("test.toml:") && e.contains("regime"), "{e}");
}

#[test]
fn lane_claims_fail_when_false() {
    // Two lanes, vmax 5, p 0.25: the symmetric rule beside keep-right, on a grid across the
    // flux maximum (c_m near 0.13).
    let base = r#"
[figure]
id = "lanes"
observable = "gap"
x_max = 30
plot = "lane_usage"
[model]
vmax = 5
p = 0.25
lanes = 2
p_change = 1.0
[run]
length = 1000
warmup = 1000
steps = 4000
sample_every = 10
replicas = 16
seed = 5
[[sweep]]
lane_rule = "symmetric"
density = { from = 0.02, to = 0.36, step = 0.02 }
[[sweep]]
lane_rule = "keep_right"
density = { from = 0.02, to = 0.36, step = 0.02 }
"#;
    // One run for the true claims (the first three) and the false ones.
    let o = outcomes(&format!(
        "{base}[[expect]]\nlane_rule = \"symmetric\"\nlanes_alike = true\n\
         [[expect]]\nlane_rule = \"keep_right\"\nmore_in_lane = 1\n\
         [[expect]]\nlane_rule = \"symmetric\"\nchange_rate_peak_above_flux_maximum = true\n\
         [[expect]]\nlane_rule = \"keep_right\"\nlanes_alike = true\n\
         [[expect]]\nlane_rule = \"symmetric\"\nmore_in_lane = 1\n\
         [[expect]]\nlane_rule = \"keep_right\"\nmore_in_lane = 2\n"
    ));
    assert_eq!(o.len(), 6);
    for (k, (ok, line)) in o.iter().enumerate() {
        assert_eq!(*ok, k < 3, "{line}");
    }
    // Below the flux maximum only: the rate is largest at the last point, short of c_m.
    let low = base.replace("to = 0.36", "to = 0.12").replace(
        "[[sweep]]\nlane_rule = \"keep_right\"\ndensity = { from = 0.02, to = 0.12, step = 0.02 }\n",
        "",
    );
    let o = outcomes(&format!(
        "{low}[[expect]]\nchange_rate_peak_above_flux_maximum = true\n"
    ));
    assert!(!o[0].0, "{}", o[0].1);
    // A lane claim on one lane, and lane 0, are config errors naming the field.
    for text in [
        format!("{VMAX5}[[expect]]\nlanes_alike = true\n"),
        format!("{base}[[expect]]\nmore_in_lane = 0\n"),
    ] {
        let e = Panel::from_toml(Path::new("test.toml"), &text)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("test.toml:") && e.contains("expect[0]."), "{e}");
    }
}

#[test]
fn open_lane_claims_fail_when_false() {
    // Two lanes of an open road under keep-right: the right lane fuller at low density (entry
    // 0.2 below exit 1), the lanes alike where the exit jams the road (exit 0.1, entry 1).
    let base = r#"
[figure]
id = "open-lanes"
observable = "gap"
x_max = 30
plot = "phase_diagram"
[model]
vmax = 5
p = 0.25
boundary = "open"
lanes = 2
p_change = 1.0
lane_rule = "keep_right"
[run]
length = 100
warmup = 1000
steps = 4000
sample_every = 10
replicas = 8
seed = 5
[[sweep]]
alpha = [0.2, 1.0]
beta = [0.1, 1.0]
"#;
    let o = outcomes(&format!(
        "{base}[[expect]]\nalpha = {{ max = 0.2 }}\nbeta = {{ min = 1.0 }}\nmore_in_lane = 1\n\
         [[expect]]\nalpha = {{ min = 1.0 }}\nbeta = {{ max = 0.1 }}\nlanes_alike = true\n\
         [[expect]]\nalpha = {{ max = 0.2 }}\nbeta = {{ min = 1.0 }}\nlanes_alike = true\n\
         [[expect]]\nalpha = {{ max = 0.2 }}\nbeta = {{ min = 1.0 }}\nmore_in_lane = 2\n"
    ));
    assert_eq!(o.len(), 4);
    for (k, (ok, line)) in o.iter().enumerate() {
        assert_eq!(*ok, k < 2, "{line}");
    }
}

#[test]
fn slow_vehicle_claims_fail_when_false() {
    // Slow vehicles (vmax 2) among vmax 5, p 0.25 at c = 0.05, on one lane and on two.
    let base = r#"
[figure]
id = "kinds"
observable = "gap"
x_max = 30
plot = "slow_fraction"
[model]
vmax = 5
p = 0.25
slow_vmax = 2
[run]
length = 500
warmup = 2000
steps = 3000
sample_every = 10
replicas = 16
seed = 7
[[sweep]]
density = [0.05]
slow_fraction = [0.02, 0.5]
[[sweep]]
lanes = 2
p_change = 1.0
density = [0.05]
slow_fraction = [0.02, 0.5]
"#;
    // The true claims first, then their false versions: on two lanes the fast vehicles pass
    // (their speed is not the slow ones', the flux exceeds the slow free flow), and one lane
    // carries less than two.
    let o = outcomes(&format!(
        "{base}[[expect]]\nlanes = 1\nkinds_same_speed = true\n\
         [[expect]]\nlanes = 1\nflux_capped_by_slow = true\n\
         [[expect]]\nlanes = 2\nslow_fraction = 0.02\nflux_above_lanes = 1\n\
         [[expect]]\nlanes = 2\nslow_fraction = 0.02\nkinds_same_speed = true\n\
         [[expect]]\nlanes = 2\nslow_fraction = 0.02\nflux_capped_by_slow = true\n\
         [[expect]]\nlanes = 1\nslow_fraction = 0.02\nflux_above_lanes = 2\n"
    ));
    assert_eq!(o.len(), 6);
    for (k, (ok, line)) in o.iter().enumerate() {
        assert_eq!(*ok, k < 3, "{line}");
    }
    // Without slow vehicles, or compared with its own road: config errors naming the field.
    for text in [
        format!("{VMAX5}[[expect]]\nflux_capped_by_slow = true\n"),
        format!("{base}[[expect]]\nlanes = 2\nflux_above_lanes = 2\n"),
        base.replace("slow_vmax = 2", "slow_vmax = 6"),
        base.replace("slow_vmax = 2", "slow_vmax = 2\nslow_p = 1.5"),
        base.replace("slow_fraction = [0.02, 0.5]", "slow_fraction = [0.1, 1.5]"),
    ] {
        let e = Panel::from_toml(Path::new("test.toml"), &text)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("test.toml:"), "{e}");
    }
}
