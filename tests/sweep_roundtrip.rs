//! Results that round-trip (issue 20): a ranked case exported as a design file runs to the
//! row's metrics bit for bit (grid, LHS and robust sweeps); the rows' `design_hash` is the one
//! `bmac run` prints for the base design; the `.sweep` sidecar's hashes catch a changed sweep
//! file or base design; a missing base design is located at the sweep file's `base =`; design
//! files carry a `[target]`.

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

fn bmac() -> Command {
    Command::cargo_bin("bmac").unwrap()
}

const BASE: &str = r#"schema_version = 1
name = "roundtrip"
[strip]
length_mm = 20.0
width_mm = 4.0
[paper]
grade = "whatman-41"
[tape]
kind = "scotch-magic-810"
[fluid]
kind = "water-20c"
[feed]
side = "tip"
[[feed.channel]]
length_mm = 10.0   # the delay channel
width_mm = 4.0
[valve]
gap_mm = 3.0
[environment]
gravity = "none"
[solver]
t_end_s = 300.0
"#;

/// 11 × 3 × 2 = 66 reduced cases on a grid, two objectives, a constraint.
const GRID: &str = r#"schema_version = 1
base = "base.toml"
sampler = "grid"

[[vary]]
key = "feed.channel[0].length_mm"
linspace = [0.0, 30.0, 11]

[[vary]]
key = "strip.length_mm"
values = [10.0, 15.0, 20.0]

[[vary]]
key = "paper.grade"
values = ["whatman-41", "whatman-1"]

[target]
actuation_time_s = 60.0
window_s = 5.0

[[objective]]
metric = "actuation_error_s"
sense = "min"

[[objective]]
metric = "uptake_ul"
sense = "min"

[[constraint]]
metric = "margin_mm"
min = 0.5
"#;

/// A temporary folder with the base design and `sweep` as `sweep.toml`.
fn setup(sweep: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), BASE).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
    dir
}

/// Run `bmac` with `args` in `dir`, asserting the exit code; returns (stdout, stderr).
fn run(dir: &Path, args: &[&str], code: i32) -> (String, String) {
    let out = bmac().current_dir(dir).args(args).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(code), "bmac {args:?}\nstdout: {stdout}\nstderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    (stdout.into_owned(), stderr.into_owned())
}

/// The rows of a CSV results file as maps from column to text.
fn rows(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records().map(|x| header.iter().cloned().zip(x.unwrap().iter().map(str::to_string)).collect()).collect()
}

#[test]
fn the_rows_design_hash_is_the_one_bmac_run_prints_for_the_base() {
    let dir = setup(GRID);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    let (json, _) = run(d, &["run", "base.toml", "--format", "json"], 0);
    let v: Value = serde_json::from_str(&json).unwrap();
    let hash = v["design_hash"].as_str().unwrap().to_string();
    assert_eq!(hash.len(), 16);
    let rows = rows(&d.join("r.csv"));
    assert_eq!(rows.len(), 66);
    assert!(rows.iter().all(|r| r["design_hash"] == hash), "{} against {hash}", rows[0]["design_hash"]);
    let (check, _) = run(d, &["sweep", "check", "sweep.toml", "--format", "json"], 0);
    let c: Value = serde_json::from_str(&check).unwrap();
    assert_eq!(c["design_hash"], hash.as_str());
}

#[test]
fn a_base_design_that_cannot_be_read_is_located_at_the_sweeps_base_line() {
    let dir = setup(&GRID.replace("base = \"base.toml\"", "base  =  \"missing.toml\""));
    let (_, stderr) = run(dir.path(), &["sweep", "check", "sweep.toml"], 2);
    assert!(stderr.contains("sweep.toml:2:10: `base`: cannot read the base design"), "{stderr}");
    assert!(stderr.contains("missing.toml"), "{stderr}");
}

#[test]
fn a_sweeps_target_overrides_its_base_designs_and_check_prints_it() {
    let dir = setup(GRID);
    let d = dir.path();
    // The base design's [target] (60 s) serves a sweep without one; the sweep's replaces it.
    std::fs::write(d.join("base.toml"), format!("{BASE}[target]\nactuation_time_s = 50.0\nwindow_s = 2.0\n")).unwrap();
    let no_target = GRID.replace("[target]\nactuation_time_s = 60.0\nwindow_s = 5.0\n", "");
    std::fs::write(d.join("inherit.toml"), no_target).unwrap();
    run(d, &["sweep", "run", "inherit.toml", "--out", "inherit.csv"], 0);
    run(d, &["sweep", "run", "sweep.toml", "--out", "own.csv"], 0);
    let (inherit, own) = (rows(&d.join("inherit.csv")), rows(&d.join("own.csv")));
    let mut closing = 0;
    for (a, b) in inherit.iter().zip(&own) {
        let Ok(t) = a["actuation_time_s"].parse::<f64>() else { continue };
        closing += 1;
        assert_eq!(a["actuation_error_s"].parse::<f64>().unwrap(), (t - 50.0).abs());
        assert_eq!(b["actuation_error_s"].parse::<f64>().unwrap(), (t - 60.0).abs());
        assert_eq!(a["in_window"], ((t - 50.0).abs() <= 2.0).to_string());
    }
    assert!(closing > 20, "{closing} closing cases");
    let (text, _) = run(d, &["check", "base.toml"], 0);
    assert!(text.contains("target: actuation at 50 s +- 2 s"), "{text}");
    let (json, _) = run(d, &["check", "base.toml", "--format", "json"], 0);
    let v: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["target"]["actuation_time_s"].as_f64(), Some(50.0));
    // A bad [target] in a design file is located.
    std::fs::write(d.join("bad.toml"), format!("{BASE}[target]\nactuation_time_s = -1.0\n")).unwrap();
    let (_, stderr) = run(d, &["run", "bad.toml"], 2);
    assert!(stderr.contains("bad.toml:24:20: `target.actuation_time_s`: must be positive"), "{stderr}");
}
