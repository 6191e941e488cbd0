//! The dynamic beam's state as it steps: a step tried and judged by its local error, the
//! hand-over between dynamic and quasi-static steps, and the next step's length.

use crate::beam::dynamics::Newmark;
use crate::beam::fdm::{BeamSolution, NodalBeam, SolveTerms, StripShape};
use crate::beam::kinematics::facing_offset;
use crate::beam::profile::StripProfile;
use crate::beam::{modal, stability};
use crate::sim::arc_modal::Sample;
use crate::sim::coupled;
use crate::sim::forcing::Forcing;
use crate::sim::frames;
use crate::sim::reduced::Travel;
use crate::sim::result::{BeamFailure, Status};
use crate::sim::spec::ValveSpec;
use crate::sim::step_control::{Handover, Mode, StepControl, Verdict};
use crate::sim::strip::StripModel;
use crate::sim::travel_events::crossing;

use super::observe::corners;
use super::{
    lagged_moment, singular, Stepping, HANDOVER_SHARE, HANDOVER_SHARE_PENDING, MAX_STEPS, QUASI_STATIC_RESOLVE,
    STEPS_PER_PERIOD,
};

/// A step tried from the current state to time `t`, not yet judged.
pub(super) struct Trial {
    pub(super) newmark: Newmark,
    pub(super) solution: BeamSolution,
    pub(super) profile: StripProfile,
    pub(super) beam: NodalBeam,
    /// The estimated local error over the tolerance.
    pub(super) error_ratio: f64,
}

/// The dynamic beam's state and the events and records seen so far.
pub(super) struct Tracker<'a> {
    pub(super) strip: &'a StripModel,
    pub(super) nodes: usize,
    pub(super) gap: f64,
    pub(super) stepping: Stepping,
    /// Local error allowed per step, relative to the deflection.
    pub(super) tolerance: f64,
    /// The base step of the dry strip (the shortest), s.
    pub(super) dry_step: f64,
    pub(super) newmark: Newmark,
    pub(super) unloaded_sign: i8,
    pub(super) shape: StripShape,
    pub(super) control: StepControl,
    pub(super) handover: Handover,
    /// `[solver] error_budget`.
    pub(super) budget: f64,
    /// The first bending frequency, rad/s, and the wetted length it is for, m.
    pub(super) omega: (f64, f64),
    /// The next step, s.
    pub(super) dt: f64,
    /// Time and deflection of the last states taken in the quasi-static mode (oldest first,
    /// at most two), for its velocity.
    pub(super) following: Vec<(f64, Vec<f64>)>,
    pub(super) forcing: Forcing,
    pub(super) actuation_time: Option<f64>,
    /// The largest travel of the tip's facing corner, m.
    pub(super) tip_travel_max: f64,
    /// The largest travel of the tip's mid-plane, m.
    pub(super) midplane_travel_max: f64,
    /// The largest travel up to the actuation, m: the facing corner's and the mid-plane's.
    pub(super) travel_max_at_actuation: (f64, f64),
    /// The mid-plane tip's last sample, and its facing corner's lag behind it
    /// ([`crate::beam::kinematics::facing_offset`]).
    pub(super) last: Sample,
    pub(super) last_offset: f64,
    pub(super) pending: std::iter::Peekable<std::vec::IntoIter<f64>>,
    pub(super) recorded: Vec<(f64, Travel)>,
    pub(super) laminate: &'a crate::materials::Laminate,
    pub(super) frame_pending: std::iter::Peekable<std::vec::IntoIter<f64>>,
    pub(super) frame_at_actuation: bool,
    pub(super) frames: Vec<frames::StripFrame>,
    pub(super) last_wetted: f64,
}

impl Tracker<'_> {
    /// The base step at wetted length `l` and strip flux `flux`: [`STEPS_PER_PERIOD`] per first
    /// period of the strip as it is.
    pub(super) fn base_step(&self, l: f64, flux: f64) -> f64 {
        modal::first_period(&self.strip.profile(l, flux)) / STEPS_PER_PERIOD
    }

    /// One HHT-α step of `dt` to wetted length `l` and strip flux `flux`, from the current
    /// state, with its error estimate; the state is left as it was.
    pub(super) fn attempt(&self, dt: f64, l: f64, flux: f64) -> Result<Trial, Status> {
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
    pub(super) fn error_ratio(&self, newmark: &Newmark) -> f64 {
        if matches!(self.stepping, Stepping::Fixed(_)) {
            return 0.0;
        }
        newmark.local_error(&self.newmark.acceleration) / (self.tolerance * newmark.rms_deflection().max(self.gap))
    }

    /// Keep `trial`, a step to time `t` with wetted length `l`: check its stability, then
    /// record its events, series rows and frames.
    pub(super) fn accept(&mut self, trial: Trial, t: f64, l: f64) -> Result<f64, Status> {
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
    pub(super) fn following_rates(&mut self, t: f64, w: &[f64]) -> (Vec<f64>, Vec<f64>) {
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
    pub(super) fn catch_up(&mut self, spec: &ValveSpec, end: Option<f64>) -> Result<(), Status> {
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
    pub(super) fn controlled_target(&self, spec: &ValveSpec, horizon: f64, to_horizon: bool) -> Option<(f64, bool)> {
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
    pub(super) fn fixed_target(&self, spec: &ValveSpec) -> f64 {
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
    pub(super) fn next_step(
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
    pub(super) fn frequency(&mut self, l: f64, flux: f64) -> f64 {
        let (omega, at) = self.omega;
        if omega.is_nan() || (l - at).abs() > QUASI_STATIC_RESOLVE * self.strip.length {
            self.omega = (modal::first_frequency(&self.strip.profile(l, flux)), l);
        }
        self.omega.0
    }

    pub(super) fn check_budget(&self, t: f64) -> Result<(), Status> {
        let steps = self.control.accepted + self.control.rejected;
        if steps >= MAX_STEPS {
            return Err(Status::Beam { failure: BeamFailure::StepBudget { steps }, time: t });
        }
        Ok(())
    }
}
