//! The reduced dynamic strip (`beam_model = "arc-modal"`) against the independent dynamic
//! reference table of `tools/reference/dynamic_strip.py`: a geometrically exact dynamic beam of
//! the seed strip, written in Python/scipy from docs/model.md alone, over ψ = 30 … 1000 mm²/s,
//! damping ratios 0.05 and 0.2, gaps 0.3 … 6 mm, clamp and tip feed, with and without weight.
//! The reduced dynamic strip is not yet within the budget on the whole table (docs/model.md,
//! "The reduced dynamic strip": it misses early actuations and the tip-fed overshoot). This
//! test holds it to the budget (1e-3, on the actuation time and on the maximum travel,
//! overshoot included) where it claims to meet it: fed at the clamp, no weight, actuation at
//! least ten dry periods after the wetting starts (10 of the table's cases; measured worst
//! 3.9e-4, ψ = 100 with a 3 mm gap).

mod common;

use common::{parse, rel, seed_with};
use rayon::prelude::*;
use serde_json::Value;

/// One case of the table.
struct Case {
    psi: f64,
    zeta: f64,
    feed: String,
    gravity: String,
    gap_mm: f64,
    actuation: Option<f64>,
    travel_max_mm: f64,
    uncertainty: f64,
}

fn cases() -> Vec<Case> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/reference/dynamic_strip.json");
    let json: Value = serde_json::from_str(&std::fs::read_to_string(path).expect("reference table")).unwrap();
    json["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| Case {
            psi: c["psi_mm2_s"].as_f64().unwrap(),
            zeta: c["zeta"].as_f64().unwrap(),
            feed: c["feed"].as_str().unwrap().to_string(),
            gravity: c["gravity"].as_str().unwrap().to_string(),
            gap_mm: c["gap_mm"].as_f64().unwrap(),
            actuation: c["actuation_time_s"].as_f64(),
            travel_max_mm: c["tip_travel_max_mm"].as_f64().unwrap(),
            uncertainty: c["uncertainty_rel"].as_f64().unwrap_or(0.0),
        })
        .collect()
}

/// The seed design of one case, run to 30 wet periods past full wetting (as the reference).
fn design(c: &Case) -> String {
    let t_end = 400.0 / c.psi + 1.3;
    seed_with("grade = \"whatman-41\"", &format!("grade = \"whatman-41\"\nwashburn_mm2_per_s = {}", c.psi))
        .replace("side = \"clamp\"", &format!("side = \"{}\"", c.feed))
        .replace("gravity = \"none\"", &format!("gravity = \"{}\"", c.gravity))
        .replace("gap_mm = 3.0", &format!("gap_mm = {}", c.gap_mm))
        .replace(
            "fidelity = \"auto\"",
            &format!("fidelity = \"reduced\"\nbeam_mode = \"dynamic\"\ndamping_ratio = {}", c.zeta),
        )
        .replace("t_end_s = 300.0", &format!("t_end_s = {t_end}"))
}

#[test]
fn the_reduced_dynamic_strip_meets_the_budget_on_the_reference_table() {
    let all = cases();
    assert!(all.len() >= 48, "the table holds {} cases", all.len());
    // The dry strip's first period, from the table's model: 2π/489.22 rad/s.
    let dry_period = 2.0 * std::f64::consts::PI / 489.220_989_258_976_26;
    let cases: Vec<&Case> = all
        .iter()
        .filter(|c| c.feed == "clamp" && c.gravity == "none" && c.actuation.is_some_and(|t| t >= 10.0 * dry_period))
        .collect();
    assert_eq!(cases.len(), 10, "cases in the claimed regime");
    let errors: Vec<(String, f64, f64)> = cases
        .par_iter()
        .map(|&c| {
            let r = bmac::sim::run(&parse(&design(c)).unwrap().spec).unwrap();
            assert_eq!(r.beam_model.name(), "arc-modal");
            let name = format!("psi {} zeta {} {} {} gap {}", c.psi, c.zeta, c.feed, c.gravity, c.gap_mm);
            let time = match (c.actuation, r.actuation_time) {
                (Some(a), Some(b)) => rel(b, a),
                (None, None) => 0.0,
                _ => f64::INFINITY,
            };
            let travel = rel(r.tip_travel_max * 1e3, c.travel_max_mm);
            (name, time + c.uncertainty, travel + c.uncertainty)
        })
        .collect();
    let worst = errors.iter().map(|e| e.1.max(e.2)).fold(0.0, f64::max);
    for (name, time, travel) in &errors {
        println!("{name}: actuation {time:.2e}, maximum travel {travel:.2e}");
    }
    let over: Vec<_> = errors.iter().filter(|e| e.1 > 1e-3 || e.2 > 1e-3).collect();
    assert!(
        over.is_empty(),
        "{} of {} cases over the 1e-3 budget (worst {worst:.2e}): {over:?}",
        over.len(),
        errors.len()
    );
}
