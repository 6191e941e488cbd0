//! Driving the HSMAC flow solver over a run: its front history, the fields at requested
//! times, and the time at which the front reaches a position.

use crate::flow::grid::Grid;
use crate::flow::hsmac::{FlowConditions, FlowCounters, FlowFailure, FlowSnapshot, HsmacSettings, HsmacSolver};

use super::result::Status;
use super::spec::ValveSpec;

/// One accepted step of the front: time, liquid volume and front flux.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontSample {
    /// Time, s.
    pub time: f64,
    /// Liquid volume, m³.
    pub volume: f64,
    /// Flux into the front cell, m³/s.
    pub front_flux: f64,
}

/// The flow of one run.
#[derive(Debug, Clone)]
pub struct FlowRun {
    /// The grid the flow ran on.
    pub grid: Grid,
    /// Cumulative pore volume before each cell (len cells + 1), m³.
    cumulative: Vec<f64>,
    /// Front samples, one per step, starting at `t = 0`.
    pub history: Vec<FrontSample>,
    /// Fields at the requested times, in order.
    pub snapshots: Vec<FlowSnapshot>,
    /// Time at which the path was full, s.
    pub full_wet_time: Option<f64>,
    /// Work counters.
    pub counters: FlowCounters,
    /// How the flow ended.
    pub status: Status,
}

/// The flow conditions of `spec`.
pub fn flow_conditions(spec: &ValveSpec) -> FlowConditions {
    FlowConditions {
        viscosity: spec.laminate.fluid.viscosity,
        density: spec.laminate.fluid.density,
        inlet_pressure: spec.inlet_pressure,
        gravity_along_path: -crate::materials::GRAVITY * spec.path_incline.sin(),
    }
}

fn failure_status(e: &FlowFailure) -> Status {
    match *e {
        FlowFailure::PressureNotConverged { residual, time, .. } => {
            Status::NotConverged { what: "HSMAC pressure correction".into(), residual, time }
        }
        FlowFailure::FrontNotConverged { residual, time } => {
            Status::NotConverged { what: "implicit front volume".into(), residual, time }
        }
        FlowFailure::NonFinite { time } => {
            Status::NotConverged { what: "flow (non-finite value)".into(), residual: f64::NAN, time }
        }
        FlowFailure::StepLimit { steps, time } => {
            Status::NotConverged { what: format!("flow step budget ({steps} steps)"), residual: f64::NAN, time }
        }
    }
}

/// Run the flow of `spec` to `t_end` (or full wetting), keeping fields at `field_times`.
pub fn run_flow(spec: &ValveSpec, settings: HsmacSettings, field_times: &[f64]) -> FlowRun {
    run_flow_observed(spec, settings, field_times, &mut |_: &HsmacSolver| Ok(Proceed::Continue))
}

/// What an observer of the flow decides after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proceed {
    /// Take the next step.
    Continue,
    /// Stop here; the run ends with status ok.
    Stop,
}

/// An observer's decision, or the failure that ends the run.
pub type Observed = Result<Proceed, Status>;

/// As [`run_flow`], calling `observer` at the start and after every accepted step; an observer
/// can stop the run, or end it with a failed status.
pub fn run_flow_observed(
    spec: &ValveSpec,
    settings: HsmacSettings,
    field_times: &[f64],
    observer: &mut dyn FnMut(&HsmacSolver) -> Observed,
) -> FlowRun {
    let grid = Grid::new(&spec.path, spec.cells);
    let mut solver = HsmacSolver::new(grid.clone(), flow_conditions(spec), settings);
    let mut cumulative = vec![0.0];
    for c in &grid.cells {
        cumulative.push(cumulative.last().copied().unwrap_or(0.0) + c.pore_volume());
    }
    let mut history = vec![FrontSample { time: 0.0, volume: solver.liquid_volume(), front_flux: 0.0 }];
    let mut snapshots = Vec::new();
    let mut pending: Vec<f64> = field_times.iter().copied().filter(|t| *t >= 0.0 && *t <= spec.t_end).collect();
    pending.sort_by(f64::total_cmp);
    let mut pending = pending.into_iter().peekable();
    let (mut status, mut stop) = match observer(&solver) {
        Ok(p) => (Status::Ok, p == Proceed::Stop),
        Err(s) => (s, true),
    };
    while status.is_ok() && !stop {
        while let Some(&t) = pending.peek() {
            if solver.time() >= t || solver.is_full() {
                snapshots.push(FlowSnapshot { time: t, ..solver.snapshot() });
                pending.next();
            } else {
                break;
            }
        }
        if solver.is_full() || solver.time() >= spec.t_end {
            break;
        }
        let limit = pending.peek().copied().unwrap_or(spec.t_end).min(spec.t_end);
        match solver.step(limit) {
            Ok(_) => {
                history.push(FrontSample {
                    time: solver.time(),
                    volume: solver.liquid_volume(),
                    front_flux: solver.front_flux(),
                });
                match observer(&solver) {
                    Ok(p) => stop = p == Proceed::Stop,
                    Err(s) => status = s,
                }
            }
            Err(e) => status = failure_status(&e),
        }
    }
    let full_wet_time = solver.is_full().then(|| solver.time());
    FlowRun { grid, cumulative, history, snapshots, full_wet_time, counters: solver.counters(), status }
}

impl FlowRun {
    /// Liquid volume that fills the path up to position `s`, m³.
    pub fn volume_at_position(&self, s: f64) -> f64 {
        let cells = &self.grid.cells;
        let i = cells.partition_point(|c| c.start + c.length <= s).min(cells.len() - 1);
        let c = &cells[i];
        self.cumulative[i] + ((s - c.start) / c.length).clamp(0.0, 1.0) * c.pore_volume()
    }

    /// Front position for liquid volume `v`, m.
    pub fn position_at_volume(&self, v: f64) -> f64 {
        let n = self.grid.cells.len();
        let i = self.cumulative.partition_point(|&c| c <= v).saturating_sub(1).min(n - 1);
        let c = &self.grid.cells[i];
        c.start + ((v - self.cumulative[i]) / c.pore_volume()).clamp(0.0, 1.0) * c.length
    }

    /// Front position at time `t`, m, interpolated within a step consistently with the
    /// trapezoidal volume update (the flux varies linearly over the step).
    pub fn position_at(&self, t: f64) -> f64 {
        let h = &self.history;
        let k = h.partition_point(|s| s.time <= t);
        if k == 0 {
            return self.position_at_volume(h[0].volume);
        }
        if k >= h.len() {
            return self.position_at_volume(h[h.len() - 1].volume);
        }
        let (a, b) = (h[k - 1], h[k]);
        let dt = b.time - a.time;
        let tau = t - a.time;
        let v = a.volume + a.front_flux * tau + (b.front_flux - a.front_flux) * tau * tau / (2.0 * dt);
        self.position_at_volume(v.min(b.volume))
    }

    /// First time the front reaches path position `s`, s, if it does in the run.
    pub fn time_at_position(&self, s: f64) -> Option<f64> {
        let target = self.volume_at_position(s);
        let h = &self.history;
        if h[0].volume >= target {
            return Some(0.0);
        }
        let k = h.partition_point(|x| x.volume < target);
        if k >= h.len() {
            return None;
        }
        let (a, b) = (h[k - 1], h[k]);
        let dt = b.time - a.time;
        // Solve a.volume + q0 τ + (q1 − q0) τ² / (2Δt) = target for τ in [0, Δt].
        let (q0, q1) = (a.front_flux, b.front_flux);
        let need = target - a.volume;
        let c2 = (q1 - q0) / (2.0 * dt);
        let tau = if c2.abs() * dt * dt < 1e-12 * need.abs().max(f64::MIN_POSITIVE) {
            need / q0.max(f64::MIN_POSITIVE)
        } else {
            2.0 * need / (q0 + (q0 * q0 + 4.0 * c2 * need).max(0.0).sqrt())
        };
        let tau = if tau.is_finite() { tau.clamp(0.0, dt) } else { dt * need / (b.volume - a.volume) };
        Some(a.time + tau)
    }

    /// The farthest front position reached, m.
    pub fn final_position(&self) -> f64 {
        self.position_at_volume(self.history.last().map_or(0.0, |s| s.volume))
    }
}

/// The exact sharp-front fields of the reduced model at time `t`, on the grid HSMAC would use:
/// uniform flux behind the front, pressure falling linearly (per segment) from the inlet head
/// to `−P_c` at the front, atmospheric ahead.
pub fn exact_snapshot(spec: &ValveSpec, t: f64) -> FlowSnapshot {
    let grid = Grid::new(&spec.path, spec.cells);
    let front_model = crate::flow::WashburnPath::new(&spec.path, spec.inlet_pressure);
    let front = front_model.position_at(t);
    let full = front >= front_model.length();
    let flux = if full { 0.0 } else { front_model.flux_at_front(front) };
    let mu = spec.laminate.fluid.viscosity;
    let mut centres = Vec::with_capacity(grid.cells.len());
    let mut pressure = Vec::with_capacity(grid.cells.len());
    let mut saturation = Vec::with_capacity(grid.cells.len());
    let mut darcy_velocity = Vec::with_capacity(grid.cells.len() + 1);
    let mut upstream = spec.inlet_pressure;
    for c in &grid.cells {
        let centre = c.start + c.length / 2.0;
        let wet_to_centre = (front.min(centre) - c.start).max(0.0);
        centres.push(centre);
        pressure.push(if centre < front || full { upstream - flux * c.resistance(wet_to_centre, mu) } else { 0.0 });
        saturation.push(((front - c.start) / c.length).clamp(0.0, 1.0));
        darcy_velocity.push(if c.start < front && !full { flux / c.area } else { 0.0 });
        upstream -= flux * c.resistance((front.min(c.start + c.length) - c.start).max(0.0), mu);
    }
    darcy_velocity.push(0.0);
    let faces = grid.cells.iter().map(|c| c.start).chain(std::iter::once(grid.length())).collect();
    FlowSnapshot { time: t, centres, pressure, saturation, faces, darcy_velocity }
}

impl FlowRun {
    /// Flux into the front cell at time `t`, linear within a step, m³/s.
    pub fn front_flux_at(&self, t: f64) -> f64 {
        let h = &self.history;
        let k = h.partition_point(|s| s.time <= t);
        if k == 0 || k >= h.len() {
            return h[k.min(h.len() - 1)].front_flux;
        }
        let (a, b) = (h[k - 1], h[k]);
        a.front_flux + (b.front_flux - a.front_flux) * (t - a.time) / (b.time - a.time)
    }
}
