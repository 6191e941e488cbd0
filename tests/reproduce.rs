//! `bmac reproduce`: the seed paper's results beside bmac's (Table 3, Fig. 7, Figs. 10–13,
//! Table 1), as one JSON object, and the plots under `--out`.

use assert_cmd::Command;

fn reproduce(args: &[&str]) -> std::process::Output {
    Command::cargo_bin("bmac").unwrap().arg("reproduce").args(args).output().unwrap()
}

#[test]
fn reproduce_json_has_table3_fig7_trends_and_groups() {
    let out = reproduce(&["--format", "json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Table 3 with no fitted parameter: the brief's RMS of about 0.08 mm.
    let rms = r["table3"]["rms_mm"].as_f64().unwrap();
    let max = r["table3"]["max_error_mm"].as_f64().unwrap();
    assert!((rms - 0.078).abs() < 0.005 && max < 0.2 && max >= rms, "{rms} {max}");
    assert_eq!(r["table3"]["rows"].as_array().unwrap().len(), 20);
    assert!(r["table3"]["tip_clamp_fed_rms_mm"].as_f64().unwrap() > 1.0);
    let eps = r["table3"]["fitted_hygro_strain_max"].as_f64().unwrap();
    assert!((eps / 0.00802 - 1.0).abs() < 0.01, "{eps}");
    // Fig. 7: psi fitted to the HSMAC front is the Lucas-Washburn value within its accuracy.
    let psi = r["fig7"]["solver_fit_mm2_per_s"].as_f64().unwrap();
    assert!((psi / 8.344 - 1.0).abs() < 2e-4, "{psi}");
    assert!((r["fig7"]["full_wet_time_s"].as_f64().unwrap() - 47.94).abs() < 0.01);
    // Figs. 10-13: every trend the paper describes, with numbers.
    let trends = r["trends"].as_array().unwrap();
    assert_eq!(trends.len(), 4);
    for t in trends {
        assert_eq!(t["agrees"], true, "{}", t["figure"]);
        assert_eq!(t["tip_travel_mm"].as_array().unwrap().len(), 6);
    }
    assert!((trends[0]["tip_travel_mm"][5].as_f64().unwrap() - 8.11).abs() < 0.01);
    // Table 1: the bonded section is 4.0 times stiffer than the paper's Sum E_i I_i.
    let g = &r["table1"];
    let ratio = g["rigidity_ratio_bonded_over_sum"].as_f64().unwrap();
    assert!((ratio - 4.0).abs() < 0.01, "{ratio}");
    let zeta = |v: &str| g[v]["zeta"].as_f64().unwrap();
    assert!((zeta("sum_ei") / zeta("bonded") - ratio).abs() < 1e-9);
}

#[test]
fn reproduce_writes_plots_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("repro");
    let out = reproduce(&["--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for stem in ["table3", "fig7", "fig10", "fig11", "fig12", "fig13"] {
        assert!(out_dir.join(format!("{stem}.png")).exists(), "{stem}");
        assert!(out_dir.join(format!("{stem}.svg")).exists(), "{stem}");
    }
    assert!(out_dir.join("reproduce.json").exists());
    let again = reproduce(&["--out", out_dir.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(reproduce(&["--out", out_dir.to_str().unwrap(), "--force"]).status.success());
}
