//! The machine-readable run report, schema `bmac.run/1`.

use serde::Serialize;

use crate::sim::{FeedSide, RunResult, Status, ValveSpec};

/// Schema name of the run report.
pub const RUN_SCHEMA: &str = "bmac.run/1";

/// One run, as `bmac run --format json` prints it. Field names are a contract.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub schema: &'static str,
    pub name: String,
    pub closes: bool,
    pub actuation_time_s: Option<f64>,
    pub gap_mm: f64,
    pub tip_travel_max_mm: Option<f64>,
    pub full_wet_time_s: Option<f64>,
    pub curvature_wet_per_m: f64,
    pub fidelity: &'static str,
    pub fidelity_reason: String,
    pub flow_model: &'static str,
    pub beam_model: &'static str,
    pub status: &'static str,
    pub status_detail: Option<String>,
    pub feed_side: &'static str,
    pub strip_length_mm: f64,
    pub steps: u64,
    pub pressure_iterations: u64,
    pub pressure_corrections: u64,
    pub max_divergence_per_s: f64,
    pub beam_solves: u64,
    pub seed_zeta: f64,
    pub seed_eta_s2: f64,
    pub seed_q_per_m: f64,
    pub bending_rigidity_wet_n_m2: f64,
    pub wall_time_s: f64,
    pub stopped_at_actuation: bool,
}

/// A one-line description of a failed status.
pub fn status_detail(status: &Status) -> Option<String> {
    match status {
        Status::Ok => None,
        Status::NotConverged { what, residual, time } => {
            Some(format!("{what} did not converge at t = {time:.6} s (residual {residual:.3e})"))
        }
        Status::Unstable { load, critical, time } => Some(format!(
            "buckling: compressive load {load:.6e} N reached the critical {critical:.6e} N at t = {time:.6} s"
        )),
    }
}

impl RunReport {
    /// The report of `result` for design `name` with inputs `spec`.
    pub fn new(name: &str, spec: &ValveSpec, result: &RunResult) -> RunReport {
        let finite = |x: f64| x.is_finite().then_some(x);
        let groups = crate::sim::seed_groups(spec);
        RunReport {
            schema: RUN_SCHEMA,
            name: name.to_string(),
            closes: result.closes,
            actuation_time_s: result.actuation_time,
            gap_mm: spec.gap * 1e3,
            tip_travel_max_mm: finite(result.tip_travel_max * 1e3),
            full_wet_time_s: result.full_wet_time,
            curvature_wet_per_m: result.curvature_wet,
            fidelity: match result.flow_model {
                crate::sim::FlowModel::WashburnExact if result.beam_model == crate::sim::BeamModel::ArcExact => {
                    "reduced"
                }
                _ => "full",
            },
            fidelity_reason: result.fidelity_reason.clone(),
            flow_model: result.flow_model.name(),
            beam_model: result.beam_model.name(),
            status: result.status.name(),
            status_detail: status_detail(&result.status),
            feed_side: match spec.feed_side {
                FeedSide::Clamp => "clamp",
                FeedSide::Tip => "tip",
            },
            strip_length_mm: spec.strip_length * 1e3,
            steps: result.counters.steps,
            pressure_iterations: result.counters.pressure_iterations,
            pressure_corrections: result.counters.pressure_corrections,
            max_divergence_per_s: result.counters.max_divergence,
            beam_solves: result.counters.beam_solves,
            seed_zeta: groups.zeta,
            seed_eta_s2: groups.eta,
            seed_q_per_m: groups.fluid_load,
            bending_rigidity_wet_n_m2: groups.bending_rigidity,
            wall_time_s: result.wall_time,
            stopped_at_actuation: result.stopped_at_actuation,
        }
    }
}
