//! Values the hard rules accept but no real valve has (issue 20): `implausible-value` names the
//! key, the value, the range real B-MaC valves use and the likely slip of a unit by 10³, in
//! `bmac run`, `bmac check` and the sweep rows; `gap-unreachable` names the largest travel the
//! strip reaches as it wets fully, checked against an independent quadrature of the arcs.

use crate::common::{self, bmac};

use std::path::Path;

use serde_json::Value;

/// `bmac ARGS... --format json` on `text` written as `dir/name`, parsed.
fn json_of(dir: &Path, name: &str, text: &str, args: &[&str]) -> Value {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let out = bmac().args(args).arg(&path).args(["--format", "json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The warnings of a report as (code, message).
fn warnings(report: &Value) -> Vec<(String, String)> {
    report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| (w["code"].as_str().unwrap().to_string(), w["message"].as_str().unwrap().to_string()))
        .collect()
}

fn codes(report: &Value) -> Vec<String> {
    warnings(report).into_iter().map(|w| w.0).collect()
}

/// The travel `gap-unreachable` names, mm.
fn unreachable_travel(report: &Value) -> f64 {
    let (_, message) = warnings(report).into_iter().find(|w| w.0 == "gap-unreachable").expect("gap-unreachable");
    let tail = message.split("wets fully, ").nth(1).expect("the travel");
    tail.split(" mm").next().unwrap().parse().unwrap()
}

#[test]
fn a_strip_length_in_metres_warns_with_the_slip() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("length_mm = 20.0", "length_mm = 0.015");
    for args in [&["run"][..], &["check"]] {
        let report = json_of(dir.path(), "m.toml", &text, args);
        let found = warnings(&report);
        let (_, m) = found
            .iter()
            .find(|w| w.0 == "implausible-value" && w.1.starts_with("strip.length_mm"))
            .unwrap_or_else(|| panic!("{args:?}: {found:?}"));
        for part in
            ["strip.length_mm = 0.015 ", "2-100 mm", "a unit off by 10^3", "0.015 x 1000 = 15 ", "m written as mm"]
        {
            assert!(m.contains(part), "{args:?}: `{part}` not in {m}");
        }
    }
    // The text outputs carry it too.
    let path = dir.path().join("m.toml");
    for cmd in ["run", "check"] {
        let out = bmac().arg(cmd).arg(&path).output().unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("implausible-value: strip.length_mm = 0.015"), "{cmd}: {text}");
    }
}

/// The largest tip travel of a clamp-fed strip of length `l_strip` and wet curvature `k` as it
/// wets, by quadrature of the centreline's rise (`z = ∫ sin θ ds`, `θ = k min(s, l)`, Simpson's
/// rule on the wet part) over a fine grid of wetted lengths `l`, refined by golden section.
fn quadrature_travel_max(k: f64, l_strip: f64, thickness: f64) -> f64 {
    let tip = |l: f64| {
        let n = 400;
        let h = l / n as f64;
        let wet: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * (k * i as f64 * h).sin()
            })
            .sum::<f64>()
            * h
            / 3.0;
        // The tip's facing corner of the laminate, turned by kl: (h/2)(1 − cos kl) behind.
        wet + (l_strip - l) * (k * l).sin() - 0.5 * thickness * (1.0 - (k * l).cos())
    };
    let m = 2000;
    let best = (0..=m).map(|i| l_strip * i as f64 / m as f64).max_by(|a, b| tip(*a).total_cmp(&tip(*b))).unwrap();
    let (mut a, mut b) = ((best - l_strip / m as f64).max(0.0), (best + l_strip / m as f64).min(l_strip));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if tip(x1) < tip(x2) {
            a = x1;
        } else {
            b = x2;
        }
    }
    tip(0.5 * (a + b)).max(tip(l_strip))
}

#[test]
fn a_gap_beyond_reach_warns_implausible_and_unreachable_with_the_travel() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("length_mm = 20.0", "length_mm = 15.0").replace("gap_mm = 3.0", "gap_mm = 1000.0");
    let report = json_of(dir.path(), "g.toml", &text, &["run"]);
    assert_eq!(codes(&report), ["implausible-value", "gap-unreachable"], "{report}");
    let (_, m) = &warnings(&report)[0];
    for part in
        ["valve.gap_mm = 1000 ", "0.05 mm up to the strip's length (15 mm)", "1000 / 1000 = 1 ", "um written as mm"]
    {
        assert!(m.contains(part), "`{part}` not in {m}");
    }
    assert_eq!(report["closes"], false);
    // The travel is the reduced model's up to full wetting: against the quadrature, within the
    // message's five significant digits.
    let k = report["curvature_wet_per_m"].as_f64().unwrap();
    let h = report["laminate_thickness_mm"].as_f64().unwrap() * 1e-3;
    let reference = quadrature_travel_max(k, 15e-3, h) * 1e3;
    let travel = unreachable_travel(&report);
    assert!((travel - reference).abs() <= 1e-4 * reference, "{travel} mm against the quadrature's {reference} mm");
    // Stopped long before full wetting, the run names the same full-wetting travel, not its own
    // maximum by t_end.
    let short = json_of(dir.path(), "short.toml", &text.replace("t_end_s = 300.0", "t_end_s = 1.0"), &["run"]);
    let short_max = short["tip_travel_max_mm"].as_f64().unwrap();
    assert!(short_max < 0.5 * reference, "{short_max}");
    assert_eq!(unreachable_travel(&short), travel);
    // `bmac check` says so too, with the same travel (before: only `implausible-value`).
    let check = json_of(dir.path(), "g.toml", &text, &["check"]);
    assert_eq!(codes(&check), ["implausible-value", "gap-unreachable"], "{check}");
    assert_eq!(unreachable_travel(&check), travel);
}

#[test]
fn a_loaded_strip_names_its_full_wetting_travel_whatever_t_end() {
    // Under its weight the strip is the sampled elastica: the travel named by a run stopped
    // early (the whole wetting solved for the warning) equals the maximum of a run that wets
    // through (the run's own events), to the message's digits.
    let dir = tempfile::tempdir().unwrap();
    let text =
        common::seed_with("gravity = \"none\"", "gravity = \"toward-tape\"").replace("gap_mm = 3.0", "gap_mm = 19.0");
    let long = json_of(dir.path(), "long.toml", &text, &["run"]);
    let max = long["tip_travel_max_mm"].as_f64().unwrap();
    assert!(long["full_wet_time_s"].as_f64().is_some(), "{long}");
    assert!((unreachable_travel(&long) - max).abs() <= 1e-4 * max, "{} against {max}", unreachable_travel(&long));
    let short = json_of(dir.path(), "short.toml", &text.replace("t_end_s = 300.0", "t_end_s = 2.0"), &["run"]);
    assert!(short["tip_travel_max_mm"].as_f64().unwrap() < 0.9 * max, "{short}");
    assert!((unreachable_travel(&short) - max).abs() <= 1e-4 * max, "{} against {max}", unreachable_travel(&short));
}

#[test]
fn the_seed_valve_warns_neither_and_a_short_t_end_is_not_unreachable() {
    let dir = tempfile::tempdir().unwrap();
    let seed = common::seed_with("", "");
    // Only the two warnings of this test count (the seed valve also warns damping-sensitive).
    let ours = |json: &Value| -> Vec<String> {
        codes(json).into_iter().filter(|c| c == "implausible-value" || c == "gap-unreachable").collect()
    };
    assert_eq!(ours(&json_of(dir.path(), "seed.toml", &seed, &["run"])), Vec::<String>::new());
    assert_eq!(ours(&json_of(dir.path(), "seed.toml", &seed, &["check"])), Vec::<String>::new());
    // It closes at 1.79 s: stopped at 1 s it has not, but the gap is within reach.
    let early = json_of(dir.path(), "early.toml", &seed.replace("t_end_s = 300.0", "t_end_s = 1.0"), &["run"]);
    assert_eq!(early["closes"], false);
    assert_eq!(ours(&early), Vec::<String>::new());
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn each_shipped_design_is_plausible() {
    let designs = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs");
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for entry in std::fs::read_dir(&designs).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let is_sweep = text.lines().any(|l| l.starts_with("base = "));
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        if is_sweep {
            // Every case of the sweep as `bmac sweep run` runs it.
            let out = dir.path().join(format!("{stem}.csv"));
            bmac().args(["sweep", "run"]).arg(&path).arg("--out").arg(&out).arg("--quiet").assert().success();
            let rows = std::fs::read_to_string(&out).unwrap();
            assert!(rows.lines().count() > 1, "{stem}: no rows");
            assert!(!rows.contains("implausible-value"), "{stem}: {rows}");
        } else {
            let report = json_of(dir.path(), &format!("{stem}.toml"), &text, &["check"]);
            assert_eq!(codes(&report), Vec::<String>::new(), "{stem}");
        }
        checked += 1;
    }
    assert!(checked >= 7, "only {checked} designs");
}

#[test]
fn a_sweep_row_carries_the_warning_of_its_case() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), common::seed_with("", "")).unwrap();
    let sweep = "schema_version = 1\nbase = \"base.toml\"\nsampler = \"grid\"\n[[vary]]\nkey = \"strip.length_mm\"\nvalues = [0.015, 20.0]\n";
    std::fs::write(dir.path().join("s.toml"), sweep).unwrap();
    let out = dir.path().join("r.csv");
    bmac()
        .args(["sweep", "run"])
        .arg(dir.path().join("s.toml"))
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .assert()
        .success();
    let mut reader = csv::Reader::from_path(&out).unwrap();
    let header = reader.headers().unwrap().clone();
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (length, warnings) = (column("strip.length_mm"), column("warnings"));
    let rows: Vec<(String, String)> =
        reader.records().map(|r| r.unwrap()).map(|r| (r[length].to_string(), r[warnings].to_string())).collect();
    // The 15 um strip: its length, and its 3 mm gap longer than the strip; it never closes.
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0], ("0.015".into(), "implausible-value;gap-unreachable".into()));
    assert_eq!(rows[1].0, "20.0");
    assert!(!rows[1].1.contains("implausible-value") && !rows[1].1.contains("gap-unreachable"), "{:?}", rows[1]);
}
