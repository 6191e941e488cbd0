//! The Lucas–Washburn coefficient from a measured front: `l = √(ψ t)` (brief, section 2) for a
//! front `l` measured from where the liquid enters a uniform strip of one paper, at times `t`
//! from first contact. One parameter, `ψ`, fitted to the front positions (residuals in mm).

use super::least_squares::{fit, Fit, FitError};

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
        return Err(FitError::Start("no row has a time and a front above zero, so no front was measured".into()));
    }
    let model = |p: &[f64]| Ok(times_s.iter().map(|&t| front_mm(p[0], t)).collect());
    let result = fit(&model, fronts_mm, &[start(times_s, fronts_mm)], &[true])?;
    Ok(WettingFit { washburn_mm2_per_s: result.values[0], ci95: result.ci95[0], fit: result })
}
