//! The 1-D staggered grid along the feed path: cells (pressure, liquid fraction) and faces
//! (volume flux). Each cell has its own paper and width.

use super::path::FeedPath;

/// One finite-volume cell. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Path position of the cell's upstream face, m.
    pub start: f64,
    /// Cell length, m.
    pub length: f64,
    /// Flow cross-section `w h`, m².
    pub area: f64,
    /// Porosity.
    pub porosity: f64,
    /// Permeability, m².
    pub permeability: f64,
    /// Capillary pressure at a front in this cell, Pa.
    pub capillary_pressure: f64,
    /// Index of the path segment the cell belongs to.
    pub segment: usize,
}

impl Cell {
    /// Pore volume `φ A Δx`, m³.
    pub fn pore_volume(&self) -> f64 {
        self.porosity * self.area * self.length
    }

    /// Hydraulic resistance of a length `d` of this cell, `μ d / (k A)`, Pa·s/m³.
    pub fn resistance(&self, d: f64, viscosity: f64) -> f64 {
        viscosity * d / (self.permeability * self.area)
    }

    /// Hydraulic inertance of a length `d` of this cell, `ρ d / A`, kg/m⁴ (seed eq. 6 treats
    /// the Darcy velocity's inertia with the fluid density).
    pub fn inertance(&self, d: f64, density: f64) -> f64 {
        density * d / self.area
    }
}

/// Largest ratio of channel cells to strip cells.
pub const CHANNEL_CELLS_PER_STRIP_CELL: usize = 8;

/// The grid of a path: the strip gets `strip_cells` cells; each channel segment gets cells of
/// about the strip's length (at least one), so resolution is uniform along the path.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Cells in flow order.
    pub cells: Vec<Cell>,
}

impl Grid {
    /// Build the grid of `path` with `strip_cells` cells on the strip (the last segment).
    ///
    /// Channels get cells of the strip's length, but never more than
    /// [`CHANNEL_CELLS_PER_STRIP_CELL`] times the strip's count in all: within a segment of one
    /// paper and width the pressure is linear, so long channels lose nothing to coarser cells
    /// but time resolution of the front while it is there.
    pub fn new(path: &FeedPath, strip_cells: usize) -> Grid {
        let strip = path.segments.last().expect("a path has a strip");
        let strip_dx = strip.length / strip_cells.max(1) as f64;
        let channels: f64 = path.segments[..path.segments.len() - 1].iter().map(|s| s.length).sum();
        let dx = strip_dx.max(channels / (CHANNEL_CELLS_PER_STRIP_CELL * strip_cells.max(1)) as f64);
        let mut cells = Vec::new();
        let mut start = 0.0;
        let last = path.segments.len() - 1;
        for (j, seg) in path.segments.iter().enumerate() {
            let n = if j == last { strip_cells.max(1) } else { ((seg.length / dx).round() as usize).max(1) };
            let len = seg.length / n as f64;
            for i in 0..n {
                cells.push(Cell {
                    start: start + i as f64 * len,
                    length: len,
                    area: seg.area(),
                    porosity: seg.medium.porosity,
                    permeability: seg.medium.permeability,
                    capillary_pressure: seg.medium.capillary_pressure,
                    segment: j,
                });
            }
            start += seg.length;
        }
        Grid { cells }
    }

    /// Total pore volume of the path, m³.
    pub fn pore_volume(&self) -> f64 {
        self.cells.iter().map(Cell::pore_volume).sum()
    }

    /// Path length, m.
    pub fn length(&self) -> f64 {
        self.cells.last().map(|c| c.start + c.length).unwrap_or(0.0)
    }
}
