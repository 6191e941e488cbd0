//! One step of the reduced dynamic strip's linear part, exactly: the modes of `M q̈ + K q` at an
//! instant and the exact response of each to a load linear over the step, with the error the
//! linear interpolation leaves (used by [`super::arc_modal`]).

use crate::beam::ritz::{Coordinates, DofMatrix, DOF};

use super::arc_modal::CONTROLLED_MODES;

/// The modes of `M q̈ + K q` at one instant: `q = T η`, `Tᵀ M T = I`, `Tᵀ K T = diag(ω²)`.
#[derive(Debug, Clone)]
pub(super) struct Modes {
    pub(super) transform: DofMatrix,
    pub(super) omega2: Coordinates,
}

impl Modes {
    pub(super) fn new(mass: &DofMatrix, stiffness: &DofMatrix) -> Option<Modes> {
        let chol = mass.cholesky()?;
        let l_inv = chol.l().try_inverse()?;
        let sym = l_inv * stiffness * l_inv.transpose();
        let sym = (sym + sym.transpose()) * 0.5;
        let eig = sym.symmetric_eigen();
        let transform = l_inv.transpose() * eig.eigenvectors;
        Some(Modes { transform, omega2: eig.eigenvalues.map(|w| w.max(0.0)) })
    }

    /// `η = Tᵀ M q`.
    pub(super) fn to_modal(&self, mass: &DofMatrix, q: &Coordinates) -> Coordinates {
        self.transform.transpose() * (mass * q)
    }

    /// The exact response over `h` to `−G` linear from `g0` to `g1`, from `(η, η̇)`: the new
    /// coordinates, rates and accelerations.
    pub(super) fn advance(
        &self,
        c: f64,
        (eta, rate): (&Coordinates, &Coordinates),
        (g0, g1): (&Coordinates, &Coordinates),
        h: f64,
    ) -> (Coordinates, Coordinates, Coordinates) {
        let (f0, f1) = (-(self.transform.transpose() * g0), -(self.transform.transpose() * g1));
        let mut out = [Coordinates::zeros(); 3];
        for k in 0..DOF {
            let (x, v, a) = oscillator(self.omega2[k], c, (eta[k], rate[k]), (f0[k], f1[k]), h);
            (out[0][k], out[1][k], out[2][k]) = (x, v, a);
        }
        (self.transform * out[0], self.transform * out[1], self.transform * out[2])
    }

    /// The tip's error from a load curvature `curvature` left out over a step `h`: per mode
    /// the smaller of the quasi-static `|g''| h²/(8 ω²)` and the impulsive `|g''| h⁴/24`.
    pub(super) fn tip_error(&self, tip: &Coordinates, curvature: &Coordinates, h: f64) -> f64 {
        let modal = self.transform.transpose() * curvature;
        let tip_modal = self.transform.transpose() * tip;
        let mut order: Vec<usize> = (0..DOF).collect();
        order.sort_by(|&a, &b| self.omega2[a].total_cmp(&self.omega2[b]));
        order[..CONTROLLED_MODES]
            .iter()
            .map(|&k| {
                let bound = (h * h / (8.0 * self.omega2[k].max(1e-300))).min(h.powi(4) / 24.0);
                (tip_modal[k] * modal[k]).abs() * bound
            })
            .sum()
    }
}

/// `η̈ + c η̇ + ω² η = f₀ + (f₁ − f₀) τ/h` over `[0, h]` from `(η, η̇)`, exactly: `(η, η̇, η̈)`
/// at `h`.
pub(super) fn oscillator(
    omega2: f64,
    c: f64,
    (eta, rate): (f64, f64),
    (f0, f1): (f64, f64),
    h: f64,
) -> (f64, f64, f64) {
    let slope = (f1 - f0) / h;
    let (b, a) = if omega2 > 0.0 { (slope / omega2, (f0 - c * slope / omega2) / omega2) } else { (0.0, 0.0) };
    if omega2 <= 0.0 {
        // A free coordinate: constant damping only.
        let x = eta + rate * h + 0.5 * f0 * h * h;
        let v = rate + f0 * h;
        return (x, v, f1 - c * v);
    }
    let (y0, dy0) = (eta - a, rate - b);
    let sigma = 0.5 * c;
    let wd2 = omega2 - sigma * sigma;
    let (cos, sinc) = if wd2 > 0.0 {
        let wd = wd2.sqrt();
        ((wd * h).cos(), (wd * h).sin() / wd)
    } else if wd2 < 0.0 {
        let wh = (-wd2).sqrt();
        ((wh * h).cosh(), (wh * h).sinh() / wh)
    } else {
        (1.0, h)
    };
    let decay = (-sigma * h).exp();
    let y = decay * (y0 * cos + (dy0 + sigma * y0) * sinc);
    let dy = decay * (dy0 * cos - (sigma * dy0 + omega2 * y0) * sinc);
    let (x, v) = (a + b * h + y, b + dy);
    (x, v, f1 - c * v - omega2 * x)
}

/// The free response's factors at `τ` of a mode of `ω²` under damping per mass `c`: `e^{−στ}`,
/// `cos ω_d τ` and `sin(ω_d τ)/ω_d` (hyperbolic when over-damped).
pub(super) fn free_factors(omega2: f64, c: f64, tau: f64) -> (f64, f64, f64) {
    let sigma = 0.5 * c;
    let wd2 = omega2 - sigma * sigma;
    let (cos, sinc) = if wd2 > 0.0 {
        let wd = wd2.sqrt();
        ((wd * tau).cos(), (wd * tau).sin() / wd)
    } else if wd2 < 0.0 {
        let wh = (-wd2).sqrt();
        ((wh * tau).cosh(), (wh * tau).sinh() / wh)
    } else {
        (1.0, tau)
    };
    ((-sigma * tau).exp(), cos, sinc)
}

/// `η̈ + c η̇ + ω² η = Σᵢ fᵢ τⁱ` (a cubic in `τ`, `ω² > 0`) from `(η, η̇)` at `τ = 0`, exactly, at
/// the `τ` whose free factors ([`free_factors`]) are `factors`: `(η, η̇, η̈)` at each.
/// With `free` false the free response is left out (the mode follows its load
/// quasi-statically: its ringing is not resolved by the step, see [`super::linear_step`]).
pub(super) fn oscillator_cubic(
    omega2: f64,
    c: f64,
    (eta, rate): (f64, f64),
    f: [f64; 4],
    (taus, factors): (&[f64; 3], &[(f64, f64, f64); 3]),
    free: bool,
) -> [(f64, f64, f64); 3] {
    let last = taus.iter().copied().fold(0.0, f64::max);
    if omega2 * last * last < 1.0 && c * last < 1.0 {
        return taylor_cubic(omega2, c, (eta, rate), f, taus);
    }
    // The polynomial particular solution, from the highest power down (it cancels against the
    // free response as `1/(ωτ)⁴`, hence the series above for short steps).
    let p3 = f[3] / omega2;
    let p2 = (f[2] - 3.0 * c * p3) / omega2;
    let p1 = (f[1] - 2.0 * c * p2 - 6.0 * p3) / omega2;
    let p0 = (f[0] - c * p1 - 2.0 * p2) / omega2;
    let (y0, dy0) = if free { (eta - p0, rate - p1) } else { (0.0, 0.0) };
    let sigma = 0.5 * c;
    let mut out = [(0.0, 0.0, 0.0); 3];
    for ((o, &tau), &(decay, cos, sinc)) in out.iter_mut().zip(taus).zip(factors) {
        let y = decay * (y0 * cos + (dy0 + sigma * y0) * sinc);
        let dy = decay * (dy0 * cos - (sigma * dy0 + omega2 * y0) * sinc);
        let x = p0 + tau * (p1 + tau * (p2 + tau * p3)) + y;
        let v = p1 + tau * (2.0 * p2 + 3.0 * tau * p3) + dy;
        let load = f[0] + tau * (f[1] + tau * (f[2] + tau * f[3]));
        *o = (x, v, load - c * v - omega2 * x);
    }
    out
}

/// [`oscillator_cubic`] by its Taylor series in `τ` (for `ωτ < 1`, where every term is
/// smaller than the one before): `x⁽ⁿ⁺²⁾ = f⁽ⁿ⁾ − c x⁽ⁿ⁺¹⁾ − ω² x⁽ⁿ⁾` at `τ = 0`. The series
/// stops once its terms beyond the load's (the fifth on) at the longest `τ` are below 1e-17 of
/// the sum so far, both in `x` and in `ẋ` (at most 40 terms).
fn taylor_cubic(omega2: f64, c: f64, (eta, rate): (f64, f64), f: [f64; 4], taus: &[f64; 3]) -> [(f64, f64, f64); 3] {
    const TERMS: usize = 40;
    let last = taus.iter().copied().fold(0.0, f64::max);
    let mut d = [0.0; TERMS + 2];
    (d[0], d[1]) = (eta, rate);
    let (mut factorial, mut power, mut terms) = (1.0, 1.0, TERMS);
    let (mut x, mut v) = (eta, rate);
    for n in 0..TERMS {
        let load = if n < 4 { factorial * f[n] } else { 0.0 };
        d[n + 2] = load - c * d[n + 1] - omega2 * d[n];
        factorial *= (n + 1) as f64;
        power *= last / (n + 1) as f64;
        let (dx, dv) = (d[n + 1] * power, d[n + 2] * power);
        (x, v) = (x + dx, v + dv);
        if n >= 4 && dx.abs() <= 1e-17 * x.abs() && dv.abs() <= 1e-17 * v.abs() {
            terms = n + 2;
            break;
        }
    }
    taus.map(|tau| {
        let (mut x, mut v, mut power) = (0.0, 0.0, 1.0);
        for n in 0..terms {
            x += d[n] * power;
            v += d[n + 1] * power;
            power *= tau / (n + 1) as f64;
        }
        let load = f[0] + tau * (f[1] + tau * (f[2] + tau * f[3]));
        (x, v, load - c * v - omega2 * x)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cubic_response_is_exact() {
        // Reference: a fine RK4 of the same oscillator under the same cubic load.
        let (omega2, c) = (144.8f64.powi(2), 14.5);
        let f = [2.0, -30.0, 4e3, -2e5];
        let taus = [0.004, 0.008, 0.012];
        let factors = taus.map(|t| free_factors(omega2, c, t));
        let out = oscillator_cubic(omega2, c, (1e-3, 0.2), f, (&taus, &factors), true);
        let accel = |t: f64, x: f64, v: f64| f[0] + t * (f[1] + t * (f[2] + t * f[3])) - c * v - omega2 * x;
        let (mut x, mut v, mut t, dt) = (1e-3, 0.2, 0.0, 1e-7);
        for (k, &end) in taus.iter().enumerate() {
            while t < end - 0.5 * dt {
                let (k1x, k1v) = (v, accel(t, x, v));
                let (k2x, k2v) = (v + 0.5 * dt * k1v, accel(t + 0.5 * dt, x + 0.5 * dt * k1x, v + 0.5 * dt * k1v));
                let (k3x, k3v) = (v + 0.5 * dt * k2v, accel(t + 0.5 * dt, x + 0.5 * dt * k2x, v + 0.5 * dt * k2v));
                let (k4x, k4v) = (v + dt * k3v, accel(t + dt, x + dt * k3x, v + dt * k3v));
                x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                t += dt;
            }
            let (ex, ev, ea) = out[k];
            assert!((ex - x).abs() < 1e-10 * x.abs().max(1e-3), "{k}: {ex} vs {x}");
            assert!((ev - v).abs() < 1e-9 * v.abs().max(0.2), "{k}: {ev} vs {v}");
            assert!((ea - accel(t, x, v)).abs() < 1e-6 * ea.abs().max(1.0), "{k}");
        }
        // A step far below the period (the series) against the closed form at its edge.
        let short = [2e-5, 4e-5, 6e-5];
        let series =
            oscillator_cubic(omega2, c, (1e-3, 0.2), f, (&short, &short.map(|t| free_factors(omega2, c, t))), true);
        // Its first terms: x₀ + v₀τ + x₀'' τ²/2 + x₀''' τ³/6, to (ωτ)⁴.
        let (tau, a0) = (6e-5, f[0] - c * 0.2 - omega2 * 1e-3);
        let jerk = f[1] - c * a0 - omega2 * 0.2;
        let x = 1e-3 + 0.2 * tau + 0.5 * a0 * tau * tau + jerk * tau.powi(3) / 6.0;
        assert!((series[2].0 - x).abs() < 1e-10, "{} vs about {x}", series[2].0);
        let edge = [0.0022, 0.0044, 0.0068];
        let closed =
            oscillator_cubic(omega2, c, (1e-3, 0.2), f, (&edge, &edge.map(|t| free_factors(omega2, c, t))), true);
        let taylor = taylor_cubic(omega2, c, (1e-3, 0.2), f, &edge);
        for k in 0..3 {
            assert!((closed[k].0 - taylor[k].0).abs() < 1e-12, "{k}: {:?} vs {:?}", closed[k], taylor[k]);
        }
    }
}
