//! The HSMAC capillary-flow solver along the feed path (seed eqs. 2–6, 11–20, Appendix B,
//! corrected as in the physics brief, section 2).
//!
//! **Grid.** 1-D, staggered: pressure and liquid fraction `a` at cell centres, volume flux
//! `Q = A u` (Darcy velocity `u` times the paper cross-section) at faces. Each cell has its own
//! paper and width ([`Grid`]).
//!
//! **Momentum** (seed eq. 6 integrated between two pressure points, per face):
//! `L dQ/dt = P_left − P_right − r Q + ρ g_x d`, with inertance `L = ρ ∫dx/A`, Darcy
//! resistance `r = μ ∫dx/(kA)` and distance `d`. The drag is implicit (the explicit form needs
//! steps below `ρk/μ` ≈ µs). The capillary term of seed eq. 6 is replaced by a pressure jump at
//! the front: the liquid just behind the meniscus is at `−P_c`, drawing liquid into dry paper.
//! The inlet is at the reservoir head `P_in`; dry paper is atmospheric (0).
//!
//! **Continuity** `∂(A u)/∂x = 0` in every full cell: `D_i = Q_{i+1} − Q_i = 0`.
//!
//! **Pressure correction**: the HSMAC Newton iteration (seed eqs. 17–20, indices made
//! consistent with A12–A13). For cell `i`, `δP_i = −ω D_i / (∂D_i/∂P_i)`, then the two face
//! fluxes of the cell move with it: `Q_{i+1} += δP_i / d_{i+1}`, `Q_i −= δP_i / d_i`, with
//! `d = L/Δt + r`. Sweeps repeat until `max |D_i| ≤ tol · max |Q|`.
//!
//! In 1-D a converged field has one uniform flux, so each step first builds the exact
//! flux-consistent line solution (the *predictor*), and the HSMAC sweeps then verify and polish
//! it (usually one sweep). With `predictor = false` the sweeps start from the previous step's
//! pressures, as the seed does; that is slower and is kept for benchmarks and stability tests.
//!
//! **VOF.** The front cell holds a fraction. The liquid volume `V` advances by the trapezoidal
//! rule `V' = V + ½(Q_f + Q_f') Δt` (implicit in the front position, solved by a bracketed
//! Illinois iteration), so volume is conserved to round-off, the front never runs backwards
//! (a front whose flux would reverse is pinned), and the front is second order in time.
//!
//! **Time step.** Adaptive: at most `max_cell_fraction` of the front cell per step, growing
//! by at most `growth` per step (by default `1 + 20 · max_cell_fraction / cells`), starting at
//! a tenth of the inertia time `ρ k / μ`.

#![allow(clippy::needless_range_loop)] // index loops mirror the stencils of seed eqs. 17–20

use super::grid::{Cell, Grid};

/// Settings of the HSMAC solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HsmacSettings {
    /// Over-relaxation factor ω of the pressure correction, in (0, 2).
    pub omega: f64,
    /// Convergence tolerance: `max |Q_{i+1} − Q_i| ≤ tol · max |Q|`.
    pub divergence_tolerance: f64,
    /// Sweep limit of one pressure correction.
    pub max_sweeps: usize,
    /// Largest fraction of the front cell's pore volume filled in one step.
    pub max_cell_fraction: f64,
    /// Largest time step, s.
    pub max_step: f64,
    /// A fixed time step, s, overriding the adaptive one (for stability studies).
    pub fixed_step: Option<f64>,
    /// Largest growth ratio of consecutive steps; `None` ties it to the grid,
    /// `1 + 20 · max_cell_fraction / cells`, so that every time-step limit refines with the
    /// grid and the convergence order in cells is the order of the whole scheme.
    pub growth: Option<f64>,
    /// Wet fraction of the first cell at `t = 0` (liquid at rest).
    pub initial_fill: f64,
    /// Start each pressure correction from the flux-consistent line solution.
    pub predictor: bool,
    /// Step budget of a run; past it the run stops with a typed failure.
    pub max_steps: u64,
}

impl Default for HsmacSettings {
    fn default() -> Self {
        HsmacSettings {
            omega: 1.0,
            divergence_tolerance: 1e-12,
            max_sweeps: 200_000,
            max_cell_fraction: 0.5,
            max_step: f64::INFINITY,
            fixed_step: None,
            growth: None,
            initial_fill: 1e-3,
            predictor: true,
            max_steps: 5_000_000,
        }
    }
}

/// Fluid and driving conditions along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowConditions {
    /// Fluid viscosity, Pa·s.
    pub viscosity: f64,
    /// Fluid density, kg/m³.
    pub density: f64,
    /// Reservoir head at the inlet (gauge), Pa.
    pub inlet_pressure: f64,
    /// Gravity along the path, m/s² (negative when the path climbs: `−g sin α`).
    pub gravity_along_path: f64,
}

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum FlowFailure {
    /// The HSMAC sweeps did not reach the tolerance.
    PressureNotConverged { residual: f64, sweeps: usize, time: f64 },
    /// The implicit front-volume iteration did not converge.
    FrontNotConverged { residual: f64, time: f64 },
    /// A non-finite value appeared.
    NonFinite { time: f64 },
    /// The step budget ran out before the end time.
    StepLimit { steps: u64, time: f64 },
}

/// Counters of a flow run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlowCounters {
    /// Accepted time steps.
    pub steps: u64,
    /// HSMAC sweeps summed over all pressure corrections.
    pub sweeps: u64,
    /// Pressure corrections (one per front-volume iterate).
    pub corrections: u64,
    /// Largest divergence residual `|D_i| / (A Δx)` left after a correction, 1/s.
    pub max_divergence: f64,
}

/// Pressure, velocity and saturation along the path at one time (seed Fig. 6).
#[derive(Debug, Clone, PartialEq)]
pub struct FlowSnapshot {
    /// Time, s.
    pub time: f64,
    /// Cell-centre positions, m.
    pub centres: Vec<f64>,
    /// Pressure at cell centres (gauge), Pa; dry centres are atmospheric.
    pub pressure: Vec<f64>,
    /// Liquid fraction per cell.
    pub saturation: Vec<f64>,
    /// Face positions, m.
    pub faces: Vec<f64>,
    /// Darcy velocity at faces, m/s.
    pub darcy_velocity: Vec<f64>,
}

/// The solution of one pressure correction for a given front.
#[derive(Debug, Clone, Copy)]
struct Solved {
    inflow: f64,
    front_flux: f64,
}

/// The HSMAC solver state.
#[derive(Debug, Clone)]
pub struct HsmacSolver {
    grid: Grid,
    cond: FlowConditions,
    settings: HsmacSettings,
    /// Cumulative pore volume before each cell (len n+1).
    cumulative: Vec<f64>,
    time: f64,
    volume: f64,
    inflow_integral: f64,
    /// Face fluxes at the current time (faces 0..=front cell), m³/s.
    flux: Vec<f64>,
    /// Pressures at full-cell centres, Pa.
    pressure: Vec<f64>,
    last_dt: f64,
    full: bool,
    counters: FlowCounters,
    // Scratch for the trial solves.
    trial_flux: Vec<f64>,
    trial_pressure: Vec<f64>,
    denom: Vec<f64>,
    rhs: Vec<f64>,
    dist: Vec<f64>,
}

impl HsmacSolver {
    /// A solver on `grid`, with the first cell wet to `initial_fill` and the liquid at rest.
    pub fn new(grid: Grid, cond: FlowConditions, settings: HsmacSettings) -> Self {
        let mut cumulative = Vec::with_capacity(grid.cells.len() + 1);
        let mut acc = 0.0;
        cumulative.push(0.0);
        for c in &grid.cells {
            acc += c.pore_volume();
            cumulative.push(acc);
        }
        let tau =
            grid.cells.iter().map(|c| cond.density * c.permeability / cond.viscosity).fold(f64::INFINITY, f64::min);
        let volume = settings.initial_fill.clamp(1e-12, 1.0) * grid.cells[0].pore_volume();
        let n = grid.cells.len();
        HsmacSolver {
            cumulative,
            time: 0.0,
            volume,
            inflow_integral: volume,
            flux: vec![0.0; n + 1],
            pressure: vec![0.0; n],
            last_dt: tau / 10.0,
            full: false,
            counters: FlowCounters::default(),
            trial_flux: vec![0.0; n + 1],
            trial_pressure: vec![0.0; n],
            denom: vec![0.0; n + 1],
            rhs: vec![0.0; n + 1],
            dist: vec![0.0; n + 1],
            grid,
            cond,
            settings,
        }
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Liquid volume in the paper, m³.
    pub fn liquid_volume(&self) -> f64 {
        self.volume
    }

    /// Liquid volume summed cell by cell from the liquid fractions, m³.
    pub fn liquid_volume_from_fractions(&self) -> f64 {
        self.grid.cells.iter().enumerate().map(|(i, c)| self.fraction(i) * c.pore_volume()).sum()
    }

    /// Time integral of the inflow at the inlet face, plus the initial volume, m³.
    pub fn inflow_integral(&self) -> f64 {
        self.inflow_integral
    }

    /// Whether the whole path is wet.
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// Work counters.
    pub fn counters(&self) -> FlowCounters {
        self.counters
    }

    /// Volume flux at the inlet face, m³/s.
    pub fn inflow(&self) -> f64 {
        self.flux[0]
    }

    /// Volume flux into the front cell, m³/s.
    pub fn front_flux(&self) -> f64 {
        self.flux[self.front_cell()]
    }

    fn locate(&self, volume: f64) -> (usize, f64) {
        let n = self.grid.cells.len();
        let f = self.cumulative.partition_point(|&c| c <= volume).saturating_sub(1).min(n - 1);
        let a = ((volume - self.cumulative[f]) / self.grid.cells[f].pore_volume()).clamp(0.0, 1.0);
        (f, a)
    }

    /// Index of the cell holding the front.
    pub fn front_cell(&self) -> usize {
        self.locate(self.volume).0
    }

    /// Liquid fraction `a` of cell `i`.
    pub fn fraction(&self, i: usize) -> f64 {
        let (f, a) = self.locate(self.volume);
        match i.cmp(&f) {
            std::cmp::Ordering::Less => 1.0,
            std::cmp::Ordering::Equal => a,
            std::cmp::Ordering::Greater => 0.0,
        }
    }

    /// Front position along the path, m.
    pub fn front_position(&self) -> f64 {
        let (f, a) = self.locate(self.volume);
        let c = &self.grid.cells[f];
        c.start + a * c.length
    }

    /// Face coefficients for a front at (f, a): `denom = L/Δt + r`, `rhs = L Q⁰/Δt + ρ g_x d`.
    fn coefficients(&mut self, f: usize, a: f64, dt: f64) {
        let (mu, rho, gx) = (self.cond.viscosity, self.cond.density, self.cond.gravity_along_path);
        let cells = &self.grid.cells;
        let old_front = self.front_cell();
        for i in 0..=f {
            let mut parts: [(Option<&Cell>, f64); 2] = [(None, 0.0), (None, 0.0)];
            if i > 0 {
                parts[0] = (Some(&cells[i - 1]), cells[i - 1].length / 2.0);
            }
            parts[1] =
                if i < f { (Some(&cells[i]), cells[i].length / 2.0) } else { (Some(&cells[f]), a * cells[f].length) };
            let (mut r, mut l, mut d) = (0.0, 0.0, 0.0);
            for (c, len) in parts.iter().filter_map(|(c, len)| c.map(|c| (c, *len))) {
                r += c.resistance(len, mu);
                l += c.inertance(len, rho);
                d += len;
            }
            let q_old = self.flux[i.min(old_front)];
            self.denom[i] = l / dt + r;
            self.rhs[i] = l * q_old / dt + rho * gx * d;
            self.dist[i] = d;
        }
    }

    /// Solve the pressure correction for a front at (f, a) over a step `dt` into the trial
    /// arrays. Returns the inflow and the front flux.
    fn solve(&mut self, f: usize, a: f64, dt: f64) -> Result<Solved, FlowFailure> {
        self.coefficients(f, a, dt);
        let old_f = self.front_cell();
        let p_in = self.cond.inlet_pressure;
        let p_front = -self.grid.cells[f].capillary_pressure;
        let (denom, rhs) = (&self.denom[..=f], &self.rhs[..=f]);
        let (q, p) = (&mut self.trial_flux, &mut self.trial_pressure);
        if self.settings.predictor || f == 0 {
            // The flux-consistent line solution: one flux through the chain of faces.
            let total: f64 = denom.iter().sum();
            let drive = p_in - p_front + rhs.iter().sum::<f64>();
            let flux = drive / total;
            let mut prev = p_in;
            for i in 0..f {
                p[i] = prev + rhs[i] - denom[i] * flux;
                prev = p[i];
            }
            q[..=f].iter_mut().for_each(|x| *x = flux);
        } else {
            // Warm start from the previous pressures; new cells interpolate to the front.
            let last = if old_f > 0 { self.pressure[old_f - 1] } else { p_in };
            for i in 0..f {
                p[i] = if i < old_f {
                    self.pressure[i]
                } else {
                    last + (p_front - last) * (i - old_f + 1) as f64 / (f - old_f + 1) as f64
                };
            }
        }
        if !(self.settings.predictor || f == 0) {
            for i in 0..=f {
                let left = if i == 0 { p_in } else { p[i - 1] };
                let right = if i == f { p_front } else { p[i] };
                q[i] = (rhs[i] + left - right) / denom[i];
            }
        }
        // HSMAC sweeps over the full cells (seed eqs. 17–20).
        let omega = self.settings.omega;
        let tol = self.settings.divergence_tolerance;
        let mut sweeps = 0usize;
        let residual = |q: &[f64]| {
            let scale = q[..=f].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = (0..f).fold(0.0f64, |m, i| m.max((q[i + 1] - q[i]).abs()));
            (worst, scale)
        };
        let (mut worst, mut scale) = residual(q);
        while f > 0 && worst > tol * scale {
            if sweeps >= self.settings.max_sweeps || !worst.is_finite() {
                return Err(FlowFailure::PressureNotConverged {
                    residual: worst / scale.max(f64::MIN_POSITIVE),
                    sweeps,
                    time: self.time,
                });
            }
            for i in 0..f {
                let divergence = q[i + 1] - q[i];
                let slope = 1.0 / denom[i + 1] + 1.0 / denom[i];
                let dp = -omega * divergence / slope;
                p[i] += dp;
                q[i + 1] += dp / denom[i + 1];
                q[i] -= dp / denom[i];
            }
            sweeps += 1;
            (worst, scale) = residual(q);
        }
        self.counters.sweeps += sweeps as u64;
        self.counters.corrections += 1;
        let cells = &self.grid.cells;
        let div = (0..f).fold(0.0f64, |m, i| m.max((q[i + 1] - q[i]).abs() / (cells[i].area * cells[i].length)));
        self.counters.max_divergence = self.counters.max_divergence.max(div);
        if !q[f].is_finite() || !q[0].is_finite() {
            return Err(FlowFailure::NonFinite { time: self.time });
        }
        if q[f] < 0.0 {
            // The front cannot recede: pin it, with the liquid at rest.
            q[..=f].iter_mut().for_each(|x| *x = 0.0);
            let mut prev = p_in;
            for i in 0..f {
                p[i] = prev + self.cond.density * self.cond.gravity_along_path * self.dist[i];
                prev = p[i];
            }
        }
        Ok(Solved { inflow: q[0], front_flux: q[f] })
    }

    /// Advance one step, not past `t_limit`. Returns the step taken, s.
    pub fn step(&mut self, t_limit: f64) -> Result<f64, FlowFailure> {
        if self.full || self.time >= t_limit {
            return Ok(0.0);
        }
        if self.counters.steps >= self.settings.max_steps {
            return Err(FlowFailure::StepLimit { steps: self.counters.steps, time: self.time });
        }
        let total = *self.cumulative.last().unwrap_or(&0.0);
        let (f0, _) = self.locate(self.volume);
        let q0_front = self.flux[f0];
        let q0_in = self.flux[0];
        let mut dt = match self.settings.fixed_step {
            Some(h) => h,
            None => {
                let cfl = self.settings.max_cell_fraction * self.grid.cells[f0].pore_volume()
                    / q0_front.max(f64::MIN_POSITIVE);
                let growth = self
                    .settings
                    .growth
                    .unwrap_or(1.0 + 20.0 * self.settings.max_cell_fraction / self.grid.cells.len() as f64);
                let grown = if self.counters.steps == 0 { self.last_dt } else { self.last_dt * growth };
                cfl.min(grown).min(self.settings.max_step)
            }
        };
        dt = dt.min(t_limit - self.time);
        // Implicit trapezoidal front volume: g(V) = V − V⁰ − ½(Q⁰ + Q(V)) Δt = 0, g increasing.
        let eval = |s: &mut Self, v: f64, dt: f64| -> Result<(f64, Solved), FlowFailure> {
            let (f, a) = s.locate(v.min(total));
            let solved = s.solve(f, a, dt)?;
            Ok((v - s.volume - 0.5 * (q0_front + solved.front_flux) * dt, solved))
        };
        let v0 = self.volume;
        let (g_lo, s_lo) = eval(self, v0, dt)?;
        let mut lo = (v0, g_lo);
        let hi_v = v0 - g_lo; // g(V⁰) ≤ 0 and Q falls with V, so V⁰ − g(V⁰) brackets from above
        let mut solved = s_lo;
        let mut v_new = v0;
        if g_lo < 0.0 {
            let tol = 1e-13 * total.max(f64::MIN_POSITIVE);
            let (g_hi, s_hi) = eval(self, hi_v, dt)?;
            let mut hi = (hi_v, g_hi);
            solved = s_hi;
            v_new = hi_v;
            let mut side = 0i8;
            let mut converged = g_hi.abs() <= tol;
            for _ in 0..100 {
                if converged {
                    break;
                }
                let v = (lo.0 * hi.1 - hi.0 * lo.1) / (hi.1 - lo.1);
                let v = if v.is_finite() && v > lo.0 && v < hi.0 { v } else { 0.5 * (lo.0 + hi.0) };
                let (g, s) = eval(self, v, dt)?;
                solved = s;
                v_new = v;
                if g.abs() <= tol || (hi.0 - lo.0) <= tol {
                    converged = true;
                    break;
                }
                if g > 0.0 {
                    hi = (v, g);
                    if side == 1 {
                        lo.1 *= 0.5;
                    }
                    side = 1;
                } else {
                    lo = (v, g);
                    if side == -1 {
                        hi.1 *= 0.5;
                    }
                    side = -1;
                }
            }
            if !converged {
                return Err(FlowFailure::FrontNotConverged { residual: (hi.0 - lo.0) / total, time: self.time });
            }
        }
        // Commit: the volume follows the trapezoid of the committed front fluxes exactly.
        let mut v1 = self.volume + 0.5 * (q0_front + solved.front_flux) * dt;
        if v1 >= total {
            // Full wetting inside this step: shorten it to end when the path is full.
            let rate = 0.5 * (q0_front + solved.front_flux);
            if rate > 0.0 {
                dt = (total - self.volume) / rate;
            }
            v1 = total;
            self.full = true;
        }
        if !v1.is_finite() || !dt.is_finite() {
            return Err(FlowFailure::NonFinite { time: self.time });
        }
        self.inflow_integral += 0.5 * (q0_in + solved.inflow) * dt;
        self.volume = v1;
        // The trial arrays hold the solve at `v_new`; faces past its front take the front flux.
        let n_faces = self.locate(v_new.min(total)).0;
        self.flux[..=n_faces].copy_from_slice(&self.trial_flux[..=n_faces]);
        let last_flux = self.trial_flux[n_faces];
        self.flux[n_faces + 1..].iter_mut().for_each(|x| *x = last_flux);
        self.pressure[..n_faces].copy_from_slice(&self.trial_pressure[..n_faces]);
        self.time += dt;
        self.last_dt = dt;
        self.counters.steps += 1;
        Ok(dt)
    }

    /// Pressure, velocity and saturation along the path now.
    pub fn snapshot(&self) -> FlowSnapshot {
        let cells = &self.grid.cells;
        let (f, a) = self.locate(self.volume);
        let p_front = -cells[f].capillary_pressure;
        let front = self.front_position();
        let centres: Vec<f64> = cells.iter().map(|c| c.start + c.length / 2.0).collect();
        let pressure = (0..cells.len())
            .map(|i| {
                if self.full {
                    self.pressure.get(i).copied().unwrap_or(0.0)
                } else if i < f {
                    self.pressure[i]
                } else if i == f && centres[i] < front {
                    // Linear between the last full centre (or the inlet) and the front.
                    let (x0, p0) =
                        if f > 0 { (centres[f - 1], self.pressure[f - 1]) } else { (0.0, self.cond.inlet_pressure) };
                    p0 + (p_front - p0) * (centres[i] - x0) / (front - x0)
                } else {
                    0.0
                }
            })
            .collect();
        let saturation = (0..cells.len()).map(|i| self.fraction(i)).collect();
        let faces: Vec<f64> = cells.iter().map(|c| c.start).chain(std::iter::once(self.grid.length())).collect();
        // Once the path is full the closed far end stops the flow.
        let darcy_velocity = (0..=cells.len())
            .map(|i| {
                if !self.full && (i < f || (i == f && a > 0.0)) {
                    self.flux[i] / cells[i.min(cells.len() - 1)].area
                } else {
                    0.0
                }
            })
            .collect();
        FlowSnapshot { time: self.time, centres, pressure, saturation, faces, darcy_velocity }
    }
}
