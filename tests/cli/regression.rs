//! Regression tests, one per wrong or costly result of the correctness issue ("Numbers a
//! designer can trust"), each named after what it fixes and asserting an independent
//! reference value: a closed form, or the exact elastica and Washburn solutions of
//! `tools/reference/statics.py` (scipy, tolerance 1e-10, written without bmac's code), or the
//! HHT-α amplification matrix and closed-form responses of `tools/reference/hht_alpha.py`.
//! Tolerances are set from the measured error with a stated margin.

use crate::common;

use bmac::beam::dynamics::{sdof_step, Coefficients};
use bmac::sim::{self, Status};
use common::{parse, rel, seed_with};

/// The spec of design `text`, observed on the mid-plane (`ClosingPoint::MidPlane`): the
/// statics.py references give the mid-plane's travel, computed before the gap became the
/// clearance to the strip's facing surface.
fn midplane(text: &str) -> sim::ValveSpec {
    sim::ValveSpec { closing_point: sim::ClosingPoint::MidPlane, ..parse(text).unwrap().spec }
}

/// The seed design with `[load] axial_tension_n = n` and the given solver lines.
fn seed_with_axial(n: f64, solver: &str) -> String {
    seed_with("[solver]", &format!("[load]\naxial_tension_n = {n:e}\n\n[solver]\n{solver}"))
}

/// Item 1: the tip-fed strip behind two delay channels, still wetting at `t_end_s`.
fn two_channel_design(extra: &str) -> String {
    format!(
        r#"schema_version = 1
name = "two-channel"
[strip]
length_mm = 21.94
width_mm = 2.727
[paper]
grade = "whatman-41"
modulus_dry_mpa = 191.1
modulus_wet_mpa = 13.83
hygro_strain_max = 0.006853
hygro_strain_exponent = 1.0
[tape]
kind = "scotch-magic-810"
thickness_um = 95.04
modulus_mpa = 311.5
[fluid]
kind = "water-20c"
[feed]
side = "tip"
[[feed.channel]]
length_mm = 22.94
width_mm = 3.210
[[feed.channel]]
length_mm = 19.28
width_mm = 3.388
[valve]
gap_mm = 1.086
[solver]
t_end_s = 390.32
{extra}
"#
    )
}

#[test]
fn maximum_travel_includes_the_run_end() {
    // Reference (statics.py case 6): the front is still in the strip at t_end, where the tip
    // travel is largest: 3.8516472 mm; actuation at 301.47886 s.
    let (z_ref, t_ref) = (3.8516472e-3, 301.47886);
    let reduced = sim::run(&midplane(&two_channel_design(""))).unwrap();
    assert!(rel(reduced.tip_travel_max, z_ref) < 1e-7, "{}", reduced.tip_travel_max);
    assert!(rel(reduced.actuation_time.unwrap(), t_ref) < 1e-7);
    for (cells, bound) in [(200, 1e-4), (800, 1e-5)] {
        let text = two_channel_design(&format!("fidelity = \"full\"\ncells = {cells}"));
        let full = sim::run(&midplane(&text)).unwrap();
        let e = rel(full.tip_travel_max, z_ref);
        println!("full model, {cells} cells: max travel {:.6} mm, error {e:.2e}", full.tip_travel_max * 1e3);
        // Measured 3.1e-5 and 2.2e-6: the HSMAC front's error, falling with the cells.
        assert!(full.status.is_ok() && e < bound, "{e}");
    }
    // The dynamic mode too (its quasi-static error here is far below the budget).
    let text = two_channel_design("fidelity = \"full\"\nbeam_mode = \"dynamic\"\ncells = 60");
    let dynamic = sim::run(&midplane(&text)).unwrap();
    let e = rel(dynamic.tip_travel_max, z_ref);
    println!("dynamic, 60 cells: max travel {:.6} mm, error {e:.2e}", dynamic.tip_travel_max * 1e3);
    assert!(dynamic.status.is_ok() && e < 1e-3, "{e}");
}

#[test]
fn auto_runs_the_reduced_model_where_inertia_is_within_the_budget() {
    // A 1 mm strip of the seed's materials: τ = ρk/(μφ) = 2.66e-6 s against 0.12 s of wetting.
    let text = seed_with("length_mm = 20.0", "length_mm = 1.0");
    let r = sim::run(&parse(&text).unwrap().spec).unwrap();
    assert_eq!(r.flow_model.name(), "washburn-exact", "{}", r.fidelity_reason);
    // statics.py case 7: full wetting at 0.1198466 s (l² = ψ t).
    assert!(rel(r.full_wet_time.unwrap(), 0.1198466) < 1e-6);
    // A coarse paper where inertia matters: auto runs the full model; an explicit "reduced"
    // runs anyway and says what it neglects, with an estimate that bounds the real error.
    let coarse = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 5e-10")
        .replace("length_mm = 20.0", "length_mm = 2.0")
        .replace("gap_mm = 3.0", "gap_mm = 0.05");
    let auto = sim::run(&parse(&coarse).unwrap().spec).unwrap();
    assert_eq!(auto.flow_model.name(), "hsmac", "{}", auto.fidelity_reason);
    let forced =
        sim::run(&parse(&coarse.replace("fidelity = \"auto\"", "fidelity = \"reduced\"")).unwrap().spec).unwrap();
    assert_eq!(forced.flow_model.name(), "washburn-exact");
    let warning = forced.warnings.iter().find(|w| w.code == "inertia-neglected").expect("a warning");
    let estimate = warning.estimated_error.unwrap();
    let actual = rel(forced.actuation_time.unwrap(), auto.actuation_time.unwrap());
    println!("inertia: estimated {estimate:.2e}, HSMAC vs reduced actuation {actual:.2e}");
    assert!(estimate >= actual && estimate < 30.0 * actual, "estimate {estimate} vs {actual}");
}

#[test]
fn suction_beyond_the_capillary_pressure_never_wets() {
    // P_c = 1567.6 Pa for water in Grade 41: a suction of 2000 Pa holds the front at the inlet.
    let text = seed_with("side = \"clamp\"", "side = \"clamp\"\ninlet_pressure_pa = -2000.0");
    for fidelity in ["auto", "full"] {
        let r =
            sim::run(&parse(&text.replace("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\""))).unwrap().spec)
                .unwrap();
        assert!(r.status.is_ok(), "{fidelity}: {:?}", r.status);
        assert!(!r.closes && r.actuation_time.is_none() && r.full_wet_time.is_none());
        // HSMAC starts with 1e-3 of its first cell wet (0.1 µm): that much bends the strip.
        assert!(r.tip_travel_max < 1e-7, "{fidelity}: {}", r.tip_travel_max);
        assert!(r.warnings.iter().any(|w| w.code == "front-stalls"), "{fidelity}: {:?}", r.warnings);
        assert!(
            !r.beam_model.name().ends_with("dynamic") && r.beam_model.name() != "arc-modal",
            "{fidelity}: a front at rest needs no dynamics"
        );
    }
}

#[test]
fn work_budget_refuses_oversized_runs_up_front() {
    let full = |cells: usize, mode: &str, max_work: f64| {
        let text = seed_with(
            "fidelity = \"auto\"",
            &format!("fidelity = \"full\"\ncells = {cells}\nbeam_mode = \"{mode}\"\nmax_work = {max_work:e}"),
        );
        let spec = parse(&text).unwrap().spec;
        sim::plan(&spec, &sim::RunOptions::default()).map(|p| p.work)
    };
    // The quasi-static full model now costs O(cells): 100 000 cells are within the budget.
    let (w1, w2) = (full(1_000, "quasi-static", 1e9).unwrap(), full(100_000, "quasi-static", 1e9).unwrap());
    assert!((w2 / w1 - 100.0).abs() < 1.0, "work grows as {}", w2 / w1);
    // So is the dynamic beam since its steps follow the transient (about 3e8 node-steps at
    // 100 000 nodes); below its estimate it is refused, with the estimate, the limit and the
    // setting.
    let dynamic = full(100_000, "dynamic", 1e9).unwrap();
    assert!(dynamic > 1e8 && dynamic < 1e9, "{dynamic:e}");
    let err = full(100_000, "dynamic", 1e8).unwrap_err().to_string();
    assert!(err.contains("node-steps") && err.contains("max_work") && err.contains("beam_nodes"), "{err}");
    // So is a series that would not fit in memory.
    let seed = common::shipped("seed-bmac.toml").spec;
    let request = sim::Request { series_times: vec![0.0; 100_000_000], ..Default::default() };
    let err = sim::plan(&seed, &sim::RunOptions { request, ..Default::default() }).unwrap_err().to_string();
    assert!(err.contains("MB") && err.contains("--series-samples"), "{err}");
}

#[test]
fn event_finders_report_their_termination() {
    // A travel that turns non-finite inside the bracket: the finder stops with a typed status.
    let samples = [(0.0, 0.0), (1.0, 2.0)];
    let nan_inside = |x: f64| Ok::<f64, Status>(if x > 0.0 && x < 1.0 { f64::NAN } else { 2.0 * x });
    let err = sim::events::first_crossing(nan_inside, &samples, 1.0, |x| x).unwrap_err();
    assert_eq!(err.name(), "not-converged");
    assert_eq!(err.kind(), Some("event-actuation"));
    assert!(err.detail().unwrap().contains("non-finite"), "{:?}", err.detail());
    let err = sim::events::maximum(nan_inside, &[(0.0, 0.0), (0.5, 1.0), (1.0, 0.0)], |x| x).unwrap_err();
    assert_eq!(err.kind(), Some("event-maximum-travel"));
}

/// HHT-α SDOF reference (hht_alpha.py): α = 0.05, ζ = 0.05, ω = 2π·23 rad/s, a ramp
/// `F = ω² t / 0.2 s` from rest; exact response at 0.1, 0.2, 0.3 s, and HHT-α's own values at
/// 40 steps per period (computed independently from the method's definition).
const RAMP_EXACT: [f64; 3] = [0.48004330785100946, 1.0003984016489968, 1.4993355275192362];
const RAMP_HHT_40: [f64; 3] = [0.4798664328356757, 0.9999425462833011, 1.4996468117960826];

fn ramp(steps_per_period: usize) -> [f64; 3] {
    let omega = 2.0 * std::f64::consts::PI * 23.0;
    let (k, c) = (omega * omega, 2.0 * 0.05 * omega);
    let dt = 1.0 / (23.0 * steps_per_period as f64);
    let coefficients = Coefficients::new(0.05, dt);
    let force = |t: f64| k * t / 0.2;
    let (mut state, mut out) = ((0.0, 0.0, 0.0), [0.0; 3]);
    for n in 1..=(0.3 / dt).round() as usize {
        state = sdof_step(&coefficients, (1.0, c, k), (force((n - 1) as f64 * dt), force(n as f64 * dt)), state);
        for (i, t) in [0.1, 0.2, 0.3].iter().enumerate() {
            if (n as f64 * dt - t).abs() < 1e-9 {
                out[i] = state.0;
            }
        }
    }
    out
}

#[test]
fn hht_alpha_steps_match_the_amplification_matrix_and_the_ramp_response() {
    // The forced response equals the method's recurrence and converges to the closed form at
    // second order.
    let at_40 = ramp(40);
    for i in 0..3 {
        assert!((at_40[i] - RAMP_HHT_40[i]).abs() < 1e-12, "{i}: {} vs {}", at_40[i], RAMP_HHT_40[i]);
    }
    let error = |n: usize| ramp(n).iter().zip(RAMP_EXACT).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let order = (error(20) / error(80)).log2() / 2.0;
    println!("HHT-alpha ramp: error {:.2e} at 40 steps/period, order {order:.3}", error(40));
    assert!((order - 2.0).abs() < 0.1, "{order}");
    // Free vibration: after the spurious root has died out, the displacements obey
    // u₊ = c₁ u + c₂ u₋ with c₂ = −ρ², ρ the amplification matrix's spectral radius
    // (hht_alpha.py: 0.9999966117413938 at α = 0.05, ζ = 0, 40 steps a period, an
    // algorithmic damping ratio of 2.16e-5).
    let omega = 2.0 * std::f64::consts::PI;
    let coefficients = Coefficients::new(0.05, 1.0 / 40.0);
    let mut state = (1.0, 0.0, -omega * omega);
    let mut u = Vec::new();
    for _ in 0..104 {
        state = sdof_step(&coefficients, (1.0, 0.0, omega * omega), (0.0, 0.0), state);
        u.push(state.0);
    }
    // Two equations u[n+1] = c₁ u[n] + c₂ u[n−1], at n = 101 and 102.
    let (a, b, c, d, e, f) = (u[101], u[100], u[102], u[101], u[102], u[103]);
    let c2 = (a * f - c * e) / (a * d - c * b);
    assert!(((-c2).sqrt() - 0.9999966117413938).abs() < 1e-12, "{}", (-c2).sqrt());
}

#[test]
fn auto_includes_the_beam_dynamics() {
    // Seed strip with ψ = 200 mm²/s: the quasi-static strip closes at 0.0746 s; an independent
    // geometrically exact dynamic chain (issue 18's verifier: 160 links, checked at 320 to
    // 1e-4) at 0.053654 s. `auto` runs the reduced dynamic strip (the actuation comes 5.8 dry
    // periods after the wetting starts, where it is validated), 0.053681 s (5.0e-4); the dynamic
    // finite-difference beam gave 0.053868 s (4.0e-3 off).
    let text = seed_with("grade = \"whatman-41\"", "grade = \"whatman-41\"\nwashburn_mm2_per_s = 200.0")
        .replace("t_end_s = 300.0", "t_end_s = 5.0");
    let auto = sim::run(&parse(&text).unwrap().spec).unwrap();
    assert_eq!(auto.beam_model.name(), "arc-modal", "{}", auto.fidelity_reason);
    let t = auto.actuation_time.unwrap();
    println!("psi 200: auto actuation {t:.6} s ({})", auto.fidelity_reason);
    assert!(rel(t, 0.053654) < 1e-3, "{t}");
    let codes: Vec<&str> = auto.warnings.iter().map(|w| w.code).collect();
    assert_eq!(codes, ["damping-sensitive"], "{:?}", auto.warnings);
    let reduced = sim::run(
        &parse(&text.replace("fidelity = \"auto\"", "fidelity = \"reduced\"\nbeam_mode = \"dynamic\"")).unwrap().spec,
    )
    .unwrap();
    assert_eq!(reduced.beam_model.name(), "arc-modal");
    assert!(rel(reduced.actuation_time.unwrap(), 0.053654) < 1e-3, "{:?}", reduced.actuation_time);
    // The seed strip: the quasi-static error (measured against the dynamic beam: 1.6e-4 at
    // ζ = 0.05, 2.8e-3 at ζ = 0.01) is within the budget at ζ = 0.05 and not at ζ = 0.01.
    let seed = |zeta: f64| {
        // To 3 s: the actuation (1.79 s) is what is compared, and the dynamic beam's cost follows t_end.
        let text =
            seed_with("fidelity = \"auto\"", &format!("fidelity = \"full\"\ncells = 100\ndamping_ratio = {zeta}"))
                .replace("t_end_s = 300.0", "t_end_s = 3.0");
        parse(&text).unwrap().spec
    };
    for (zeta, measured) in [(0.05, 1.6e-4), (0.01, 2.8e-3)] {
        let r = sim::run(&seed(zeta)).unwrap();
        let estimate = r.fidelity_reason.estimates.dynamics;
        assert!(estimate >= measured && estimate < 5.0 * measured, "zeta {zeta}: estimate {estimate}");
        let expected = if measured > 1e-3 { "fdm-dynamic" } else { "fdm-quasi-static" };
        assert_eq!(r.beam_model.name(), expected, "zeta {zeta}");
    }
    // The measured error itself, at ζ = 0.05: quasi-static against dynamic; the independent
    // finite-element beam (dynamic_beam.py) gives 1.57e-4, bmac at 100 cells 1.3e-4.
    let mut quasi = seed(0.05);
    quasi.beam_mode = sim::BeamMode::QuasiStatic;
    let mut dynamic = quasi.clone();
    dynamic.beam_mode = sim::BeamMode::Dynamic;
    let (tq, td) =
        (sim::run(&quasi).unwrap().actuation_time.unwrap(), sim::run(&dynamic).unwrap().actuation_time.unwrap());
    assert!((rel(tq, td) - 1.57e-4).abs() < 4e-5, "{}", rel(tq, td));
}

#[test]
fn axial_load_moment_on_the_deformed_centreline() {
    // statics.py cases 2 and 3: the exact elastica of the seed strip under a dead axial tip
    // load (kept along the undeformed strip). Maximum over the wetting, fed at the clamp.
    // (At -2 mN the strip closes early enough that `auto` runs the dynamic beam; the exact
    // quasi-static strip is the reduced model's.)
    for (n, z_max) in [(1e-3, 5.76843e-3), (-1e-3, 12.01316e-3), (-2e-3, 15.29996e-3)] {
        let text = seed_with_axial(n, "").replace("fidelity = \"auto\"", "fidelity = \"reduced\"");
        let r = sim::run(&midplane(&text)).unwrap();
        println!("N = {n:e} N: max travel {:.6} mm (reference {:.5})", r.tip_travel_max * 1e3, z_max * 1e3);
        assert!(r.status.is_ok(), "{:?}", r.status);
        assert!(rel(r.tip_travel_max, z_max) < 2e-5, "{n}: {}", r.tip_travel_max);
    }
    // Past the wet strip's Euler load the pre-curved strip is still stable (1.01 P_e: 15.77733).
    let wet_euler = 2.2324651e-3;
    let text = seed_with_axial(-1.01 * wet_euler, "").replace("fidelity = \"auto\"", "fidelity = \"reduced\"");
    let r = sim::run(&midplane(&text)).unwrap();
    assert!(r.status.is_ok() && rel(r.tip_travel_max, 15.77733e-3) < 2e-5, "{:?} {}", r.status, r.tip_travel_max);
    // The small-load limit: dz/dN at N = 0 is -3088.2249 mm/N (the linear response).
    let z = |n: f64| {
        let text = seed_with_axial(n, "").replace("t_end_s = 300.0", "t_end_s = 300.0\ncells = 400");
        sim::run(&midplane(&text)).unwrap().tip_travel_max
    };
    let slope = (z(1e-7) - z(-1e-7)) / 2e-7 * 1e3;
    assert!(rel(slope, -3088.2249) < 1e-4, "{slope}");
    // The buckling limit of the straight dry strip, π² EI/(4 L²) = 1.2880118e-2 N: behind a
    // 10 mm channel the strip stays dry for the first second.
    let dry_euler = 1.2880118e-2;
    let dry = |n: f64| {
        let text = seed_with_axial(n, "")
            .replace("t_end_s = 300.0", "t_end_s = 1.0")
            .replace("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 4.0");
        sim::run(&midplane(&text)).unwrap()
    };
    assert!(dry(-0.99 * dry_euler).status.is_ok());
    assert_eq!(dry(-1.01 * dry_euler).status.kind(), Some("buckling"));
    // Wetting softens the strip by the clamp, which lowers its critical load: at 0.99 of the
    // dry one it buckles as soon as the liquid arrives.
    match sim::run(&midplane(&seed_with_axial(-0.99 * dry_euler, ""))).unwrap().status {
        Status::Unstable { time, .. } => assert!(time < 0.05, "{time}"),
        other => panic!("{other:?}"),
    }
    // The full model gives the same elastica.
    let text =
        seed_with_axial(-1e-3, "").replace("fidelity = \"auto\"", "fidelity = \"full\"\nbeam_mode = \"quasi-static\"");
    let full = sim::run(&midplane(&text)).unwrap();
    assert!(rel(full.tip_travel_max, 12.01316e-3) < 2e-4, "{}", full.tip_travel_max);
}

#[test]
fn orientation_counts_the_weight_once() {
    // statics.py case 5: tape face down, clamp-fed, liquid climbing at the incline; the
    // weight bends the strip by g cos α and loads it axially by g sin α. The travels are
    // statics.py's; the times are curled_head.py's, whose front takes its head on the curled
    // strip (statics.py's straight-strip times were 1.7687222, 1.6223008, 1.5290501, 1.8098473 s).
    let cases = [
        (90.0, 1.7686430, 8.3500312e-3),
        (60.0, 1.6214648, 8.5939996e-3),
        (30.0, 1.5277989, 8.7003708e-3),
        (-90.0, 1.8099280, 7.8875215e-3),
    ];
    for (incline, t_ref, z_ref) in cases {
        let text = seed_with("gravity = \"none\"", &format!("gravity = \"toward-tape\"\npath_incline_deg = {incline}"));
        let r = sim::run(&midplane(&text)).unwrap();
        let (t, z) = (r.actuation_time.unwrap(), r.tip_travel_max);
        println!("incline {incline}: actuation {t:.6} s (ref {t_ref}), max travel {:.6} mm", z * 1e3);
        assert!(rel(t, t_ref) < 1e-5 && rel(z, z_ref) < 1e-5, "{incline}: {t} {z}");
    }
    // Level, weight toward the tape: 8.6489972 mm at full wetting.
    let level = sim::run(&midplane(&seed_with("gravity = \"none\"", "gravity = \"toward-tape\""))).unwrap();
    assert!(rel(level.tip_travel_max, 8.6489972e-3) < 1e-5, "{}", level.tip_travel_max);
}

#[test]
fn dynamic_step_follows_the_fastest_mode_and_settings_without_effect_warn() {
    // dynamic_beam.py: the dry seed strip rings 3.4 times faster than the wet one.
    let strip = bmac::sim::strip::StripModel::new(&common::shipped("seed-bmac.toml").spec);
    let ratio = bmac::beam::modal::first_frequency(&strip.profile(0.0, 0.0))
        / bmac::beam::modal::first_frequency(&strip.profile(strip.length, 0.0));
    assert!((ratio - 3.4).abs() < 0.05, "{ratio}");
    // `reduced` with `beam_mode = "dynamic"` is the reduced dynamic strip; slowly driven, it
    // closes where the quasi-static arcs do (1.791751 s, the facing corner's of
    // tools/reference/facing_corner.json; the lag 2ζ/ω₁ is 2e-4 s at most).
    let text = seed_with("fidelity = \"auto\"", "fidelity = \"reduced\"\nbeam_mode = \"dynamic\"");
    let r = sim::run(&parse(&text).unwrap().spec).unwrap();
    assert_eq!(r.beam_model.name(), "arc-modal");
    // Its one warning: across damping ratios 0.02-0.3 the lag alone moves 1.79 s by 1.1e-3.
    let codes: Vec<&str> = r.warnings.iter().map(|w| w.code).collect();
    assert_eq!(codes, ["damping-sensitive"], "{:?}", r.warnings);
    assert!(rel(r.actuation_time.unwrap(), 1.7917512) < 2e-4, "{:?}", r.actuation_time);
    assert!(rel(r.tip_travel_max, 8.0612534e-3) < 1e-6, "{}", r.tip_travel_max);
    assert!(rel(r.midplane_travel_max, 8.1095408e-3) < 1e-6, "{}", r.midplane_travel_max);
    // Under its own weight the reduced dynamic strip is not available: quasi-static, with a
    // warning that says so.
    let loaded = text.replace("gravity = \"none\"", "gravity = \"toward-tape\"");
    let r = sim::run(&parse(&loaded).unwrap().spec).unwrap();
    assert_eq!(r.beam_model.name(), "arc-exact");
    assert!(r.warnings.iter().any(|w| w.code == "beam-mode-ignored"), "{:?}", r.warnings);
}

#[test]
fn output_paths_print_errors_once_and_failed_reports_always() {
    use assert_cmd::Command;
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, seed_with("length_mm = 20.0", "length_mm = -20.0")).unwrap();
    let out = Command::cargo_bin("bmac").unwrap().arg("run").arg(&bad).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr.matches("must be positive and finite").count(), 1, "{stderr}");
    assert_eq!(stderr.matches("ERROR").count(), 1, "{stderr}");
    // A failed run (a dry strip compressed past its Euler load) prints its report with --series.
    let buckled = dir.path().join("buckled.toml");
    std::fs::write(&buckled, seed_with_axial(-0.02, "")).unwrap();
    let series = dir.path().join("s.csv");
    let out =
        Command::cargo_bin("bmac").unwrap().arg("run").arg(&buckled).arg("--series").arg(&series).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("status            unstable"), "{stdout}");
    // An unwritable output folder is refused before any solving (a run would take seconds).
    let full = dir.path().join("full.toml");
    std::fs::write(&full, seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 20000")).unwrap();
    let started = std::time::Instant::now();
    let out = Command::cargo_bin("bmac")
        .unwrap()
        .arg("run")
        .arg(&full)
        .arg("--series")
        .arg(dir.path().join("no-such-folder").join("s.csv"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write"));
    assert!(out.stdout.is_empty());
    println!("refused in {:.3} s", started.elapsed().as_secs_f64());
    // --series and --fields come from one run: the series row at a field time has the front
    // the fields show.
    let seed = common::design_path("seed-bmac.toml");
    let (s, f) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let out = Command::cargo_bin("bmac")
        .unwrap()
        .arg("run")
        .arg(&seed)
        .args(["--series-samples", "300", "--field-times", "24"])
        .arg("--series")
        .arg(&s)
        .arg("--fields")
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let rows = std::fs::read_to_string(&s).unwrap();
    let at_24 = rows.lines().find(|l| l.starts_with("2.400000000e1")).expect("a row at 24 s");
    let front: f64 = at_24.split(',').nth(1).unwrap().parse().unwrap();
    let fields = std::fs::read_to_string(&f).unwrap();
    let wet: f64 = fields.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap()).sum();
    // The CSV carries ten significant digits.
    assert!((wet * 0.1 - front).abs() < 1e-6, "{} mm wet in the fields, front {front} mm", wet * 0.1);
}

#[test]
fn full_model_enters_a_paper_of_higher_capillary_pressure() {
    // Valve B's neck is Whatman 1 (P_c larger than Grade 41's): where the front enters it the
    // flux jumps up, so the implicit front's first bound did not bracket (flow-front,
    // bracket-lost, at 12.2 s). The reduced model's exact actuation is 298.5306 s.
    let text = std::fs::read_to_string(common::design_path("assay-valve-b-substrate.toml"))
        .unwrap()
        .replace("t_end_s = 900.0", "t_end_s = 900.0\nfidelity = \"full\"");
    let full = sim::run(&parse(&text).unwrap().spec).unwrap();
    assert!(full.status.is_ok(), "{:?}", full.status);
    let reduced = sim::run(&common::shipped("assay-valve-b-substrate.toml").spec).unwrap();
    let e = rel(full.actuation_time.unwrap(), reduced.actuation_time.unwrap());
    // Measured 5.1e-5 at 200 cells (the HSMAC front).
    assert!(e < 2e-4, "{e}");
}

#[test]
fn the_damping_spread_bounds_the_reduced_dynamic_strips_own_spread() {
    // `damping-sensitive` estimates how far the times move across damping ratios 0.02-0.3; the
    // reduced dynamic strip (within 1e-3 of the independent chain on this regime,
    // tests/it/dynamic_reference.rs) run at both ends measures it. Measured: the seed valve at 3 mm
    // moves 1.19e-3 (estimate 1.78e-3), at ψ = 200 it moves 0.44 (estimate 0.49). Observed on
    // the mid-plane, as the chain's table is: on the facing corner the seed moves 6.96e-4 (the
    // corner crosses 2.6 ms later, a fifth of a dry period, so the undamped start ringing at
    // ζ = 0.02 meets the gap in another phase), still below the estimate.
    for (psi, low_bound) in [("8.344", 1.1e-3), ("200.0", 0.4)] {
        let text = seed_with("grade = \"whatman-41\"", &format!("grade = \"whatman-41\"\nwashburn_mm2_per_s = {psi}"))
            .replace("fidelity = \"auto\"", "fidelity = \"reduced\"\nbeam_mode = \"dynamic\"");
        let at = |zeta: f64| {
            let t =
                text.replace("beam_mode = \"dynamic\"", &format!("beam_mode = \"dynamic\"\ndamping_ratio = {zeta}"));
            sim::run(&midplane(&t)).unwrap()
        };
        let (low, nominal, high) = (at(0.02), at(0.05), at(0.3));
        let t = |r: &sim::RunResult| r.actuation_time.unwrap();
        let moved = (t(&high) - t(&low)).abs() / t(&nominal);
        let warning = nominal.warnings.iter().find(|w| w.code == "damping-sensitive").expect("warned");
        let estimate = warning.estimated_error.unwrap();
        println!("psi {psi}: moved {moved:.3e}, estimate {estimate:.3e}");
        assert!(moved > low_bound, "{moved}");
        assert!(estimate >= moved && estimate <= 2.0 * moved, "estimate {estimate} against {moved}");
    }
}
