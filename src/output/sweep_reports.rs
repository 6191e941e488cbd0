//! The JSON reports of `bmac sweep check`, `sweep merge` and `sweep rank` (schemas
//! `bmac.sweep-check/1`, `bmac.sweep-merge/1` and `bmac.sweep-rank/1`), as typed structs.
//!
//! Their fields are declared in alphabetical order: the reports were written through
//! `serde_json::Value` maps before they were typed, which sort their keys, so the output is the
//! same byte for byte.

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::Value;

use crate::sweep::cost::{ModelCost, SweepCost};
use crate::sweep::results::Columns;
use crate::sweep::run::{Ranked, RankedRow};
use crate::sweep::{Constraint, Objective, SelectRule};

/// One ranked or selected row: its columns by name with typed values (numbers, booleans,
/// text; an empty cell is `null`), and its `position`, `score` and `tied_with_best`.
pub type RowJson = BTreeMap<String, Value>;

/// One case of a plan as `sweep check` lists it: `case_index`, `case_id` and each varied key.
pub type CaseJson = BTreeMap<String, Value>;

/// `bmac sweep check --format json`.
#[derive(Debug, Serialize)]
pub struct CheckReport<'a> {
    /// The base design file, as resolved from the sweep file.
    pub base: String,
    /// The hash of the base design's inputs that case ids are made from.
    pub base_hash: &'a str,
    /// The base design's name.
    pub base_name: &'a str,
    /// Cases in the plan.
    pub cases: u64,
    /// The constraints, as `metric >= min` / `metric <= max`.
    pub constraints: Vec<String>,
    /// The estimated cost.
    pub cost: CostReport,
    /// The base design's hash.
    pub design_hash: String,
    /// The first cases of the plan.
    pub first_cases: Vec<CaseJson>,
    /// The objectives, as `metric:sense`.
    pub objectives: Vec<String>,
    /// The varied parameters.
    pub params: Vec<ParamReport>,
    /// The sweep's `[robustness]`.
    pub robustness: Option<Value>,
    /// The selection rule.
    pub rule: &'static str,
    /// The sampler.
    pub sampler: &'static str,
    /// `bmac.sweep-check/1`.
    pub schema: &'static str,
    /// The sampler's seed.
    pub seed: u32,
    /// The sweep file.
    pub sweep: String,
    /// Warnings about the plan.
    pub warnings: Vec<String>,
}

/// A varied parameter in `sweep check`.
#[derive(Debug, Serialize)]
pub struct ParamReport {
    /// Its domain, as text.
    pub domain: String,
    /// The dotted key.
    pub key: String,
    /// Values on a grid axis (`null` for a sampled range).
    pub values: Option<u64>,
}

/// A sweep's estimated cost (`cost` of `sweep check`).
#[derive(Debug, Serialize)]
pub struct CostReport {
    /// By model, the most expensive first.
    pub by_model: Vec<ModelCostReport>,
    /// The cases estimated for.
    pub cases: u64,
    /// Cases whose values the design rejects, scaled.
    pub invalid: f64,
    /// Cases over their work budget, scaled.
    pub over_budget: f64,
    /// The cases run to estimate it.
    pub planned: u64,
    /// Runs per case.
    pub runs_per_case: u64,
    /// Whether the estimate comes from a sample of the cases.
    pub sampled: bool,
    /// Estimated wall time on one core, s.
    pub seconds: f64,
    /// The estimate in words.
    pub text: String,
}

/// One model's share of a sweep's cost.
#[derive(Debug, Serialize)]
pub struct ModelCostReport {
    /// The beam model.
    pub beam_model: &'static str,
    /// Cases (scaled).
    pub cases: f64,
    /// `reduced` or `full`.
    pub fidelity: &'static str,
    /// Work, node-steps.
    pub node_steps: f64,
    /// Estimated wall time on one core, s.
    pub seconds: f64,
}

impl CostReport {
    /// The report of `c`, with `text` its words.
    pub fn new(c: &SweepCost, text: String) -> CostReport {
        CostReport {
            by_model: c.models.iter().map(ModelCostReport::new).collect(),
            cases: c.cases,
            invalid: c.invalid,
            over_budget: c.over_budget,
            planned: c.planned,
            runs_per_case: c.runs_per_case,
            sampled: c.sampled(),
            seconds: c.seconds,
            text,
        }
    }
}

impl ModelCostReport {
    /// The report of one model's cost.
    pub fn new(m: &ModelCost) -> ModelCostReport {
        ModelCostReport {
            beam_model: m.beam_model,
            cases: m.cases,
            fidelity: m.fidelity,
            node_steps: m.work,
            seconds: m.seconds,
        }
    }
}

/// `bmac sweep merge --format json`.
#[derive(Debug, Serialize)]
pub struct MergeReport {
    /// Whether every case of the plan is in the inputs.
    pub complete: bool,
    /// Rows seen twice (kept once).
    pub duplicates: u64,
    /// The input files.
    pub files: usize,
    /// The plan's cases missing from the inputs.
    pub missing: Vec<MissingCase>,
    /// The merged file.
    pub out: String,
    /// Cases in the plan.
    pub plan_cases: u64,
    /// The ranked rows (the top ones).
    pub ranked: Vec<RowJson>,
    /// Rows merged.
    pub rows: u64,
    /// `bmac.sweep-merge/1`.
    pub schema: &'static str,
    /// The selected design's row.
    pub selected: Option<RowJson>,
}

/// A case of the plan missing from the merged inputs.
#[derive(Debug, Serialize)]
pub struct MissingCase {
    /// Its case id.
    pub case_id: String,
    /// Its index in the plan.
    pub case_index: u64,
}

/// `bmac sweep rank --format json`.
#[derive(Debug, Serialize)]
pub struct RankReport {
    /// The constraints applied.
    pub constraints: Vec<ConstraintReport>,
    /// Feasible rows.
    pub feasible: u64,
    /// The objectives.
    pub objectives: Vec<ObjectiveReport>,
    /// The ranked rows (the top ones).
    pub ranked: Vec<RowJson>,
    /// The results file.
    pub results: String,
    /// Rows read.
    pub rows: u64,
    /// The selection rule.
    pub rule: &'static str,
    /// `bmac.sweep-rank/1`.
    pub schema: &'static str,
    /// The selected design's row.
    pub selected: Option<RowJson>,
    /// The factor that separates the best case from the next, where the first objective has
    /// intervals.
    pub separating_factor: Option<f64>,
    /// Cases tied with the best.
    pub tied: u64,
    /// The weights of rule `weighted`, `null` otherwise.
    pub weights: Option<Vec<f64>>,
}

/// An objective in `sweep rank`.
#[derive(Debug, Serialize)]
pub struct ObjectiveReport {
    /// The metric.
    pub metric: &'static str,
    /// `min` or `max`.
    pub sense: &'static str,
}

/// A constraint in `sweep rank`.
#[derive(Debug, Serialize)]
pub struct ConstraintReport {
    /// Largest value allowed.
    pub max: Option<f64>,
    /// The metric.
    pub metric: &'static str,
    /// Smallest value allowed.
    pub min: Option<f64>,
}

impl MergeReport {
    /// The rows of `ranked` as JSON: the selected one and the top ones.
    pub fn rows(ranked: &Ranked) -> (Option<RowJson>, Vec<RowJson>) {
        let selected = ranked.selected().map(|r| row_json(&ranked.columns, r));
        (selected, ranked.top.iter().map(|r| row_json(&ranked.columns, r)).collect())
    }
}

impl RankReport {
    /// The report of `ranked` under `objectives`, `constraints` and `rule`, read from `results`.
    pub fn new(
        results: String,
        ranked: &Ranked,
        (objectives, constraints, rule): (&[Objective], &[Constraint], &SelectRule),
    ) -> RankReport {
        let (selected, top) = MergeReport::rows(ranked);
        RankReport {
            constraints: constraints
                .iter()
                .map(|c| ConstraintReport { max: c.max, metric: c.metric.name(), min: c.min })
                .collect(),
            feasible: ranked.feasible,
            objectives: objectives
                .iter()
                .map(|o| ObjectiveReport { metric: o.metric.name(), sense: o.sense.name() })
                .collect(),
            ranked: top,
            results,
            rows: ranked.rows,
            rule: rule.name(),
            schema: "bmac.sweep-rank/1",
            selected,
            separating_factor: ranked.separating_factor,
            tied: ranked.tied,
            weights: match rule {
                SelectRule::Weighted(w) => Some(w.clone()),
                _ => None,
            },
        }
    }
}

/// A ranked row as JSON, with typed values.
pub fn row_json(columns: &Columns, r: &RankedRow) -> RowJson {
    let mut m = RowJson::new();
    m.insert("position".into(), Value::from(r.position));
    m.insert("score".into(), r.score.map_or(Value::Null, Value::from));
    m.insert("tied_with_best".into(), Value::from(r.tied_with_best));
    for (name, text) in columns.names.iter().zip(&r.fields) {
        m.insert(name.clone(), typed_cell(name, text));
    }
    m
}

/// A results cell as a typed JSON value: text columns as text, flags as booleans, counts as
/// integers, the rest as numbers (text where a cell is not one); an empty cell is `null`.
fn typed_cell(name: &str, text: &str) -> Value {
    if text.is_empty() {
        return Value::Null;
    }
    match name {
        "case_id" | "violated" | "fidelity" | "beam_model" | "status" | "message" | "warnings" | "bmac_version"
        | "design_hash" => Value::from(text),
        "closes" | "in_window" | "feasible" => Value::from(text == "true"),
        "case_index" | "pareto_rank" => text.parse::<u64>().map_or_else(|_| Value::from(text), Value::from),
        _ => text.parse::<f64>().map_or_else(|_| Value::from(text), Value::from),
    }
}
