//! The machine-readable run report, schema `bmac.run/1`. It formats a result; the numbers it
//! shows are computed by the simulation.

use serde::Serialize;

use crate::design::robustness::Robustness;
use crate::design::target::Target;
use crate::materials::section::SeedGroups;
use crate::robust::RobustSummary;
use crate::sim::{RunResult, ValveSpec};

/// Schema name of the run report.
pub const RUN_SCHEMA: &str = "bmac.run/1";

/// A warning as the report shows it.
#[derive(Debug, Clone, Serialize)]
pub struct WarningReport {
    pub code: &'static str,
    pub message: String,
    pub estimated_error: Option<f64>,
}

/// One run, as `bmac run --format json` prints it. Field names are a contract.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub schema: &'static str,
    pub bmac_version: &'static str,
    pub design_hash: String,
    pub name: String,
    pub closes: bool,
    pub actuation_time_s: Option<f64>,
    /// The design's `[target]` (`null` without one).
    pub target: Option<Target>,
    /// `|actuation_time_s − target|`; `null` without a target or when the valve never closes.
    pub actuation_error_s: Option<f64>,
    /// Whether it closes inside target ± window; `null` without a window.
    pub in_window: Option<bool>,
    pub gap_mm: f64,
    pub tip_travel_max_mm: Option<f64>,
    pub full_wet_time_s: Option<f64>,
    pub uptake_ul: Option<f64>,
    pub curvature_wet_per_m: f64,
    pub fidelity: &'static str,
    pub fidelity_reason: String,
    pub flow_model: &'static str,
    pub beam_model: &'static str,
    pub status: &'static str,
    pub failure: Option<&'static str>,
    pub status_detail: Option<String>,
    pub warnings: Vec<WarningReport>,
    pub feed_side: &'static str,
    pub strip_length_mm: f64,
    pub steps: u64,
    pub pressure_iterations: u64,
    pub pressure_corrections: u64,
    pub max_divergence_per_s: f64,
    pub beam_solves: u64,
    pub event_iterations: u64,
    pub seed_zeta: f64,
    pub seed_eta_s2: f64,
    pub seed_q_per_m: f64,
    pub bending_rigidity_wet_n_m2: f64,
    pub wall_time_s: f64,
    pub stopped_at_actuation: bool,
    /// The largest travel of the tip's mid-plane; `tip_travel_max_mm` is its facing corner's,
    /// `(h/2)(1 − cos θ)` less (docs/model.md, "The gap").
    pub midplane_travel_max_mm: Option<f64>,
    /// The laminate's thickness `h` (paper and tape) between the mid-plane and the facing
    /// surface, the gap measured from the latter.
    pub laminate_thickness_mm: f64,
    /// The statistics over `[robustness]` samples, when the design has that table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robustness: Option<RobustReport>,
    /// With a `[sample]`: when it runs out (`null`: it does not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_exhausted_s: Option<Option<f64>>,
    /// With a `[sample]`: the volume left at actuation, negative when it ran out first (`null`:
    /// the valve does not close either way).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_margin_ul: Option<Option<f64>>,
    /// With evaporation: the liquid evaporated by actuation (`null`: it does not close).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaporated_ul: Option<Option<f64>>,
}

/// `[robustness]` of a run: the spreads and the statistics over the samples. Field names are
/// a contract (the sweep's metric names).
#[derive(Debug, Clone, Serialize)]
pub struct RobustReport {
    pub distribution: &'static str,
    /// `common` or `independent`.
    pub streams: &'static str,
    pub seed: u64,
    pub relative_sd: std::collections::BTreeMap<String, f64>,
    /// `samples`, `replicates`, the percentiles, `p_closes` and `p_in_window` (`None` without
    /// a `[target]` window), each with its 95 % interval (`_ci95_lo`, `_ci95_hi`).
    #[serde(flatten)]
    pub summary: RobustSummary,
    /// Wall time of the samples, s.
    pub wall_time_s: f64,
}

impl RobustReport {
    /// The report of `summary` over the samples of `r`, which took `wall_time_s`.
    pub fn new(r: &Robustness, summary: &RobustSummary, wall_time_s: f64) -> RobustReport {
        RobustReport {
            distribution: r.distribution.name(),
            streams: r.streams.name(),
            seed: r.seed,
            relative_sd: r.spreads.iter().map(|s| (s.key.clone(), s.relative_sd)).collect(),
            summary: *summary,
            wall_time_s,
        }
    }
}

impl RunReport {
    /// The report of `result` for design `name` (hash `design_hash`) with inputs `spec` and the
    /// seed's groups.
    pub fn new(name: &str, design_hash: &str, spec: &ValveSpec, result: &RunResult, groups: &SeedGroups) -> RunReport {
        let finite = |x: f64| x.is_finite().then_some(x);
        let warnings = result
            .warnings
            .iter()
            .map(|w| WarningReport { code: w.code, message: w.message.clone(), estimated_error: w.estimated_error })
            .collect();
        RunReport {
            schema: RUN_SCHEMA,
            bmac_version: env!("CARGO_PKG_VERSION"),
            design_hash: design_hash.to_string(),
            name: name.to_string(),
            closes: result.closes,
            actuation_time_s: result.actuation_time,
            target: None,
            actuation_error_s: None,
            in_window: None,
            gap_mm: spec.gap * 1e3,
            tip_travel_max_mm: finite(result.tip_travel_max * 1e3),
            full_wet_time_s: result.full_wet_time,
            uptake_ul: result.uptake_at_actuation.map(|v| v * 1e9),
            curvature_wet_per_m: result.curvature_wet,
            fidelity: result.flow_model.fidelity(),
            fidelity_reason: result.fidelity_reason.to_string(),
            flow_model: result.flow_model.name(),
            beam_model: result.beam_model.name(),
            status: result.status.name(),
            failure: result.status.kind(),
            status_detail: result.status_detail(),
            warnings,
            feed_side: spec.feed_side.name(),
            strip_length_mm: spec.strip_length * 1e3,
            steps: result.counters.steps,
            pressure_iterations: result.counters.pressure_iterations,
            pressure_corrections: result.counters.pressure_corrections,
            max_divergence_per_s: result.counters.max_divergence,
            beam_solves: result.counters.beam_solves,
            event_iterations: result.counters.event_iterations,
            seed_zeta: groups.zeta,
            seed_eta_s2: groups.eta,
            seed_q_per_m: groups.fluid_load,
            bending_rigidity_wet_n_m2: groups.bending_rigidity,
            wall_time_s: result.wall_time,
            stopped_at_actuation: result.stopped_at_actuation,
            midplane_travel_max_mm: finite(result.midplane_travel_max * 1e3),
            laminate_thickness_mm: spec.laminate.thickness() * 1e3,
            robustness: None,
            sample_exhausted_s: spec.sample_volume.is_finite().then_some(result.sample.exhausted),
            sample_margin_ul: spec.sample_volume.is_finite().then_some(result.sample.margin.map(|v| v * 1e9)),
            evaporated_ul: spec
                .path
                .segments
                .iter()
                .any(|s| s.evaporation > 0.0)
                .then_some(result.sample.evaporated_at_actuation.map(|v| v * 1e9)),
        }
    }

    /// The report measured against `target` (the design's `[target]`): the error and whether
    /// it closes inside the window, by the same rules as a sweep's metrics.
    pub fn with_target(self, target: Option<Target>) -> RunReport {
        let Some(t) = target else { return self };
        RunReport {
            target: Some(t),
            actuation_error_s: self.actuation_time_s.map(|a| t.error(a)),
            in_window: t.window_s.map(|_| t.in_window(self.actuation_time_s)),
            ..self
        }
    }
}
