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

/// The load fraction `1/λ` of the beam's compression (0 for no compression). The mode's
/// `cos ks` and `sin ks` at the nodes and the interval midpoints come from the rotation by
/// `kh/2` applied step by step (the beam takes this at every dynamic step).
pub fn load_fraction(beam: &NodalBeam) -> f64 {
    if beam.interval_compression.iter().all(|&p| p <= 0.0) {
        return 0.0;
    }
    let n = beam.nodes();
    let h = beam.spacing;
    let length = h * (n - 1) as f64;
    let k = std::f64::consts::PI / (2.0 * length);
    let (sin_half, cos_half) = (k * h / 2.0).sin_cos();
    let rotate = |(c, s): (f64, f64)| (c * cos_half - s * sin_half, s * cos_half + c * sin_half);
    let (mut bending, mut axial) = (0.0, 0.0);
    let mut at_node = (1.0, 0.0);
    for i in 0..n {
        let weight = if i == 0 || i == n - 1 { h / 2.0 } else { h };
        bending += beam.rigidity[i] * (k * k * at_node.0).powi(2) * weight;
        let mid = rotate(at_node);
        if i + 1 < n {
            axial += beam.interval_compression[i] * (k * mid.1).powi(2) * h;
        }
        at_node = rotate(mid);
    }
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
    // The quotient is at most the largest compression over the smallest `EI k²` (the mode's
    // sums of `sin²` and `cos²` on the nodes are both L/2 exactly): below the approach, it
    // need not be summed.
    let largest = beam.interval_compression.iter().copied().fold(0.0, f64::max);
    let stiffest = beam.rigidity.iter().copied().fold(f64::INFINITY, f64::min);
    let k = std::f64::consts::PI / (2.0 * beam.spacing * (beam.nodes() - 1) as f64);
    if largest < APPROACH * stiffest * k * k && info.det_sign == unloaded_sign {
        return Ok(());
    }
    let fraction = load_fraction(beam);
    if fraction >= APPROACH || info.det_sign != unloaded_sign {
        let critical = if fraction > 0.0 { load / fraction } else { f64::NAN };
        return Err(Buckling { load, critical });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::profile::{ProfilePiece, StripProfile};

    #[test]
    fn load_fraction_matches_the_quotient_with_the_mode_evaluated_directly() {
        let compressed =
            |length: f64, p: f64| ProfilePiece { compression: p, ..ProfilePiece::unloaded(length, 0.0, 2e-7, 1e-3) };
        let profile = StripProfile::new(vec![compressed(0.007, 1e-3), compressed(0.013, -2e-5)]);
        let beam = NodalBeam::new(&profile, 57);
        let (n, h) = (beam.nodes(), beam.spacing);
        let k = std::f64::consts::PI / (2.0 * h * (n - 1) as f64);
        let bending: f64 = (0..n)
            .map(|i| {
                let weight = if i == 0 || i == n - 1 { h / 2.0 } else { h };
                beam.rigidity[i] * (k * k * (k * i as f64 * h).cos()).powi(2) * weight
            })
            .sum();
        let axial: f64 =
            (0..n - 1).map(|i| beam.interval_compression[i] * (k * (k * (i as f64 + 0.5) * h).sin()).powi(2) * h).sum();
        let direct = axial / bending;
        assert!(direct > 0.0);
        assert!((load_fraction(&beam) - direct).abs() < 1e-13 * direct, "{} vs {direct}", load_fraction(&beam));
        let k = std::f64::consts::PI / (2.0 * h * (n - 1) as f64);
        let bound = 1e-3 / (2e-7 * k * k);
        assert!(direct <= bound, "{direct} over the bound {bound}");
        let relaxed = StripProfile::new(vec![compressed(0.02, -1e-3)]);
        assert_eq!(load_fraction(&NodalBeam::new(&relaxed, 57)), 0.0);
    }
}
