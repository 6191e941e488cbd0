//! `bmac sensitivity` (issue 11) on the seed valve fed at the clamp, against an independent
//! reference for the wicking coefficient's indices, and its determinism.
//!
//! The reference: with no delay channel the front gives `l² = ψ t` and the wetted length at
//! actuation depends on the strip's other properties only, so `t = Y / ψ` with `Y = l²`
//! independent of `ψ`. For a product of independent factors `X = 1/ψ` and `Y`,
//! `V = E[X²] E[Y²] − E[X]² E[Y]²`, `S_ψ = Var(X) E[Y]² / V` and `S_Tψ = Var(X) E[Y²] / V`.
//! `E[X]` and `E[X²]` are closed forms for log-uniform `ψ ∈ [a, b]`:
//! `E[ψ^-k] = (a^-k − b^-k) / (k ln(b/a))`; `E[Y]`, `E[Y²]` are means over 4096 runs at the
//! nominal `ψ` with the other four properties on a Sobol design (no Saltelli estimator
//! involved).
//!
//! The intervals (issue 19, item 4) are checked for coverage on the Ishigami function, whose
//! indices are closed forms, through the library's Saltelli design and index code, and on the
//! seed valve against the spread of its indices over master seeds.

use crate::common::{self, bmac};

use bmac::design::apply::{KeyValue, KeyedDesign};
use bmac::design::Catalog;
use bmac::numerics::sobol::IndexEstimate;
use bmac::sweep::sample::map_range;
use bmac::sweep::sensitivity::{self, SensitivityError};
use bmac::sweep::{Domain, Scale, Sweep};

/// The Saltelli sweep of `n` rows of the shipped sensitivity file.
fn seed_sweep(n: u64) -> Sweep {
    let (sweep, _) = bmac::sweep::load(&common::design_path("sensitivity-seed.toml")).unwrap();
    sensitivity::saltelli(&sweep, n).unwrap().0
}

/// Parameter `i`'s key and range.
fn range(sweep: &Sweep, i: usize) -> (&str, f64, f64, Scale) {
    match sweep.params[i].domain {
        Domain::Range { lo, hi, scale } => (&sweep.params[i].key, lo, hi, scale),
        _ => panic!("not a range"),
    }
}

#[test]
fn wicking_indices_of_the_clamp_fed_seed_match_the_product_form() {
    let design = common::shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let sweep = seed_sweep(2048);
    assert_eq!(range(&sweep, 0).0, "paper.washburn_mm2_per_s");
    let s = sensitivity::run(&keyed, &sweep).unwrap();
    let row = |out: &str, key: &str| s.rows.iter().find(|r| r.output == out && r.parameter == key).unwrap().estimate;
    // Y = t ψ over the other factors.
    let psi0 = 8.344;
    let (mut m1, mut m2) = (0.0, 0.0);
    let n = 4096;
    for j in 0..n {
        let mut inputs = design.inputs.clone();
        keyed.apply(&mut inputs, "paper.washburn_mm2_per_s", KeyValue::Number(psi0)).unwrap();
        for d in 1..sweep.params.len() {
            let (key, lo, hi, scale) = range(&sweep, d);
            let u = f64::from(sobol_burley::sample(j, d as u32, 99)) + 0.5f64.powi(24);
            keyed.apply(&mut inputs, key, KeyValue::Number(map_range(lo, hi, scale, u))).unwrap();
        }
        let y = bmac::sim::run(&inputs.spec()).unwrap().actuation_time.unwrap() * psi0;
        m1 += y / n as f64;
        m2 += y * y / n as f64;
    }
    let (_, a, b, _) = range(&sweep, 0);
    let e = |k: i32| (a.powi(-k) - b.powi(-k)) / (f64::from(k) * (b / a).ln());
    let var_x = e(2) - e(1).powi(2);
    let v = e(2) * m2 - e(1).powi(2) * m1 * m1;
    let (s1, st) = (var_x * m1 * m1 / v, var_x * m2 / v);
    let got = row("actuation_time_s", "paper.washburn_mm2_per_s");
    assert!(got.s1_ci95[0] <= s1 && s1 <= got.s1_ci95[1], "S1 {s1} not in {got:?}");
    assert!(got.st_ci95[0] <= st && st <= got.st_ci95[1], "ST {st} not in {got:?}");
    // With equal relative ranges the swelling strain, not psi, decides the actuation time of
    // the clamp-fed strip (t ∝ 1/(ψ κ²) for a short wetted length), and psi does not move
    // the travel at all.
    let strain = row("actuation_time_s", "paper.hygro_strain_max");
    assert!(strain.st_ci95[0] > got.st_ci95[1], "{strain:?} vs {got:?}");
    assert_eq!(s.rows[0].parameter, "paper.hygro_strain_max");
    assert!(row("tip_travel_max_mm", "paper.washburn_mm2_per_s").st.abs() < 1e-12);
    eprintln!("psi: S1 {s1:.4} ST {st:.4} (reference), estimated {got:?}; strain {strain:?}");
}

/// The Ishigami function (Ishigami & Homma 1990, a = 7, b = 0.1) of unit coordinates mapped
/// to `(-π, π)³`, and its exact indices `[S1_1, S1_2, S1_3, ST_1, ST_2, ST_3]` from
/// `V_1 = ½ (1 + b π⁴/5)²`, `V_2 = a²/8`, `V_13 = b² π⁸ (1/18 − 1/50)` (Saltelli et al. 2008,
/// §3.6): 0.3139, 0.4424, 0, 0.5576, 0.4424, 0.2437.
fn ishigami(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|u| std::f64::consts::PI * (2.0 * u - 1.0)).collect();
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

fn ishigami_exact() -> [f64; 6] {
    let (a, b, pi) = (7.0f64, 0.1f64, std::f64::consts::PI);
    let v1 = 0.5 * (1.0 + b * pi.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * pi.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    [v1 / v, v2 / v, 0.0, (v1 + v13) / v, v2 / v, v13 / v]
}

/// `[S1_1 … S1_k, ST_1 … ST_k]` and their half-widths, of one estimate.
fn flat(est: &[IndexEstimate]) -> (Vec<f64>, Vec<f64>) {
    let half = |ci: [f64; 2]| 0.5 * (ci[1] - ci[0]);
    let values = est.iter().map(|e| e.s1).chain(est.iter().map(|e| e.st)).collect();
    let halves = est.iter().map(|e| half(e.s1_ci95)).chain(est.iter().map(|e| half(e.st_ci95))).collect();
    (values, halves)
}

#[test]
fn replicate_intervals_cover_the_ishigami_indices_over_200_seeds() {
    // The Saltelli design of three ranges (N = 256 rows, 8 replicates of 32) of the shipped
    // sweep, evaluated on the Ishigami function of the plan's unit coordinates, for master
    // seeds 0 to 199. Measured: coverage 0.920 to 0.960, half-width / RMS error 2.24 to 2.53.
    // The bootstrap over the rows this replaces gave half-widths 12 to 57 times the error of
    // the seed valve's indices (issue 19; 5 to 70 over its ten actuation indices measured at
    // N = 1024 over 20 seeds), and it has no place on the replicated design.
    let (mut base, _) = bmac::sweep::load(&common::design_path("sensitivity-seed.toml")).unwrap();
    base.params.truncate(3);
    let exact = ishigami_exact();
    assert!((exact[0] - 0.3139).abs() < 1e-4 && (exact[1] - 0.4424).abs() < 1e-4 && (exact[5] - 0.2437).abs() < 1e-4);
    let seeds = 200;
    let (mut covered, mut squared, mut half) = ([0usize; 6], [0.0f64; 6], [0.0f64; 6]);
    for seed in 0..seeds {
        let sweep = sensitivity::saltelli(&Sweep { seed, ..base.clone() }, 256).unwrap().0;
        let plan = bmac::sweep::Plan::new(&sweep).unwrap();
        assert_eq!(plan.replicates(), 8);
        let y: Vec<f64> =
            (0..plan.len()).map(|k| ishigami(&(0..3).map(|d| plan.unit(k, d).unwrap()).collect::<Vec<_>>())).collect();
        let est = sensitivity::output_estimates(&plan, &y);
        let (values, halves) = flat(&est);
        for q in 0..6 {
            covered[q] += usize::from((values[q] - exact[q]).abs() <= halves[q]);
            squared[q] += (values[q] - exact[q]).powi(2);
            half[q] += halves[q];
        }
    }
    for q in 0..6 {
        let coverage = covered[q] as f64 / f64::from(seeds);
        let ratio = (half[q] / f64::from(seeds)) / (squared[q] / f64::from(seeds)).sqrt();
        eprintln!("index {q} (exact {:.4}): coverage {coverage:.3}, half-width / RMS error {ratio:.2}", exact[q]);
        assert!((0.90..=0.99).contains(&coverage), "index {q}: coverage {coverage}");
        assert!((1.5..=3.0).contains(&ratio), "index {q}: half-width / RMS error {ratio}");
    }
}

#[test]
fn valve_half_widths_are_within_three_times_the_spread_over_seeds() {
    // The seed valve's actuation indices at N = 256 for master seeds 0 to 39: the mean
    // half-width of each index of a parameter with ST ≥ 0.01 (the strain, psi, the paper
    // thickness: S1 and ST) against the RMS spread of the 40 estimates about their mean.
    // Measured: 1.66 to 2.87 each, 2.43 on average. Before (the bootstrap over the rows, N =
    // 1024, 20 seeds): 35 to 70 for the first-order indices, 9 to 40 for the totals; S1 of the
    // strain ±0.067 against an RMS spread of 0.0012.
    let design = common::shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let (base, _) = bmac::sweep::load(&common::design_path("sensitivity-seed.toml")).unwrap();
    let keys = ["paper.hygro_strain_max", "paper.washburn_mm2_per_s", "paper.thickness_um"];
    let seeds = 40u32;
    let runs: Vec<(Vec<f64>, Vec<f64>)> = (0..seeds)
        .map(|seed| {
            let sweep = sensitivity::saltelli(&Sweep { seed, ..base.clone() }, 256).unwrap().0;
            let s = sensitivity::run(&keyed, &sweep).unwrap();
            let est: Vec<_> = keys
                .iter()
                .map(|k| s.rows.iter().find(|r| r.output == "actuation_time_s" && r.parameter == *k).unwrap().estimate)
                .collect();
            flat(&est)
        })
        .collect();
    let mut ratios = Vec::new();
    for q in 0..2 * keys.len() {
        let values: Vec<f64> = runs.iter().map(|r| r.0[q]).collect();
        let mean = values.iter().sum::<f64>() / f64::from(seeds);
        let spread = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / f64::from(seeds - 1)).sqrt();
        let half = runs.iter().map(|r| r.1[q]).sum::<f64>() / f64::from(seeds);
        let ratio = half / spread;
        eprintln!(
            "{} of {}: {mean:.4}, spread {spread:.5}, half-width {half:.5}: {ratio:.2}",
            ["S1", "ST"][q / 3],
            keys[q % 3]
        );
        assert!(ratio > 1.0, "{q}: the intervals are narrower than the spread: {ratio}");
        ratios.push(ratio);
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!((1.5..=3.0).contains(&mean), "half-width / spread {mean} on average ({ratios:?})");
}

#[test]
fn a_failed_run_is_a_typed_error_that_names_its_case() {
    let design = common::shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let mut sweep = seed_sweep(16);
    sweep.params.truncate(1);
    // A negative wicking coefficient is no paper's: every run's values are invalid.
    sweep.params[0].domain = Domain::Range { lo: -2.0, hi: -1.0, scale: Scale::Linear };
    match sensitivity::run(&keyed, &sweep) {
        Err(SensitivityError::Failed { at, why }) => {
            assert_eq!(at.case, 3 * at.row + at.matrix as u64, "{at}: k = 1, three runs a row");
            assert!(why.starts_with("invalid: ") && why.contains("washburn"), "{why}");
            let text = SensitivityError::Failed { at, why }.to_string();
            assert!(
                text.starts_with(&format!(
                    "sensitivity run {} (row {}, matrix {}) failed: invalid",
                    at.case, at.row, at.matrix
                )),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn psi_dominates_when_it_varies_more_than_twice_the_strain() {
    let design = common::shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let mut sweep = seed_sweep(1024);
    // The strain known to +-2.5 %, psi to +-10 %.
    sweep.params[1].domain = Domain::Range { lo: 0.0078, hi: 0.0082, scale: Scale::Linear };
    let s = sensitivity::run(&keyed, &sweep).unwrap();
    let top = &s.rows[0];
    assert_eq!((top.output, top.parameter.as_str()), ("actuation_time_s", "paper.washburn_mm2_per_s"));
    let second = &s.rows[1].estimate;
    assert!(top.estimate.st_ci95[0] > second.st_ci95[1], "{top:?} vs {second:?}");
    eprintln!("{:?}", &s.rows[..3]);
}

#[test]
fn sensitivity_is_the_same_on_one_and_two_threads_and_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = common::design_path("sensitivity-seed.toml");
    let run = |threads: &str| {
        let o = bmac()
            .arg("sensitivity")
            .arg(&sweep)
            .args(["--samples", "128", "--format", "json", "--threads", threads])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    let one = run("1");
    assert_eq!(one, run("2"));
    let rows = one["indices"].as_array().unwrap();
    assert_eq!(rows.len(), 15);
    for k in ["output", "parameter", "s1", "s1_ci95", "st", "st_ci95"] {
        assert!(rows[0].get(k).is_some(), "{k}");
    }
    assert_eq!(rows[0]["s1_ci95"].as_array().unwrap().len(), 2);
    assert_eq!(one["replicates"], 8, "the intervals' independent replicates");
    let out = dir.path().join("sens");
    let args = |force: bool| {
        let mut c = bmac();
        c.arg("sensitivity").arg(&sweep).args(["--samples", "64", "--out"]).arg(&out);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    assert_eq!(args(false).status.code(), Some(0));
    assert!(out.join("sensitivity.csv").exists() && out.join("sensitivity.json").exists());
    assert_eq!(args(false).status.code(), Some(2), "refuses to overwrite");
    assert_eq!(args(true).status.code(), Some(0));
}

/// `bmac sensitivity` on the shipped sensitivity sweep with `args`: exit code, stdout, stderr.
fn sens(args: &[&str], dir: &std::path::Path) -> (i32, String, String) {
    let o = bmac()
        .current_dir(dir)
        .arg("sensitivity")
        .arg(common::design_path("sensitivity-seed.toml"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

/// The JSON report without its wall time.
fn report(stdout: &str) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(stdout).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

#[test]
fn sharded_merged_and_resumed_runs_give_the_in_memory_indices() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (code, memory, err) = sens(&["--samples", "64", "--format", "json"], d);
    assert_eq!(code, 0, "{err}");
    let memory = report(&memory);
    // Three shards (448 runs do not split evenly), each its own process, merged by the sweep
    // machinery, then read back.
    for i in 0..3 {
        let (code, out, err) =
            sens(&["--samples", "64", "--shard", &format!("{i}/3"), "--runs", &format!("p{i}.csv")], d);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(&format!("shard {i}/3")) && out.contains("bmac sweep merge"), "{out}");
    }
    let o = bmac()
        .current_dir(d)
        .args(["sweep", "merge", "p0.csv", "p1.csv", "p2.csv", "--out", "runs.csv"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let (code, merged, err) = sens(&["--from", "runs.csv", "--format", "json"], d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(report(&merged), memory, "merged shards against one in-memory run");
    // One shard alone is not the design: the missing runs are named.
    let (code, _, err) = sens(&["--from", "p1.csv"], d);
    assert_eq!(code, 2);
    assert!(
        err.contains("of the design's 448 runs are missing")
            && err.contains("299 of")
            && err.contains("case_index 0, 2, 3, 5, 6, ..."),
        "{err}"
    );
    // The rows N come from the runs file's sidecar; another N is refused.
    let (code, _, err) = sens(&["--from", "runs.csv", "--samples", "32"], d);
    assert_eq!(code, 2);
    assert!(err.contains("--samples 64"), "{err}");
    // A killed run: the rows of a partial file cut inside a line, resumed.
    let (code, _, err) = sens(&["--samples", "64", "--runs", "whole.csv"], d);
    assert_eq!(code, 0, "{err}");
    let whole = std::fs::read(d.join("whole.csv")).unwrap();
    std::fs::write(d.join("cut.csv.partial"), &whole[..whole.len() * 2 / 5]).unwrap();
    std::fs::copy(d.join("whole.csv.sweep"), d.join("cut.csv.sweep")).unwrap();
    let (code, resumed, err) = sens(&["--runs", "cut.csv", "--resume", "--format", "json"], d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(report(&resumed), memory, "resumed run against one in-memory run");
    assert!(!d.join("cut.csv.partial").exists());
    let rows = |p: &str| std::fs::read_to_string(d.join(p)).unwrap().lines().count();
    assert_eq!(rows("cut.csv"), 449, "header and every run once");
}

#[test]
fn sharding_needs_a_runs_file_and_fixed_parameters_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, err) = sens(&["--shard", "0/2"], dir.path());
    assert_eq!(code, 2);
    assert!(err.contains("--runs FILE or --out DIR"), "{err}");
    // A `values` parameter is not a Sobol factor: it is held at the base value, and said so.
    let base = common::design_path("seed-bmac.toml");
    let file = dir.path().join("mixed.toml");
    let text = format!(
        "schema_version = 1\nbase = {:?}\nsampler = \"lhs\"\nsamples = 4\n\n[[vary]]\nkey = \"paper.washburn_mm2_per_s\"\nrange = [7.5, 9.2]\n\n[[vary]]\nkey = \"paper.thickness_um\"\nvalues = [210.0, 230.0]\n",
        base.display().to_string()
    );
    std::fs::write(&file, text).unwrap();
    let o = bmac().arg("sensitivity").arg(&file).args(["--samples", "16", "--format", "json"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["runs"], 16 * 3, "N (k + 2) with k = 1");
    let warnings = v["warnings"].to_string();
    assert!(warnings.contains("`paper.thickness_um` has no `range`: it is held at the base value"), "{warnings}");
    // Under 16 rows there is one replicate: no interval, and a warning that says so.
    let o = bmac().arg("sensitivity").arg(&file).args(["--samples", "8", "--format", "json"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["replicates"], 1);
    let row = &v["indices"][0];
    assert!(row["s1"].is_number() && row["s1_ci95"] == serde_json::json!([null, null]), "{row}");
    assert!(v["warnings"].to_string().contains("N = 8 rows make one replicate: the indices have no intervals"), "{v}");
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn a_killed_run_resumes_from_the_sidecar_it_wrote_at_the_start() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let runs = d.join("r.csv");
    let partial = d.join("r.csv.partial");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("bmac"))
        .arg("sensitivity")
        .arg(common::design_path("sensitivity-seed.toml"))
        .args(["--samples", "8192", "--threads", "1", "--runs"])
        .arg(&runs)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once some rows are on disk (about 250 bytes a row).
    let started = std::time::Instant::now();
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 20_000 && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The claim needs a run killed mid-way: a partial runs file holding rows, no finished one.
    assert!(partial.exists() && !runs.exists(), "the run was not killed mid-run");
    let cut = std::fs::read_to_string(&partial).unwrap().lines().count();
    assert!(cut > 2, "the killed run left {cut} lines: no whole row to resume from");
    assert!(d.join("r.csv.sweep").exists(), "the sidecar is written before the runs");
    let (code, resumed, err) = sens(&["--runs", "r.csv", "--resume", "--format", "json"], d);
    assert_eq!(code, 0, "{err}");
    let (code, memory, err) = sens(&["--samples", "8192", "--format", "json"], d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(report(&resumed), report(&memory));
}

#[test]
fn runs_files_are_checked_before_their_numbers_are_used() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (code, _, err) = sens(&["--samples", "16", "--runs", "runs.csv"], d);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let at = header.iter().position(|c| *c == "actuation_time_s").unwrap();
    // An edited time: negative, past t_end or emptied while `closes` says true.
    for (value, says) in [("-5", "= -5"), ("1e9", "= 1000000000"), ("", "= (empty)")] {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<&str> = lines[3].split(',').collect();
        fields[at] = value;
        lines[3] = fields.join(",");
        let sidecar = std::fs::read_to_string(d.join("runs.csv.sweep")).unwrap();
        std::fs::write(d.join("edited.csv"), lines.join("\n") + "\n").unwrap();
        std::fs::write(d.join("edited.csv.sweep"), sidecar).unwrap();
        let (code, _, err) = sens(&["--from", "edited.csv"], d);
        assert_eq!(code, 2, "{value}");
        assert!(err.contains("edited.csv:4") && err.contains(says) && err.contains("t_end_s = 300"), "{err}");
    }
    // A case twice.
    let doubled = text.clone() + text.lines().nth(5).unwrap() + "\n";
    std::fs::write(d.join("doubled.csv"), doubled).unwrap();
    std::fs::copy(d.join("runs.csv.sweep"), d.join("doubled.csv.sweep")).unwrap();
    let (code, _, err) = sens(&["--from", "doubled.csv"], d);
    assert_eq!(code, 2);
    assert!(err.contains("appears a second time"), "{err}");
    // No sidecar: N is not guessed.
    std::fs::copy(d.join("runs.csv"), d.join("bare.csv")).unwrap();
    let (code, _, err) = sens(&["--from", "bare.csv"], d);
    assert_eq!(code, 2);
    assert!(err.contains("pass --samples N"), "{err}");
    let (code, _, err) = sens(&["--from", "bare.csv", "--samples", "16"], d);
    assert_eq!(code, 0, "{err}");
    // The rows of a plain sweep run are not sensitivity runs.
    let o = bmac()
        .current_dir(d)
        .args(["sweep", "run"])
        .arg(common::design_path("sensitivity-seed.toml"))
        .args(["--out", "sweep.csv"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let (code, _, err) = sens(&["--from", "sweep.csv"], d);
    assert_eq!(code, 2);
    assert!(err.contains("holds the rows of `bmac sweep run`"), "{err}");
    // A runs file that is one of the outputs is refused before anything runs.
    let (code, _, err) = sens(&["--samples", "16", "--out", "o", "--runs", "o/sensitivity.csv"], d);
    assert_eq!(code, 2);
    assert!(err.contains("is one of the outputs"), "{err}");
    assert!(!d.join("o/sensitivity.csv").exists());
}
