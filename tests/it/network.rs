//! Lucas–Washburn on a branching tree (issue 23, item 3), against the independent reference
//! `tools/reference/assay_network.py` (junction pressures by a linear solve, scipy DOP853 at
//! rtol 1e-13 from event to event, written from the physics).

use bmac::flow::network::{Edge, Network};
use serde_json::Value;

use crate::common::{reference_json, reference_segment, rel};

fn network_of(case: &Value) -> Network {
    let inputs = &case["inputs"];
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    let edges = inputs["edges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| Edge { parent: s["parent"].as_u64().map(|p| p as usize), segment: reference_segment(s, inputs) })
        .collect();
    Network { edges, inlet_pressure: f(inputs, "inlet_pressure") }
}

/// The worst relative error of the arrivals of `key` against the reference, and the arrivals.
fn arrivals(key: &str) -> (f64, Vec<Option<f64>>) {
    let case = &reference_json("assay_network.json")[key];
    let network = network_of(case);
    let reference: Vec<Option<f64>> = case["arrival_s"].as_array().unwrap().iter().map(Value::as_f64).collect();
    // Every edge's arrival requested at once: its length as a target.
    let targets: Vec<Vec<f64>> = network.edges.iter().map(|e| vec![e.segment.length]).collect();
    let run = network.run(&targets, 5000.0, f64::INFINITY, 1e-12);
    let mut worst: f64 = 0.0;
    let mut got = Vec::new();
    for (e, r) in reference.iter().enumerate() {
        let t = run.times[e][0];
        assert_eq!(t.is_some(), r.is_some(), "{key} edge {e}: {t:?} vs {r:?}");
        if let (Some(a), Some(b)) = (t, r) {
            worst = worst.max(rel(a, *b));
        }
        got.push(t);
    }
    println!("{key}: arrivals {got:?}, worst {worst:.2e} against the reference; {:?} steps", run.steps);
    (worst, got)
}

#[test]
fn two_identical_branches_split_the_flux_equally() {
    let (worst, t) = arrivals("symmetric");
    // Measured: the branches' arrivals equal to the last bit, and the reference's to 9e-11;
    // the fluxes into the two fronts equal too.
    let network = network_of(&reference_json("assay_network.json")["symmetric"]);
    let q = network.front_fluxes(&[0.02, 4e-3, 4e-3, 0.0, 0.0]);
    assert!(q[1] > 0.0 && rel(q[1], q[2]) < 1e-14, "{q:?}");
    assert!(rel(t[1].unwrap(), t[2].unwrap()) < 1e-12 && rel(t[3].unwrap(), t[4].unwrap()) < 1e-12, "{t:?}");
    assert!(worst < 1e-6, "{worst}");
}

#[test]
fn an_asymmetric_tree_matches_the_scipy_network_on_every_arrival() {
    for key in ["asymmetric", "asymmetric_evaporating"] {
        let (worst, _) = arrivals(key);
        // Measured: 2.3e-10 and 1.5e-10 (the fronts' start regularised at 1e-9 of an edge's
        // length: 1e-8 and 1e-10 move the arrivals by 2e-11); the issue asks for 1e-6.
        assert!(worst < 1e-6, "{key}: {worst}");
    }
}

#[test]
fn a_finite_sample_stops_every_front_of_the_network() {
    let network = network_of(&reference_json("assay_network.json")["symmetric"]);
    let trunk = &network.edges[0].segment;
    let m = trunk.medium;
    // A sample that exactly fills the trunk runs out as the trunk fills, at L²/ψ (closed form,
    // no evaporation), and nothing downstream moves after.
    let volume = m.porosity * trunk.area() * trunk.length;
    let psi = 2.0 * m.permeability * m.capillary_pressure / (m.porosity * m.viscosity);
    let targets = vec![Vec::new(); network.edges.len()];
    let run = network.run(&targets, 1000.0, volume * (1.0 + 1e-12), 1e-12);
    let t = run.exhausted.expect("runs out");
    let exact = trunk.length * trunk.length / psi;
    // A larger sample (trunk and 40 % of the branches): the balance at the end.
    let half = network.run(&targets, 1000.0, 1.4 * volume, 1e-12);
    let balance = rel(half.uptake + half.evaporated, 1.4 * volume);
    println!("network sample: runs out at {t} s ({exact} exact), balance {balance:.2e}, wet {:?}", half.wet);
    // Measured: 2e-12 on the time (the event located to 1e-12) and 9e-14 on the balance;
    // bounds 1e-9, the issue's.
    assert!(rel(t, exact) < 1e-9 && balance < 1e-9, "{t} vs {exact}, {balance}");
    assert!(run.wet[1] < 1e-6 * network.edges[1].segment.length, "{:?}", run.wet);
    assert_eq!(half.wet[1], half.wet[2]);
}
