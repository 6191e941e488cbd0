//! The HSMAC capillary-flow solver along the feed path (seed eqs. 2–6, 11–20, Appendix B,
//! corrected as in the physics brief, section 2).
//!
//! **Grid.** 1-D, staggered: pressure and liquid fraction `a` at cell centres, volume flux
//! `Q = A u` (Darcy velocity `u` times the paper cross-section) at faces. Each cell has its own
//! paper, width and incline ([`Grid`]).
//!
//! **Momentum** (seed eq. 6 integrated between two pressure points, per face):
//! `L dQ/dt = P_left − P_right − r Q + ρ g_x d`, with inertance `L = ρ ∫dx/(φA)` (the pore
//! velocity is `u/φ`), Darcy resistance `r = μ ∫dx/(kA)` and distance `d`. The drag is
//! implicit (the explicit form needs steps below `L/r = ρk/(μφ)` ≈ µs). The capillary term of
//! seed eq. 6 is replaced by a pressure jump at the front: the liquid just behind the meniscus
//! is at `−P_c`, drawing liquid into dry paper.
//! The inlet is at the reservoir head `P_in`; dry paper is atmospheric (0).
//!
//! **Continuity** `∂(A u)/∂x = 0` in every full cell: `D_i = Q_{i+1} − Q_i = 0`.
//!
//! **Pressure correction**: the HSMAC Newton iteration (seed eqs. 17–20, indices made
//! consistent with A12–A13). For cell `i`, `δP_i = −ω D_i / (∂D_i/∂P_i)`, then the two face
//! fluxes of the cell move with it: `Q_{i+1} += δP_i / d_{i+1}`, `Q_i −= δP_i / d_i`, with
//! `d = L/Δt + r`. Sweeps repeat until `max |D_i| ≤ tol · max |Q|`.
//!
//! In 1-D a converged field has one uniform flux, so the *predictor* (default) solves for that
//! flux directly: summing the face equations, `Q (ΣL/Δt + Σr) = P_in + P_c + Σρ g_x d + ΣL Q⁰/Δt`.
//! Its divergence is zero by construction, so no sweep is needed. The sums over the wet faces
//! are prefix sums of the cells plus the wet part of the front cell, so a correction costs
//! O(1), not O(cells), and a whole run O(cells) (the step count grows with the cells). The
//! pressures are rebuilt from the same line solution only when a snapshot asks for them. With
//! `predictor = false` the seed's literal iteration runs instead: sweeps warm-started from the
//! previous step's pressures, O(cells) each (kept for benchmarks and stability tests).
//!
//! **Column momentum.** The liquid that joins the column at the front starts from rest, so the
//! column's momentum balance is Bosanquet's `d(L Q)/dt = ΔP − R Q`: besides `L dQ/dt` it pays
//! `Q dL/dt = ρ Q² / (φ² A_f²)` at the front. Without it (the seed's `ρ ∂u/∂t` alone) the start
//! depends on the arbitrary initial wet length and does not converge as the grid refines; with
//! it the front follows `l² = ψ (t − τ (1 − e^{−t/τ}))`, `τ = ρk/(μφ)`, whatever that length.
//!
//! **Evaporation** is a sink `q Δx` in every wet cell (`q` per wet length,
//! [`super::evaporation`]), so the flux falls along the column and the inflow is the front's
//! flux plus the sinks. Taken quasi-steady (the column's inertia, `τ` ≈ µs, acts on the front's
//! flux only), the sinks cost the drive `Σ_j r_j (E_{j+1} + q_j Δx_j/2)` (`E_{j+1}` the sinks
//! downstream of cell `j`, and half its own), a prefix sum like the others: O(1) a correction.
//! The literal sweeps do not take the sinks.
//!
//! **VOF.** The front cell holds a fraction. The liquid volume `V` advances by the trapezoidal
//! rule `V' = V + ½(Q_f + Q_f') Δt` (implicit in the front position, solved by a bracketed
//! Illinois iteration), so volume is conserved to round-off, the front never runs backwards
//! (a front whose flux would reverse is pinned), and the front is second order in time.
//!
//! **Time step.** Adaptive: at most `max_cell_fraction` of the front cell per step, growing
//! by at most `growth` per step (by default `1 + 20 · max_cell_fraction / cells`), starting at
//! `10 τ / cells` (`τ = ρ k / (μ φ)`), so that every step limit refines with the grid.

#![allow(clippy::needless_range_loop)] // index loops mirror the stencils of seed eqs. 17–20

mod literal;
mod snapshot;
mod sums;

use literal::Literal;
use sums::Sums;

use super::grid::{Cell, Grid};
use super::strip_head::HeadProfile;
use crate::numerics::root::{bracketed_root, RootSettings};
use crate::numerics::Termination;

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
    /// Solve each pressure correction by the flux-consistent line solution (O(1)).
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
            max_cell_fraction: 0.125,
            max_step: f64::INFINITY,
            fixed_step: None,
            growth: None,
            initial_fill: 1e-3,
            predictor: true,
            max_steps: 5_000_000,
        }
    }
}

/// Fluid and driving conditions along the path (gravity is per cell).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowConditions {
    /// Fluid viscosity, Pa·s.
    pub viscosity: f64,
    /// Fluid density, kg/m³.
    pub density: f64,
    /// Reservoir head at the inlet (gauge), Pa.
    pub inlet_pressure: f64,
    /// Liquid the inlet can give, m³ (infinite: unlimited): the flow stops when the inflow
    /// has taken it.
    pub sample_volume: f64,
}

/// Why a step failed. Each variant carries the solver's counters at the failure.
#[derive(Debug, Clone, PartialEq)]
pub enum FlowFailure {
    /// The HSMAC sweeps did not reach the tolerance.
    PressureNotConverged {
        /// Relative divergence left.
        residual: f64,
        /// Sweeps of the failed correction.
        sweeps: usize,
        /// Simulated time, s.
        time: f64,
    },
    /// The implicit front-volume iteration did not converge.
    FrontNotConverged {
        /// Width of the volume bracket left, relative to the path's pore volume.
        residual: f64,
        /// How the iteration ended.
        termination: Termination,
        /// Simulated time, s.
        time: f64,
    },
    /// A non-finite value appeared.
    NonFinite {
        /// Simulated time, s.
        time: f64,
    },
    /// The step budget ran out before the end time.
    StepLimit {
        /// Steps taken.
        steps: u64,
        /// Simulated time reached, s.
        time: f64,
    },
}

impl FlowFailure {
    /// Simulated time of the failure, s.
    pub fn time(&self) -> f64 {
        match *self {
            FlowFailure::PressureNotConverged { time, .. }
            | FlowFailure::FrontNotConverged { time, .. }
            | FlowFailure::NonFinite { time }
            | FlowFailure::StepLimit { time, .. } => time,
        }
    }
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

/// How the pressure correction is solved.
#[derive(Debug, Clone)]
enum Scheme {
    /// The flux-consistent line solution (`predictor = true`): O(1) a correction.
    Predictor,
    /// The seed's literal sweeps (`predictor = false`), with their per-face state.
    Literal(Literal),
}

impl Scheme {
    /// The literal sweeps' state, if they run.
    fn literal(&self) -> Option<&Literal> {
        match self {
            Scheme::Literal(lit) => Some(lit),
            Scheme::Predictor => None,
        }
    }

    /// The literal sweeps' state, mutable, if they run.
    fn literal_mut(&mut self) -> Option<&mut Literal> {
        match self {
            Scheme::Literal(lit) => Some(lit),
            Scheme::Predictor => None,
        }
    }
}

/// The HSMAC solver state.
#[derive(Debug, Clone)]
pub struct HsmacSolver {
    grid: Grid,
    cond: FlowConditions,
    settings: HsmacSettings,
    sums: Sums,
    time: f64,
    volume: f64,
    inflow_integral: f64,
    /// The front's flux of the last committed line solution (predictor), m³/s.
    flux: f64,
    /// The sinks of the wet cells at the last commit (the inflow less the front's flux), m³/s.
    sinks: f64,
    /// Old flux and step of the last committed line solve, for rebuilding pressures.
    last_solve: Option<(f64, f64)>,
    scheme: Scheme,
    last_dt: f64,
    full: bool,
    /// When the sample ran out, s.
    exhausted: Option<f64>,
    counters: FlowCounters,
    /// The extra head of the strip's deformation ([`super::strip_head`]) and where the strip
    /// starts along the path, m.
    strip_head: Option<(HeadProfile, f64)>,
}

impl HsmacSolver {
    /// A solver on `grid`, with the first cell wet to `initial_fill` and the liquid at rest.
    pub fn new(grid: Grid, cond: FlowConditions, settings: HsmacSettings) -> Self {
        let tau = grid.cells.iter().map(|c| c.inertia_time(cond.density, cond.viscosity)).fold(f64::INFINITY, f64::min);
        let volume = settings.initial_fill.clamp(1e-12, 1.0) * grid.cells[0].pore_volume();
        let n = grid.cells.len();
        let scheme = if settings.predictor { Scheme::Predictor } else { Scheme::Literal(Literal::new(n)) };
        HsmacSolver {
            sums: Sums::new(&grid, &cond),
            time: 0.0,
            volume,
            inflow_integral: volume,
            flux: 0.0,
            sinks: 0.0,
            last_solve: None,
            scheme,
            // A first step that refines with the grid (a tenth of the inertia time at 100 cells).
            last_dt: tau * 10.0 / n as f64,
            full: false,
            exhausted: None,
            strip_head: None,
            counters: FlowCounters::default(),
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

    /// When the sample ran out, s, if it has.
    pub fn exhausted_at(&self) -> Option<f64> {
        self.exhausted
    }

    /// Whether the flow has ended: the path is full or the sample ran out.
    pub fn is_done(&self) -> bool {
        self.full || self.exhausted.is_some()
    }

    /// Work counters.
    pub fn counters(&self) -> FlowCounters {
        self.counters
    }

    /// Volume flux at the inlet face, m³/s.
    pub fn inflow(&self) -> f64 {
        self.scheme.literal().map_or(self.flux + self.sinks, |l| l.flux[0])
    }

    /// Liquid evaporated so far, m³: what came in less what the paper holds.
    pub fn evaporated(&self) -> f64 {
        self.inflow_integral - self.volume
    }

    /// Volume flux into the front cell, m³/s.
    pub fn front_flux(&self) -> f64 {
        self.scheme.literal().map_or(self.flux, |l| l.flux[self.front_cell()])
    }

    /// Index of the cell holding the front.
    pub fn front_cell(&self) -> usize {
        self.grid.locate(self.volume).0
    }

    /// Liquid fraction `a` of cell `i`.
    pub fn fraction(&self, i: usize) -> f64 {
        let (f, a) = self.grid.locate(self.volume);
        match i.cmp(&f) {
            std::cmp::Ordering::Less => 1.0,
            std::cmp::Ordering::Equal => a,
            std::cmp::Ordering::Greater => 0.0,
        }
    }

    /// Front position along the path, m.
    pub fn front_position(&self) -> f64 {
        self.grid.position_at_volume(self.volume)
    }

    /// The same solver with the strip (the path's last segment, from `strip_start`) losing
    /// `extra(u)` of drive at a wetted length `u`: the head of its deformation. It is taken at
    /// the front, which is exact for the flux of the liquid column; the interior pressures keep
    /// the straight strip's head.
    pub fn with_strip_head(mut self, extra: HeadProfile, strip_start: f64) -> Self {
        self.strip_head = Some((extra, strip_start));
        self
    }

    /// The deformation's head for a front at (f, a), Pa (negative: it adds to the drive).
    fn extra_head(&self, f: usize, a: f64) -> f64 {
        let Some((extra, start)) = &self.strip_head else { return 0.0 };
        let cell = &self.grid.cells[f];
        let u = cell.start + a * cell.length - start;
        if u > 0.0 {
            -extra.eval(u)
        } else {
            0.0
        }
    }

    /// The flux-consistent line solution for a front at (f, a) over a step `dt`, O(1).
    fn solve_line(&mut self, f: usize, a: f64, dt: f64) -> Result<Solved, FlowFailure> {
        let extra = self.extra_head(f, a);
        let cell = &self.grid.cells[f];
        let (r, l, head) = self.sums.wet(cell, f, a, &self.cond);
        let (sinks, loss) = self.sums.sinks(cell, f, a, &self.cond);
        let drive = self.cond.inlet_pressure + cell.capillary_pressure + head + extra + l * self.flux / dt - loss;
        let q = drive / (l / dt + r + self.joining(cell));
        if !q.is_finite() {
            return Err(FlowFailure::NonFinite { time: self.time });
        }
        self.counters.corrections += 1;
        // The front cannot recede: pin it, with the liquid at rest.
        let q = q.max(0.0);
        Ok(Solved { inflow: q + sinks, front_flux: q })
    }

    /// The momentum the liquid joining the column at the front takes from rest, per unit of
    /// flux: `dL/dt = ρ Q⁰ / (φ² A²)` for `L = ρ l/(φA)` and `dl/dt = Q⁰/(φA)` (Bosanquet's
    /// `d(ρ l u/φ)/dt` less the column's own `(ρ l/φ) du/dt`), linearised about the last flux.
    fn joining(&self, front: &Cell) -> f64 {
        // Divided twice, not by the square, which underflows for an extreme porosity.
        let phi_a = front.porosity * front.area;
        self.cond.density * (self.flux.max(0.0) / phi_a) / phi_a
    }

    fn solve(&mut self, f: usize, a: f64, dt: f64) -> Result<Solved, FlowFailure> {
        if f > 0 {
            // Lent out of the solver for the sweeps, which read the rest of it.
            if let Scheme::Literal(mut lit) = std::mem::replace(&mut self.scheme, Scheme::Predictor) {
                let solved = self.solve_sweeps(&mut lit, f, a, dt);
                self.scheme = Scheme::Literal(lit);
                return solved;
            }
        }
        let solved = self.solve_line(f, a, dt)?;
        if let Some(lit) = self.scheme.literal_mut() {
            // One wet face: the line solution is the whole answer.
            lit.trial_flux[..=f].iter_mut().for_each(|x| *x = solved.front_flux);
        }
        Ok(solved)
    }

    /// The time step to try now.
    fn step_size(&self, t_limit: f64) -> f64 {
        let dt = match self.settings.fixed_step {
            Some(h) => h,
            None => {
                let f0 = self.front_cell();
                let cfl = self.settings.max_cell_fraction * self.grid.cells[f0].pore_volume()
                    / self.front_flux().max(f64::MIN_POSITIVE);
                let growth = self
                    .settings
                    .growth
                    .unwrap_or(1.0 + 20.0 * self.settings.max_cell_fraction / self.grid.cells.len() as f64);
                let grown = if self.counters.steps == 0 { self.last_dt } else { self.last_dt * growth };
                cfl.min(grown).min(self.settings.max_step)
            }
        };
        dt.min(t_limit - self.time)
    }

    /// The new liquid volume of the implicit trapezoidal rule
    /// `g(V) = V − V⁰ − ½(Q⁰ + Q(V)) Δt = 0` (g increases with V), and its solve.
    fn implicit_front(&mut self, dt: f64) -> Result<(f64, Solved), FlowFailure> {
        let total = self.grid.pore_volume();
        let (v0, q0) = (self.volume, self.front_flux());
        let eval = |s: &mut Self, v: f64| -> Result<(f64, Solved), FlowFailure> {
            let (f, a) = s.grid.locate(v.min(total));
            let solved = s.solve(f, a, dt)?;
            Ok((v - v0 - 0.5 * (q0 + solved.front_flux) * dt, solved))
        };
        let (g_lo, s_lo) = eval(self, v0)?;
        if g_lo >= 0.0 {
            return Ok((v0, s_lo));
        }
        // V⁰ − g(V⁰) brackets the root from above where Q falls as V grows; where it does not
        // (the front enters a paper of higher capillary pressure) step the bound on by the same
        // map until it brackets, or the path is full.
        let (mut hi, (mut g_hi, mut s_hi)) = (v0 - g_lo, eval(self, v0 - g_lo)?);
        for _ in 0..100 {
            if g_hi >= 0.0 || hi >= total {
                break;
            }
            hi = (hi - g_hi).min(total);
            (g_hi, s_hi) = eval(self, hi)?;
        }
        if g_hi < 0.0 {
            // Full within the step: the commit shortens the step to end when it is.
            return Ok((total, s_hi));
        }
        let tol = 1e-13 * total.max(f64::MIN_POSITIVE);
        if g_hi.abs() <= tol {
            return Ok((hi, s_hi));
        }
        let mut last = (hi, s_hi);
        let settings = RootSettings { x_tolerance: tol, f_tolerance: tol, max_iterations: 100 };
        let out = bracketed_root(
            |v| {
                let (g, s) = eval(self, v)?;
                last = (v, s);
                Ok(g)
            },
            (v0, g_lo),
            (hi, g_hi),
            0.0,
            settings,
        )?;
        if !out.termination.is_converged() {
            let residual = (out.x - v0).abs() / total;
            return Err(FlowFailure::FrontNotConverged { residual, termination: out.termination, time: self.time });
        }
        // The last evaluation solved at out.x unless the bracket closed on an earlier point.
        if last.0 != out.x {
            last = (out.x, eval(self, out.x)?.1);
        }
        Ok(last)
    }

    /// Advance one step, not past `t_limit`. Returns the step taken, s.
    pub fn step(&mut self, t_limit: f64) -> Result<f64, FlowFailure> {
        if self.is_done() || self.time >= t_limit {
            return Ok(0.0);
        }
        if self.counters.steps >= self.settings.max_steps {
            return Err(FlowFailure::StepLimit { steps: self.counters.steps, time: self.time });
        }
        let mut dt = self.step_size(t_limit);
        let (v_new, solved) = self.implicit_front(dt)?;
        let total = self.grid.pore_volume();
        let (q0_front, q0_in) = (self.front_flux(), self.inflow());
        // Commit: the volume follows the trapezoid of the committed front fluxes exactly.
        let rate = 0.5 * (q0_front + solved.front_flux);
        let mut v1 = self.volume + rate * dt;
        if v1 >= total {
            // Full wetting inside this step: shorten it to end when the path is full.
            if rate > 0.0 {
                dt = (total - self.volume) / rate;
            }
            v1 = total;
            self.full = true;
        }
        let taken = 0.5 * (q0_in + solved.inflow) * dt;
        if self.inflow_integral + taken >= self.cond.sample_volume && taken > 0.0 {
            // The sample runs out inside this step: end it there (the intake linear in time).
            let fraction = ((self.cond.sample_volume - self.inflow_integral) / taken).clamp(0.0, 1.0);
            dt *= fraction;
            v1 = self.volume + rate * dt;
            self.full = false;
            self.exhausted = Some(self.time + dt);
        }
        if !v1.is_finite() || !dt.is_finite() {
            return Err(FlowFailure::NonFinite { time: self.time });
        }
        self.inflow_integral += 0.5 * (q0_in + solved.inflow) * dt;
        self.last_solve = Some((self.flux, dt));
        self.flux = solved.front_flux;
        self.sinks = solved.inflow - solved.front_flux;
        if let Some(lit) = self.scheme.literal_mut() {
            // The trial arrays hold the solve at `v_new`; faces past its front take its flux.
            let n_faces = self.grid.locate(v_new.min(total)).0;
            lit.flux[..=n_faces].copy_from_slice(&lit.trial_flux[..=n_faces]);
            let last_flux = lit.trial_flux[n_faces];
            lit.flux[n_faces + 1..].iter_mut().for_each(|x| *x = last_flux);
            lit.pressure[..n_faces].copy_from_slice(&lit.trial_pressure[..n_faces]);
        }
        self.volume = v1;
        self.time += dt;
        self.last_dt = dt;
        self.counters.steps += 1;
        Ok(dt)
    }
}
