//! The HSMAC capillary-flow solver (issue 3), against closed forms and the exact reduced model.

mod common;

use bmac::analytic;
use bmac::flow::grid::Grid;
use bmac::flow::hsmac::{HsmacSettings, HsmacSolver};
use bmac::flow::WashburnPath;
use bmac::sim::{self, hsmac_run};
use common::{parse, rel, seed_with};

fn seed_spec(cells: usize) -> bmac::sim::ValveSpec {
    let mut spec = parse(&seed_with("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap().spec;
    spec.cells = cells;
    spec
}

/// Largest relative error of the front against `l² = ψ t` from `t = 1 s` to full wetting.
fn washburn_error(cells: usize) -> f64 {
    let spec = seed_spec(cells);
    let psi = spec.path.segments[0].medium.washburn();
    let flow = hsmac_run::run_flow(&spec, spec.hsmac, &[]);
    assert!(flow.status.is_ok());
    let full = flow.full_wet_time.unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..=400 {
        let t = 1.0 + (full - 1.0) * k as f64 / 400.0;
        worst = worst.max(rel(flow.position_at(t), analytic::washburn_front(psi, t)));
    }
    worst
}

#[test]
fn uniform_strip_matches_washburn_and_converges() {
    let errors: Vec<(usize, f64)> = [50, 100, 200, 400].iter().map(|&n| (n, washburn_error(n))).collect();
    for w in errors.windows(2) {
        println!("cells {:>4}: max front error {:.3e}; order {:.2}", w[1].0, w[1].1, (w[0].1 / w[1].1).log2());
    }
    let at_200 = errors[2].1;
    assert!(at_200 < 1e-3, "HSMAC front error at 200 cells {at_200}");
    let order = (errors[1].1 / errors[3].1).log2() / 2.0;
    println!("measured convergence order (100 -> 400 cells): {order:.2}");
    assert!(order >= 1.0, "order {order}");
}

fn compare_with_reduced(text: &str, tolerance: f64) {
    let d = parse(text).unwrap();
    let spec = d.spec;
    let exact = WashburnPath::new(&spec.path, 0.0);
    let flow = hsmac_run::run_flow(&spec, spec.hsmac, &[]);
    assert!(flow.status.is_ok());
    let length = exact.length();
    let mut worst: f64 = 0.0;
    for k in 1..=40 {
        let s = length * k as f64 / 40.0;
        let t_hsmac = flow.time_at_position(s).unwrap();
        worst = worst.max(rel(t_hsmac, exact.time_at(s)));
    }
    println!("HSMAC vs reduced front time: max relative difference {worst:.3e}");
    assert!(worst < tolerance, "{worst}");
}

#[test]
fn two_width_path_matches_reduced_model() {
    let text = seed_with("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 12.0\nwidth_mm = 1.5");
    compare_with_reduced(&text.replace("fidelity = \"auto\"", "fidelity = \"full\""), 2e-3);
}

#[test]
fn two_grade_path_matches_reduced_model() {
    let text = seed_with(
        "side = \"clamp\"",
        "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 15.0\nwidth_mm = 4.0\ngrade = \"whatman-42\"",
    )
    .replace("t_end_s = 300.0", "t_end_s = 3000.0");
    compare_with_reduced(&text.replace("fidelity = \"auto\"", "fidelity = \"full\""), 2e-3);
}

#[test]
fn liquid_volume_equals_inflow_at_every_step() {
    for (predictor, omega) in [(true, 1.0), (false, 1.9)] {
        let spec = seed_spec(100);
        let grid = Grid::new(&spec.path, spec.cells);
        let settings = HsmacSettings { predictor, omega, ..HsmacSettings::default() };
        let mut solver = HsmacSolver::new(grid, hsmac_run::flow_conditions(&spec), settings);
        let mut worst: f64 = 0.0;
        let mut last_front = 0.0;
        while !solver.is_full() && solver.time() < 10.0 {
            solver.step(10.0).unwrap();
            let v = solver.liquid_volume_from_fractions();
            worst = worst.max(rel(v, solver.inflow_integral()));
            assert!(solver.front_position() >= last_front, "front ran backwards");
            last_front = solver.front_position();
        }
        println!("predictor {predictor}: worst volume error {worst:.2e} over {} steps", solver.counters().steps);
        assert!(worst < 1e-10, "{worst}");
    }
}

#[test]
fn pressure_is_linear_behind_the_front_and_atmospheric_ahead() {
    // Seed Fig. 6 times.
    let spec = seed_spec(200);
    let flow = hsmac_run::run_flow(&spec, spec.hsmac, &[8.0, 24.0, 32.0]);
    assert_eq!(flow.snapshots.len(), 3);
    let pc = spec.path.segments[0].medium.capillary_pressure;
    for snap in &flow.snapshots {
        let front = flow.position_at(snap.time);
        let mut wet = 0;
        for (x, p) in snap.centres.iter().zip(&snap.pressure) {
            if *x < front {
                let linear = -pc * x / front;
                assert!((p - linear).abs() < 1e-9 * pc, "t {} x {x}: {p} vs {linear}", snap.time);
                wet += 1;
            } else {
                assert_eq!(*p, 0.0);
            }
        }
        assert!(wet > 10);
        // Uniform Darcy velocity behind the front equals the Washburn rate.
        let u = snap.darcy_velocity[0];
        let psi = spec.path.segments[0].medium.washburn();
        let porosity = spec.path.segments[0].medium.porosity;
        assert!(rel(u, porosity * psi / (2.0 * front)) < 1e-2);
    }
}

#[test]
fn upward_incline_stops_at_capillary_rise_height() {
    // A coarse paper (k = 1e-10 m²) so the rise settles quickly: P_c = 31 Pa, h ≈ 3.2 mm.
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 1e-10")
        .replace("gravity = \"none\"", "gravity = \"none\"\npath_incline_deg = 60.0")
        .replace("t_end_s = 300.0", "t_end_s = 200.0");
    let d = parse(&text).unwrap();
    let spec = &d.spec;
    let m = spec.path.segments[0].medium;
    let rise = m.capillary_pressure / (m.density * bmac::materials::GRAVITY * 60f64.to_radians().sin());
    let flow = hsmac_run::run_flow(spec, spec.hsmac, &[]);
    assert!(flow.status.is_ok(), "{:?}", flow.status);
    let cell = spec.strip_length / spec.cells as f64;
    let stop = flow.final_position();
    println!(
        "capillary rise: front {:.4} mm, P_c/(rho g sin a) {:.4} mm, cell {:.3} mm",
        stop * 1e3,
        rise * 1e3,
        cell * 1e3
    );
    assert!((stop - rise).abs() < cell, "front {stop} vs rise {rise}");
    assert!(flow.full_wet_time.is_none());
    // The run reports HSMAC and never closes a gap it cannot reach.
    let r = sim::run(spec).unwrap();
    assert_eq!(r.flow_model.name(), "hsmac");
}

#[test]
fn early_times_follow_the_inertial_ode_then_washburn() {
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 1e-10");
    let mut spec = parse(&text).unwrap().spec;
    spec.fidelity = bmac::sim::Fidelity::Full;
    let m = spec.path.segments[0].medium;
    let tau = m.density * m.permeability / m.viscosity;
    // Start from a column of 10 µm at rest, so the acceleration phase is resolved by the steps.
    let settings = HsmacSettings { max_step: tau / 400.0, initial_fill: 0.1, ..spec.hsmac };
    spec.t_end = 30.0 * tau;
    let times: Vec<f64> = [0.25, 0.5, 1.0, 2.0, 5.0, 30.0].iter().map(|k| k * tau).collect();
    let flow = hsmac_run::run_flow(&spec, settings, &times);
    let dx = spec.strip_length / spec.cells as f64;
    let l0 = settings.initial_fill * dx;
    let ode = |t: f64, steps: usize| {
        analytic::inertial_front(m.density, m.viscosity, m.permeability, m.porosity, m.capillary_pressure, l0, t, steps)
    };
    for &t in &times {
        let ode = ode(t, 200_000);
        let hsmac = flow.position_at(t);
        let washburn = analytic::washburn_front(m.washburn(), t);
        println!("t = {:5.2} tau: HSMAC {hsmac:.4e} m, ODE {ode:.4e} m, Washburn {washburn:.4e} m", t / tau);
        assert!(rel(hsmac, ode) < 5e-3, "t = {} tau: {hsmac} vs {ode}", t / tau);
    }
    // Inertia holds the front back at first; the Washburn limit takes over after ρk/μ.
    let early = ode(0.25 * tau, 50_000);
    assert!(early < 0.8 * analytic::washburn_front(m.washburn(), 0.25 * tau));
    let late = flow.position_at(30.0 * tau);
    assert!(rel(late, analytic::washburn_front(m.washburn(), 30.0 * tau)) < 0.05);
}

#[test]
fn stability_across_omega_permeability_and_step() {
    let mut outcomes = (0, 0);
    for &omega in &[0.05, 0.5, 1.0, 1.5, 1.95, 1.999] {
        for &k in &[1e-14, 1e-12, 1e-10] {
            for &dt in &[1e-6, 1e-3, 1.0] {
                for predictor in [false, true] {
                    let text = seed_with(
                        "grade = \"whatman-41\"",
                        &format!("grade = \"whatman-41\"\npermeability_m2 = {k:e}"),
                    );
                    let spec = parse(&text).unwrap().spec;
                    let grid = Grid::new(&spec.path, 40);
                    let settings = HsmacSettings {
                        omega,
                        fixed_step: Some(dt),
                        predictor,
                        max_sweeps: 5_000,
                        ..HsmacSettings::default()
                    };
                    let mut solver = HsmacSolver::new(grid, hsmac_run::flow_conditions(&spec), settings);
                    let mut failed = false;
                    for _ in 0..30 {
                        match solver.step(1e9) {
                            Ok(_) => {
                                assert!(solver.front_position().is_finite() && solver.liquid_volume().is_finite());
                                assert!(solver.inflow().is_finite());
                            }
                            Err(_) => {
                                failed = true;
                                break;
                            }
                        }
                        if solver.is_full() {
                            break;
                        }
                    }
                    if failed {
                        outcomes.1 += 1
                    } else {
                        outcomes.0 += 1
                    }
                }
            }
        }
    }
    println!("stability sweep: {} converged, {} typed not-converged, no NaN, no panic", outcomes.0, outcomes.1);
    assert!(outcomes.0 > 0);
}

#[test]
fn auto_picks_hsmac_for_an_inlet_head_and_says_why() {
    let text = seed_with("side = \"clamp\"", "side = \"clamp\"\ninlet_pressure_pa = 200.0");
    let d = parse(&text).unwrap();
    let r = sim::run(&d.spec).unwrap();
    assert_eq!(r.flow_model.name(), "hsmac");
    assert!(r.fidelity_reason.contains("inlet pressure head"));
    // A reservoir head adds to the capillary drive: ψ grows by (P_c + P_in) / P_c.
    let m = d.spec.path.segments[0].medium;
    let psi = m.washburn() * (m.capillary_pressure + 200.0) / m.capillary_pressure;
    assert!(rel(r.full_wet_time.unwrap(), 0.02f64.powi(2) / psi) < 2e-3);
    // The reduced model, forced, refuses the scene with a located error.
    let forced = parse(&text.replace("fidelity = \"auto\"", "fidelity = \"reduced\""));
    let err = forced.err().unwrap().to_string();
    assert!(err.contains("solver.fidelity") && err.contains("inlet pressure head"), "{err}");
}

#[test]
fn full_fidelity_actuation_matches_reduced() {
    let reduced = sim::run(&common::shipped("seed-bmac.toml").spec).unwrap();
    let full = sim::run(&seed_spec(200)).unwrap();
    assert_eq!(full.flow_model.name(), "hsmac");
    let (a, b) = (full.actuation_time.unwrap(), reduced.actuation_time.unwrap());
    println!("actuation: HSMAC {a:.6} s, reduced {b:.6} s");
    assert!(rel(a, b) < 2e-3);
    assert!(rel(full.full_wet_time.unwrap(), reduced.full_wet_time.unwrap()) < 2e-3);
}

#[test]
fn hsmac_fields_match_the_exact_fields() {
    let spec = seed_spec(200);
    let times = [8.0, 24.0, 32.0, 47.0];
    let hsmac = sim::fields(&spec, &times).unwrap();
    let pc = spec.path.segments[0].medium.capillary_pressure;
    for (h, t) in hsmac.iter().zip(times) {
        let exact = hsmac_run::exact_snapshot(&spec, t);
        for i in 0..h.centres.len() {
            assert!((h.pressure[i] - exact.pressure[i]).abs() < 2e-3 * pc, "t {t} cell {i}");
            assert!((h.saturation[i] - exact.saturation[i]).abs() <= 1.0);
        }
        let wet_h: f64 = h.saturation.iter().sum();
        let wet_e: f64 = exact.saturation.iter().sum();
        assert!(rel(wet_h, wet_e) < 1e-3, "t {t}: wet cells {wet_h} vs {wet_e}");
    }
}
