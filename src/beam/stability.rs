//! Buckling of the cantilever under the compression `m_f u² − N`: beyond the critical load the
//! straight solution is not unique, and no number from the solver can be trusted.
//!
//! Two checks, either of which flags the beam unstable: the compression reaches
//! `APPROACH` of the Euler load `π² EI_min / (4 L²)` (exact for a uniform strip, conservative
//! otherwise), or the determinant of the system has changed sign against the unloaded one
//! (an eigenvalue has crossed zero, whatever the distribution).

use super::banded::FactorInfo;
use super::fdm::NodalBeam;

/// Fraction of the Euler load at which the approach to buckling is flagged.
pub const APPROACH: f64 = 0.995;

/// A beam found unstable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Buckling {
    /// The largest compression, N.
    pub load: f64,
    /// The critical (Euler) load, N.
    pub critical: f64,
}

/// Euler load of the cantilever with the beam's smallest rigidity, N.
pub fn euler_load(beam: &NodalBeam) -> f64 {
    let length = beam.spacing * (beam.nodes() - 1) as f64;
    let ei = beam.rigidity.iter().copied().fold(f64::INFINITY, f64::min);
    crate::analytic::cantilever_buckling_load(length, ei)
}

/// Check `beam` (solved with pivot facts `info`) against buckling. `unloaded_sign` is the
/// determinant sign of the same system without compression.
pub fn check(beam: &NodalBeam, info: &FactorInfo, unloaded_sign: i8) -> Result<(), Buckling> {
    let load = beam.compression.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let critical = euler_load(beam);
    if load >= APPROACH * critical || info.det_sign != unloaded_sign {
        return Err(Buckling { load, critical });
    }
    Ok(())
}
