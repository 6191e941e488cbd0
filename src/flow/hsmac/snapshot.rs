//! The fields along the path now: pressure, velocity and saturation.

use super::{FlowSnapshot, HsmacSolver};

/// Fields along the path.
impl HsmacSolver {
    /// Pressures at the full cells' centres behind the front, Pa.
    fn wet_pressures(&self, f: usize) -> Vec<f64> {
        if let Some(lit) = self.scheme.literal() {
            return lit.pressure[..f].to_vec();
        }
        // Rebuild the line solution: p_i = p_{i−1} + L_i Q⁰/Δt + ρ g_x d_i − (L_i/Δt + r_i) Q.
        let (q_old, dt) = self.last_solve.unwrap_or((0.0, f64::INFINITY));
        let (mu, rho, q) = (self.cond.viscosity, self.cond.density, self.flux);
        let cells = &self.grid.cells;
        let mut p = Vec::with_capacity(f);
        let mut prev = self.cond.inlet_pressure;
        for i in 0..f {
            let left = (i > 0).then(|| (&cells[i - 1], cells[i - 1].length / 2.0));
            let right = (&cells[i], cells[i].length / 2.0);
            for (c, len) in left.into_iter().chain(std::iter::once(right)) {
                let inertance = c.inertance(len, rho);
                prev += inertance * (q_old - q) / dt + rho * c.gravity_along * len - c.resistance(len, mu) * q;
            }
            p.push(prev);
        }
        p
    }

    /// Pressure, velocity and saturation along the path now.
    pub fn snapshot(&self) -> FlowSnapshot {
        let cells = &self.grid.cells;
        let (f, a) = self.grid.locate(self.volume);
        let p_front = -cells[f].capillary_pressure;
        let front = self.front_position();
        let centres: Vec<f64> = cells.iter().map(|c| c.start + c.length / 2.0).collect();
        let n_full = if self.full { cells.len() } else { f };
        let wet = self.wet_pressures(n_full);
        let pressure = (0..cells.len())
            .map(|i| {
                if i < n_full {
                    wet[i]
                } else if i == f && centres[i] < front {
                    // Linear between the last full centre (or the inlet) and the front.
                    let (x0, p0) = if f > 0 { (centres[f - 1], wet[f - 1]) } else { (0.0, self.cond.inlet_pressure) };
                    p0 + (p_front - p0) * (centres[i] - x0) / (front - x0)
                } else {
                    0.0
                }
            })
            .collect();
        let saturation = (0..cells.len()).map(|i| self.fraction(i)).collect();
        let faces: Vec<f64> = cells.iter().map(|c| c.start).chain(std::iter::once(self.grid.length())).collect();
        // Once the path is full the closed far end stops the flow.
        let face_flux = |i: usize| self.scheme.literal().map_or(self.flux, |l| l.flux[i]);
        let darcy_velocity = (0..=cells.len())
            .map(|i| {
                if !self.full && (i < f || (i == f && a > 0.0)) {
                    face_flux(i) / cells[i.min(cells.len() - 1)].area
                } else {
                    0.0
                }
            })
            .collect();
        FlowSnapshot { time: self.time, centres, pressure, saturation, faces, darcy_velocity }
    }
}
