//! What sweeps say they will cost, and the progress the long commands print off a terminal
//! (issue 18, item 4; issue 20, "Progress off a terminal").
//!
//! The cost estimate of `sweep check` plans every case: its counts by model are checked
//! against the models the rows of `sweep run` record (an independent account: what ran). A
//! plan over `CHECK_CASES` is estimated from a sample, scaled to the whole.

use crate::common::{self, bmac};

use std::path::{Path, PathBuf};

use serde_json::Value;

fn json(out: &[u8]) -> Value {
    serde_json::from_slice(out).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(out)))
}

/// The seed valve (run to 30 s, quasi-static beam where the full model runs) in `dir`, and a
/// sweep over it with `vary`.
fn sweep(dir: &Path, vary: &str) -> PathBuf {
    let base = common::seed_with("t_end_s = 300.0", "t_end_s = 30.0\nbeam_mode = \"quasi-static\"");
    std::fs::write(dir.join("valve.toml"), base).unwrap();
    let path = dir.join("sweep.toml");
    std::fs::write(&path, format!("schema_version = 1\nbase = \"valve.toml\"\n{vary}")).unwrap();
    path
}

const MIXED: &str = r#"
[[vary]]
key = "solver.fidelity"
values = ["reduced", "full"]
[[vary]]
key = "valve.gap_mm"
values = [3.0, 4.0]
"#;

/// Cases by `fidelity/beam_model` in the cost of `sweep check --format json`.
fn by_model(cost: &Value) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = cost["by_model"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                format!("{}/{}", m["fidelity"].as_str().unwrap(), m["beam_model"].as_str().unwrap()),
                m["cases"].as_f64().unwrap(),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn sweep_check_estimates_the_cost_of_each_model_that_the_run_then_uses() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep(dir.path(), MIXED);
    let out = bmac().args(["sweep", "check"]).arg(&sweep).args(["--format", "json"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let cost = json(&out.stdout)["cost"].clone();
    assert_eq!(
        (cost["cases"].as_u64(), cost["planned"].as_u64(), cost["sampled"].as_bool()),
        (Some(4), Some(4), Some(false))
    );
    let estimated = by_model(&cost);
    assert_eq!(estimated, [("full/fdm-quasi-static".to_string(), 2.0), ("reduced/arc-exact".to_string(), 2.0)]);
    // The full cases are the dearest, and the total is the sum of the models'.
    let models = cost["by_model"].as_array().unwrap();
    assert_eq!(models[0]["fidelity"], "full");
    let sum: f64 = models.iter().map(|m| m["seconds"].as_f64().unwrap()).sum();
    assert!((cost["seconds"].as_f64().unwrap() - sum).abs() <= 1e-12 * sum);
    let text = cost["text"].as_str().unwrap();
    assert!(
        text.starts_with("4 cases: 2 full/fdm-quasi-static (") && text.contains(", 2 reduced/arc-exact ("),
        "{text}"
    );

    let check = bmac().args(["sweep", "check"]).arg(&sweep).output().unwrap();
    assert!(String::from_utf8_lossy(&check.stdout).contains(&format!("estimated cost: {text}\n")));

    // The run says the same before it starts, and its rows ran those models.
    let results = dir.path().join("r.csv");
    let run =
        bmac().args(["sweep", "run"]).arg(&sweep).arg("--out").arg(&results).args(["--threads", "1"]).output().unwrap();
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.lines().next().unwrap().starts_with(&format!("estimated cost: {text}; ")), "{stderr}");
    assert!(stderr.contains(" on 1 thread(s)"), "{stderr}");
    let mut reader = csv::Reader::from_path(&results).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |n: &str| headers.iter().position(|h| h == n).unwrap();
    let (f, b) = (col("fidelity"), col("beam_model"));
    let mut ran: Vec<(String, f64)> = Vec::new();
    for r in reader.records() {
        let r = r.unwrap();
        let name = format!("{}/{}", &r[f], &r[b]);
        match ran.iter_mut().find(|(n, _)| *n == name) {
            Some(e) => e.1 += 1.0,
            None => ran.push((name, 1.0)),
        }
    }
    ran.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(ran, estimated);

    let quiet = dir.path().join("q.csv");
    let run = bmac().args(["sweep", "run"]).arg(&sweep).arg("--out").arg(&quiet).arg("--quiet").output().unwrap();
    assert_eq!(run.status.code(), Some(0));
    assert!(run.stderr.is_empty(), "{}", String::from_utf8_lossy(&run.stderr));
}

#[test]
fn a_plan_too_large_to_plan_whole_is_estimated_from_a_sample() {
    let dir = tempfile::tempdir().unwrap();
    let grid = "[[vary]]\nkey = \"strip.length_mm\"\nlinspace = [15.0, 25.0, 150]\n[[vary]]\nkey = \"valve.gap_mm\"\nlinspace = [2.0, 4.0, 150]\n";
    let sweep = sweep(dir.path(), grid);
    let out = bmac().args(["sweep", "check"]).arg(&sweep).args(["--format", "json", "--first", "1"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let cost = json(&out.stdout)["cost"].clone();
    assert_eq!(cost["cases"], 22_500);
    assert_eq!(cost["planned"], bmac::sweep::cost::CHECK_CASES);
    assert_eq!(cost["sampled"], true);
    // The scaled counts add up to the plan, and the sample's share of each model is that of
    // the whole plan (planned case by case through the library) to within four binomial
    // standard errors (with the finite-population factor of sampling 20 000 of 22 500).
    let sampled = by_model(&cost);
    let total: f64 = sampled.iter().map(|m| m.1).sum();
    assert!((total - 22_500.0).abs() < 1e-6, "{sampled:?}");
    let (s, _) = bmac::sweep::load(&sweep).unwrap();
    let catalog = bmac::design::Catalog::builtin();
    let design = bmac::design::load(&dir.path().join("valve.toml"), &catalog).unwrap();
    let keyed = bmac::design::apply::KeyedDesign { design: &design, catalog: &catalog };
    let plan = s.plan().unwrap();
    let whole = bmac::sweep::cost::estimate(&keyed, &plan, &bmac::sim::RunOptions::default(), 0, (0, 1, 22_500));
    assert!(!whole.sampled());
    assert_eq!(whole.models.len(), sampled.len(), "{sampled:?}");
    for m in &whole.models {
        let name = format!("{}/{}", m.fidelity, m.beam_model);
        let estimate = sampled.iter().find(|s| s.0 == name).unwrap().1;
        let p = m.cases / 22_500.0;
        let se = (p * (1.0 - p) / 20_000.0 * (2_500.0 / 22_499.0)).sqrt();
        assert!((estimate / 22_500.0 - p).abs() <= 4.0 * se + 1e-12, "{name}: {estimate} of 22 500 vs {}", m.cases);
    }
    let text = cost["text"].as_str().unwrap();
    assert!(text.contains("(estimated from a sample of 20 000 of the 22 500 cases)"), "{text}");
}

/// The progress lines of a command's stderr, each checked for its fields.
fn progress_lines(stderr: &[u8], what: &str) -> Vec<String> {
    let text = String::from_utf8_lossy(stderr);
    let lines: Vec<String> = text.lines().filter(|l| l.starts_with("progress: ")).map(str::to_string).collect();
    for l in &lines {
        let ok =
            l.contains(&format!(" {what} (")) && l.contains(&format!(" {what}/s, ETA ")) && l.ends_with(" elapsed");
        assert!(ok, "{l}");
    }
    lines
}

#[test]
fn sweep_run_and_sensitivity_print_progress_lines_off_a_terminal_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let grid = "[[vary]]\nkey = \"strip.length_mm\"\nlinspace = [15.0, 25.0, 60]\n";
    let sweep = sweep(dir.path(), grid);
    let results = dir.path().join("r.csv");
    // The interval shortened to zero: a line at every chunk, and a last one at the end.
    let run = |extra: &[&str]| {
        bmac()
            .args(["sweep", "run"])
            .arg(&sweep)
            .arg("--out")
            .arg(&results)
            .args(["--force"])
            .args(extra)
            .env("BMAC_PROGRESS_INTERVAL_S", "0")
            .output()
            .unwrap()
    };
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let lines = progress_lines(&out.stderr, "cases");
    assert!(lines.last().unwrap().starts_with("progress: 60/60 cases (100 %), "), "{lines:?}");
    let out = run(&["--quiet"]);
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    // With the default interval of 10 s, a run of a fraction of a second prints no line.
    let out = bmac().args(["sweep", "run"]).arg(&sweep).arg("--out").arg(&results).arg("--force").output().unwrap();
    assert!(progress_lines(&out.stderr, "cases").is_empty());

    // Sensitivity, in memory: 8 rows of 5 ranges, 8 (5 + 2) = 56 runs.
    let seed = common::design_path("sensitivity-seed.toml");
    let sens = |extra: &[&str]| {
        bmac()
            .arg("sensitivity")
            .arg(&seed)
            .args(["--samples", "8"])
            .args(extra)
            .env("BMAC_PROGRESS_INTERVAL_S", "0")
            .output()
            .unwrap()
    };
    let out = sens(&[]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let lines = progress_lines(&out.stderr, "runs");
    assert!(lines.last().unwrap().starts_with("progress: 56/56 runs (100 %), "), "{lines:?}");
    assert!(progress_lines(&sens(&["--quiet"]).stderr, "runs").is_empty());
}
