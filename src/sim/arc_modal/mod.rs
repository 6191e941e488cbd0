//! The reduced dynamic strip (`beam_model = "arc-modal"`): the exact quasi-static strip of the
//! reduced model (the arcs, or the elastica under dead loads) plus the dynamic deviation of the
//! geometrically exact Ritz strip of [`crate::beam::ritz`] driven by the exact Lucas–Washburn
//! front: `z = z_qs(l) + z_R(q) − z_R(q_s(l))`, `q_s` the Ritz strip's own static state. This
//! is the mode-acceleration method with the Ritz basis in place of modes (docs/model.md, "The
//! reduced dynamic strip").
//!
//! Each step integrates the linear part `M q̈ + c M q̇ + K q` (mass, mass-proportional damping,
//! elastic stiffness, frozen at the step's start) exactly in its modes, with the rest of the
//! equations (the stress-free curvature's load, the weight, the geometric and the front's
//! terms) as a load linear over the step (a predictor and two correctors). So the step follows
//! the load, not the strip's highest mode, which rings undamped under mass-proportional damping
//! and would hold an ordinary integrator to its period. The step is under error control: the
//! tip's response to the load's curvature left out by the linear interpolation stays below
//! [`LOCAL_TOLERANCE`] times the strip length; it is at most 1/24 of the wet period, so that
//! the events, from the cubic Hermite interpolant of the tip's travel and rate over each step,
//! are resolved.
//!
//! The cost follows the transient, not `t_end`. Once the strip follows its forcing
//! quasi-statically (its travel and velocity within a fiftieth of the budget of the arcs', and
//! the lag estimate of [`super::choice::dynamics_error`] below it too) the run hands over to
//! the quasi-static arcs; it hands back to the dynamics shortly before the front reaches the
//! end of the strip when the stop of the forcing would ring the strip by more than that, and
//! stops once the first overshoot after the stop is past (the later, damped ones are lower).

mod model;
mod quasi_static;
mod window;

use model::*;
use quasi_static::*;
use window::*;

use crate::beam::ritz::{Coordinates, Evaluation, FrontMotion, RitzSection, RitzStrip};
use crate::beam::statics::StaticSolver;
use crate::beam::{dynamics, modal};
use crate::flow::WashburnPath;

use super::linear_step::Instant;
use super::result::Status;
use super::spec::{FeedSide, ValveSpec};
use super::strip::{SectionState, StripModel};
use super::travel_events::Events;

/// Local error of the tip's travel per step, relative to the strip length.
pub const LOCAL_TOLERANCE: f64 = 1e-8;
/// Modes whose error the step control bounds (the lowest; the higher ones carry a tip travel
/// smaller by `n⁻³` and follow their load exactly in the frozen linear part).
pub const CONTROLLED_MODES: usize = 2;
/// Evaluations of the load over a step: a predictor and its correctors.
pub const CORRECTIONS: usize = 3;
/// Step budget.
pub const MAX_STEPS: u64 = 400_000;
/// Local error of the tip's travel per step of the linearised strip, relative to the strip
/// length (its estimate is the cubic term of the load, one order above the method's error).
/// At 1e-8 the answer followed the step sequence by up to 2.2e-3 on the strips table
/// (`tools/reference/dynamic_strips.json`, five cases over the budget without a warning): the
/// higher modes keep their ringing on a step short against their period and drop it on a long
/// one, and the estimate leaves that out (docs/model.md, "Linearised about the static state").
/// At 1e-9 both reference tables hold (worst unwarned 8.6e-4).
pub const LINEAR_TOLERANCE: f64 = 1e-9;
/// Fraction of the budget above which the linearisation's error estimate sends the run to the
/// exact Ritz strip.
pub const LINEARISATION_LIMIT: f64 = 0.25;
/// Steps a wet period at most on the linearised strip (each reports three states).
pub const LINEAR_STEPS_PER_PERIOD: f64 = 12.0;
/// Fraction of the error budget within which the strip counts as quasi-static.
pub const HANDOVER_FRACTION: f64 = 0.02;

/// The front's motion along the strip.
#[derive(Debug, Clone)]
struct Front {
    path: WashburnPath,
    strip_start: f64,
    length: f64,
    pore_area: f64,
}

impl Front {
    fn new(spec: &ValveSpec) -> Front {
        let lam = &spec.laminate;
        Front {
            path: super::head::front(spec, &StripModel::new(spec), &StaticSolver::new(spec.beam_nodes)),
            strip_start: spec.path.strip_start(),
            length: spec.strip_length,
            pore_area: lam.paper.porosity * lam.width * lam.paper.thickness,
        }
    }

    fn wetted(&self, t: f64) -> f64 {
        (self.path.position_at(t) - self.strip_start).clamp(0.0, self.length)
    }

    /// Front speed at path position `s`, m/s.
    fn speed(&self, s: f64) -> f64 {
        let v = self.path.flux_at_front(s) / self.pore_area;
        if v.is_finite() {
            v
        } else {
            0.0
        }
    }

    fn motion(&self, t: f64) -> FrontMotion {
        let wetted = self.wetted(t);
        let s = self.strip_start + wetted;
        if wetted >= self.length || s >= self.path.reach() || t <= 0.0 {
            return FrontMotion::at_rest(wetted);
        }
        let rate = self.speed(s);
        let h = 1e-5 * wetted.max(1e-9 * self.length);
        let slope = if wetted > h {
            (self.speed(s + h) - self.speed(s - h)) / (2.0 * h)
        } else {
            (self.speed(s + h) - rate) / h
        };
        FrontMotion { wetted, rate, acceleration: slope * rate }
    }

    fn start_time(&self) -> f64 {
        if self.path.reach() <= self.strip_start && self.strip_start > 0.0 {
            return f64::INFINITY;
        }
        self.path.time_at(self.strip_start)
    }

    fn full_time(&self) -> f64 {
        if self.path.reach() < self.strip_start + self.length {
            return f64::INFINITY;
        }
        self.path.time_at(self.strip_start + self.length)
    }
}

fn section(s: &SectionState) -> RitzSection {
    RitzSection { rigidity: s.section.bending_rigidity, eigencurvature: s.section.eigencurvature, mass: s.mass }
}

/// The Ritz strip of `spec`, with the mass-proportional damping of the dynamic beam.
pub fn ritz_strip(spec: &ValveSpec) -> RitzStrip {
    let strip = StripModel::new(spec);
    let omega = modal::first_frequency(&strip.profile(strip.length, 0.0));
    let o = spec.orientation();
    RitzStrip::new(
        spec.strip_length,
        spec.feed_side == FeedSide::Clamp,
        (section(&strip.wet), section(&strip.dry)),
        [o.along, o.across],
        [spec.axial_tension, 0.0],
        dynamics::damping_per_mass(spec.damping_ratio, omega),
    )
}

/// The state at the end of a step.
#[derive(Debug, Clone)]
struct State {
    t: f64,
    q: Coordinates,
    v: Coordinates,
    rest: Coordinates,
    /// The time and the non-linear load `G` of the step before, for the error estimate.
    previous: Option<(f64, Coordinates)>,
}

/// One accepted step's end, for events and records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Tip travel, m.
    pub z: f64,
    /// Tip travel rate, m/s.
    pub z_rate: f64,
    /// Travel of the point at the front, m.
    pub front_point: f64,
    /// The Ritz strip's coordinates.
    pub q: Coordinates,
}

/// What the reduced dynamic strip found.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcModalRun {
    /// How it ended.
    pub status: Status,
    /// First time the tip reaches the gap, s.
    pub actuation_time: Option<f64>,
    /// Largest tip travel, m, overshoot included.
    pub tip_travel_max: f64,
    /// Time of the largest tip travel, s.
    pub max_time: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Evaluations of the Ritz strip.
    pub evaluations: u64,
    /// Dynamic windows `(start, end)`, s: outside them the strip is quasi-static.
    pub windows: Vec<(f64, f64)>,
    /// The accepted steps' ends, in time order (every dynamic window).
    pub samples: Vec<Sample>,
    /// The tip's rotation at each sample, rad: the arcs' `κ_w l + κ_d (L − l)` plus the Ritz
    /// strip's deviation from its static state.
    pub rotations: Vec<f64>,
    /// Whether the steps were those of the linearised strip (else the exact Ritz strip's).
    pub linearised: bool,
    /// The linearisation's error estimate: the largest product of the tip's deviation from
    /// the static state and its rotation's, over the travel or the gap (relative).
    pub linearisation_error: f64,
}

/// The strip at one instant of a step: the exact Ritz strip's evaluation, or the linearised
/// strip's coefficients.
/// (Both variants live on the stack for a step or two; boxing them would allocate each step.)
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
enum Current {
    Exact(Evaluation),
    Linear(Instant),
}

/// The exact quasi-static travel of the tip and of the front point at a wetted length.
pub type QuasiStatic<'a> = &'a mut dyn FnMut(f64) -> Option<(f64, f64)>;

/// Settings of one dynamic run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Gap, m.
    pub gap: f64,
    /// End of simulated time, s.
    pub t_end: f64,
    /// Relative error budget.
    pub budget: f64,
    /// Damping ratio (for the lag estimate).
    pub damping_ratio: f64,
    /// Stop at actuation.
    pub stop_at_actuation: bool,
    /// Step the linearised strip (else the exact Ritz strip).
    pub linearised: bool,
}

/// The period of the strip's first mode, wet (the slowest) and dry (the fastest), s.
fn periods(spec: &ValveSpec) -> (f64, f64) {
    let strip = StripModel::new(spec);
    (modal::first_period(&strip.profile(strip.length, 0.0)), modal::first_period(&strip.profile(0.0, 0.0)))
}

/// Run the reduced dynamic strip of `spec`, with `qs` the exact quasi-static travel of the tip
/// and of the front point at a wetted length.
///
/// It steps only where an event needs the dynamics ([`super::settling`]): from the wetting's
/// start while the start transient can still reach the gap or the largest travel, and over
/// the stop of the forcing where its ringing is over half the budget. Elsewhere the events are
/// the quasi-static strip's, `c/ω₁²` late.
///
/// With `settings.linearised` it steps the linearised strip ([`super::modal_table`]) and
/// falls back to the exact Ritz strip where the linearisation's error estimate (the tip's
/// deviation times its rotation's and the rotation itself, relative to the travel or the gap: the
/// size of the inertia's and the travel's second-order terms) is over
/// [`LINEARISATION_LIMIT`] of the budget.
pub fn run(spec: &ValveSpec, settings: Settings, qs: QuasiStatic) -> ArcModalRun {
    let out = run_with(spec, settings, &mut *qs);
    if out.linearised && out.linearisation_error > LINEARISATION_LIMIT * settings.budget {
        let mut exact = run_with(spec, Settings { linearised: false, ..settings }, qs);
        exact.linearisation_error = out.linearisation_error;
        return exact;
    }
    out
}

/// The model of `spec` for one run, before any look-up.
fn new_model<'a>(spec: &ValveSpec, settings: Settings, qs: QuasiStatic<'a>) -> Model<'a> {
    let strip = ritz_strip(spec);
    let (slow, fast) = periods(spec);
    let rigidity = strip.wet.rigidity.max(strip.dry.rigidity);
    let per_radian = Coordinates::from_fn(|k, _| (k + 1) as f64 * rigidity / spec.strip_length);
    Model {
        front: Front::new(spec),
        qs,
        per_radian,
        tolerance: LOCAL_TOLERANCE * spec.strip_length,
        evaluations: 0,
        guess: Coordinates::zeros(),
        slow,
        fast,
        strip,
        profiles: StripModel::new(spec),
        table: None,
        linear: settings.linearised,
        gap: settings.gap,
        linear_error: 0.0,
        modes: None,
    }
}

/// A run that has found nothing yet.
fn empty_run() -> ArcModalRun {
    ArcModalRun {
        status: Status::Ok,
        actuation_time: None,
        tip_travel_max: f64::NEG_INFINITY,
        max_time: 0.0,
        steps: 0,
        rejected: 0,
        evaluations: 0,
        windows: Vec::new(),
        samples: Vec::new(),
        rotations: Vec::new(),
        linearised: false,
        linearisation_error: 0.0,
    }
}

fn run_with(spec: &ValveSpec, settings: Settings, qs: QuasiStatic) -> ArcModalRun {
    let mut model = new_model(spec, settings, qs);
    let mut out = empty_run();
    let Some((dry, _, _)) = model.quasi_static(0.0) else { return failed(out, 0.0, &model) };
    let mut events = Events { actuation: None, max: dry, max_time: 0.0, peaks_after_stop: 0 };
    if settings.gap <= dry {
        events.actuation = Some(0.0);
    }
    let start = model.front.start_time();
    let full = model.front.full_time();
    let window = Window { start, stop: if full <= settings.t_end { full } else { f64::INFINITY } };
    let plan = Plan::new(&mut model, &window, settings);
    if let Some(plan) = plan.filter(|_| start < settings.t_end) {
        if let Some(resume) = stretches(&mut model, &mut out, &mut events, &window, &plan, settings) {
            let stop = Window { start: resume, ..window };
            let lag = model.lag_at(model.strip.length);
            if let Some((state, e)) = model.following(resume, lag) {
                integrate(&mut model, &mut out, &mut events, (state, e), &stop, &plan, settings);
            } else {
                failed_window(&mut out, resume, resume);
            }
        }
    }
    out.actuation_time = events.actuation;
    out.tip_travel_max = events.max;
    out.max_time = events.max_time;
    out.evaluations = model.evaluations + model.table.as_ref().map_or(0, |t| t.evaluations() as u64);
    out.linearised = model.table.is_some();
    out.linearisation_error = model.linear_error;
    out
}

/// The start window (stepped where the transient can make an event) and the quasi-static
/// stretch after it, with the stop's closed-form ringing where it is small; the time from
/// which the stop must be stepped, if it must.
fn stretches(
    model: &mut Model,
    out: &mut ArcModalRun,
    events: &mut Events,
    window: &Window,
    plan: &Plan,
    settings: Settings,
) -> Option<f64> {
    let mut from = window.start;
    if !plan.clear(model, events, from) {
        let Some((state, e)) = model.following(from, 0.0) else {
            failed_window(out, from, from);
            return None;
        };
        from = integrate(model, out, events, (state, e), window, plan, settings)?;
    }
    let (stepped, ring) = match plan.stop {
        Stop::Stepped => (Some((window.stop - model.slow).max(from)), None),
        Stop::Closed(peak, at) => (None, Some((peak, at))),
        Stop::Quiet => (None, None),
    };
    quasi_static_events(model, events, (from, stepped.unwrap_or(settings.t_end)), settings.gap);
    if let Some((peak, at)) = ring.filter(|_| !(settings.stop_at_actuation && events.actuation.is_some())) {
        let z = model.quasi_static(window.stop * (1.0 - 1e-12)).map_or(f64::NEG_INFINITY, |q| q.0);
        if z + peak > events.max {
            (events.max, events.max_time) = (z + peak, window.stop + at);
        }
    }
    stepped.filter(|_| !(settings.stop_at_actuation && events.actuation.is_some()))
}
