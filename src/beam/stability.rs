//! Buckling of the cantilever under the compression `P = m_f u² − N`: beyond the critical load
//! the straight solution is not unique, and no number from the solver can be trusted.
//!
//! Two checks, either of which flags the beam unstable:
//! - **approach**: the Rayleigh quotient of the compression with the first buckling mode of
//!   the uniform cantilever, `φ = 1 − cos(πx/2L)`, gives the load factor
//!   `λ = ∫ EI φ''² / ∫ P φ'²`; the beam is flagged when `1/λ` reaches [`APPROACH`]. For a
//!   uniform strip `λ = 1` exactly at the Euler load `π² EI / (4L²)`; a compression confined
//!   to a short wet segment near the clamp (a fast front at the start of wetting) has a large
//!   `λ` and is rightly not flagged.
//! - **crossing**: the determinant of the system has changed sign against the unloaded one (an
//!   eigenvalue has crossed zero, whatever the distribution).

use super::fdm::NodalBeam;
use crate::numerics::banded::FactorInfo;

/// Fraction of the critical load at which the approach to buckling is flagged.
pub const APPROACH: f64 = 0.995;

/// A beam found unstable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Buckling {
    /// The largest compression, N.
    pub load: f64,
    /// The largest compression at the critical load factor, N.
    pub critical: f64,
}

/// The load fraction `1/λ` of the beam's compression (0 for no compression).
pub fn load_fraction(beam: &NodalBeam) -> f64 {
    let n = beam.nodes();
    let h = beam.spacing;
    let length = h * (n - 1) as f64;
    let k = std::f64::consts::PI / (2.0 * length);
    let bending: f64 = (0..n)
        .map(|i| {
            let weight = if i == 0 || i == n - 1 { h / 2.0 } else { h };
            beam.rigidity[i] * (k * k * (k * i as f64 * h).cos()).powi(2) * weight
        })
        .sum();
    let axial: f64 =
        (0..n - 1).map(|i| beam.interval_compression[i] * (k * (k * (i as f64 + 0.5) * h).sin()).powi(2) * h).sum();
    (axial / bending).max(0.0)
}

/// The load fraction `1/λ` of a profile's fluid compression alone, in closed form: with
/// `φ = 1 − cos(ks)`, `k = π/2L`, each piece adds `P k² ∫ sin² ks` to the numerator and
/// `EI k⁴ ∫ cos² ks` to the denominator.
pub fn fluid_load_fraction(profile: &super::profile::StripProfile) -> f64 {
    let length = profile.length();
    let k = std::f64::consts::PI / (2.0 * length);
    // ∫ sin² ks ds and ∫ cos² ks ds from a to b.
    let sin2 = |a: f64, b: f64| 0.5 * (b - a) - ((2.0 * k * b).sin() - (2.0 * k * a).sin()) / (4.0 * k);
    let (mut axial, mut bending, mut start) = (0.0, 0.0, 0.0);
    for p in &profile.pieces {
        let end = start + p.length;
        axial += p.compression * k * k * sin2(start, end);
        bending += p.rigidity * k.powi(4) * (p.length - sin2(start, end));
        start = end;
    }
    (axial / bending).max(0.0)
}

/// Check `beam` (solved with pivot facts `info`) against buckling. `unloaded_sign` is the
/// determinant sign of the same system without compression.
pub fn check(beam: &NodalBeam, info: &FactorInfo, unloaded_sign: i8) -> Result<(), Buckling> {
    let load = beam.compression.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let fraction = load_fraction(beam);
    if fraction >= APPROACH || info.det_sign != unloaded_sign {
        let critical = if fraction > 0.0 { load / fraction } else { f64::NAN };
        return Err(Buckling { load, critical });
    }
    Ok(())
}
