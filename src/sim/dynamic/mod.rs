//! The full model with a dynamic strip: HSMAC flow, and HHT-α steps of the finite-difference
//! beam ([`crate::beam::dynamics`]) whose length is set by their local error
//! ([`super::step_control`]), not by the flow's steps: short while the strip rings, growing as
//! its vibration decays. Once that is below the budget the beam hands over to quasi-static steps
//! (the static beam with the damping force of its motion, at most 1 % of the strip wetted a
//! step), and back to dynamic steps, from [`STEPS_PER_PERIOD`] per first bending period of the
//! strip as it is ([`crate::beam::modal`]), when the vibration grows again or the forcing turns
//! a corner (the front reaching the strip or its end). After the flow stops the strip rings down
//! for [`RING_DOWN_PERIODS`] periods. Events and records come from the cubic Hermite interpolant
//! of the tip's travel and rate over each step. docs/model.md, "Step-size control of the
//! dynamic beam, and the hand-over", derives it.
//!
//! Dead loads: the linear part of an axial force (its `(P w')'` term) is implicit in each step;
//! the rest of their moment on the deformed centreline (the weight across the strip, and the
//! difference between the exact and the linear moment of the axial forces) is taken on the
//! previous step's centreline, and on a step longer than the base step once more on the step's
//! own.

mod observe;
mod tracker;

use tracker::Tracker;

use crate::beam::dynamics::{damping_per_mass, Newmark};
use crate::beam::fdm::{self, BeamSolution, NodalBeam, SolveTerms, StripShape};
use crate::beam::kinematics::facing_offset;
use crate::beam::modal;
use crate::beam::profile::StripProfile;
use crate::beam::statics::{StaticShape, StaticSolver};
use crate::flow::hsmac::HsmacSolver;
use crate::flow::run::{run_flow, Proceed};

use super::arc_modal::Sample;
use super::coupled::{self, CoupledOptions, CoupledRun};
use super::forcing::Forcing;
use super::reduced::static_status;
use super::result::{BeamFailure, BeamModel, Status};
use super::spec::ValveSpec;
use super::step_control::{Handover, StepControl};
use super::strip::StripModel;

/// HHT-α steps per first bending period of the first step and of the step after a corner of
/// the forcing (the fixed step of the beam before its steps were controlled).
pub const STEPS_PER_PERIOD: f64 = 80.0;
/// Smallest step, per first bending period of the dry strip.
pub const SMALLEST_STEP_PER_PERIOD: f64 = 1.0 / 4000.0;
/// The local error a step may make (root-mean-square over the nodes), as a fraction of
/// `[solver] error_budget`, relative to the root-mean-square deflection (or the gap, if
/// larger).
pub const LOCAL_ERROR_FRACTION: f64 = 0.03;
/// The vibration left when the beam hands over to the quasi-static mode, as a share of
/// `[solver] error_budget` of the travel (or the gap, if larger): before the actuation (whose
/// time moves by about twice the travel's relative error)...
pub const HANDOVER_SHARE_PENDING: f64 = 0.1;
/// ... and after it (the largest travel moves by the travel's error at most).
pub const HANDOVER_SHARE: f64 = 0.25;
/// In the quasi-static mode a step moves the front by at most this fraction of the strip (the
/// Hermite interpolant of the tip's travel between steps is then exact to about 1e-9).
pub const QUASI_STATIC_RESOLVE: f64 = 0.01;
/// Step budget of a run (accepted and rejected); past it the run stops with a typed failure.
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
fn initial_state(
    profile: &StripProfile,
    nodes: usize,
    exact: &StaticShape,
    budget: f64,
) -> Result<(Vec<f64>, StripShape), Status> {
    let beam = NodalBeam::new(profile, nodes);
    let solve = |terms: &SolveTerms| fdm::solve(&beam, terms).map_err(|e| singular(e.row, 0.0));
    let mut sol = solve(&SolveTerms::default())?;
    if profile.is_loaded() {
        let on_exact = StripShape { pieces: exact.pieces.clone() };
        let pass = |sol: &BeamSolution| {
            let moment = lagged_moment(profile, &beam, &on_exact, &sol.deflection);
            solve(&SolveTerms { external_moment: Some(moment), ..SolveTerms::default() })
        };
        for _ in 0..2 {
            sol = pass(&sol)?;
        }
        // A third pass checks that the lagged moment converges; where the weight's moment
        // outweighs the bending stiffness the passes do not (and nor would the steps).
        let change = rms_difference(&pass(&sol)?.deflection, &sol.deflection);
        if change.is_nan() || change > budget * rms(&sol.deflection) {
            return Err(Status::Beam { failure: BeamFailure::InitialShape { iterations: 3, change }, time: 0.0 });
        }
    }
    let shape = StripShape::new(profile, &beam, &sol);
    Ok((sol.deflection, shape))
}

/// How the dynamic beam chooses its steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Stepping {
    /// Under error control ([`super::step_control`]), with the hand-over to the quasi-static
    /// mode.
    #[default]
    Controlled,
    /// Fixed steps: each flow step divided into equal steps of at most 1/`n` of the first
    /// period at its start. With `n` = [`STEPS_PER_PERIOD`] these are the steps of the beam
    /// before its steps were controlled, kept as the reference the controlled steps are tested
    /// against.
    Fixed(f64),
}

/// The sign of the determinant of `initial`'s beam without its loads, which the stability
/// check compares against.
fn unloaded_sign(initial: &StripProfile, nodes: usize) -> i8 {
    let pieces =
        initial.pieces.iter().map(|p| crate::beam::ProfilePiece::unloaded(p.length, 0.0, p.rigidity, p.mass)).collect();
    let unloaded = NodalBeam::new(&StripProfile::new(pieces), nodes);
    fdm::solve(&unloaded, &SolveTerms::default()).map(|s| s.info.det_sign).unwrap_or(1)
}

/// The tracker at rest in the static shape of the initial state (nothing wet on the strip).
fn start<'a>(
    spec: &'a ValveSpec,
    strip: &'a StripModel,
    options: &CoupledOptions,
    stepping: Stepping,
) -> Result<Tracker<'a>, Status> {
    let initial = strip.profile(0.0, 0.0);
    let exact = StaticSolver::new(spec.beam_nodes).solve(&initial).map_err(|e| static_status(e, 0.0))?;
    let (w0, shape) = initial_state(&initial, spec.beam_nodes, &exact, spec.error_budget)?;
    let omega = modal::first_frequency(&strip.profile(strip.length, 0.0));
    let dry_period = modal::first_period(&initial);
    let tip = shape.pose_at(strip.length);
    let last_offset = facing_offset(tip.theta, strip.facing_thickness);
    let last = Sample {
        t: 0.0,
        z: tip.z,
        z_rate: 0.0,
        front_point: shape.pose_at(strip.front_arc(0.0)).z,
        q: Default::default(),
    };
    let mut pending: Vec<f64> = options.series_times.clone();
    pending.sort_by(f64::total_cmp);
    let mut tracker = Tracker {
        strip,
        nodes: spec.beam_nodes,
        gap: spec.gap,
        stepping,
        dry_step: dry_period / STEPS_PER_PERIOD,
        tolerance: LOCAL_ERROR_FRACTION * spec.error_budget,
        newmark: Newmark::at_rest(w0, 0.0, damping_per_mass(spec.damping_ratio, omega)),
        unloaded_sign: unloaded_sign(&initial, spec.beam_nodes),
        shape,
        control: StepControl::new(dry_period * SMALLEST_STEP_PER_PERIOD),
        handover: Handover::new(0.0),
        following: Vec::new(),
        budget: spec.error_budget,
        omega: (f64::NAN, 0.0),
        dt: dry_period / STEPS_PER_PERIOD,
        forcing: Forcing::default(),
        actuation_time: None,
        tip_travel_max: last.z - last_offset,
        midplane_travel_max: last.z,
        travel_max_at_actuation: (f64::NAN, f64::NAN),
        last,
        last_offset,
        pending: pending.into_iter().peekable(),
        recorded: Vec::new(),
        laminate: &spec.laminate,
        frame_pending: options.frame_times.clone().into_iter().peekable(),
        frame_at_actuation: options.frame_at_actuation,
        frames: Vec::new(),
        last_wetted: 0.0,
    };
    tracker.observe(last, last_offset, (last.z - last_offset >= spec.gap).then_some(0.0))?;
    Ok(tracker)
}

/// What a dynamic run adds to the coupled run: its accepted and rejected steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepCounts {
    /// Steps accepted.
    pub accepted: u64,
    /// Steps rejected by the error control.
    pub rejected: u64,
}

/// Run the full model of `spec` with a dynamic strip under step-size control.
pub fn run(spec: &ValveSpec, strip: &StripModel, options: &CoupledOptions) -> (CoupledRun, StepCounts) {
    run_with(spec, strip, options, Stepping::Controlled)
}

/// Run the full model of `spec` with a dynamic strip stepped as `stepping` says.
pub fn run_with(
    spec: &ValveSpec,
    strip: &StripModel,
    options: &CoupledOptions,
    stepping: Stepping,
) -> (CoupledRun, StepCounts) {
    let grid = coupled::flow_grid(spec);
    let mut tracker = match start(spec, strip, options, stepping) {
        Ok(t) => t,
        Err(status) => {
            let mut nothing = |_: &HsmacSolver| Ok::<Proceed, Status>(Proceed::Stop);
            let (flow, _) = run_flow(coupled::flow_inputs(spec, &grid, &[]), &mut nothing);
            return (CoupledRun::new(flow, status, BeamModel::FdmDynamic), StepCounts::default());
        }
    };
    let mut observer = |solver: &HsmacSolver| -> Result<Proceed, Status> {
        tracker.forcing.push((solver.time(), solver.front_position(), solver.front_flux()));
        tracker.catch_up(spec, None)?;
        let stop = options.stop_at_actuation && tracker.actuation_time.is_some();
        Ok(if stop { Proceed::Stop } else { Proceed::Continue })
    };
    let (flow, end) = run_flow(coupled::flow_inputs(spec, &grid, &options.field_times), &mut observer);
    let mut status = coupled::flow_status(end);
    let mut stopped = options.stop_at_actuation && tracker.actuation_time.is_some();
    if status.is_ok() && !stopped {
        match finish(spec, options, &mut tracker) {
            Ok(at_actuation) => stopped = at_actuation,
            Err(failure) => status = failure,
        }
    }
    let series = tracker.recorded.iter().map(|&(t, travel)| coupled::series_row(spec, &flow, t, travel)).collect();
    let counts = StepCounts { accepted: tracker.control.accepted, rejected: tracker.control.rejected };
    let run = CoupledRun {
        flow,
        status,
        beam_model: BeamModel::FdmDynamic,
        actuation_time: tracker.actuation_time,
        tip_travel_max: if stopped { tracker.travel_max_at_actuation.0 } else { tracker.tip_travel_max },
        midplane_travel_max: if stopped { tracker.travel_max_at_actuation.1 } else { tracker.midplane_travel_max },
        stopped_at_actuation: stopped,
        beam_solves: counts.accepted + counts.rejected,
        event_iterations: 0,
        series,
        frames: tracker.frames,
    };
    (run, counts)
}

/// After the flow's last state: the steps to it, then (unless the run stops at an actuation
/// found there, which it reports) the ring-down toward the static shape (after full wetting
/// or a pinned front) and the records of a strip at rest to `t_end`.
fn finish(spec: &ValveSpec, options: &CoupledOptions, tracker: &mut Tracker) -> Result<bool, Status> {
    let Some((t0, front, _)) = tracker.forcing.last() else { return Ok(false) };
    tracker.catch_up(spec, Some(t0))?;
    if options.stop_at_actuation && tracker.actuation_time.is_some() {
        return Ok(true);
    }
    let l = coupled::wetted(spec, front);
    let period = modal::first_period(&tracker.strip.profile(l, 0.0));
    let t_stop = spec.t_end.min(t0 + RING_DOWN_PERIODS * period);
    if t_stop > t0 {
        tracker.forcing.reset(&[(t0, front, 0.0), (t_stop, front, 0.0)]);
        tracker.catch_up(spec, Some(t_stop))?;
    }
    tracker.hold(spec.t_end);
    Ok(false)
}

/// The root-mean-square difference of two nodal fields.
fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len().max(1) as f64).sqrt()
}

/// The root-mean-square of a nodal field.
fn rms(a: &[f64]) -> f64 {
    (a.iter().map(|x| x * x).sum::<f64>() / a.len().max(1) as f64).sqrt()
}
