//! Named extremes of the stability envelope: the fewest and the most cells, a front exactly on a
//! node, a gap equal to the largest travel to 1e-12, a zero-length channel, no swelling at all,
//! and compression either side of buckling. Each is answered within the budget with the right
//! result, or refused up front.

use crate::common;

use bmac::sim::{self, BeamMode, Fidelity};
use common::{parse, rel, seed_with, shipped};

#[test]
fn ten_cells_answer_and_the_largest_runs_are_in_the_budget_or_refused() {
    let reduced = sim::run(&shipped("seed-bmac.toml").spec).unwrap();
    for fidelity in ["reduced", "full"] {
        let text = seed_with("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\"\ncells = 10"));
        let r = sim::run(&parse(&text).unwrap().spec).unwrap();
        assert!(r.status.is_ok(), "{fidelity}: {:?}", r.status);
        // Ten cells: the HSMAC front is 1e-2 off at worst (4.9e-3 measured at 25 cells).
        assert!(rel(r.actuation_time.unwrap(), reduced.actuation_time.unwrap()) < 3e-2, "{fidelity}");
    }
    let big = |mode: BeamMode| {
        let mut spec = shipped("seed-bmac.toml").spec;
        (spec.fidelity, spec.cells, spec.beam_nodes, spec.beam_mode) = (Fidelity::Full, 100_000, 100_000, mode);
        sim::plan(&spec, &sim::RunOptions::default()).map(|p| p.work)
    };
    assert!(big(BeamMode::QuasiStatic).unwrap() < 1e9);
    // The dynamic beam too, since its steps follow the transient (1 311 steps at 10 000 nodes,
    // as at 200; 1.9 s, most of it the flow): about 3e8 node-steps.
    assert!(big(BeamMode::Dynamic).unwrap() < 1e9);
    // A 20 000-cell quasi-static run answers (0.5 s at 10 000 cells on this machine).
    let text = seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 20000");
    let r = sim::run(&parse(&text).unwrap().spec).unwrap();
    assert!(rel(r.actuation_time.unwrap(), reduced.actuation_time.unwrap()) < 1e-5);
}

#[test]
fn a_front_exactly_on_a_node_is_continuous() {
    // 201 beam nodes on 20 mm: a node every 0.1 mm, so 10 mm wet puts the front on node 100.
    let text = seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")
        .replace("t_end_s = 300.0", "t_end_s = 300.0\ncells = 201");
    let model = sim::ReducedModel::new(&parse(&text).unwrap().spec);
    let on = model.travel(10e-3).unwrap();
    for d in [-1e-12, 1e-12, -1e-9, 1e-9] {
        let near = model.travel(10e-3 + d).unwrap();
        // The travel moves by its slope (about 0.5) times the shift, and no more.
        assert!((near.tip - on.tip).abs() <= 2.0 * d.abs() + 1e-15, "{d}: {} vs {}", near.tip, on.tip);
    }
}

#[test]
fn a_gap_equal_to_the_largest_travel_closes_within_1e_12() {
    let seed = shipped("seed-bmac.toml").spec;
    let max = sim::run(&seed).unwrap().tip_travel_max;
    let with_gap = |g: f64| sim::run(&sim::ValveSpec { gap: g, ..seed.clone() }).unwrap();
    let below = with_gap(max * (1.0 - 1e-12));
    assert!(below.closes && below.status.is_ok());
    // It closes where the facing corner peaks, just before full wetting: as the dry tail
    // shortens the tip keeps turning and its corner dips, so the peak is where
    // κl = atan(2(L − l)/h) (docs/model.md, "The gap"), at t = l²/ψ.
    let (kappa, h, length, psi) = (43.162372001738504, 0.278e-3, 0.02, 8.344e-6);
    let (mut lo, mut hi) = (0.0f64, length);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if kappa * mid < (2.0 * (length - mid)).atan2(h) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let peak = lo * lo / psi;
    assert!(peak < 0.99 * below.full_wet_time.unwrap());
    assert!(rel(below.actuation_time.unwrap(), peak) < 1e-5, "{:?} vs {peak}", below.actuation_time);
    let above = with_gap(max * (1.0 + 1e-12));
    assert!(!above.closes && above.actuation_time.is_none());
}

#[test]
fn a_zero_length_channel_is_no_channel() {
    let with = seed_with("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 0.0\nwidth_mm = 2.0");
    for fidelity in ["reduced", "full"] {
        let f = |t: &str| t.replace("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\"\ncells = 60"));
        let (a, b) = (
            sim::run(&parse(&f(&with)).unwrap().spec).unwrap(),
            sim::run(&parse(&f(&seed_with("side = \"clamp\"", "side = \"clamp\""))).unwrap().spec).unwrap(),
        );
        assert_eq!(a.actuation_time.map(f64::to_bits), b.actuation_time.map(f64::to_bits), "{fidelity}");
        assert_eq!(a.tip_travel_max.to_bits(), b.tip_travel_max.to_bits(), "{fidelity}");
    }
}

#[test]
fn no_swelling_never_closes_and_says_so() {
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\nhygro_strain_max = 0.0");
    for fidelity in ["auto", "full"] {
        let t = text.replace("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\"\ncells = 60"));
        let r = sim::run(&parse(&t).unwrap().spec).unwrap();
        assert!(r.status.is_ok() && !r.closes && r.actuation_time.is_none(), "{fidelity}");
        assert_eq!(r.curvature_wet, 0.0);
        assert!(r.tip_travel_max.abs() < 1e-12, "{fidelity}: {}", r.tip_travel_max);
    }
    let out = assert_cmd::Command::cargo_bin("bmac")
        .unwrap()
        .arg("run")
        .arg({
            let dir = std::env::temp_dir().join(format!("bmac-no-swelling-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join("d.toml");
            std::fs::write(&path, &text).unwrap();
            path
        })
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("never closes"));
}

#[test]
fn compression_either_side_of_buckling() {
    // The dry straight strip (behind a channel that keeps it dry for the run): π² EI/(4 L²) =
    // 12.880 mN (tools/reference/statics.py).
    let dry = |n: f64, fidelity: &str| {
        let text = seed_with("[solver]", &format!("[load]\naxial_tension_n = {n:e}\n\n[solver]"))
            .replace("t_end_s = 300.0", "t_end_s = 1.0")
            .replace("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\"\ncells = 60"))
            .replace("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 4.0");
        sim::run(&parse(&text).unwrap().spec).unwrap()
    };
    for fidelity in ["reduced", "full"] {
        assert!(dry(-0.99 * 1.2880118e-2, fidelity).status.is_ok(), "{fidelity}");
        assert_eq!(dry(-1.01 * 1.2880118e-2, fidelity).status.kind(), Some("buckling"), "{fidelity}");
    }
}
