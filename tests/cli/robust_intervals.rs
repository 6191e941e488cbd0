//! Intervals on the robust statistics and common random numbers (issue 22).
//!
//! The reference is the tip-fed strip without gravity or head, whose reduced model is exact:
//! the wetted length at actuation is fixed by the strip's geometry and curvature alone and the
//! front gives `l² = ψ t`, so `t = t₀ ψ₀ / ψ`. With `ln ψ ~ N(ln ψ₀, σ²)`, `σ = √ln(1 + cv²)`,
//! the probability that the valve closes within `T ± w` is
//! `Φ(ln(t₀/(T − w))/σ) − Φ(ln(t₀/(T + w))/σ)` (the truncation of ψ at its rule's range,
//! 1e-12 to 1e9 mm²/s, removes less than 1e-300 of it).

use crate::common::{self, bmac};

use bmac::design::apply::KeyedDesign;
use bmac::design::Catalog;
use bmac::robust::{self, SampleOutcome};
use bmac::sim::RunOptions;
use statrs::distribution::{ContinuousCDF, Normal};

const TIP_FED: &str = r#"
schema_version = 1
name = "tip-fed"
[strip]
length_mm = LENGTH
width_mm = 4.0
[paper]
grade = "whatman-41"
[tape]
kind = "scotch-magic-810"
[fluid]
kind = "water-20c"
[feed]
side = "tip"
[valve]
gap_mm = GAP
[environment]
gravity = "none"
[solver]
fidelity = "reduced"
"#;

/// The tip-fed strip of 20 mm with a gap of `gap_mm` and ψ lognormal at 10 % over `samples`
/// samples.
fn design(gap_mm: f64, samples: u32, seed: u64, streams: &str) -> String {
    TIP_FED.replace("LENGTH", "20.0").replace("GAP", &gap_mm.to_string())
        + &format!(
            "[robustness]\nsamples = {samples}\nseed = {seed}\nstreams = \"{streams}\"\n\
             [robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = 0.1\n"
        )
}

/// The samples' outcomes of `text` drawn from the stream keyed `case_key`, and the nominal
/// actuation time.
fn outcomes(text: &str, case_key: &str) -> (Vec<SampleOutcome>, f64, u32) {
    let design = common::parse(text).unwrap_or_else(|e| panic!("{e}"));
    let catalog = Catalog::builtin();
    let nominal = bmac::sim::run(&design.spec).unwrap();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let r = design.robustness.as_ref().expect("[robustness]");
    let out = robust::outcomes(&keyed, &design.inputs, (&nominal, &RunOptions::default()), r, case_key).unwrap();
    (out, nominal.actuation_time.expect("closes"), bmac::robust::stream::replicates(r.samples))
}

fn hits(outcomes: &[SampleOutcome], (lo, hi): (f64, f64)) -> Vec<bool> {
    outcomes.iter().map(|o| o.actuation_s.is_some_and(|t| lo <= t && t <= hi)).collect()
}

#[test]
fn p_in_window_intervals_cover_the_closed_form() {
    // T = t₀, w = 0.12 t₀: P = Φ(ln(1/0.88)/σ) − Φ(ln(1/1.12)/σ) = 0.772.
    let sigma = (1.0f64 + 0.01).ln().sqrt();
    let phi = |x: f64| Normal::standard().cdf(x);
    let truth = phi((1.0 / 0.88f64).ln() / sigma) - phi((1.0 / 1.12f64).ln() / sigma);
    assert!((truth - 0.772).abs() < 1e-3, "{truth}");
    let seeds = 200;
    let mut covered = 0;
    let mut widths = Vec::new();
    for seed in 0..seeds {
        let (out, t0, replicates) = outcomes(&design(3.0, 64, seed, "common"), "case");
        let (_, lo, hi) = robust::proportion(&hits(&out, (0.88 * t0, 1.12 * t0)), replicates);
        covered += usize::from(lo <= truth && truth <= hi);
        widths.push(hi - lo);
    }
    let rate = covered as f64 / seeds as f64;
    widths.sort_by(f64::total_cmp);
    println!("coverage {rate} over {seeds} master seeds, median width {:.4}", widths[widths.len() / 2]);
    // A nominal 95 % interval: covered in 90-99 % of the seeds (the binomial spread of 200
    // seeds at 95 % is +-1.5 %).
    assert!((0.90..=0.99).contains(&rate), "coverage {rate}");
}

#[test]
fn common_random_numbers_tighten_the_difference_of_neighbours() {
    // Two valves with gaps of 3.0 and 3.2 mm: the difference of their median actuation times
    // and of their probabilities of closing within 10 % of the first's nominal time.
    let (_, t0, _) = outcomes(&design(3.0, 64, 0, "common"), "a");
    let window = (0.9 * t0, 1.1 * t0);
    let times = |o: &[SampleOutcome]| o.iter().map(|x| x.actuation_s.unwrap_or(f64::INFINITY)).collect::<Vec<_>>();
    let compare = |streams: &str| {
        let (a, _, replicates) = outcomes(&design(3.0, 64, 0, streams), "case-a");
        let (b, _, _) = outcomes(&design(3.2, 64, 0, streams), "case-b");
        let (d, lo, hi) = robust::paired_quantile_difference(&times(&b), &times(&a), 0.5, replicates).unwrap();
        let (dp, plo, phi) = robust::paired_difference(&hits(&a, window), &hits(&b, window), replicates);
        println!("{streams}: p50 difference {d:.4} s [{lo:.4}, {hi:.4}]; p_in_window difference {dp:.4} [{plo:.4}, {phi:.4}]");
        (d, 0.5 * (hi - lo), dp, 0.5 * (phi - plo))
    };
    let (common_d, common, common_dp, _) = compare("common");
    let (_, independent, _, _) = compare("independent");
    // The wider gap closes later (t scales as the wetted length at actuation squared): its
    // median is later and fewer of its samples fall in the first's window.
    assert!(common_d > 0.0 && common_dp > 0.0, "{common_d} {common_dp}");
    // On the same paper the medians' difference is the designs' alone (t_B/t_A is one number
    // for every sample); on independent paper it carries both designs' sampling error.
    assert!(independent >= 3.0 * common, "independent +-{independent:.4} s, common +-{common:.4} s");
}

#[test]
fn common_streams_give_every_design_the_same_paper() {
    // Under common streams sample i of two designs sees the same psi: the ratio of their
    // actuation times is the same for every sample (both are t0 psi0 / psi).
    let (a, ta, _) = outcomes(&design(3.0, 32, 3, "common"), "case-a");
    let (b, tb, _) = outcomes(&design(4.0, 32, 3, "common"), "case-b");
    for (x, y) in a.iter().zip(&b) {
        let ratio = y.actuation_s.unwrap() / x.actuation_s.unwrap();
        assert!((ratio / (tb / ta) - 1.0).abs() < 1e-9, "{ratio} vs {}", tb / ta);
    }
    // Independent streams do not.
    let (c, _, _) = outcomes(&design(4.0, 32, 3, "independent"), "case-b");
    let same = a
        .iter()
        .zip(&c)
        .filter(|(x, y)| (y.actuation_s.unwrap() / x.actuation_s.unwrap() / (tb / ta) - 1.0).abs() < 1e-9);
    assert!(same.count() < 4);
}

/// The selected case and the cases tied with the best of `designs/sweep-robust.toml` at 64
/// samples under master seed `seed`.
fn selection(dir: &std::path::Path, seed: u64) -> (String, Vec<String>) {
    let sweep = std::fs::read_to_string("designs/sweep-robust.toml").unwrap();
    let text = sweep.replace("samples = 256", "samples = 64").replace("seed = 0", &format!("seed = {seed}"));
    assert!(text.contains(&format!("seed = {seed}")) && text.contains("samples = 64"));
    std::fs::copy("designs/robust-valve-b.toml", dir.join("robust-valve-b.toml")).unwrap();
    let path = dir.join(format!("sweep-{seed}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = dir.join(format!("r{seed}.csv"));
    bmac().args(["sweep", "run"]).arg(&path).arg("--out").arg(&out).assert().success();
    let ranked = bmac().args(["sweep", "rank", "--top", "0", "--format", "json"]).arg(&out).output().unwrap();
    assert_eq!(ranked.status.code(), Some(0), "{}", String::from_utf8_lossy(&ranked.stderr));
    let v: serde_json::Value = serde_json::from_slice(&ranked.stdout).unwrap();
    let selected = v["selected"]["case_id"].as_str().unwrap().to_string();
    let tied = v["ranked"].as_array().unwrap().iter().filter(|r| r["tied_with_best"] == true);
    let tied: Vec<String> = tied.map(|r| r["case_id"].as_str().unwrap().to_string()).collect();
    assert_eq!(tied.len() as u64, v["tied"].as_u64().unwrap());
    assert!(tied.contains(&selected));
    (selected, tied)
}

#[test]
fn master_seeds_select_designs_tied_with_each_other() {
    // The ranking the README shows: 105 designs of valve B, ranked by p_in_window. Under
    // common random numbers with intervals, every seed's pick is one the others cannot tell
    // from their own best.
    let dir = tempfile::tempdir().unwrap();
    let picks: Vec<(String, Vec<String>)> = (0..5).map(|seed| selection(dir.path(), seed)).collect();
    for (i, (selected, _)) in picks.iter().enumerate() {
        for (j, (_, tied)) in picks.iter().enumerate() {
            assert!(tied.contains(selected), "seed {i} selects {selected}, not tied with seed {j}'s best: {tied:?}");
        }
    }
    println!("picks: {:?}", picks.iter().map(|p| (&p.0, p.1.len())).collect::<Vec<_>>());
}

#[test]
fn sweep_check_warns_when_samples_cannot_resolve_the_window() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy("designs/robust-valve-b.toml", dir.path().join("robust-valve-b.toml")).unwrap();
    let sweep = std::fs::read_to_string("designs/sweep-robust.toml").unwrap();
    let path = dir.path().join("s.toml");
    // Wilson's half-width at p = 0.9: 0.073 at 64 samples, under 0.05 from 141.
    std::fs::write(&path, sweep.replace("samples = 256", "samples = 64")).unwrap();
    let out = bmac().args(["sweep", "check"]).arg(&path).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("warning: samples-too-few: with 64 samples") && text.contains("141 samples"), "{text}");
    std::fs::write(&path, sweep).unwrap();
    let out = bmac().args(["sweep", "check"]).arg(&path).output().unwrap();
    assert!(!String::from_utf8_lossy(&out.stdout).contains("samples-too-few"));
}

#[test]
fn sweep_compare_reruns_two_rows_on_the_same_paper() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    selection(d, 0);
    let rows = bmac().args(["sweep", "rank", "--top", "2", "--format", "json"]).arg(d.join("r0.csv")).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&rows.stdout).unwrap();
    let (a, b) = (&v["ranked"][0], &v["ranked"][1]);
    let (ida, idb) = (a["case_id"].as_str().unwrap(), b["case_id"].as_str().unwrap());
    let out =
        bmac().args(["sweep", "compare", "--format", "json"]).arg(d.join("r0.csv")).args([ida, idb]).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(c["schema"], "bmac.sweep-compare/1");
    let metric = |name: &str| {
        c["comparison"]["metrics"].as_array().unwrap().iter().find(|m| m["metric"] == name).unwrap().clone()
    };
    // The rerun gives the rows' own statistics and intervals, to the digits written.
    let pw = metric("p_in_window");
    for (side, row) in [("a", a), ("b", b)] {
        let rel = |x: f64, y: f64| ((x - y) / y.abs().max(1e-12)).abs();
        assert!(rel(pw[side]["value"].as_f64().unwrap(), row["p_in_window"].as_f64().unwrap()) < 1e-12);
        assert!(rel(pw[side]["ci95_lo"].as_f64().unwrap(), row["p_in_window_ci95_lo"].as_f64().unwrap()) < 1e-9);
    }
    // The paired difference of the medians is far tighter than either median's interval.
    let p50 = metric("actuation_p50_s");
    let width = |e: &serde_json::Value| e["ci95_hi"].as_f64().unwrap() - e["ci95_lo"].as_f64().unwrap();
    assert!(width(&p50["difference"]) * 3.0 < width(&p50["a"]).min(width(&p50["b"])), "{p50}");
    // A case id the results do not hold is a usage error that names it.
    let bad = bmac().args(["sweep", "compare"]).arg(d.join("r0.csv")).args([ida, "0000000000000000"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no row with case_id `0000000000000000`"));
}
