//! The full model with a dynamic strip: HSMAC flow, and between flow steps HHT-α steps of the
//! finite-difference beam ([`crate::beam::dynamics`]), 40 per first bending period of the
//! strip as it is at that moment ([`crate::beam::modal`]: a partly dry strip is stiffer and
//! rings faster), then a ring-down of 40 periods after the flow stops.
//!
//! Dead loads: the linear part of an axial force (its `(P w')'` term) is implicit in each step;
//! the rest of their moment on the deformed centreline (the weight across the strip, and the
//! difference between the exact and the linear moment of the axial forces) is taken on the
//! previous step's centreline, a lag of 1/40 of a period.

use crate::beam::dynamics::{damping_per_mass, Newmark};
use crate::beam::fdm::{self, NodalBeam, SolveTerms, StripShape};
use crate::beam::profile::StripProfile;
use crate::beam::statics::{StaticShape, StaticSolver};
use crate::beam::{modal, stability};
use crate::flow::hsmac::HsmacSolver;
use crate::flow::run::{run_flow, Proceed};

use super::coupled::{self, CoupledOptions, CoupledRun};
use super::frames;
use super::reduced::{static_status, Travel};
use super::result::{BeamFailure, BeamModel, Status};
use super::spec::ValveSpec;
use super::strip::StripModel;

/// HHT-α steps per first bending period.
pub const STEPS_PER_PERIOD: f64 = 80.0;
/// Step budget of a run; past it the run stops with a typed failure.
pub const MAX_STEPS: u64 = 2_000_000;
/// Bending periods simulated after the flow has stopped, for the ring-down.
pub const RING_DOWN_PERIODS: f64 = 40.0;

fn singular(row: usize, time: f64) -> Status {
    Status::Beam { failure: BeamFailure::Singular { row }, time }
}

/// The external moment of the dead loads not carried implicitly, on `shape` and `deflection`.
fn lagged_moment(profile: &StripProfile, beam: &NodalBeam, shape: &StripShape, deflection: &[f64]) -> Vec<f64> {
    let exact = fdm::dead_load_moment(profile, beam, shape);
    let linear = fdm::axial_linear_moment(beam, deflection);
    exact.iter().zip(&linear).map(|(e, l)| e - l).collect()
}

/// The static deflection and shape of `profile` on `nodes` nodes in the finite-difference
/// beam's terms: the dead-load moment is taken on the exact quasi-static centreline `exact`,
/// and the axial forces' linear part, carried by the beam's `(P w')'` term, is subtracted on
/// the beam's own deflection (two passes make it consistent to second order).
fn initial_state(profile: &StripProfile, nodes: usize, exact: &StaticShape) -> Result<(Vec<f64>, StripShape), Status> {
    let beam = NodalBeam::new(profile, nodes);
    let solve = |terms: &SolveTerms| fdm::solve(&beam, terms).map_err(|e| singular(e.row, 0.0));
    let mut sol = solve(&SolveTerms::default())?;
    if profile.is_loaded() {
        let on_exact = StripShape { pieces: exact.pieces.clone() };
        for _ in 0..2 {
            let moment = lagged_moment(profile, &beam, &on_exact, &sol.deflection);
            sol = solve(&SolveTerms { external_moment: Some(moment), ..SolveTerms::default() })?;
        }
    }
    let shape = StripShape::new(profile, &beam, &sol);
    Ok((sol.deflection, shape))
}

/// The dynamic beam's state and the events and records seen so far.
struct Tracker<'a> {
    strip: &'a StripModel,
    nodes: usize,
    gap: f64,
    newmark: Newmark,
    unloaded_sign: i8,
    shape: StripShape,
    steps: u64,
    actuation_time: Option<f64>,
    tip_travel_max: f64,
    last: (f64, Travel),
    pending: std::iter::Peekable<std::vec::IntoIter<f64>>,
    recorded: Vec<(f64, Travel)>,
    laminate: &'a crate::materials::Laminate,
    frame_pending: std::iter::Peekable<std::vec::IntoIter<f64>>,
    frame_at_actuation: bool,
    frames: Vec<frames::StripFrame>,
    last_wetted: f64,
}

impl Tracker<'_> {
    /// One HHT-α step to time `t` with wetted length `l` and strip flux `flux`.
    fn step(&mut self, t: f64, l: f64, flux: f64) -> Result<(), Status> {
        if self.steps >= MAX_STEPS {
            return Err(Status::Beam { failure: BeamFailure::StepBudget { steps: self.steps }, time: t });
        }
        self.steps += 1;
        let profile = self.strip.profile(l, flux);
        let beam = NodalBeam::new(&profile, self.nodes);
        let terms = if profile.is_loaded() {
            let moment = lagged_moment(&profile, &beam, &self.shape, &self.newmark.deflection);
            SolveTerms { external_moment: Some(moment), ..SolveTerms::default() }
        } else {
            SolveTerms::default()
        };
        let sol = self.newmark.step(&beam, &terms).map_err(|e| singular(e.row, t))?;
        stability::check(&beam, &sol.info, self.unloaded_sign).map_err(|b| Status::Unstable {
            load: b.load,
            critical: b.critical,
            time: t,
        })?;
        let shape = StripShape::new(&profile, &beam, &sol);
        let travel =
            Travel { tip: shape.pose_at(self.strip.length).z, front_point: shape.pose_at(self.strip.front_arc(l)).z };
        self.record_frames(t, l, &profile, &shape, travel);
        self.shape = shape;
        self.last_wetted = l;
        self.observe(t, travel);
        Ok(())
    }

    /// Frames at the requested times in `(t₀, t]` (and at a crossing of the gap, when asked):
    /// the new shape's stations, each moved to its linear interpolation in time with the old
    /// shape at the same arc length.
    fn record_frames(&mut self, t: f64, l: f64, profile: &StripProfile, shape: &StripShape, travel: Travel) {
        let (t0, before) = self.last;
        let mut times = Vec::new();
        while let Some(tau) = self.frame_pending.next_if(|&tau| tau <= t) {
            times.push(tau);
        }
        if self.frame_at_actuation && self.actuation_time.is_none() && travel.tip >= self.gap && travel.tip > before.tip
        {
            times.push(t0 + (t - t0) * (self.gap - before.tip) / (travel.tip - before.tip));
        }
        times.sort_by(f64::total_cmp);
        for tau in times {
            let r = if t > t0 { (tau - t0) / (t - t0) } else { 1.0 };
            let wet = |s: f64| if self.strip.is_wet(s, l) { 1.0 } else { 0.0 };
            let mut frame = frames::frame(self.laminate, profile, &shape.pieces, self.nodes, (tau, l), wet);
            for station in &mut frame.stations {
                let old = self.shape.pose_at(station.s);
                station.x = old.x + r * (station.x - old.x);
                station.z = old.z + r * (station.z - old.z);
                station.theta = old.theta + r * (station.theta - old.theta);
            }
            self.frames.push(frame);
        }
    }

    /// Events and records between the last step and this one (linear in between: the steps
    /// resolve the period 40 times).
    fn observe(&mut self, t: f64, travel: Travel) {
        let (t0, before) = self.last;
        let lerp = |tau: f64, a: f64, b: f64| if t > t0 { a + (b - a) * (tau - t0) / (t - t0) } else { b };
        if self.actuation_time.is_none() && travel.tip >= self.gap {
            let at = if travel.tip > before.tip {
                t0 + (t - t0) * (self.gap - before.tip) / (travel.tip - before.tip)
            } else {
                t
            };
            self.actuation_time = Some(at);
        }
        self.tip_travel_max = self.tip_travel_max.max(travel.tip);
        while let Some(tau) = self.pending.next_if(|&tau| tau <= t) {
            let row = Travel {
                tip: lerp(tau, before.tip, travel.tip),
                front_point: lerp(tau, before.front_point, travel.front_point),
            };
            self.recorded.push((tau, row));
        }
        self.last = (t, travel);
    }

    /// After the ring-down the strip is at rest in its last shape: the records asked for up to
    /// `t_end` take it.
    fn hold(&mut self, t_end: f64) {
        let (t, travel) = self.last;
        while let Some(tau) = self.pending.next_if(|&tau| tau <= t_end) {
            self.recorded.push((tau, travel));
        }
        let times: Vec<f64> = std::iter::from_fn(|| self.frame_pending.next_if(|&tau| tau <= t_end)).collect();
        debug_assert!(times.first().is_none_or(|&first| first >= t));
        let l = self.last_wetted;
        let profile = self.strip.profile(l, 0.0);
        let wet = |s: f64| if self.strip.is_wet(s, l) { 1.0 } else { 0.0 };
        for tau in times {
            let frame = frames::frame(self.laminate, &profile, &self.shape.pieces, self.nodes, (tau, l), wet);
            self.frames.push(frame);
        }
    }

    /// Steps from `(t0, front0, flux0)` to `(t, front, flux)` at 80 per current period.
    fn advance(&mut self, spec: &ValveSpec, from: (f64, f64, f64), to: (f64, f64, f64)) -> Result<(), Status> {
        let ((t0, f0, q0), (t1, f1, q1)) = (from, to);
        let period = modal::first_period(&self.strip.profile(coupled::wetted(spec, f0), q0));
        let substeps = ((t1 - t0) * STEPS_PER_PERIOD / period).ceil().max(1.0) as usize;
        self.newmark.dt = (t1 - t0) / substeps as f64;
        for k in 1..=substeps {
            let r = k as f64 / substeps as f64;
            self.step(t0 + r * (t1 - t0), coupled::wetted(spec, f0 + r * (f1 - f0)), q0 + r * (q1 - q0))?;
        }
        Ok(())
    }
}

/// The tracker at rest in the static shape of the initial state (nothing wet on the strip).
fn start<'a>(spec: &'a ValveSpec, strip: &'a StripModel, options: &CoupledOptions) -> Result<Tracker<'a>, Status> {
    let initial = strip.profile(0.0, 0.0);
    let exact = StaticSolver::new(spec.beam_nodes).solve(&initial).map_err(|e| static_status(e, 0.0))?;
    let (w0, shape) = initial_state(&initial, spec.beam_nodes, &exact)?;
    let unloaded = NodalBeam::new(
        &StripProfile::new(
            initial
                .pieces
                .iter()
                .map(|p| crate::beam::ProfilePiece::unloaded(p.length, 0.0, p.rigidity, p.mass))
                .collect(),
        ),
        spec.beam_nodes,
    );
    let unloaded_sign = fdm::solve(&unloaded, &SolveTerms::default()).map(|s| s.info.det_sign).unwrap_or(1);
    let omega = modal::first_frequency(&strip.profile(strip.length, 0.0));
    let travel = Travel { tip: shape.pose_at(strip.length).z, front_point: shape.pose_at(strip.front_arc(0.0)).z };
    let mut pending: Vec<f64> = options.series_times.clone();
    pending.sort_by(f64::total_cmp);
    let mut tracker = Tracker {
        strip,
        nodes: spec.beam_nodes,
        gap: spec.gap,
        newmark: Newmark::at_rest(w0, 0.0, damping_per_mass(spec.damping_ratio, omega)),
        unloaded_sign,
        shape,
        steps: 0,
        actuation_time: None,
        tip_travel_max: f64::NEG_INFINITY,
        last: (0.0, travel),
        pending: pending.into_iter().peekable(),
        recorded: Vec::new(),
        laminate: &spec.laminate,
        frame_pending: options.frame_times.clone().into_iter().peekable(),
        frame_at_actuation: options.frame_at_actuation,
        frames: Vec::new(),
        last_wetted: 0.0,
    };
    tracker.observe(0.0, travel);
    Ok(tracker)
}

/// Run the full model of `spec` with a dynamic strip.
pub fn run(spec: &ValveSpec, strip: &StripModel, options: &CoupledOptions) -> CoupledRun {
    let grid = coupled::flow_grid(spec);
    let mut tracker = match start(spec, strip, options) {
        Ok(t) => t,
        Err(status) => {
            let mut nothing = |_: &HsmacSolver| Ok::<Proceed, Status>(Proceed::Stop);
            let (flow, _) = run_flow(coupled::flow_inputs(spec, &grid, &[]), &mut nothing);
            return CoupledRun::new(flow, status, BeamModel::FdmDynamic);
        }
    };
    let mut prev: Option<(f64, f64, f64)> = None;
    let mut observer = |solver: &HsmacSolver| -> Result<Proceed, Status> {
        let now = (solver.time(), solver.front_position(), solver.front_flux());
        if let Some(before) = prev {
            tracker.advance(spec, before, now)?;
        }
        prev = Some(now);
        let stop = options.stop_at_actuation && tracker.actuation_time.is_some();
        Ok(if stop { Proceed::Stop } else { Proceed::Continue })
    };
    let (flow, end) = run_flow(coupled::flow_inputs(spec, &grid, &options.field_times), &mut observer);
    let mut status = coupled::flow_status(end);
    let stopped = options.stop_at_actuation && tracker.actuation_time.is_some();
    if status.is_ok() && !stopped {
        status = ring_down(spec, &mut tracker, prev).err().unwrap_or(Status::Ok);
        if status.is_ok() {
            tracker.hold(spec.t_end);
        }
    }
    let series = tracker.recorded.iter().map(|&(t, travel)| coupled::series_row(spec, &flow, t, travel)).collect();
    CoupledRun {
        flow,
        status,
        beam_model: BeamModel::FdmDynamic,
        actuation_time: tracker.actuation_time,
        tip_travel_max: tracker.tip_travel_max,
        stopped_at_actuation: stopped,
        beam_solves: tracker.steps,
        event_iterations: 0,
        series,
        frames: tracker.frames,
    }
}

/// After full wetting (or a pinned front) the strip rings down toward its static shape.
fn ring_down(spec: &ValveSpec, tracker: &mut Tracker, last: Option<(f64, f64, f64)>) -> Result<(), Status> {
    let Some((t0, front, _)) = last else { return Ok(()) };
    let l = coupled::wetted(spec, front);
    let period = modal::first_period(&tracker.strip.profile(l, 0.0));
    let t_stop = spec.t_end.min(t0 + RING_DOWN_PERIODS * period);
    tracker.newmark.dt = period / STEPS_PER_PERIOD;
    let mut t = t0;
    while t < t_stop {
        t += tracker.newmark.dt;
        tracker.step(t, l, 0.0)?;
    }
    Ok(())
}
