//! The model choice: one decision, with one reason, for the flow model and the beam mode.
//!
//! The reduced model is exact for a sharp front on a quasi-static strip: the Lucas–Washburn
//! front with any inlet head and incline, and the large-rotation elastica under any dead load.
//! What it neglects is estimated from its own events, each as a relative error of the reported
//! numbers, and compared with the error budget (`[solver] error_budget`, default 1e-3; brief,
//! section 6):
//!
//! - **flow inertia**: the Bosanquet solution `l² = ψ (t − τ (1 − e^{−t/τ}))`, `τ = ρ k / (μ φ)`,
//!   which HSMAC integrates, delays an event at time `t` by about `τ`, a relative error `τ/t`
//!   ([`inertia_error`]), taken at the earliest reported time (actuation, the maximum travel,
//!   full wetting);
//! - **beam dynamics**: the strip's first mode (period `T₁`, damping ratio `ζ`) driven by a
//!   load that grows like the front, `√t`, lags the quasi-static shape by `2ζ/ω₁` and carries
//!   the transient its abrupt start excites, of relative size `√(r/2π)` decaying as
//!   `e^{−2πζ/r}`, with `r = T₁ / t_load` and `t_load` the time from the liquid reaching the
//!   strip to the event. [`dynamics_error`] is their sum, the transient counted twice;
//!   against the dynamic beam over ψ = 8.3 … 500 mm²/s and ζ = 0.01 … 0.2 it bounds the
//!   measured actuation error within a factor 0.8 to 5 (docs/model.md has the table);
//! - **the fluid-conveying compression** `m_f u²`: its load fraction against buckling (the
//!   Rayleigh quotient of [`crate::beam::stability::fluid_load_fraction`]) at the event is the
//!   relative change of the travel it causes.
//!
//! `auto` runs the reduced model when every estimate is within the budget, and otherwise the
//! full model, dynamic where the dynamics estimate is over it. (The reduced dynamic strip,
//! `arc-modal`, is not yet chosen by `auto`: on the independent reference table it misses the
//! budget on events within a few dry periods of the wetting's start; docs/model.md.) An
//! explicit `reduced` always runs and lists every estimate over the budget as a warning.

use crate::beam::{modal, stability};

use super::reduced::{ReducedEvents, ReducedModel};
use super::result::{BeamModel, FlowModel, Warning};
use super::settling;
use super::spec::{BeamMode, Fidelity, ValveSpec};

/// The relative error of a quasi-static strip for an event `t_load` after the liquid reached
/// it, for a first period `period` and damping ratio `zeta`: the lag `ζ r / 2π` plus twice
/// the start-up transient `√(r/2π) e^{−2πζ/r}`, `r = period / t_load`.
pub fn dynamics_error(period: f64, t_load: f64, zeta: f64) -> f64 {
    if t_load <= 0.0 {
        return 0.0;
    }
    let r = period / t_load;
    let tau = 2.0 * std::f64::consts::PI;
    zeta * r / tau + 2.0 * (r / tau).sqrt() * (-tau * zeta / r).exp()
}

/// The start-up transient part of [`dynamics_error`], `2 √(r/2π) e^{−2πζ/r}`: what is left of
/// the strip's dynamics once its quasi-steady lag is accounted for.
pub fn transient_error(period: f64, t_load: f64, zeta: f64) -> f64 {
    if t_load <= 0.0 {
        return f64::INFINITY;
    }
    let r = period / t_load;
    let tau = 2.0 * std::f64::consts::PI;
    2.0 * (r / tau).sqrt() * (-tau * zeta / r).exp()
}

/// The relative errors of what the reduced model neglects, for one spec.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimates {
    /// Flow inertia, `τ / t`.
    pub inertia: f64,
    /// The strip's dynamics.
    pub dynamics: f64,
    /// The fluid-conveying compression.
    pub fluid_compression: f64,
    /// The first bending period of the fully wet strip, s.
    pub wet_period: f64,
    /// Whether the reduced dynamic strip is validated to the budget for these events (against
    /// the independent reference table; [`reduced_dynamic_validated`]).
    pub reduced_dynamic_validated: bool,
    /// The time the reduced dynamic strip would step, s ([`stepped_span`]).
    pub stepped_span: f64,
    /// How far the reported times move across the plausible damping ratios
    /// ([`PLAUSIBLE_DAMPING`]), relative ([`damping_spread`]).
    pub damping_spread: f64,
}

/// The damping ratios a wet paper strip plausibly has, mass- or stiffness-proportional: the
/// damping of wet paper is not measured (the catalog's 0.05 is an estimate).
pub const PLAUSIBLE_DAMPING: (f64, f64) = (0.02, 0.3);

/// How far an event `t_load` after the wetting starts moves across the plausible damping
/// ratios, relative: the lag `ζ r/2π` over the range, plus the change of the start-up
/// transient `2 √(r/2π) e^{−2πζ/r}` between its ends. For the first mode the lag `2ζ/ω₁` and
/// the decay `ζω₁` are the same whether the damping is mass- or stiffness-proportional, so
/// the estimate covers both.
pub fn damping_spread(period: f64, t_load: f64) -> f64 {
    if t_load <= 0.0 {
        return 0.0;
    }
    let (low, high) = PLAUSIBLE_DAMPING;
    let r = period / t_load;
    let lag = (high - low) * r / (2.0 * std::f64::consts::PI);
    lag + (transient_error(period, t_load, low) - transient_error(period, t_load, high)).abs()
}

/// The time the reduced dynamic strip steps, estimated from the quasi-static events: from the
/// wetting's start to the actuation when that comes before the start transient settles, and
/// three wet periods over the stop when the stop rings by more than half the budget or before
/// the settling.
fn stepped_span(spec: &ValveSpec, events: &ReducedEvents, periods: &Periods, ringing: f64) -> f64 {
    let (wet, reached, settled) = (periods.wet, periods.reached, periods.settled);
    let limit = super::arc_modal::HANDOVER_FRACTION * spec.error_budget;
    let start = events.actuation_time.filter(|t| *t < settled).map_or(0.0, |t| (t - reached).max(0.0));
    let stops_early = events.full_wet_time.is_some_and(|t| t < settled);
    let stop = if ringing > limit && (stops_early || ringing > 0.5 * spec.error_budget) { 3.0 * wet } else { 0.0 };
    (start + stop).min(spec.t_end)
}

/// The first periods of the dry and the fully wet strip, the time the liquid reaches the
/// strip and the time its start transient settles after that, computed once for a spec's
/// estimates.
struct Periods {
    wet: f64,
    dry: f64,
    reached: f64,
    settled: f64,
}

impl Periods {
    fn new(spec: &ValveSpec, model: &ReducedModel) -> Periods {
        let strip = model.strip();
        let wet = modal::first_period(&strip.profile(strip.length, 0.0));
        let dry = modal::first_period(&strip.profile(0.0, 0.0));
        let reached = model.strip_start_time();
        let limit = super::arc_modal::HANDOVER_FRACTION * spec.error_budget;
        let settled = reached + settling::settling_time(wet, spec.damping_ratio, limit);
        Periods { wet, dry, reached, settled }
    }
}

/// Dry first periods from the wetting's start before which an actuation is left to the
/// dynamic beam: earlier, the load's start excites a flexural wave that the reduced dynamic
/// strip's six moment shapes do not resolve (docs/model.md).
pub const EARLY_EVENT_PERIODS: f64 = 2.0;
/// The wet fraction of a strip fed at its tip below which its stepped response is left to the
/// dynamic beam: the moment shapes `(1 − s/L)ⁿ` resolve a shorter wet stretch at the tip
/// poorly (docs/model.md).
pub const TIP_WET_FRACTION: f64 = 0.25;
/// Dry periods before which a stepped actuation of a strip fed at its tip is left to the
/// dynamic beam.
pub const TIP_EARLY_EVENT_PERIODS: f64 = 4.0;

/// Whether the reduced dynamic strip meets the budget on the actuation of `events`: fed at
/// the clamp, an actuation at least [`EARLY_EVENT_PERIODS`] dry periods after the wetting's
/// start; fed at the tip, either after the start transient has settled (the strip is then the
/// lagged quasi-static one) or with at least [`TIP_WET_FRACTION`] of it wet and
/// [`TIP_EARLY_EVENT_PERIODS`] dry periods after the start.
pub fn reduced_dynamic_validated(spec: &ValveSpec, model: &ReducedModel, events: &ReducedEvents) -> bool {
    validated(spec, model, events, &Periods::new(spec, model))
}

/// [`reduced_dynamic_validated`] with the strip's periods.
fn validated(spec: &ValveSpec, model: &ReducedModel, events: &ReducedEvents, periods: &Periods) -> bool {
    let Some(t) = events.actuation_time.filter(|t| t.is_finite() && *t > 0.0) else { return true };
    let strip = model.strip();
    let (dry, reached, settled) = (periods.dry, periods.reached, periods.settled);
    if t - reached < EARLY_EVENT_PERIODS * dry {
        return false;
    }
    if spec.feed_side != super::spec::FeedSide::Tip {
        return true;
    }
    let resolved = model.wetted_length(t) >= TIP_WET_FRACTION * strip.length;
    t >= settled || (resolved && t - reached >= TIP_EARLY_EVENT_PERIODS * dry)
}

/// The stop's ringing relative to the largest travel: when the front reaches the end of the
/// strip while the tip still rises, the strip overshoots its final shape (in closed form,
/// [`settling::stop_overshoot`]); the quasi-static strip leaves it out.
fn stop_ringing(spec: &ValveSpec, model: &ReducedModel, events: &ReducedEvents) -> f64 {
    if !events.full_wet_time.is_some_and(|t| t.is_finite() && t <= spec.t_end) {
        return 0.0;
    }
    let strip = model.strip();
    let length = strip.length;
    let h = 1e-6 * length;
    let travel = |l: f64| model.travel(l).map(|t| t.tip);
    let (Ok(end), Ok(before)) = (travel(length), travel(length - h)) else { return 0.0 };
    let front = model.front();
    let speed = strip.front_speed(front.flux_at_front(spec.path.strip_start() + length - h));
    let rate = (end - before) / h * speed;
    if !rate.is_finite() || rate <= 0.0 {
        return 0.0;
    }
    let omega = modal::first_frequency(&strip.profile(length, 0.0));
    let (peak, _) = settling::stop_overshoot(rate, omega, 2.0 * spec.damping_ratio * omega);
    peak / events.tip_travel_max.abs().max(spec.gap)
}

/// Why the models were chosen; formatted only when shown (a sweep of a million cases never
/// formats it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reason {
    /// The requested fidelity.
    pub fidelity: Fidelity,
    /// Whether the full model runs.
    pub full: bool,
    /// Whether flow effects are over the budget.
    pub flow_needed: bool,
    /// The beam mode requested.
    pub beam_mode: BeamMode,
    /// The beam model chosen.
    pub beam: BeamModel,
    /// The error budget.
    pub budget: f64,
    /// The estimates.
    pub estimates: Estimates,
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let budget = self.budget;
        match (self.fidelity, self.full, self.flow_needed) {
            (Fidelity::Reduced, _, _) => write!(f, "reduced model requested")?,
            (Fidelity::Full, _, _) => write!(f, "full model requested")?,
            (_, false, _) if self.beam == BeamModel::ArcModal => {
                write!(f, "auto: reduced model, beam dynamics over the {budget:.0e} budget")?
            }
            (_, false, _) => write!(f, "auto: reduced model, every neglected effect within the {budget:.0e} budget")?,
            (_, true, true) => write!(f, "auto: full model, flow effects over the {budget:.0e} budget")?,
            (_, true, false) => write!(f, "auto: full model, beam dynamics over the {budget:.0e} budget")?,
        }
        let dynamic = matches!(self.beam, BeamModel::FdmDynamic | BeamModel::ArcModal);
        let strip = match (self.beam_mode, dynamic) {
            (BeamMode::Auto, true) => "; dynamic strip for the strip's inertia",
            (BeamMode::Auto, false) if self.full => "; quasi-static beam",
            (BeamMode::Auto, false) => "",
            (BeamMode::QuasiStatic, _) => "; quasi-static strip requested",
            (BeamMode::Dynamic, true) => "; dynamic strip requested",
            (BeamMode::Dynamic, false) => "; dynamic strip requested, not available under dead loads: quasi-static",
        };
        write!(f, "{strip}")?;
        let e = &self.estimates;
        write!(
            f,
            " (estimated errors: inertia {:.1e}, beam dynamics {:.1e} (first bending period {:.3e} s), fluid compression {:.1e})",
            e.inertia, e.dynamics, e.wet_period, e.fluid_compression
        )
    }
}

/// The models chosen for a spec, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelChoice {
    /// Flow model.
    pub flow: FlowModel,
    /// Beam model.
    pub beam: BeamModel,
    /// Why.
    pub reason: Reason,
    /// What the chosen model neglects beyond the budget, and settings without effect.
    pub warnings: Vec<Warning>,
    /// The estimates the choice was made from.
    pub estimates: Estimates,
}

/// The relative delay of an event at time `t` from flow inertia of time `τ`: Bosanquet's
/// column, `(ρ/φ) d(l u)/dt = P − μ l u / k`, reaches a length at `t + τ (1 − e^{−t/τ})`, a
/// relative delay of about `τ/t`; half as much again is allowed for a path of several
/// segments, each relaxing on its own.
pub fn inertia_error(tau: f64, t: f64) -> f64 {
    if tau <= 0.0 || t <= 0.0 {
        return 0.0;
    }
    // `expm1`: `1 − e^{−t/τ}` is `t/τ`, not 0, for `τ ≫ t` (an extreme porosity).
    -1.5 * tau * (-t / tau).exp_m1() / t
}

/// The inertia time `ρ k / (μ φ)` of the slowest-relaxing segment of the path, s (the
/// liquid's momentum per unit pore volume is `ρ u/φ` for the Darcy velocity `u`).
pub fn inertia_time(spec: &ValveSpec) -> f64 {
    spec.path.segments.iter().map(|s| s.medium.inertia_time()).fold(0.0, f64::max)
}

/// The reported times of `events` (actuation, maximum, full wetting), s.
fn event_times(events: &ReducedEvents) -> Vec<f64> {
    let mut times: Vec<f64> = events.actuation_time.into_iter().chain(events.full_wet_time).collect();
    if events.max_time.is_finite() && events.max_time > 0.0 {
        times.push(events.max_time);
    }
    times.retain(|t| *t > 0.0 && t.is_finite());
    times
}

/// The estimates of `spec` from the reduced model's `events`.
pub fn estimates(spec: &ValveSpec, model: &ReducedModel, events: &ReducedEvents) -> Estimates {
    let (front, strip) = (model.front(), model.strip());
    let times = event_times(events);
    let earliest = times.iter().copied().fold(f64::INFINITY, f64::min);
    let inertia = if earliest.is_finite() { inertia_error(inertia_time(spec), earliest) } else { 0.0 };
    let strip_start = spec.path.strip_start();
    let periods = Periods::new(spec, model);
    let (period, reached) = (periods.wet, periods.reached);
    let dynamics = times
        .iter()
        .filter(|t| **t > reached)
        .map(|t| dynamics_error(period, t - reached, spec.damping_ratio))
        .fold(0.0, f64::max);
    let damping_spread =
        times.iter().filter(|t| **t > reached).map(|t| damping_spread(period, t - reached)).fold(0.0, f64::max);
    let ringing = stop_ringing(spec, model, events);
    let dynamics = dynamics.max(ringing);
    let fluid_compression = times
        .iter()
        .map(|&t| {
            let s = front.position_at(t);
            // The fluid's compression alone (the dead loads are in the reduced model).
            stability::fluid_load_fraction(&strip.profile(s - strip_start, front.flux_at_front(s)))
        })
        .filter(|f| f.is_finite())
        .fold(0.0, f64::max);
    let reduced_dynamic_validated = validated(spec, model, events, &periods);
    let stepped_span = stepped_span(spec, events, &periods, ringing);
    Estimates {
        inertia,
        dynamics,
        fluid_compression,
        wet_period: period,
        reduced_dynamic_validated,
        stepped_span,
        damping_spread,
    }
}

/// The neglected effects of `estimates` over `budget`, as warnings.
fn neglected(estimates: &Estimates, budget: f64, beam_too: bool) -> Vec<Warning> {
    let mut out = Vec::new();
    let mut add = |code: &'static str, what: &str, e: f64| {
        if e > budget {
            out.push(Warning {
                code,
                message: format!(
                    "{what} is neglected, with an estimated relative error of {e:.2e} (budget {budget:.0e})"
                ),
                estimated_error: Some(e),
            });
        }
    };
    add("inertia-neglected", "flow inertia", estimates.inertia);
    add("fluid-compression-neglected", "the fluid-conveying compression", estimates.fluid_compression);
    if beam_too {
        add("dynamics-neglected", "the strip's inertia (beam dynamics)", estimates.dynamics);
    }
    out
}

/// The models for `spec`, from the estimates of its reduced events.
///
/// `auto` runs the reduced model unless an estimate is over the budget, and otherwise the full
/// model, dynamic where the dynamics estimate is over it. An explicit `reduced` is
/// quasi-static unless `beam_mode = "dynamic"` asks for the reduced dynamic strip (unloaded
/// strips only, for now).
pub fn choose(spec: &ValveSpec, estimates: Estimates) -> ModelChoice {
    let budget = spec.error_budget;
    let flow_needed = estimates.inertia > budget || estimates.fluid_compression > budget;
    let dynamic_needed = estimates.dynamics > budget;
    let full = match spec.fidelity {
        Fidelity::Reduced => false,
        Fidelity::Full => true,
        Fidelity::Auto => flow_needed,
    };
    // The reduced dynamic strip takes no dead loads yet; `auto` runs it where it is validated
    // (docs/model.md), and the dynamic beam elsewhere.
    let weight = spec.orientation();
    let loaded = weight.across != 0.0 || weight.along != 0.0 || spec.axial_tension != 0.0;
    let auto_reduced_dynamic = spec.fidelity == Fidelity::Auto
        && spec.beam_mode != BeamMode::QuasiStatic
        && !flow_needed
        && dynamic_needed
        && !loaded
        && estimates.reduced_dynamic_validated;
    let reduced_dynamic = !full && !loaded && (spec.beam_mode == BeamMode::Dynamic || auto_reduced_dynamic);
    let full = full || (spec.fidelity == Fidelity::Auto && dynamic_needed && !auto_reduced_dynamic);
    let dynamic = match spec.beam_mode {
        BeamMode::Dynamic => true,
        BeamMode::QuasiStatic => false,
        BeamMode::Auto => dynamic_needed,
    };
    let (flow, beam) = match (full, dynamic) {
        (false, true) if reduced_dynamic => (FlowModel::WashburnExact, BeamModel::ArcModal),
        (false, _) => (FlowModel::WashburnExact, BeamModel::ArcExact),
        (true, true) => (FlowModel::Hsmac, BeamModel::FdmDynamic),
        (true, false) => (FlowModel::Hsmac, BeamModel::FdmQuasiStatic),
    };
    let neglected_flow = if full { Estimates { inertia: 0.0, fluid_compression: 0.0, ..estimates } } else { estimates };
    let mut warnings = neglected(&neglected_flow, budget, beam != BeamModel::FdmDynamic && beam != BeamModel::ArcModal);
    if !full && spec.beam_mode == BeamMode::Dynamic && loaded {
        warnings.push(Warning {
            code: "beam-mode-ignored",
            message: "beam_mode = \"dynamic\" has no effect here: the reduced dynamic strip takes no dead loads (weight, axial force) yet, so the reduced model's strip is quasi-static; fidelity = \"full\" has the dynamic beam".into(),
            estimated_error: None,
        });
    }
    if estimates.damping_spread > budget {
        let (low, high) = PLAUSIBLE_DAMPING;
        warnings.push(Warning {
            code: "damping-sensitive",
            message: format!("the reported times move by up to {:.1e} (relative) across the plausible damping ratios {low}-{high} of wet paper, mass- or stiffness-proportional (budget {budget:.0e}); the damping ratio ({}) is an estimate: measure it, or give [robustness] \"solver.damping_ratio\" a spread", estimates.damping_spread, spec.damping_ratio),
            estimated_error: Some(estimates.damping_spread),
        });
    }
    if beam == BeamModel::ArcModal && !estimates.reduced_dynamic_validated {
        warnings.push(Warning {
            code: "dynamics-unvalidated",
            message: format!("the reduced dynamic strip is validated to the budget only for actuations at least {EARLY_EVENT_PERIODS} dry periods after the wetting starts (and, fed at the tip, once the start transient has settled, or four dry periods in with a quarter of the strip wet); this actuation is earlier, so its time may be off by more than the {budget:.0e} budget (up to 2.5e-2 on the reference table): fidelity = \"full\" runs the dynamic beam"),
            estimated_error: None,
        });
    }
    let reason =
        Reason { fidelity: spec.fidelity, full, flow_needed, beam_mode: spec.beam_mode, beam, budget, estimates };
    ModelChoice { flow, beam, reason, warnings, estimates }
}
