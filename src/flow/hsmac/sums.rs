//! Prefix sums of the HSMAC line solution: resistance, inertance, head and the evaporation
//! sinks over whole cells, so that a correction costs O(1).

use super::super::grid::{Cell, Grid};
use super::FlowConditions;

/// Prefix sums over whole cells of resistance, inertance and gravity head, per cell boundary.
#[derive(Debug, Clone)]
pub(super) struct Sums {
    pub(super) resistance: Vec<f64>,
    pub(super) inertance: Vec<f64>,
    pub(super) head: Vec<f64>,
    /// Sinks of the cells before each boundary, `C_i = Σ_{j<i} q_j Δx_j`, m³/s.
    evaporation: Vec<f64>,
    /// `Σ_{j<i} r_j (q_j Δx_j/2 − C_{j+1})`, Pa: with `C_tot R_i` the sinks' loss of drive.
    evaporation_loss: Vec<f64>,
}

impl Sums {
    pub(super) fn new(grid: &Grid, cond: &FlowConditions) -> Sums {
        let n = grid.cells.len();
        let zeros = vec![0.0; n + 1];
        let mut s = Sums {
            resistance: zeros.clone(),
            inertance: zeros.clone(),
            head: zeros.clone(),
            evaporation: zeros.clone(),
            evaporation_loss: zeros,
        };
        for (i, c) in grid.cells.iter().enumerate() {
            let r = c.resistance(c.length, cond.viscosity);
            s.resistance[i + 1] = s.resistance[i] + r;
            s.inertance[i + 1] = s.inertance[i] + c.inertance(c.length, cond.density);
            s.head[i + 1] = s.head[i] + cond.density * c.gravity_along * c.length;
            let sink = c.evaporation_per_length * c.length;
            s.evaporation[i + 1] = s.evaporation[i] + sink;
            s.evaporation_loss[i + 1] = s.evaporation_loss[i] + r * (0.5 * sink - s.evaporation[i + 1]);
        }
        s
    }

    /// The sinks of the wet cells of a front at (f, a), m³/s, and their loss of drive, Pa.
    pub(super) fn sinks(&self, cell: &Cell, f: usize, a: f64, cond: &FlowConditions) -> (f64, f64) {
        let d = a * cell.length;
        let own = cell.evaporation_per_length * d;
        let total = self.evaporation[f] + own;
        if total == 0.0 {
            return (0.0, 0.0);
        }
        let loss =
            total * self.resistance[f] + self.evaporation_loss[f] + cell.resistance(d, cond.viscosity) * 0.5 * own;
        (total, loss)
    }

    /// (Σr, ΣL, Σρ g_x d) over the wet faces of a front at (f, a).
    pub(super) fn wet(&self, cell: &Cell, f: usize, a: f64, cond: &FlowConditions) -> (f64, f64, f64) {
        let d = a * cell.length;
        (
            self.resistance[f] + cell.resistance(d, cond.viscosity),
            self.inertance[f] + cell.inertance(d, cond.density),
            self.head[f] + cond.density * cell.gravity_along * d,
        )
    }
}
