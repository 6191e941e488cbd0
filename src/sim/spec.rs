//! Plain typed inputs of a valve simulation, SI units. The design layer builds these from a
//! design file; nothing here knows about files.

use crate::flow::hsmac::HsmacSettings;
use crate::flow::FeedPath;
use crate::materials::{Laminate, GRAVITY};

/// Which end of the strip the liquid enters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedSide {
    /// Through the clamped end; the wet part grows from the clamp.
    Clamp,
    /// At the free end; the wet part grows from the tip.
    Tip,
}

impl FeedSide {
    /// Name in files and results: "clamp" or "tip".
    pub fn name(self) -> &'static str {
        match self {
            FeedSide::Clamp => "clamp",
            FeedSide::Tip => "tip",
        }
    }
}

/// Which way gravity bends the strip: the face that points down when the strip is level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gravity {
    /// The strip stands on its edge (its bending plane holds no vertical): the weight does not
    /// bend it, though it still acts along an inclined strip and its flow.
    None,
    /// The tape face points down: the weight bends the strip toward the tape side.
    TowardTape,
    /// The paper face points down: the weight bends the strip away from the tape side.
    AwayFromTape,
}

/// The weight's direction in the strip's frame, per unit mass (m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    /// Across the undeformed strip, toward the tape: `±g cos α` (0 on its edge).
    pub across: f64,
    /// Along the undeformed strip, from the clamp toward the tip: `−g sin α`, with `α` the
    /// rise of the tip above the clamp.
    pub along: f64,
}

/// Which point of the tip closes the valve on the pad.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClosingPoint {
    /// The corner of the tip's face toward the pad (the tape face, when the strip curls toward
    /// the tape): the pad stands `gap` above that face of the flat strip (docs/model.md).
    #[default]
    FacingCorner,
    /// The tip of the laminate's mid-plane, as if the strip had no thickness: the reading of
    /// the references computed before the gap was the clearance (a library setting, not a
    /// design key).
    MidPlane,
}

/// Which model to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// The reduced model wherever its neglected effects are within the error budget.
    Auto,
    /// Exact Lucas–Washburn front and the exact quasi-static strip.
    Reduced,
    /// HSMAC flow coupled to the finite-difference beam.
    Full,
}

impl Fidelity {
    /// Name in files: "auto", "reduced" or "full".
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Auto => "auto",
            Fidelity::Reduced => "reduced",
            Fidelity::Full => "full",
        }
    }
}

/// Beam mode of the full model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamMode {
    /// Dynamic only where the strip's inertia changes a reported number by more than the
    /// error budget.
    Auto,
    /// Drop `m ẅ + c ẇ`.
    QuasiStatic,
    /// HHT-α time stepping of the strip.
    Dynamic,
}

/// Everything a valve simulation needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSpec {
    /// Feed path: channel segments then the strip (last segment), each with its incline.
    pub path: FeedPath,
    /// The strip's laminate (paper, tape, fluid, width).
    pub laminate: Laminate,
    /// Strip length from clamp to tip, m.
    pub strip_length: f64,
    /// Which end the liquid enters.
    pub feed_side: FeedSide,
    /// Clearance between the pad and the strip's facing surface at rest (the flat strip),
    /// m: the facing corner of the tip closes the valve when it has travelled this far.
    pub gap: f64,
    /// Which point of the tip is observed against the gap.
    pub closing_point: ClosingPoint,
    /// Which way the weight bends the strip.
    pub gravity: Gravity,
    /// Requested fidelity.
    pub fidelity: Fidelity,
    /// End of simulated time, s.
    pub t_end: f64,
    /// Cells of the flow grid on the strip.
    pub cells: usize,
    /// Nodes of the beam (finite-difference beam, and the quasi-static strip under loads).
    pub beam_nodes: usize,
    /// Reservoir head at the inlet, Pa (gauge).
    pub inlet_pressure: f64,
    /// Modal damping ratio of the dynamic beam.
    pub damping_ratio: f64,
    /// Applied axial tension, N: a dead force at the tip along the undeformed strip.
    pub axial_tension: f64,
    /// Scale of the fluid-conveying term `m_f u²`.
    pub dynamic_pressure_scale: f64,
    /// Settings of the HSMAC flow solver.
    pub hsmac: HsmacSettings,
    /// Beam mode of the full model.
    pub beam_mode: BeamMode,
    /// Relative error `auto` may accept on every reported number.
    pub error_budget: f64,
    /// Largest estimated work of a run, in node-steps (see [`crate::sim::budget`]).
    pub max_work: f64,
    /// Which path segments' permeabilities are estimates, one flag per segment of `path`: a
    /// run says how much its times depend on them ([`crate::sim::permeability`]).
    pub estimated_permeability: Vec<bool>,
    /// Liquid applied at the inlet, m³ (infinite: unlimited): the fronts stop when the wetted
    /// pore volume and the evaporated volume reach it.
    pub sample_volume: f64,
}

impl ValveSpec {
    /// Height of the pad's near face above the flat strip's mid-plane, m: the gap above the
    /// facing surface, which lies half the laminate above the mid-plane.
    pub fn pad_height(&self) -> f64 {
        self.gap + 0.5 * self.facing_thickness()
    }

    /// The thickness whose facing corner the gap is measured to, m: the laminate's, or 0 for
    /// the mid-plane.
    pub fn facing_thickness(&self) -> f64 {
        match self.closing_point {
            ClosingPoint::FacingCorner => self.laminate.thickness(),
            ClosingPoint::MidPlane => 0.0,
        }
    }

    /// Rise of the strip's tip above its clamp, rad: the strip's flow incline, reversed when
    /// the liquid enters at the tip.
    pub fn strip_axis_incline(&self) -> f64 {
        let flow = self.path.strip().incline;
        match self.feed_side {
            FeedSide::Clamp => flow,
            FeedSide::Tip => -flow,
        }
    }

    /// The weight's direction in the strip's frame.
    pub fn orientation(&self) -> Orientation {
        let alpha = self.strip_axis_incline();
        let side = match self.gravity {
            Gravity::None => 0.0,
            Gravity::TowardTape => 1.0,
            Gravity::AwayFromTape => -1.0,
        };
        Orientation { across: side * GRAVITY * alpha.cos(), along: -GRAVITY * alpha.sin() }
    }
}
