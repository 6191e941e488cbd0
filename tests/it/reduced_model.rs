//! The exact reduced valve model (issue 2): bilayer curvature, Lucas–Washburn path front,
//! exact arcs, and the seed's reference numbers.

use crate::common;

use bmac::analytic;
use bmac::materials::section::{BilayerSection, Layer};
use bmac::sim::{self, FeedSide, ReducedModel};
use common::{parse, rel, seed_with, shipped};

#[test]
fn timoshenko_curvature_of_the_brief() {
    // Brief, section 4: κ = 43.16 m⁻¹ ± 0.05.
    let closed = analytic::timoshenko_curvature(20e6, 220e-6, 300e6, 58e-6, 0.008);
    assert!((closed - 43.16).abs() < 0.05, "closed form {closed}");
    let balance = BilayerSection::new(
        Layer { modulus: 300e6, thickness: 58e-6, eigenstrain: 0.0 },
        Layer { modulus: 20e6, thickness: 220e-6, eigenstrain: 0.008 },
        4e-3,
    );
    assert!(rel(balance.eigencurvature, closed) < 1e-12, "balance {} vs closed {closed}", balance.eigencurvature);
    println!(
        "Timoshenko curvature: closed form {closed:.6} 1/m, force-moment balance {:.6} 1/m",
        balance.eigencurvature
    );
}

#[test]
fn force_moment_balance_agrees_with_timoshenko_across_materials() {
    for &(ep, hp, et, ht, eps) in &[
        (286e6, 220e-6, 300e6, 58e-6, 0.008),
        (5e6, 340e-6, 1e9, 25e-6, 0.02),
        (20.85e6, 220e-6, 300e6, 58e-6, 0.001),
        (1e9, 100e-6, 1e6, 500e-6, 0.05),
    ] {
        let closed = analytic::timoshenko_curvature(ep, hp, et, ht, eps);
        let s = BilayerSection::new(
            Layer { modulus: et, thickness: ht, eigenstrain: 0.0 },
            Layer { modulus: ep, thickness: hp, eigenstrain: eps },
            1e-3,
        );
        assert!(rel(s.eigencurvature, closed) < 1e-12, "{ep} {hp}: {} vs {closed}", s.eigencurvature);
    }
}

#[test]
fn curvature_is_largest_where_ep_hp2_equals_et_ht2() {
    // Brief, section 4: the maximum over E_p lies at E_p h_p² = E_t h_t² (E_p ≈ 20.85 MPa).
    let k = |ep: f64| analytic::timoshenko_curvature(ep, 220e-6, 300e6, 58e-6, 0.008);
    let e_star = 300e6 * (58e-6f64 / 220e-6).powi(2);
    assert!((e_star / 1e6 - 20.85).abs() < 0.01);
    assert!(k(e_star) > k(e_star * 1.01) && k(e_star) > k(e_star * 0.99));
}

#[test]
fn seed_design_wet_curvature() {
    let d = shipped("seed-bmac.toml");
    let r = sim::run(&d.spec).unwrap();
    assert!((r.curvature_wet - 43.16).abs() < 0.05, "{}", r.curvature_wet);
}

#[test]
fn seed_table3_reproduced_without_fitting() {
    // The seed strip is fed at the clamp: Table 3 is the travel of the point at the front.
    let d = shipped("seed-bmac.toml");
    let model = ReducedModel::new(&d.spec);
    let rms = analytic::table3_rms(|l_mm| model.travel(l_mm * 1e-3).unwrap().front_point * 1e3);
    println!("seed Table 3 RMS (front point, clamp feed): {rms:.4} mm over 20 rows");
    assert!(rms <= 0.08, "RMS {rms} mm");
    // The same reading with the tip fed: the tip travel is the same arc.
    let tip = parse(&seed_with("side = \"clamp\"", "side = \"tip\"")).unwrap();
    let model_tip = ReducedModel::new(&tip.spec);
    let rms_tip = analytic::table3_rms(|l_mm| model_tip.travel(l_mm * 1e-3).unwrap().midplane * 1e3);
    println!("seed Table 3 RMS (tip, tip feed): {rms_tip:.4} mm");
    assert!((rms_tip - rms).abs() < 1e-9);
    // The clamp-fed tip does not fit (brief: RMS > 1 mm).
    let rms_wrong = analytic::table3_rms(|l_mm| model.travel(l_mm * 1e-3).unwrap().midplane * 1e3);
    assert!(rms_wrong > 1.0, "{rms_wrong}");
}

#[test]
fn washburn_uniform_strip_is_exact() {
    let d = shipped("seed-bmac.toml");
    let model = ReducedModel::new(&d.spec);
    let psi = d.spec.path.segments[0].medium.washburn();
    assert!(rel(psi, 8.344e-6) < 1e-12, "psi {psi}");
    for &t in &[0.01, 0.5, 1.0, 7.3, 20.0, 47.0] {
        let l = model.front().position_at(t);
        assert!(rel(l, analytic::washburn_front(psi, t)) < 1e-9, "t = {t}");
        assert!(rel(model.front().time_at(l), t) < 1e-9);
    }
    // Brief: the 20 mm strip wets in 47.9 s.
    assert!((model.front().full_wet_time() - 47.9).abs() < 0.05);
}

#[test]
fn washburn_two_width_path_matches_closed_form() {
    let text = seed_with("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 12.0\nwidth_mm = 1.5");
    let d = parse(&text).unwrap();
    let model = ReducedModel::new(&d.spec);
    let psi = 8.344e-6;
    for &s_mm in &[3.0, 12.0, 12.5, 20.0, 31.9] {
        let s = s_mm * 1e-3;
        let exact = analytic::two_width_time(psi, 12e-3, 1.5e-3, 4e-3, s);
        assert!(rel(model.front().time_at(s), exact) < 1e-9, "s = {s_mm} mm");
        assert!(rel(model.front().position_at(exact), s) < 1e-9, "s = {s_mm} mm");
    }
}

#[test]
fn other_fluids_scale_psi_by_sigma_cos_theta_over_mu() {
    let water = parse(&seed_with("water-20c", "water-20c")).unwrap();
    let ethanol = parse(&seed_with("water-20c", "ethanol-20c")).unwrap();
    let psi_w = water.spec.path.segments[0].medium.washburn();
    let psi_e = ethanol.spec.path.segments[0].medium.washburn();
    let expected = psi_w * (22.3 / 1.20) / (72.7 / 1.002);
    assert!(rel(psi_e, expected) < 1e-12);
    // Swelling scales by the fluid's factor: ethanol hardly curls the strip.
    let k_e = ethanol.spec.laminate.section_at(1.0).eigencurvature;
    let k_w = water.spec.laminate.section_at(1.0).eigencurvature;
    assert!(k_e < 0.2 * k_w);
}

#[test]
fn seed_closing_times_and_travel() {
    // Brief, section 4: 1.79 s fed at the clamp, 17.03 s fed at the tip (± 0.5 %); 8.11 mm: on
    // the mid-plane (the facing corner's are in tests/cli/facing_gap.rs).
    let mid = |spec: sim::ValveSpec| sim::ValveSpec { closing_point: sim::ClosingPoint::MidPlane, ..spec };
    let clamp = sim::run(&mid(shipped("seed-bmac.toml").spec)).unwrap();
    let t_clamp = clamp.actuation_time.unwrap();
    assert!(rel(t_clamp, 1.79) < 0.005, "{t_clamp}");
    assert!((clamp.tip_travel_max * 1e3 - 8.11).abs() < 0.005, "{}", clamp.tip_travel_max);
    let tip = sim::run(&mid(parse(&seed_with("side = \"clamp\"", "side = \"tip\"")).unwrap().spec)).unwrap();
    let t_tip = tip.actuation_time.unwrap();
    assert!(rel(t_tip, 17.03) < 0.005, "{t_tip}");
    assert!((tip.tip_travel_max * 1e3 - 8.11).abs() < 0.005);
    println!("seed actuation: clamp {t_clamp:.4} s, tip {t_tip:.4} s, max travel {:.4} mm", clamp.tip_travel_max * 1e3);
}

#[test]
fn actuation_time_is_a_root_to_1e6() {
    // The facing corner's travel at the actuation time equals the gap, and the closed form
    // agrees: the mid-plane's arc less h sin²(κl/2), h = 0.278 mm the laminate.
    let d = shipped("seed-bmac.toml");
    let model = ReducedModel::new(&d.spec);
    let r = sim::run(&d.spec).unwrap();
    let t = r.actuation_time.unwrap();
    let radius = 1.0 / r.curvature_wet;
    let travel = |t: f64| {
        let l = analytic::washburn_front(8.344e-6, t);
        analytic::clamp_fed_tip_travel(radius, 0.02, l) - 0.278e-3 * (0.5 * l / radius).sin().powi(2)
    };
    assert!(rel(travel(t), 3e-3) < 1e-9);
    assert!(travel(t * (1.0 - 1e-6)) < 3e-3 && travel(t * (1.0 + 1e-6)) > 3e-3);
    assert!(rel(model.sample(t).unwrap().tip_travel, 3e-3) < 1e-9);
}

#[test]
fn never_closes_when_gap_exceeds_travel() {
    let d = parse(&seed_with("gap_mm = 3.0", "gap_mm = 9.0")).unwrap();
    let r = sim::run(&d.spec).unwrap();
    assert!(!r.closes && r.actuation_time.is_none());
    assert!((r.midplane_travel_max * 1e3 - 8.11).abs() < 0.005);
    assert!((r.tip_travel_max * 1e3 - 8.061).abs() < 0.0005, "{}", r.tip_travel_max);
}

#[test]
fn t_end_bounds_the_events() {
    // Stopping at 1 s: the front is at √(ψ·1 s) and the valve has not closed yet.
    let d = parse(&seed_with("t_end_s = 300.0", "t_end_s = 1.0")).unwrap();
    let r = sim::run(&d.spec).unwrap();
    assert!(!r.closes && r.full_wet_time.is_none());
    let l = analytic::washburn_front(8.344e-6, 1.0);
    let expected = analytic::clamp_fed_tip_travel(1.0 / r.curvature_wet, 0.02, l);
    assert!(rel(r.midplane_travel_max, expected) < 1e-9);
    // The facing corner, h = 0.278 mm, the tip turned by κl.
    let corner = expected - 0.278e-3 * (0.5 * r.curvature_wet * l).sin().powi(2);
    assert!(rel(r.tip_travel_max, corner) < 1e-9);
}

#[test]
fn gravity_sag_of_dry_strip_matches_beam_theory() {
    // At zero wetted length the strip only sags: q L⁴ / 8 EI (tiny, so linear theory holds).
    let d = parse(&seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")).unwrap();
    let model = ReducedModel::new(&d.spec);
    let dry = d.spec.laminate.section_at(0.0);
    let q = d.spec.laminate.mass_per_length(0.0) * bmac::materials::GRAVITY;
    let exact = q * 0.02f64.powi(4) / (8.0 * dry.bending_rigidity);
    let sag = model.travel(0.0).unwrap().tip;
    assert!(rel(sag, exact) < 1e-3, "sag {sag} vs {exact}");
    let away = parse(&seed_with("gravity = \"none\"", "gravity = \"away-from-tape\"")).unwrap();
    let sag_away = ReducedModel::new(&away.spec).travel(0.0).unwrap().tip;
    assert!(rel(-sag_away, exact) < 1e-3);
}

#[test]
fn gravity_toward_tape_closes_sooner() {
    let none = sim::run(&shipped("seed-bmac.toml").spec).unwrap();
    let toward = sim::run(&parse(&seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")).unwrap().spec).unwrap();
    let away =
        sim::run(&parse(&seed_with("gravity = \"none\"", "gravity = \"away-from-tape\"")).unwrap().spec).unwrap();
    let (tn, tt, ta) = (none.actuation_time.unwrap(), toward.actuation_time.unwrap(), away.actuation_time.unwrap());
    assert!(tt < tn && tn < ta, "{tt} {tn} {ta}");
    assert!(toward.tip_travel_max > none.tip_travel_max && away.tip_travel_max < none.tip_travel_max);
}

#[test]
fn shipped_delay_designs_sequence_their_valves() {
    let a = sim::run(&shipped("assay-valve-a-wash.toml").spec).unwrap();
    let b = sim::run(&shipped("assay-valve-b-substrate.toml").spec).unwrap();
    let (ta, tb) = (a.actuation_time.unwrap(), b.actuation_time.unwrap());
    assert!(ta < tb, "valve A ({ta} s) must close before valve B ({tb} s)");
    assert_eq!(shipped("assay-valve-a-wash.toml").spec.feed_side, FeedSide::Clamp);
}

#[test]
fn loaded_events_from_the_interpolated_travel_are_the_sampled_ones() {
    // Issue 26: a loaded strip's events come from a degree-32 interpolant of its travel in the
    // wetted length (33 shapes) refined by exact shapes, instead of 129 samples and golden
    // sections. The sampled path stays as the reference: the actuation times and both maxima
    // agree to 1e-9, with about a quarter of the shapes (measured: 44 against 202 on the seed).
    let designs = [
        seed_with("gravity = \"none\"", "gravity = \"toward-tape\""),
        seed_with("gravity = \"none\"", "gravity = \"toward-tape\"").replace("side = \"clamp\"", "side = \"tip\""),
        seed_with("gravity = \"none\"", "gravity = \"away-from-tape\""),
        seed_with("gravity = \"none\"", "gravity = \"toward-tape\"\npath_incline_deg = 30.0"),
        seed_with("gravity = \"none\"", "gravity = \"toward-tape\"\npath_incline_deg = -90.0"),
        seed_with("gravity = \"none\"", "gravity = \"none\"\npath_incline_deg = 60.0"),
        std::fs::read_to_string(common::design_path("assay-valve-b-substrate.toml")).unwrap(),
    ];
    let mut worst: f64 = 0.0;
    for (i, text) in designs.iter().enumerate() {
        let spec = parse(text).unwrap().spec;
        for gap in [0.5e-3, 1e-3, 3e-3, 6e-3] {
            let model = ReducedModel::new(&spec);
            let fast = sim::reduced::events(&model, gap, spec.t_end);
            let shapes = model.evaluations.get();
            let reference = ReducedModel::new(&spec);
            let (t, max, midplane) = sim::reduced::sampled_events_reference(&reference, gap, spec.t_end);
            println!(
                "design {i}, gap {gap}: {:?} s vs {t:?} s; max {:.9e} vs {max:.9e}; mid-plane {:.9e} vs {midplane:.9e}; {shapes} shapes against {}",
                fast.actuation_time,
                fast.tip_travel_max,
                fast.midplane_travel_max,
                reference.evaluations.get()
            );
            assert_eq!(fast.actuation_time.is_some(), t.is_some(), "design {i}, gap {gap}");
            if let (Some(a), Some(b)) = (fast.actuation_time, t) {
                worst = worst.max(rel(a, b));
                assert!(rel(a, b) < 1e-9, "design {i}, gap {gap}: {a} vs {b}");
            }
            worst = worst.max(rel(fast.tip_travel_max, max)).max(rel(fast.midplane_travel_max, midplane));
            assert!(rel(fast.tip_travel_max, max) < 1e-9, "design {i}, gap {gap}");
            assert!(rel(fast.midplane_travel_max, midplane) < 1e-9, "design {i}, gap {gap}");
            assert!(
                shapes < reference.evaluations.get() / 2,
                "design {i}: {shapes} shapes, the interpolant was not used"
            );
        }
    }
    println!("worst relative difference {worst:.1e}");
}
