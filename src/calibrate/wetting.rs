//! The Lucas–Washburn coefficient from a measured front: `l = √(ψ t)` (brief, section 2) for a
//! front `l` measured from where the liquid enters a uniform strip of one paper, at times `t`
//! from first contact. One parameter, `ψ`, fitted to the front positions (residuals in mm).
//!
//! On a strip inclined at `α` the liquid's weight works against the capillary pressure
//! `P_c = ψ φ μ/(2k)`, so the front depends on `k` too: `dl/dt = ψ/(2l) − b`, `b = kρg sin α/(μφ)`
//! ([`Incline`]). Fronts measured there give `ψ` and `k` (hence `P_c`) together
//! ([`fit_inclined_wetting`]); the higher the front climbs towards its rise height `ψ/(2b)`,
//! the better they separate.

use super::least_squares::{fit, Fit, FitError};
use crate::flow::{FeedPath, PathSegment, WashburnPath};
use crate::materials::{WickingMedium, GRAVITY};

/// A fitted Lucas–Washburn coefficient.
#[derive(Debug, Clone, PartialEq)]
pub struct WettingFit {
    /// `ψ`, mm²/s.
    pub washburn_mm2_per_s: f64,
    /// Its 95 % interval, mm²/s.
    pub ci95: (f64, f64),
    /// The fit (residuals in mm).
    pub fit: Fit,
}

/// The front `√(ψ t)`, mm, for `ψ` in mm²/s and `t` in s.
pub fn front_mm(washburn_mm2_per_s: f64, time_s: f64) -> f64 {
    (washburn_mm2_per_s * time_s.max(0.0)).sqrt()
}

/// A starting value: the median of `l²/t` over the rows with `t > 0` and `l > 0`.
fn start(times_s: &[f64], fronts_mm: &[f64]) -> f64 {
    let mut ratios: Vec<f64> =
        times_s.iter().zip(fronts_mm).filter(|(t, l)| **t > 0.0 && **l > 0.0).map(|(t, l)| l * l / t).collect();
    ratios.sort_by(f64::total_cmp);
    ratios.get(ratios.len() / 2).copied().unwrap_or(1.0)
}

/// Fit `ψ` to fronts `fronts_mm` (mm) at `times_s` (s).
pub fn fit_wetting(times_s: &[f64], fronts_mm: &[f64]) -> Result<WettingFit, FitError> {
    if !times_s.iter().zip(fronts_mm).any(|(t, l)| *t > 0.0 && *l > 0.0) {
        return Err(FitError::NoSignal("no row has a time and a front above zero, so no front was measured"));
    }
    let model = |p: &[f64]| Ok(times_s.iter().map(|&t| front_mm(p[0], t)).collect());
    let result = fit(&model, fronts_mm, &[start(times_s, fronts_mm)], &[true])?;
    Ok(WettingFit { washburn_mm2_per_s: result.values[0], ci95: result.ci95[0], fit: result })
}

/// What the front on an inclined strip depends on besides `ψ` and `k`: the incline and the
/// liquid's weight against the paper's pores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Incline {
    /// Incline of the strip, rad: the front climbs for `> 0` (`π/2`: vertical, rising).
    pub angle: f64,
    /// Liquid density, kg/m³.
    pub density: f64,
    /// Liquid viscosity, Pa·s.
    pub viscosity: f64,
    /// Paper porosity.
    pub porosity: f64,
}

impl Incline {
    /// `b = k ρ g sin α/(μ φ)`, m/s: the front moves at `dl/dt = ψ/(2l) − b`.
    fn drain(&self, permeability: f64) -> f64 {
        permeability * self.density * GRAVITY * self.angle.sin() / (self.viscosity * self.porosity)
    }

    /// The capillary pressure `P_c = ψ φ μ/(2k)` of `ψ` (mm²/s) and `k` (m²), Pa.
    pub fn capillary_pressure(&self, washburn_mm2_per_s: f64, permeability: f64) -> f64 {
        washburn_mm2_per_s * 1e-6 * self.porosity * self.viscosity / (2.0 * permeability)
    }

    /// The exact front of a uniform strip at this incline fed from a reservoir at its foot,
    /// mm, at each of `times_s`, for `ψ` (mm²/s) and `k` (m²): the reduced model's front on a
    /// one-segment path ([`WashburnPath`]), `t(l) = (2l²/ψ) f(2bl/ψ)`.
    pub fn fronts_mm(&self, washburn_mm2_per_s: f64, permeability: f64, times_s: &[f64]) -> Vec<f64> {
        let psi = washburn_mm2_per_s * 1e-6;
        let t_max = times_s.iter().fold(0.0_f64, |m, t| m.max(*t));
        // Longer than any front by then: dl/dt ≤ ψ/(2l) + |b|.
        let length = 2.0 * ((psi * t_max).sqrt() + self.drain(permeability).abs() * t_max) + 1e-9;
        let medium = WickingMedium {
            permeability,
            capillary_pressure: self.capillary_pressure(washburn_mm2_per_s, permeability),
            porosity: self.porosity,
            thickness: 1e-4,
            viscosity: self.viscosity,
            density: self.density,
        };
        let path = FeedPath {
            segments: vec![PathSegment {
                length,
                width: 1e-3,
                incline: self.angle,
                medium,
                evaporation: 0.0,
                exposed_faces: 1.0,
            }],
        };
        let front = WashburnPath::new(&path, 0.0);
        times_s.iter().map(|&t| front.position_at(t) * 1e3).collect()
    }
}

/// `ψ` and `k` fitted together to fronts measured on an inclined strip.
#[derive(Debug, Clone, PartialEq)]
pub struct InclinedWettingFit {
    /// `ψ`, mm²/s, and its 95 % interval.
    pub washburn_mm2_per_s: (f64, (f64, f64)),
    /// `k`, m², and its 95 % interval (NaN where the data cannot identify it).
    pub permeability_m2: (f64, (f64, f64)),
    /// `P_c = ψ φ μ/(2k)`, Pa, and its 95 % interval from the covariance of `ln ψ` and `ln k`.
    pub capillary_pressure_pa: (f64, (f64, f64)),
    /// The correlation of `ψ` and `k`.
    pub correlation: f64,
    /// The fit (parameters `[ψ, k]`, residuals in mm).
    pub fit: Fit,
}

/// Fit `ψ` and `k` to fronts `fronts_mm` (mm) at `times_s` (s) on a strip at `incline`,
/// starting `k` from `permeability_start` (m²). A level strip leaves `k` unidentifiable: it
/// is then held at its start.
pub fn fit_inclined_wetting(
    times_s: &[f64],
    fronts_mm: &[f64],
    incline: &Incline,
    permeability_start: f64,
) -> Result<InclinedWettingFit, FitError> {
    if !times_s.iter().zip(fronts_mm).any(|(t, l)| *t > 0.0 && *l > 0.0) {
        return Err(FitError::NoSignal("no row has a time and a front above zero, so no front was measured"));
    }
    let model = |p: &[f64]| Ok(incline.fronts_mm(p[0], p[1], times_s));
    let start = [start(times_s, fronts_mm), permeability_start];
    let r = fit(&model, fronts_mm, &start, &[true, true])?;
    let (psi, k) = (r.values[0], r.values[1]);
    let pc = incline.capillary_pressure(psi, k);
    // ln P_c = ln ψ − ln k + const: its variance from the relative errors and their correlation.
    let (sp, sk, c) = (r.std_errors[0] / psi, r.std_errors[1] / k, r.correlation[0][1]);
    let spc = (sp * sp + sk * sk - 2.0 * c * sp * sk).sqrt() * pc;
    Ok(InclinedWettingFit {
        washburn_mm2_per_s: (psi, r.ci95[0]),
        permeability_m2: (k, r.ci95[1]),
        capillary_pressure_pa: (pc, (pc - r.t_quantile * spc, pc + r.t_quantile * spc)),
        correlation: c,
        fit: r,
    })
}

/// The warnings of a wetting fit of `fronts` (mm): large residuals, and with an incline
/// (`(degrees, its joint fit)`) a permeability the fronts cannot give.
pub fn wetting_warnings(fit: &Fit, inclined: Option<(f64, &InclinedWettingFit)>, fronts: &[f64]) -> Vec<String> {
    let largest = fronts.iter().fold(0.0_f64, |m, v| m.max(*v));
    let mut warnings = Vec::new();
    if fit.residual_std > 0.1 * largest {
        let model = if inclined.is_some() { "the inclined front" } else { "l = sqrt(psi t)" };
        warnings.push(format!(
            "the residuals are large ({:.3} mm against a largest front of {largest:.3} mm): the front may not follow {model} (an offset in time, a width change, evaporation)",
            fit.residual_std
        ));
    }
    if let Some((deg, f)) = inclined {
        if !f.fit.identifiable[1] {
            warnings.push(format!("permeability_m2 cannot be fitted from fronts at {deg} degrees (on a level strip only k P_c enters the front): it is held at {:e}", f.permeability_m2.0));
        } else if f.permeability_m2.1 .1 - f.permeability_m2.1 .0 > f.permeability_m2.0 {
            // ψ and k are always correlated (both speed the early front; 0.97 on a vertical
            // strip whose front climbs half its rise height): the interval says how well.
            warnings.push(format!("the 95 % interval of permeability_m2 is wider than +-50 % (correlation with psi {:.3}): these fronts barely determine it (a front that climbs closer to its rise height, or a steeper strip, would)", f.correlation));
        }
    }
    warnings
}
