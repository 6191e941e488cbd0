//! The gap is the clearance between the pad and the strip's facing surface (issue 20): the
//! valve closes when the tip's facing corner, `z_tip − (h/2)(1 − cos θ_tip)` with `h` the
//! laminate (paper and tape), reaches the gap. Checked against the independent arc geometry of
//! `tools/reference/facing_corner.py` (scipy quadrature of the centreline, its own Timoshenko
//! curvature; written from the geometry, not from bmac's code), for the seed strip fed at the
//! clamp and at the tip, gaps 0.5, 1 and 3 mm, to 1e-6: the closed-form arcs, the loaded
//! elastica's sampled events (under a vanishing axial force, which makes the strip "loaded"),
//! the mid-plane observation, and the new JSON field and CSV columns.
//!
//! Before this the seed valve closed when the mid-plane reached the gap: at 1.789146 s, 1.5e-3
//! before the corner's 1.791751 s (3 mm gap; fed at the tip, 1 mm: 5.593706 s against 5.627716 s).

use crate::common::{self, bmac, parse, rel, seed_with};

use bmac::sim::ClosingPoint;
use serde_json::Value;

struct Case {
    feed: String,
    gap_mm: f64,
    actuation: f64,
    travel_max_mm: f64,
    midplane_actuation: f64,
    midplane_max_mm: f64,
}

fn reference() -> Vec<Case> {
    let json = crate::common::reference_json("facing_corner.json");
    json["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| Case {
            feed: c["feed"].as_str().unwrap().to_string(),
            gap_mm: c["gap_mm"].as_f64().unwrap(),
            actuation: c["actuation_time_s"].as_f64().unwrap(),
            travel_max_mm: c["tip_travel_max_mm"].as_f64().unwrap(),
            midplane_actuation: c["midplane_actuation_time_s"].as_f64().unwrap(),
            midplane_max_mm: c["midplane_travel_max_mm"].as_f64().unwrap(),
        })
        .collect()
}

/// The seed design of one case, with the reduced model (and `extra` in `[load]`).
fn design(c: &Case, load: &str) -> String {
    seed_with("side = \"clamp\"", &format!("side = \"{}\"", c.feed))
        .replace("gap_mm = 3.0", &format!("gap_mm = {}\n{load}", c.gap_mm))
        .replace("fidelity = \"auto\"", "fidelity = \"reduced\"")
}

#[test]
fn the_seed_valve_closes_when_the_tips_facing_corner_reaches_the_gap() {
    let cases = reference();
    assert_eq!(cases.len(), 6);
    for c in &cases {
        // The closed-form arcs, and the loaded strip's sampled events (a vanishing axial force
        // makes the strip loaded: the elastica, sampled and refined).
        for (model, load) in [("arcs", ""), ("elastica", "[load]\naxial_tension_n = 1e-12")] {
            let name = format!("{} feed, gap {} mm, {model}", c.feed, c.gap_mm);
            let d = parse(&design(c, load)).unwrap();
            let r = bmac::sim::run(&d.spec).unwrap();
            assert!(r.status.is_ok(), "{name}: {:?}", r.status);
            let t = r.actuation_time.expect("closes");
            assert!(rel(t, c.actuation) < 1e-6, "{name}: actuation {t} vs {}", c.actuation);
            let z = r.tip_travel_max * 1e3;
            assert!(rel(z, c.travel_max_mm) < 1e-6, "{name}: corner's largest travel {z} vs {}", c.travel_max_mm);
            let m = r.midplane_travel_max * 1e3;
            assert!(
                rel(m, c.midplane_max_mm) < 1e-6,
                "{name}: mid-plane's largest travel {m} vs {}",
                c.midplane_max_mm
            );
            // Observed on the mid-plane (the references computed before), it closes earlier.
            let mid = bmac::sim::ValveSpec { closing_point: ClosingPoint::MidPlane, ..d.spec.clone() };
            let r = bmac::sim::run(&mid).unwrap();
            let t = r.actuation_time.expect("closes");
            assert!(rel(t, c.midplane_actuation) < 1e-6, "{name}: mid-plane actuation {t} vs {}", c.midplane_actuation);
            assert!(rel(r.tip_travel_max * 1e3, c.midplane_max_mm) < 1e-6, "{name}: mid-plane travel");
        }
    }
}

#[test]
fn the_run_reports_the_midplane_travel_in_json_and_the_series() {
    let dir = tempfile::tempdir().unwrap();
    let series = dir.path().join("series.csv");
    let out = bmac()
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .args(["--format", "json", "--series"])
        .arg(&series)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let seed = reference().into_iter().find(|c| c.feed == "clamp" && c.gap_mm == 3.0).unwrap();
    let field = |k: &str| report[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    assert!(rel(field("tip_travel_max_mm"), seed.travel_max_mm) < 1e-6);
    assert!(rel(field("midplane_travel_max_mm"), seed.midplane_max_mm) < 1e-6);
    assert!(rel(field("laminate_thickness_mm"), 0.278) < 1e-12);
    assert!(rel(field("actuation_time_s"), seed.actuation) < 1e-6);
    // The series: `tip_travel_mm` is the facing corner's, `midplane_travel_mm` (appended after
    // the provenance columns) the mid-plane's, larger by h sin²(θ/2) ≥ 0.
    let text = std::fs::read_to_string(&series).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"midplane_travel_mm"));
    assert_eq!(&header[..7], bmac::output::csv::SERIES_HEADERS[..7].as_ref());
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (tip, mid) = (col("tip_travel_mm"), col("midplane_travel_mm"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|f| f.parse().unwrap_or(f64::NAN)).collect()).collect();
    assert!(rows.len() > 10);
    assert!(rows.iter().all(|r| r[mid] >= r[tip]), "the mid-plane is never behind its corner");
    let last = rows.last().unwrap();
    // At full wetting the tip has turned by κL: the corner lags by h sin²(κL/2).
    let lag = 0.278 * (0.5 * 43.162372001738504f64 * 0.02).sin().powi(2);
    assert!((last[mid] - last[tip] - lag).abs() < 1e-8, "lag {} vs {lag}", last[mid] - last[tip]);
}

#[test]
fn a_sweep_reports_the_midplane_travel_as_its_last_metric() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(common::design_path("seed-bmac.toml")).unwrap();
    std::fs::write(dir.path().join("seed.toml"), base).unwrap();
    let sweep = "schema_version = 1\nbase = \"seed.toml\"\nsampler = \"grid\"\n\n[[vary]]\nkey = \"valve.gap_mm\"\nvalues = [1.0, 3.0]\n\n[[objective]]\nmetric = \"actuation_time_s\"\nsense = \"min\"\n";
    std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
    let results = dir.path().join("r.csv");
    let out =
        bmac().current_dir(dir.path()).args(["sweep", "run", "sweep.toml", "--out"]).arg(&results).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&results).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let at = |n: &str| header.iter().position(|h| *h == n).unwrap_or_else(|| panic!("{n}"));
    assert_eq!(at("midplane_travel_max_mm") + 1, at("closes"), "the last metric, before the tail");
    assert_eq!(at("midplane_travel_max_mm"), at("tip_travel_max_p95_mm_ci95_hi") + 1);
    let seed = reference().into_iter().find(|c| c.feed == "clamp" && c.gap_mm == 3.0).unwrap();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let value = |n: &str| f[at(n)].parse::<f64>().unwrap();
        assert!(rel(value("midplane_travel_max_mm"), seed.midplane_max_mm) < 1e-6);
        assert!(rel(value("tip_travel_max_mm"), seed.travel_max_mm) < 1e-6);
        assert!((value("margin_mm") - (value("tip_travel_max_mm") - value("valve.gap_mm"))).abs() < 1e-12);
    }
}
