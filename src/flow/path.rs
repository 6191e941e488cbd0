//! The feed path: delay-channel segments, upstream first, then the strip.

use crate::materials::WickingMedium;

/// One stretch of paper of uniform width and grade along the path. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSegment {
    /// Length along the path, m.
    pub length: f64,
    /// Width, m.
    pub width: f64,
    /// Paper and fluid properties.
    pub medium: WickingMedium,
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
}

/// The whole path from the inlet to the far end of the strip. The last segment is the strip.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedPath {
    /// Segments in flow order; never empty.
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
}
