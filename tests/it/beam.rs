//! The finite-difference beam (issue 4) against closed forms, with measured convergence.

use bmac::analytic;
use bmac::beam::fdm::{self, NodalBeam, SolveTerms, StripShape};
use bmac::beam::{ProfilePiece, StripProfile};

const L: f64 = 0.02;
const EI: f64 = 2.0e-6;

fn uniform(eigencurvature: f64, load: f64, compression: f64) -> StripProfile {
    StripProfile::new(vec![ProfilePiece {
        length: L,
        eigencurvature,
        rigidity: EI,
        mass: 1e-3,
        load,
        load_along: 0.0,
        compression,
    }])
}

fn tip_deflection(profile: &StripProfile, nodes: usize, tip_force: f64) -> f64 {
    let beam = NodalBeam::new(profile, nodes);
    let sol = fdm::solve(&beam, &SolveTerms { tip_force, ..SolveTerms::default() }).unwrap();
    *sol.deflection.last().unwrap()
}

/// Relative errors at 100, 200, 400 nodes; asserts order ≈ 2 and the bound at 200.
fn check_order(name: &str, exact: f64, f: impl Fn(usize) -> f64) {
    let errs: Vec<f64> = [100, 200, 400].iter().map(|&n| ((f(n) - exact) / exact).abs()).collect();
    let order = (errs[0] / errs[2]).log2() / 2.0;
    println!("{name}: errors {:.3e} {:.3e} {:.3e}, order {order:.2}", errs[0], errs[1], errs[2]);
    assert!(errs[1] < 1e-4, "{name}: error at 200 nodes {}", errs[1]);
    assert!((order - 2.0).abs() < 0.2, "{name}: order {order}");
}

#[test]
fn uniform_load() {
    let q = 0.01;
    check_order("uniform load", analytic::cantilever_uniform_load(q, L, EI), |n| {
        tip_deflection(&uniform(0.0, q, 0.0), n, 0.0)
    });
}

#[test]
fn tip_load() {
    let exact = analytic::cantilever_tip_load(1e-4, L, EI);
    check_order("tip load", exact, |n| tip_deflection(&uniform(0.0, 0.0, 0.0), n, 1e-4));
}

#[test]
fn uniform_eigencurvature_is_exact_and_gives_exact_arcs() {
    let k = 43.16;
    let profile = uniform(k, 0.0, 0.0);
    let beam = NodalBeam::new(&profile, 200);
    let sol = fdm::solve(&beam, &SolveTerms::default()).unwrap();
    assert!(((sol.deflection[199] - k * L * L / 2.0) / (k * L * L / 2.0)).abs() < 1e-10);
    let tip = StripShape::new(&profile, &beam, &sol).pose_at(L);
    let exact = analytic::arc_travel(1.0 / k, L);
    assert!(((tip.z - exact) / exact).abs() < 1e-12, "{} vs {exact}", tip.z);
}

#[test]
fn beam_column_in_tension_and_compression() {
    let f = 1e-4;
    let p_cr = analytic::cantilever_buckling_load(L, EI);
    for tension in [0.5 * p_cr, -0.5 * p_cr] {
        let exact = analytic::beam_column_tip_load(f, tension, L, EI);
        check_order(&format!("beam-column N = {tension:.3e} N"), exact, |n| {
            tip_deflection(&uniform(0.0, 0.0, -tension), n, f)
        });
    }
}

#[test]
fn piecewise_eigencurvature_front_anywhere_between_nodes() {
    let k = 43.16;
    let mut worst_w: f64 = 0.0;
    let mut worst_z: f64 = 0.0;
    for j in 0..37 {
        let wetted = L * (0.013 + 0.97 * j as f64 / 36.0);
        let profile = StripProfile::new(vec![
            ProfilePiece {
                length: wetted,
                eigencurvature: k,
                rigidity: 0.5 * EI,
                mass: 1e-3,
                load: 0.0,
                load_along: 0.0,
                compression: 0.0,
            },
            ProfilePiece {
                length: L - wetted,
                eigencurvature: 0.0,
                rigidity: EI,
                mass: 1e-3,
                load: 0.0,
                load_along: 0.0,
                compression: 0.0,
            },
        ]);
        let beam = NodalBeam::new(&profile, 200);
        let sol = fdm::solve(&beam, &SolveTerms::default()).unwrap();
        let w_exact = analytic::clamp_fed_small_rotation_tip(k, L, wetted);
        worst_w = worst_w.max(((sol.deflection[199] - w_exact) / w_exact).abs());
        let z = StripShape::new(&profile, &beam, &sol).pose_at(L).z;
        let z_exact = analytic::clamp_fed_tip_travel(1.0 / k, L, wetted);
        worst_z = worst_z.max(((z - z_exact) / z_exact).abs());
    }
    println!("piecewise eigencurvature at 200 nodes: small-rotation tip {worst_w:.2e}, centreline tip {worst_z:.2e}");
    // The centreline integrates the sharp profile exactly; the nodal w sees the dual-cell mean.
    assert!(worst_z < 1e-4, "{worst_z}");
    assert!(worst_w < 1e-3, "{worst_w}");
}

#[test]
fn keeps_accuracy_at_100000_nodes() {
    let q = 0.01;
    let exact = analytic::cantilever_uniform_load(q, L, EI);
    let d = tip_deflection(&uniform(0.0, q, 0.0), 100_000, 0.0);
    let err = ((d - exact) / exact).abs();
    println!("uniform load at 100 000 nodes: relative error {err:.2e}");
    assert!(err < 1e-7, "{err}");
}

#[test]
fn banded_solve_agrees_with_dense_lu() {
    // nalgebra's dense LU on the same assembled system: an independent solver.
    let profile = StripProfile::new(vec![
        ProfilePiece {
            length: 0.007,
            eigencurvature: 43.0,
            rigidity: 0.3 * EI,
            mass: 1e-3,
            load: 0.01,
            load_along: 0.0,
            compression: 1e-4,
        },
        ProfilePiece {
            length: L - 0.007,
            eigencurvature: 0.0,
            rigidity: EI,
            mass: 1e-3,
            load: 0.004,
            load_along: 0.0,
            compression: 0.0,
        },
    ]);
    let beam = NodalBeam::new(&profile, 60);
    let terms = SolveTerms { tip_force: 2e-5, ..SolveTerms::default() };
    let banded = fdm::solve(&beam, &terms).unwrap();
    let (band, b) = fdm::assemble(&beam, &terms);
    let n = band.size();
    let dense = nalgebra::DMatrix::from_fn(n, n, |i, j| band.get(i, j));
    let x = dense.lu().solve(&nalgebra::DVector::from_vec(b)).unwrap();
    for i in 0..beam.nodes() {
        let scale = banded.deflection.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        assert!((banded.deflection[i] - x[2 * i]).abs() < 1e-12 * scale, "node {i}");
    }
}
