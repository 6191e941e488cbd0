//! The reduced dynamic strip's model at one wetted length: the front, the Ritz strip's
//! coefficients (tabulated or exact), the quasi-static strip, and one step's transient.

use crate::beam::ritz::{Coordinates, DofMatrix, Evaluation, FrontMotion, RitzStrip, DOF};
use crate::sim::linear_step::{self, Damping, Instant, POINTS};
use crate::sim::modal_step::Modes;
use crate::sim::modal_table::Table;
use crate::sim::strip::StripModel;

use super::{Current, Front, QuasiStatic, Sample, State, CORRECTIONS};

/// The model over one spec.
pub(super) struct Model<'a> {
    pub(super) strip: RitzStrip,
    pub(super) front: Front,
    pub(super) qs: QuasiStatic<'a>,
    /// Coordinate per radian of tip rotation: the scale of each unknown.
    pub(super) per_radian: Coordinates,
    pub(super) tolerance: f64,
    pub(super) evaluations: u64,
    pub(super) guess: Coordinates,
    /// The first period of the wet strip (the slowest) and of the dry one, s.
    pub(super) slow: f64,
    pub(super) fast: f64,
    /// The strip's profiles, for the wet strip's first frequency.
    pub(super) profiles: StripModel,
    /// The linearised strip's table, once built (`None`: the exact path).
    pub(super) table: Option<Table>,
    /// Whether to use the linearised strip.
    pub(super) linear: bool,
    pub(super) gap: f64,
    /// The linearisation's error estimate so far (relative).
    pub(super) linear_error: f64,
    /// The modes at the start of the last linear step tried, and that start's time and front
    /// (a rejected step is retried from the same start).
    pub(super) modes: Option<([f64; 3], Modes)>,
}

impl Model<'_> {
    /// The quasi-static tip travel at wetted length `l` (−∞ where it has none).
    pub(super) fn travel(&mut self, l: f64) -> f64 {
        (self.qs)(l).map_or(f64::NEG_INFINITY, |t| t.0)
    }

    /// The quasi-steady lag of the tip behind the quasi-static strip at wetted length `l`, s:
    /// following a static state that moves at `q̇ₛ`, the linear part `M q̈ + c M q̇ + K q`
    /// settles at `q − qₛ = −c K⁻¹ M q̇ₛ`; the tip's share of it over its rate.
    pub(super) fn lag_at(&mut self, l: f64) -> f64 {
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

    pub(super) fn evaluate(&mut self, front: FrontMotion, q: &Coordinates, v: &Coordinates) -> Evaluation {
        self.evaluations += 1;
        self.strip.evaluate(front, q, v)
    }

    /// One step of `dt` from `s` (whose evaluation is `e0`): the linear part `M₀ q̈ + c M₀ q̇ +
    /// K₀ q` frozen at the step's start and integrated exactly in its modes, the rest `G` (the
    /// stress-free curvature's load, the weight, the geometric and the front's terms) linear
    /// over the step, from its value at the start and at the end (a predictor and two
    /// correctors). Returns the new state, its evaluation, and the error estimate on the tip:
    /// the response to the curvature of `G` left out by the linear interpolation.
    pub(super) fn step(&mut self, s: &State, e0: &Evaluation, dt: f64) -> Option<(State, Evaluation, f64)> {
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
    pub(super) fn static_at(&mut self, l: f64) -> Option<Coordinates> {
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
    pub(super) fn static_motion(&mut self, t: f64) -> Option<(Coordinates, Coordinates)> {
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
    pub(super) fn quasi_static(&mut self, t: f64) -> Option<(f64, f64, f64)> {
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
    pub(super) fn sample(&mut self, state: &State, e: &Evaluation) -> Option<(Sample, Transient)> {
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
    pub(super) fn front_stop(&mut self, state: &mut State, stop: f64) -> Option<Evaluation> {
        let before = self.evaluate(self.front.motion(stop * (1.0 - 1e-12)), &state.q, &state.v);
        state.v += before.mass.lu().solve(&before.front_momentum)?;
        let e = self.evaluate(self.front.motion(stop), &state.q, &state.v);
        state.rest = e.rest;
        state.previous = None;
        Some(e)
    }

    /// A state at `t` that follows the Ritz strip's static state `lag` late (at rest when the
    /// front is).
    pub(super) fn following(&mut self, t: f64, lag: f64) -> Option<(State, Current)> {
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
    pub(super) fn instant(&mut self, t: f64) -> Option<Instant> {
        let full = self.front.full_time();
        let front = self.front.motion(if t == full { t * (1.0 - 1e-12) } else { t });
        self.frozen(front)
    }

    /// The linearised strip's coefficients at the front `front` from the table; where the table
    /// does not converge, `None` and the linearisation's estimate infinite (the run is repeated
    /// on the exact strip).
    pub(super) fn frozen(&mut self, front: FrontMotion) -> Option<Instant> {
        let frozen = self.table.as_mut()?.at(front.wetted);
        if frozen.is_none() {
            self.linear_error = f64::INFINITY;
        }
        Some(Instant { frozen: frozen?, front })
    }

    /// One step of `dt` from `s` on either path: the states it reports (one on the exact
    /// path, the three points of the linear step) and its error estimate on the tip.
    pub(super) fn advance(&mut self, s: &State, current: &Current, dt: f64) -> Option<(Vec<(State, Current)>, f64)> {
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
    pub(super) fn observe(&mut self, state: &State, current: &Current) -> Option<(Sample, Transient, f64)> {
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
    pub(super) fn stop_front(&mut self, state: &mut State, current: &Current, stop: f64) -> Option<Current> {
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
pub(super) struct Transient {
    pub(super) deviation: (f64, f64),
    pub(super) static_rate: f64,
    pub(super) mass: DofMatrix,
    pub(super) stiffness: DofMatrix,
}

impl Transient {
    /// The quasi-steady lag `c/ω₁²` of the lowest mode, s, and that mode's frequency.
    pub(super) fn lag(&self, damping: f64) -> Option<(f64, f64)> {
        let modes = Modes::new(&self.mass, &self.stiffness)?;
        let omega2 = modes.omega2.iter().copied().fold(f64::INFINITY, f64::min);
        (omega2 > 0.0).then(|| (damping / omega2, omega2.sqrt()))
    }
}
