//! Driving the HSMAC solver over a run: the front's history (one sample per step), the fields
//! at requested times, and the front position, flux and arrival times in between, interpolated
//! consistently with the solver's trapezoidal volume update.

use super::grid::Grid;
use super::hsmac::{FlowConditions, FlowCounters, FlowFailure, FlowSnapshot, HsmacSettings, HsmacSolver};
use super::strip_head::HeadProfile;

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
    /// Front samples, one per step, starting at `t = 0`.
    pub history: Vec<FrontSample>,
    /// Fields at the requested times, in order.
    pub snapshots: Vec<FlowSnapshot>,
    /// Time at which the path was full, s.
    pub full_wet_time: Option<f64>,
    /// Time at which the sample ran out, s.
    pub sample_exhausted: Option<f64>,
    /// Work counters.
    pub counters: FlowCounters,
}

/// What an observer of the flow decides after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proceed {
    /// Take the next step.
    Continue,
    /// Stop here.
    Stop,
}

/// How a flow run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum FlowEnd<E> {
    /// It reached the end time, or the path was full.
    Finished,
    /// The observer stopped it.
    Stopped,
    /// The solver failed.
    Failed(FlowFailure),
    /// The observer failed.
    Observer(E),
}

/// The inputs of a flow run.
#[derive(Debug, Clone)]
pub struct FlowInputs<'a> {
    /// The grid.
    pub grid: &'a Grid,
    /// Fluid and inlet.
    pub conditions: FlowConditions,
    /// Solver settings.
    pub settings: HsmacSettings,
    /// End of simulated time, s.
    pub t_end: f64,
    /// Times at which to keep the fields, s.
    pub field_times: &'a [f64],
    /// The extra head of the strip's deformation and where the strip starts along the path, m
    /// ([`HsmacSolver::with_strip_head`]).
    pub strip_head: Option<(HeadProfile, f64)>,
}

/// Run the flow to `t_end` (or full wetting), calling `observer` at the start and after every
/// accepted step; the observer can stop the run or end it with its own error.
pub fn run_flow<E>(
    inputs: FlowInputs<'_>,
    observer: &mut dyn FnMut(&HsmacSolver) -> Result<Proceed, E>,
) -> (FlowRun, FlowEnd<E>) {
    let mut solver = HsmacSolver::new(inputs.grid.clone(), inputs.conditions, inputs.settings);
    if let Some((extra, strip_start)) = inputs.strip_head {
        solver = solver.with_strip_head(extra, strip_start);
    }
    let mut history = vec![FrontSample { time: 0.0, volume: solver.liquid_volume(), front_flux: 0.0 }];
    let mut snapshots = Vec::new();
    let mut pending: Vec<f64> =
        inputs.field_times.iter().copied().filter(|t| *t >= 0.0 && *t <= inputs.t_end).collect();
    pending.sort_by(f64::total_cmp);
    let mut pending = pending.into_iter().peekable();
    let mut end = match observer(&solver) {
        Ok(Proceed::Continue) => None,
        Ok(Proceed::Stop) => Some(FlowEnd::Stopped),
        Err(e) => Some(FlowEnd::Observer(e)),
    };
    while end.is_none() {
        while let Some(t) = pending.next_if(|&t| solver.time() >= t || solver.is_done()) {
            snapshots.push(FlowSnapshot { time: t, ..solver.snapshot() });
        }
        if solver.is_done() || solver.time() >= inputs.t_end {
            end = Some(FlowEnd::Finished);
            break;
        }
        let limit = pending.peek().copied().unwrap_or(inputs.t_end).min(inputs.t_end);
        end = match solver.step(limit) {
            Err(e) => Some(FlowEnd::Failed(e)),
            Ok(_) => {
                let (time, volume, front_flux) = (solver.time(), solver.liquid_volume(), solver.front_flux());
                history.push(FrontSample { time, volume, front_flux });
                match observer(&solver) {
                    Ok(Proceed::Continue) => None,
                    Ok(Proceed::Stop) => Some(FlowEnd::Stopped),
                    Err(e) => Some(FlowEnd::Observer(e)),
                }
            }
        };
    }
    let full_wet_time = solver.is_full().then(|| solver.time());
    let run = FlowRun {
        grid: inputs.grid.clone(),
        history,
        snapshots,
        full_wet_time,
        sample_exhausted: solver.exhausted_at(),
        counters: solver.counters(),
    };
    (run, end.unwrap_or(FlowEnd::Finished))
}

impl FlowRun {
    /// The two history samples around time `t` (the same one at the ends).
    fn around(&self, t: f64) -> (FrontSample, FrontSample) {
        let h = &self.history;
        let k = h.partition_point(|s| s.time <= t);
        if k == 0 {
            (h[0], h[0])
        } else if k >= h.len() {
            (h[h.len() - 1], h[h.len() - 1])
        } else {
            (h[k - 1], h[k])
        }
    }

    /// Liquid volume at time `t`, m³: the trapezoidal update with the flux linear over a step.
    pub fn volume_at(&self, t: f64) -> f64 {
        let (a, b) = self.around(t);
        if b.time <= a.time {
            return b.volume;
        }
        let (dt, tau) = (b.time - a.time, t - a.time);
        (a.volume + a.front_flux * tau + (b.front_flux - a.front_flux) * tau * tau / (2.0 * dt)).min(b.volume)
    }

    /// Front position at time `t`, m.
    pub fn position_at(&self, t: f64) -> f64 {
        self.grid.position_at_volume(self.volume_at(t))
    }

    /// Flux into the front cell at time `t`, linear within a step, m³/s; zero once the path
    /// is full (its closed far end stops the flow).
    pub fn front_flux_at(&self, t: f64) -> f64 {
        if self.full_wet_time.is_some_and(|full| t >= full) {
            return 0.0;
        }
        let (a, b) = self.around(t);
        if b.time <= a.time {
            return b.front_flux;
        }
        a.front_flux + (b.front_flux - a.front_flux) * (t - a.time) / (b.time - a.time)
    }

    /// First time the front reaches path position `s`, s, if it does in the run.
    pub fn time_at_position(&self, s: f64) -> Option<f64> {
        let target = self.grid.volume_at_position(s);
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

    /// Time of the last step, s.
    pub fn end_time(&self) -> f64 {
        self.history.last().map_or(0.0, |s| s.time)
    }

    /// The farthest front position reached, m.
    pub fn final_position(&self) -> f64 {
        self.grid.position_at_volume(self.history.last().map_or(0.0, |s| s.volume))
    }
}
