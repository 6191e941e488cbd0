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

use crate::beam::ritz::{Coordinates, DofMatrix, Evaluation, FrontMotion, RitzSection, RitzStrip, DOF};
use crate::beam::statics::StaticSolver;
use crate::beam::{dynamics, modal};
use crate::flow::WashburnPath;

use super::choice;
use super::linear_step::{self, Damping, Instant, POINTS};
use super::modal_step::Modes;
use super::modal_table::Table;
use super::result::{BeamFailure, Status};
use super::settling;
use super::spec::{FeedSide, ValveSpec};
use super::strip::{SectionState, StripModel};
use super::travel_events::{hermite, Events};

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
pub const LINEAR_TOLERANCE: f64 = 1e-8;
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

/// The model over one spec.
struct Model<'a> {
    strip: RitzStrip,
    front: Front,
    qs: QuasiStatic<'a>,
    /// Coordinate per radian of tip rotation: the scale of each unknown.
    per_radian: Coordinates,
    tolerance: f64,
    evaluations: u64,
    guess: Coordinates,
    /// The first period of the wet strip (the slowest) and of the dry one, s.
    slow: f64,
    fast: f64,
    /// The strip's profiles, for the wet strip's first frequency.
    profiles: StripModel,
    /// The linearised strip's table, once built (`None`: the exact path).
    table: Option<Table>,
    /// Whether to use the linearised strip.
    linear: bool,
    gap: f64,
    /// The linearisation's error estimate so far (relative).
    linear_error: f64,
    /// The modes at the start of the last linear step tried, and that start's time and front
    /// (a rejected step is retried from the same start).
    modes: Option<([f64; 3], Modes)>,
}

impl Model<'_> {
    /// The quasi-static tip travel at wetted length `l` (−∞ where it has none).
    fn travel(&mut self, l: f64) -> f64 {
        (self.qs)(l).map_or(f64::NEG_INFINITY, |t| t.0)
    }

    /// The quasi-steady lag of the tip behind the quasi-static strip at wetted length `l`, s:
    /// following a static state that moves at `q̇ₛ`, the linear part `M q̈ + c M q̇ + K q`
    /// settles at `q − qₛ = −c K⁻¹ M q̇ₛ`; the tip's share of it over its rate.
    fn lag_at(&mut self, l: f64) -> f64 {
        let length = self.strip.length;
        let h = 1e-6 * l.max(1e-6 * length);
        let (a, b) = ((l + h).min(length), (l - h).max(0.0));
        let (Some(q), Some(qa), Some(qb)) = (self.static_at(l), self.static_at(a), self.static_at(b)) else {
            return 0.0;
        };
        let dq = (qa - qb) / (a - b);
        let e = self.evaluate(FrontMotion::at_rest(l), &q, &Coordinates::zeros());
        let rate = e.tip_sensitivity.dot(&dq);
        match e.stiffness.lu().solve(&(e.mass * dq)) {
            Some(x) if rate.abs() > 0.0 => self.strip.damping * e.tip_sensitivity.dot(&x) / rate,
            _ => 0.0,
        }
    }

    fn evaluate(&mut self, front: FrontMotion, q: &Coordinates, v: &Coordinates) -> Evaluation {
        self.evaluations += 1;
        self.strip.evaluate(front, q, v)
    }

    /// One step of `dt` from `s` (whose evaluation is `e0`): the linear part `M₀ q̈ + c M₀ q̇ +
    /// K₀ q` frozen at the step's start and integrated exactly in its modes, the rest `G` (the
    /// stress-free curvature's load, the weight, the geometric and the front's terms) linear
    /// over the step, from its value at the start and at the end (a predictor and two
    /// correctors). Returns the new state, its evaluation, and the error estimate on the tip:
    /// the response to the curvature of `G` left out by the linear interpolation.
    fn step(&mut self, s: &State, e0: &Evaluation, dt: f64) -> Option<(State, Evaluation, f64)> {
        let c = self.strip.damping;
        let t = s.t + dt;
        let front = self.front.motion(t);
        let modes = Modes::new(&e0.mass, &e0.stiffness)?;
        let g0 = s.rest - e0.stiffness * s.q - e0.mass * s.v * c;
        let (eta, rate) = (modes.to_modal(&e0.mass, &s.q), modes.to_modal(&e0.mass, &s.v));
        let mut g1 = g0;
        let mut result = None;
        for _ in 0..CORRECTIONS {
            let (q, v, a) = modes.advance(c, (&eta, &rate), (&g0, &g1), dt);
            let e = self.evaluate(front, &q, &v);
            let next = e.rest - e0.stiffness * q - e0.mass * v * c + (e.mass - e0.mass) * a;
            if !next.iter().all(|x| x.is_finite()) {
                return None;
            }
            g1 = next;
            result = Some((q, v, a, e));
        }
        let (q, v, _, e) = result?;
        let curvature = match s.previous {
            Some((tp, gp)) if s.t > tp => ((g1 - g0) / dt - (g0 - gp) / (s.t - tp)) * (2.0 / (dt + s.t - tp)),
            _ => (g1 - g0) * (2.0 / (dt * dt)),
        };
        let error = modes.tip_error(&e0.tip_sensitivity, &curvature, dt);
        let state = State { t, q, v, rest: e.rest, previous: Some((s.t, g0)) };
        Some((state, e, error))
    }

    /// The Ritz strip's static coordinates at wetted length `l` (Newton from the last ones
    /// under loads; a linear solve without).
    fn static_at(&mut self, l: f64) -> Option<Coordinates> {
        let linear = self.strip.unloaded_static(l);
        if !self.strip.is_loaded() {
            return Some(linear);
        }
        let front = FrontMotion::at_rest(l);
        let zero = Coordinates::zeros();
        let mut q = if self.guess.iter().all(|x| *x == 0.0) { linear } else { self.guess };
        for _ in 0..40 {
            let r = self.evaluate(front, &q, &zero).rest;
            let mut jac = DofMatrix::zeros();
            for k in 0..DOF {
                let h = 1e-7 * self.per_radian[k];
                let mut b = q;
                b[k] += h;
                jac.set_column(k, &((self.evaluate(front, &b, &zero).rest - r) / h));
            }
            let lu = DofMatrix::from_fn(|i, j| jac[(i, j)] * self.per_radian[i] * self.per_radian[j]).lu();
            let delta = lu.solve(&r.component_mul(&self.per_radian))?.component_mul(&self.per_radian);
            q -= delta;
            if delta.component_div(&self.per_radian).amax() < 1e-14 {
                self.guess = q;
                return Some(q);
            }
        }
        None
    }

    /// The Ritz strip's static coordinates at `t` and their rate.
    fn static_motion(&mut self, t: f64) -> Option<(Coordinates, Coordinates)> {
        let l = self.front.wetted(t);
        let q = self.static_at(l)?;
        let rate = self.front.motion(t).rate;
        if rate == 0.0 {
            return Some((q, Coordinates::zeros()));
        }
        let h = 1e-6 * l.max(1e-6 * self.strip.length);
        let ahead = self.static_at((l + h).min(self.strip.length))?;
        let behind = self.static_at((l - h).max(0.0))?;
        let span = (l + h).min(self.strip.length) - (l - h).max(0.0);
        self.guess = q;
        Some((q, (ahead - behind) * (rate / span)))
    }

    /// The exact quasi-static travel of the tip and its rate, and the front point's, at `t`.
    fn quasi_static(&mut self, t: f64) -> Option<(f64, f64, f64)> {
        let front = self.front.motion(t);
        let (z, point) = (self.qs)(front.wetted)?;
        if front.rate == 0.0 {
            return Some((z, 0.0, point));
        }
        let l = front.wetted;
        let h = 1e-6 * l.max(1e-6 * self.strip.length);
        let (a, b) = ((l + h).min(self.strip.length), (l - h).max(0.0));
        let slope = ((self.qs)(a)?.0 - (self.qs)(b)?.0) / (a - b);
        Some((z, slope * front.rate, point))
    }

    /// The reported sample of `state` (whose evaluation is `e`): the exact quasi-static
    /// travel plus the Ritz strip's deviation from its own static state.
    fn sample(&mut self, state: &State, e: &Evaluation) -> Option<(Sample, Transient)> {
        let front = self.front.motion(state.t);
        let (qs, qs_dot) = self.static_motion(state.t)?;
        let s = self.evaluate(front, &qs, &qs_dot);
        let (z, z_rate, point) = self.quasi_static(state.t)?;
        let deviation = (e.tip[1] - s.tip[1], e.tip_velocity[1] - s.tip_velocity[1]);
        let sample = Sample {
            t: state.t,
            z: z + deviation.0,
            z_rate: z_rate + deviation.1,
            front_point: point + e.front_point - s.front_point,
            q: state.q,
        };
        let transient = Transient { deviation, static_rate: s.tip_velocity[1], mass: e.mass, stiffness: e.stiffness };
        Some((sample, transient))
    }

    /// The front stops at `stop` (it reached the end of the strip): the velocity it carried
    /// beyond itself passes to the coordinates, `M Δq̇ = ∫ m J·l̇ D n⊥(r − r_f)`, so that the
    /// strip's momentum does not jump. Returns the evaluation after the stop.
    fn front_stop(&mut self, state: &mut State, stop: f64) -> Option<Evaluation> {
        let before = self.evaluate(self.front.motion(stop * (1.0 - 1e-12)), &state.q, &state.v);
        state.v += before.mass.lu().solve(&before.front_momentum)?;
        let e = self.evaluate(self.front.motion(stop), &state.q, &state.v);
        state.rest = e.rest;
        state.previous = None;
        Some(e)
    }

    /// A state at `t` that follows the Ritz strip's static state `lag` late (at rest when the
    /// front is).
    fn following(&mut self, t: f64, lag: f64) -> Option<(State, Current)> {
        let from = (t - lag).max(self.front.start_time());
        if self.linear && self.table.is_none() {
            self.table = Some(Table::new(&self.strip));
        }
        if self.linear && self.table.is_some() {
            let (f, rate) = (self.instant(from)?, self.front.motion(from).rate);
            let (q, v) = (f.frozen.statics, f.frozen.statics_slope * rate);
            let state = State { t, q, v, rest: Coordinates::zeros(), previous: None };
            return Some((state, Current::Linear(self.instant(t)?)));
        }
        let (q, v) = self.static_motion(from)?;
        let e = self.evaluate(self.front.motion(t), &q, &v);
        Some((State { t, q, v, rest: e.rest, previous: None }, Current::Exact(e)))
    }

    /// The linearised strip's coefficients and the front at `t` (just before the stop at the
    /// stop itself: the front's terms end there).
    fn instant(&mut self, t: f64) -> Option<Instant> {
        let full = self.front.full_time();
        let front = self.front.motion(if t == full { t * (1.0 - 1e-12) } else { t });
        self.frozen(front)
    }

    /// The linearised strip's coefficients at the front `front` from the table; where the table
    /// does not converge, `None` and the linearisation's estimate infinite (the run is repeated
    /// on the exact strip).
    fn frozen(&mut self, front: FrontMotion) -> Option<Instant> {
        let frozen = self.table.as_mut()?.at(front.wetted);
        if frozen.is_none() {
            self.linear_error = f64::INFINITY;
        }
        Some(Instant { frozen: frozen?, front })
    }

    /// One step of `dt` from `s` on either path: the states it reports (one on the exact
    /// path, the three points of the linear step) and its error estimate on the tip.
    fn advance(&mut self, s: &State, current: &Current, dt: f64) -> Option<(Vec<(State, Current)>, f64)> {
        let i0 = match current {
            Current::Exact(e0) => {
                let (state, e, error) = self.step(s, e0, dt)?;
                return Some((vec![(state, Current::Exact(e))], error));
            }
            Current::Linear(i0) => i0,
        };
        let times = POINTS.map(|x| if x == 1.0 { s.t + dt } else { s.t + x * dt });
        let ahead = [self.instant(times[0])?, self.instant(times[1])?, self.instant(times[2])?];
        let damping = Damping { c: self.strip.damping, direction: self.strip.front_direction() };
        let key = [s.t, i0.front.wetted, i0.front.rate];
        if self.modes.as_ref().is_none_or(|m| m.0 != key) {
            self.modes = Some((key, Modes::new(&i0.frozen.mass, &i0.frozen.stiffness)?));
        }
        let modes = &self.modes.as_ref()?.1;
        let (states, error) = linear_step::step((i0, modes), (&s.q, &s.v), &ahead, dt, damping)?;
        let out = (0..3)
            .map(|j| {
                let (q, v) = states[j];
                (State { t: times[j], q, v, rest: Coordinates::zeros(), previous: None }, Current::Linear(ahead[j]))
            })
            .collect();
        Some((out, error))
    }

    /// The reported sample of a state on either path, its transient, and the tip's rotation.
    fn observe(&mut self, state: &State, current: &Current) -> Option<(Sample, Transient, f64)> {
        let l = self.front.wetted(state.t);
        let arcs = self.strip.wet.eigencurvature * l + self.strip.dry.eigencurvature * (self.strip.length - l);
        let i = match current {
            Current::Exact(e) => {
                let (sample, transient) = self.sample(state, e)?;
                let qs = self.static_at(l)?;
                return Some((sample, transient, arcs + self.strip.tip_basis(l).dot(&(state.q - qs))));
            }
            Current::Linear(i) => i,
        };
        let (f, rate) = (&i.frozen, i.front.rate);
        let (z, z_rate, point) = self.quasi_static(state.t)?;
        let vs = f.statics_slope * rate;
        let (dq, dv) = (state.q - f.statics, state.v - vs);
        let deviation = (f.tip.dot(&dq), f.tip.dot(&dv) + rate * f.tip_arm * f.jump.dot(&dq));
        let static_rate = f.tip.dot(&vs) + rate * f.tip_arm * f.jump.dot(&f.statics);
        let sample = Sample {
            t: state.t,
            z: z + deviation.0,
            z_rate: z_rate + deviation.1,
            front_point: point + f.front.dot(&dq),
            q: state.q,
        };
        let transient = Transient { deviation, static_rate, mass: f.mass, stiffness: f.stiffness };
        let turn = f.rotation.dot(&dq);
        let estimate = ((arcs + turn) * turn * deviation.0).abs() / z.abs().max(self.gap);
        self.linear_error = self.linear_error.max(estimate);
        Some((sample, transient, arcs + turn))
    }

    /// The front stop on either path ([`Model::front_stop`]).
    fn stop_front(&mut self, state: &mut State, current: &Current, stop: f64) -> Option<Current> {
        if let Current::Exact(_) = current {
            return self.front_stop(state, stop).map(Current::Exact);
        }
        let before = self.instant(stop)?;
        let (f, rate) = (&before.frozen, before.front.rate);
        state.v += f.mass.lu().solve(&(f.arm * (rate * f.jump.dot(&state.q))))?;
        let front = FrontMotion::at_rest(self.front.wetted(stop));
        self.frozen(front).map(Current::Linear)
    }
}

/// The Ritz strip's deviation from its static state (travel and rate), the static state's
/// rate, and the linear part of its equations at one step.
#[derive(Debug, Clone, Copy)]
struct Transient {
    deviation: (f64, f64),
    static_rate: f64,
    mass: DofMatrix,
    stiffness: DofMatrix,
}

impl Transient {
    /// The quasi-steady lag `c/ω₁²` of the lowest mode, s, and that mode's frequency.
    fn lag(&self, damping: f64) -> Option<(f64, f64)> {
        let modes = Modes::new(&self.mass, &self.stiffness)?;
        let omega2 = modes.omega2.iter().copied().fold(f64::INFINITY, f64::min);
        (omega2 > 0.0).then(|| (damping / omega2, omega2.sqrt()))
    }
}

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

fn run_with(spec: &ValveSpec, settings: Settings, qs: QuasiStatic) -> ArcModalRun {
    let strip = ritz_strip(spec);
    let (slow, fast) = periods(spec);
    let rigidity = strip.wet.rigidity.max(strip.dry.rigidity);
    let per_radian = Coordinates::from_fn(|k, _| (k + 1) as f64 * rigidity / spec.strip_length);
    let mut model = Model {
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
    };
    let mut out = ArcModalRun {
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
    };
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

/// How the stop of the forcing is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stop {
    /// No stop within the run, or one whose ringing is below the handover fraction.
    Quiet,
    /// The first mode's free ringing in closed form: its peak above the final travel, m, and
    /// its time after the stop, s.
    Closed(f64, f64),
    /// Stepped from one wet period before the stop.
    Stepped,
}

/// Where the run needs the dynamics.
#[derive(Debug, Clone, Copy)]
struct Plan {
    start: f64,
    /// From here the start transient is below the handover fraction of the budget, s.
    settled: f64,
    /// The largest quasi-static travel after `settled`, m.
    late_max: f64,
    stop: Stop,
    damping_ratio: f64,
    gap: f64,
}

impl Plan {
    fn new(model: &mut Model, window: &Window, settings: Settings) -> Option<Plan> {
        let limit = HANDOVER_FRACTION * settings.budget;
        let settled = window.start + settling::settling_time(model.slow, settings.damping_ratio, limit);
        let end = settings.t_end.min(window.stop);
        let late_max = if settled < end {
            let (la, lb) = (model.front.wetted(settled), model.front.wetted(end));
            quasi_static_peak(model, la, lb).0
        } else {
            f64::NEG_INFINITY
        };
        let stop =
            if window.stop.is_finite() { stop_kind(model, window.stop, settled, settings)? } else { Stop::Quiet };
        Some(Plan {
            start: window.start,
            settled,
            late_max,
            stop,
            damping_ratio: settings.damping_ratio,
            gap: settings.gap,
        })
    }

    /// Whether from `t` on no event can come from the start transient: the gap (if not yet
    /// reached) and the largest travel after the settling both clear its envelope.
    fn clear(&self, model: &mut Model, events: &Events, t: f64) -> bool {
        let to = self.settled.min(model.front.full_time());
        let span = (self.start, t, to);
        let period = (model.slow, self.damping_ratio);
        let mut qs = |t: f64| model.quasi_static(t).map(|q| q.0);
        let gap_clear = events.actuation.is_some() || settling::envelope_below(&mut qs, span, period, self.gap);
        gap_clear && settling::envelope_below(&mut qs, span, period, self.late_max.max(events.max))
    }
}

/// How the stop at `stop` is taken: its ringing against the travel, in closed form when the
/// start transient has settled by then and the ringing is below half the budget.
fn stop_kind(model: &mut Model, stop: f64, settled: f64, settings: Settings) -> Option<Stop> {
    let (z, rate, _) = model.quasi_static(stop * (1.0 - 1e-9))?;
    let omega = modal::first_frequency(&model.profiles.profile(model.strip.length, 0.0));
    let (peak, at) = settling::stop_overshoot(rate, omega, model.strip.damping);
    let scale = z.abs().max(settings.gap);
    Some(if peak <= HANDOVER_FRACTION * settings.budget * scale {
        Stop::Quiet
    } else if stop >= settled && peak <= 0.5 * settings.budget * scale {
        Stop::Closed(peak, at)
    } else {
        Stop::Stepped
    })
}

fn failed(mut out: ArcModalRun, time: f64, model: &Model) -> ArcModalRun {
    out.status = Status::Beam { failure: BeamFailure::StepBudget { steps: out.steps }, time };
    out.evaluations = model.evaluations;
    out
}

/// A dynamic window: where it starts, and when the forcing stops (the front reaches the end of
/// the strip).
#[derive(Debug, Clone, Copy)]
struct Window {
    start: f64,
    stop: f64,
}

/// Integrate one dynamic window from `start`; the time of the handover to the quasi-static
/// strip, or `None` when the run is over (`t_end`, the overshoots after the stop, actuation
/// with `stop_at_actuation`, or a failure).
fn integrate(
    model: &mut Model,
    out: &mut ArcModalRun,
    events: &mut Events,
    (mut state, mut current): (State, Current),
    window: &Window,
    plan: &Plan,
    settings: Settings,
) -> Option<f64> {
    let begin = state.t;
    let Some((mut prev, _, rotation)) = model.observe(&state, &current) else {
        return failed_window(out, begin, begin);
    };
    out.samples.push(prev);
    out.rotations.push(rotation);
    let mut dt = 1e-6 * model.fast;
    let max_dt = model.slow / if matches!(current, Current::Linear(_)) { LINEAR_STEPS_PER_PERIOD } else { 24.0 };
    let mut since_check = 0;
    let finish = |out: &mut ArcModalRun, t: f64| out.windows.push((begin, t));
    loop {
        if state.t >= settings.t_end {
            finish(out, state.t);
            return None;
        }
        let mut h = dt.min(max_dt).min(settings.t_end - state.t);
        if state.t < window.stop && state.t + h > window.stop {
            h = window.stop - state.t;
        }
        let (accepted, next_dt) = attempt(model, (&state, &current), h);
        dt = next_dt;
        let Some(reported) = accepted else {
            out.rejected += 1;
            if out.steps + out.rejected > MAX_STEPS || dt < 1e-15 * state.t.max(model.fast) {
                return failed_window(out, begin, state.t);
            }
            continue;
        };
        out.steps += 1;
        let mut transient = None;
        for (next, e) in reported {
            let Some(seen) =
                take(model, out, events, (&mut state, &mut current), (next, e), &mut prev, window, settings)
            else {
                return failed_window(out, begin, state.t);
            };
            transient = Some(seen);
        }
        let (now, transient) = (prev, transient?);
        let over = (settings.stop_at_actuation && events.actuation.is_some())
            || (state.t >= window.stop && events.peaks_after_stop >= 2)
            || out.steps > MAX_STEPS;
        if over {
            finish(out, state.t);
            return None;
        }
        since_check += 1;
        if since_check >= 4 && state.t < window.stop {
            since_check = 0;
            if handover(model, (&now, &transient), (window, plan), settings, events) {
                finish(out, state.t);
                return Some(state.t);
            }
        }
    }
}

/// Take one reported state of a step: the front's stop if the state passes it, the sample and
/// its events. Returns the state's transient.
#[allow(clippy::too_many_arguments)]
fn take(
    model: &mut Model,
    out: &mut ArcModalRun,
    events: &mut Events,
    (state, current): (&mut State, &mut Current),
    (next, e): (State, Current),
    prev: &mut Sample,
    window: &Window,
    settings: Settings,
) -> Option<Transient> {
    let stopped = state.t < window.stop && next.t >= window.stop;
    (*state, *current) = (next, e);
    if stopped {
        *current = model.stop_front(state, current, window.stop)?;
    }
    let (now, transient, rotation) = model.observe(state, current)?;
    events.record(prev, &now, settings.gap, window.stop);
    out.samples.push(now);
    out.rotations.push(rotation);
    *prev = now;
    Some(transient)
}

/// Whether the start window hands over to the quasi-static strip at `now`: no event is left to
/// the start transient, or the strip follows the quasi-static one already.
fn handover(
    model: &mut Model,
    (now, transient): (&Sample, &Transient),
    (window, plan): (&Window, &Plan),
    settings: Settings,
    events: &Events,
) -> bool {
    let start_window = window.start == plan.start;
    (start_window && plan.clear(model, events, now.t))
        || (now.t - window.start > 3.0 * model.slow && quiescent(model, now, transient, window, settings, events))
}

/// End a dynamic window that failed at `t`: the step budget's status, and the window so far.
fn failed_window(out: &mut ArcModalRun, begin: f64, t: f64) -> Option<f64> {
    out.status = Status::Beam { failure: BeamFailure::StepBudget { steps: out.steps }, time: t };
    out.windows.push((begin, t));
    None
}

/// One step of `h` from `state` under the error control: the new state if accepted, and the
/// next step to try (grown or cut by the error, or a quarter of `h` when the correctors
/// gave a value that is not finite).
fn attempt(model: &mut Model, (state, current): (&State, &Current), h: f64) -> (Option<Vec<(State, Current)>>, f64) {
    let tolerance = match current {
        Current::Exact(_) => model.tolerance,
        Current::Linear(_) => LINEAR_TOLERANCE * model.strip.length,
    };
    match model.advance(state, current, h) {
        Some((next, error)) if error <= tolerance => {
            let grow = if error > 0.0 { 0.9 * (tolerance / error).cbrt() } else { 2.0 };
            (Some(next), h * grow.clamp(0.3, 2.0))
        }
        Some((_, error)) => (None, h * (0.9 * (tolerance / error).cbrt()).clamp(0.1, 0.9)),
        None => (None, h * 0.25),
    }
}

/// Whether the strip at `now` follows the quasi-static strip within the handover fraction of
/// the budget (`deviation`: the Ritz strip's distance from its static state, travel plus rate
/// over the wet frequency), and will go on doing so (the lag estimate), with no crossing left
/// in doubt.
fn quiescent(
    model: &Model,
    now: &Sample,
    transient: &Transient,
    window: &Window,
    settings: Settings,
    events: &Events,
) -> bool {
    let limit = HANDOVER_FRACTION * settings.budget;
    if choice::transient_error(model.slow, now.t - window.start, settings.damping_ratio) > limit {
        return false;
    }
    let Some((lag, omega)) = transient.lag(model.strip.damping) else { return false };
    let (d, d_rate) = transient.deviation;
    let off = (d + lag * transient.static_rate).abs() + d_rate.abs() / omega;
    let scale = now.z.abs().max(settings.gap).max(1e-9);
    let pending = events.actuation.is_none() && now.z >= settings.gap * (1.0 - 10.0 * limit);
    off < limit * scale && !pending
}

/// Samples of the quasi-static travel over a stretch of wetted length.
const QS_SAMPLES: usize = 32;

/// The quasi-static travel at [`QS_SAMPLES`] + 1 wetted lengths over `[la, lb]`.
fn quasi_static_points(model: &mut Model, la: f64, lb: f64) -> Vec<(f64, f64)> {
    (0..=QS_SAMPLES)
        .map(|i| {
            let l = la + (lb - la) * i as f64 / QS_SAMPLES as f64;
            (l, model.travel(l))
        })
        .collect()
}

/// The largest quasi-static travel over `[la, lb]` of wetted length and where it is: the
/// largest of the samples refined by golden section.
fn quasi_static_peak(model: &mut Model, la: f64, lb: f64) -> (f64, f64) {
    let points = quasi_static_points(model, la, lb);
    peak_of(model, &points)
}

fn peak_of(model: &mut Model, points: &[(f64, f64)]) -> (f64, f64) {
    let best = (0..points.len()).max_by(|&a, &b| points[a].1.total_cmp(&points[b].1)).unwrap_or(0);
    let (mut lo, mut hi) = (points[best.saturating_sub(1)].0, points[(best + 1).min(points.len() - 1)].0);
    let (mut value, mut at) = (points[best].1, points[best].0);
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        if hi - lo <= 1e-10 * model.front.length {
            break;
        }
        let (a, b) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        let (fa, fb) = (model.travel(a), model.travel(b));
        for (l, f) in [(a, fa), (b, fb)] {
            if f > value {
                (value, at) = (f, l);
            }
        }
        if fa >= fb {
            hi = b;
        } else {
            lo = a;
        }
    }
    (value, at)
}

/// Events of the quasi-static strip over `(from, to)`, each `c/ω₁²` late (the first mode's
/// lag at its wetted length): the first crossing of the gap (if none was seen), by bisection
/// from the samples, and the largest travel.
fn quasi_static_events(model: &mut Model, events: &mut Events, (from, to): (f64, f64), gap: f64) {
    let (la, lb) = (model.front.wetted(from), model.front.wetted(to));
    let time =
        |m: &mut Model, l: f64| (m.front.path.time_at(m.front.strip_start + l) + m.lag_at(l)).clamp(from, to.max(from));
    let points = quasi_static_points(model, la, lb);
    if events.actuation.is_none() {
        if let Some(k) = points.iter().position(|p| p.1 >= gap) {
            let (mut lo, mut hi) = (points[k.saturating_sub(1)].0, points[k].0);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if model.travel(mid) >= gap {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            events.actuation = Some(if k == 0 { from } else { time(model, hi) });
        }
    }
    let (value, at) = peak_of(model, &points);
    if value > events.max {
        events.max = value;
        events.max_time = time(model, at);
    }
}

impl ArcModalRun {
    /// The Ritz strip's coordinates at `t`, if `t` lies in a dynamic window (linear over its
    /// step).
    pub fn coordinates_at(&self, t: f64) -> Option<Coordinates> {
        if !self.windows.iter().any(|&(a, b)| t >= a && t <= b) {
            return None;
        }
        let k = self.samples.partition_point(|s| s.t < t);
        let n = self.samples.get(k)?;
        if k == 0 || n.t <= self.samples[k - 1].t {
            return Some(n.q);
        }
        let p = &self.samples[k - 1];
        let x = (t - p.t) / (n.t - p.t);
        Some(p.q + (n.q - p.q) * x)
    }

    /// The tip's travel and rotation (rad) at `t`, if `t` lies in a dynamic window (the
    /// travel as [`ArcModalRun::travel_at`], the rotation linear over the step).
    pub fn travel_and_rotation_at(&self, t: f64) -> Option<(f64, f64)> {
        let (z, _) = self.travel_at(t)?;
        let k = self.samples.partition_point(|s| s.t < t).min(self.samples.len() - 1);
        if k == 0 || self.samples[k].t <= self.samples[k - 1].t {
            return Some((z, self.rotations[k]));
        }
        let (p, n) = (&self.samples[k - 1], &self.samples[k]);
        let x = (t - p.t) / (n.t - p.t);
        Some((z, self.rotations[k - 1] + x * (self.rotations[k] - self.rotations[k - 1])))
    }

    /// The tip's travel and the front point's at `t`, if `t` lies in a dynamic window
    /// (interpolated over its step; outside the windows the strip is quasi-static).
    pub fn travel_at(&self, t: f64) -> Option<(f64, f64)> {
        if !self.windows.iter().any(|&(a, b)| t >= a && t <= b) {
            return None;
        }
        let k = self.samples.partition_point(|s| s.t < t);
        let n = self.samples.get(k)?;
        if k == 0 || n.t == t {
            return Some((n.z, n.front_point));
        }
        let p = &self.samples[k - 1];
        if n.t <= p.t {
            return Some((n.z, n.front_point));
        }
        let x = (t - p.t) / (n.t - p.t);
        Some((hermite(p, n, x), p.front_point + x * (n.front_point - p.front_point)))
    }
}
