//! Work estimates made before a run starts, so that a run too large for the machine is refused
//! up front with the estimate, the limit and the setting to change, instead of running for an
//! hour or running out of memory.
//!
//! Work is counted in *node-steps*: one node of one banded beam solve (about 0.1 µs on the
//! reference machine, 2 cores of a CI runner). The other costs are converted to that unit:
//! a flow step with the line predictor costs about 4, one HSMAC sweep over a cell 0.04. The
//! counts are those of the solvers: the HSMAC front crosses at most `max_cell_fraction` of a
//! cell per step (about 3 steps per cell in practice), the quasi-static beam is re-solved every
//! 1 % of the strip and for the event refinements (about 400 solves), the dynamic beam takes 40
//! steps per first period of the strip's fastest state (dry) over the wetting and a 40-period
//! ring-down. Recorded outputs (series, fields) are bounded by the memory they need.

use super::choice::ModelChoice;
use super::result::{BeamModel, FlowModel};
use super::spec::ValveSpec;
use super::strip::StripModel;
use crate::beam::modal;

/// Estimated seconds per node-step on the reference machine.
pub const SECONDS_PER_NODE_STEP: f64 = 1.2e-7;
/// Largest memory the recorded outputs of one run may take, bytes.
pub const MAX_OUTPUT_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;
/// Default of `[solver] max_work`, node-steps (about two minutes).
pub const DEFAULT_MAX_WORK: f64 = 1e9;

/// What a run will record besides its result.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OutputSize {
    /// Series samples.
    pub series_samples: usize,
    /// Field snapshots (each one row per flow cell).
    pub field_times: usize,
    /// Strip frames (each about 100 bytes per beam node).
    pub frames: usize,
}

/// A run refused before it started.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BudgetExceeded {
    /// The solver work is over `[solver] max_work`.
    #[error(
        "this run needs about {estimate:.2e} node-steps ({what}; about {seconds:.0} s), over the limit of {limit:.2e} node-steps set by [solver] max_work; {advice}"
    )]
    Work {
        /// The estimate, node-steps.
        estimate: f64,
        /// The limit, node-steps.
        limit: f64,
        /// Estimated wall time, s.
        seconds: f64,
        /// Where the work goes.
        what: String,
        /// Which setting to change.
        advice: String,
    },
    /// The recorded outputs would not fit in memory.
    #[error(
        "the requested output needs about {megabytes:.0} MB in memory, over the limit of {limit_megabytes:.0} MB; {advice}"
    )]
    Output {
        /// Estimate, MB.
        megabytes: f64,
        /// Limit, MB.
        limit_megabytes: f64,
        /// Which setting to change.
        advice: String,
    },
}

/// Estimated work of `spec` run with `choice`, node-steps, and what dominates it.
pub fn estimate(spec: &ValveSpec, choice: &ModelChoice, reduced_loaded: bool) -> (f64, String, String) {
    let nodes = spec.beam_nodes as f64;
    if choice.beam == BeamModel::ArcModal {
        let steps = arc_modal_steps(spec);
        let what = format!("{steps:.1e} steps of the reduced dynamic strip");
        return (steps * ARC_MODAL_STEP_WORK, what, "lower [solver] t_end_s or raise [solver] damping_ratio".into());
    }
    if choice.flow == FlowModel::WashburnExact {
        let work = if reduced_loaded { 1000.0 * nodes * 3.0 } else { 1e3 };
        return (work, "reduced model".into(), "lower [solver] beam_nodes".into());
    }
    let grid_cells = crate::flow::grid::Grid::new(&spec.path, spec.cells).cells.len() as f64;
    let steps = 3.0 * grid_cells / (2.0 * spec.hsmac.max_cell_fraction);
    let flow = if spec.hsmac.predictor { 4.0 * steps } else { 0.04 * steps * 6.0 * grid_cells * grid_cells };
    let beam = match choice.beam {
        BeamModel::FdmDynamic => dynamic_steps(spec) * nodes,
        _ => 400.0 * nodes * if StripModel::new(spec).has_dead_loads() { 4.0 } else { 2.0 },
    };
    if flow > beam {
        (flow + beam, format!("{steps:.1e} HSMAC steps on {grid_cells:.0} cells"), "lower [solver] cells".into())
    } else {
        let what = format!("{:.1e} beam solves of {nodes:.0} nodes", beam / nodes);
        (flow + beam, what, "lower [solver] beam_nodes or t_end_s".into())
    }
}

/// Work of one step of the reduced dynamic strip, node-steps (about 100 µs: five evaluations
/// of the Ritz strip and the static states; measured on the seed strip at ψ = 200, 30 and
/// 8.3 mm²/s, 10 000–16 000 steps in 1.1–1.8 s).
pub const ARC_MODAL_STEP_WORK: f64 = 800.0;

/// Steps of the reduced dynamic strip: about 240 per wet period over the transient (its decay
/// to the hand-over, `ln(1e5)/(ζ ω₁)`, or the wetting if shorter) plus eight periods.
fn arc_modal_steps(spec: &ValveSpec) -> f64 {
    let strip = StripModel::new(spec);
    let slow = modal::first_period(&strip.profile(strip.length, 0.0));
    let front = crate::flow::WashburnPath::new(&spec.path, spec.inlet_pressure);
    let start = front.time_at(spec.path.strip_start()).min(spec.t_end);
    let end = front.full_wet_time().min(spec.t_end);
    let omega = 2.0 * std::f64::consts::PI / slow;
    let decay = 1e5f64.ln() / (spec.damping_ratio.max(1e-3) * omega);
    240.0 * (decay.min((end - start).max(0.0)) + 8.0 * slow) / slow
}

/// Dynamic beam steps: 40 per period of the dry strip over the wetting, and the ring-down.
fn dynamic_steps(spec: &ValveSpec) -> f64 {
    let strip = StripModel::new(spec);
    let fastest = modal::first_period(&strip.profile(0.0, 0.0));
    let slowest = modal::first_period(&strip.profile(strip.length, 0.0));
    let front = crate::flow::WashburnPath::new(&spec.path, spec.inlet_pressure);
    let start = front.time_at(spec.path.strip_start()).min(spec.t_end);
    let end = front.full_wet_time().min(spec.t_end);
    40.0 * (end - start).max(0.0) / fastest + 40.0 * 40.0 * slowest / fastest
}

/// Refuse `spec` with `choice` if its work or its outputs are over the limits.
pub fn check(
    spec: &ValveSpec,
    choice: &ModelChoice,
    reduced_loaded: bool,
    output: OutputSize,
) -> Result<f64, BudgetExceeded> {
    let (work, what, advice) = estimate(spec, choice, reduced_loaded);
    if work > spec.max_work {
        let seconds = work * SECONDS_PER_NODE_STEP;
        return Err(BudgetExceeded::Work { estimate: work, limit: spec.max_work, seconds, what, advice });
    }
    let cells = if output.field_times > 0 {
        crate::flow::grid::Grid::new(&spec.path, spec.cells).cells.len() as f64
    } else {
        0.0
    };
    let bytes = output.series_samples as f64 * 160.0
        + output.field_times as f64 * cells * 160.0
        + output.frames as f64 * spec.beam_nodes as f64 * 120.0;
    if bytes > MAX_OUTPUT_BYTES {
        let advice = if output.series_samples as f64 * 160.0 > 0.5 * bytes {
            "lower --series-samples".to_string()
        } else if output.frames as f64 * spec.beam_nodes as f64 * 120.0 > 0.5 * bytes {
            "ask for fewer frames (--vtk-every, --vtk-frames) or lower [solver] beam_nodes".to_string()
        } else {
            "ask for fewer --field-times or lower [solver] cells".to_string()
        };
        return Err(BudgetExceeded::Output { megabytes: bytes / 1e6, limit_megabytes: MAX_OUTPUT_BYTES / 1e6, advice });
    }
    Ok(work)
}
