//! One step of the reduced dynamic strip's linear part, exactly: the modes of `M q̈ + K q` at an
//! instant and the exact response of each to a load linear over the step, with the error the
//! linear interpolation leaves (used by [`super::arc_modal`]).

use crate::beam::ritz::{Coordinates, DofMatrix, DOF};

use super::arc_modal::CONTROLLED_MODES;

/// The modes of `M q̈ + K q` at one instant: `q = T η`, `Tᵀ M T = I`, `Tᵀ K T = diag(ω²)`.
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
