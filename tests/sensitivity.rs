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

mod common;

use bmac::design::apply::{KeyValue, KeyedDesign};
use bmac::design::Catalog;
use bmac::robust::sensitivity::{self, Factor};
use bmac::sweep::sample::map_range;

fn bmac() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("bmac").unwrap()
}

fn seed_factors() -> Vec<Factor> {
    let (sweep, _) = bmac::sweep::load(&common::design_path("sensitivity-seed.toml")).unwrap();
    sensitivity::factors(&sweep)
}

#[test]
fn wicking_indices_of_the_clamp_fed_seed_match_the_product_form() {
    let design = common::shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let factors = seed_factors();
    assert_eq!(factors[0].key, "paper.washburn_mm2_per_s");
    let s = sensitivity::run(&keyed, &factors, 2048, 0).unwrap();
    let row = |out: &str, key: &str| s.rows.iter().find(|r| r.output == out && r.parameter == key).unwrap().estimate;
    // Y = t ψ over the other factors.
    let psi0 = 8.344;
    let (mut m1, mut m2) = (0.0, 0.0);
    let n = 4096;
    for j in 0..n {
        let mut inputs = design.inputs.clone();
        keyed.apply(&mut inputs, "paper.washburn_mm2_per_s", KeyValue::Number(psi0)).unwrap();
        for (d, f) in factors.iter().enumerate().skip(1) {
            let u = f64::from(sobol_burley::sample(j, d as u32, 99)) + 0.5f64.powi(24);
            keyed.apply(&mut inputs, &f.key, KeyValue::Number(map_range(f.lo, f.hi, f.scale, u))).unwrap();
        }
        let y = bmac::sim::run(&inputs.spec()).unwrap().actuation_time.unwrap() * psi0;
        m1 += y / n as f64;
        m2 += y * y / n as f64;
    }
    let (a, b) = (factors[0].lo, factors[0].hi);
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

#[test]
fn psi_dominates_when_it_varies_more_than_twice_the_strain() {
    let design = common::shipped("seed-bmac.toml");
    let catalog = Catalog::builtin();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let mut factors = seed_factors();
    factors[1].lo = 0.0078; // strain known to +-2.5 %, psi +-10 %
    factors[1].hi = 0.0082;
    let s = sensitivity::run(&keyed, &factors, 1024, 0).unwrap();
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
