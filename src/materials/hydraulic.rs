//! Hydraulic functions of a partly saturated paper: the water retention curve `S(h)`, the
//! relative permeability `k_r(S)`, the capillary capacity `dθ/dh` and the moisture
//! diffusivity `D(S) = K k_r(S) / (dθ/dh)` of Richards' equation (docs/model.md, "Partial
//! saturation").
//!
//! `S = (θ − θ_r)/(θ_s − θ_r)` is the effective saturation, `θ` the volumetric water content,
//! `h < 0` the pressure head (m of the liquid), `K = k ρ g / μ` the saturated hydraulic
//! conductivity (m/s).
//! - **van Genuchten–Mualem** (van Genuchten 1980, Mualem 1976): `S = [1 + (α|h|)^n]^{−m}`,
//!   `m = 1 − 1/n`, `k_r = S^{1/2} [1 − (1 − S^{1/m})^m]²`. Then
//!   `dθ/dh = Δθ α m n (1 − S^{1/m})^m S^{1/m}`, which vanishes at `S = 1`: `D` is infinite
//!   there (integrably, as `(1 − S)^{−m}`) and falls to zero at `S = 0` as `S^{1/m − 1/2}`.
//! - **Brooks–Corey** (Brooks and Corey 1964): `S = (h_b/|h|)^λ` for `|h| > h_b`, else 1, with
//!   the entry head `h_b = p_b/(ρ g)`; `k_r = S^{3 + 2/λ}` (Burdine); so
//!   `dθ/dh = Δθ λ S^{1 + 1/λ} / h_b` and `D = K h_b S^{2 + 1/λ} / (λ Δθ)`, finite at `S = 1`.

/// The retention and permeability law of a paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RetentionCurve {
    /// van Genuchten–Mualem: `alpha` in 1/m of pressure head, `n > 1`.
    VanGenuchten { alpha: f64, n: f64 },
    /// Brooks–Corey: the entry head `entry_head` (m of liquid, > 0) and the pore-size index
    /// `lambda > 0`.
    BrooksCorey { entry_head: f64, lambda: f64 },
}

/// The hydraulic properties of one paper filled with one liquid, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydraulic {
    /// The retention curve.
    pub curve: RetentionCurve,
    /// Residual water content `θ_r`, dimensionless.
    pub water_content_residual: f64,
    /// Saturated water content `θ_s`, dimensionless.
    pub water_content_saturated: f64,
    /// Saturated hydraulic conductivity `K = k ρ g / μ`, m/s.
    pub conductivity: f64,
}

impl Hydraulic {
    /// `θ_s − θ_r`.
    pub fn water_content_range(&self) -> f64 {
        self.water_content_saturated - self.water_content_residual
    }

    /// Water content at effective saturation `s`.
    pub fn water_content(&self, s: f64) -> f64 {
        self.water_content_residual + self.water_content_range() * s
    }

    /// Effective saturation at water content `theta` (not clamped).
    pub fn effective_saturation(&self, theta: f64) -> f64 {
        (theta - self.water_content_residual) / self.water_content_range()
    }

    /// Effective saturation at pressure head `h`, m (1 for `h ≥ 0`).
    pub fn saturation_at_head(&self, h: f64) -> f64 {
        if h >= 0.0 {
            return 1.0;
        }
        match self.curve {
            RetentionCurve::VanGenuchten { alpha, n } => (1.0 + (alpha * -h).powf(n)).powf(-(1.0 - 1.0 / n)),
            RetentionCurve::BrooksCorey { entry_head, lambda } => {
                if -h <= entry_head {
                    1.0
                } else {
                    (entry_head / -h).powf(lambda)
                }
            }
        }
    }

    /// Pressure head at effective saturation `s` in (0, 1], m (≤ 0; the entry head for
    /// Brooks–Corey at `s = 1`, 0 for van Genuchten).
    pub fn head_at_saturation(&self, s: f64) -> f64 {
        match self.curve {
            RetentionCurve::VanGenuchten { alpha, n } => {
                let m = 1.0 - 1.0 / n;
                -(s.powf(-1.0 / m) - 1.0).max(0.0).powf(1.0 / n) / alpha
            }
            RetentionCurve::BrooksCorey { entry_head, lambda } => -entry_head * s.powf(-1.0 / lambda),
        }
    }

    /// Relative permeability at effective saturation `s` (clamped to [0, 1]).
    pub fn relative_permeability(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        match self.curve {
            RetentionCurve::VanGenuchten { n, .. } => {
                let m = 1.0 - 1.0 / n;
                let inner = 1.0 - (1.0 - s.powf(1.0 / m)).powf(m);
                s.sqrt() * inner * inner
            }
            RetentionCurve::BrooksCorey { lambda, .. } => s.powf(3.0 + 2.0 / lambda),
        }
    }

    /// Capillary capacity `dθ/dh` at effective saturation `s`, 1/m (0 at full saturation for
    /// van Genuchten).
    pub fn capacity(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        let range = self.water_content_range();
        match self.curve {
            RetentionCurve::VanGenuchten { alpha, n } => {
                let m = 1.0 - 1.0 / n;
                let x = s.powf(1.0 / m);
                range * alpha * m * n * (1.0 - x).powf(m) * x
            }
            RetentionCurve::BrooksCorey { entry_head, lambda } => {
                range * lambda * s.powf(1.0 + 1.0 / lambda) / entry_head
            }
        }
    }

    /// Moisture diffusivity `D = K k_r / (dθ/dh)` at effective saturation `s` in (0, 1), m²/s
    /// (written without the cancelling factors, so that it stays finite wherever it is).
    pub fn diffusivity(&self, s: f64) -> f64 {
        self.diffusivity_with_deficit(s, 1.0 - s)
    }

    /// [`Hydraulic::diffusivity`] with the deficit `1 − s` given separately, so that it keeps
    /// its precision next to full saturation, where `D` of van Genuchten grows as
    /// `(1 − s)^{−m}`.
    pub fn diffusivity_with_deficit(&self, s: f64, deficit: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        let range = self.water_content_range();
        match self.curve {
            RetentionCurve::VanGenuchten { alpha, n } => {
                let m = 1.0 - 1.0 / n;
                // 1 − S^{1/m}, and 1 − (1 − S^{1/m})^m, each without cancellation.
                let one_minus_x = -((-deficit).ln_1p() / m).exp_m1();
                let x = 1.0 - one_minus_x;
                let inner = -(m * one_minus_x.ln()).exp_m1();
                self.conductivity * s.sqrt() * inner * inner / (range * alpha * m * n * one_minus_x.powf(m) * x)
            }
            RetentionCurve::BrooksCorey { entry_head, lambda } => {
                self.conductivity * entry_head * s.powf(2.0 + 1.0 / lambda) / (lambda * range)
            }
        }
    }

    /// Whether `D` is infinite at full saturation (van Genuchten), so that a solver must
    /// stretch its grid there.
    pub fn singular_at_saturation(&self) -> bool {
        matches!(self.curve, RetentionCurve::VanGenuchten { .. })
    }

    /// The exponent `q` of the stretch `S = 1 − w^q` that removes the singularity of `D` at
    /// `S = 1` from `∫ D dS` (`D ~ (1 − S)^{−m}` for van Genuchten: `q = n`), 1 otherwise.
    pub fn saturation_stretch(&self) -> f64 {
        match self.curve {
            RetentionCurve::VanGenuchten { n, .. } => n,
            RetentionCurve::BrooksCorey { .. } => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vg() -> Hydraulic {
        Hydraulic {
            curve: RetentionCurve::VanGenuchten { alpha: 0.2555, n: 2.3521 },
            water_content_residual: 0.0473,
            water_content_saturated: 0.945,
            conductivity: 5.5e-13 * 1000.0 * 9.81 / 1e-3,
        }
    }

    #[test]
    fn head_and_saturation_invert_each_other() {
        let bc = Hydraulic { curve: RetentionCurve::BrooksCorey { entry_head: 0.3, lambda: 2.0 }, ..vg() };
        for h in [vg(), bc] {
            for s in [0.01, 0.3, 0.7, 0.999] {
                assert!((h.saturation_at_head(h.head_at_saturation(s)) - s).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn capacity_is_the_derivative_of_the_retention_curve() {
        // Central difference in h, step 1e-6 m: measured error below 1e-8 relative.
        let bc = Hydraulic { curve: RetentionCurve::BrooksCorey { entry_head: 0.3, lambda: 2.0 }, ..vg() };
        for h in [vg(), bc] {
            for s in [0.05, 0.4, 0.8] {
                let head = h.head_at_saturation(s);
                let dh = 1e-6;
                let fd = h.water_content_range() * (h.saturation_at_head(head + dh) - h.saturation_at_head(head - dh))
                    / (2.0 * dh);
                assert!((fd - h.capacity(s)).abs() < 1e-6 * fd.abs(), "{fd} {}", h.capacity(s));
                let d = h.conductivity * h.relative_permeability(s) / h.capacity(s);
                assert!((d - h.diffusivity(s)).abs() < 1e-12 * d);
            }
        }
    }
}
