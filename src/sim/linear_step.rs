//! One step of the linearised strip ([`super::modal_table`]): the linear part `M₀ q̈ + c M₀ q̇ +
//! K₀ q`, frozen at the step's start, integrated exactly in its modes against a load that is a
//! cubic in time through its values at the start and at a third, two thirds and the whole of
//! the step (a predictor and corrections). The load holds the stress-free curvature's
//! `K qₛ(l)`, the front's terms and the change of `M` and `K` over the step; it is smooth in
//! time (the strip's ringing is in the frozen part), so the step follows the forcing, not the
//! period.

use crate::beam::ritz::{Coordinates, FrontMotion, DOF};

use super::arc_modal::CONTROLLED_MODES;
use super::modal_step::{free_factors, oscillator_cubic, Modes};
use super::modal_table::Frozen;

/// Fractions of the step at which the load is taken (besides its start), and the states are
/// reported.
pub(super) const POINTS: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];
/// Modes stepped with their free response (the lowest); the others follow their load
/// quasi-statically (mode acceleration): their periods are far below the step's, and their
/// ringing, sampled by the step's four points, would alias into the load.
pub(super) const DYNAMIC_MODES: usize = 2;
/// Evaluations of the load at the points: a predictor and its corrections.
pub(super) const LINEAR_CORRECTIONS: usize = 3;

/// The coefficients and the front at one instant of the step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Instant {
    pub(super) frozen: Frozen,
    pub(super) front: FrontMotion,
}

/// The strip's damping per mass and the front's direction `s_f'`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Damping {
    pub(super) c: f64,
    pub(super) direction: f64,
}

/// The load `g` of `M₀ q̈ + c M₀ q̇ + K₀ q = g` at an instant.
fn load(
    at: &Instant,
    base: &Instant,
    d: Damping,
    (q, v, a): (&Coordinates, &Coordinates, &Coordinates),
) -> Coordinates {
    let (m0, k0) = (&base.frozen.mass, &base.frozen.stiffness);
    -at.frozen.rest(&at.front, d.c, d.direction, (q, v)) + m0 * v * d.c + k0 * q - (at.frozen.mass - m0) * a
}

/// Cubic coefficients in `τ` (seconds into the step) through values at `τ = 0, h/3, 2h/3, h`.
fn cubic(y: [f64; 4], h: f64) -> [f64; 4] {
    let d1 = [y[1] - y[0], y[2] - y[1], y[3] - y[2]];
    let d2 = [d1[1] - d1[0], d1[2] - d1[1]];
    let d3 = d2[1] - d2[0];
    let u = 3.0 / h;
    [y[0], (d1[0] - 0.5 * d2[0] + d3 / 3.0) * u, (0.5 * d2[0] - 0.5 * d3) * u * u, d3 / 6.0 * u * u * u]
}

/// One step of `h` from `(q, v)` at `start` (whose modes are `modes`), with the coefficients
/// at the step's points `ahead`: the states `(q, q̇)` at the points, and the error estimate on
/// the tip (the response of the lowest modes to the load's cubic term, which a quadratic would
/// leave out).
pub(super) fn step(
    (start, modes): (&Instant, &Modes),
    (q, v): (&Coordinates, &Coordinates),
    ahead: &[Instant; 3],
    h: f64,
    d: Damping,
) -> Option<([(Coordinates, Coordinates); 3], f64)> {
    let t = modes.transform;
    let tt = t.transpose();
    let (eta, rate) = (modes.to_modal(&start.frozen.mass, q), modes.to_modal(&start.frozen.mass, v));
    let a0 = Coordinates::zeros();
    let g0 = tt * load(start, start, d, (q, v, &a0));
    let taus = POINTS.map(|x| x * h);
    let mut order: Vec<usize> = (0..DOF).collect();
    order.sort_by(|&a, &b| modes.omega2[a].total_cmp(&modes.omega2[b]));
    let free: Vec<bool> = (0..DOF).map(|k| order[..DYNAMIC_MODES].contains(&k)).collect();
    // The free response's factors, for the modes that have one.
    let factors: Vec<[(f64, f64, f64); 3]> = (0..DOF)
        .map(|k| if free[k] { taus.map(|tau| free_factors(modes.omega2[k], d.c, tau)) } else { [(0.0, 0.0, 0.0); 3] })
        .collect();
    let mut g = [g0; 3];
    let mut states = [(Coordinates::zeros(), Coordinates::zeros()); 3];
    let mut coefficients = vec![[0.0; 4]; DOF];
    for pass in 0..=LINEAR_CORRECTIONS {
        let mut modal = [[Coordinates::zeros(); 3]; 3];
        for k in 0..DOF {
            coefficients[k] = cubic([g0[k], g[0][k], g[1][k], g[2][k]], h);
            let pair = (&taus, &factors[k]);
            let out = oscillator_cubic(modes.omega2[k], d.c, (eta[k], rate[k]), coefficients[k], pair, free[k]);
            for (j, (x, xv, xa)) in out.into_iter().enumerate() {
                (modal[j][0][k], modal[j][1][k], modal[j][2][k]) = (x, xv, xa);
            }
        }
        for j in 0..3 {
            let (qj, vj, aj) = (t * modal[j][0], t * modal[j][1], t * modal[j][2]);
            states[j] = (qj, vj);
            if pass < LINEAR_CORRECTIONS {
                g[j] = tt * load(&ahead[j], start, d, (&qj, &vj, &aj));
            }
        }
        if !states[2].0.iter().all(|x| x.is_finite()) {
            return None;
        }
    }
    let error = cubic_error(modes, &(tt * start.frozen.tip), &coefficients, h);
    Some((states, error))
}

/// The tip's share of the lowest modes' response to the load's cubic term `f₃ τ³`: its
/// distance from the best quadratic on the step, `|f₃| h³/32`, acting quasi-statically
/// (`/ω²`) or, within a short step, impulsively (`h²/2`).
fn cubic_error(modes: &Modes, tip_modal: &Coordinates, coefficients: &[[f64; 4]], h: f64) -> f64 {
    let mut order: Vec<usize> = (0..DOF).collect();
    order.sort_by(|&a, &b| modes.omega2[a].total_cmp(&modes.omega2[b]));
    order[..CONTROLLED_MODES]
        .iter()
        .map(|&k| {
            let bound = (1.0 / modes.omega2[k].max(1e-300)).min(0.5 * h * h);
            (tip_modal[k] * coefficients[k][3]).abs() * h.powi(3) / 32.0 * bound
        })
        .sum()
}
