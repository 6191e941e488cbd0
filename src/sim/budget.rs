//! Work estimates made before a run starts, so that a run too large for the machine is refused
//! up front with the estimate, the limit and the setting to change, instead of running for an
//! hour or running out of memory.
//!
//! Work is counted in *node-steps*: one node of one banded beam solve (about 0.1 µs on the
//! reference machine, 2 cores of a CI runner; [`estimated_seconds`] converts work to time with
//! a constant per model family, measured). The other costs are converted to that unit:
//! a flow step with the line predictor costs about 4, one HSMAC sweep over a cell 0.04. The
//! counts are those of the solvers: the HSMAC front crosses at most `max_cell_fraction` of a
//! cell per step (about 3 steps per cell in practice), the quasi-static beam is re-solved every
//! 1 % of the strip and for the event refinements (about 400 solves), the dynamic beam takes
//! about 30 steps per first period of the strip's fastest state (dry) while the vibration the
//! wetting starts decays, and a few hundred more ([`dynamic_steps`]). Recorded outputs (series,
//! fields) are bounded by the memory they need.

use super::choice::ModelChoice;
use super::result::{BeamModel, FlowModel};
use super::spec::ValveSpec;
use super::strip::StripModel;
use crate::beam::modal;

/// Seconds per node-step of the reduced model (closed-form front and arcs, or the elastica under
/// dead loads), of the full model with the quasi-static beam, and of the full model with the
/// dynamic beam: measured wall time over estimated work, planning included, by
/// `cargo run --release --example cost_calibration` on this project's machine (2 cores shared
/// by four developers, release build, 2026-12-18). It measured, in s per node-step: the seed
/// valve 5.0e-8 (reduced, unloaded, 1.26 µs a run), tip-fed through a 40 mm channel 3.2e-8,
/// under gravity (the elastica) 5.0e-8; full quasi-static 9.6e-8 and 9.5e-8; full dynamic
/// (remeasured once its steps came under error control) 4.9e-8 and 1.23e-7 (the seed valve to
/// 4 s, and at gap 0.5 mm to 2 s: 30 and 74 ms). Each constant is the mean of its family's
/// cases, each case the fastest of three
/// runs (a loaded machine measured up to 1.6 times slower). The conversion is
/// [`estimated_seconds`]; nothing else multiplies work by a time.
pub const SECONDS_PER_NODE_STEP_REDUCED: f64 = 4.4e-8;
/// Seconds per node-step of the reduced dynamic strip, whose step counts
/// [`ARC_MODAL_STEP_WORK`] node-steps (calibrated there).
pub const SECONDS_PER_NODE_STEP_REDUCED_DYNAMIC: f64 = 1.25e-7;
/// See [`SECONDS_PER_NODE_STEP_REDUCED`].
pub const SECONDS_PER_NODE_STEP_QUASI_STATIC: f64 = 9.6e-8;
/// See [`SECONDS_PER_NODE_STEP_REDUCED`].
pub const SECONDS_PER_NODE_STEP_DYNAMIC: f64 = 8.6e-8;
/// Largest memory the recorded outputs of one run may take, bytes.
pub const MAX_OUTPUT_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;
/// Default of `[solver] max_work`, node-steps (about 100 s of the full model).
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

/// The model families whose time per node-step differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CostModel {
    /// The closed-form front (any beam model on it).
    Reduced,
    /// The closed-form front with the reduced dynamic strip.
    ReducedDynamic,
    /// HSMAC with a quasi-static beam.
    FullQuasiStatic,
    /// HSMAC with the dynamic finite-difference beam.
    FullDynamic,
}

impl CostModel {
    /// The family of a run of `flow` and `beam`.
    pub fn of(flow: FlowModel, beam: BeamModel) -> CostModel {
        match (flow, beam) {
            (FlowModel::WashburnExact, BeamModel::ArcModal) => CostModel::ReducedDynamic,
            (FlowModel::WashburnExact, _) => CostModel::Reduced,
            (_, BeamModel::FdmDynamic) => CostModel::FullDynamic,
            _ => CostModel::FullQuasiStatic,
        }
    }

    /// Seconds per node-step.
    pub fn seconds_per_node_step(self) -> f64 {
        match self {
            CostModel::Reduced => SECONDS_PER_NODE_STEP_REDUCED,
            CostModel::ReducedDynamic => SECONDS_PER_NODE_STEP_REDUCED_DYNAMIC,
            CostModel::FullQuasiStatic => SECONDS_PER_NODE_STEP_QUASI_STATIC,
            CostModel::FullDynamic => SECONDS_PER_NODE_STEP_DYNAMIC,
        }
    }
}

/// Estimated wall time of `work` node-steps of a run of `flow` and `beam` on one core, s.
pub fn estimated_seconds(work: f64, flow: FlowModel, beam: BeamModel) -> f64 {
    work * CostModel::of(flow, beam).seconds_per_node_step()
}

/// Estimated work of `spec` run with `choice`, node-steps, and what dominates it.
pub fn estimate(spec: &ValveSpec, choice: &ModelChoice, reduced_loaded: bool) -> (f64, String, String) {
    let nodes = spec.beam_nodes as f64;
    if choice.beam == BeamModel::ArcModal {
        let steps = arc_modal_steps(spec, choice.estimates.stepped_span);
        let what = format!("{steps:.1e} steps of the reduced dynamic strip");
        return (
            25.0 + steps * ARC_MODAL_STEP_WORK,
            what,
            "lower [solver] t_end_s or raise [solver] damping_ratio".into(),
        );
    }
    if choice.flow == FlowModel::WashburnExact {
        // Unloaded, the closed forms: the time of about 25 node-steps (1.3 µs measured). Loaded,
        // about 55 elastica solves (the travel's interpolant, the events' refinement and the
        // head) of a few Newton steps over the nodes: 6-10 ms measured on the seed.
        let work = if reduced_loaded { 250.0 * nodes * 3.0 } else { 25.0 };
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

/// Work of one estimated step of the reduced dynamic strip ([`arc_modal_steps`]), node-steps:
/// calibrated on the 44 arc-modal cases of issue 18's 200-case grid over the seed valve. At the
/// linearised strip's tolerance of `1e-9 L` their share of the grid's CPU time is about 1.9 s
/// (`/usr/bin/time bmac sweep run --threads 2`: 3.47 s of CPU in all, split by the cases' own
/// `wall_time_s`; 2026-12-18 20:06 UTC), against 0.85 s the same way at `1e-8 L` (and 46 here
/// then): 46 × 2.25. A real step of the linearised strip costs about 12 µs tried (valve A: 2 376
/// steps and 1 204 rejections in 44 ms of CPU); the estimated 400 steps a wet period
/// overcount the later wet periods and undercount the wetting's start (the seed at 0.5 mm:
/// 1 224 in its first 0.8 wet period).
pub const ARC_MODAL_STEP_WORK: f64 = 104.0;

/// Steps of the reduced dynamic strip: about 400 per wet period of the time it steps (the
/// wetting's start is stepped finely; measured 364 on the seed at 0.5 mm and 1 184 on valve A
/// of issue 18), at least 100 when it steps at all.
fn arc_modal_steps(spec: &ValveSpec, span: f64) -> f64 {
    if span <= 0.0 {
        return 0.0;
    }
    let strip = StripModel::new(spec);
    let slow = modal::first_period(&strip.profile(strip.length, 0.0));
    (400.0 * span / slow).max(100.0)
}

/// Dynamic beam steps ([`super::dynamic`]): about 30 per period of the dry strip while the
/// vibration the wetting starts decays to the hand-over (`ln(4000)/(ζ ω₁)` at the
/// mass-proportional damping's decay rate, or the wetting if shorter; measured 22–30 on the
/// clamp-fed seed strip and the 20.26 mm strip of issue 18, far fewer on tip-fed strips), the
/// quasi-static steps (a hundred over the wetting) and the dynamic stretch at full wetting.
fn dynamic_steps(spec: &ValveSpec) -> f64 {
    let strip = StripModel::new(spec);
    let fastest = modal::first_period(&strip.profile(0.0, 0.0));
    let omega = modal::first_frequency(&strip.profile(strip.length, 0.0));
    let front = crate::flow::WashburnPath::new(&spec.path, spec.inlet_pressure);
    let start = front.time_at(spec.path.strip_start()).min(spec.t_end);
    let end = front.full_wet_time().min(spec.t_end);
    let decay = 4000f64.ln() / (spec.damping_ratio.max(1e-3) * omega);
    30.0 * decay.min((end - start).max(0.0)) / fastest + 2.0 * super::dynamic::STEPS_PER_PERIOD + 130.0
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
        let seconds = estimated_seconds(work, choice.flow, choice.beam);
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
