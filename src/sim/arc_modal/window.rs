//! The stepped windows of a run: where the dynamics are needed (the start transient, the stop
//! of the forcing), the steps under error control inside one, and the hand-over to the
//! quasi-static strip.

use crate::beam::modal;
use crate::sim::choice;
use crate::sim::result::{BeamFailure, Status};
use crate::sim::settling;
use crate::sim::travel_events::Events;

use super::{
    quasi_static_peak, ArcModalRun, Current, Model, Sample, Settings, State, Transient, HANDOVER_FRACTION,
    LINEAR_STEPS_PER_PERIOD, LINEAR_TOLERANCE, MAX_STEPS,
};

/// How the stop of the forcing is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stop {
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
pub(super) struct Plan {
    pub(super) start: f64,
    /// From here the start transient is below the handover fraction of the budget, s.
    pub(super) settled: f64,
    /// The largest quasi-static travel after `settled`, m.
    pub(super) late_max: f64,
    pub(super) stop: Stop,
    pub(super) damping_ratio: f64,
    pub(super) gap: f64,
}

impl Plan {
    pub(super) fn new(model: &mut Model, window: &Window, settings: Settings) -> Option<Plan> {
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
    pub(super) fn clear(&self, model: &mut Model, events: &Events, t: f64) -> bool {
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
pub(super) fn stop_kind(model: &mut Model, stop: f64, settled: f64, settings: Settings) -> Option<Stop> {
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

pub(super) fn failed(mut out: ArcModalRun, time: f64, model: &Model) -> ArcModalRun {
    out.status = Status::Beam { failure: BeamFailure::StepBudget { steps: out.steps }, time };
    out.evaluations = model.evaluations;
    out
}

/// A dynamic window: where it starts, and when the forcing stops (the front reaches the end of
/// the strip).
#[derive(Debug, Clone, Copy)]
pub(super) struct Window {
    pub(super) start: f64,
    pub(super) stop: f64,
}

/// Integrate one dynamic window from `start`; the time of the handover to the quasi-static
/// strip, or `None` when the run is over (`t_end`, the overshoots after the stop, actuation
/// with `stop_at_actuation`, or a failure).
pub(super) fn integrate(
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
        let h = step_length(dt.min(max_dt), state.t, window, settings.t_end);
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
        if run_over(out, events, state.t, window, settings) {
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

/// The step to try from `t`: `dt`, ending at `t_end`, and landing on the window's stop.
fn step_length(dt: f64, t: f64, window: &Window, t_end: f64) -> f64 {
    let h = dt.min(t_end - t);
    if t < window.stop && t + h > window.stop {
        window.stop - t
    } else {
        h
    }
}

/// Whether the run is over at `t`: the actuation with `stop_at_actuation`, the second overshoot
/// after the stop of the forcing, or the step budget spent.
fn run_over(out: &ArcModalRun, events: &Events, t: f64, window: &Window, settings: Settings) -> bool {
    (settings.stop_at_actuation && events.actuation.is_some())
        || (t >= window.stop && events.peaks_after_stop >= 2)
        || out.steps > MAX_STEPS
}

/// Take one reported state of a step: the front's stop if the state passes it, the sample and
/// its events. Returns the state's transient.
#[allow(clippy::too_many_arguments)]
pub(super) fn take(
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
pub(super) fn handover(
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
pub(super) fn failed_window(out: &mut ArcModalRun, begin: f64, t: f64) -> Option<f64> {
    out.status = Status::Beam { failure: BeamFailure::StepBudget { steps: out.steps }, time: t };
    out.windows.push((begin, t));
    None
}

/// One step of `h` from `state` under the error control: the new state if accepted, and the
/// next step to try (grown or cut by the error, or a quarter of `h` when the correctors
/// gave a value that is not finite).
pub(super) fn attempt(
    model: &mut Model,
    (state, current): (&State, &Current),
    h: f64,
) -> (Option<Vec<(State, Current)>>, f64) {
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
pub(super) fn quiescent(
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
