//! The command line (issue 2): bad inputs exit 2 with a located message and write nothing;
//! good runs print the contract fields.

use crate::common::{self, bmac};

use predicates::prelude::*;
use std::path::Path;

/// Write `text` as a design in `dir` and run `bmac run` on it with a series file requested.
/// Asserts exit code 2, a message naming `line` and `key`, no panic, and no output file.
fn assert_bad(dir: &Path, text: &str, line: usize, key: &str) {
    let design = dir.join("bad.toml");
    std::fs::write(&design, text).unwrap();
    let series = dir.join("series.csv");
    let out = bmac().arg("run").arg(&design).arg("--series").arg(&series).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(out.stdout.is_empty(), "stdout must be empty: {}", String::from_utf8_lossy(&out.stdout));
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains(&format!("bad.toml:{line}:")), "no line {line} in: {stderr}");
    assert!(stderr.contains(key), "no key `{key}` in: {stderr}");
    assert!(!series.exists(), "a failed run wrote {}", series.display());
}

#[test]
fn missing_file() {
    bmac()
        .args(["run", "no/such/design.toml"])
        .assert()
        .code(2)
        .stdout("")
        .stderr(predicate::str::contains("no/such/design.toml").and(predicate::str::contains("panicked").not()));
}

#[test]
fn toml_syntax_error() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("[strip]", "[strip");
    assert_bad(dir.path(), &text, 7, "unclosed table");
}

#[test]
fn unknown_key_suggests_the_nearest() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("length_mm = 20.0", "lenght_mm = 20.0");
    assert_bad(dir.path(), &text, 8, "strip.lenght_mm");
    let out = bmac().arg("run").arg(dir.path().join("bad.toml")).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `length_mm`?"));
}

#[test]
fn misspelt_catalog_name_suggests_the_nearest() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("\"scotch-magic-810\"", "\"scotch-magik-810\"");
    assert_bad(dir.path(), &text, 15, "tape.kind");
    let out = bmac().arg("run").arg(dir.path().join("bad.toml")).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `scotch-magic-810`?"));
}

#[test]
fn negative_length() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("length_mm = 20.0", "length_mm = -20.0");
    assert_bad(dir.path(), &text, 8, "strip.length_mm");
    let out = bmac().arg("run").arg(dir.path().join("bad.toml")).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("must be positive and finite, but is -20"));
}

#[test]
fn nan_value() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("width_mm = 4.0", "width_mm = nan");
    assert_bad(dir.path(), &text, 9, "strip.width_mm");
    let out = bmac().arg("run").arg(dir.path().join("bad.toml")).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("but is NaN"));
}

#[test]
fn wet_modulus_above_dry() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\nmodulus_wet_mpa = 400.0");
    assert_bad(dir.path(), &text, 13, "paper.modulus_wet_mpa");
}

#[test]
fn zero_gap() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("gap_mm = 3.0", "gap_mm = 0.0");
    assert_bad(dir.path(), &text, 24, "valve.gap_mm");
}

#[test]
fn porosity_out_of_range_and_bad_enum() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\nporosity = 1.2");
    assert_bad(dir.path(), &text, 13, "paper.porosity");
    let text = common::seed_with("side = \"clamp\"", "side = \"clmap\"");
    assert_bad(dir.path(), &text, 21, "feed.side");
}

#[test]
fn run_prints_the_contract_json() {
    let out = bmac().args(["run", "--format", "json"]).arg(common::design_path("seed-bmac.toml")).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "schema",
        "name",
        "closes",
        "actuation_time_s",
        "gap_mm",
        "tip_travel_max_mm",
        "full_wet_time_s",
        "curvature_wet_per_m",
        "fidelity",
        "flow_model",
        "beam_model",
        "status",
        "wall_time_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["schema"], "bmac.run/1");
    assert_eq!(v["status"], "ok");
    assert_eq!(v["fidelity"], "reduced");
    assert_eq!(v["flow_model"], "washburn-exact");
    assert_eq!(v["beam_model"], "arc-exact");
    assert!((v["actuation_time_s"].as_f64().unwrap() - 1.79).abs() < 0.009);
}

#[test]
fn never_closing_run_exits_zero_with_null_time() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("wide.toml");
    std::fs::write(&design, common::seed_with("gap_mm = 3.0", "gap_mm = 12.0")).unwrap();
    let out = bmac().args(["run", "--format", "json"]).arg(&design).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["closes"], false);
    assert!(v["actuation_time_s"].is_null());
    bmac()
        .arg("run")
        .arg(&design)
        .assert()
        .code(0)
        .stdout(predicate::str::contains("never closes (max travel 8.061 mm < gap 12.000 mm)"));
}

#[test]
fn series_csv_has_units_and_is_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let series = dir.path().join("s.csv");
    let seed = common::design_path("seed-bmac.toml");
    bmac().arg("run").arg(&seed).arg("--series").arg(&series).arg("--series-samples").arg("300").assert().code(0);
    let text = std::fs::read_to_string(&series).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,front_position_mm,wetted_length_mm,tip_travel_mm,front_point_travel_mm,design_hash,bmac_version,midplane_travel_mm"
    );
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').take(5).map(|x| x.parse().unwrap()).collect()).collect();
    // 301 evenly spaced rows, and 40 packed around the actuation at 1.789 s (one on a whole
    // second: 1.789 · 2 = 3.578 is not, so all 40 are new).
    assert_eq!(rows.len(), 341);
    // Row at t = 1 s (t_end 300 s, 300 intervals): front at √(8.344 · 1) mm.
    let at_1 = rows.iter().find(|r| (r[0] - 1.0).abs() < 1e-12).expect("a row at 1 s");
    assert!((at_1[1] - 8.344f64.sqrt()).abs() < 1e-6);
    // A second run refuses to overwrite, and leaves the file as it was.
    bmac()
        .arg("run")
        .arg(&seed)
        .arg("--series")
        .arg(&series)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--force"));
    assert_eq!(std::fs::read_to_string(&series).unwrap(), text);
    bmac().arg("run").arg(&seed).arg("--series").arg(&series).arg("--force").assert().code(0);
}

#[test]
fn check_prints_resolved_values_with_origins() {
    bmac().arg("check").arg(common::design_path("seed-bmac.toml")).assert().code(0).stdout(
        predicate::str::contains("paper.washburn_mm2_per_s")
            .and(predicate::str::contains("catalog whatman-41 (measured")),
    );
    let out = bmac().args(["check", "--format", "json"]).arg(common::design_path("seed-bmac.toml")).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let values = v["values"].as_array().unwrap();
    let thick = values.iter().find(|x| x["key"] == "paper.thickness_um").unwrap();
    assert_eq!(thick["value"], 220.0);
    assert_eq!(thick["origin"]["kind"], "catalog");
}

#[test]
fn init_writes_a_runnable_template_and_never_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    for template in ["basic", "delay-channel"] {
        let path = dir.path().join(format!("{template}.toml"));
        bmac().args(["init", "--template", template]).arg(&path).assert().code(0);
        bmac().arg("run").arg(&path).assert().code(0).stdout(predicate::str::contains("status            ok"));
        bmac().args(["init", "--template", template]).arg(&path).assert().code(2);
        bmac().args(["init", "--force", "--template", template]).arg(&path).assert().code(0);
    }
    bmac()
        .args(["init", "--template", "basik"])
        .arg(dir.path().join("x.toml"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("did you mean `basic`?"));
}

#[test]
fn materials_lists_the_catalog_and_user_entries() {
    let out = bmac().args(["materials", "--format", "json"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["paper"]["whatman-41"]["washburn_mm2_per_s"]["value"], 8.344);
    assert_eq!(v["paper"]["whatman-41"]["washburn_mm2_per_s"]["quality"], "measured");
    assert_eq!(v["tape"]["scotch-magic-810"]["density_kg_m3"]["value"], 1440.0);

    // A user catalog adds a paper a design can then use.
    let dir = tempfile::tempdir().unwrap();
    let cat = dir.path().join("lab.toml");
    let builtin = bmac::design::catalog::BUILTIN_CATALOG;
    let start = builtin.find("[paper.whatman-41]").unwrap();
    let end = builtin[start..].find("\n\n").unwrap() + start;
    std::fs::write(&cat, builtin[start..end].replace("whatman-41]", "lab-batch-7]").replace("8.344", "9.0")).unwrap();
    bmac().arg("--catalog").arg(&cat).arg("materials").assert().code(0).stdout(predicate::str::contains("lab-batch-7"));
    let design = dir.path().join("d.toml");
    std::fs::write(&design, common::seed_with("whatman-41", "lab-batch-7")).unwrap();
    let out = bmac().arg("--catalog").arg(&cat).args(["run", "--format", "json"]).arg(&design).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["full_wet_time_s"].as_f64().unwrap() - 400.0 / 9.0).abs() < 1e-6);

    // A bad user catalog is located too.
    std::fs::write(&cat, builtin[start..end].replace("value = 0.75", "value = 1.75")).unwrap();
    bmac().arg("--catalog").arg(&cat).arg("materials").assert().code(2).stderr(predicate::str::contains("porosity"));
}

#[test]
fn fields_csv_at_requested_times() {
    let dir = tempfile::tempdir().unwrap();
    let fields = dir.path().join("f.csv");
    bmac()
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .arg("--fields")
        .arg(&fields)
        .arg("--field-times")
        .arg("8,24,32,48")
        .assert()
        .code(0);
    let text = std::fs::read_to_string(&fields).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,x_mm,pressure_pa,saturation,darcy_velocity_mm_per_s,design_hash,bmac_version"
    );
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').take(5).map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 4 * 200);
    // At 48 s the strip is full: saturation 1 everywhere, no flow.
    assert!(rows[600..].iter().all(|r| r[3] == 1.0 && r[4] == 0.0));
    // At 8 s the front is at √(ψ·8) = 8.17 mm: cells beyond it are dry and atmospheric.
    let dry: Vec<&Vec<f64>> = rows[..200].iter().filter(|r| r[1] > 8.2).collect();
    assert!(!dry.is_empty() && dry.iter().all(|r| r[2] == 0.0 && r[3] == 0.0));
    bmac()
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .args(["--fields", "x.csv", "--field-times", "400"])
        .current_dir(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--field-times"));
    assert!(!dir.path().join("x.csv").exists());
}

#[test]
fn full_fidelity_and_a_buckling_run() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.toml");
    std::fs::write(&full, common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap();
    let out = bmac().args(["run", "--format", "json"]).arg(&full).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["fidelity"], "full");
    assert_eq!(v["flow_model"], "hsmac");
    assert_eq!(v["beam_model"], "fdm-quasi-static");
    assert!((v["actuation_time_s"].as_f64().unwrap() - 1.79).abs() < 0.009);
    assert!(v["fidelity_reason"].as_str().unwrap().contains("bending period"));

    // A compression far past the Euler load of the strip: typed "unstable", exit 1, no panic.
    let unstable = dir.path().join("unstable.toml");
    std::fs::write(&unstable, common::seed_with("[solver]", "[load]\naxial_tension_n = -0.1\n\n[solver]")).unwrap();
    let out = bmac().args(["run", "--format", "json"]).arg(&unstable).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "unstable");
    assert!(v["status_detail"].as_str().unwrap().contains("buckling"));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ERROR"));
}

#[test]
fn stop_at_actuation_skips_the_rest_of_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.toml");
    std::fs::write(&full, common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap();
    let json = |extra: &[&str]| -> serde_json::Value {
        let out = bmac().args(["run", "--format", "json"]).args(extra).arg(&full).output().unwrap();
        assert_eq!(out.status.code(), Some(0));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let (whole, early) = (json(&[]), json(&["--stop-at-actuation"]));
    assert_eq!(whole["stopped_at_actuation"], false);
    assert_eq!(early["stopped_at_actuation"], true);
    assert_eq!(whole["actuation_time_s"], early["actuation_time_s"]);
    assert!(early["steps"].as_u64().unwrap() < whole["steps"].as_u64().unwrap() / 2);
    assert!(early["full_wet_time_s"].is_null());
    let t = early["tip_travel_max_mm"].as_f64().unwrap();
    assert!((3.0..3.2).contains(&t), "travel up to actuation {t}");
}

#[test]
fn bad_channel_value_names_its_index() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 5.0\nwidth_mm = 2.0\n[[feed.channel]]\nlength_mm = 5.0\nwidth_mm = -1.0");
    assert_bad(dir.path(), &text, 27, "feed.channel[1].width_mm");
    let text = common::seed_with(
        "side = \"clamp\"",
        "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 5.0\nwidth_mm = 2.0\ngrade = \"whatmann-1\"",
    );
    assert_bad(dir.path(), &text, 25, "feed.channel[0].grade");
    let out = bmac().arg("check").arg(dir.path().join("bad.toml")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `whatman-1`?"));
}

#[test]
fn paper_without_grade_needs_every_property() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::seed_with("grade = \"whatman-41\"", "thickness_um = 220.0");
    assert_bad(dir.path(), &text, 11, "paper.basis_weight_g_m2");
    let out = bmac().arg("run").arg(dir.path().join("bad.toml")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("without a catalog `grade`"), "{err}");
    // Given every property, a grade-less paper runs and matches the catalog entry exactly.
    let full = common::seed_with(
        "grade = \"whatman-41\"",
        "thickness_um = 220.0\nbasis_weight_g_m2 = 85.0\nporosity = 0.75\nmodulus_dry_mpa = 286.0\nmodulus_wet_mpa = 20.0\n\
         hygro_strain_max = 0.008\nhygro_strain_exponent = 1.0\nwashburn_mm2_per_s = 8.344\npermeability_m2 = 2e-12",
    );
    let custom = common::parse(&full).unwrap();
    let seed = common::shipped("seed-bmac.toml");
    // All but where the permeability came from: given, it is not the catalog's estimate.
    assert_eq!(
        (&custom.spec.estimated_permeability[..], &seed.spec.estimated_permeability[..]),
        (&[false][..], &[true][..])
    );
    let same_provenance = bmac::sim::ValveSpec { estimated_permeability: vec![true], ..custom.spec };
    assert_eq!(same_provenance, seed.spec);
    assert_eq!(custom.inputs.hash(), seed.inputs.hash());
}

#[test]
fn the_papers_damping_ratio_comes_from_the_catalog_with_its_quality() {
    // Each built-in paper carries a damping ratio (an estimate: wet paper's damping is not
    // published); a design without `[solver] damping_ratio` takes its grade's, a design value
    // wins, and a user catalog entry without one falls back to the table default 0.05.
    let out = bmac().args(["materials", "--format", "json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (name, paper) in v["paper"].as_object().unwrap() {
        assert_eq!(paper["damping_ratio"]["quality"], "estimate", "{name}");
    }
    let dir = tempfile::tempdir().unwrap();
    let builtin = bmac::design::catalog::BUILTIN_CATALOG;
    let start = builtin.find("[paper.whatman-41]").unwrap();
    let end = builtin[start..].find("\n\n").unwrap() + start;
    let entry = builtin[start..end].replace("whatman-41]", "lab-batch-8]");
    let entry = entry.replace("damping_ratio = { value = 0.05,", "damping_ratio = { value = 0.12,");
    let cat = dir.path().join("lab.toml");
    std::fs::write(&cat, &entry).unwrap();
    let check = |catalog: &Path, design: &str| -> String {
        let path = dir.path().join("d.toml");
        std::fs::write(&path, design).unwrap();
        let out = bmac().arg("--catalog").arg(catalog).arg("check").arg(&path).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        text.lines().find(|l| l.starts_with("solver.damping_ratio")).unwrap().to_string()
    };
    let grade = common::seed_with("whatman-41", "lab-batch-8");
    let line = check(&cat, &grade);
    assert!(line.contains("0.12") && line.contains("catalog lab-batch-8 (estimate"), "{line}");
    let given = grade.replace("t_end_s = 300.0", "t_end_s = 300.0\ndamping_ratio = 0.2");
    assert!(check(&cat, &given).contains("0.2"), "{}", check(&cat, &given));
    let without: String = entry.lines().filter(|l| !l.starts_with("damping_ratio")).collect::<Vec<_>>().join("\n");
    std::fs::write(&cat, without).unwrap();
    let line = check(&cat, &grade);
    assert!(line.contains("0.05") && line.contains("default"), "{line}");
}
