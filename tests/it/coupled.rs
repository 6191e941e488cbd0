//! The coupled HSMAC–FDM model (issue 4): against the reduced model, the seed's trends,
//! dynamics, and buckling.

use crate::common;

use bmac::analytic;
use bmac::beam::dynamics::Newmark;
use bmac::beam::fdm::{self, NodalBeam, SolveTerms, StripShape};
use bmac::beam::stability;
use bmac::beam::statics::StaticSolver;
use bmac::beam::{ProfilePiece, StripProfile};
use bmac::materials::section::seed_groups;
use bmac::materials::section::{BilayerSection, Layer};
use bmac::sim::{self, strip::StripModel, BeamModel};
use common::{parse, rel, seed_with, shipped};

fn full_seed() -> bmac::sim::ValveSpec {
    parse(&seed_with("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap().spec
}

#[test]
fn coupled_matches_reduced_on_the_seed() {
    let reduced = sim::run(&shipped("seed-bmac.toml").spec).unwrap();
    let full = sim::run(&full_seed()).unwrap();
    assert_eq!(full.beam_model, BeamModel::FdmQuasiStatic);
    assert!(full.status.is_ok());
    let (ta, tr) = (full.actuation_time.unwrap(), reduced.actuation_time.unwrap());
    println!(
        "coupled: actuation {ta:.6} s (reduced {tr:.6} s), max travel {:.6} mm (reduced {:.6} mm), {} beam solves",
        full.tip_travel_max * 1e3,
        reduced.tip_travel_max * 1e3,
        full.counters.beam_solves
    );
    // Measured 4.56e-6 (the HSMAC front at 200 cells; 1.0e-4 with the older front, BENCHMARKS.md), bound at 10x; the
    // travel differs by the fluid-conveying compression that only the full model has (measured
    // 1.1e-8; the model choice estimates 1.3e-8 for it), both strips being exact arcs otherwise.
    assert!(rel(ta, tr) < 4.5e-5, "{}", rel(ta, tr));
    let dz = rel(full.tip_travel_max, reduced.tip_travel_max);
    assert!(full.tip_travel_max >= reduced.tip_travel_max && dz < 3e-8, "{dz:e}");
    // Tip feed too.
    let tip =
        parse(&seed_with("side = \"clamp\"", "side = \"tip\"").replace("fidelity = \"auto\"", "fidelity = \"full\""))
            .unwrap();
    let full_tip = sim::run(&tip.spec).unwrap();
    // Brief, section 4: 17.0 s, on the mid-plane (the reduced model: 17.032 s); the tip's
    // facing corner closes at 17.1375 s (tools/reference/facing_corner.json).
    assert!(rel(full_tip.actuation_time.unwrap(), 17.1375) < 1e-3, "{:?}", full_tip.actuation_time);
}

#[test]
fn finite_difference_beam_reproduces_table3_like_the_exact_arcs() {
    // The dynamic mode's finite-difference beam, solved statically at each Table 3 wetted
    // length, integrates the sharp profile in exact arcs: it matches the reduced model.
    let spec = full_seed();
    let strip = StripModel::new(&spec);
    let fdm_front = |l_mm: f64| {
        let profile = strip.profile(l_mm * 1e-3, 0.0);
        let beam = NodalBeam::new(&profile, 200);
        let sol = fdm::solve(&beam, &SolveTerms::default()).unwrap();
        StripShape::new(&profile, &beam, &sol).pose_at(strip.front_arc(l_mm * 1e-3)).z * 1e3
    };
    let rms = analytic::table3_rms(fdm_front);
    let model = sim::ReducedModel::new(&spec);
    let rms_reduced = analytic::table3_rms(|l_mm| model.travel(l_mm * 1e-3).unwrap().front_point * 1e3);
    println!("Table 3 RMS: finite-difference beam {rms:.9} mm, reduced {rms_reduced:.9} mm");
    assert!((rms - rms_reduced).abs() <= 1e-9, "{}", (rms - rms_reduced).abs());
    assert!((rms_reduced - 0.0777).abs() < 5e-4, "{rms_reduced}");
}

#[test]
fn coupled_with_gravity_matches_the_reduced_model() {
    let text = seed_with("gravity = \"none\"", "gravity = \"toward-tape\"");
    let reduced = sim::run(&parse(&text).unwrap().spec).unwrap();
    let full = sim::run(&parse(&text.replace("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap().spec).unwrap();
    println!("gravity: coupled {:?} s, reduced {:?} s", full.actuation_time, reduced.actuation_time);
    // The same quasi-static strip; only the HSMAC front differs (measured 4.88e-6), bound at 10x.
    assert!(rel(full.actuation_time.unwrap(), reduced.actuation_time.unwrap()) < 4.5e-5);
    assert!(rel(full.tip_travel_max, reduced.tip_travel_max) < 1e-6);
}

/// Full-wet tip travel of the seed strip with the strip's wet state built by `section`.
fn uniform_travel(section: BilayerSection, length: f64) -> f64 {
    let profile = StripProfile::new(vec![ProfilePiece {
        length,
        eigencurvature: section.eigencurvature,
        rigidity: section.bending_rigidity,
        mass: 1e-3,
        load: 0.0,
        load_along: 0.0,
        compression: 0.0,
    }]);
    let beam = NodalBeam::new(&profile, 200);
    let sol = fdm::solve(&beam, &SolveTerms::default()).unwrap();
    StripShape::new(&profile, &beam, &sol).pose_at(length).z
}

#[test]
fn seed_parametric_trends() {
    let spec = full_seed();
    let lam = spec.laminate;
    let l = spec.strip_length;
    let tape = Layer { modulus: lam.tape.modulus, thickness: lam.tape.thickness, eigenstrain: 0.0 };
    let paper = |modulus: f64, strain: f64| Layer { modulus, thickness: lam.paper.thickness, eigenstrain: strain };
    let eps = lam.paper.hygro_strain_max;

    // Fig. 10: strain loading 0, 0.2, …, 1 × ε.
    let fig10: Vec<f64> = (0..=5)
        .map(|k| {
            uniform_travel(BilayerSection::new(tape, paper(lam.paper.modulus_wet, eps * k as f64 / 5.0), lam.width), l)
        })
        .collect();
    println!(
        "Fig. 10 travel (mm) for 0..1 x strain: {:?}",
        fig10.iter().map(|x| format!("{:.3}", x * 1e3)).collect::<Vec<_>>()
    );
    assert_eq!(fig10[0], 0.0);
    assert!(fig10.windows(2).all(|w| w[1] > w[0]));

    // Fig. 12: saturation through ε_h (modulus held wet); Fig. 13: through the falling modulus.
    let sat = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
    let fig12: Vec<f64> = sat
        .iter()
        .map(|&a| {
            uniform_travel(
                BilayerSection::new(
                    tape,
                    paper(lam.paper.modulus_wet, lam.paper.hygro_strain_at(a, &lam.fluid)),
                    lam.width,
                ),
                l,
            )
        })
        .collect();
    let fig13: Vec<f64> = sat
        .iter()
        .map(|&a| uniform_travel(BilayerSection::new(tape, paper(lam.paper.modulus_at(a), eps), lam.width), l))
        .collect();
    println!(
        "Fig. 12 travel (mm) vs saturation via strain: {:?}",
        fig12.iter().map(|x| format!("{:.3}", x * 1e3)).collect::<Vec<_>>()
    );
    println!(
        "Fig. 13 travel (mm) vs saturation via modulus: {:?}",
        fig13.iter().map(|x| format!("{:.3}", x * 1e3)).collect::<Vec<_>>()
    );
    assert!(fig12.windows(2).all(|w| w[1] > w[0]));
    assert!(fig13.windows(2).all(|w| w[1] > w[0]));

    // Fig. 11: dynamic pressure scale. Mid-wetting, where the front moves at ψ/(2l).
    let wetted = 0.01;
    let m = spec.path.segments[0].medium;
    let flux = m.porosity * m.washburn() / (2.0 * wetted) * lam.width * lam.paper.thickness;
    let travel_at = |scale: f64| {
        let mut s = spec.clone();
        s.dynamic_pressure_scale = scale;
        let strip = StripModel::new(&s);
        StaticSolver::new(200).solve(&strip.profile(wetted, flux)).unwrap().pose_at(strip.length).z
    };
    let static_travel = travel_at(0.0);
    let scales = [1e-4, 1e-3, 1e-2, 1e-1, 1.0, 1e3, 1e5];
    let fig11: Vec<f64> = scales.iter().map(|&s| travel_at(s)).collect();
    for (s, t) in scales.iter().zip(&fig11) {
        println!(
            "Fig. 11 scale {s:>7.0e}: travel {:.9} mm, minus static {:.3e} mm",
            t * 1e3,
            (t - static_travel) * 1e3
        );
    }
    assert!(fig11.windows(2).all(|w| w[1] >= w[0]), "travel must grow with the dynamic pressure");
    assert!(fig11[6] > fig11[0]);
    // As the pressure falls, the travel settles on the static value (linear response).
    let (d5, d6) = (fig11[5] - static_travel, fig11[6] - static_travel);
    assert!(d5 > 0.0 && rel(d6 / d5, 100.0) < 0.05, "{d5} {d6}");
    assert!((fig11[0] - static_travel).abs() <= 1e-12 * static_travel + d5 * 1e-6);
}

fn uniform_beam(rigidity: f64, mass: f64, eigencurvature: f64, compression: f64) -> (StripProfile, NodalBeam) {
    let profile = StripProfile::new(vec![ProfilePiece {
        length: 0.02,
        eigencurvature,
        rigidity,
        mass,
        load: 0.0,
        load_along: 0.0,
        compression,
    }]);
    let beam = NodalBeam::new(&profile, 200);
    (profile, beam)
}

#[test]
fn first_natural_frequency_from_the_dynamic_mode() {
    let (ei, m) = (3.8e-7, 1.4e-3);
    let omega = analytic::cantilever_first_frequency(ei, m, 0.02);
    let period = 2.0 * std::f64::consts::PI / omega;
    let (_, beam) = uniform_beam(ei, m, 0.0, 0.0);
    let start = fdm::solve(&beam, &SolveTerms { tip_force: 1e-5, ..SolveTerms::default() }).unwrap();
    let mut nm = Newmark::at_rest(start.deflection, period / 200.0, 0.0);
    let mut crossings = Vec::new();
    let mut prev = *nm.deflection.last().unwrap();
    let mut t = 0.0;
    while crossings.len() < 7 {
        nm.step(&beam, &SolveTerms::default()).unwrap();
        t += nm.dt;
        let now = *nm.deflection.last().unwrap();
        if prev > 0.0 && now <= 0.0 || prev < 0.0 && now >= 0.0 {
            crossings.push(t - nm.dt * now / (now - prev));
        }
        prev = now;
    }
    let measured = 3.0 * 2.0 * std::f64::consts::PI / (crossings[6] - crossings[0]);
    println!("first frequency: dynamic {measured:.4} rad/s, closed form {omega:.4} rad/s");
    // The beam's own modal estimate is exact for a uniform strip.
    let modal = bmac::beam::modal::first_frequency(&uniform_beam(ei, m, 0.0, 0.0).0);
    println!("Rayleigh quotient {modal:.6} rad/s");
    assert!(rel(modal, omega) < 1e-9, "{modal} vs {omega}");
    // Measured 0.09 % (HHT-α at 200 steps a period, 200 nodes).
    assert!(rel(measured, omega) < 2e-3);
}

#[test]
fn dynamic_mode_rings_down_to_the_quasi_static_shape() {
    let (ei, m, kappa) = (3.8e-7, 1.4e-3, 43.16);
    let omega = analytic::cantilever_first_frequency(ei, m, 0.02);
    let period = 2.0 * std::f64::consts::PI / omega;
    let (profile, beam) = uniform_beam(ei, m, kappa, 0.0);
    let quasi = fdm::solve(&beam, &SolveTerms::default()).unwrap();
    let target = StripShape::new(&profile, &beam, &quasi).pose_at(0.02).z;
    // A step of saturation: straight and at rest, then suddenly wet.
    let zeta = 0.05;
    let mut nm =
        Newmark::at_rest(vec![0.0; beam.nodes()], period / 40.0, bmac::beam::dynamics::damping_per_mass(zeta, omega));
    let mut peak: f64 = 0.0;
    let mut last = None;
    for _ in 0..(40 * 40) {
        let sol = nm.step(&beam, &SolveTerms::default()).unwrap();
        let z = StripShape::new(&profile, &beam, &sol).pose_at(0.02).z;
        peak = peak.max(z);
        last = Some(z);
    }
    let z = last.unwrap();
    println!(
        "ring-down: overshoot peak {:.4} mm, after 40 periods {:.6} mm, quasi-static {:.6} mm",
        peak * 1e3,
        z * 1e3,
        target * 1e3
    );
    assert!(peak > 1.5 * target, "a suddenly applied curvature overshoots");
    assert!(rel(z, target) < 1e-4);
}

#[test]
fn buckling_detected_within_one_percent_of_euler() {
    let ei = 3.8e-7;
    let critical = analytic::cantilever_buckling_load(0.02, ei);
    let (_, reference) = uniform_beam(ei, 1e-3, 0.0, 0.0);
    let sign = fdm::solve(&reference, &SolveTerms::default()).unwrap().info.det_sign;
    let mut trigger = None;
    for k in 0..=400 {
        let p = critical * (0.9 + 0.2 * k as f64 / 400.0);
        let (_, beam) = uniform_beam(ei, 1e-3, 43.16, p);
        let sol = fdm::solve(&beam, &SolveTerms::default()).unwrap();
        if stability::check(&beam, &sol.info, sign).is_err() {
            trigger = Some(p);
            break;
        }
    }
    let p = trigger.expect("buckling detected");
    println!("buckling flagged at {:.4} of the Euler load", p / critical);
    assert!((p / critical - 1.0).abs() <= 0.01);

    // Through a design: compression past the limit gives a typed "unstable" status.
    let spec = full_seed();
    let dry_ei = spec.laminate.section_at(0.0).bending_rigidity.min(spec.laminate.section_at(1.0).bending_rigidity);
    let limit = analytic::cantilever_buckling_load(spec.strip_length, dry_ei);
    let dry_limit =
        analytic::cantilever_buckling_load(spec.strip_length, spec.laminate.section_at(0.0).bending_rigidity);
    let text = seed_with("[solver]", &format!("[load]\naxial_tension_n = {:e}\n\n[solver]", -1.02 * dry_limit));
    for fidelity in ["auto", "full"] {
        let t = text.replace("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\""));
        let r = sim::run(&parse(&t).unwrap().spec).unwrap();
        assert_eq!(r.status.name(), "unstable", "{fidelity}: {:?}", r.status);
        assert_eq!(r.status.kind(), Some("buckling"));
    }
    // Below it, the beam-column stiffens under tension and softens under compression.
    let travel_with = |n: f64| {
        let text = seed_with("[solver]", &format!("[load]\naxial_tension_n = {n:e}\n\n[solver]"));
        sim::run(&parse(&text).unwrap().spec).unwrap().tip_travel_max
    };
    let (tension, compression) = (travel_with(0.3 * limit), travel_with(-0.3 * limit));
    let free = sim::run(&full_seed()).unwrap().tip_travel_max;
    println!(
        "travel: tension {:.4} mm, free {:.4} mm, compression {:.4} mm",
        tension * 1e3,
        free * 1e3,
        compression * 1e3
    );
    assert!(tension < free && free < compression);
}

#[test]
fn seed_groups_use_the_bonded_section() {
    let spec = full_seed();
    let lam = spec.laminate;
    let g = seed_groups(&lam, spec.strip_length);
    // Closed form of the transformed two-layer section (parallel axes about the modulus-weighted
    // centroid): w [E₁h₁³/12 + E₂h₂³/12 + E₁h₁ E₂h₂ (h₁+h₂)² / (4 (E₁h₁ + E₂h₂))].
    let (e1, h1, e2, h2) = (lam.paper.modulus_wet, lam.paper.thickness, lam.tape.modulus, lam.tape.thickness);
    let bonded = lam.width
        * (e1 * h1.powi(3) / 12.0
            + e2 * h2.powi(3) / 12.0
            + e1 * h1 * e2 * h2 * (h1 + h2).powi(2) / (4.0 * (e1 * h1 + e2 * h2)));
    let unbonded = lam.width * (e1 * h1.powi(3) + e2 * h2.powi(3)) / 12.0;
    let ratio = g.bending_rigidity / g.unbonded_rigidity;
    println!(
        "r_F bonded / unbonded = {ratio:.4}; zeta {:.4e}, eta {:.4e} s^2, q {:.4e} 1/m",
        g.zeta, g.eta, g.fluid_load
    );
    assert!(rel(g.bending_rigidity, bonded) < 1e-12 && rel(g.unbonded_rigidity, unbonded) < 1e-12);
    // Brief, section 3: about 4x for the seed strip.
    assert!((ratio - 4.0).abs() < 0.1, "{ratio}");
}

#[test]
fn auto_runs_the_dynamic_beam_when_the_strip_wets_within_its_bending_periods() {
    // A very fast paper: the strip wets in 0.1 s, about two bending periods.
    let text = seed_with(
        "grade = \"whatman-41\"",
        "grade = \"whatman-41\"\nwashburn_mm2_per_s = 4000.0\npermeability_m2 = 1e-13",
    )
    .replace("fidelity = \"auto\"", "fidelity = \"full\"")
    .replace("t_end_s = 300.0", "t_end_s = 5.0");
    let dynamic = sim::run(&parse(&text).unwrap().spec).unwrap();
    let quasi =
        sim::run(&parse(&text.replace("[solver]", "[solver]\nbeam_mode = \"quasi-static\"")).unwrap().spec).unwrap();
    assert_eq!(dynamic.beam_model, BeamModel::FdmDynamic);
    assert_eq!(quasi.beam_model, BeamModel::FdmQuasiStatic);
    assert!(dynamic.status.is_ok() && quasi.status.is_ok());
    let (td, tq) = (dynamic.actuation_time.unwrap(), quasi.actuation_time.unwrap());
    println!(
        "fast strip: dynamic actuation {td:.5} s, max {:.3} mm; quasi-static {tq:.5} s, max {:.3} mm",
        dynamic.tip_travel_max * 1e3,
        quasi.tip_travel_max * 1e3
    );
    // The strip's inertia delays the closing and overshoots the static travel.
    assert!(td > tq);
    assert!(dynamic.tip_travel_max > 1.1 * quasi.tip_travel_max);
}

#[test]
fn compression_confined_near_the_clamp_is_not_buckling() {
    let ei = 3.8e-7;
    let critical = analytic::cantilever_buckling_load(0.02, ei);
    let piece = |length: f64, compression: f64| ProfilePiece {
        length,
        eigencurvature: 0.0,
        rigidity: ei,
        mass: 1e-3,
        load: 0.0,
        load_along: 0.0,
        compression,
    };
    // Twice the Euler load, but only over the first 0.2 mm: the mode hardly bends there.
    let profile = StripProfile::new(vec![piece(2e-4, 2.0 * critical), piece(0.02 - 2e-4, 0.0)]);
    let beam = NodalBeam::new(&profile, 200);
    assert!(stability::load_fraction(&beam) < 1e-3);
    // The same load over the whole strip is twice critical.
    let (_, uniform) = uniform_beam(ei, 1e-3, 0.0, 2.0 * critical);
    assert!((stability::load_fraction(&uniform) - 2.0).abs() < 1e-3);
}

#[test]
fn dynamics_are_negligible_for_the_seed_strip_with_gravity() {
    // Brief, section 3: the first mode (~23 Hz) is far faster than 48 s of wetting, so the
    // dynamic beam must agree with the quasi-static one, weight moment included.
    let text = seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")
        .replace("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 80")
        .replace("t_end_s = 300.0", "t_end_s = 60.0");
    let quasi = sim::run(&parse(&text).unwrap().spec).unwrap();
    let dynamic =
        sim::run(&parse(&text.replace("cells = 80", "cells = 80\nbeam_mode = \"dynamic\"")).unwrap().spec).unwrap();
    assert_eq!(dynamic.beam_model, BeamModel::FdmDynamic);
    assert!(dynamic.status.is_ok(), "{:?}", dynamic.status);
    let (td, tq) = (dynamic.actuation_time.unwrap(), quasi.actuation_time.unwrap());
    println!(
        "seed with gravity: dynamic {td:.5} s / {:.4} mm, quasi-static {tq:.5} s / {:.4} mm",
        dynamic.tip_travel_max * 1e3,
        quasi.tip_travel_max * 1e3
    );
    assert!(rel(td, tq) < 5e-3);
    assert!(rel(dynamic.tip_travel_max, quasi.tip_travel_max) < 5e-3);
}
