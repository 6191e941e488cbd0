//! `bmac sweep` as separate processes (issue 13): shards merged equal the whole sweep, a merge
//! with a shard missing lists exactly its cases, `--resume` after a killed run completes it
//! without duplicates, `--threads 1` and `--threads 2` write the same bytes, every bad sweep
//! file exits 2 with its line and column and writes nothing, and failed cases are rows.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::{bmac, rel};

const BASE: &str = r#"schema_version = 1
name = "sweep-test"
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
length_mm = 10.0
width_mm = 4.0
[valve]
gap_mm = 3.0
[environment]
gravity = "none"
[solver]
t_end_s = 300.0
"#;

/// 31 × 3 × 2 = 186 reduced cases, two objectives, a constraint.
const SWEEP: &str = r#"schema_version = 1
base = "base.toml"
sampler = "grid"

[[vary]]
key = "feed.channel[0].length_mm"
linspace = [0.0, 30.0, 31]

[[vary]]
key = "strip.length_mm"
values = [10.0, 15.0, 20.0]

[[vary]]
key = "valve.gap_mm"
values = [2.0, 3.0]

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

[select]
rule = "knee"
"#;

/// A temporary folder with the base design and `sweep` as `sweep.toml`.
fn setup(sweep: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), BASE).unwrap();
    let path = dir.path().join("sweep.toml");
    std::fs::write(&path, sweep).unwrap();
    (dir, path)
}

/// Run `bmac` with `args` in `dir`, asserting the exit code; returns stdout.
fn run(dir: &Path, args: &[&str], code: i32) -> String {
    let out = bmac().current_dir(dir).args(args).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(code), "bmac {args:?}\nstdout: {stdout}\nstderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stdout.into_owned()
}

/// The lines of a CSV results file without the wall_time_s column (the last one).
fn without_wall_time(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.ends_with(",wall_time_s"), "{header}");
    std::iter::once(header).chain(lines).map(|l| l.rsplit_once(',').expect("a CSV line").0.to_string()).collect()
}

/// Data lines sorted by case_id (the first column).
fn sorted_rows(path: &Path) -> Vec<String> {
    let mut rows = without_wall_time(path);
    let header = rows.remove(0);
    rows.sort();
    rows.insert(0, header);
    rows
}

fn column(path: &Path, name: &str) -> Vec<String> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let at = r.headers().unwrap().iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    r.records().map(|x| x.unwrap()[at].to_string()).collect()
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn threads_give_the_same_bytes() {
    // A bigger grid, so that the chunks and blocks of two threads differ from one thread's.
    let (dir, _) = setup(&SWEEP.replace("[0.0, 30.0, 31]", "[0.0, 30.0, 3001]"));
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "one.csv", "--threads", "1"], 0);
    run(d, &["sweep", "run", "sweep.toml", "--out", "two.csv", "--threads", "2"], 0);
    let (one, two) = (without_wall_time(&d.join("one.csv")), without_wall_time(&d.join("two.csv")));
    assert_eq!(one.len(), 3001 * 6 + 1);
    assert!(one == two, "--threads 1 and --threads 2 differ");
    // Rows are in case order.
    let index: Vec<u64> = column(&d.join("two.csv"), "case_index").iter().map(|s| s.parse().unwrap()).collect();
    assert_eq!(index, (0..3001 * 6).collect::<Vec<u64>>());
    // The same for JSON lines.
    run(d, &["sweep", "run", "sweep.toml", "--out", "one.jsonl", "--threads", "1"], 0);
    run(d, &["sweep", "run", "sweep.toml", "--out", "two.jsonl", "--threads", "2"], 0);
    let strip = |p: &str| -> Vec<String> {
        std::fs::read_to_string(d.join(p))
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(",\"wall_time_s\":").unwrap().0.to_string())
            .collect()
    };
    assert!(strip("one.jsonl") == strip("two.jsonl"));
}

#[test]
fn jsonl_rows_hold_the_csv_fields() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.jsonl"], 0);
    let mut csv = csv::Reader::from_path(d.join("r.csv")).unwrap();
    let headers: Vec<String> = csv.headers().unwrap().iter().map(str::to_string).collect();
    let text = std::fs::read_to_string(d.join("r.jsonl")).unwrap();
    let columns = bmac::sweep::results::Columns::from_names(headers.clone()).unwrap();
    let mut parser = bmac::sweep::results::LineParser::new(bmac::sweep::results::FileFormat::Jsonl, columns);
    let mut n = 0;
    for (line, record) in text.lines().zip(csv.records()) {
        let record = record.unwrap();
        // Valid JSON with the CSV's columns as keys, in order ...
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(v.as_object().unwrap().len(), headers.len());
        // ... and the same text in every field (serde_json's default float parsing can be an
        // ulp off, so the fields are compared as written).
        let row = parser.parse(line).unwrap();
        for (i, (h, field)) in headers.iter().zip(record.iter()).enumerate() {
            if h != "wall_time_s" {
                assert_eq!(row.text(i), field, "column {h}");
            }
            let json_text = match &v[h] {
                serde_json::Value::Null => String::new(),
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            if h != "wall_time_s" && !matches!(v[h], serde_json::Value::Number(_)) {
                assert_eq!(json_text, field, "column {h}");
            }
        }
        n += 1;
    }
    assert_eq!(n, 186);
    // Ranking the JSON lines gives the same table as the CSV.
    let a = run(d, &["sweep", "rank", "r.csv", "--sweep", "sweep.toml", "--top", "0", "--format", "csv"], 0);
    let b = run(d, &["sweep", "rank", "r.jsonl", "--sweep", "sweep.toml", "--top", "0", "--format", "csv"], 0);
    // Without the last two columns: the row's wall_time_s and the ranking's tied_with_best.
    let cut = |s: &str| s.lines().map(|l| l.rsplitn(3, ',').nth(2).unwrap().to_string()).collect::<Vec<_>>();
    assert_eq!(cut(&a), cut(&b));
    assert_eq!(a.lines().count(), 187);
}

#[test]
fn three_shards_merged_equal_the_whole_sweep() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "whole.csv"], 0);
    for i in 0..3 {
        let shard = format!("{i}/3");
        let out = format!("part-{i}.csv");
        run(d, &["sweep", "run", "sweep.toml", "--shard", &shard, "--out", &out], 0);
        let index = column(&d.join(&out), "case_index");
        assert!(index.iter().all(|k| k.parse::<u64>().unwrap() % 3 == i), "shard {i} holds other cases");
    }
    // The Slurm form reads the shard index from the environment.
    let out = bmac()
        .current_dir(d)
        .env("TASK", "1")
        .args(["sweep", "run", "sweep.toml", "--shard-from-env", "TASK", "--shards", "3", "--out", "env-1.csv"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(without_wall_time(&d.join("env-1.csv")), without_wall_time(&d.join("part-1.csv")));

    // The issue's own command: the sweep file is found from the record beside the parts.
    let report = run(d, &["sweep", "merge", "part-0.csv", "part-1.csv", "part-2.csv", "--out", "all.csv"], 0);
    assert!(report.contains("186 rows of the plan's 186 cases"), "{report}");
    // And `rank` re-ranks the merged file with the sweep's objectives, found the same way.
    let ranked = run(d, &["sweep", "rank", "all.csv", "--top", "3", "--format", "csv"], 0);
    let with_sweep = run(d, &["sweep", "rank", "all.csv", "--sweep", "sweep.toml", "--top", "3", "--format", "csv"], 0);
    assert_eq!(ranked, with_sweep);
    assert!(report.contains("complete"), "{report}");
    let (all, whole) = (sorted_rows(&d.join("all.csv")), sorted_rows(&d.join("whole.csv")));
    assert_eq!(all.len(), 187);
    assert!(all == whole, "merged shards differ from the whole sweep");
    // Case order too, not only the same set.
    assert_eq!(without_wall_time(&d.join("all.csv")), without_wall_time(&d.join("whole.csv")));

    // Merging again with a shard repeated drops the repeats.
    let report = run(
        d,
        &["sweep", "merge", "part-1.csv", "all.csv", "part-1.csv", "--sweep", "sweep.toml", "--out", "again.csv"],
        0,
    );
    assert!(report.contains("124 repeated row(s) dropped"), "{report}");
    assert_eq!(sorted_rows(&d.join("again.csv")), whole);
    // An existing output is kept without --force.
    run(d, &["sweep", "merge", "part-0.csv", "--sweep", "sweep.toml", "--out", "all.csv"], 2);
    assert_eq!(sorted_rows(&d.join("all.csv")), whole);
}

/// Pareto ranks by definition, from the metric columns of a results file.
fn brute_force_ranks(path: &Path) -> Vec<Option<u32>> {
    let (err, up, margin, status) = (
        column(path, "actuation_error_s"),
        column(path, "uptake_ul"),
        column(path, "margin_mm"),
        column(path, "status"),
    );
    let points: Vec<Option<(f64, f64)>> = (0..err.len())
        .map(|i| {
            let m: Option<f64> = margin[i].parse().ok();
            match (err[i].parse::<f64>(), up[i].parse::<f64>(), m) {
                (Ok(e), Ok(u), Some(m)) if m >= 0.5 && status[i] == "ok" => Some((e, u)),
                _ => None,
            }
        })
        .collect();
    let dominates = |a: (f64, f64), b: (f64, f64)| a.0 <= b.0 && a.1 <= b.1 && (a.0 < b.0 || a.1 < b.1);
    let mut rank = vec![None; points.len()];
    let mut left: Vec<usize> = (0..points.len()).filter(|&i| points[i].is_some()).collect();
    let mut r = 0;
    while !left.is_empty() {
        r += 1;
        let front: Vec<usize> = left
            .iter()
            .copied()
            .filter(|&p| !left.iter().any(|&q| dominates(points[q].unwrap(), points[p].unwrap())))
            .collect();
        for &p in &front {
            rank[p] = Some(r);
        }
        left.retain(|p| !front.contains(p));
    }
    rank
}

#[test]
fn merged_pareto_ranks_match_brute_force() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    for i in 0..2 {
        run(d, &["sweep", "run", "sweep.toml", "--shard", &format!("{i}/2"), "--out", &format!("p{i}.csv")], 0);
    }
    // Each shard is ranked over its own cases, the merge over the union.
    for f in ["p0.csv", "p1.csv"] {
        let file: Vec<Option<u32>> = column(&d.join(f), "pareto_rank").iter().map(|s| s.parse().ok()).collect();
        assert_eq!(file, brute_force_ranks(&d.join(f)), "{f}");
    }
    run(d, &["sweep", "merge", "p0.csv", "p1.csv", "--sweep", "sweep.toml", "--out", "all.csv"], 0);
    let merged: Vec<Option<u32>> = column(&d.join("all.csv"), "pareto_rank").iter().map(|s| s.parse().ok()).collect();
    let expected = brute_force_ranks(&d.join("all.csv"));
    assert_eq!(merged, expected);
    assert!(expected.iter().flatten().any(|&r| r > 2), "several fronts");
    let feasible: Vec<bool> = column(&d.join("all.csv"), "feasible").iter().map(|s| s == "true").collect();
    assert!(feasible.iter().zip(&expected).all(|(f, r)| *f == r.is_some()));
}

#[test]
fn a_merge_with_a_shard_missing_lists_exactly_its_cases() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    for i in 0..3 {
        run(d, &["sweep", "run", "sweep.toml", "--shard", &format!("{i}/3"), "--out", &format!("part-{i}.csv")], 0);
    }
    let out = bmac()
        .current_dir(d)
        .args(["sweep", "merge", "part-0.csv", "part-2.csv", "--sweep", "sweep.toml", "--out", "all.csv"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let listed: BTreeSet<String> = stdout
        .lines()
        .skip_while(|l| !l.starts_with("missing "))
        .skip(1)
        .take_while(|l| !l.is_empty())
        .map(|l| l.split_whitespace().nth(1).unwrap().to_string())
        .collect();
    let expected: BTreeSet<String> = column(&d.join("part-1.csv"), "case_id").into_iter().collect();
    assert_eq!(expected.len(), 62);
    assert_eq!(listed, expected);
    assert!(String::from_utf8_lossy(&out.stderr).contains("62 of the plan's 186 cases are missing"));
    // The JSON report lists the same.
    let out = bmac()
        .current_dir(d)
        .args(["sweep", "merge", "part-0.csv", "part-2.csv", "--sweep", "sweep.toml", "--out", "all.csv", "--force"])
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let listed: BTreeSet<String> =
        v["missing"].as_array().unwrap().iter().map(|m| m["case_id"].as_str().unwrap().to_string()).collect();
    assert_eq!(listed, expected);
    assert_eq!(v["complete"], false);
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn resume_after_a_killed_run_completes_it_without_duplicates() {
    // Full-model cases at a coarse grid: slow enough (a few ms each) to kill mid-way.
    let base = BASE.replace("t_end_s = 300.0", "t_end_s = 300.0\nfidelity = \"full\"\ncells = 40");
    let (dir, _) = setup(&SWEEP.replace("[0.0, 30.0, 31]", "[0.0, 30.0, 151]"));
    let d = dir.path();
    std::fs::write(d.join("base.toml"), base).unwrap();
    let cases = 151 * 6;
    let partial = d.join("r.csv.partial");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("bmac"))
        .current_dir(d)
        .args(["sweep", "run", "sweep.toml", "--out", "r.csv", "--threads", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        let lines = std::fs::read_to_string(&partial).map(|t| t.lines().count()).unwrap_or(0);
        if lines > 20 {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be killed");
        assert!(started.elapsed() < Duration::from_secs(60), "no rows after a minute");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!d.join("r.csv").exists(), "a killed run leaves no output");
    let rows_before = std::fs::read_to_string(&partial).unwrap().lines().count() - 1;
    assert!(rows_before < cases, "killed mid-way: {rows_before} of {cases}");
    // As if the kill came in the middle of a line.
    std::fs::OpenOptions::new()
        .append(true)
        .open(&partial)
        .and_then(|mut f| {
            use std::io::Write;
            f.write_all(b"0123456789abcdef,12,3.0")
        })
        .unwrap();

    // Without --resume the partial run is not thrown away.
    let out = bmac().current_dir(d).args(["sweep", "run", "sweep.toml", "--out", "r.csv"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));

    let stdout = run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv", "--resume"], 0);
    assert!(stdout.contains("already done (--resume)"), "{stdout}");
    assert!(!partial.exists(), "the partial file is removed");
    let ids = column(&d.join("r.csv"), "case_id");
    assert_eq!(ids.len(), cases);
    assert_eq!(ids.iter().collect::<BTreeSet<_>>().len(), cases, "no duplicates");
    run(d, &["sweep", "run", "sweep.toml", "--out", "fresh.csv"], 0);
    assert_eq!(without_wall_time(&d.join("r.csv")), without_wall_time(&d.join("fresh.csv")));
    // Resuming a finished run changes nothing.
    let stdout = run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv", "--resume"], 0);
    assert!(stdout.contains(&format!("ran 0, {cases} already done")), "{stdout}");
    assert_eq!(without_wall_time(&d.join("r.csv")), without_wall_time(&d.join("fresh.csv")));
}

/// 1-based line and column of the single occurrence of `needle` in `text`.
fn pos(text: &str, needle: &str) -> (usize, usize) {
    assert_eq!(text.matches(needle).count(), 1, "`{needle}` must occur once");
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    (before.matches('\n').count() + 1, before.rsplit('\n').next().unwrap().chars().count() + 1)
}

#[test]
fn every_bad_sweep_file_exits_2_with_line_and_column_and_writes_nothing() {
    // (what, edit of SWEEP, the text the error points at, words of the message)
    let battery: [(&str, &str, &str, &str, &str); 10] = [
        ("unknown key", "sampler = \"grid\"", "sampeler = \"grid\"", "sampeler", "unknown key `sampeler`"),
        (
            "key missing in the base",
            "feed.channel[0].length_mm",
            "feed.channel[3].length_mm",
            "\"feed.channel[3].length_mm\"",
            "no key `feed.channel[3].length_mm`",
        ),
        ("empty range", "values = [10.0, 15.0, 20.0]", "values = []", "[]", "empty range"),
        ("count 0", "[0.0, 30.0, 31]", "[0.0, 30.0, 0]", "0]\n\n[[vary]]\nkey = \"strip", "count must be at least 1"),
        (
            "log range through zero",
            "linspace = [0.0, 30.0, 31]",
            "logspace = [-1.0, 30.0, 31]",
            "30.0, 31]",
            "must not reach or cross zero",
        ),
        ("unknown sampler", "\"grid\"", "\"sobel\"", "\"sobel\"", "did you mean `sobol`?"),
        ("wrong type", "values = [2.0, 3.0]", "values = 2.0", "2.0\n", "invalid type"),
        ("wrong element type", "[10.0, 15.0, 20.0]", "[10.0, true, 20.0]", "true", "must be a number or a name"),
        ("out of physical range", "[10.0, 15.0, 20.0]", "[10.0, -15.0, 20.0]", "-15.0", "must be positive"),
        (
            "a name for a number key",
            "values = [2.0, 3.0]",
            "values = [\"wide\", \"narrow\"]",
            "\"wide\"",
            "takes numbers",
        ),
    ];
    for (what, from, to, at, words) in battery {
        assert_eq!(SWEEP.matches(from).count(), 1, "{what}: `{from}`");
        let text = SWEEP.replacen(from, to, 1);
        let (dir, _) = setup(&text);
        let d = dir.path();
        let (line, col) = pos(&text, at);
        for args in [
            &["sweep", "run", "sweep.toml", "--out", "out.csv"][..],
            &["sweep", "check", "sweep.toml"],
            &["sweep", "plan", "sweep.toml", "--out", "out.csv"],
        ] {
            let out = bmac().current_dir(d).args(args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
            assert!(out.stdout.is_empty(), "{what}: stdout {}", String::from_utf8_lossy(&out.stdout));
            assert!(stderr.contains(&format!("sweep.toml:{line}:{col}")), "{what}: no {line}:{col} in {stderr}");
            assert!(stderr.contains(words), "{what}: no `{words}` in {stderr}");
            assert!(!stderr.contains("panicked"), "{stderr}");
        }
        let left: Vec<_> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 2, "{what}: wrote {left:?}");
    }
}

#[test]
fn failed_cases_are_rows_and_the_sweep_exits_0() {
    let base = BASE.replace("t_end_s = 300.0", "t_end_s = 300.0\nmax_work = 20000.0");
    let sweep = r#"schema_version = 1
base = "base.toml"
[[vary]]
key = "solver.fidelity"
values = ["reduced", "full"]
[[vary]]
key = "paper.modulus_wet_mpa"
values = [20.0, 400.0]
"#;
    let (dir, _) = setup(sweep);
    let d = dir.path();
    std::fs::write(d.join("base.toml"), base).unwrap();
    let stdout = run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    assert!(stdout.contains("1 ok"), "{stdout}");
    let status = column(&d.join("r.csv"), "status");
    let message = column(&d.join("r.csv"), "message");
    assert_eq!(status, ["ok", "invalid", "over-budget", "invalid"]);
    assert!(message[1].contains("wet modulus must not exceed the dry one"), "{}", message[1]);
    assert!(message[2].contains("max_work"), "{}", message[2]);
    assert_eq!(column(&d.join("r.csv"), "feasible"), ["true", "false", "false", "false"]);
    assert_eq!(column(&d.join("r.csv"), "violated")[2], "status");
    assert_eq!(column(&d.join("r.csv"), "fidelity"), ["reduced", "", "", ""]);
}

#[test]
fn check_plan_init_and_rank() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    let stdout = run(d, &["sweep", "check", "sweep.toml", "--first", "3"], 0);
    assert!(stdout.contains("plan: 186 cases (grid 31 x 3 x 2)"), "{stdout}");
    run(d, &["sweep", "plan", "sweep.toml", "--out", "plan.csv"], 0);
    run(d, &["sweep", "plan", "sweep.toml", "--out", "plan.csv"], 2);
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    let plan: Vec<String> = column(&d.join("plan.csv"), "case_id");
    assert_eq!(plan, column(&d.join("r.csv"), "case_id"));
    // The check prints the plan's first ids.
    for id in &plan[..3] {
        assert!(stdout.contains(id.as_str()), "{stdout}");
    }
    let check: serde_json::Value =
        serde_json::from_str(&run(d, &["sweep", "check", "sweep.toml", "--format", "json"], 0)).unwrap();
    assert_eq!(check["cases"], 186);
    assert_eq!(check["first_cases"][1]["case_id"].as_str(), Some(plan[1].as_str()));

    // Ranking the saved results reproduces the run's ranks; other objectives re-rank.
    let ranked: serde_json::Value = serde_json::from_str(&run(
        d,
        &["sweep", "rank", "r.csv", "--sweep", "sweep.toml", "--top", "0", "--format", "json"],
        0,
    ))
    .unwrap();
    let file_ranks = column(&d.join("r.csv"), "pareto_rank");
    let ids = column(&d.join("r.csv"), "case_id");
    let by_id: BTreeMap<&str, &str> =
        ids.iter().map(String::as_str).zip(file_ranks.iter().map(String::as_str)).collect();
    let rows = ranked["ranked"].as_array().unwrap();
    assert_eq!(rows.len(), 186);
    for r in rows {
        let id = r["case_id"].as_str().unwrap();
        let rank = r["pareto_rank"].as_u64().map(|x| x.to_string()).unwrap_or_default();
        assert_eq!(by_id[id], rank, "{id}");
    }
    assert_eq!(ranked["rule"], "knee");
    let text =
        run(d, &["sweep", "rank", "r.csv", "--objective", "strip_area_mm2:min", "--objective", "margin_mm:max"], 0);
    assert!(text.contains("selected by rule lexicographic"), "{text}");
    assert!(text.contains("strip.length_mm = 10.0"), "{text}");
    // The sweep file recorded beside the results gives the objectives; without that record
    // (and without --sweep or --objective) there are none.
    let recorded = run(d, &["sweep", "rank", "r.csv"], 0);
    assert!(recorded.contains("by the knee rule"), "{recorded}");
    std::fs::remove_file(d.join("r.csv.sweep")).unwrap();
    run(d, &["sweep", "rank", "r.csv"], 2);
    run(d, &["sweep", "rank", "r.csv", "--objective", "uptake:min"], 2);

    // The starter sweep is valid against the delay-channel starter design.
    run(d, &["init", "--template", "sweep", "starter.toml"], 0);
    run(d, &["init", "--template", "delay-channel", "valve.toml"], 0);
    let stdout = run(d, &["sweep", "check", "starter.toml"], 0);
    assert!(stdout.contains("plan: 123 cases"), "{stdout}");
}

#[test]
fn name_keys_apply_before_number_keys() {
    // The file lists the number key first; the grade swap must not undo it.
    let sweep = r#"schema_version = 1
base = "base.toml"
[[vary]]
key = "paper.hygro_strain_max"
values = [0.006, 0.008]
[[vary]]
key = "paper.grade"
values = ["whatman-41", "whatman-1"]
"#;
    let (dir, _) = setup(sweep);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    let times = column(&d.join("r.csv"), "actuation_time_s");
    // Case 1: hygro_strain_max 0.006 with whatman-1, written as a design file.
    let design = BASE.replace("grade = \"whatman-41\"", "grade = \"whatman-1\"\nhygro_strain_max = 0.006");
    std::fs::write(d.join("equivalent.toml"), design).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&run(d, &["run", "equivalent.toml", "--format", "json"], 0)).unwrap();
    let expected = report["actuation_time_s"].as_f64().unwrap();
    // (serde_json's default float parsing may be off by an ulp: 104.01214264450695 read back
    // as …697.)
    assert!(rel(times[1].parse::<f64>().unwrap(), expected) <= 2.0 * f64::EPSILON, "{times:?} {expected}");
    assert_ne!(times[0], times[1], "the grade matters");
    assert_ne!(times[1], times[3], "the strain matters");
}

#[test]
fn rank_writes_the_top_animations_and_the_pareto_plot() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    let report = run(
        d,
        &["sweep", "rank", "r.csv", "--top", "2", "--format", "csv", "--vtk-top", "2", "anim", "--plot", "plots"],
        0,
    );
    // The folders are named by rank and case id, in the ranked order.
    let ids: Vec<String> = report.lines().skip(1).take(2).map(|l| l.split(',').nth(2).unwrap().to_string()).collect();
    for (k, id) in ids.iter().enumerate() {
        let pvd = d.join(format!("anim/rank-{:02}-{id}/strip.pvd", k + 1));
        let text = std::fs::read_to_string(&pvd).unwrap_or_else(|_| panic!("no {}", pvd.display()));
        assert!(text.matches("<DataSet").count() > 100, "{}", pvd.display());
    }
    for f in ["pareto.svg", "pareto.png"] {
        assert!(std::fs::metadata(d.join("plots").join(f)).unwrap().len() > 1000, "{f}");
    }
    let svg = std::fs::read_to_string(d.join("plots/pareto.svg")).unwrap();
    assert!(svg.contains("infeasible") && svg.contains("selected"), "legend");
    // Issue 20: the front (rank 1) apart from the rest, the front's line, each objective's
    // direction in its axis label.
    assert!(svg.contains("Pareto front (rank 1)") && svg.contains("dominated (rank 2 or more)"), "legend");
    assert!(svg.contains("lower is better") || svg.contains("higher is better"), "direction in the axis label");
    // Existing files are kept without --force.
    run(d, &["sweep", "rank", "r.csv", "--plot", "plots"], 2);
    run(d, &["sweep", "rank", "r.csv", "--plot", "plots", "--force"], 0);
}

#[test]
fn rank_refuses_a_case_index_past_every_plan() {
    let (dir, _) = setup(SWEEP);
    let d = dir.path();
    run(d, &["sweep", "run", "sweep.toml", "--out", "r.csv"], 0);
    let text = std::fs::read_to_string(d.join("r.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<&str> = lines[1].split(',').collect();
    fields[1] = "5000000000";
    lines[1] = fields.join(",");
    std::fs::write(d.join("edited.csv"), lines.join("\n") + "\n").unwrap();
    let out =
        bmac().current_dir(d).args(["sweep", "rank", "edited.csv", "--objective", "uptake_ul:min"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("edited.csv:2: case_index 5000000000 is beyond the largest plan"), "{stderr}");
}
