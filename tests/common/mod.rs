//! Helpers shared by the two test binaries (`tests/it/`, `tests/cli/`), included by both.
#![allow(dead_code)]

use std::path::PathBuf;

use bmac::design::{Catalog, Design};

/// Path of a shipped design.
pub fn design_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs").join(name)
}

/// Load a shipped design with the built-in catalog.
pub fn shipped(name: &str) -> Design {
    bmac::design::load(&design_path(name), &Catalog::builtin()).expect("shipped design is valid")
}

/// Parse design text with the built-in catalog.
pub fn parse(text: &str) -> Result<Design, bmac::design::DesignError> {
    bmac::design::parse(&bmac::design::SourceFile::new("test.toml", text.to_string()), &Catalog::builtin())
}

/// The seed design text with `from` replaced by `to` (panics if `from` is absent).
pub fn seed_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(design_path("seed-bmac.toml")).unwrap();
    assert!(text.contains(from), "seed design has no `{from}`");
    text.replacen(from, to, 1)
}

/// The JSON of an independent reference, `tools/reference/NAME`.
pub fn reference_json(name: &str) -> serde_json::Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tools/reference").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Relative difference.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The `bmac` binary of this build, for the command-line tests (`tests/cli/`).
pub fn bmac() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("bmac").unwrap()
}

/// One segment `s` of a reference case's `inputs` (the JSON of `tools/reference/evaporation.py`
/// and `assay_network.py`): its geometry and paper, with the liquid and the evaporation rate
/// of the case.
pub fn reference_segment(s: &serde_json::Value, inputs: &serde_json::Value) -> bmac::flow::PathSegment {
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    bmac::flow::PathSegment {
        length: f(s, "length"),
        width: f(s, "width"),
        incline: f(s, "incline_deg").to_radians(),
        medium: bmac::materials::WickingMedium {
            permeability: f(s, "permeability"),
            capillary_pressure: f(s, "capillary_pressure"),
            porosity: f(s, "porosity"),
            thickness: f(s, "thickness"),
            viscosity: f(inputs, "viscosity"),
            density: f(inputs, "density"),
        },
        evaporation: f(inputs, "evaporation"),
        exposed_faces: f(s, "faces"),
    }
}
