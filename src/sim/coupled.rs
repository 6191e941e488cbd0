//! What the two beam modes of the full model share: the flow inputs of a spec, the outcome of a
//! coupled run, and the series rows built from the flow and the strip's travel.

use crate::flow::grid::Grid;
use crate::flow::hsmac::{FlowConditions, FlowSnapshot};
use crate::flow::run::{FlowEnd, FlowInputs, FlowRun};

use super::frames::StripFrame;
use super::reduced::Travel;
use super::result::{BeamModel, SeriesRow, Status};
use super::spec::ValveSpec;

/// The coupled model re-solves the quasi-static beam when the wetted length moved by this
/// fraction of the strip (events are refined by exact solves regardless).
pub const RESOLVE_FRACTION: f64 = 0.01;

/// Options of a coupled run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoupledOptions {
    /// Stop at actuation (the maximum travel is then the largest up to actuation).
    pub stop_at_actuation: bool,
    /// Times of series rows to record, s.
    pub series_times: Vec<f64>,
    /// Times of flow fields to record, s.
    pub field_times: Vec<f64>,
    /// Times of strip frames to record, s.
    pub frame_times: Vec<f64>,
    /// Record a frame at the actuation time too.
    pub frame_at_actuation: bool,
}

/// The outcome of a coupled run.
#[derive(Debug, Clone)]
pub struct CoupledRun {
    /// The flow.
    pub flow: FlowRun,
    /// How the run ended (flow, beam or event failure).
    pub status: Status,
    /// Beam model used.
    pub beam_model: BeamModel,
    /// First time the tip's facing corner reached the gap, s.
    pub actuation_time: Option<f64>,
    /// Largest travel of the tip's facing corner, m.
    pub tip_travel_max: f64,
    /// Largest travel of the tip's mid-plane, m.
    pub midplane_travel_max: f64,
    /// Whether the run stopped at actuation.
    pub stopped_at_actuation: bool,
    /// Beam solves (or dynamic steps).
    pub beam_solves: u64,
    /// Iterations of the event refinements.
    pub event_iterations: u64,
    /// Series rows at the requested times.
    pub series: Vec<SeriesRow>,
    /// Strip frames at the requested times.
    pub frames: Vec<StripFrame>,
}

impl CoupledRun {
    /// A run of `beam_model` over `flow` ending with `status`, before any event was found.
    pub fn new(flow: FlowRun, status: Status, beam_model: BeamModel) -> CoupledRun {
        CoupledRun {
            flow,
            status,
            beam_model,
            actuation_time: None,
            tip_travel_max: f64::NAN,
            midplane_travel_max: f64::NAN,
            stopped_at_actuation: false,
            beam_solves: 0,
            event_iterations: 0,
            series: Vec::new(),
            frames: Vec::new(),
        }
    }
}

/// The grid of `spec`'s flow.
pub fn flow_grid(spec: &ValveSpec) -> Grid {
    Grid::new(&spec.path, spec.cells)
}

/// The flow conditions of `spec`.
pub fn flow_conditions(spec: &ValveSpec) -> FlowConditions {
    FlowConditions {
        sample_volume: spec.sample_volume,
        viscosity: spec.laminate.fluid.viscosity,
        density: spec.laminate.fluid.density,
        inlet_pressure: spec.inlet_pressure,
    }
}

/// The flow inputs of `spec` on `grid`.
pub fn flow_inputs<'a>(spec: &ValveSpec, grid: &'a Grid, field_times: &'a [f64]) -> FlowInputs<'a> {
    let strip = super::strip::StripModel::new(spec);
    let extra = super::head::profile(spec, &strip, &crate::beam::statics::StaticSolver::new(spec.beam_nodes));
    FlowInputs {
        grid,
        conditions: flow_conditions(spec),
        settings: spec.hsmac,
        t_end: spec.t_end,
        field_times,
        strip_head: extra.map(|e| (e, spec.path.strip_start())),
    }
}

/// The status of a flow run's end (an observer's own failure passes through).
pub fn flow_status(end: FlowEnd<Status>) -> Status {
    match end {
        FlowEnd::Finished | FlowEnd::Stopped => Status::Ok,
        FlowEnd::Failed(f) => Status::Flow(f),
        FlowEnd::Observer(s) => s,
    }
}

/// Wetted strip length for a front at path position `front`.
pub fn wetted(spec: &ValveSpec, front: f64) -> f64 {
    (front - spec.path.strip_start()).clamp(0.0, spec.strip_length)
}

/// A series row at `time` from the flow and the travel there.
pub fn series_row(spec: &ValveSpec, flow: &FlowRun, time: f64, travel: Travel) -> SeriesRow {
    let front = flow.position_at(time);
    SeriesRow {
        time,
        front_position: front,
        wetted_length: wetted(spec, front),
        tip_travel: travel.tip,
        front_point_travel: travel.front_point,
        midplane_travel: travel.midplane,
    }
}

/// The fields of a flow run.
pub fn fields(flow: &FlowRun) -> Vec<FlowSnapshot> {
    flow.snapshots.clone()
}

/// Run the flow of `spec` alone (no beam), keeping the fields at `field_times`.
pub fn flow_only(spec: &ValveSpec, field_times: &[f64]) -> (FlowRun, Status) {
    let grid = flow_grid(spec);
    let mut observer = |_: &crate::flow::hsmac::HsmacSolver| Ok::<_, Status>(crate::flow::run::Proceed::Continue);
    let (flow, end) = crate::flow::run::run_flow(flow_inputs(spec, &grid, field_times), &mut observer);
    (flow, flow_status(end))
}

/// The saturation of the strip's paper at arc length `s` at time `t`, from the HSMAC grid: 1
/// behind the front cell, its fraction in it, 0 ahead.
pub fn strip_saturation(spec: &ValveSpec, flow: &FlowRun, t: f64, s: f64) -> f64 {
    let path_position = spec.path.strip_start()
        + match spec.feed_side {
            super::spec::FeedSide::Clamp => s,
            super::spec::FeedSide::Tip => spec.strip_length - s,
        };
    let cells = &flow.grid.cells;
    let (front, a) = flow.grid.locate(flow.volume_at(t));
    let i = cells.partition_point(|c| c.start + c.length <= path_position).min(cells.len() - 1);
    match i.cmp(&front) {
        std::cmp::Ordering::Less => 1.0,
        std::cmp::Ordering::Equal => a,
        std::cmp::Ordering::Greater => 0.0,
    }
}
