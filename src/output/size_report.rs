//! The `bmac.size/1` JSON of `bmac size --format json`: the question, then the answer or why
//! there is none. Fields in alphabetical order (the order the report has always had).

use serde::Serialize;

use crate::size::{Evaluation, SearchCost, SizeTarget, Sized, RELATIVE_TOLERANCE};
use crate::sweep::CaseStatus;

/// The schema name.
pub const SCHEMA: &str = "bmac.size/1";

/// One `bmac size` report. `actuation_time_s`, `margin_mm` and `value` are null when the
/// search failed; the fields that only one outcome has are left out of the others.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SizeReport {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub achievable: Option<Option<Achievable>>,
    pub actuation_time_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beam_model: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bracket: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub default_within: Option<bool>,
    pub design: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate: Option<CostReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fidelity: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<usize>,
    pub key: String,
    pub margin_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_work: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub models: Option<Vec<ModelReport>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other_roots: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_tolerance: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_status: Option<CaseStatus>,
    pub schema: &'static str,
    pub status: &'static str,
    pub target: TargetReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_travel_max_mm: Option<Option<f64>>,
    pub value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub within: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub work: Option<CostReport>,
}

/// The target: one of the two quantities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetReport {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuation_time_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_travel_max_mm: Option<f64>,
}

/// The range of the quantity the search could reach, and where.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Achievable {
    pub max: f64,
    pub max_at: f64,
    pub min: f64,
    pub min_at: f64,
    pub unit: &'static str,
}

/// Runs, work and time of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostReport {
    pub models: Vec<ModelReport>,
    pub node_steps: f64,
    pub runs: usize,
    pub seconds: f64,
}

/// Runs of one model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelReport {
    pub beam_model: &'static str,
    pub fidelity: &'static str,
    pub node_steps: f64,
    pub runs: usize,
}

impl CostReport {
    /// The report of `c`.
    pub fn of(c: &SearchCost) -> CostReport {
        let models = c
            .models
            .iter()
            .map(|m| ModelReport { beam_model: m.beam_model, fidelity: m.fidelity, node_steps: m.work, runs: m.runs })
            .collect();
        CostReport { models, node_steps: c.work, runs: c.runs, seconds: c.seconds }
    }
}

impl SizeReport {
    /// The question alone (design, key, target), with no answer: the start of every report.
    pub fn question(design: String, key: &str, target: SizeTarget, status: &'static str) -> SizeReport {
        let target = match target {
            SizeTarget::Time(t) => TargetReport { actuation_time_s: Some(t), tip_travel_max_mm: None },
            SizeTarget::Travel(d) => TargetReport { actuation_time_s: None, tip_travel_max_mm: Some(d) },
        };
        SizeReport {
            achievable: None,
            actuation_time_s: None,
            beam_model: None,
            bracket: None,
            default_within: None,
            design,
            estimate: None,
            evaluations: None,
            fidelity: None,
            iterations: None,
            key: key.to_string(),
            margin_mm: None,
            max_work: None,
            message: None,
            models: None,
            nominal: None,
            other_roots: None,
            relative_tolerance: None,
            run_status: None,
            schema: SCHEMA,
            status,
            target,
            tip_travel_max_mm: None,
            value: None,
            within: None,
            work: None,
        }
    }

    /// The answer `s` to the question, searched within the key's range when `default_within`.
    pub fn found(self, s: &Sized, default_within: bool) -> SizeReport {
        let e: &Evaluation = &s.evaluation;
        let work = CostReport::of(&s.cost);
        SizeReport {
            actuation_time_s: e.actuation_time_s,
            beam_model: Some(e.beam_model),
            bracket: Some([s.bracket.0, s.bracket.1]),
            default_within: Some(default_within),
            estimate: Some(CostReport::of(&s.estimate)),
            evaluations: Some(s.evaluations),
            fidelity: Some(e.fidelity),
            iterations: Some(s.iterations),
            margin_mm: e.margin_mm,
            max_work: Some(s.max_work),
            models: Some(work.models.clone()),
            nominal: Some(s.nominal),
            other_roots: Some(s.other_roots.clone()),
            relative_tolerance: Some(RELATIVE_TOLERANCE),
            run_status: Some(e.status),
            status: "ok",
            tip_travel_max_mm: Some(e.tip_travel_max_mm),
            value: Some(e.value),
            within: Some([s.range.0, s.range.1]),
            work: Some(work),
            ..self
        }
    }
}
