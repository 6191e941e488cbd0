//! Issue 19, item 1: the liquid's head is taken on the curled strip, not on the undeformed
//! incline. The reference is tools/reference/curled_head.py: for each wetted length the exact
//! elastica of the seed strip under its own weight (RK4 shooting, checked by DOP853 and by
//! halving the step), the height of the front above the strip's feed point on that shape, and
//! the front's time as a 48-point Gauss–Legendre quadrature of `φμ l/(k (P_c − ρ g H(l)))`
//! (checked against 24 points and scipy's adaptive quad to 6e-16).
//!
//! The times are compared at the reference's own wetted lengths (the actuations of the 1 mm and
//! 3 mm gaps on the mid-plane, and full wetting), so the test is of the front alone.

use crate::common::{parse, rel, seed_with};

use bmac::sim::ReducedModel;
use serde_json::Value;

fn reference() -> Value {
    crate::common::reference_json("curled_head.json")
}

/// The seed design with `gravity`, the strip's incline `alpha` (degrees) and the feed side.
fn design(gravity: &str, alpha: f64, feed: &str) -> String {
    let text = seed_with("gravity = \"none\"", &format!("gravity = \"{gravity}\"\npath_incline_deg = {alpha}"));
    text.replace("side = \"clamp\"", &format!("side = \"{feed}\""))
}

#[test]
fn the_front_feels_the_head_of_the_curled_strip() {
    let json = reference();
    let cases = [
        ("level_toward-tape_clamp", "toward-tape", 0.0, "clamp"),
        ("level_toward-tape_tip", "toward-tape", 0.0, "tip"),
        ("level_away-from-tape_clamp", "away-from-tape", 0.0, "clamp"),
        ("level_away-from-tape_tip", "away-from-tape", 0.0, "tip"),
        ("incline+30_toward-tape_clamp", "toward-tape", 30.0, "clamp"),
        ("incline-30_toward-tape_clamp", "toward-tape", -30.0, "clamp"),
        ("incline+60_none_clamp", "none", 60.0, "clamp"),
    ];
    let mut worst: f64 = 0.0;
    for (key, gravity, alpha, feed) in cases {
        let case = &json[key];
        let value = |q: &str| case[q]["value"].as_f64().unwrap_or_else(|| panic!("{key}: {q}"));
        let reading = if feed == "tip" {
            "head on deformed strip (reservoir moves with the tip)"
        } else {
            "head on deformed strip"
        };
        let model = ReducedModel::new(&parse(&design(gravity, alpha, feed)).unwrap().spec);
        for event in ["actuation_1mm", "actuation_3mm", "full_wetting"] {
            let l = if event == "full_wetting" { 20e-3 } else { value(&format!("{event} wetted length")) * 1e-3 };
            let (want, straight) = (
                value(&format!("{event} time [{reading}]")),
                value(&format!("{event} time [head on undeformed strip]")),
            );
            let got = model.time_at_wetted_length(l);
            println!(
                "{key} {event}: {got:.9} s, reference {want:.9} s (straight strip {straight:.9} s): {:.1e}",
                rel(got, want)
            );
            worst = worst.max(rel(got, want));
            // bmac's elastica is a finite-difference one (beam_nodes), the head's interpolant
            // is of degree 10 in the wetted length: measured worst 1.3e-8.
            assert!(rel(got, want) < 1e-6, "{key} {event}: {got} vs {want}");
            // The effect is resolved: the straight strip's time is off by far more (except where
            // the weight moves the front by less than 1e-6, at the 1 mm gap of the edge-on strip).
            if rel(straight, want) > 1e-5 {
                assert!(rel(got, want) < 0.01 * rel(straight, want), "{key} {event}");
            }
        }
    }
    println!("worst relative error {worst:.1e}");
}

#[test]
fn the_full_model_takes_the_same_head() {
    // HSMAC with the deformation's head at the front against the same reference: the tip-fed
    // level strip, tape face down, whose actuation moves by +0.95 % (16.019 -> 16.170 s).
    let json = reference();
    let case = &json["level_toward-tape_tip"];
    let l = case["actuation_3mm wetted length"]["value"].as_f64().unwrap() * 1e-3;
    let want =
        case["actuation_3mm time [head on deformed strip (reservoir moves with the tip)]"]["value"].as_f64().unwrap();
    let text = design("toward-tape", 0.0, "tip")
        .replace("fidelity = \"auto\"", "fidelity = \"full\"\nbeam_mode = \"quasi-static\"");
    let spec = parse(&text).unwrap().spec;
    let (flow, status) = bmac::sim::coupled::flow_only(&spec, &[]);
    assert!(status.is_ok(), "{status:?}");
    let got = flow.time_at_position(spec.path.strip_start() + l).expect("the front reaches it");
    println!("HSMAC {got:.6} s, reference {want:.6} s");
    // HSMAC's first-order front on its default grid: within the 1e-3 budget.
    assert!(rel(got, want) < 1e-3, "{got} vs {want}");
}
