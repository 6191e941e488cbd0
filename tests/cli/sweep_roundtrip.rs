//! Results that round-trip (issue 20): a ranked case exported as a design file runs to the
//! row's metrics bit for bit (grid, LHS and robust sweeps); the rows' `design_hash` is the one
//! `bmac run` prints for the base design; the `.sweep` sidecar's hashes catch a changed sweep
//! file or base design; a missing base design is located at the sweep file's `base =`; design
//! files carry a `[target]`.

use std::path::Path;

use crate::common::bmac;
use serde_json::Value;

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

/// The raw text of field `key` of `bmac run --format json`'s pretty output at `indent`
/// spaces (2: the report, 4: its `robustness`), `""` for null: compared as text and as Rust
/// parses it (exact), not through serde_json's float parsing.
fn json_text(json: &str, key: &str, indent: usize) -> String {
    let needle = format!("\n{}\"{key}\": ", " ".repeat(indent));
    let at = json.find(&needle).unwrap_or_else(|| panic!("no {key} in {json}")) + needle.len();
    let text = json[at..].split([',', '\n']).next().unwrap().trim();
    if text == "null" {
        String::new()
    } else {
        text.to_string()
    }
}

/// Export the first `k` ranked cases of `results` and check that `bmac run` on each gives
/// the row's metrics bit for bit (the text of each number, and its bits as parsed).
fn exported_cases_run_to_their_rows(d: &Path, results: &str, k: usize, robust: bool) {
    let k_text = k.to_string();
    let (csv, _) =
        run(d, &["sweep", "rank", results, "--format", "csv", "--top", &k_text, "--export-top", &k_text, "designs"], 0);
    let ranked = ranked_csv(csv.split("\n\n").next().unwrap());
    assert_eq!(ranked.len(), k);
    let mut metrics = vec![
        ("actuation_time_s", 2),
        ("actuation_error_s", 2),
        ("tip_travel_max_mm", 2),
        ("uptake_ul", 2),
        ("full_wet_time_s", 2),
        ("in_window", 2),
        ("closes", 2),
    ];
    if robust {
        for m in ["actuation_p05_s", "actuation_p50_s", "actuation_p95_s", "p_closes", "p_in_window"] {
            metrics.push((m, 4));
        }
        for m in ["tip_travel_max_p05_mm", "tip_travel_max_p50_mm", "tip_travel_max_p95_mm"] {
            metrics.push((m, 4));
        }
    }
    for row in &ranked {
        let file = format!("designs/rank-{:02}-{}.toml", row["position"].parse::<usize>().unwrap(), row["case_id"]);
        let (json, _) = run(d, &["run", &file, "--format", "json"], 0);
        for &(m, indent) in &metrics {
            let got = json_text(&json, m, indent);
            assert_eq!(got, row[m], "{file}: {m}");
            if let (Ok(a), Ok(b)) = (got.parse::<f64>(), row[m].parse::<f64>()) {
                assert_eq!(a.to_bits(), b.to_bits(), "{file}: {m}");
            }
        }
    }
}

#[test]
fn an_exported_grid_case_runs_to_its_row_bit_for_bit() {
    let dir = setup(GRID);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    exported_cases_run_to_their_rows(d, "r.csv", 66, false);
    // One case by its id: the design names the sweep, the case and the date, and keeps the
    // base's comments; an existing file is kept without --force.
    let id = rows(&d.join("r.csv"))[7]["case_id"].clone();
    let (out, _) = run(d, &["sweep", "export", "r.csv", &id, "--out", "case.toml"], 0);
    assert!(out.contains("wrote case.toml"), "{out}");
    let text = std::fs::read_to_string(d.join("case.toml")).unwrap();
    assert!(text.starts_with(&format!("# Case {id} (case_index 7) of the sweep ")), "{text}");
    assert!(text.contains(" UTC:") && text.contains("# the delay channel"), "{text}");
    // The same design from export and --export-top, but for the date.
    let undated = |t: &str| t.lines().filter(|l| !l.contains(" UTC:")).collect::<Vec<_>>().join("\n");
    let top = std::fs::read_to_string(d.join(format!("designs/rank-{:02}-{id}.toml", position_of(d, &id)))).unwrap();
    assert_eq!(undated(&text), undated(&top));
    let (_, stderr) = run(d, &["sweep", "export", "r.csv", &id, "--out", "case.toml"], 2);
    assert!(stderr.contains("case.toml") && stderr.contains("--force"), "{stderr}");
    run(d, &["sweep", "export", "r.csv", &id, "--out", "case.toml", "--force"], 0);
    let (_, stderr) = run(d, &["sweep", "export", "r.csv", "0123456789abcdef", "--out", "none.toml"], 2);
    assert!(stderr.contains("no row with case_id `0123456789abcdef`"), "{stderr}");
    // Stale rows are not exported.
    std::fs::write(d.join("base.toml"), BASE.replace("width_mm = 4.0\n[paper]", "width_mm = 5.0\n[paper]")).unwrap();
    let (_, stderr) = run(d, &["sweep", "export", "r.csv", &id, "--out", "stale.toml"], 2);
    assert!(stderr.contains("stale"), "{stderr}");
    assert!(!d.join("stale.toml").exists());
}

/// The ranked position of case `id` in `r.csv`.
fn position_of(d: &Path, id: &str) -> usize {
    let (csv, _) = run(d, &["sweep", "rank", "r.csv", "--format", "csv", "--top", "0"], 0);
    ranked_csv(&csv).iter().find(|r| r["case_id"] == id).unwrap()["position"].parse().unwrap()
}

#[test]
fn an_exported_lhs_case_runs_to_its_row_bit_for_bit() {
    // Latin-hypercube values have every digit: the design file must carry them exactly.
    let lhs = r#"schema_version = 1
base = "base.toml"
sampler = "lhs"
samples = 24
seed = 7
[[vary]]
key = "strip.length_mm"
range = [10.0, 25.0]
[[vary]]
key = "valve.gap_mm"
range = [0.5, 4.0]
[[vary]]
key = "paper.hygro_strain_max"
range = [0.006, 0.01]
[[vary]]
key = "feed.channel[0].width_mm"
range = [1.0, 6.0]
scale = "log"
[target]
actuation_time_s = 40.0
[[objective]]
metric = "actuation_error_s"
sense = "min"
"#;
    let dir = setup(lhs);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    exported_cases_run_to_their_rows(d, "r.csv", 24, false);
}

#[test]
fn an_exported_robust_case_runs_to_its_row_bit_for_bit() {
    let robust = r#"schema_version = 1
base = "base.toml"
sampler = "grid"
[[vary]]
key = "feed.channel[0].length_mm"
values = [0.0, 5.0, 12.5]
[[vary]]
key = "strip.length_mm"
values = [15.0, 20.0]
[target]
actuation_time_s = 30.0
window_s = 6.0
[robustness]
samples = 64
seed = 3
[robustness.relative_sd]
"paper.washburn_mm2_per_s" = 0.1
"paper.hygro_strain_max" = 0.08
"tape.thickness_um" = 0.02
[[objective]]
metric = "p_in_window"
sense = "max"
"#;
    let dir = setup(robust);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    exported_cases_run_to_their_rows(d, "r.csv", 6, true);
    // Under common random numbers (the default) the samples are the same for every design:
    // without its stream_id the exported design draws the same ones; with independent streams
    // it draws its own.
    let (csv, _) = run(d, &["sweep", "rank", "r.csv", "--format", "csv", "--top", "1"], 0);
    let best = &ranked_csv(&csv)[0];
    let file = format!("designs/rank-01-{}.toml", best["case_id"]);
    let text = std::fs::read_to_string(d.join(&file)).unwrap();
    assert!(text.contains(&format!("stream_id = \"{}\"", best["case_id"])), "{text}");
    assert!(text.contains("streams = \"common\""), "{text}");
    let own: String = text.lines().filter(|l| !l.starts_with("stream_id")).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("own.toml"), &own).unwrap();
    let (json, _) = run(d, &["run", "own.toml", "--format", "json"], 0);
    assert_eq!(json_text(&json, "actuation_p50_s", 4), best["actuation_p50_s"]);
    std::fs::write(d.join("own.toml"), own.replace("streams = \"common\"", "streams = \"independent\"")).unwrap();
    let (json, _) = run(d, &["run", "own.toml", "--format", "json"], 0);
    assert_ne!(json_text(&json, "actuation_p50_s", 4), best["actuation_p50_s"]);
}

#[test]
fn rank_vtk_top_takes_the_frame_flags_and_one_budget_for_all_its_animations() {
    let dir = setup(GRID);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    let (csv, _) = run(
        d,
        &["sweep", "rank", "r.csv", "--format", "csv", "--top", "2", "--vtk-top", "2", "anim"]
            .into_iter()
            .chain(["--vtk-frames", "10", "--vtk-until", "120", "--vtk-zlib"])
            .collect::<Vec<_>>(),
        0,
    );
    let ranked = ranked_csv(csv.split("\n\n").next().unwrap());
    let times = |pvd: &str| -> Vec<String> {
        pvd.lines().filter(|l| l.contains("part=\"0\"")).map(|l| l.split('"').nth(1).unwrap().to_string()).collect()
    };
    for r in &ranked {
        let name = format!("rank-{:02}-{}", r["position"].parse::<usize>().unwrap(), r["case_id"]);
        let pvd = std::fs::read_to_string(d.join("anim").join(&name).join("strip.pvd")).unwrap();
        // 10 frames over [0, 120 s], and the actuation frame when it closes before 120 s.
        let closes_early = number(&r["actuation_time_s"]).is_some_and(|t| t < 120.0);
        assert_eq!(times(&pvd).len(), 10 + usize::from(closes_early), "{pvd}");
        let vtu = std::fs::read_to_string(d.join("anim").join(&name).join("strip_000000.vtu")).unwrap();
        assert!(vtu.contains("vtkZLibDataCompressor"), "zlib");
        // The same frames as `bmac run` of the case's design with the same flags.
        run(d, &["sweep", "export", "r.csv", &r["case_id"], "--out", &format!("{name}.toml")], 0);
        let flags = ["--vtk-frames", "10", "--vtk-until", "120", "--vtk-zlib"];
        run(
            d,
            &["run", &format!("{name}.toml"), "--vtk", &format!("run-{name}")]
                .into_iter()
                .chain(flags)
                .collect::<Vec<_>>(),
            0,
        );
        let by_run = std::fs::read_to_string(d.join(format!("run-{name}/strip.pvd"))).unwrap();
        assert_eq!(times(&pvd), times(&by_run));
        for f in ["strip_000000.vtu", "strip_000003.vtu"] {
            assert_eq!(
                std::fs::read(d.join("anim").join(&name).join(f)).unwrap(),
                std::fs::read(d.join(format!("run-{name}")).join(f)).unwrap(),
                "{f}"
            );
        }
    }
    // Three animations of 500 frames of 201 stations are about 1.24 GB together (one is
    // 0.41 GB): refused up front, with the estimate, the limit and the flags, writing nothing.
    let args = ["sweep", "rank", "r.csv", "--vtk-top", "3", "big", "--vtk-frames", "500"];
    let (_, stderr) = run(d, &args, 2);
    assert!(
        stderr.contains("the 3 --vtk-top animations need about 1") && stderr.contains("MB, over the limit of 1074 MB"),
        "{stderr}"
    );
    assert!(stderr.contains("--vtk-frames") && stderr.contains("--vtk-zlib"), "{stderr}");
    assert!(!d.join("big").exists());
    run(d, &["sweep", "rank", "r.csv", "--vtk-until", "5"], 2);
}
