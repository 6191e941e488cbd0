//! Plain typed inputs of a valve simulation, SI units. The design layer builds these from a
//! design file; nothing here knows about files.

use crate::flow::hsmac::HsmacSettings;
use crate::flow::FeedPath;
use crate::materials::Laminate;

/// Which end of the strip the liquid enters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedSide {
    /// Through the clamped end; the wet part grows from the clamp.
    Clamp,
    /// At the free end; the wet part grows from the tip.
    Tip,
}

/// Direction of gravity, perpendicular to the undeformed strip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gravity {
    /// No weight (strip vertical in its plane, or weight neglected).
    None,
    /// Weight pulls the strip toward its tape side.
    TowardTape,
    /// Weight pulls the strip away from its tape side.
    AwayFromTape,
}

impl Gravity {
    /// Signed gravitational acceleration along `z` (toward the tape), m/s².
    pub fn acceleration(self) -> f64 {
        match self {
            Gravity::None => 0.0,
            Gravity::TowardTape => crate::materials::GRAVITY,
            Gravity::AwayFromTape => -crate::materials::GRAVITY,
        }
    }
}

/// Which model to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// The reduced model wherever it is exact, the full one elsewhere.
    Auto,
    /// Exact Lucas–Washburn front and exact arcs.
    Reduced,
    /// HSMAC flow coupled to the finite-difference beam.
    Full,
}

/// Beam mode of the full model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamMode {
    /// Dynamic only when the strip wets within a hundred bending periods.
    Auto,
    /// Drop `m ẅ + c ẇ`.
    QuasiStatic,
    /// Newmark average acceleration.
    Dynamic,
}

/// Everything a valve simulation needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSpec {
    /// Feed path: channel segments then the strip (last segment).
    pub path: FeedPath,
    /// The strip's laminate (paper, tape, fluid, width).
    pub laminate: Laminate,
    /// Strip length from clamp to tip, m.
    pub strip_length: f64,
    /// Which end the liquid enters.
    pub feed_side: FeedSide,
    /// Tip travel that closes the valve, m.
    pub gap: f64,
    /// Gravity across the strip.
    pub gravity: Gravity,
    /// Requested fidelity.
    pub fidelity: Fidelity,
    /// End of simulated time, s.
    pub t_end: f64,
    /// Node count of the flow grid and the beam.
    pub cells: usize,
    /// Reservoir head at the inlet, Pa (gauge).
    pub inlet_pressure: f64,
    /// Incline of the feed path above horizontal, rad.
    pub path_incline: f64,
    /// Modal damping ratio of the dynamic beam.
    pub damping_ratio: f64,
    /// Applied axial tension, N.
    pub axial_tension: f64,
    /// Scale of the fluid-conveying term `m_f u²`.
    pub dynamic_pressure_scale: f64,
    /// Settings of the HSMAC flow solver.
    pub hsmac: HsmacSettings,
    /// Beam mode of the full model.
    pub beam_mode: BeamMode,
}
