//! Output that does not mislead (issue 20, "What a valve designer hits on first use"): one test
//! per defect, each failing before its fix.

use crate::common::{self, bmac};

use std::path::Path;

use common::seed_with;

/// The valve A: a 15 × 3 mm Grade 41 strip, 1 mm gap, fed at the clamp, no channels.
fn valve_a() -> String {
    seed_with("length_mm = 20.0", "length_mm = 15.0")
        .replace("width_mm = 4.0", "width_mm = 3.0")
        .replace("gap_mm = 3.0", "gap_mm = 1.0")
}

/// `(time_s, tip_travel_mm)` of each row of a `--series` CSV.
fn series(path: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').take(5).map(|x| x.parse().unwrap()).collect();
            (v[0], v[3])
        })
        .collect()
}

/// Run `design` with `--series`; returns the actuation time, the gap (mm) and the rows.
fn run_series(dir: &Path, name: &str, design: &str) -> (f64, f64, Vec<(f64, f64)>) {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, design).unwrap();
    let csv = dir.join(format!("{name}.csv"));
    let out = bmac().arg("run").arg(&path).arg("--series").arg(&csv).args(["--format", "json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (v["actuation_time_s"].as_f64().expect("closes"), v["gap_mm"].as_f64().unwrap(), series(&csv))
}

/// Before the fix valve A (closing at 0.32 s of t_end = 300 s) had no row between 0 and
/// 0.75 s. Now a row lies at the actuation time (the CSV's ten significant digits: 5e-10
/// relative), its tip travel is the gap to the same digits, and rows are spaced at most
/// t_act / 20 over [0, 1.5 t_act]; for the reduced model and for the full dynamic model (which
/// closes at its own time, 0.6 % after the reduced model's the rows are packed around).
#[test]
fn series_has_a_row_at_the_actuation_time_and_rows_packed_around_it() {
    let dir = tempfile::tempdir().unwrap();
    let reduced = valve_a().replace("fidelity = \"auto\"", "fidelity = \"reduced\"");
    let full = valve_a()
        .replace("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 40")
        .replace("t_end_s = 300.0", "t_end_s = 5.0");
    for (name, design) in [("reduced", reduced), ("full", full)] {
        let (t_act, gap, rows) = run_series(dir.path(), name, &design);
        assert!(t_act < 0.75, "{name}: valve A closes early ({t_act} s)");
        let at = rows.iter().find(|r| (r.0 - t_act).abs() <= 1e-9 * t_act);
        let at = at.unwrap_or_else(|| panic!("{name}: no row at the actuation time {t_act}"));
        assert!((at.1 - gap).abs() <= 1e-9 * gap, "{name}: tip {} mm at actuation, gap {gap} mm", at.1);
        let near: Vec<f64> = rows.iter().map(|r| r.0).filter(|t| *t <= 1.5 * t_act).collect();
        let widest = near.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(widest <= t_act / 20.0 * (1.0 + 1e-6), "{name}: rows {widest} s apart near actuation");
        assert!(near.len() >= 30, "{name}: {} rows over [0, 1.5 t_act]", near.len());
    }
}

/// `bmac fit` printed the optimiser's Rust debug value (`Converged { ftol: true, xtol: false }`);
/// now it says in words how the fit ended, in the text and in the JSON.
#[test]
fn fit_says_how_it_ended_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("w.csv");
    // x = sqrt(8.344 t) mm, rounded to 0.1 mm.
    std::fs::write(&data, "time_s,front_mm\n1,2.9\n4,5.8\n9,8.7\n16,11.6\n25,14.4\n36,17.3\n").unwrap();
    for format in ["text", "json"] {
        let out = bmac()
            .args(["fit", "wetting"])
            .arg(&data)
            .args(["--paper", "whatman-41", "--fluid", "water-20c", "--format", format])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(!text.contains("Converged {") && !text.contains("ftol"), "{text}");
        assert!(text.contains("converged: the relative"), "{text}");
    }
}

/// `bmac check` printed `permeability_m2 0.000000000002` and left out the name-valued keys.
/// Now every number is in its shortest exact form and the names are there with their origins.
#[test]
fn check_prints_short_exact_numbers_and_the_names() {
    let design = common::design_path("assay-valve-b-substrate.toml");
    let out = bmac().arg("check").arg(&design).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let row = |key: &str| -> Vec<String> {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some(key));
        line.unwrap_or_else(|| panic!("no row {key} in {text}")).split_whitespace().map(String::from).collect()
    };
    assert_eq!(row("paper.permeability_m2")[1], "2e-12");
    assert_eq!(row("solver.max_work")[1], "1e9");
    assert_eq!(row("solver.cells")[1], "200");
    assert_eq!(row("solver.max_cell_fraction")[1], "0.125");
    assert!(!text.contains("0.000000000"), "{text}");
    // Every number reads back exactly (the JSON holds the same values).
    let json = bmac().arg("check").arg(&design).args(["--format", "json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    for value in v["values"].as_array().unwrap() {
        let key = value["key"].as_str().unwrap();
        let printed: f64 = row(key)[1].parse().unwrap();
        let want = value["value"].as_f64().unwrap();
        assert!((printed - want).abs() <= 1e-15 * want.abs(), "{key}: {printed} vs {want}");
    }
    // The name-valued keys, with their origins (this file's lines, or the default).
    for (key, name, origin) in [
        ("paper.grade", "whatman-41", "design file, line"),
        ("tape.kind", "scotch-magic-810", "design file, line"),
        ("fluid.kind", "pbs-20c", "design file, line"),
        ("feed.side", "clamp", "design file, line"),
        ("feed.channel[1].grade", "whatman-1", "design file, line 28"),
        ("environment.gravity", "toward-tape", "design file, line"),
        ("solver.fidelity", "auto", "default"),
    ] {
        let r = row(key);
        assert_eq!(r[1], name, "{key}");
        assert!(r[2..].join(" ").starts_with(origin), "{key}: {r:?}");
        let names = v["names"].as_array().unwrap();
        assert!(names.iter().any(|n| n["key"] == key && n["value"] == name), "{key} in the JSON names");
    }
}

/// The catalog's ψ against the wicking rate each source cites: "130 mm in 30 min" gives
/// ψ = L²/t = 9.39 mm²/s, where 3MM Chr and Chr 1 carried 6 and 5.5. Reference: L²/t from the
/// cited numbers; tolerance 1 % (the catalog rounds to 9.4: 0.12 %). No source cites "the
/// brief"; the new tapes are there with a datasheet or a stated derivation.
#[test]
fn catalog_values_match_their_cited_sources() {
    let catalog = bmac::design::Catalog::builtin();
    let mut cited = 0;
    for (name, p) in &catalog.paper {
        let source = &p.washburn_mm2_per_s.source;
        let words: Vec<&str> = source.split_whitespace().collect();
        for w in words.windows(5) {
            let unit = w[4].trim_end_matches(|c: char| !c.is_alphanumeric());
            if let (Ok(l), "mm", "in", Ok(t), "min") = (w[0].parse::<f64>(), w[1], w[2], w[3].parse::<f64>(), unit) {
                let psi = l * l / (t * 60.0);
                let value = p.washburn_mm2_per_s.value;
                assert!((value / psi - 1.0).abs() < 0.01, "{name}: psi {value} against L^2/t = {psi:.3} of '{source}'");
                cited += 1;
            }
        }
    }
    assert!(cited >= 2, "3MM Chr and Chr 1 cite their rates");
    let text = bmac::design::catalog::BUILTIN_CATALOG;
    assert!(!text.contains("brief"), "a source cites the brief");
    assert!(!text.contains("sets only the HSMAC inertia time"));
    assert!(text.contains("P_c = psi phi mu / (2 k)"), "the permeability's role in inclined designs");
    for (tape, thickness_um, modulus_mpa, density) in [
        ("scotch-magic-810", 58.0, 300.0, 1440.0),
        // Kapton HN data sheet: 2.5 GPa, 1.42 g/cc; Mylar bulletin: 490 kg/mm² = 4.8 GPa, 1.390 g/cm³.
        ("kapton-hn-25", 25.4, 2500.0, 1420.0),
        ("pet-film-50", 50.8, 4800.0, 1390.0),
        ("packaging-bopp", 60.0, 1200.0, 930.0),
    ] {
        let t = &catalog.tape[tape];
        assert_eq!(
            (t.thickness_um.value, t.modulus_mpa.value, t.density_kg_m3.value),
            (thickness_um, modulus_mpa, density)
        );
        for v in t.values() {
            assert!(v.source.len() > 20, "{tape}: a source or a derivation, not '{}'", v.source);
        }
    }
}

/// `fit --write-catalog` wrote the base paper's `measured` values as `estimate` ("taken from
/// catalog paper whatman-41"). Now every value the fit did not change keeps its quality and
/// source; the fitted ψ is `measured`, with the fit as its source.
#[test]
fn fit_write_catalog_keeps_each_values_quality_and_source() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("w.csv");
    std::fs::write(&data, "time_s,front_mm\n1,2.9\n4,5.8\n9,8.7\n16,11.6\n25,14.4\n36,17.3\n").unwrap();
    let out_catalog = dir.path().join("mine.toml");
    let out = bmac()
        .args(["fit", "wetting"])
        .arg(&data)
        .args(["--paper", "whatman-41", "--fluid", "water-20c", "--name", "mine", "--write-catalog"])
        .arg(&out_catalog)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let base = &bmac::design::Catalog::builtin().paper["whatman-41"];
    let written = &bmac::design::Catalog::with_user_file(&out_catalog).unwrap().paper["mine"];
    for ((key, b, _), (_, w, _)) in base.properties().into_iter().zip(written.properties()) {
        if key == "washburn_mm2_per_s" {
            assert_eq!(w.quality.as_str(), "measured");
            assert!(w.source.starts_with("bmac fit wetting"), "{}", w.source);
        } else {
            assert_eq!((w.quality, &w.source), (b.quality, &b.source), "{key}");
            assert_eq!(w.value, b.value, "{key}");
        }
    }
}
