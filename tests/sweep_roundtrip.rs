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

/// The rows of `bmac sweep rank --format csv` as maps from column to text (numbers are
/// compared as Rust parses them: serde_json's float parsing is not exact to the last bit).
fn ranked_csv(text: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records().map(|x| header.iter().cloned().zip(x.unwrap().iter().map(str::to_string)).collect()).collect()
}

fn number(text: &str) -> Option<f64> {
    (!text.is_empty()).then(|| text.parse().unwrap())
}

#[test]
fn stale_rows_stop_rank_merge_and_sensitivity_and_sweep_reranks_on_purpose() {
    let dir = setup(GRID);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    run(d, &["sweep", "run", "sweep.toml", "--shard", "0/2", "--out", "p0.csv"], 0);
    let sidecar = std::fs::read_to_string(d.join("r.csv.sweep")).unwrap();
    assert!(sidecar.contains("sweep_sha256 ") && sidecar.contains("target 60 5"), "{sidecar}");
    // The issue's case: the target moved after the run (60 s to 200 s).
    std::fs::write(d.join("sweep.toml"), GRID.replace("actuation_time_s = 60.0", "actuation_time_s = 200.0")).unwrap();
    for args in [
        &["sweep", "rank", "r.csv"][..],
        &["sweep", "rank", "r.csv", "--objective", "actuation_error_s:min"],
        &["sweep", "merge", "p0.csv", "--out", "m.csv"],
    ] {
        let (_, stderr) = run(d, args, 2);
        assert!(
            stderr.contains("stale") && stderr.contains("its [target] was 60 s +- 5 s and is now 200 s +- 5 s"),
            "{args:?}: {stderr}"
        );
    }
    assert!(!d.join("m.csv").exists());
    // --sweep re-ranks on purpose, measuring every row against the new target.
    let (csv, stderr) =
        run(d, &["sweep", "rank", "r.csv", "--sweep", "sweep.toml", "--format", "csv", "--top", "0"], 0);
    assert!(stderr.contains("WARNING: re-ranking r.csv"), "{stderr}");
    let ranked = ranked_csv(&csv);
    assert_eq!(ranked.len(), 66);
    for r in &ranked {
        match number(&r["actuation_time_s"]) {
            Some(t) => {
                assert_eq!(number(&r["actuation_error_s"]), Some((t - 200.0).abs()));
                assert_eq!(r["in_window"], ((t - 200.0).abs() <= 5.0).to_string());
            }
            None => assert_eq!(r["actuation_error_s"], ""),
        }
    }
    // The first row is the feasible one closest to 200 s, the smallest first objective (the
    // rows' own errors were against 60 s: ranking by them picks another).
    let feasible: Vec<f64> = ranked
        .iter()
        .filter(|r| !r["pareto_rank"].is_empty())
        .map(|r| number(&r["actuation_error_s"]).unwrap())
        .collect();
    assert_eq!(number(&ranked[0]["actuation_error_s"]), Some(feasible.iter().copied().fold(f64::INFINITY, f64::min)));
    let (old, _) = run(d, &["sweep", "rank", "r.csv", "--objective", "actuation_error_s:min", "--format", "csv"], 2);
    assert!(old.is_empty());
    // A changed base design is named too.
    std::fs::write(d.join("sweep.toml"), GRID).unwrap();
    run(d, &["sweep", "rank", "r.csv"], 0);
    std::fs::write(d.join("base.toml"), BASE.replace("gap_mm = 3.0", "gap_mm = 2.5")).unwrap();
    let (_, stderr) = run(d, &["sweep", "rank", "r.csv"], 2);
    assert!(stderr.contains("the base design") && stderr.contains("resolves to design_hash"), "{stderr}");
    // A sidecar of an older bmac (the path only) is accepted with a warning.
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    std::fs::write(d.join("r.csv.sweep"), sidecar.lines().next().unwrap().to_string() + "\n").unwrap();
    let (_, stderr) = run(d, &["sweep", "rank", "r.csv"], 0);
    assert!(stderr.contains("WARNING") && stderr.contains("records no hashes"), "{stderr}");
}

#[test]
fn sensitivity_from_stale_runs_stops() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    let sweep = "schema_version = 1\nbase = \"base.toml\"\nsampler = \"sobol\"\nsamples = 16\n[[vary]]\nkey = \"paper.washburn_mm2_per_s\"\nrange = [7.5, 9.2]\n[[vary]]\nkey = \"paper.hygro_strain_max\"\nrange = [0.0072, 0.0088]\n";
    std::fs::write(d.join("s.toml"), sweep).unwrap();
    run(d, &["sensitivity", "s.toml", "--samples", "16", "--runs", "runs.csv"], 0);
    run(d, &["sensitivity", "s.toml", "--from", "runs.csv"], 0);
    std::fs::write(d.join("base.toml"), BASE.replace("width_mm = 4.0\n[paper]", "width_mm = 5.0\n[paper]")).unwrap();
    let (_, stderr) = run(d, &["sensitivity", "s.toml", "--from", "runs.csv"], 2);
    assert!(stderr.contains("stale") && stderr.contains("the base design"), "{stderr}");
}
