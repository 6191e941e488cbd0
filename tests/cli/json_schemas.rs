//! Every `--format json` report against its committed example (`tests/schemas/NAME.vN.json` for
//! schema `NAME/N`,
//! issue 21): the same field names at the same places, each with the same JSON type (a `null`
//! on either side matches any type, and what lies under it). Each command runs on a design or
//! sweep shipped in `designs/` (or a small one written here), in a scratch folder.
//!
//! `BMAC_BLESS=1 cargo test --release --test cli json_schemas` rewrites the examples from this
//! build (arrays cut to the elements that show every field); review the diff before committing
//! it.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use crate::common::bmac;

/// Each field's path (`ranked[].case_id`) and JSON type; arrays are merged over their elements.
fn shape(v: &Value, path: &str, out: &mut BTreeMap<String, &'static str>) {
    let kind = match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(items) => {
            for item in items {
                shape(item, &format!("{path}[]"), out);
            }
            "array"
        }
        Value::Object(map) => {
            for (k, item) in map {
                shape(item, &format!("{path}.{k}"), out);
            }
            "object"
        }
    };
    let entry = out.entry(path.to_string()).or_insert(kind);
    if *entry == "null" {
        *entry = kind;
    }
}

/// The differences between two shapes, ignoring fields under a `null` of the other side.
fn differences(example: &BTreeMap<String, &str>, output: &BTreeMap<String, &str>) -> Vec<String> {
    let null_above = |shape: &BTreeMap<String, &str>, path: &str| {
        let mut prefix = path;
        while let Some(cut) = prefix.rfind(['.', '[']) {
            prefix = &prefix[..cut];
            if shape.get(prefix) == Some(&"null") {
                return true;
            }
        }
        false
    };
    let mut out = Vec::new();
    for (path, kind) in example {
        match output.get(path) {
            None if !null_above(output, path) => out.push(format!("`{path}` ({kind}) is missing")),
            Some(k) if k != kind && *k != "null" && *kind != "null" => {
                out.push(format!("`{path}` is {k}, the example has {kind}"))
            }
            _ => {}
        }
    }
    for (path, kind) in output {
        if !example.contains_key(path) && !null_above(example, path) {
            out.push(format!("`{path}` ({kind}) is not in the example"));
        }
    }
    out
}

/// Arrays cut to the elements that add a field or a type the ones before them did not have
/// (at least the first), for a committed example that still has every field.
fn trimmed(v: &Value) -> Value {
    match v {
        Value::Array(items) => {
            let mut seen = BTreeMap::new();
            let mut kept = Vec::new();
            for item in items {
                let mut mine = BTreeMap::new();
                shape(item, "", &mut mine);
                if kept.is_empty() || mine.iter().any(|(k, t)| seen.get(k).is_none_or(|s| s != t)) {
                    kept.push(trimmed(item));
                    seen.extend(mine);
                }
            }
            Value::Array(kept)
        }
        Value::Object(map) => Value::Object(map.iter().map(|(k, v)| (k.clone(), trimmed(v))).collect()),
        other => other.clone(),
    }
}

/// Check (or with `BMAC_BLESS=1` write) the example of the report `stdout`.
fn check(stdout: &[u8]) {
    let report: Value = serde_json::from_slice(stdout).expect("a JSON report");
    let schema = report["schema"].as_str().expect("a report names its schema").to_string();
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/schemas").join(format!("{}.json", schema.replace('/', ".v")));
    if std::env::var_os("BMAC_BLESS").is_some() {
        let text = serde_json::to_string_pretty(&trimmed(&report)).unwrap() + "\n";
        std::fs::write(&file, text).unwrap();
        return;
    }
    let example: Value = serde_json::from_str(
        &std::fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("{}: {e} (write it with BMAC_BLESS=1)", file.display())),
    )
    .unwrap();
    let (mut a, mut b) = (BTreeMap::new(), BTreeMap::new());
    shape(&example, "", &mut a);
    shape(&report, "", &mut b);
    let diff = differences(&a, &b);
    assert!(diff.is_empty(), "{schema} differs from {}:\n{}", file.display(), diff.join("\n"));
}

/// `bmac ARGS` in `dir`, which must succeed; its stdout.
fn run(dir: &Path, args: &[&str]) -> Vec<u8> {
    bmac().current_dir(dir).args(args).assert().success().get_output().stdout.clone()
}

/// A scratch folder with the shipped designs and two small sweeps over the seed valve.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("designs")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
    }
    let grid = "schema_version = 1\nbase = \"seed-bmac.toml\"\n[[vary]]\nkey = \"strip.length_mm\"\nvalues = [18, 22]\n[[vary]]\nkey = \"valve.gap_mm\"\nvalues = [2.5, 3]\n[[objective]]\nmetric = \"actuation_time_s\"\nsense = \"min\"\n";
    std::fs::write(dir.path().join("grid.toml"), grid).unwrap();
    let robust = "schema_version = 1\nbase = \"seed-bmac.toml\"\n[[vary]]\nkey = \"strip.length_mm\"\nvalues = [18, 22]\n[[objective]]\nmetric = \"actuation_p95_s\"\nsense = \"min\"\n[robustness]\nsamples = 16\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = 0.05\n";
    std::fs::write(dir.path().join("robust.toml"), robust).unwrap();
    dir
}

/// The case ids of a results file, in its order.
fn case_ids(path: &Path) -> Vec<String> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    reader.records().map(|r| r.unwrap()[0].to_string()).collect()
}

#[test]
fn the_design_reports_match_their_examples() {
    let dir = scratch();
    let d = dir.path();
    check(&run(d, &["run", "seed-bmac.toml", "--format", "json"]));
    check(&run(d, &["check", "seed-bmac.toml", "--format", "json"]));
    check(&run(
        d,
        &["size", "seed-bmac.toml", "--vary", "strip.length_mm", "--target-time", "1.5", "--format", "json"],
    ));
    check(&run(d, &["reproduce", "--format", "json"]));
}

#[test]
fn the_sweep_reports_match_their_examples() {
    let dir = scratch();
    let d = dir.path();
    check(&run(d, &["sweep", "check", "grid.toml", "--format", "json"]));
    run(d, &["sweep", "run", "grid.toml", "--out", "grid.csv"]);
    check(&run(d, &["sweep", "rank", "grid.csv", "--format", "json"]));
    check(&run(d, &["sweep", "merge", "grid.csv", "--out", "merged.csv", "--format", "json"]));
    run(d, &["sweep", "run", "robust.toml", "--out", "robust.csv"]);
    let ids = case_ids(&d.join("robust.csv"));
    check(&run(d, &["sweep", "compare", "robust.csv", &ids[0], &ids[1], "--format", "json"]));
    let shard = ["sensitivity", "sensitivity-seed.toml", "--samples", "16", "--shard", "1/2", "--runs", "runs.csv"];
    check(&run(d, &[&shard[..], &["--format", "json"]].concat()));
}

#[test]
fn the_fit_reports_match_their_examples() {
    let dir = scratch();
    let d = dir.path();
    // A Lucas-Washburn front, l = sqrt(psi t) with psi = 8 mm^2/s, and a curve of seed Table 3.
    let wetting: String = (1..=12).map(|k| format!("{},{}\n", k as f64, (8.0 * k as f64).sqrt())).collect();
    std::fs::write(d.join("front.csv"), format!("time_s,front_mm\n{wetting}")).unwrap();
    let table3: String = bmac::calibrate::data::seed_table3().iter().map(|(l, w)| format!("{l},{w}\n")).collect();
    std::fs::write(d.join("table3.csv"), format!("wetted_length_mm,deflection_mm\n{table3}")).unwrap();
    check(&run(d, &["fit", "wetting", "front.csv", "--format", "json"]));
    check(&run(
        d,
        &["fit", "deflection", "table3.csv", "--design", "seed-bmac.toml", "--point", "front", "--format", "json"],
    ));
}

#[test]
fn a_renamed_field_is_caught() {
    let example: Value = serde_json::json!({"schema": "x/1", "rows": [{"a": 1.0, "b": null}], "c": null});
    let renamed: Value = serde_json::json!({"schema": "x/1", "rows": [{"a2": 1.0, "b": "t"}], "c": {"d": 1}});
    let (mut a, mut b) = (BTreeMap::new(), BTreeMap::new());
    shape(&example, "", &mut a);
    shape(&renamed, "", &mut b);
    assert_eq!(differences(&a, &b), ["`.rows[].a` (number) is missing", "`.rows[].a2` (number) is not in the example"]);
}
