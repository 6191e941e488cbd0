//! The 1-D staggered grid along the feed path: cells (pressure, liquid fraction) and faces
//! (volume flux). Each cell has its own paper, width and incline. The grid also answers the
//! volume bookkeeping of a sharp front: the pore volume up to a position, and the reverse.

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
    /// Gravity along the flow direction, m/s² (`−g sin α`).
    pub gravity_along: f64,
    /// Index of the path segment the cell belongs to.
    pub segment: usize,
    /// Liquid evaporated per wet length and time, m²/s (a sink in every wet cell).
    pub evaporation_per_length: f64,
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

    /// Hydraulic inertance of a length `d` of this cell, `ρ d / (φ A)`, kg/m⁴: the liquid
    /// moves at the pore velocity `u/φ`, so its momentum per unit pore volume is `ρ u/φ` for the
    /// Darcy velocity `u = Q/A` (seed eq. 6 has `ρ u`, without the `1/φ`; docs/model.md).
    pub fn inertance(&self, d: f64, density: f64) -> f64 {
        density * d / (self.porosity * self.area)
    }

    /// The inertia time of this cell's paper, `L/r = ρ k / (μ φ)`, s.
    pub fn inertia_time(&self, density: f64, viscosity: f64) -> f64 {
        density * self.permeability / (viscosity * self.porosity)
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
    /// Pore volume before each cell (`cells.len() + 1` entries), m³.
    cumulative: Vec<f64>,
    /// Index of the first strip cell.
    strip_first: usize,
}

impl Grid {
    /// Build the grid of `path` with `strip_cells` cells on the strip (the last segment).
    ///
    /// Channels get cells of the strip's length, but never more than
    /// [`CHANNEL_CELLS_PER_STRIP_CELL`] times the strip's count in all: within a segment of one
    /// paper and width the pressure is linear, so long channels lose nothing to coarser cells
    /// but time resolution of the front while it is there. Zero-length segments get no cells.
    pub fn new(path: &FeedPath, strip_cells: usize) -> Grid {
        let strip = path.strip();
        let strip_cells = strip_cells.max(1);
        let strip_dx = strip.length / strip_cells as f64;
        let channels = path.strip_start();
        let dx = strip_dx.max(channels / (CHANNEL_CELLS_PER_STRIP_CELL * strip_cells) as f64);
        let (mut cells, mut start, mut strip_first) = (Vec::new(), 0.0, 0);
        let last = path.segments.len() - 1;
        for (j, seg) in path.segments.iter().enumerate() {
            let n = match (j == last, seg.length > 0.0) {
                (true, _) => strip_cells,
                (false, true) => ((seg.length / dx).round() as usize).max(1),
                (false, false) => 0,
            };
            if j == last {
                strip_first = cells.len();
            }
            let len = seg.length / n.max(1) as f64;
            for i in 0..n {
                cells.push(Cell {
                    start: start + i as f64 * len,
                    length: len,
                    area: seg.area(),
                    porosity: seg.medium.porosity,
                    permeability: seg.medium.permeability,
                    capillary_pressure: seg.medium.capillary_pressure,
                    gravity_along: seg.gravity_along(),
                    segment: j,
                    evaporation_per_length: seg.evaporation_per_length(),
                });
            }
            start += seg.length;
        }
        let mut cumulative = Vec::with_capacity(cells.len() + 1);
        cumulative.push(0.0);
        for c in &cells {
            cumulative.push(cumulative[cumulative.len() - 1] + c.pore_volume());
        }
        Grid { cells, cumulative, strip_first }
    }

    /// Total pore volume of the path, m³.
    pub fn pore_volume(&self) -> f64 {
        self.cumulative[self.cells.len()]
    }

    /// Path length, m.
    pub fn length(&self) -> f64 {
        self.cells.last().map(|c| c.start + c.length).unwrap_or(0.0)
    }

    /// The cell holding a liquid volume `v` (filled from the inlet) and its liquid fraction.
    pub fn locate(&self, v: f64) -> (usize, f64) {
        let n = self.cells.len();
        let i = self.cumulative.partition_point(|&c| c <= v).saturating_sub(1).min(n - 1);
        (i, ((v - self.cumulative[i]) / self.cells[i].pore_volume()).clamp(0.0, 1.0))
    }

    /// Front position for a liquid volume `v`, m.
    pub fn position_at_volume(&self, v: f64) -> f64 {
        let (i, a) = self.locate(v);
        self.cells[i].start + a * self.cells[i].length
    }

    /// Liquid volume that fills the path up to position `s`, m³.
    pub fn volume_at_position(&self, s: f64) -> f64 {
        let i = self.cells.partition_point(|c| c.start + c.length <= s).min(self.cells.len() - 1);
        let c = &self.cells[i];
        self.cumulative[i] + ((s - c.start) / c.length).clamp(0.0, 1.0) * c.pore_volume()
    }
}
