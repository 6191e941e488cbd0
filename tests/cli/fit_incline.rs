//! Issue 19, item 2(d): `bmac fit wetting --incline-deg` fits the permeability (hence `P_c`)
//! together with `ψ` from fronts measured on an inclined or vertical strip. The synthetic
//! fronts come from the front's own ODE solved here, `dl/dt = ψ/(2l) − b`,
//! `b = kρg sin α/(μφ)`, as the times `t(l) = ∫₀ˡ 2λ/(ψ − 2bλ) dλ` (composite Simpson) at which
//! the front passes marks `l` on the strip; the fit uses bmac's closed form of the same front.

use crate::common::{self, bmac};

use bmac::calibrate::wetting::{fit_inclined_wetting, Incline};
use bmac::design::Catalog;
use bmac::flow::WashburnPath;
use common::{parse, rel, seed_with};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const PSI: f64 = 8.344; // mm²/s, the seed's paper (Whatman 41, water)
const K: f64 = 2e-12; // m²
const WATER: (f64, f64) = (998.2, 1.002e-3);
const PHI: f64 = 0.75;
const G: f64 = 9.80665;

fn incline(deg: f64) -> Incline {
    Incline { angle: deg.to_radians(), density: WATER.0, viscosity: WATER.1, porosity: PHI }
}

/// `t(l) = ∫₀ˡ 2λ/(ψ − 2bλ) dλ`, s, for `ψ` in mm²/s and `l` in m (Simpson, 4000 intervals:
/// the integrand is smooth below the rise height; error below 1e-12 of `t`).
fn time_at(psi_mm2_s: f64, k: f64, deg: f64, l: f64) -> f64 {
    let (psi, b) = (psi_mm2_s * 1e-6, k * WATER.0 * G * deg.to_radians().sin() / (WATER.1 * PHI));
    let f = |x: f64| 2.0 * x / (psi - 2.0 * b * x);
    let n = 4000;
    let h = l / n as f64;
    let inner: f64 = (1..n).map(|i| f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 }).sum();
    h / 3.0 * (f(0.0) + inner + f(l))
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut StdRng) -> f64 {
    let (u, v): (f64, f64) = (rng.random(), rng.random());
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Fronts read at marks 4, 8, ..., 80 mm up a strip at `deg`, with a reading error of `sigma`
/// mm on each: (times s, fronts mm).
fn marks(deg: f64, seed: u64, sigma: f64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let fronts: Vec<f64> = (1..=20).map(|i| 4.0 * i as f64).collect();
    let times = fronts.iter().map(|l| time_at(PSI, K, deg, l * 1e-3)).collect();
    (times, fronts.iter().map(|l| l + sigma * normal(&mut rng)).collect())
}

#[test]
fn a_climbing_front_longer_than_its_rise_height_follows_the_closed_form() {
    // The front stalls 6.4 mm up a vertical 20 mm strip of k = 5e-11 m² (P_c = 62.7 Pa).
    // Before, the front's position below the stall was the stall itself at every time (6.406
    // mm against 0.5 mm at 0.032 s): the root's bracket ended where the time is infinite.
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 5e-11")
        .replace("gravity = \"none\"", "gravity = \"none\"\npath_incline_deg = 90.0");
    let spec = parse(&text).unwrap().spec;
    let front = WashburnPath::new(&spec.path, 0.0);
    let rise = spec.path.segments[0].medium.capillary_pressure / (WATER.0 * G);
    assert!(front.stalls() && rel(front.reach(), rise) < 1e-12);
    for l in [0.5e-3, 2e-3, 4e-3, 6e-3, 6.3e-3] {
        let t = time_at(PSI, 5e-11, 90.0, l);
        let got = front.position_at(t);
        println!("l = {:.2} mm at {t:.6e} s: bmac {:.9} mm", l * 1e3, got * 1e3);
        assert!(rel(got, l) < 1e-9, "{got} vs {l}");
    }
}

#[test]
fn fronts_on_a_vertical_strip_give_psi_and_k_with_their_intervals() {
    // Exact fronts: both recovered to the quadrature's accuracy.
    let (t, l) = marks(90.0, 0, 0.0);
    let f = fit_inclined_wetting(&t, &l, &incline(90.0), 1e-12).unwrap();
    println!("exact: psi {:.9}, k {:.9e}, corr {:.3}", f.washburn_mm2_per_s.0, f.permeability_m2.0, f.correlation);
    assert!(rel(f.washburn_mm2_per_s.0, PSI) < 1e-7 && rel(f.permeability_m2.0, K) < 1e-6, "{f:?}");
    // P_c = ψφμ/(2k) = 1567.6 Pa (tools/reference/statics.json, case 1).
    assert!(rel(f.capillary_pressure_pa.0, 1567.6290000000001) < 1e-6);
    // A reading error of 0.1 mm: within the intervals, and close.
    let (t, l) = marks(90.0, 1, 0.1);
    let f = fit_inclined_wetting(&t, &l, &incline(90.0), 1e-12).unwrap();
    let ((psi, cp), (k, ck), (pc, cc)) = (f.washburn_mm2_per_s, f.permeability_m2, f.capillary_pressure_pa);
    println!("0.1 mm: psi {psi:.4} {cp:?}, k {k:.4e} {ck:?}, P_c {pc:.1} {cc:?}, correlation {:.3}", f.correlation);
    assert!(cp.0 < PSI && PSI < cp.1 && ck.0 < K && K < ck.1 && cc.0 < 1567.629 && 1567.629 < cc.1);
    assert!(rel(psi, PSI) < 0.01 && rel(k, K) < 0.05, "{psi} {k}");
    // ψ and k are correlated (both speed the early front): measured 0.968.
    assert!(f.correlation > 0.9 && f.correlation < 0.99, "{}", f.correlation);
}

#[test]
fn the_joint_intervals_cover_psi_and_k_about_95_percent_of_the_time() {
    let (mut psi_in, mut k_in) = (0, 0);
    for s in 0..200u64 {
        let (t, l) = marks(90.0, 100 + s, 0.1);
        let f = fit_inclined_wetting(&t, &l, &incline(90.0), 1e-12).unwrap();
        psi_in += usize::from(f.washburn_mm2_per_s.1 .0 <= PSI && PSI <= f.washburn_mm2_per_s.1 .1);
        k_in += usize::from(f.permeability_m2.1 .0 <= K && K <= f.permeability_m2.1 .1);
    }
    println!("vertical strip, 0.1 mm reading error: psi covered {psi_in}/200, k {k_in}/200");
    assert!((180..=198).contains(&psi_in) && (180..=198).contains(&k_in), "{psi_in} {k_in}");
}

#[test]
fn a_30_degree_strip_gives_k_less_sharply_and_a_level_one_not_at_all() {
    // At 30° the 80 mm front is at a quarter of its 320 mm rise height: k to about 5 %.
    let (t, l) = marks(30.0, 2, 0.1);
    let f = fit_inclined_wetting(&t, &l, &incline(30.0), 1e-12).unwrap();
    let (k, ck) = f.permeability_m2;
    println!(
        "30 deg: k {k:.4e} {ck:?} (half-width {:.1} %), correlation {:.3}",
        50.0 * (ck.1 - ck.0) / k,
        f.correlation
    );
    assert!(ck.0 < K && K < ck.1 && rel(k, K) < 0.15, "{k} {ck:?}");
    let (t, l) = marks(0.0, 2, 0.1);
    let f = fit_inclined_wetting(&t, &l, &incline(0.0), 1e-12).unwrap();
    assert!(!f.fit.identifiable[1] && f.permeability_m2.0 == 1e-12 && f.fit.identifiable[0]);
}

#[test]
fn cli_fit_wetting_with_an_incline_reports_psi_k_pc_and_their_correlation() {
    let dir = tempfile::tempdir().unwrap();
    let (t, l) = marks(90.0, 3, 0.05);
    let mut text = String::from("time_s,front_mm\n");
    for (t, l) in t.iter().zip(&l) {
        text.push_str(&format!("{t},{l}\n"));
    }
    let data = dir.path().join("vertical.csv");
    std::fs::write(&data, text).unwrap();
    let catalog = dir.path().join("c.toml");
    let out = bmac()
        .args(["fit", "wetting"])
        .arg(&data)
        .args(["--incline-deg", "90", "--format", "json", "--name", "vertical", "--write-catalog"])
        .arg(&catalog)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    println!("{}", serde_json::to_string_pretty(&json).unwrap());
    let k = json["permeability_m2"].as_f64().unwrap();
    let ci = json["permeability_ci95"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() < K && K < ci[1].as_f64().unwrap() && rel(k, K) < 0.05);
    assert!(json["capillary_pressure_pa"].as_f64().is_some() && json["incline_deg"].as_f64() == Some(90.0));
    let corr = json["correlation_psi_k"].as_f64().unwrap();
    assert_eq!(json["statistics"]["correlation"][0][1].as_f64(), Some(corr));
    assert_eq!(json["parameters"][1]["name"], "permeability_m2");
    assert_eq!(json["warnings"].as_array().map(Vec::len), Some(0), "{}", json["warnings"]);
    // The catalog entry holds both, measured.
    let loaded = Catalog::with_user_file(&catalog).unwrap();
    let p = &loaded.paper["vertical"];
    assert!(rel(p.permeability_m2.value, k) < 1e-12 && p.permeability_m2.quality.as_str() == "measured");
    // The text names the permeability and the correlation; a level strip warns that k is held;
    // an incline out of range is a usage error.
    let text = bmac().args(["fit", "wetting"]).arg(&data).args(["--incline-deg", "90"]).output().unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("permeability_m2 = ") && text.contains("correlation with psi"), "{text}");
    let level = bmac().args(["fit", "wetting"]).arg(&data).args(["--incline-deg", "0"]).output().unwrap();
    assert!(String::from_utf8_lossy(&level.stdout).contains("permeability_m2 cannot be fitted"));
    let bad = bmac().args(["fit", "wetting"]).arg(&data).args(["--incline-deg", "95"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--incline-deg must lie in [-90, 90]"));
}
