//! The strip in one saturation state after another: from the wetted length (and the flux
//! through the strip) to the [`StripProfile`] the beam solvers take. Saturation is binary (a
//! sharp front), so there are two section states, dry and fully wet. Both models use it.

use crate::beam::profile::{ProfilePiece, StripProfile};
use crate::beam::Pose;
use crate::materials::section::BilayerSection;

use super::spec::{FeedSide, ValveSpec};

/// Section, mass and weight of the strip in one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionState {
    /// The bonded section (its eigencurvature and rigidity).
    pub section: BilayerSection,
    /// Mass per length, strip and liquid, kg/m.
    pub mass: f64,
    /// Mass per length of the liquid alone, kg/m.
    pub liquid_mass: f64,
}

/// The strip of one valve.
#[derive(Debug, Clone)]
pub struct StripModel {
    /// The fully wet state.
    pub wet: SectionState,
    /// The dry state.
    pub dry: SectionState,
    /// Strip length, m.
    pub length: f64,
    /// Which end the liquid enters.
    pub feed_side: FeedSide,
    /// Weight per mass across and along the strip, m/s².
    weight: [f64; 2],
    axial_tension: f64,
    fluid_scale: f64,
    /// Pore area `φ w h` of the strip's paper, m².
    pore_area: f64,
    /// The thickness whose facing corner closes the valve, m ([`ValveSpec::facing_thickness`]).
    pub facing_thickness: f64,
}

/// Travel of the reported points, m, toward the tape side, from the flat unloaded strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// The facing corner of the tip: the point that closes the valve on the pad.
    pub tip: f64,
    /// The strip point at the wetting front (on the mid-plane).
    pub front_point: f64,
    /// The tip of the mid-plane.
    pub midplane: f64,
}

impl StripModel {
    /// The strip of `spec`.
    pub fn new(spec: &ValveSpec) -> StripModel {
        let lam = &spec.laminate;
        let state = |a: f64| SectionState {
            section: lam.section_at(a),
            mass: lam.mass_per_length(a),
            liquid_mass: lam.liquid_mass_per_length(a),
        };
        let o = spec.orientation();
        StripModel {
            wet: state(1.0),
            dry: state(0.0),
            length: spec.strip_length,
            feed_side: spec.feed_side,
            weight: [o.across, o.along],
            axial_tension: spec.axial_tension,
            fluid_scale: spec.dynamic_pressure_scale,
            pore_area: lam.paper.porosity * lam.width * lam.paper.thickness,
            facing_thickness: spec.facing_thickness(),
        }
    }

    /// The travel of the tip at pose `tip` (its facing corner and its mid-plane) and of the
    /// front point, whose mid-plane travel is `front_point`.
    pub fn travel_of(&self, tip: Pose, front_point: f64) -> Travel {
        Travel { tip: tip.facing_travel(self.facing_thickness), front_point, midplane: tip.z }
    }

    /// Arc length from the clamp of the wetting front, for wetted length `l`.
    pub fn front_arc(&self, l: f64) -> f64 {
        match self.feed_side {
            FeedSide::Clamp => l,
            FeedSide::Tip => self.length - l,
        }
    }

    /// Whether arc length `s` is wet when the wetted length is `l`.
    pub fn is_wet(&self, s: f64, l: f64) -> bool {
        match self.feed_side {
            FeedSide::Clamp => s < l,
            FeedSide::Tip => s > self.length - l,
        }
    }

    /// The weight per mass in the strip's frame, `[along, across]` (along the clamp's tangent
    /// toward the tip, across toward the tape side), m/s².
    pub fn gravity(&self) -> [f64; 2] {
        [self.weight[1], self.weight[0]]
    }

    /// Whether any dead load acts (weight or an axial force).
    pub fn has_dead_loads(&self) -> bool {
        self.weight != [0.0, 0.0] || self.axial_tension != 0.0
    }

    /// The front's speed for a volume flux `flux` through the strip's pores, m/s.
    pub fn front_speed(&self, flux: f64) -> f64 {
        flux / self.pore_area
    }

    /// The fluid-conveying compression `m_f (u/φ)²` (scaled) for a strip flux `flux`, N.
    pub fn fluid_compression(&self, flux: f64) -> f64 {
        let speed = flux / self.pore_area;
        if self.fluid_scale == 0.0 || !speed.is_finite() {
            return 0.0;
        }
        self.fluid_scale * self.wet.liquid_mass * speed * speed
    }

    /// The profile at wetted length `wetted` with volume flux `flux` through the strip.
    pub fn profile(&self, wetted: f64, flux: f64) -> StripProfile {
        let l = wetted.clamp(0.0, self.length);
        let compression = self.fluid_compression(flux);
        let piece = |len: f64, s: &SectionState, wet: bool| ProfilePiece {
            length: len,
            eigencurvature: s.section.eigencurvature,
            rigidity: s.section.bending_rigidity,
            mass: s.mass,
            load: s.mass * self.weight[0],
            load_along: s.mass * self.weight[1],
            compression: if wet { compression } else { 0.0 },
        };
        let (wet, dry) = (piece(l, &self.wet, true), piece(self.length - l, &self.dry, false));
        let pieces = match self.feed_side {
            FeedSide::Clamp => [wet, dry],
            FeedSide::Tip => [dry, wet],
        };
        StripProfile {
            pieces: pieces.into_iter().filter(|p| p.length > 0.0).collect(),
            tip_force: [self.axial_tension, 0.0],
        }
    }
}
