//! The feed path: delay-channel segments, upstream first, then the strip.

use crate::materials::{WickingMedium, GRAVITY};

/// One stretch of paper of uniform width, grade and incline along the path. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSegment {
    /// Length along the path, m.
    pub length: f64,
    /// Width, m.
    pub width: f64,
    /// Incline of the flow direction above horizontal, rad (the liquid climbs for > 0).
    pub incline: f64,
    /// Paper and fluid properties.
    pub medium: WickingMedium,
    /// Liquid volume evaporated per unit exposed area and time, m/s (0: none).
    pub evaporation: f64,
    /// Faces exposed to the air: 1 for the laminated strip or a backed channel, 2 otherwise.
    pub exposed_faces: f64,
}

impl PathSegment {
    /// Flow cross-section `w · h`, m².
    pub fn area(&self) -> f64 {
        self.width * self.medium.thickness
    }

    /// Hydraulic resistance per unit length `μ / (k A)`, Pa·s/m⁴.
    pub fn resistance_per_length(&self) -> f64 {
        self.medium.viscosity / (self.medium.permeability * self.area())
    }

    /// Gravity along the flow direction, m/s² (negative where the liquid climbs).
    pub fn gravity_along(&self) -> f64 {
        -GRAVITY * self.incline.sin()
    }

    /// Hydrostatic pressure gradient against the flow, `ρ g sin α`, Pa/m.
    pub fn head_gradient(&self) -> f64 {
        -self.medium.density * self.gravity_along()
    }

    /// Evaporated volume per unit wet length and time, `e · faces · w`, m²/s.
    pub fn evaporation_per_length(&self) -> f64 {
        self.evaporation * self.exposed_faces * self.width
    }

    /// Pore volume of a length `d` of the segment, m³.
    pub fn pore_volume(&self, d: f64) -> f64 {
        self.medium.porosity * self.area() * d
    }
}

/// The whole path from the inlet to the far end of the strip. The last segment is the strip.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedPath {
    /// Segments in flow order; never empty; only the strip may not have zero length.
    pub segments: Vec<PathSegment>,
}

impl FeedPath {
    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.segments.iter().map(|s| s.length).sum()
    }

    /// Path position where the strip begins (the summed channel lengths), m.
    pub fn strip_start(&self) -> f64 {
        let n = self.segments.len();
        self.segments[..n.saturating_sub(1)].iter().map(|s| s.length).sum()
    }

    /// The strip: the last segment.
    pub fn strip(&self) -> &PathSegment {
        self.segments.last().expect("a path has a strip")
    }
}

impl FeedPath {
    /// Pore volume of the path up to position `s` (the liquid a sharp front there holds), m³.
    pub fn pore_volume_to(&self, s: f64) -> f64 {
        let mut start = 0.0;
        let mut volume = 0.0;
        for seg in &self.segments {
            volume += seg.pore_volume((s - start).clamp(0.0, seg.length));
            start += seg.length;
        }
        volume
    }
}
