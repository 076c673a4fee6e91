//! Sharded runs: `figures --shard I/N` and `merge` give the bytes of a one-machine run, for any
//! `N` and any order of the shard files, and every way shard files can fail to belong together
//! is refused with exit 2 and nothing written.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs every shard of `cfg` for `n` shards into `dir`; the shard files in shard order.
fn shards(cfg: &Path, n: u64, dir: &Path) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let spec = format!("{i}/{n}");
            let o = xtask(&[
                "figures",
                "--config",
                cfg.to_str().unwrap(),
                "--shard",
                &spec,
                "--out",
                dir.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            dir.join(format!("small.shard-{i}-of-{n}.json"))
        })
        .collect()
}

fn merge(paths: &[&Path], out: &Path) -> std::process::Output {
    let mut args = vec!["merge", "--out", out.to_str().unwrap()];
    args.extend(paths.iter().map(|p| p.to_str().unwrap()));
    xtask(&args)
}

/// Shards `cfg` into each of `counts`, merges them in reverse order, and requires the bytes of
/// the single run `single`.
fn merges_to(cfg: &Path, counts: &[u64], dir: &Path, single: &[Vec<u8>], what: &str) {
    for &n in counts {
        let files = shards(cfg, n, &dir.join(format!("s{n}")));
        let refs: Vec<&Path> = files.iter().rev().map(|p| p.as_path()).collect();
        let out = dir.join(format!("merged-{n}"));
        let o = merge(&refs, &out);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(pictures_and_data(&out), single, "{what} ({n} shards)");
    }
}

/// CSV, PNG and SVG of panel `small` in `dir` (the JSON differs in `run_info` only).
fn pictures_and_data(dir: &Path) -> Vec<Vec<u8>> {
    ["csv", "png", "svg"]
        .iter()
        .map(|e| std::fs::read(dir.join(format!("small.{e}"))).unwrap())
        .collect()
}

#[test]
fn a_sweep_shards_and_merges_to_the_bytes_of_a_single_run_on_any_thread_count() {
    let dir = scratch("sweep-shards");
    let cfg = write(&dir, "small.toml", SWEEP);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    let rows = String::from_utf8(single[0].clone()).unwrap();
    assert_eq!(
        rows.lines().count(),
        1 + 16,
        "one CSV row per grid point:\n{rows}"
    );
    let o = xtask(&[
        "figures",
        "--config",
        cfg.to_str().unwrap(),
        "--threads",
        "1",
        "--out",
        dir.join("one").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        pictures_and_data(&dir.join("one")),
        single,
        "1 thread differs"
    );
    // 16 points x 3 replicas = 48 units over 5 shards.
    let sdir = dir.join("s5");
    let files = shards(&cfg, 5, &sdir);
    let refs: Vec<&Path> = files.iter().rev().map(|p| p.as_path()).collect();
    let out = dir.join("merged");
    let o = merge(&refs, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(pictures_and_data(&out), single, "merged sweep differs");
}

#[test]
fn a_slow_to_start_sweep_of_both_branches_shards_and_merges_to_the_bytes_of_a_single_run() {
    let dir = scratch("vdr-shards");
    let text = SWEEP
        .replace("plot = \"coexistence\"", "plot = \"fundamental_diagram\"")
        .replace(
            "seed = 11",
            "seed = 11\n\n[model]\nkind = \"vdr\"\np0 = 0.75",
        )
        .replace(
            "[sweep]\nvmax = [2, 5]\np = [0.25, 0.5]\n",
            "[[sweep]]\nvmax = 5\np = 0.015625\ninitial = \"homogeneous\"\n",
        )
        + "[[sweep]]\nvmax = 5\np = 0.015625\ninitial = \"megajam\"\ndensity = [0.1, 0.2]\n";
    let cfg = write(&dir, "small.toml", &text);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    let csv = String::from_utf8(single[0].clone()).unwrap();
    assert!(
        csv.lines().next().unwrap().ends_with(",p0,initial"),
        "{csv}"
    );
    assert!(csv.contains(",0.75,megajam"), "{csv}");
    merges_to(&cfg, &[2, 3], &dir, &single, "merged VDR sweep differs");
}

/// A sweep on a ring with zones (a slippery one and a speed limit) shards and merges to the
/// bytes of a single run: the zones travel with the config text in the shard files.
#[test]
fn a_sweep_with_zones_shards_and_merges_to_the_bytes_of_a_single_run() {
    let dir = scratch("zone-shards");
    let text = SWEEP.replace("plot = \"coexistence\"", "plot = \"fundamental_diagram\"")
        + "[[zone]]\nfirst_site = 101\nsites = 100\np = 0.8\n[[zone]]\nfirst_site = 300\nsites = 50\nvmax = 2\n";
    let cfg = write(&dir, "small.toml", &text);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    let plain = write(
        &dir,
        "plain.toml",
        &SWEEP.replace("plot = \"coexistence\"", "plot = \"fundamental_diagram\""),
    );
    figures_ok(&plain, &dir.join("plain"));
    assert_ne!(
        pictures_and_data(&dir.join("plain"))[0],
        single[0],
        "the zones changed nothing"
    );
    merges_to(&cfg, &[2, 3], &dir, &single, "merged zoned sweep differs");
}

/// A sweep over the zone's length and p, with a table of the road without the zone beside it,
/// shards and merges to the bytes of a single run, and its CSV names each point's zone.
#[test]
fn a_sweep_over_a_zone_s_length_and_p_shards_and_merges_to_the_bytes_of_a_single_run() {
    let dir = scratch("zone-axis-shards");
    let table = "[sweep]\nvmax = [2, 5]\np = [0.25, 0.5]\ndensity = { from = 0.05, to = 0.2, step = 0.05 }\n";
    let text = SWEEP
        .replace("plot = \"coexistence\"", "plot = \"fundamental_diagram\"")
        .replace(
            table,
            "[[sweep]]\nvmax = 2\np = 0.25\nzone_sites = [20, 100]\nzone_p = [0.6, 0.9]\ndensity = [0.1, 0.2]\n\
             [[sweep]]\nvmax = 2\np = 0.25\nhomogeneous = true\ndensity = [0.1, 0.2]\n",
        )
        + "[[zone]]\nfirst_site = 101\nsites = 100\np = 0.8\n";
    assert!(
        text.contains("zone_sites"),
        "the SWEEP table changed: {text}"
    );
    let cfg = write(&dir, "small.toml", &text);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    let csv = String::from_utf8(single[0].clone()).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",zone_p,zone_sites,zone_vmax"),
        "{csv}"
    );
    assert!(
        csv.contains(",0.9,20,\n") && csv.contains(",0.6,100,\n"),
        "{csv}"
    );
    let fluxes: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(8).unwrap())
        .collect();
    assert_eq!(fluxes.len(), 10);
    let mut distinct = fluxes.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(
        distinct.len(),
        10,
        "every zone gives its own flux: {fluxes:?}"
    );
    merges_to(&cfg, &[3], &dir, &single, "merged zone sweep differs");
}

#[test]
fn an_open_road_sweep_shards_and_merges_to_the_bytes_of_a_single_run() {
    let dir = scratch("open-shards");
    let text = r#"[figure]
id = "small"
observable = "gap"
x_max = 10
plot = "phase_diagram"

[model]
kind = "vdr"
p = 0.25
p0 = 0.5
boundary = "open"

[run]
length = 60
warmup = 100
steps = 400
sample_every = 5
replicas = 3
seed = 11

[observe]
first_site = 11
sites = 40

[[sweep]]
vmax = [1, 3]
alpha = [0.3, 0.9]
beta = { from = 0.2, to = 0.8, step = 0.3 }
"#;
    let cfg = write(&dir, "small.toml", text);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    let csv = String::from_utf8(single[0].clone()).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",p0,initial,alpha,beta,first_site,sites"),
        "{csv}"
    );
    assert_eq!(
        csv.lines().count(),
        1 + 12,
        "one row per grid point:\n{csv}"
    );
    assert!(csv.contains(",0.9,0.5,11,40"), "{csv}");
    merges_to(&cfg, &[2, 5], &dir, &single, "merged open sweep differs");
}

#[test]
fn time_headways_shard_and_merge_to_the_bytes_of_a_single_run() {
    let dir = scratch("headway-shards");
    let text = GOOD
        .replace("observable = \"gap\"", "observable = \"time_headway\"")
        .replace("seed = 7", "seed = 7\ndetectors = 100");
    let cfg = write(&dir, "small.toml", &text);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    let csv = String::from_utf8(single[0].clone()).unwrap();
    assert!(csv.contains(",time_headway,"), "{csv}");
    let sdir = dir.join("s3");
    let files = shards(&cfg, 3, &sdir);
    let refs: Vec<&Path> = files.iter().map(|p| p.as_path()).collect();
    let out = dir.join("merged");
    let o = merge(&refs, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        pictures_and_data(&out),
        single,
        "merged time headways differ"
    );
}

/// Windows on a ring with a zone (time headways at their detectors, a homogeneous series
/// beside them) and a profile of the ring shard and merge to the bytes of a single run: the
/// site-by-site counts travel in the shard files.
#[test]
fn windows_and_profiles_shard_and_merge_to_the_bytes_of_a_single_run() {
    let dir = scratch("window-shards");
    let head = GOOD.split("[[series]]").next().unwrap();
    let road = "[[zone]]\nfirst_site = 201\nsites = 100\np = 0.9\n\
        [[window]]\nname = \"up\"\nfirst_site = 101\nsites = 100\n\
        [[window]]\nname = \"down\"\nfirst_site = 301\nsites = 100\ndetector = 310\n";
    let series = "[[series]]\ndensity = 0.3\nwindow = \"up\"\n\
        [[series]]\ndensity = 0.3\nwindow = \"down\"\n\
        [[series]]\ndensity = 0.3\nhomogeneous = true\n";
    let headways = head.replace("\"gap\"", "\"time_headway\"");
    let profile = head
        .replace("\"gap\"", "\"speed_profile\"")
        .replace("x_max = 15\n", "");
    for (i, text) in [
        format!("{headways}{road}{series}"),
        format!("{profile}{road}[[series]]\ndensity = 0.3\n[[series]]\ndensity = 0.6\n"),
        // An open road's windows.
        format!(
            "{}{road}[[series]]\nboundary = \"open\"\nalpha = 0.9\nbeta = 0.9\nwindow = \"up\"\n\
             [[series]]\nboundary = \"open\"\nalpha = 0.9\nbeta = 0.9\nwindow = \"down\"\n",
            head.replace("\"gap\"", "\"time_headway\"")
        ),
    ]
    .iter()
    .enumerate()
    {
        let sub = dir.join(format!("panel{i}"));
        std::fs::create_dir_all(&sub).unwrap();
        let cfg = write(&sub, "small.toml", text);
        figures_ok(&cfg, &sub.join("single"));
        let single = pictures_and_data(&sub.join("single"));
        merges_to(&cfg, &[2, 3], &sub, &single, "merged windows differ");
    }
}

#[test]
fn shards_merge_to_the_bytes_of_a_single_run_for_any_count_and_order() {
    let dir = scratch("shards");
    let cfg = write(&dir, "small.toml", GOOD);
    figures_ok(&cfg, &dir.join("single"));
    let single = pictures_and_data(&dir.join("single"));
    // GOOD has 2 Monte Carlo series x 4 replicas = 8 units: 11 shards leave 3 empty.
    for n in [1u64, 2, 3, 7, 11] {
        let sdir = dir.join(format!("s{n}"));
        let mut files = shards(&cfg, n, &sdir);
        let out = dir.join(format!("merged{n}"));
        let o = if n == 2 {
            merge(&[&sdir], &out) // a directory of shards
        } else {
            files.reverse();
            files.swap(0, (n as usize) / 2);
            let refs: Vec<&Path> = files.iter().map(|p| p.as_path()).collect();
            merge(&refs, &out)
        };
        assert!(o.status.success(), "N = {n}: {}", stderr(&o));
        assert_eq!(
            pictures_and_data(&out),
            single,
            "N = {n}: merged files differ"
        );
    }
    let empty = std::fs::read_to_string(dir.join("s11/small.shard-10-of-11.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&empty).unwrap();
    assert_eq!(v["units"].as_array().unwrap().len(), 0);
    for key in [
        "fingerprint",
        "config_text",
        "nasch_version",
        "git_commit",
        "format_version",
    ] {
        assert!(v.get(key).is_some(), "shard file lacks {key}");
    }
}

/// `merge` of `paths` is refused with exit 2, a message containing `want`, and no output.
fn refused(paths: &[&Path], out: &Path, want: &str) {
    let o = merge(paths, out);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{want}: {err}");
    assert!(err.contains(want), "no `{want}` in\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        files_in(out).is_empty(),
        "{want}: wrote {:?}",
        files_in(out)
    );
}

/// A copy of shard file `from` at `to`, its JSON changed by `edit`.
fn edited(from: &Path, to: &Path, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(from).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(to, v.to_string()).unwrap();
    to.to_path_buf()
}

#[test]
fn shards_that_do_not_belong_together_are_refused() {
    let dir = scratch("refuse");
    let out = dir.join("out");
    let cfg = write(&dir, "small.toml", GOOD);
    let s = shards(&cfg, 3, &dir.join("a"));
    let (s0, s1, s2) = (s[0].as_path(), s[1].as_path(), s[2].as_path());
    refused(&[s0, s2], &out, "the shards 1/3 are absent");
    let twice = dir.join("again.shard-1-of-3.json");
    std::fs::copy(s1, &twice).unwrap();
    refused(&[s0, s1, s2, &twice], &out, "is in two shard files");

    let other = write(
        &dir,
        "other.toml",
        &GOOD.replace("density = 0.5", "density = 0.4"),
    );
    let b = shards(&other, 3, &dir.join("b"));
    refused(&[s0, &b[1], s2], &out, "config fingerprint");
    let seeded = write(&dir, "seeded.toml", &GOOD.replace("seed = 7", "seed = 8"));
    let c = shards(&seeded, 3, &dir.join("c"));
    refused(&[s0, &c[1], s2], &out, "seed 7 against 8");
    let d = dir.join("d");
    std::fs::create_dir_all(&d).unwrap();
    let v = edited(s1, &d.join("v.json"), |v| {
        v["nasch_version"] = "9.9.9".into()
    });
    refused(&[s0, &v, s2], &out, "nasch version");
    let f = edited(s1, &d.join("f.json"), |v| v["format_version"] = 99.into());
    refused(&[s0, &f, s2], &out, "unknown shard format version 99");
    let g = edited(s1, &d.join("g.json"), |v| {
        v["units"][0]["result"]["gap"] = "x".into()
    });
    refused(&[s0, &g, s2], &out, "corrupt shard file");
    let n = edited(s1, &d.join("n.json"), |v| v["format"] = "something".into());
    refused(&[s0, &n, s2], &out, "not a nasch shard file");
    let text = std::fs::read(s1).unwrap();
    let t = d.join("t.json");
    std::fs::write(&t, &text[..text.len() / 2]).unwrap();
    refused(&[s0, &t, s2], &out, "truncated or corrupt");
    refused(&[&dir.join("nothing-here")], &out, "cannot read");
}

#[test]
fn bad_shard_command_lines_exit_2() {
    let dir = scratch("shardargs");
    let cfg = write(&dir, "small.toml", GOOD);
    let c = cfg.to_str().unwrap();
    for (args, want) in [
        (
            vec!["figures", "--config", c, "--shard", "0/2"],
            "--shard needs --out",
        ),
        (
            vec!["figures", "--config", c, "--shard", "2/2", "--out", "x"],
            "0 <= I < N",
        ),
        (
            vec!["figures", "--config", c, "--shard", "a/b", "--out", "x"],
            "--shard needs I/N",
        ),
        (vec!["merge"], "merge needs shard files"),
        (vec!["slurm", "--out", "x"], "--shards N"),
        (
            vec!["slurm", "--shards", "2", "--out", "x", "--wait"],
            "add --submit",
        ),
        (
            vec!["slurm", "--shards", "2", "--out", "x", "--time", "soon"],
            "--time needs",
        ),
        (
            vec!["slurm", "--shards", "2", "--out", "x", "--partition", "a b"],
            "--partition",
        ),
    ] {
        let o = xtask(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(want),
            "{args:?}: no `{want}` in {}",
            stderr(&o)
        );
    }
}

#[test]
fn a_killed_shard_leaves_no_shard_file() {
    let dir = scratch("killshard");
    let out = dir.join("out");
    let long = long_config(&dir, "small.toml");
    let (cfg, o) = (long.to_str().unwrap(), out.to_str().unwrap());
    start_and_kill(&["figures", "--config", cfg, "--shard", "0/2", "--out", o]);
    assert!(files_in(&out).is_empty(), "{:?}", files_in(&out));
}

#[test]
fn slurm_dry_run_writes_an_array_script_and_a_merge_script() {
    let dir = scratch("slurmdry");
    let cfg = write(&dir, "small.toml", GOOD);
    let out = dir.join("job");
    let o = xtask(&[
        "slurm",
        "--shards",
        "4",
        "--out",
        out.to_str().unwrap(),
        "--config",
        cfg.to_str().unwrap(),
        "--partition",
        "short",
        "--time",
        "00:10:00",
        "--cpus-per-task",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("dry run"), "{stdout}");
    assert!(stdout.contains("--dependency=afterok:$ARRAY"), "{stdout}");
    let s = std::fs::read_to_string(out.join("slurm/shards.sbatch")).unwrap();
    for want in [
        "#SBATCH --array=0-3",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=short",
        "#SBATCH --time=00:10:00",
        "--shard \"$SLURM_ARRAY_TASK_ID/4\"",
        "--threads \"${SLURM_CPUS_PER_TASK:-1}\"",
        "shard-%a.out",
    ] {
        assert!(s.contains(want), "no `{want}` in\n{s}");
    }
    let m = std::fs::read_to_string(out.join("slurm/merge.sbatch")).unwrap();
    assert!(m.contains(" merge --out "), "{m}");
    // The scripts are valid shell.
    for f in ["shards.sbatch", "merge.sbatch"] {
        let ok = Command::new("bash")
            .arg("-n")
            .arg(out.join("slurm").join(f))
            .status()
            .unwrap();
        assert!(ok.success(), "{f} is not valid bash");
    }
}
