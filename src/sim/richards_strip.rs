//! The reduced Richards strip (issue 24): an unloaded strip fed at the clamp whose paper wets
//! by the similarity profile `S(x, t) = f(x/√t)` of a uniform paper, so that the stress-free
//! curvature `κ_h(x, t)` follows the local saturation through seed eqs. 9–10 (`ε_h = ε_max S^A`,
//! `E_p = E_dry e^{−B S}`) instead of the sharp front's all-or-nothing. Without loads the
//! centreline is `θ(s) = ∫_0^s κ_h ds'` and the tip's mid-plane travel `z = ∫_0^L sin θ ds`
//! (brief, section 3), by composite Simpson on a uniform grid.
//!
//! Exact while the profile is self-similar: one paper, one width, the inlet at the clamp held
//! at saturation and the wetting not yet at the tip (the profile's reach `λ_max √t < L`); past
//! that, the closed end turns the flux back and only the finite-volume column is exact
//! (docs/model.md, "Partial saturation").

use crate::flow::richards::Similarity;
use crate::materials::Laminate;

/// The clamp-fed strip wetting by a similarity profile.
#[derive(Debug, Clone)]
pub struct RichardsStrip {
    /// Curvature `κ_h(S)` at the Simpson nodes' saturations is evaluated through this laminate.
    pub laminate: Laminate,
    /// Strip length, m.
    pub length: f64,
    /// The similarity profile of the strip's paper.
    pub profile: Similarity,
    /// Simpson intervals (even).
    pub intervals: usize,
}

impl RichardsStrip {
    /// Stress-free curvature at arc length `s` at time `t`, 1/m.
    pub fn curvature(&self, s: f64, t: f64) -> f64 {
        let saturation = if t > 0.0 { self.profile.saturation(s / t.sqrt()) } else { self.profile.initial };
        self.laminate.section_at(saturation).eigencurvature
    }

    /// Whether the profile is still exact at `t`: the wetting has not reached the tip.
    pub fn is_self_similar(&self, t: f64) -> bool {
        self.profile.reach() * t.sqrt() < self.length
    }

    /// Tip rotation and mid-plane travel toward the tape at time `t`: (rad, m).
    pub fn tip(&self, t: f64) -> (f64, f64) {
        let n = self.intervals + self.intervals % 2;
        let h = self.length / n as f64;
        // θ at the nodes by Simpson over each pair of intervals, with the midpoints' θ by the
        // trapezoid-corrected half step; z by Simpson on sin θ.
        let kappa: Vec<f64> = (0..=2 * n).map(|k| self.curvature(0.5 * h * k as f64, t)).collect();
        let mut theta = vec![0.0; n + 1];
        for i in 0..n {
            // Simpson over [s_i, s_{i+1}] with its midpoint.
            theta[i + 1] = theta[i] + h / 6.0 * (kappa[2 * i] + 4.0 * kappa[2 * i + 1] + kappa[2 * i + 2]);
        }
        let mut z = 0.0;
        for i in (0..n).step_by(2) {
            z += h / 3.0 * (theta[i].sin() + 4.0 * theta[i + 1].sin() + theta[i + 2].sin());
        }
        (theta[n], z)
    }
}
