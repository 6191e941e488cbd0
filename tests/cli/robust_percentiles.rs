//! `[robustness]` (issue 11): percentiles over the samples against exact references, and
//! results that do not depend on threads or shards.
//!
//! The lognormal test uses the tip-fed strip without gravity or head, whose reduced model is
//! exact: the wetted length at actuation `l` is fixed by the strip's geometry and curvature
//! alone, and the front gives `l² = ψ t`, so `t = t₀ ψ₀ / ψ`. With `ln ψ ~ N(ln ψ₀, σ²)`,
//! `σ = √ln(1 + cv²)`, the actuation time is lognormal with median `t₀` and the same `σ`, and
//! its `p`-quantile is `t₀ exp(σ Φ⁻¹(p))`.
//!
//! The sampling error, from the sample size: the samples are `R` = 8 independent replicates
//! of `N/R` Owen-scrambled Sobol points, each of which puts exactly one point in each interval
//! `[j R/N, (j+1) R/N)`, so the pooled `N` put exactly `R` there, and the `j`-th smallest time
//! is the exact quantile at a probability in cell `⌊j/R⌋`: for `N = 256`, `p = 0.05`, the
//! interval `[0.031, 0.063]` (a few per cent in time). The order-statistic interval of each
//! percentile must hold the closed form.

use crate::common::{self, bmac};

use bmac::design::apply::KeyedDesign;
use bmac::design::Catalog;
use bmac::robust;
use statrs::distribution::{ContinuousCDF, Normal};

const TIP_FED: &str = r#"
schema_version = 1
name = "tip-fed"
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
[valve]
gap_mm = 3.0
[environment]
gravity = "none"
[solver]
fidelity = "reduced"
"#;

fn summary(text: &str) -> (robust::RobustSummary, f64) {
    let design = common::parse(text).unwrap_or_else(|e| panic!("{e}"));
    let catalog = Catalog::builtin();
    let nominal = bmac::sim::run(&design.spec).unwrap();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let r = design.robustness.as_ref().expect("[robustness]");
    let s = robust::evaluate(&keyed, &design.inputs, (&nominal, &bmac::sim::RunOptions::default()), r, "test", None)
        .unwrap();
    (s, nominal.actuation_time.expect("closes"))
}

#[test]
fn zero_spreads_give_the_nominal_time_in_every_percentile() {
    let text = common::seed_with("t_end_s = 300.0", "t_end_s = 300.0\n[robustness]\nsamples = 64\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = 0.0\n\"paper.hygro_strain_max\" = 0.0\n\"tape.thickness_um\" = 0.0");
    let (s, t0) = summary(&text);
    assert_eq!([s.actuation_p05_s, s.actuation_p50_s, s.actuation_p95_s], [Some(t0); 3]);
    assert_eq!(s.p_closes, 1.0);
    let nominal = bmac::sim::run(&common::parse(&text).unwrap().spec).unwrap();
    assert_eq!(s.tip_travel_max_p50_mm, Some(nominal.tip_travel_max * 1e3));
    // The same through `bmac run --format json`.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("zero.toml");
    std::fs::write(&path, &text).unwrap();
    let out = bmac().args(["run", "--format", "json"]).arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = v["actuation_time_s"].as_f64().unwrap();
    for k in ["actuation_p05_s", "actuation_p50_s", "actuation_p95_s"] {
        assert_eq!(v["robustness"][k].as_f64(), Some(t), "{k}");
    }
    assert!(v["robustness"]["p_in_window"].is_null());
}

#[test]
fn a_lognormal_wicking_spread_gives_lognormal_actuation_quantiles() {
    let n = 256usize;
    let cv = 0.1;
    let text = format!(
        "{TIP_FED}[robustness]\nsamples = {n}\ndistribution = \"lognormal\"\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = {cv}\n"
    );
    let (s, t0) = summary(&text);
    let sigma = (1.0f64 + cv * cv).ln().sqrt();
    let normal = Normal::standard();
    let q = |p: f64| t0 * (sigma * normal.inverse_cdf(p)).exp();
    // The samples are R = 8 independent replicates of n/R stratified points each: every
    // interval [kR/n, (k+1)R/n) of probability holds exactly R of the n points, so the j-th
    // smallest time (from 0) is the exact quantile at a probability in cell ⌊j/R⌋.
    let r = s.replicates as usize;
    assert_eq!(r, 8);
    let cell = |j: f64| (j as usize / r) as f64 * r as f64 / n as f64;
    let intervals = [
        (0.05, s.actuation_p05_s, s.actuation_p05_s_ci95_lo, s.actuation_p05_s_ci95_hi),
        (0.50, s.actuation_p50_s, s.actuation_p50_s_ci95_lo, s.actuation_p50_s_ci95_hi),
        (0.95, s.actuation_p95_s, s.actuation_p95_s_ci95_lo, s.actuation_p95_s_ci95_hi),
    ];
    for (p, got, ci_lo, ci_hi) in intervals {
        let got = got.unwrap();
        let h = (n - 1) as f64 * p;
        let (lo, hi) = (q(cell(h.floor())), q(cell(h.ceil()) + r as f64 / n as f64));
        assert!(lo <= got && got <= hi, "p{p}: {got} outside [{lo}, {hi}] (closed form {})", q(p));
        // Within a cell's width of probability (3.1 % of it at p05: 3 % in time).
        assert!(((got - q(p)) / q(p)).abs() < 0.03, "p{p}: {got} vs {}", q(p));
        // The order-statistic interval holds the closed-form quantile.
        let (ci_lo, ci_hi) = (ci_lo.unwrap(), ci_hi.unwrap());
        assert!(ci_lo <= q(p) && q(p) <= ci_hi, "p{p}: {} outside [{ci_lo}, {ci_hi}]", q(p));
    }
    assert_eq!(s.p_closes, 1.0);
    // The travel of a tip-fed strip does not depend on psi.
    assert_eq!(s.tip_travel_max_p05_mm, s.tip_travel_max_p95_mm);
}

#[test]
fn robust_metrics_need_robustness_and_a_window() {
    let head = "schema_version = 1\nbase = \"b.toml\"\n[[vary]]\nkey = \"strip.length_mm\"\nvalues = [10.0]\n";
    let parse = |t: String| bmac::sweep::parse(&bmac::design::SourceFile::new("s.toml", t));
    let e = parse(format!("{head}[[objective]]\nmetric = \"p_closes\"\nsense = \"max\"\n")).unwrap_err().to_string();
    assert!(e.contains("s.toml:7:") && e.contains("no [robustness]"), "{e}");
    let robust = "[robustness]\nsamples = 8\n[robustness.relative_sd]\n\"paper.porosity\" = 0.01\n";
    // p_in_window needs a window: the sweep's [target], or its base design's (the seed's has
    // none), so the sweep is checked against the base.
    let text = format!("{head}{robust}[[constraint]]\nmetric = \"p_in_window\"\nmin = 0.9\n");
    let file = bmac::design::SourceFile::new("s.toml", text);
    let sweep = bmac::sweep::parse(&file).unwrap();
    let (seed, catalog) = (common::shipped("seed-bmac.toml"), bmac::design::Catalog::builtin());
    let e = bmac::sweep::validate(&sweep, &file, &bmac::sweep::base::BaseKeys::new(&seed, &catalog))
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.toml:") && e.contains("has a window"), "{e}");
    assert!(parse(format!("{head}{robust}[[constraint]]\nmetric = \"p_closes\"\nmin = 0.99\n")).is_ok());
}

/// Rows of a results file without the `wall_time_s` column (the last).
fn rows_without_wall_time(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().map(|l| l.rsplit_once(',').unwrap().0.to_string()).collect()
}

#[test]
fn robust_sweeps_are_the_same_on_any_threads_and_shards() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = common::design_path("sweep-robust.toml");
    let run = |extra: &[&str], out: &str| {
        let o = bmac()
            .args(["sweep", "run"])
            .arg(&sweep)
            .args(extra)
            .arg("--out")
            .arg(dir.path().join(out))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&["--threads", "1"], "one.csv");
    run(&["--threads", "2"], "two.csv");
    run(&["--threads", "2", "--shard", "0/2"], "part-0.csv");
    run(&["--threads", "1", "--shard", "1/2"], "part-1.csv");
    let o = bmac()
        .args(["sweep", "merge"])
        .arg(dir.path().join("part-0.csv"))
        .arg(dir.path().join("part-1.csv"))
        .arg("--out")
        .arg(dir.path().join("merged.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let one = rows_without_wall_time(&dir.path().join("one.csv"));
    assert!(one[0].contains("p_in_window") && one.len() == 106);
    assert!(one.iter().skip(1).any(|r| !r.contains(",,,,,,,,")), "robust columns are filled");
    assert_eq!(one, rows_without_wall_time(&dir.path().join("two.csv")));
    assert_eq!(one, rows_without_wall_time(&dir.path().join("merged.csv")));
}

#[test]
fn check_reports_the_robustness_table() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("spread.toml");
    let text = std::fs::read_to_string(common::design_path("seed-bmac.toml")).unwrap()
        + "\n[robustness]\nsamples = 64\ndistribution = \"normal\"\nseed = 7\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = 0.1\n\"tape.thickness_um\" = 0.02\n";
    std::fs::write(&design, text).unwrap();
    let o = bmac().arg("check").arg(&design).args(["--format", "json"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &v["robustness"];
    assert_eq!(
        (r["samples"].as_u64(), r["distribution"].as_str(), r["seed"].as_u64()),
        (Some(64), Some("normal"), Some(7))
    );
    assert_eq!(r["relative_sd"]["paper.washburn_mm2_per_s"].as_f64(), Some(0.1));
    assert_eq!(r["relative_sd"]["tape.thickness_um"].as_f64(), Some(0.02));
    let o = bmac().arg("check").arg(&design).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("robustness: 64 normal samples per design, seed 7"), "{text}");
    // A design without the table reports none.
    let o = bmac().arg("check").arg(common::design_path("seed-bmac.toml")).args(["--format", "json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.get("robustness").is_none());
}

/// `bmac run` on a design with `[target]` and `[robustness]` (issue 20: `p_in_window` was
/// always null): the tip-fed strip's times are `t₀ ψ₀/ψ`, lognormal with the spread of ψ, so
/// the probability of closing in `[t₀, 1.1 t₀]` is `P = Φ(ln 1.1/σ) − Φ(0)` (0.330). The
/// `N = 256` stratified Sobol points put one point in each `1/N` of ψ's probability, so the
/// count inside an interval of probability `P` is within 2 of `N P`: `|p_in_window − P| ≤
/// 2/N` (measured: 0.3281 against 0.3303, 0.56/N). The nominal error and `in_window` are the target's own arithmetic.
#[test]
fn bmac_run_reports_the_target_error_and_p_in_window() {
    let run = |text: &str| -> serde_json::Value {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("target.toml");
        std::fs::write(&path, text).unwrap();
        let out = bmac().args(["run", "--format", "json"]).arg(&path).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let t0 = run(TIP_FED)["actuation_time_s"].as_f64().unwrap();
    let (n, cv) = (256usize, 0.1);
    // The nominal time on the window's lower edge, inside it by a hair (1e-9 of the window:
    // on the edge itself, rounding decides).
    let window = 0.05 * t0 * (1.0 + 1e-9);
    let target = format!("[target]\nactuation_time_s = {}\nwindow_s = {}\n", 1.05 * t0, window);
    let robust =
        format!("[robustness]\nsamples = {n}\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = {cv}\n");
    let v = run(&format!("{TIP_FED}{target}{robust}"));
    assert_eq!(v["actuation_time_s"].as_f64(), Some(t0));
    assert_eq!(v["actuation_error_s"].as_f64(), Some((t0 - 1.05 * t0).abs()));
    assert_eq!(v["in_window"].as_bool(), Some(true));
    assert_eq!(v["target"]["window_s"].as_f64(), Some(window));
    let sigma = (1.0f64 + cv * cv).ln().sqrt();
    let exact = Normal::standard().cdf(1.1f64.ln() / sigma) - 0.5;
    let p = v["robustness"]["p_in_window"].as_f64().expect("p_in_window with a window");
    assert!((p - exact).abs() <= 2.0 / n as f64, "p_in_window {p} against {exact}");
    // Without a window there is no in_window and no p_in_window; without a target, neither
    // an error.
    let v = run(&format!("{TIP_FED}[target]\nactuation_time_s = {t0}\n{robust}"));
    assert_eq!(v["actuation_error_s"].as_f64(), Some(0.0));
    assert!(v["in_window"].is_null() && v["robustness"]["p_in_window"].is_null());
    let v = run(TIP_FED);
    assert!(v["target"].is_null() && v["actuation_error_s"].is_null() && v["in_window"].is_null());
}
