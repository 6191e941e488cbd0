//! The Ritz strip against closed forms: the small-rotation static tip, the quadratic part of
//! its rest, and the cantilever frequencies of the dry strip.

use super::*;

fn seed(fed_at_clamp: bool) -> RitzStrip {
    // The seed strip's sections (rounded from `bmac check designs/seed-bmac.toml`).
    let wet = RitzSection { rigidity: 3.1e-7, eigencurvature: 43.16, mass: 1.17e-3 };
    let dry = RitzSection { rigidity: 1.8e-6, eigencurvature: 0.0, mass: 6.74e-4 };
    RitzStrip::new(0.02, fed_at_clamp, (wet, dry), [0.0, 0.0], [0.0, 0.0], 0.0)
}

#[test]
fn the_static_small_rotation_tip_is_exact() {
    // With the constant and linear moment shapes the Galerkin moment reproduces the tip's
    // rotation ∫ κ_h and travel ∫ (L − s) κ_h of the stress-free curvature exactly (small
    // rotation): compare the linear travel Σ q ∫∫ψ' with the closed form.
    for clamp in [true, false] {
        let strip = seed(clamp);
        for l in [0.001, 0.005, 0.013] {
            let q = strip.unloaded_static(l);
            let layout = strip.layout(l);
            let (mut rotation, mut travel) = (0.0, 0.0);
            for node in &layout.nodes {
                let curvature = q.dot(&node.dpsi);
                rotation += node.weight * curvature;
                travel += node.weight * curvature * (0.02 - node.s);
            }
            let k = 43.16;
            let exact_travel = if clamp { k * l * (0.02 - 0.5 * l) } else { 0.5 * k * l * l };
            // Round-off only: measured 1.3e-12 at most.
            assert!((rotation - k * l).abs() < 1e-11 * k * l, "{clamp} {l}: {rotation}");
            assert!((travel - exact_travel).abs() < 1e-11 * exact_travel, "{clamp} {l}: {travel}");
        }
    }
}

#[test]
fn the_centripetal_part_is_the_rests_quadratic_part() {
    // Front at rest: rest(q, v) − rest(q, 0) = c M v + the centripetal force; its
    // derivative in v against a central difference.
    for clamp in [true, false] {
        let mut strip = seed(clamp);
        strip.damping = 14.5;
        let l = 0.008;
        let q = strip.unloaded_static(l);
        let v = q * 3.0;
        let front = FrontMotion::at_rest(l);
        let (e, e0) = (strip.evaluate(front, &q, &v), strip.evaluate(front, &q, &Coordinates::zeros()));
        let (force, tangent) = strip.centripetal(front, &q, &v);
        let expected = e.rest - e0.rest - e.mass * v * strip.damping;
        assert!((force - expected).amax() < 1e-9 * expected.amax(), "{clamp}: {force} vs {expected}");
        for k in 0..DOF {
            let h = 1e-6 * v.amax();
            let (mut up, mut down) = (v, v);
            up[k] += h;
            down[k] -= h;
            let fd = (strip.centripetal(front, &q, &up).0 - strip.centripetal(front, &q, &down).0) / (2.0 * h);
            let column = tangent.column(k).into_owned();
            assert!((column - fd).amax() < 1e-6 * tangent.amax(), "{clamp} {k}: {column} vs {fd}");
        }
    }
}

#[test]
fn the_dry_strip_rings_at_the_cantilever_frequencies() {
    let strip = seed(true);
    let zero = Coordinates::zeros();
    let e0 = strip.evaluate(FrontMotion::at_rest(0.0), &zero, &zero);
    let mut k = nalgebra::DMatrix::zeros(DOF, DOF);
    let m = nalgebra::DMatrix::from_fn(DOF, DOF, |i, j| e0.mass[(i, j)]);
    for j in 0..DOF {
        let mut q = zero;
        q[j] = 1e-9;
        let e = strip.evaluate(FrontMotion::at_rest(0.0), &q, &zero);
        for i in 0..DOF {
            k[(i, j)] = (e.rest[i] - e0.rest[i]) / 1e-9;
        }
    }
    let l_inv = m.cholesky().unwrap().l().try_inverse().unwrap();
    let sym = &l_inv * &k * l_inv.transpose();
    let mut w: Vec<f64> = sym.symmetric_eigenvalues().iter().map(|x| x.sqrt()).collect();
    w.sort_by(f64::total_cmp);
    // Cantilever roots βL (Blevins, Table 8-1): 1.8751, 4.6941, 7.8548. Measured errors of
    // the six-shape basis: 3e-12, 1.4e-5, 3e-3.
    let base = (1.8e-6 / (6.74e-4 * 0.02f64.powi(4))).sqrt();
    for (i, beta) in [1.875_104_068_711_961, 4.694_091_132_974_175, 7.854_757_438_237_613].iter().enumerate() {
        let exact = beta * beta * base;
        assert!((w[i] / exact - 1.0).abs() < [1e-9, 3e-5, 1e-2][i], "mode {i}: {} vs {exact}", w[i]);
    }
}
