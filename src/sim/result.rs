//! Typed results of a valve simulation: small, cheap to stream from many runs. Every failure
//! is a typed variant carrying the solver's counters; [`Status::name`] and [`Status::kind`]
//! are the machine names of the output contract.

use crate::flow::hsmac::FlowFailure;
use crate::numerics::Termination;

/// Why a beam solve failed.
#[derive(Debug, Clone, PartialEq)]
pub enum BeamFailure {
    /// The finite-difference system has a zero pivot at this row.
    Singular {
        /// The row.
        row: usize,
    },
    /// Newton's method on the quasi-static strip did not converge.
    Newton {
        /// How it ended.
        termination: Termination,
        /// Iterations taken.
        iterations: usize,
        /// Largest rotation update left, rad.
        residual: f64,
    },
    /// The dead-load moment iteration of the dynamic beam's initial state did not converge.
    InitialShape {
        /// Iterations taken.
        iterations: usize,
        /// Root-mean-square change of the deflection in the last, m.
        change: f64,
    },
    /// The dynamic beam's step budget ran out.
    StepBudget {
        /// Steps taken.
        steps: u64,
    },
    /// The dynamic beam's tip travel, interpolated between steps, passed the strip's length: its
    /// rates no longer belong to its shape.
    Diverged {
        /// The interpolated travel, m.
        travel: f64,
        /// The strip's length, m.
        length: f64,
    },
}

/// Which event an event finder was refining.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// The first time the tip travel reaches the gap.
    Actuation,
    /// The largest tip travel.
    MaximumTravel,
}

impl Event {
    /// Machine name.
    pub fn name(self) -> &'static str {
        match self {
            Event::Actuation => "actuation",
            Event::MaximumTravel => "maximum-travel",
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Every solver and event finder converged.
    Ok,
    /// The flow solver failed.
    Flow(FlowFailure),
    /// A beam solve failed.
    Beam {
        /// What failed.
        failure: BeamFailure,
        /// Simulated time, s.
        time: f64,
    },
    /// An event finder stopped before its tolerance.
    Event {
        /// The event.
        event: Event,
        /// How the finder ended.
        termination: Termination,
        /// Iterations taken.
        iterations: usize,
        /// Simulated time near the event, s.
        time: f64,
    },
    /// The beam lost stability (buckling of the cantilever).
    Unstable {
        /// The largest compression reached, N.
        load: f64,
        /// The critical compression estimated for it, N (NaN where not known).
        critical: f64,
        /// Simulated time, s.
        time: f64,
    },
}

impl Status {
    /// Machine name: "ok", "not-converged" or "unstable".
    pub fn name(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Unstable { .. } => "unstable",
            _ => "not-converged",
        }
    }

    /// Machine name of the failure: "flow-pressure", "flow-front", "flow-non-finite",
    /// "flow-step-budget", "beam-singular", "beam-newton", "beam-initial-shape",
    /// "beam-step-budget", "beam-diverged", "event-actuation", "event-maximum-travel", "buckling";
    /// none for ok.
    pub fn kind(&self) -> Option<&'static str> {
        Some(match self {
            Status::Ok => return None,
            Status::Flow(FlowFailure::PressureNotConverged { .. }) => "flow-pressure",
            Status::Flow(FlowFailure::FrontNotConverged { .. }) => "flow-front",
            Status::Flow(FlowFailure::NonFinite { .. }) => "flow-non-finite",
            Status::Flow(FlowFailure::StepLimit { .. }) => "flow-step-budget",
            Status::Beam { failure: BeamFailure::Singular { .. }, .. } => "beam-singular",
            Status::Beam { failure: BeamFailure::Newton { .. }, .. } => "beam-newton",
            Status::Beam { failure: BeamFailure::InitialShape { .. }, .. } => "beam-initial-shape",
            Status::Beam { failure: BeamFailure::StepBudget { .. }, .. } => "beam-step-budget",
            Status::Beam { failure: BeamFailure::Diverged { .. }, .. } => "beam-diverged",
            Status::Event { event: Event::Actuation, .. } => "event-actuation",
            Status::Event { event: Event::MaximumTravel, .. } => "event-maximum-travel",
            Status::Unstable { .. } => "buckling",
        })
    }

    /// Whether the numbers of the run can be trusted.
    pub fn is_ok(&self) -> bool {
        matches!(self, Status::Ok)
    }

    /// A one-line description of a failed status, with its counters.
    pub fn detail(&self) -> Option<String> {
        Some(match self {
            Status::Ok => return None,
            Status::Flow(f) => flow_detail(f),
            Status::Beam { failure, time } => format!("{} at t = {time:.6} s", beam_detail(failure)),
            Status::Event { event, termination, iterations, time } => format!(
                "the {} finder stopped ({}) after {iterations} iterations near t = {time:.6} s",
                event.name(),
                termination.name()
            ),
            Status::Unstable { load, critical, time } => format!(
                "buckling: compressive load {load:.6e} N reached the critical {critical:.6e} N at t = {time:.6} s"
            ),
        })
    }
}

fn flow_detail(f: &FlowFailure) -> String {
    match f {
        FlowFailure::PressureNotConverged { residual, sweeps, time } => format!(
            "HSMAC pressure correction did not converge in {sweeps} sweeps at t = {time:.6} s (residual {residual:.3e})"
        ),
        FlowFailure::FrontNotConverged { residual, termination, time } => format!(
            "implicit front volume did not converge ({}) at t = {time:.6} s (residual {residual:.3e})",
            termination.name()
        ),
        FlowFailure::NonFinite { time } => format!("flow produced a non-finite value at t = {time:.6} s"),
        FlowFailure::StepLimit { steps, time } => {
            format!("flow step budget ({steps} steps) ran out at t = {time:.6} s; raise t_end_s or coarsen cells")
        }
    }
}

fn beam_detail(f: &BeamFailure) -> String {
    match f {
        BeamFailure::Singular { row } => format!("beam factorisation hit a zero pivot at row {row}"),
        BeamFailure::Newton { termination, iterations, residual } => format!(
            "quasi-static strip Newton did not converge ({}, {iterations} iterations, update {residual:.3e} rad)",
            termination.name()
        ),
        BeamFailure::InitialShape { iterations, change } => format!(
            "the dynamic beam's lagged dead-load moment did not converge in {iterations} passes (its last moved the \
             deflection by {change:.3e} m): the strip's weight outweighs its bending stiffness, beyond the linear \
             beam's range (use beam_mode = \"quasi-static\")"
        ),
        BeamFailure::StepBudget { steps } => format!("dynamic beam step budget ({steps} steps) ran out"),
        BeamFailure::Diverged { travel, length } => format!(
            "the dynamic beam's tip travel reached {travel:.3e} m between steps, past the strip's length {length:.3e} m: \
             its rates no longer belong to its shape (use beam_mode = \"quasi-static\")"
        ),
    }
}

/// Something a user should know about a run that did finish: a neglected effect with its
/// estimated error, a setting that had no effect, a front that stalls.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Machine name, e.g. "inertia-neglected" (the README lists them all).
    pub code: &'static str,
    /// What it means for this run.
    pub message: String,
    /// The estimated relative error of the affected numbers, where there is one.
    pub estimated_error: Option<f64>,
}

/// The flow model that ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowModel {
    /// Closed-form sharp-front Lucas–Washburn on the path.
    WashburnExact,
    /// The HSMAC finite-volume solver.
    Hsmac,
}

impl FlowModel {
    /// Name in results: "washburn-exact" or "hsmac".
    pub fn name(self) -> &'static str {
        match self {
            FlowModel::WashburnExact => "washburn-exact",
            FlowModel::Hsmac => "hsmac",
        }
    }

    /// The fidelity this flow model belongs to: "reduced" (the exact front, with either the
    /// quasi-static or the dynamic reduced strip) or "full".
    pub fn fidelity(self) -> &'static str {
        match self {
            FlowModel::WashburnExact => "reduced",
            FlowModel::Hsmac => "full",
        }
    }
}

/// The beam model that ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamModel {
    /// The exact quasi-static strip: arcs, or the finite-difference elastica under loads.
    ArcExact,
    /// The quasi-static strip coupled to HSMAC (the fluid-conveying load included).
    FdmQuasiStatic,
    /// Finite-difference beam, HHT-α dynamics.
    FdmDynamic,
    /// The reduced dynamic strip: the exact arcs plus the strip's inertia in a geometrically
    /// exact Ritz model of a few degrees of freedom ([`crate::sim::arc_modal`]).
    ArcModal,
}

impl BeamModel {
    /// Name in results.
    pub fn name(self) -> &'static str {
        match self {
            BeamModel::ArcExact => "arc-exact",
            BeamModel::FdmQuasiStatic => "fdm-quasi-static",
            BeamModel::FdmDynamic => "fdm-dynamic",
            BeamModel::ArcModal => "arc-modal",
        }
    }
}

/// Work counters of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Counters {
    /// Time steps of the flow solver (0 for the closed form).
    pub steps: u64,
    /// HSMAC sweeps summed over all pressure corrections (0 when every correction is the
    /// flux-consistent line solution).
    pub pressure_iterations: u64,
    /// Pressure corrections solved (one per implicit front iterate).
    pub pressure_corrections: u64,
    /// Largest divergence residual left after the pressure correction, 1/s.
    pub max_divergence: f64,
    /// Beam solves (shape evaluations of the quasi-static strip, or dynamic steps).
    pub beam_solves: u64,
    /// Iterations of the event finders.
    pub event_iterations: u64,
    /// Time steps taken (accepted) by a dynamic strip: the full model's dynamic beam or the
    /// reduced dynamic strip (0 for a quasi-static one).
    pub dynamic_steps: u64,
    /// Time steps rejected by the error control of a dynamic strip.
    pub rejected_steps: u64,
}

/// The outcome of one valve simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// How the run ended.
    pub status: Status,
    /// Whether the tip's facing corner reached the gap by `t_end`.
    pub closes: bool,
    /// First time the tip's facing corner reaches the gap, s.
    pub actuation_time: Option<f64>,
    /// Largest travel of the tip's facing corner up to `t_end` (or up to actuation when
    /// stopped there), m.
    pub tip_travel_max: f64,
    /// Largest travel of the tip's mid-plane, over the same span, m.
    pub midplane_travel_max: f64,
    /// Time at which the whole path is wet, s, if by `t_end`.
    pub full_wet_time: Option<f64>,
    /// Liquid held by the wetted paper (channels included) at actuation, m³.
    pub uptake_at_actuation: Option<f64>,
    /// Stress-free curvature of the fully wet laminate, 1/m.
    pub curvature_wet: f64,
    /// Flow model that ran.
    pub flow_model: FlowModel,
    /// Beam model that ran.
    pub beam_model: BeamModel,
    /// Why these models were chosen (formatted when shown).
    pub fidelity_reason: super::choice::Reason,
    /// What the user should know (empty when there is nothing to say).
    pub warnings: Vec<Warning>,
    /// Work done.
    pub counters: Counters,
    /// Wall time of the solve, s.
    pub wall_time: f64,
    /// Whether the run stopped at actuation (maximum travel and wetting only up to then).
    pub stopped_at_actuation: bool,
    /// The sample's balance: its exhaustion, its margin at actuation and the evaporation.
    pub sample: super::sample::SampleUse,
}

impl RunResult {
    /// The status detail of the output contract: the failure's, with its counters, and for a
    /// dynamic strip the time steps it took and the ones its error control rejected.
    pub fn status_detail(&self) -> Option<String> {
        let steps = matches!(self.beam_model, BeamModel::FdmDynamic | BeamModel::ArcModal).then(|| {
            format!(
                "dynamic strip: {} time steps taken, {} rejected by the error control",
                self.counters.dynamic_steps, self.counters.rejected_steps
            )
        });
        match (self.status.detail(), steps) {
            (Some(failure), Some(steps)) => Some(format!("{failure}; {steps}")),
            (failure, steps) => failure.or(steps),
        }
    }
}

/// One sample of the time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesRow {
    /// Time, s.
    pub time: f64,
    /// Front position along the whole path, m.
    pub front_position: f64,
    /// Wetted length of the strip, m.
    pub wetted_length: f64,
    /// Travel of the tip's facing corner toward the tape side, m.
    pub tip_travel: f64,
    /// Travel of the strip point at the wetting front, m.
    pub front_point_travel: f64,
    /// Travel of the tip's mid-plane, m.
    pub midplane_travel: f64,
}
