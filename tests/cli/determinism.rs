//! Determinism and provenance: the same design gives the same bits on every run and on every
//! thread, and every JSON report and CSV table names the bmac version and the design's hash.

use crate::common;

use bmac::sim;
use common::{parse, seed_with, shipped};

fn bits(r: &sim::RunResult) -> [u64; 3] {
    [
        r.actuation_time.unwrap_or(f64::NAN).to_bits(),
        r.tip_travel_max.to_bits(),
        r.full_wet_time.unwrap_or(f64::NAN).to_bits(),
    ]
}

#[test]
fn same_design_same_bits_on_every_run_and_thread() {
    let specs = [
        shipped("seed-bmac.toml").spec,
        parse(&seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")).unwrap().spec,
        parse(&seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 60")).unwrap().spec,
        parse(
            &seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 40\nbeam_mode = \"dynamic\"")
                .replace("t_end_s = 300.0", "t_end_s = 3.0"),
        )
        .unwrap()
        .spec,
    ];
    for spec in &specs {
        let first = bits(&sim::run(spec).unwrap());
        assert_eq!(bits(&sim::run(spec).unwrap()), first);
        let threads: Vec<_> = (0..3)
            .map(|_| {
                let s = spec.clone();
                std::thread::spawn(move || bits(&sim::run(&s).unwrap()))
            })
            .collect();
        for t in threads {
            assert_eq!(t.join().unwrap(), first, "{:?}", spec.fidelity);
        }
    }
}

#[test]
fn design_hash_follows_the_inputs_not_the_writing() {
    let seed = shipped("seed-bmac.toml");
    // The same valve written with its catalog values spelled out, comments and order changed.
    let explicit = seed_with("grade = \"whatman-41\"", "thickness_um = 220.0 # as the catalog\ngrade = \"whatman-41\"");
    assert_eq!(parse(&explicit).unwrap().inputs.hash(), seed.inputs.hash());
    let other = parse(&seed_with("gap_mm = 3.0", "gap_mm = 3.0000001")).unwrap();
    assert_ne!(other.inputs.hash(), seed.inputs.hash());
    assert_eq!(seed.inputs.hash().len(), 16);
}

#[test]
fn reports_and_tables_carry_the_version_and_the_hash() {
    let dir = tempfile::tempdir().unwrap();
    let series = dir.path().join("s.csv");
    let out = assert_cmd::Command::cargo_bin("bmac")
        .unwrap()
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .args(["--format", "json", "--series-samples", "10", "--series"])
        .arg(&series)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let hash = shipped("seed-bmac.toml").inputs.hash();
    assert_eq!(v["design_hash"], hash.as_str());
    assert_eq!(v["bmac_version"], env!("CARGO_PKG_VERSION"));
    let text = std::fs::read_to_string(&series).unwrap();
    for row in text.lines().skip(1) {
        // The provenance columns, then `midplane_travel_mm` (appended after them).
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields[5..7], [hash.as_str(), env!("CARGO_PKG_VERSION")], "{row}");
        assert_eq!(fields.len(), 8, "{row}");
    }
}
