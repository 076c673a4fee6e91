//! The command line as a user meets it: bad input, interrupted runs, reproducibility.
//!
//! Each test runs the real `xtask` binary on small configs in a scratch directory.

mod common;

use common::*;
use std::path::Path;

/// A config that is refused: what is wrong with it, its text made from [`GOOD`] (`g`) and the
/// part of it before the first `[[series]]` (`head`), the field the message names and what it
/// says is allowed.
struct Bad {
    what: &'static str,
    text: fn(&str, &str) -> String,
    field: &'static str,
    allowed: &'static str,
}

const BAD: &[Bad] = &[
    Bad {
        what: "syntax",
        text: |g, _| g.replace("[model]", "[model"),
        field: "",
        allowed: "unclosed table, expected `]`",
    },
    Bad {
        what: "unknown key",
        text: |g, _| g.replace("x_max = 15", "x_max = 15\ncolour = \"red\""),
        field: "figure.colour",
        allowed: "expected one of",
    },
    Bad {
        what: "wrong type",
        text: |g, _| g.replace("x_max = 15", "x_max = \"fifteen\""),
        field: "figure.x_max",
        allowed: "invalid type",
    },
    Bad {
        what: "missing key",
        text: |g, _| g.replace("x_max = 15\n", ""),
        field: "figure",
        allowed: "missing field `x_max`",
    },
    Bad {
        what: "no series",
        text: |g, _| g.split("[[series]]").next().unwrap().to_string(),
        field: "series",
        allowed: "at least one curve",
    },
    Bad {
        what: "same label",
        text: |g, _| g.replace("density = 0.5", "density = 0.2"),
        field: "series[1].label",
        allowed: "two series have the label",
    },
    Bad {
        what: "density 0",
        text: |g, _| g.replace("density = 0.5", "density = 0.0"),
        field: "series[1].density",
        allowed: "0 < c <= 1",
    },
    Bad {
        what: "density > 1",
        text: |g, _| g.replace("density = 0.5", "density = 1.5"),
        field: "series[1].density",
        allowed: "0 < c <= 1",
    },
    Bad {
        what: "no vehicles",
        text: |g, _| g.replace("density = 0.5", "density = 0.0001"),
        field: "series[1].density",
        allowed: "smallest density is 1/L",
    },
    Bad {
        what: "length 0",
        text: |g, _| g.replace("length = 500", "length = 0"),
        field: "run.length",
        allowed: "at least 1",
    },
    Bad {
        what: "length huge",
        text: |g, _| g.replace("length = 500", "length = 100000000000"),
        field: "run.length",
        allowed: "between 1 and 1000000000",
    },
    Bad {
        what: "vmax 0",
        text: |g, _| g.replace("vmax = 1", "vmax = 0"),
        field: "model.vmax",
        allowed: "between 1 and 255",
    },
    Bad {
        what: "vmax huge",
        text: |g, _| g.replace("vmax = 1", "vmax = 100000"),
        field: "model.vmax",
        allowed: "between 1 and 255",
    },
    Bad {
        what: "p < 0",
        text: |g, _| g.replace("p = 0.5", "p = -0.1"),
        field: "model.p",
        allowed: "in [0, 1]",
    },
    Bad {
        what: "p > 1",
        text: |g, _| g.replace("p = 0.5", "p = 1.5"),
        field: "model.p",
        allowed: "in [0, 1]",
    },
    Bad {
        what: "p nan",
        text: |g, _| g.replace("p = 0.5", "p = nan"),
        field: "model.p",
        allowed: "in [0, 1]",
    },
    Bad {
        what: "steps 0",
        text: |g, _| g.replace("steps = 2000", "steps = 0"),
        field: "run.steps",
        allowed: "at least 1",
    },
    Bad {
        what: "replicas 0",
        text: |g, _| g.replace("replicas = 4", "replicas = 0"),
        field: "run.replicas",
        allowed: "at least 1",
    },
    Bad {
        what: "replicas 1",
        text: |g, _| g.replace("replicas = 4", "replicas = 1"),
        field: "run.replicas",
        allowed: "at least 2 replicas",
    },
    Bad {
        what: "sample_every 0",
        text: |g, _| g.replace("sample_every = 10", "sample_every = 0"),
        field: "run.sample_every",
        allowed: "at least 1",
    },
    Bad {
        what: "x_max > ring",
        text: |g, _| g.replace("x_max = 15", "x_max = 600"),
        field: "figure.x_max",
        allowed: "at most L − 1 = 499",
    },
    Bad {
        what: "two_cluster vmax",
        text: |g, _| g.replace("vmax = 1", "vmax = 5"),
        field: "series[2].source",
        allowed: "needs vmax = 1",
    },
    Bad {
        what: "theory c = 1",
        text: |g, _| g.replace("density = 0.2\nsource", "density = 1.0\nsource"),
        field: "series[2].density",
        allowed: "0 < c < 1 for a theory curve",
    },
    Bad {
        what: "negative",
        text: |g, _| g.replace("warmup = 200", "warmup = -5"),
        field: "run.warmup",
        allowed: "expected a whole number >= 0",
    },
    Bad {
        what: "sweep step 0",
        text: |_, head| {
            format!(
                "{}[sweep]\ndensity = {{ from = 0.1, to = 0.5, step = 0 }}\n",
                head
            )
        },
        field: "sweep[0].density",
        allowed: "step must be positive",
    },
    Bad {
        what: "no detectors",
        text: |g, _| {
            g.replace("\"gap\"", "\"time_headway\"")
                .replace("seed = 7", "seed = 7\ndetectors = 0")
        },
        field: "run.detectors",
        allowed: "the detector set is empty",
    },
    Bad {
        what: "time-headway theory vmax",
        text: |g, _| {
            g.replace("\"gap\"", "\"time_headway\"")
                .replace("vmax = 1", "vmax = 3")
        },
        field: "series[2].source",
        allowed: "time-headway theory",
    },
    Bad {
        what: "bad initial state",
        text: |g, _| g.replace("seed = 7", "seed = 7\ninitial = \"jammed\""),
        field: "run.initial",
        allowed: "expected one of `random`, `homogeneous`, `megajam`",
    },
    Bad {
        what: "p0 without the slow-to-start model",
        text: |g, _| g.replace("p = 0.5", "p = 0.5\np0 = 0.7"),
        field: "model.p0",
        allowed: "set kind = \"vdr\"",
    },
    Bad {
        what: "p0 out of range",
        text: |g, _| g.replace("p = 0.5", "kind = \"vdr\"\np = 0.5\np0 = 1.5"),
        field: "model.p0",
        allowed: "must be in [0, 1], got 1.5",
    },
    Bad {
        what: "slow-to-start without p0",
        text: |g, _| g.replace("p = 0.5", "kind = \"vdr\"\np = 0.5"),
        field: "series[0].p0",
        allowed: "needs p0",
    },
    Bad {
        what: "theory of the slow-to-start model",
        text: |g, _| g.replace("p = 0.5", "kind = \"vdr\"\np = 0.5\np0 = 0.7"),
        field: "series[2].source",
        allowed: "for the slow-to-start model",
    },
    Bad {
        what: "initial state of a theory curve",
        text: |g, _| {
            g.replace(
                "source = \"two_cluster\"",
                "source = \"two_cluster\"\ninitial = \"megajam\"",
            )
        },
        field: "series[2].initial",
        allowed: "has no initial state",
    },
    Bad {
        what: "window larger than the ring",
        text: |_, head| {
            format!(
                "{}[space_time]\nsites = 600\nsteps = 100\n[[series]]\ndensity = 0.2\n",
                head.replace("\"gap\"", "\"space_time\"")
            )
        },
        field: "space_time.sites",
        allowed: "larger than series[0]'s ring",
    },
    Bad {
        what: "entry probability out of range",
        text: |_, head| format!("{head}[[series]]\nboundary = \"open\"\nalpha = 1.5\nbeta = 0.5\n"),
        field: "series[0].alpha",
        allowed: "must be in [0, 1], got 1.5",
    },
    Bad {
        what: "an open road's key on a ring",
        text: |g, _| g.replace("p = 0.5", "p = 0.5\nalpha = 0.3"),
        field: "model.alpha",
        allowed: "is an open road's",
    },
    Bad {
        what: "a density on an open road",
        text: |_, head| {
            format!(
                "{head}[[series]]\nboundary = \"open\"\nalpha = 0.5\nbeta = 0.5\ndensity = 0.2\n"
            )
        },
        field: "series[0].density",
        allowed: "has no density to set",
    },
    Bad {
        what: "an initial state on an open road",
        text: |_, head| {
            format!(
            "{head}[[series]]\nboundary = \"open\"\nalpha = 0.5\nbeta = 0.5\ninitial = \"megajam\"\n"
        )
        },
        field: "series[0].initial",
        allowed: "starts empty",
    },
    Bad {
        what: "an open road without its exit probability",
        text: |_, head| format!("{head}[[series]]\nboundary = \"open\"\nalpha = 0.5\n"),
        field: "series[0].beta",
        allowed: "needs beta",
    },
    Bad {
        what: "a bulk window off the road",
        text: |_, head| {
            format!(
            "{head}[observe]\nfirst_site = 400\nsites = 200\n[[series]]\nboundary = \"open\"\nalpha = 0.5\nbeta = 0.5\n"
        )
        },
        field: "observe.sites",
        allowed: "must lie on series[0]'s road of sites 1 to 500",
    },
    Bad {
        what: "a bulk window on a ring",
        text: |g, _| format!("{g}[observe]\nsites = 10\n"),
        field: "observe",
        allowed: "bulk window of an open road",
    },
    Bad {
        what: "an open road of the ASEP",
        text: |_, head| {
            format!(
                "{}[[series]]\nalpha = 0.5\nbeta = 0.5\n",
                head.replace("vmax = 1\np = 0.5", "kind = \"asep\"\nboundary = \"open\"")
            )
        },
        field: "model.boundary",
        allowed: "not the ASEP",
    },
    Bad {
        what: "exact_open beyond vmax = 1",
        text: |_, head| {
            format!(
            "{}[[series]]\nalpha = 0.5\nbeta = 0.5\n[[series]]\nalpha = 0.5\nbeta = 0.5\nsource = \"exact_open\"\n",
            head.replace("vmax = 1", "vmax = 2\nboundary = \"open\"")
                .replace("\"gap\"", "\"density_profile\"")
                .replace("x_max = 15\n", "")
        )
        },
        field: "series[1].source",
        allowed: "NaSch with vmax = 1",
    },
    Bad {
        what: "a zone off the ring",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 450\nsites = 100\np = 0.9\n[[series]]\ndensity = 0.2\n")
        },
        field: "zone[0]",
        allowed: "sites 450..=549 run off series[0]'s ring of 500 sites",
    },
    Bad {
        what: "a zone's p above 1",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 10\nsites = 100\np = 1.5\n[[series]]\ndensity = 0.2\n")
        },
        field: "zone[0].p",
        allowed: "must be in [0, 1], got 1.5",
    },
    Bad {
        what: "a zone's vmax above the road's",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 10\nsites = 100\nvmax = 2\n[[series]]\ndensity = 0.2\n")
        },
        field: "zone[0].vmax",
        allowed: "vmax 2 is above series[0]'s vmax 1",
    },
    Bad {
        what: "overlapping zones",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 10\nsites = 100\np = 0.9\n[[zone]]\nfirst_site = 50\nsites = 10\np = 0.1\n[[series]]\ndensity = 0.2\n")
        },
        field: "zone[1]",
        allowed: "overlaps zone[0] (sites 10..=109)",
    },
    Bad {
        what: "a zone that changes nothing",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 10\nsites = 100\n[[series]]\ndensity = 0.2\n")
        },
        field: "zone[0]",
        allowed: "needs its own p or vmax",
    },
    Bad {
        what: "a zone beside a theory curve",
        text: |g, _| format!("{g}[[zone]]\nfirst_site = 10\nsites = 100\np = 0.9\n"),
        field: "zone[0]",
        allowed: "series[2] is a theory curve (two_cluster)",
    },
    Bad {
        what: "an exact ring with zones beyond 14 sites",
        text: |_, head| {
            format!(
                "{}[[zone]]\nfirst_site = 10\nsites = 10\np = 0.9\n[[series]]\ndensity = 0.2\n[[series]]\ndensity = 0.2\nsource = \"exact_ring\"\n",
                head.replace("\"gap\"", "\"density_profile\"").replace("x_max = 15\n", "")
            )
        },
        field: "zone[0]",
        allowed: "series[1] is a theory curve (exact_ring) on the road with these zones",
    },
    Bad {
        what: "a zone change without a zone",
        text: |_, head| format!("{head}[[series]]\ndensity = 0.2\nzone_sites = 10\n"),
        field: "series[0].zone_sites",
        allowed: "this panel has none: add a [[zone]] table",
    },
    Bad {
        what: "a zone change onto the next zone",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 10\nsites = 10\np = 0.9\n[[zone]]\nfirst_site = 30\nsites = 10\np = 0.1\n[[series]]\ndensity = 0.2\nzone_sites = 30\n")
        },
        field: "zone[1]",
        allowed: "with series[0]'s zone change (zone of 30 sites): overlaps zone[0]",
    },
    Bad {
        what: "a zone change's p above 1",
        text: |_, head| {
            format!("{head}[[zone]]\nfirst_site = 10\nsites = 10\np = 0.9\n[[series]]\ndensity = 0.2\nzone_p = 1.5\n")
        },
        field: "series[0].zone_p",
        allowed: "a zone's braking probability is in [0, 1], got 1.5",
    },
    Bad {
        what: "a window off the ring",
        text: |_, head| {
            format!("{head}[[window]]\nname = \"up\"\nfirst_site = 450\nsites = 100\n[[series]]\ndensity = 0.2\nwindow = \"up\"\n")
        },
        field: "window[0]",
        allowed: "sites 450..=549 run off series[0]'s ring of 500 sites",
    },
    Bad {
        what: "a series naming no window",
        text: |_, head| {
            format!("{head}[[window]]\nname = \"up\"\nfirst_site = 10\nsites = 100\n[[series]]\ndensity = 0.2\nwindow = \"down\"\n")
        },
        field: "series[0].window",
        allowed: "no [[window]] is called \"down\"; the panel's windows are: \"up\"",
    },
    Bad {
        what: "a detector outside its window",
        text: |_, head| {
            format!("{head}[[window]]\nname = \"up\"\nfirst_site = 10\nsites = 100\ndetector = 200\n[[series]]\ndensity = 0.2\n")
        },
        field: "window[0].detector",
        allowed: "the detector is a site of the window, 10..=109, got 200",
    },
    Bad {
        what: "two windows of one name",
        text: |_, head| {
            format!("{head}[[window]]\nname = \"up\"\nfirst_site = 10\nsites = 10\n[[window]]\nname = \"up\"\nfirst_site = 30\nsites = 10\n[[series]]\ndensity = 0.2\n")
        },
        field: "window[1].name",
        allowed: "is called \"up\" already",
    },
    Bad {
        what: "a homogeneous series on a panel without zones",
        text: |_, head| format!("{head}[[series]]\ndensity = 0.2\nhomogeneous = true\n"),
        field: "homogeneous",
        allowed: "this panel has no [[zone]]",
    },
    Bad {
        what: "a profile claim on a panel of distributions",
        text: |_, head| {
            format!("{head}[[window]]\nname = \"a\"\nfirst_site = 10\nsites = 10\n[[window]]\nname = \"b\"\nfirst_site = 30\nsites = 10\n[[series]]\ndensity = 0.2\n[[expect]]\nhigher_in = [\"a\", \"b\"]\n")
        },
        field: "expect[0].higher_in",
        allowed: "for density_profile or speed_profile panels",
    },
];

#[test]
fn bad_configs_are_refused_with_file_line_field_and_nothing_is_written() {
    let dir = scratch("bad");
    let out = dir.join("out");
    let head = GOOD.split("[[series]]").next().unwrap();
    for &Bad {
        what,
        text,
        field,
        allowed,
    } in BAD
    {
        let cfg = write(&dir, "small.toml", &text(GOOD, head));
        let o = figures(&cfg, &out);
        let err = stderr(&o);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{what}: exit code; stderr:\n{err}"
        );
        let located = format!("{}:", cfg.display());
        assert!(err.contains(&located), "{what}: no file in\n{err}");
        let after = &err[err.find(&located).unwrap() + located.len()..];
        // Every problem has a line, except a missing [[series]], which has no place in the file.
        let has_line = after.chars().next().is_some_and(|c| c.is_ascii_digit());
        assert!(has_line || what == "no series", "{what}: no line in\n{err}");
        assert!(err.contains(field), "{what}: no field `{field}` in\n{err}");
        assert!(err.contains(allowed), "{what}: no `{allowed}` in\n{err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(
            files_in(&out).iter().all(|f| !f.starts_with("small")),
            "{what}: wrote {:?}",
            files_in(&out)
        );
    }
}

#[test]
fn bad_config_leaves_existing_outputs_untouched_and_other_panels_run() {
    let dir = scratch("keep");
    let out = dir.join("out");
    let cfg = write(&dir, "small.toml", GOOD);
    figures_ok(&cfg, &out);
    let before = snapshot(&out, "small");
    write(&dir, "small.toml", &GOOD.replace("p = 0.5", "p = 2"));
    let other = write(
        &dir,
        "other.toml",
        &GOOD.replace("id = \"small\"", "id = \"other\""),
    );
    let o = xtask(&[
        "figures",
        "--config",
        cfg.to_str().unwrap(),
        "--config",
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        snapshot(&out, "small"),
        before,
        "the previous outputs changed"
    );
    assert!(out.join("other.csv").exists(), "the valid panel still ran");
    assert!(String::from_utf8_lossy(&o.stdout).contains("other:"));
}

#[test]
fn bad_command_lines_exit_2_with_a_message() {
    let dir = scratch("args");
    let good = write(&dir, "small.toml", GOOD);
    let not_utf8 = dir.join("binary.toml");
    std::fs::write(&not_utf8, [0x5b, 0xff, 0xfe, 0x5d]).unwrap();
    let file = write(&dir, "plain-file", "x");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "figures".into(),
                "--config".into(),
                dir.join("missing.toml").display().to_string(),
            ],
            "cannot read",
        ),
        (
            vec![
                "figures".into(),
                "--config".into(),
                dir.display().to_string(),
            ],
            "is a directory",
        ),
        (
            vec![
                "figures".into(),
                "--config".into(),
                not_utf8.display().to_string(),
            ],
            "not UTF-8",
        ),
        (
            vec![
                "figures".into(),
                "--config".into(),
                good.display().to_string(),
                "--out".into(),
                file.join("sub").display().to_string(),
            ],
            "cannot create the directory",
        ),
        (
            vec!["figures".into(), "--only".into(), "fig99".into()],
            "no panel has this figure.id",
        ),
        (
            vec!["figures".into(), "--frobnicate".into()],
            "unknown option \"--frobnicate\"",
        ),
        (
            vec!["figures".into(), "--threads".into(), "zero".into()],
            "--threads needs a whole number",
        ),
        (
            vec!["check".into(), "--seeds".into(), "0".into()],
            "--seeds must be at least 1",
        ),
        (vec!["paint".into()], "unknown command"),
        (vec![], "no command given"),
    ];
    for (args, want) in cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let o = xtask(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: no `{want}` in\n{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Usage errors show the usage line.
    assert!(stderr(&xtask(&["figures", "--nope"])).contains("usage: cargo xtask"));
}

/// CSV, the JSON without its `run_info`, and the SVG of panel `id` in `dir`.
fn data(dir: &Path, id: &str) -> (String, serde_json::Value, String) {
    let csv = std::fs::read_to_string(dir.join(format!("{id}.csv"))).unwrap();
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{id}.json"))).unwrap())
            .unwrap();
    json.as_object_mut().unwrap().remove("run_info");
    let svg = std::fs::read_to_string(dir.join(format!("{id}.svg"))).unwrap();
    (csv, json, svg)
}

#[test]
fn same_config_and_seed_give_identical_files_whatever_the_threads_and_company() {
    let dir = scratch("repro");
    let cfg = write(&dir, "small.toml", GOOD);
    let other = write(
        &dir,
        "other.toml",
        &GOOD
            .replace("id = \"small\"", "id = \"other\"")
            .replace("seed = 7", "seed = 8"),
    );
    let mut runs = Vec::new();
    for (i, threads) in ["1", "2", "8", "2"].iter().enumerate() {
        let out = dir.join(format!("out{i}"));
        let mut args = vec![
            "figures",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
        ];
        if i == 3 {
            // With another panel before it.
            args.splice(1..1, ["--config", other.to_str().unwrap()]);
        }
        let o = xtask(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        runs.push(data(&out, "small"));
    }
    for r in &runs[1..] {
        assert_eq!(r.0, runs[0].0, "CSV differs");
        assert_eq!(r.1, runs[0].1, "JSON differs");
        assert_eq!(r.2, runs[0].2, "SVG differs");
    }
    assert!(runs[0].0.starts_with(
        "series,source,observable,model,vmax,p,density,length,x,probability,stderr\n"
    ));
    assert_eq!(
        runs[0].0.lines().count(),
        1 + 3 * 16,
        "a row for every x of every series"
    );

    // Another seed: other Monte Carlo numbers, the same theory rows.
    let out = dir.join("seed");
    let reseeded = write(&dir, "small.toml", &GOOD.replace("seed = 7", "seed = 70"));
    figures_ok(&reseeded, &out);
    let (csv, _, _) = data(&out, "small");
    let rows = |s: &str, src: &str| -> Vec<String> {
        s.lines()
            .filter(|l| l.contains(src))
            .map(String::from)
            .collect()
    };
    assert_ne!(rows(&csv, ",mc,"), rows(&runs[0].0, ",mc,"));
    assert_eq!(
        rows(&csv, ",two_cluster,"),
        rows(&runs[0].0, ",two_cluster,")
    );
}

#[test]
fn killed_run_leaves_previous_outputs_intact_and_a_rerun_completes() {
    let dir = scratch("kill");
    let out = dir.join("out");
    let cfg = write(&dir, "small.toml", GOOD);
    figures_ok(&cfg, &out);
    let before = snapshot(&out, "small");
    // The same panel with ~10^11 car-updates: it is still running when killed.
    let long = long_config(&dir, "small.toml");
    start_and_kill(&[
        "figures",
        "--config",
        long.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        snapshot(&out, "small"),
        before,
        "the previous outputs changed"
    );
    write(&dir, "small.toml", GOOD);
    figures_ok(&cfg, &out);
    assert!(
        files_in(&out).iter().all(|f| !f.ends_with(".tmp")),
        "{:?}",
        files_in(&out)
    );
}

#[test]
fn check_reports_and_exits_nonzero_on_a_false_claim() {
    let dir = scratch("check");
    let cfg = write(
        &dir,
        "small.toml",
        &format!(
            "{GOOD}\n[[expect]]\nseries = 0.5\npeaks = 3\n[[expect]]\nseries = 0.5\npeaks = 1\n"
        ),
    );
    let o = xtask(&["check", "--config", cfg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("FAIL small"), "{out}");
    assert!(out.contains("peaks = 3: found 1"), "{out}");
    assert!(out.contains("PASS small"), "{out}");
    assert!(out.contains("1 of 2 expectations hold"), "{out}");
}
