//! The HSMAC capillary-flow solver (issue 3), against closed forms and the exact reduced model.

use crate::common;

use bmac::analytic;
use bmac::flow::fields::exact_snapshot;
use bmac::flow::grid::Grid;
use bmac::flow::hsmac::{HsmacSettings, HsmacSolver};
use bmac::flow::WashburnPath;
use bmac::sim::{self, coupled};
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
    let (flow, status) = coupled::flow_only(&spec, &[]);
    assert!(status.is_ok());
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
    // Measured: 2.70e-6 at 200 cells (1.46e-5 at 100, 3.16e-7 at 400), the error bound at
    // below 10x that; order 2.77 from 100 to 400 cells (2.07, 2.44, 3.09 between neighbours),
    // bound 10 % under it (7.1e-5 and 1.7 with the older front, BENCHMARKS.md).
    let at_200 = errors[2].1;
    assert!(at_200 < 2.5e-5, "HSMAC front error at 200 cells {at_200}");
    let order = (errors[1].1 / errors[3].1).log2() / 2.0;
    println!("measured convergence order (100 -> 400 cells): {order:.2}");
    assert!(order >= 2.5, "order {order}");
}

fn compare_with_reduced(text: &str, tolerance: f64) {
    let d = parse(text).unwrap();
    let spec = d.spec;
    let exact = WashburnPath::new(&spec.path, 0.0);
    let (flow, status) = coupled::flow_only(&spec, &[]);
    assert!(status.is_ok());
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
        let mut solver = HsmacSolver::new(grid, coupled::flow_conditions(&spec), settings);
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
    let (flow, _) = coupled::flow_only(&spec, &[8.0, 24.0, 32.0]);
    assert_eq!(flow.snapshots.len(), 3);
    let pc = spec.path.segments[0].medium.capillary_pressure;
    let (m, area) = (spec.path.segments[0].medium, spec.path.segments[0].area());
    for snap in &flow.snapshots {
        let mut wet = 0;
        let front = flow.position_at(snap.time);
        // Linear from the inlet to the front, less the momentum the joining liquid takes there,
        // ρ Q²/(φ² A²) (1.7e-7 of P_c at 8 s); to round-off otherwise.
        let q = snap.darcy_velocity[0] * area;
        let joining = m.density * q * q / (m.porosity * m.porosity * area * area);
        for (x, p) in snap.centres.iter().zip(&snap.pressure) {
            if *x < front {
                let linear = -(pc - joining) * x / front;
                assert!((p - linear).abs() < 1e-9 * pc + joining, "t {} x {x}: {p} vs {linear}", snap.time);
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
    let (flow, status) = coupled::flow_only(spec, &[]);
    assert!(status.is_ok(), "{status:?}");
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
    // The reduced model stalls exactly at the rise height, says so, and never wets fully.
    let exact = WashburnPath::new(&spec.path, 0.0);
    assert!(rel(exact.reach(), rise) < 1e-12, "{} vs {rise}", exact.reach());
    let r = sim::run(spec).unwrap();
    assert!(r.full_wet_time.is_none() && r.status.is_ok());
    assert!(r.warnings.iter().any(|w| w.code == "front-stalls"), "{:?}", r.warnings);
    // After 200 s (60 relaxation times h²/ψ) the exact front is within 1e-6 of the height.
    assert!(rel(exact.position_at(200.0), rise) < 1e-6);
}

#[test]
fn early_times_follow_the_inertial_ode_then_washburn() {
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 1e-10");
    let mut spec = parse(&text).unwrap().spec;
    spec.fidelity = bmac::sim::Fidelity::Full;
    let m = spec.path.segments[0].medium;
    let tau = m.inertia_time();
    // Start from a column of 10 µm at rest, so the acceleration phase is resolved by the steps.
    spec.hsmac = HsmacSettings { max_step: tau / 400.0, initial_fill: 0.1, ..spec.hsmac };
    spec.t_end = 30.0 * tau;
    let times: Vec<f64> = [0.25, 0.5, 1.0, 2.0, 5.0, 30.0].iter().map(|k| k * tau).collect();
    let (flow, _) = coupled::flow_only(&spec, &times);
    let dx = spec.strip_length / spec.cells as f64;
    let l0 = spec.hsmac.initial_fill * dx;
    let ode = |t: f64, steps: usize| {
        analytic::inertial_front(m.density, m.viscosity, m.permeability, m.porosity, m.capillary_pressure, l0, t, steps)
    };
    let mut worst: f64 = 0.0;
    for &t in &times {
        let ode = ode(t, 200_000);
        let hsmac = flow.position_at(t);
        let washburn = analytic::washburn_front(m.washburn(), t);
        println!("t = {:5.2} tau: HSMAC {hsmac:.4e} m, ODE {ode:.4e} m, Washburn {washburn:.4e} m", t / tau);
        worst = worst.max(rel(hsmac, ode));
    }
    println!("worst relative difference to the inertial ODE: {worst:.2e}");
    // Measured 1.0e-3 (the step bound tau/400 limits it); 3x margin.
    assert!(worst < 3e-3, "{worst}");
    // Inertia holds the front back at first; the Washburn limit takes over after ρk/(μφ).
    let early = ode(0.25 * tau, 50_000);
    assert!(early < 0.8 * analytic::washburn_front(m.washburn(), 0.25 * tau));
    let late = flow.position_at(30.0 * tau);
    assert!(rel(late, analytic::washburn_front(m.washburn(), 30.0 * tau)) < 0.05);
}

/// Steps a 40-cell solver 30 times (or to full wetting); whether it stayed finite and converged.
fn stable_run(k: f64, omega: f64, dt: f64, predictor: bool) -> bool {
    let text = seed_with("grade = \"whatman-41\"", &format!("grade = \"whatman-41\"\npermeability_m2 = {k:e}"));
    let spec = parse(&text).unwrap().spec;
    let settings =
        HsmacSettings { omega, fixed_step: Some(dt), predictor, max_sweeps: 5_000, ..HsmacSettings::default() };
    let mut solver = HsmacSolver::new(Grid::new(&spec.path, 40), coupled::flow_conditions(&spec), settings);
    for _ in 0..30 {
        if solver.step(1e9).is_err() {
            return false;
        }
        assert!(solver.front_position().is_finite() && solver.liquid_volume().is_finite());
        assert!(solver.inflow().is_finite() && solver.inflow() >= 0.0);
        if solver.is_full() {
            break;
        }
    }
    true
}

#[test]
fn stability_across_omega_permeability_and_step() {
    // The predictor solves each correction exactly: it converges for every ω, permeability and
    // step. The literal sweeps are SOR on a 40-cell chain, whose convergence factor is close to
    // 1 far from the optimal ω = 2/(1 + sin(π/40)) ≈ 1.86: with a budget of 5 000 sweeps they
    // fail (with a typed error, never NaN) only for ω ≤ 0.5 or ω ≥ 1.99, and at ω = 0.5 only for
    // the longest step (where the inertance no longer damps the chain).
    let (mut literal_failed, mut total) = (Vec::new(), 0);
    for &omega in &[0.05, 0.5, 1.0, 1.5, 1.95, 1.999] {
        for &k in &[1e-14, 1e-12, 1e-10] {
            for &dt in &[1e-6, 1e-3, 1.0] {
                total += 1;
                assert!(stable_run(k, omega, dt, true), "predictor failed at omega {omega}, k {k}, dt {dt}");
                if !stable_run(k, omega, dt, false) {
                    literal_failed.push((omega, k, dt));
                }
            }
        }
    }
    println!("literal HSMAC: {} of {total} settings ran out of sweeps: {literal_failed:?}", literal_failed.len());
    assert!(literal_failed.iter().all(|(omega, _, dt)| *omega <= 0.05 || *omega >= 1.99 || *dt == 1.0));
    assert!(literal_failed.iter().all(|(omega, _, _)| *omega <= 0.5 || *omega >= 1.99), "{literal_failed:?}");
    assert_eq!(literal_failed.len(), 15, "{literal_failed:?}");
}

#[test]
fn inlet_head_is_exact_in_the_reduced_model_and_hsmac_agrees() {
    let text = seed_with("side = \"clamp\"", "side = \"clamp\"\ninlet_pressure_pa = 200.0");
    let d = parse(&text).unwrap();
    let r = sim::run(&d.spec).unwrap();
    // A reservoir head adds to the capillary drive: ψ grows by (P_c + P_in) / P_c.
    let m = d.spec.path.segments[0].medium;
    let psi = m.washburn() * (m.capillary_pressure + 200.0) / m.capillary_pressure;
    assert_eq!(r.flow_model.name(), "washburn-exact");
    assert!(rel(r.full_wet_time.unwrap(), 0.02f64.powi(2) / psi) < 1e-12);
    // HSMAC, forced, converges to it.
    let full = sim::run(&parse(&text.replace("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap().spec).unwrap();
    assert_eq!(full.flow_model.name(), "hsmac");
    let e = rel(full.full_wet_time.unwrap(), 0.02f64.powi(2) / psi);
    println!("inlet head: HSMAC full-wetting time error {e:.2e}");
    assert!(e < 1e-4, "{e}");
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
    let (flow, _) = coupled::flow_only(&spec, &times);
    let pc = spec.path.segments[0].medium.capillary_pressure;
    let exact_front = WashburnPath::new(&spec.path, 0.0);
    let fluid = (spec.laminate.fluid.viscosity, spec.laminate.fluid.density);
    for (h, t) in flow.snapshots.iter().zip(times) {
        let exact = exact_snapshot(&flow.grid, &exact_front, fluid, 0.0, t);
        let front_cell = h.saturation.iter().position(|a| *a < 1.0).unwrap_or(h.saturation.len());
        for i in 0..h.centres.len() {
            assert!((h.pressure[i] - exact.pressure[i]).abs() < 2e-3 * pc, "t {t} cell {i}");
            // Saturation is 1 behind and 0 ahead in both; they may differ in the front cell
            // and its neighbour only, by the front positions' difference.
            if i + 1 < front_cell || i > front_cell + 1 {
                assert_eq!(h.saturation[i], exact.saturation[i], "t {t} cell {i}");
            }
        }
        let wet_h: f64 = h.saturation.iter().sum();
        let wet_e: f64 = exact.saturation.iter().sum();
        let dx = spec.strip_length / spec.cells as f64;
        let front_gap = (flow.position_at(t) - exact_front.position_at(t)).abs() / dx;
        assert!((wet_h - wet_e).abs() <= front_gap + 1e-9, "t {t}: wet cells {wet_h} vs {wet_e}");
        assert!(rel(wet_h, wet_e) < 1e-3, "t {t}: wet cells {wet_h} vs {wet_e}");
    }
}

#[test]
fn inertial_start_converges_to_bosanquet_whatever_the_initial_length() {
    // A coarse paper (k = 5e-10 m², τ = ρk/(μφ) = 0.66 ms) and a 2 mm strip: the front reaches
    // 0.1 mm about 2.5 τ in (Washburn: 1.2 ms), where inertia still holds it back by a third.
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 5e-10")
        .replace("length_mm = 20.0", "length_mm = 2.0");
    let mut spec = parse(&text).unwrap().spec;
    spec.t_end = 0.05;
    let m = spec.path.segments[0].medium;
    let (psi, tau) = (m.washburn(), m.inertia_time());
    let (s, t_ref) = (1e-4, {
        // Bosanquet: the time at which l = 0.1 mm, by bisection of the closed form.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if analytic::bosanquet_front(psi, tau, mid) < 1e-4 {
                lo = mid
            } else {
                hi = mid
            }
        }
        hi
    });
    let arrival = |cells: usize, fill: f64| {
        let mut sp = spec.clone();
        sp.cells = cells;
        sp.hsmac.initial_fill = fill;
        coupled::flow_only(&sp, &[]).0.time_at_position(s).unwrap()
    };
    let errors: Vec<f64> = [100, 200, 400, 800].iter().map(|&n| rel(arrival(n, 1e-3), t_ref)).collect();
    println!("Bosanquet arrival at 0.1 mm {t_ref:.6e} s (Washburn {:.6e} s); HSMAC errors {errors:?}", s * s / psi);
    // Falls with the cells (measured order about 1), and the initial wet length does not matter.
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[3] < 2e-3, "{errors:?}");
    assert!(rel(arrival(400, 1e-2), arrival(400, 1e-3)) < 1e-3);
}

#[test]
fn inertial_delay_is_rho_k_over_mu_phi() {
    // Issue 19, item 8. The liquid's momentum per unit pore volume is `ρ u/φ` (`u` the Darcy
    // velocity), so Bosanquet's column `d(ρ l u/φ)/dt = P_c − μ l u/k` relaxes on
    // `τ = ρk/(μφ)` and reaches a length `l` at `t` with `l²/ψ = t − τ (1 − e^{−t/τ})`
    // (docs/model.md). tools/reference/statics.json, case 7: τ = 2.6566e-6 s for the seed's
    // paper (k = 2e-12 m², φ = 0.75).
    let seed = parse(&seed_with("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap().spec;
    let m = seed.path.segments[0].medium;
    let tau_seed = m.density * m.permeability / (m.viscosity * m.porosity);
    assert!(rel(tau_seed, 2.6565535595475715e-6) < 1e-12, "{tau_seed}");
    // A coarse paper (k = 5e-10 m², τ = 0.66 ms) and a 2 mm strip, so the delay is resolved.
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 5e-10")
        .replace("length_mm = 20.0", "length_mm = 2.0");
    let mut spec = parse(&text).unwrap().spec;
    spec.t_end = 0.05;
    spec.cells = 400;
    spec.hsmac.initial_fill = 1e-3;
    let m = spec.path.segments[0].medium;
    let (psi, tau) = (m.washburn(), m.density * m.permeability / (m.viscosity * m.porosity));
    let flow = coupled::flow_only(&spec, &[]).0;
    for s in [1e-4, 2e-4, 4e-4] {
        let t = flow.time_at_position(s).unwrap();
        // The delay behind Washburn, against the closed form's at the same time.
        let ratio = (t - s * s / psi) / (tau * (1.0 - (-t / tau).exp()));
        println!("l = {:.1} mm at {t:.4e} s = {:.2} tau: delay / closed form {ratio:.4}", s * 1e3, t / tau);
        // Measured within 1.4e-3 (400 cells); with τ = ρk/μ it was 0.788 at 0.1 mm.
        assert!((ratio - 1.0).abs() < 1e-2, "{ratio}");
    }
}
