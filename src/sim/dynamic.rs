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

use crate::beam::dynamics::{damping_per_mass, Newmark};
use crate::beam::fdm::{self, BeamSolution, NodalBeam, SolveTerms, StripShape};
use crate::beam::kinematics::facing_offset;
use crate::beam::profile::StripProfile;
use crate::beam::statics::{StaticShape, StaticSolver};
use crate::beam::{modal, stability};
use crate::flow::hsmac::HsmacSolver;
use crate::flow::run::{run_flow, Proceed};

use super::arc_modal::Sample;
use super::coupled::{self, CoupledOptions, CoupledRun};
use super::forcing::Forcing;
use super::frames;
use super::reduced::{static_status, Travel};
use super::result::{BeamFailure, BeamModel, Status};
use super::spec::ValveSpec;
use super::step_control::{Handover, Mode, StepControl, Verdict};
use super::strip::StripModel;
use super::travel_events::{crossing, hermite, interior_peak};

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

/// A step tried from the current state to time `t`, not yet judged.
struct Trial {
    newmark: Newmark,
    solution: BeamSolution,
    profile: StripProfile,
    beam: NodalBeam,
    /// The estimated local error over the tolerance.
    error_ratio: f64,
}

/// The dynamic beam's state and the events and records seen so far.
struct Tracker<'a> {
    strip: &'a StripModel,
    nodes: usize,
    gap: f64,
    stepping: Stepping,
    /// Local error allowed per step, relative to the deflection.
    tolerance: f64,
    /// The base step of the dry strip (the shortest), s.
    dry_step: f64,
    newmark: Newmark,
    unloaded_sign: i8,
    shape: StripShape,
    control: StepControl,
    handover: Handover,
    /// `[solver] error_budget`.
    budget: f64,
    /// The first bending frequency, rad/s, and the wetted length it is for, m.
    omega: (f64, f64),
    /// The next step, s.
    dt: f64,
    /// Time and deflection of the last states taken in the quasi-static mode (oldest first,
    /// at most two), for its velocity.
    following: Vec<(f64, Vec<f64>)>,
    forcing: Forcing,
    actuation_time: Option<f64>,
    /// The largest travel of the tip's facing corner, m.
    tip_travel_max: f64,
    /// The largest travel of the tip's mid-plane, m.
    midplane_travel_max: f64,
    /// The largest travel up to the actuation, m: the facing corner's and the mid-plane's.
    travel_max_at_actuation: (f64, f64),
    /// The mid-plane tip's last sample, and its facing corner's lag behind it
    /// ([`crate::beam::kinematics::facing_offset`]).
    last: Sample,
    last_offset: f64,
    pending: std::iter::Peekable<std::vec::IntoIter<f64>>,
    recorded: Vec<(f64, Travel)>,
    laminate: &'a crate::materials::Laminate,
    frame_pending: std::iter::Peekable<std::vec::IntoIter<f64>>,
    frame_at_actuation: bool,
    frames: Vec<frames::StripFrame>,
    last_wetted: f64,
}

impl Tracker<'_> {
    /// The base step at wetted length `l` and strip flux `flux`: [`STEPS_PER_PERIOD`] per first
    /// period of the strip as it is.
    fn base_step(&self, l: f64, flux: f64) -> f64 {
        modal::first_period(&self.strip.profile(l, flux)) / STEPS_PER_PERIOD
    }

    /// One HHT-α step of `dt` to wetted length `l` and strip flux `flux`, from the current
    /// state, with its error estimate; the state is left as it was.
    fn attempt(&self, dt: f64, l: f64, flux: f64) -> Result<Trial, Status> {
        let t = self.last.t + dt;
        let profile = self.strip.profile(l, flux);
        let beam = NodalBeam::new(&profile, self.nodes);
        let loaded = self.strip.has_dead_loads();
        let step = |shape: &StripShape, deflection: &[f64]| {
            let terms = if loaded {
                let moment = lagged_moment(&profile, &beam, shape, deflection);
                SolveTerms { external_moment: Some(moment), ..SolveTerms::default() }
            } else {
                SolveTerms::default()
            };
            let mut newmark = self.newmark.clone();
            newmark.dt = dt;
            let solution = match self.handover.mode {
                Mode::Dynamic => newmark.step(&beam, &terms),
                Mode::QuasiStatic => newmark.quasi_static_step(&beam, &terms, &self.newmark.velocity),
            }
            .map_err(|e| singular(e.row, t))?;
            Ok::<_, Status>((newmark, solution))
        };
        let (mut newmark, mut solution) = step(&self.shape, &self.newmark.deflection)?;
        if loaded && dt > self.dry_step && self.stepping == Stepping::Controlled {
            let own = StripShape::new(&profile, &beam, &solution);
            (newmark, solution) = step(&own, &newmark.deflection)?;
        }
        let error_ratio = self.error_ratio(&newmark);
        Ok(Trial { newmark, solution, profile, beam, error_ratio })
    }

    /// The estimated local error of the step to `newmark` over the tolerance.
    fn error_ratio(&self, newmark: &Newmark) -> f64 {
        if matches!(self.stepping, Stepping::Fixed(_)) {
            return 0.0;
        }
        newmark.local_error(&self.newmark.acceleration) / (self.tolerance * newmark.rms_deflection().max(self.gap))
    }

    /// Keep `trial`, a step to time `t` with wetted length `l`: check its stability, then
    /// record its events, series rows and frames.
    fn accept(&mut self, trial: Trial, t: f64, l: f64) -> Result<f64, Status> {
        let Trial { mut newmark, solution, profile, beam, .. } = trial;
        let following = if self.handover.mode == Mode::QuasiStatic {
            let (velocity, acceleration) = self.following_rates(t, &newmark.deflection);
            newmark.follow(velocity, &beam.mass);
            Some(acceleration)
        } else {
            self.following.clear();
            None
        };
        stability::check(&beam, &solution.info, self.unloaded_sign).map_err(|b| Status::Unstable {
            load: b.load,
            critical: b.critical,
            time: t,
        })?;
        let shape = StripShape::new(&profile, &beam, &solution);
        let acceleration = following.as_deref().unwrap_or(&newmark.acceleration);
        let front = self.strip.front_arc(l);
        let ([tip, at_front], [z_rate, z_acceleration]) =
            shape.tip_rates(beam.spacing, front, [&newmark.velocity, acceleration]);
        let next = Sample { t, z: tip.z, z_rate, front_point: at_front.z, q: Default::default() };
        let offset = facing_offset(tip.theta, self.strip.facing_thickness);
        let (pc, nc) = corners((&self.last, self.last_offset), (&next, offset));
        let crossed = if self.actuation_time.is_none() { crossing(&pc, &nc, self.gap) } else { None };
        self.record_frames(&next, l, &profile, &shape, crossed);
        self.observe(next, offset, crossed)?;
        self.shape = shape;
        self.newmark = newmark;
        self.last_wetted = l;
        Ok(z_acceleration)
    }

    /// The quasi-static velocity and acceleration at time `t` of the deflection `w`: the
    /// derivatives of the parabola through it and the last two quasi-static states, or the
    /// difference quotient with the last state (and no acceleration) while there are fewer (the
    /// vibration left at the hand-over is below the threshold, but its velocity need not be).
    fn following_rates(&mut self, t: f64, w: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let rates = match self.following.as_slice() {
            [.., (t1, w1), (t2, w2)] => {
                let (h1, h2) = (t2 - t1, t - t2);
                let (d1, d2, d3) = (h1 * (h1 + h2), h1 * h2, h2 * (h1 + h2));
                let points = || w1.iter().zip(w2).zip(w).map(|((a, b), c)| (a, b, c));
                let velocity = points().map(|(a, b, c)| h2 / d1 * a - (h1 + h2) / d2 * b + (h1 + 2.0 * h2) / d3 * c);
                let acceleration = points().map(|(a, b, c)| 2.0 * (a / d1 - b / d2 + c / d3));
                (velocity.collect(), acceleration.collect())
            }
            _ => {
                let (t0, w0) = (self.last.t, &self.newmark.deflection);
                (w.iter().zip(w0).map(|(a, b)| (a - b) / (t - t0)).collect(), vec![0.0; w.len()])
            }
        };
        if self.following.len() == 2 {
            self.following.remove(0);
        }
        self.following.push((t, w.to_vec()));
        rates
    }

    /// Step the beam toward the flow's newest state, and to `end` exactly when given (the flow
    /// has stopped there).
    fn catch_up(&mut self, spec: &ValveSpec, end: Option<f64>) -> Result<(), Status> {
        let horizon = end.unwrap_or(self.forcing.latest());
        while self.last.t < horizon {
            let t0 = self.last.t;
            let target = match self.stepping {
                Stepping::Fixed(_) => Some((self.fixed_target(spec), false)),
                Stepping::Controlled => self.controlled_target(spec, horizon, end.is_some()),
            };
            let Some((t, corner)) = target else { return Ok(()) };
            self.check_budget(t0)?;
            let (front, flux) = self.forcing.at(t);
            let l = coupled::wetted(spec, front);
            let trial = self.attempt(t - t0, l, flux)?;
            let verdict = match self.handover.mode {
                Mode::Dynamic => self.control.judge(t - t0, trial.error_ratio),
                Mode::QuasiStatic => {
                    self.control.keep();
                    Verdict::Accept { next: f64::INFINITY }
                }
            };
            match verdict {
                Verdict::Reject { retry } => self.dt = retry,
                Verdict::Accept { next } => {
                    let (l0, shortened) = (self.last_wetted, t - t0 < self.dt);
                    let z_acceleration = self.accept(trial, t, l)?;
                    self.dt = if corner {
                        self.control.forget();
                        self.handover.restart(t);
                        next.min(self.base_step(l, flux))
                    } else {
                        self.next_step(spec, (next, shortened), (t - t0, l0), (l, flux), z_acceleration)
                    };
                    self.forcing.trim(t);
                }
            }
        }
        Ok(())
    }

    /// The end of the next controlled step, and whether it ends at a corner of the forcing;
    /// `None` while the flow has not reached half a step past it (unless `to_horizon`: the flow
    /// has stopped at `horizon`). Near the horizon the rest is taken in one step or two equal
    /// ones, and a corner within 1 % of a step is stepped over, so no step is tiny (an HHT-α
    /// step of a vanishing length divides rounding errors by its square).
    fn controlled_target(&self, spec: &ValveSpec, horizon: f64, to_horizon: bool) -> Option<(f64, bool)> {
        let (t0, dt) = (self.last.t, self.dt);
        let left = horizon - t0;
        let t = if !to_horizon {
            if left < 1.5 * dt {
                return None;
            }
            t0 + dt
        } else if left <= dt {
            horizon
        } else if left < 2.0 * dt {
            t0 + left / 2.0
        } else {
            t0 + dt
        };
        match self.forcing.regime_change(spec, t0 + 0.01 * dt, t) {
            Some(corner) => Some((corner, true)),
            None => Some((t, false)),
        }
    }

    /// The end of the next fixed step: the flow step (or the ring-down) the beam's time lies
    /// in, divided evenly into steps of at most the base step at that flow step's start.
    fn fixed_target(&self, spec: &ValveSpec) -> f64 {
        let t0 = self.last.t;
        let (start, end) = self.forcing.interval(t0);
        let (front, flux) = self.forcing.at(start);
        let per_period = if let Stepping::Fixed(n) = self.stepping { n } else { STEPS_PER_PERIOD };
        let base = modal::first_period(&self.strip.profile(coupled::wetted(spec, front), flux)) / per_period;
        let steps = ((end - start) / base).ceil().max(1.0);
        let k = ((t0 - start) / (end - start) * steps).round() + 1.0;
        if k >= steps {
            end
        } else {
            start + k / steps * (end - start)
        }
    }

    /// The next step after a step of `taken` that began at wetted length `l0` and ended at
    /// `(l, flux)` with the tip's acceleration `z_acceleration`, given the step the error control
    /// allows (`allowed`, and whether the step taken was `shortened` from the one proposed):
    /// the mode decides (the hand-over, docs/model.md), from the vibration's amplitude estimated
    /// by mode acceleration, `|z̈| / ω₁²`.
    fn next_step(
        &mut self,
        spec: &ValveSpec,
        (allowed, shortened): (f64, bool),
        (taken, l0): (f64, f64),
        (l, flux): (f64, f64),
        z_acceleration: f64,
    ) -> f64 {
        if matches!(self.stepping, Stepping::Fixed(_)) {
            return allowed;
        }
        let omega = self.frequency(l, flux);
        let share = if self.actuation_time.is_none() { HANDOVER_SHARE_PENDING } else { HANDOVER_SHARE };
        let threshold = share * self.budget * self.last.z.abs().max(self.gap);
        let amplitude = z_acceleration.abs() / (omega * omega);
        let period = 2.0 * std::f64::consts::PI / omega;
        let switched = self.handover.observe(self.last.t, amplitude / threshold, period);
        match (self.handover.mode, switched) {
            (Mode::Dynamic, true) => {
                self.control.forget();
                allowed.min(period / STEPS_PER_PERIOD)
            }
            (Mode::Dynamic, false) if shortened => allowed.max(self.dt),
            (Mode::Dynamic, false) => allowed,
            (Mode::QuasiStatic, _) => {
                let rate = (l - l0) / taken;
                let by_forcing =
                    if rate > 0.0 { QUASI_STATIC_RESOLVE * spec.strip_length / rate } else { f64::INFINITY };
                (2.0 * taken).max(self.dt).min(by_forcing)
            }
        }
    }

    /// The first bending frequency at wetted length `l` and flux `flux`, rad/s, re-evaluated
    /// when the wetted length has moved by [`QUASI_STATIC_RESOLVE`] of the strip.
    fn frequency(&mut self, l: f64, flux: f64) -> f64 {
        let (omega, at) = self.omega;
        if omega.is_nan() || (l - at).abs() > QUASI_STATIC_RESOLVE * self.strip.length {
            self.omega = (modal::first_frequency(&self.strip.profile(l, flux)), l);
        }
        self.omega.0
    }

    fn check_budget(&self, t: f64) -> Result<(), Status> {
        let steps = self.control.accepted + self.control.rejected;
        if steps >= MAX_STEPS {
            return Err(Status::Beam { failure: BeamFailure::StepBudget { steps }, time: t });
        }
        Ok(())
    }
}

impl Tracker<'_> {
    /// Frames at the requested times in `(t₀, t]` (and at the crossing of the gap `crossed`,
    /// when asked): the new shape's stations, each moved to its linear interpolation with the
    /// old shape at the same arc length, by the fraction that puts the tip where the step's
    /// Hermite interpolant of its travel has it (so the frames, the series and the actuation
    /// agree).
    fn record_frames(
        &mut self,
        next: &Sample,
        l: f64,
        profile: &StripProfile,
        shape: &StripShape,
        crossed: Option<f64>,
    ) {
        let (t0, t) = (self.last.t, next.t);
        let mut times = Vec::new();
        while let Some(tau) = self.frame_pending.next_if(|&tau| tau <= t) {
            times.push(tau);
        }
        if self.frame_at_actuation {
            times.extend(crossed);
        }
        times.sort_by(f64::total_cmp);
        for tau in times {
            let x = if t > t0 { ((tau - t0) / (t - t0)).clamp(0.0, 1.0) } else { 1.0 };
            let rise = next.z - self.last.z;
            let r =
                if rise.abs() > 1e-15 * next.z.abs() { (hermite(&self.last, next, x) - self.last.z) / rise } else { x };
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

    /// Events and records between the last step and `next` (the mid-plane tip's travel on the
    /// step's Hermite interpolant, its facing corner's that less its lag `offset` interpolated
    /// linearly, the front point's linear in time); `crossed` is the step's first crossing of
    /// the gap by the facing corner, if it has one and none came before.
    fn observe(&mut self, next: Sample, offset: f64, crossed: Option<f64>) -> Result<(), Status> {
        let p = self.last;
        let (pc, nc) = corners((&p, self.last_offset), (&next, offset));
        let peak = interior_peak(&p, &next).map(|x| hermite(&p, &next, x));
        let length = self.strip.length;
        if let Some(travel) = peak.filter(|z| z.is_nan() || z.abs() > length) {
            // A clamped inextensible strip's tip is never farther than its length from the
            // clamp: the tip's rate no longer belongs to its travel.
            return Err(Status::Beam { failure: BeamFailure::Diverged { travel, length }, time: next.t });
        }
        let h = next.t - p.t;
        let at = |tau: f64| if h > 0.0 { ((tau - p.t) / h).clamp(0.0, 1.0) } else { 1.0 };
        if let (None, Some(t_act)) = (self.actuation_time, crossed) {
            self.actuation_time = crossed;
            // Before its first crossing the corner is below the gap: up to it, the gap is the
            // largest; the mid-plane's largest is its own up to then.
            let midplane = hermite(&p, &next, at(t_act));
            self.travel_max_at_actuation =
                (self.tip_travel_max.max(self.gap), self.midplane_travel_max.max(midplane).max(p.z));
        }
        let corner_peak = interior_peak(&pc, &nc).map(|x| hermite(&pc, &nc, x));
        self.tip_travel_max = self.tip_travel_max.max(nc.z).max(corner_peak.unwrap_or(f64::NEG_INFINITY));
        self.midplane_travel_max = self.midplane_travel_max.max(next.z).max(peak.unwrap_or(f64::NEG_INFINITY));
        while let Some(tau) = self.pending.next_if(|&tau| tau <= next.t) {
            let x = at(tau);
            let row = Travel {
                tip: hermite(&pc, &nc, x),
                front_point: p.front_point + x * (next.front_point - p.front_point),
                midplane: hermite(&p, &next, x),
            };
            self.recorded.push((tau, row));
        }
        self.last = next;
        self.last_offset = offset;
        Ok(())
    }

    /// After the ring-down the strip is at rest in its last shape: the records asked for up to
    /// `t_end` take it.
    fn hold(&mut self, t_end: f64) {
        let last = self.last;
        let travel = Travel { tip: last.z - self.last_offset, front_point: last.front_point, midplane: last.z };
        let t = last.t;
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

/// The facing corner's samples over the step from `p` to `n`, given each end's lag behind the
/// mid-plane: the values less their lags, the rates less the lag's mean rate over the step, so
/// that the corner's cubic Hermite interpolant is the mid-plane's less the lag interpolated
/// linearly (its error, `Δt²/8` of the lag's second derivative, is far below the travel's).
fn corners((p, p_offset): (&Sample, f64), (n, n_offset): (&Sample, f64)) -> (Sample, Sample) {
    let h = n.t - p.t;
    let slope = if h > 0.0 { (n_offset - p_offset) / h } else { 0.0 };
    let corner = |s: &Sample, offset: f64| Sample { z: s.z - offset, z_rate: s.z_rate - slope, ..*s };
    (corner(p, p_offset), corner(n, n_offset))
}

/// The root-mean-square difference of two nodal fields.
fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len().max(1) as f64).sqrt()
}

/// The root-mean-square of a nodal field.
fn rms(a: &[f64]) -> f64 {
    (a.iter().map(|x| x * x).sum::<f64>() / a.len().max(1) as f64).sqrt()
}
