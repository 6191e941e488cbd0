//! Richards' equation along the feed path by an implicit, mass-conservative finite-volume
//! scheme: cells along segments in series (each its own paper, width and incline), the
//! pressure head `h` as the unknown, the mixed form `∂θ(h)/∂t = ∂/∂x [K k_r (∂h/∂x + sin β)]`
//! linearised by Celia's modified Picard iteration (Celia, Bouloutas and Zarba 1990):
//! `θ^{m+1} ≈ θ^m + C^m (h^{m+1} − h^m)` with `C = dθ/dh`, the conductances frozen at
//! iterate `m`. Each iteration is one tridiagonal solve.
//!
//! **Conservation.** A cell stores `V θ` (`V` = length × width × thickness); a face carries
//! `Q = −k̄_r (H_R − H_L)/R` with `H = h + z` the total head, `R` the series resistance of the
//! two half cells at saturation (`dx/(2 K A)` each) and `k̄_r` the arithmetic mean of the two
//! cells' relative permeabilities (a harmonic mean would never let liquid into a dry cell).
//! The fluxes telescope, so the stored volume changes by the inlet's inflow exactly, up to the
//! iteration's residual, which the iteration drives below `1e-13` of the step's uptake.
//!
//! The inlet face is held at `h = 0` (saturation), the far end of the path is closed. A paper
//! at its residual content has `h = −∞`; the column starts it at `S = max(S_i, S_floor)`.
//! Steps adapt: they grow while the iteration converges in few iterations and halve when it
//! does not.

use crate::materials::hydraulic::Hydraulic;

/// The lowest initial effective saturation of the column (its head is finite there).
pub const SATURATION_FLOOR: f64 = 1e-6;

/// One segment of the path, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSegment {
    /// Length along the path, m.
    pub length: f64,
    /// Cross-section: width × paper thickness, m².
    pub area: f64,
    /// Rise of the path per unit length, `sin β`.
    pub rise: f64,
    /// The paper filled with the liquid.
    pub hydraulic: Hydraulic,
    /// Initial effective saturation.
    pub initial: f64,
    /// Cells of this segment.
    pub cells: usize,
}

/// Settings of the column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSettings {
    /// First step, s.
    pub first_step: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// Largest Picard iterations of one step before it is retried at half the step.
    pub max_iterations: usize,
    /// Convergence: the sum of the cells' residuals over the step's uptake.
    pub tolerance: f64,
    /// The largest change of any cell's effective saturation in one step that the step control
    /// aims for.
    pub saturation_change: f64,
}

impl Default for ColumnSettings {
    fn default() -> Self {
        ColumnSettings {
            first_step: 1e-6,
            max_step: f64::INFINITY,
            max_iterations: 40,
            tolerance: 1e-10,
            saturation_change: 0.1,
        }
    }
}

/// Why the column could not advance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnFailure {
    /// Time reached, s.
    pub time: f64,
    /// The step that last failed, s.
    pub step: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    centre: f64,
    length: f64,
    volume: f64,
    elevation: f64,
    material: usize,
}

/// The state of the column.
#[derive(Debug, Clone)]
pub struct Column {
    cells: Vec<Cell>,
    materials: Vec<Hydraulic>,
    /// Series resistance at saturation of face `i` (between cells `i − 1` and `i`; face 0 is
    /// the inlet's half cell), s/m³·m = s/m².
    resistance: Vec<f64>,
    head: Vec<f64>,
    settings: ColumnSettings,
    /// Time, s.
    pub time: f64,
    /// Volume taken in through the inlet so far, m³.
    pub inflow: f64,
    /// Steps taken and Picard iterations made.
    pub steps: u64,
    /// Picard iterations over all steps.
    pub iterations: u64,
    step: f64,
}

impl Column {
    /// A column of `segments` (upstream first) with `settings`.
    pub fn new(segments: &[ColumnSegment], settings: ColumnSettings) -> Column {
        let (mut cells, mut materials, mut resistance) = (Vec::new(), Vec::new(), Vec::new());
        let (mut x, mut z) = (0.0, 0.0);
        let mut head = Vec::new();
        for (k, seg) in segments.iter().enumerate() {
            materials.push(seg.hydraulic);
            let dx = seg.length / seg.cells as f64;
            let h0 = seg.hydraulic.head_at_saturation(seg.initial.max(SATURATION_FLOOR));
            let half = 0.5 * dx / (seg.hydraulic.conductivity * seg.area);
            for _ in 0..seg.cells {
                let previous = cells.last().map_or(0.0, |c: &Cell| {
                    let m = &segments[c.material];
                    0.5 * c.length / (m.hydraulic.conductivity * m.area)
                });
                resistance.push(previous + half);
                cells.push(Cell {
                    centre: x + 0.5 * dx,
                    length: dx,
                    volume: dx * seg.area,
                    elevation: z + 0.5 * dx * seg.rise,
                    material: k,
                });
                head.push(h0);
                x += dx;
                z += dx * seg.rise;
            }
        }
        Column {
            cells,
            materials,
            resistance,
            head,
            settings,
            time: 0.0,
            inflow: 0.0,
            steps: 0,
            iterations: 0,
            step: settings.first_step,
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the column has no cells.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Cell centres along the path, m.
    pub fn centres(&self) -> Vec<f64> {
        self.cells.iter().map(|c| c.centre).collect()
    }

    /// Pressure head of every cell, m.
    pub fn heads(&self) -> &[f64] {
        &self.head
    }

    /// Effective saturation of cell `i`.
    pub fn saturation(&self, i: usize) -> f64 {
        self.materials[self.cells[i].material].saturation_at_head(self.head[i])
    }

    /// Water content of cell `i`.
    pub fn water_content(&self, i: usize) -> f64 {
        self.materials[self.cells[i].material].water_content(self.saturation(i))
    }

    /// Liquid volume in the column, m³.
    pub fn volume(&self) -> f64 {
        (0..self.len()).map(|i| self.cells[i].volume * self.water_content(i)).sum()
    }

    /// Darcy fluxes (m/s) at the faces: the inlet, then between cells, then the closed end.
    pub fn darcy_fluxes(&self) -> Vec<f64> {
        let q = self.flows(&self.head, &self.state(&self.head).kr);
        let mut out: Vec<f64> = (0..self.len()).map(|i| q[i] / self.cells[i].volume * self.cells[i].length).collect();
        out.push(0.0);
        out
    }

    /// Where the saturation first falls to `level` along the path, m (linear between cell
    /// centres; the inlet at 0 is saturated).
    pub fn front(&self, level: f64) -> f64 {
        let (mut x0, mut s0) = (0.0, 1.0);
        for i in 0..self.len() {
            let (x1, s1) = (self.cells[i].centre, self.saturation(i));
            if s1 < level {
                return x0 + (s0 - level) / (s0 - s1) * (x1 - x0);
            }
            (x0, s0) = (x1, s1);
        }
        x0
    }
}

/// The Picard iteration's matrix: sub-, main and super-diagonal.
type Tridiagonal = (Vec<f64>, Vec<f64>, Vec<f64>);

/// What the cells' heads give, evaluated once per iteration: water content, relative
/// permeability and capacity of every cell.
struct CellState {
    theta: Vec<f64>,
    kr: Vec<f64>,
    capacity: Vec<f64>,
}

impl Column {
    /// The state of every cell at heads `h`.
    fn state(&self, h: &[f64]) -> CellState {
        let n = self.len();
        let (mut theta, mut kr, mut capacity) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        for (cell, &head) in self.cells.iter().zip(h) {
            let m = &self.materials[cell.material];
            let s = m.saturation_at_head(head);
            theta.push(m.water_content(s));
            kr.push(m.relative_permeability(s));
            capacity.push(m.capacity(s));
        }
        CellState { theta, kr, capacity }
    }

    /// Conductance of face `i` (the inlet's for 0) with the cells' relative permeabilities.
    fn conductance(&self, kr: &[f64], i: usize) -> f64 {
        let mean = if i == 0 { 0.5 * (1.0 + kr[0]) } else { 0.5 * (kr[i - 1] + kr[i]) };
        mean / self.resistance[i]
    }

    /// Flow (m³/s, positive downstream) into every cell through its upstream face; entry 0 is
    /// the inlet's.
    fn flows(&self, h: &[f64], kr: &[f64]) -> Vec<f64> {
        let total = |i: usize| h[i] + self.cells[i].elevation;
        (0..self.len())
            .map(|i| {
                let drop = if i == 0 { -total(0) } else { total(i - 1) - total(i) };
                self.conductance(kr, i) * drop
            })
            .collect()
    }

    /// Residual of every cell's balance over a step `dt` from water contents `theta0`:
    /// `V (θ(h) − θ⁰)/dt − (Q_in − Q_out)`, m³/s; and the inlet's flow.
    fn residual(&self, h: &[f64], state: &CellState, theta0: &[f64], dt: f64) -> (Vec<f64>, f64) {
        let q = self.flows(h, &state.kr);
        let n = self.len();
        let r = (0..n)
            .map(|i| {
                let out = if i + 1 < n { q[i + 1] } else { 0.0 };
                self.cells[i].volume * (state.theta[i] - theta0[i]) / dt - (q[i] - out)
            })
            .collect();
        (r, q[0])
    }

    /// The modified-Picard matrix: capacities and frozen conductances.
    fn matrix(&self, state: &CellState, dt: f64) -> Tridiagonal {
        let n = self.len();
        let (mut lower, mut diag, mut upper) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            diag[i] = self.cells[i].volume * state.capacity[i] / dt + self.conductance(&state.kr, i);
            if i + 1 < n {
                let g = self.conductance(&state.kr, i + 1);
                diag[i] += g;
                upper[i] = -g;
                lower[i + 1] = -g;
            }
        }
        (lower, diag, upper)
    }

    /// One step of `dt` by modified Picard: the number of iterations, or `None` when it did
    /// not converge (the heads are then left as they were).
    fn try_step(&mut self, dt: f64) -> Option<usize> {
        let theta0 = self.state(&self.head).theta;
        let mut h = self.head.clone();
        for iteration in 0..=self.settings.max_iterations {
            let state = self.state(&h);
            let (r, inflow) = self.residual(&h, &state, &theta0, dt);
            let stored: f64 = (0..self.len()).map(|i| self.cells[i].volume * (state.theta[i] - theta0[i]).abs()).sum();
            let error: f64 = r.iter().map(|x| x.abs()).sum::<f64>() * dt;
            if error <= self.settings.tolerance * (stored + inflow.abs() * dt) && h.iter().all(|x| x.is_finite()) {
                self.head = h;
                self.inflow += inflow * dt;
                return Some(iteration);
            }
            let (lower, diag, upper) = self.matrix(&state, dt);
            let delta = thomas(&lower, &diag, &upper, r.iter().map(|x| -x).collect());
            for (hi, d) in h.iter_mut().zip(delta) {
                *hi += d;
            }
        }
        None
    }

    /// Advance to time `t_end`, s.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), ColumnFailure> {
        while self.time < t_end {
            let dt = self.step.min(self.settings.max_step).min(t_end - self.time);
            let before: Vec<f64> = (0..self.len()).map(|i| self.saturation(i)).collect();
            match self.try_step(dt) {
                Some(iterations) => {
                    self.time = if t_end - self.time <= dt { t_end } else { self.time + dt };
                    self.steps += 1;
                    self.iterations += iterations as u64;
                    let change = (0..self.len()).map(|i| (self.saturation(i) - before[i]).abs()).fold(1e-300, f64::max);
                    let mut grow = (self.settings.saturation_change / change).clamp(0.5, 2.0);
                    if iterations > 12 {
                        grow = grow.min(0.7);
                    }
                    // A step cut short by t_end does not shrink the next one.
                    self.step = (dt * grow).max(if dt < self.step { self.step } else { 0.0 });
                }
                None => {
                    self.step = 0.5 * dt;
                    if self.step < 1e-14 * (1.0 + self.time) {
                        return Err(ColumnFailure { time: self.time, step: dt });
                    }
                }
            }
        }
        Ok(())
    }
}

/// Solve a tridiagonal system (Thomas algorithm; the Picard matrix is diagonally dominant).
fn thomas(lower: &[f64], diag: &[f64], upper: &[f64], mut rhs: Vec<f64>) -> Vec<f64> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut b = diag[0];
    c[0] = upper[0] / b;
    rhs[0] /= b;
    for i in 1..n {
        b = diag[i] - lower[i] * c[i - 1];
        c[i] = upper[i] / b;
        rhs[i] = (rhs[i] - lower[i] * rhs[i - 1]) / b;
    }
    for i in (0..n - 1).rev() {
        rhs[i] -= c[i] * rhs[i + 1];
    }
    rhs
}
