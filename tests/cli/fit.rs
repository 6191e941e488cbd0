//! Calibration (`bmac fit`, `src/calibrate`): synthetic data from known parameters with seeded
//! noise are recovered within the 95 % interval, and over 200 noise draws that interval covers
//! the truth between 90 % and 99 % of the time; seed Table 3 gives ε_max = 0.00802; the CLI
//! names bad rows, writes a catalog entry that `--catalog` accepts, and detects the sign.

use crate::common::{self, bmac};

use bmac::calibrate::data::seed_table3;
use bmac::calibrate::deflection::{fit_deflection, orient, Abscissa, DeflectionModel, Parameter, Point, Sign};
use bmac::calibrate::least_squares::Unidentified;
use bmac::calibrate::wetting::{fit_wetting, front_mm};
use bmac::design::Catalog;
use common::{design_path, rel, shipped};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut StdRng) -> f64 {
    let (u, v): (f64, f64) = (rng.random(), rng.random());
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

const PSI: f64 = 8.344;

fn wetting_data(seed: u64, sigma: f64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let times: Vec<f64> = (1..=20).map(|k| 2.0 * k as f64).collect();
    let fronts = times.iter().map(|&t| front_mm(PSI, t) + sigma * normal(&mut rng)).collect();
    (times, fronts)
}

#[test]
fn wetting_fit_recovers_psi_within_its_interval() {
    let (t, l) = wetting_data(1, 0.1);
    let f = fit_wetting(&t, &l).unwrap();
    assert!(f.ci95.0 < PSI && PSI < f.ci95.1, "{:?}", f.ci95);
    assert!(rel(f.washburn_mm2_per_s, PSI) < 0.01, "{}", f.washburn_mm2_per_s);
    // Exact data: the fit is exact.
    let exact: Vec<f64> = t.iter().map(|&t| front_mm(PSI, t)).collect();
    assert!(rel(fit_wetting(&t, &exact).unwrap().washburn_mm2_per_s, PSI) < 1e-9);
}

#[test]
fn wetting_interval_covers_the_truth_about_95_percent_of_the_time() {
    let covered = (0..200u64)
        .filter(|&s| {
            let (t, l) = wetting_data(1000 + s, 0.1);
            let f = fit_wetting(&t, &l).unwrap();
            f.ci95.0 <= PSI && PSI <= f.ci95.1
        })
        .count();
    println!("wetting: {covered}/200 intervals cover psi");
    assert!((180..=198).contains(&covered), "{covered}/200");
}

const EPS: f64 = 0.0075;

fn deflection_data(model: &DeflectionModel, seed: u64, sigma: f64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let lengths: Vec<f64> = (0..20).map(|k| 1e-3 * (1.0 + 0.9 * k as f64)).collect();
    let truth = model.travel_mm(&[EPS], &lengths).unwrap();
    (lengths, truth.iter().map(|d| d + sigma * normal(&mut rng)).collect())
}

#[test]
fn deflection_fit_recovers_the_strain_and_its_interval_covers_it() {
    let design = shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    for point in [Point::Front, Point::Tip] {
        let model =
            DeflectionModel { design: &design, catalog: &catalog, point, parameters: vec![Parameter::HygroStrainMax] };
        let (l, d) = deflection_data(&model, 7, 0.05);
        let f = fit_deflection(&model, &Abscissa::WettedLength(l), &d).unwrap();
        let (lo, hi) = f.fit.ci95[0];
        assert!(
            lo < EPS && EPS < hi && rel(f.fit.values[0], EPS) < 0.02,
            "{point:?}: {} in [{lo}, {hi}]",
            f.fit.values[0]
        );
        let covered = (0..200u64)
            .filter(|&s| {
                let (l, d) = deflection_data(&model, 5000 + s, 0.05);
                let (lo, hi) = fit_deflection(&model, &Abscissa::WettedLength(l), &d).unwrap().fit.ci95[0];
                lo <= EPS && EPS <= hi
            })
            .count();
        println!("deflection, {point:?} point: {covered}/200 intervals cover eps_max");
        assert!((180..=198).contains(&covered), "{point:?}: {covered}/200");
    }
}

#[test]
fn deflection_against_time_uses_the_designs_front() {
    let design = shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let model = DeflectionModel {
        design: &design,
        catalog: &catalog,
        point: Point::Tip,
        parameters: vec![Parameter::HygroStrainMax],
    };
    let times: Vec<f64> = (1..=15).map(|k| 0.2 * k as f64).collect();
    let lengths = model.wetted_lengths(&Abscissa::Time(times.clone()));
    assert!(rel(lengths[4], (PSI * 1e-6 * 1.0f64).sqrt()) < 1e-9);
    let truth = model.travel_mm(&[EPS], &lengths).unwrap();
    let f = fit_deflection(&model, &Abscissa::Time(times), &truth).unwrap();
    assert!(rel(f.fit.values[0], EPS) < 1e-6, "{}", f.fit.values[0]);
}

#[test]
fn seed_table3_gives_the_independent_strain() {
    let design = shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let model = DeflectionModel {
        design: &design,
        catalog: &catalog,
        point: Point::Front,
        parameters: vec![Parameter::HygroStrainMax],
    };
    let lengths: Vec<f64> = seed_table3().iter().map(|(l, _)| l * 1e-3).collect();
    let mut d: Vec<f64> = seed_table3().iter().map(|(_, w)| *w).collect();
    let (negated, warning) = orient(&mut d, Sign::Negative);
    assert!(negated && warning.is_none());
    let f = fit_deflection(&model, &Abscissa::WettedLength(lengths), &d).unwrap();
    println!("seed Table 3: eps_max = {:.6e}, ci95 {:?}", f.fit.values[0], f.fit.ci95[0]);
    assert!(rel(f.fit.values[0], 0.00802) < 0.01, "{}", f.fit.values[0]);
}

#[test]
fn the_exponent_is_not_identifiable_and_the_wet_modulus_only_with_the_strain() {
    let design = shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let parameters = vec![Parameter::HygroStrainMax, Parameter::Exponent, Parameter::ModulusWet];
    let model = DeflectionModel { design: &design, catalog: &catalog, point: Point::Front, parameters };
    let lengths: Vec<f64> = seed_table3().iter().map(|(l, _)| l * 1e-3).collect();
    let d: Vec<f64> = seed_table3().iter().map(|(_, w)| -w).collect();
    let f = fit_deflection(&model, &Abscissa::WettedLength(lengths), &d).unwrap().fit;
    // Table 3's deflections determine the strain and the wet modulus only together: before,
    // both were reported identifiable with intervals of thousands of times their values. Now
    // the modulus is held at its design value with the reason, and the strain keeps a finite
    // interval.
    assert_eq!(f.identifiable, vec![true, false, false]);
    assert_eq!(f.values[1], 1.0);
    assert_eq!(f.unidentified[1], Some(Unidentified::Ignored));
    match &f.unidentified[2] {
        Some(Unidentified::Together { partner: Some(0), correlation, condition }) => {
            assert!(correlation.abs() > 0.95 || *condition > 1e6, "{correlation} {condition}")
        }
        other => panic!("{other:?}"),
    }
    let (lo, hi) = f.ci95[0];
    assert!(lo.is_finite() && hi.is_finite() && hi - lo < f.values[0], "{lo} {hi}");
    assert!(f.ci95[2].0.is_nan());
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn table3_csv() -> String {
    let mut s = String::from("wetted_length_mm,deflection_mm\n");
    for &(l, w) in seed_table3() {
        s.push_str(&format!("{l},{w}\n"));
    }
    s
}

#[test]
fn cli_fit_deflection_detects_the_sign_and_writes_a_catalog_entry_that_loads() {
    let dir = tempfile::tempdir().unwrap();
    let data = write(dir.path(), "t3.csv", &table3_csv());
    let catalog = dir.path().join("fitted.toml");
    let out = bmac()
        .args(["fit", "deflection"])
        .arg(&data)
        .arg("--design")
        .arg(design_path("seed-bmac.toml"))
        .args(["--point", "front", "--format", "json", "--name", "w41-fitted", "--write-catalog"])
        .arg(&catalog)
        .arg("--plot")
        .arg(dir.path().join("plots"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let eps = json["hygro_strain_max"].as_f64().unwrap();
    assert!(rel(eps, 0.00802) < 0.01, "{eps}");
    let ci = json["ci95"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() < eps && eps < ci[1].as_f64().unwrap());
    assert_eq!(json["negated"], true);
    assert!(json["warnings"][0].as_str().unwrap().contains("<= 0"), "{}", json["warnings"]);
    assert_eq!(json["statistics"]["correlation"][0][0].as_f64().unwrap(), 1.0);
    for f in ["fit-deflection.png", "fit-deflection.svg", "fit-deflection-residuals.png"] {
        assert!(dir.path().join("plots").join(f).exists(), "{f}");
    }
    // The entry loads, and a design using it runs with the fitted strain.
    let design = write(
        dir.path(),
        "d.toml",
        &std::fs::read_to_string(design_path("seed-bmac.toml")).unwrap().replace("\"whatman-41\"", "\"w41-fitted\""),
    );
    let check =
        bmac().arg("--catalog").arg(&catalog).arg("check").arg(&design).args(["--format", "json"]).output().unwrap();
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    let values: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    let strain = values["values"].as_array().unwrap().iter().find(|v| v["key"] == "paper.hygro_strain_max").unwrap();
    assert!(rel(strain["value"].as_f64().unwrap(), eps) < 1e-12);
    assert_eq!(strain["origin"]["quality"], "measured");
    // The file is not overwritten without --force.
    bmac()
        .args(["fit", "deflection"])
        .arg(&data)
        .arg("--design")
        .arg(design_path("seed-bmac.toml"))
        .args(["--point", "front", "--name", "x", "--write-catalog"])
        .arg(&catalog)
        .assert()
        .code(2);
}

#[test]
fn cli_fit_wetting_prints_psi_and_its_interval() {
    let dir = tempfile::tempdir().unwrap();
    let (t, l) = wetting_data(3, 0.05);
    let mut text = String::from("time_s,front_mm\n");
    for (t, l) in t.iter().zip(&l) {
        text.push_str(&format!("{t},{l}\n"));
    }
    let data = write(dir.path(), "w.csv", &text);
    let catalog = dir.path().join("c.toml");
    let out = bmac()
        .args(["fit", "wetting"])
        .arg(&data)
        .args(["--format", "json", "--name", "my-paper", "--write-catalog"])
        .arg(&catalog)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let psi = json["washburn_mm2_per_s"].as_f64().unwrap();
    let ci = json["ci95"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() < PSI && PSI < ci[1].as_f64().unwrap(), "{psi} {ci:?}");
    let loaded = Catalog::with_user_file(&catalog).unwrap();
    assert!(rel(loaded.paper["my-paper"].washburn_mm2_per_s.value, psi) < 1e-12);
}

#[test]
fn cli_fit_rejects_bad_and_short_data_naming_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(dir.path(), "bad.csv", "time_s,front_mm\n1,2.9\n2,abc\n3,5\n");
    let out = bmac().args(["fit", "wetting"]).arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("row 2 (line 3)") && err.contains("`abc` is not a number"), "{err}");
    assert!(out.stdout.is_empty());
    let short = write(dir.path(), "short.csv", "time_s,front_mm\n1,2.9\n2,4.1\n");
    let out = bmac().args(["fit", "wetting"]).arg(&short).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("2 data row(s), but at least 3"));
    let long = write(dir.path(), "long.csv", "wetted_length_mm,deflection_mm\n1,0.1\n25,2\n3,0.5\n");
    let out = bmac()
        .args(["fit", "deflection"])
        .arg(&long)
        .arg("--design")
        .arg(design_path("seed-bmac.toml"))
        .args(["--point", "tip"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("row 2 (line 3)") && err.contains("must not exceed the strip's 20 mm"), "{err}");
    let missing = write(dir.path(), "m.csv", "length,deflection_mm\n1,0.1\n2,2\n3,0.5\n");
    let out = bmac()
        .args(["fit", "deflection"])
        .arg(&missing)
        .arg("--design")
        .arg(design_path("seed-bmac.toml"))
        .args(["--point", "tip"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`wetted_length_mm` or `time_s`"));
}

/// Synthetic deflections of the seed strip at `lengths` (m) for the strain 0.008 and the wet
/// modulus 20 MPa, with a reading error of `sigma` mm.
fn deflection_replicate(model: &DeflectionModel, lengths: &[f64], seed: u64, sigma: f64) -> Vec<f64> {
    let truth = model.travel_mm(&[0.008, 20.0], lengths).unwrap();
    let mut rng = StdRng::seed_from_u64(seed);
    truth.iter().map(|d| d + sigma * normal(&mut rng)).collect()
}

#[test]
fn the_joint_wet_modulus_fit_never_returns_a_meaningless_interval() {
    let design = shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let parameters = vec![Parameter::HygroStrainMax, Parameter::ModulusWet];
    let model = DeflectionModel { design: &design, catalog: &catalog, point: Point::Front, parameters };
    // Table 3's wetted lengths: the two are not separable (issue 19: 60 replicates gave 18
    // null intervals, 7 without a warning, and intervals like eps +- 7 800, all "identifiable").
    let table3: Vec<f64> = seed_table3().iter().map(|(l, _)| l * 1e-3).collect();
    let mut held = 0;
    for seed in 0..60 {
        let d = deflection_replicate(&model, &table3, seed, 0.05);
        let f = fit_deflection(&model, &Abscissa::WettedLength(table3.clone()), &d).unwrap().fit;
        for i in 0..2 {
            if f.identifiable[i] {
                let (lo, hi) = f.ci95[i];
                assert!(
                    lo.is_finite() && hi.is_finite(),
                    "replicate {seed}: a null interval on an identifiable parameter"
                );
                assert!(hi - lo < 2.0 * f.values[i], "replicate {seed}: interval [{lo}, {hi}] for {}", f.values[i]);
            } else {
                assert!(f.unidentified[i].is_some(), "replicate {seed}: held without a reason");
                held += 1;
            }
        }
    }
    println!("table 3 lengths: {held} of 120 parameters held");
    assert_eq!(held, 60, "the wet modulus is held in every replicate");
    // Unloaded, the shape depends on the two only through the stress-free curvature, so no
    // choice of wetted lengths separates them (measured: 0 of 200 replicates over 1-20 mm);
    // under the strip's weight the rigidity enters too (docs/model.md, "Calibration").
}

#[test]
#[ignore = "slow tier: 200 joint fits of a loaded strip, about 30 s; .ci/run runs it"]
fn under_its_weight_the_joint_wet_modulus_fit_covers_both_parameters() {
    // Tape face down, the strip's weight bends it by q/EI, so the deflections tell the wet
    // rigidity apart from the stress-free curvature (docs/model.md, "Calibration"). A 40 mm
    // seed strip (the sag grows as L⁴; on the 20 mm one only 145 of 200 replicates identify
    // both at this error); synthetic front-point deflections at 20 wetted lengths over 2-40 mm
    // with a 0.01 mm reading error, from ε_max = 0.008 and E_wet = 20 MPa: over 200 noise draws
    // both must be identifiable, and each 95 % interval must cover its truth between 90 % and
    // 99 % of the time (a binomial 95 % range about 0.95 is 0.92-0.98). Measured: 200 of 200,
    // 96.0 % and 95.5 %, correlation 0.993.
    let text = common::seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")
        .replace("length_mm = 20.0", "length_mm = 40.0");
    let design = common::parse(&text).unwrap();
    let catalog = Catalog::builtin();
    let parameters = vec![Parameter::HygroStrainMax, Parameter::ModulusWet];
    let model = DeflectionModel { design: &design, catalog: &catalog, point: Point::Front, parameters };
    let lengths: Vec<f64> = (1..=20).map(|k| k as f64 * 2e-3).collect();
    let truth = [0.008, 20.0];
    let (mut covered, mut identified, mut correlation) = ([0usize; 2], 0usize, 0.0f64);
    let replicates = 200u64;
    for seed in 0..replicates {
        let d = deflection_replicate(&model, &lengths, 1000 + seed, 0.01);
        let f = fit_deflection(&model, &Abscissa::WettedLength(lengths.clone()), &d).unwrap().fit;
        if f.identifiable == [true, true] {
            identified += 1;
        }
        for (i, c) in covered.iter_mut().enumerate() {
            let (lo, hi) = f.ci95[i];
            *c += usize::from(lo <= truth[i] && truth[i] <= hi);
        }
        correlation += f.correlation[0][1] / replicates as f64;
    }
    let rate = covered.map(|c| c as f64 / replicates as f64);
    println!("identifiable in {identified} of {replicates}; coverage {rate:?}; mean correlation {correlation:.3}");
    assert_eq!(identified as u64, replicates, "both parameters are identifiable under the weight");
    for r in rate {
        assert!((0.90..=0.99).contains(&r), "coverage {r}");
    }
}
