//! Richards' equation (issue 24): the similarity profile against `fronts`
//! (tools/reference/richards_similarity.py), and the finite-volume solver.

use bmac::flow::richards::Similarity;
use bmac::materials::hydraulic::{Hydraulic, RetentionCurve};

use crate::common::reference_json;

/// The material and the inlet/initial saturations of one reference case.
fn case(c: &serde_json::Value) -> (Hydraulic, f64, f64) {
    let num = |k: &str| c[k].as_f64().unwrap();
    let curve = match c["model"].as_str().unwrap() {
        "van-genuchten" => RetentionCurve::VanGenuchten { alpha: num("alpha"), n: num("n") },
        _ => RetentionCurve::BrooksCorey { entry_head: 1.0 / num("alpha"), lambda: num("lam") },
    };
    let h = Hydraulic {
        curve,
        water_content_residual: num("theta_r"),
        water_content_saturated: num("theta_s"),
        conductivity: num("conductivity_m_s"),
    };
    (h, h.effective_saturation(num("theta_i")), h.effective_saturation(num("theta_b")))
}

#[test]
fn similarity_profiles_match_fronts() {
    let table = reference_json("richards_similarity.json");
    for name in ["hf135_vg", "paper_vg", "bc"] {
        let c = &table[name];
        let (h, si, sb) = case(c);
        let sim = Similarity::solve(&h, si, sb).unwrap();
        let mut worst: f64 = 0.0;
        for (o, theta) in c["o"].as_array().unwrap().iter().zip(c["theta"].as_array().unwrap()) {
            let s_ref = h.effective_saturation(theta.as_f64().unwrap());
            worst = worst.max((sim.saturation(o.as_f64().unwrap()) - s_ref).abs());
        }
        let sorptivity = c["sorptivity"].as_f64().unwrap();
        let rel = (sim.sorptivity() - sorptivity).abs() / sorptivity;
        eprintln!("{name}: max |S - S_fronts| = {worst:.3e}, sorptivity rel {rel:.3e}");
        // Measured: at most 1.13e-6 in S (HF135) and 8e-8 in the sorptivity (paper_vg).
        assert!(worst < 1e-5, "{name}: {worst}");
        assert!(rel < 5e-7, "{name}: {rel}");
    }
}

#[test]
fn an_inlet_exactly_at_saturation_is_the_limit_of_one_just_below() {
    // van Genuchten's D is infinite at S = 1 (as (1 - S)^-m); the stretched variable handles it.
    // An inlet eps below saturation misses ~eps^(1-m) of the flux integral F_b, so the
    // differences to the inlet at 1 fall by 100^-(1-m) per factor 100 in eps: measured 0.1411
    // against 0.14118 (0.06 %).
    let table = reference_json("richards_similarity.json");
    let (h, si, _) = case(&table["hf135_vg"]);
    let fb = |eps: f64| Similarity::solve(&h, si, 1.0 - eps).unwrap().flux_integral;
    let at = fb(0.0);
    let d: Vec<f64> = [1e-7, 1e-9, 1e-11].iter().map(|&e| at - fb(e)).collect();
    let m = 1.0 - 1.0 / 2.3521;
    let expected = 100f64.powf(-(1.0 - m));
    for w in d.windows(2) {
        let ratio = w[1] / w[0];
        eprintln!("ratio {ratio:.5} expected {expected:.5}");
        assert!((ratio / expected - 1.0).abs() < 5e-3, "{ratio} {expected}");
    }
}
