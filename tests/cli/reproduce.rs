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
    // Table 3 with no value fitted (the feed side and point chosen): RMS about 0.08 mm.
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

/// Before the fix only `reproduce.json` was checked: an existing plot file made it solve
/// everything, then exit 1. Now each file it writes, left alone in the folder, is refused
/// before solving with exit 2, named, and nothing else is written.
#[test]
fn reproduce_checks_every_file_before_solving() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    assert!(reproduce(&["--out", full.to_str().unwrap()]).status.success());
    let mut written: Vec<String> =
        std::fs::read_dir(&full).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    written.sort();
    assert_eq!(written.len(), 13, "{written:?}");
    for name in &written {
        let one = dir.path().join(format!("only-{name}"));
        std::fs::create_dir(&one).unwrap();
        std::fs::write(one.join(name), "mine").unwrap();
        let out = reproduce(&["--out", one.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name.as_str()) && err.contains("--force"), "{name}: {err}");
        assert!(out.stdout.is_empty(), "{name}: nothing printed");
        assert_eq!(std::fs::read_dir(&one).unwrap().count(), 1, "{name}: nothing else written");
        assert_eq!(std::fs::read_to_string(one.join(name)).unwrap(), "mine");
    }
}

/// Issue 21: a name `--out` would write, held by a dangling link (which the atomic move would
/// refuse), is refused before solving with the exit code of every refused overwrite, 2, and
/// the link is left as it was.
#[cfg(unix)]
#[test]
fn reproduce_refuses_a_dangling_link_before_solving_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("links");
    std::fs::create_dir(&out_dir).unwrap();
    let link = out_dir.join("fig7.png");
    std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).unwrap();
    let out = reproduce(&["--out", out_dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("fig7.png") && err.contains("--force"), "{err}");
    assert!(out.stdout.is_empty(), "refused before solving: nothing printed");
    assert_eq!(std::fs::read_dir(&out_dir).unwrap().count(), 1, "nothing else written");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
}

/// Issue 19, item 6: the texts said "tip travel grows linearly with the strain" (Figs. 10 and
/// 12) where the travel is 8.110 mm at 1x against 8.611 mm in proportion to its 0.2x value.
/// Reference: the circular arc's tip `(1 - cos kL)/k`, with the wet curvature `k = 1/R` of
/// the report and `L` = 20 mm. A text may say "linear" only where the numbers are linear
/// (second differences below 1e-3 of the range); Figs. 10 and 12 give both numbers. Fig. 7 is
/// labelled a consistency check, and Table 3 says what was chosen to fit.
#[test]
fn reproduce_texts_claim_no_linearity_the_numbers_do_not_have() {
    let out = reproduce(&["--format", "json"]);
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let k = 1.0 / r["table3"]["wet_radius_mm"].as_f64().unwrap();
    let tip = |f: f64| (1.0 - (f * k * 20.0).cos()) / (f * k);
    for t in r["trends"].as_array().unwrap() {
        let words = format!("{} {}", t["model_trend"].as_str().unwrap(), t["note"].as_str().unwrap()).to_lowercase();
        let v: Vec<f64> = t["tip_travel_mm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let range = (v[5] - v[0]).abs().max(1e-300);
        let linear = v.windows(3).all(|w| (w[2] - 2.0 * w[1] + w[0]).abs() <= 1e-3 * range);
        assert!(linear || !words.contains("linear"), "{}: {words} for {v:?}", t["figure"]);
    }
    for i in [0, 2] {
        let t = &r["trends"][i];
        let v = t["tip_travel_mm"].as_array().unwrap();
        assert!((v[5].as_f64().unwrap() - tip(1.0)).abs() < 1e-9 && (v[1].as_f64().unwrap() - tip(0.2)).abs() < 1e-9);
        let words = format!("{} {}", t["model_trend"], t["note"]);
        let (at_1, prop) = (format!("{:.3} mm", tip(1.0)), format!("{:.3} mm", 5.0 * tip(0.2)));
        assert!(words.contains("less than in proportion") && words.contains(&at_1) && words.contains(&prop), "{words}");
        assert_eq!((at_1.as_str(), prop.as_str()), ("8.110 mm", "8.611 mm"));
    }
    assert!(r["fig7"]["check"].as_str().unwrap().starts_with("a consistency check, not a comparison with data"));
    assert!(r["table3"]["chosen_to_fit"].as_str().unwrap().contains("chosen because they fit"));
    let text = String::from_utf8_lossy(&reproduce(&[]).stdout).into_owned();
    assert!(!text.contains("no fitted parameter") && !text.contains("linearly"), "{text}");
    assert!(text.contains("Fig. 7: wetted length vs time, a consistency check"), "{text}");
}
