//! Sobol sensitivity of a sweep's base design to its `range` parameters. The sweep becomes
//! its Saltelli sweep ([`saltelli`]: the `saltelli` sampler of [`crate::sweep::sample`],
//! `N (k + 2)` cases), whose cases run through the sweep engine like any sweep's, in memory
//! ([`run`]) or into a results file that shards, resumes and merges ([`from_results`] reads
//! it back). The indices are those of [`crate::numerics::sobol`] over all `N` rows; their
//! 95 % intervals come from the design's `R` independent randomised-QMC replicates
//! ([`estimate`]), and the warnings say when they cannot be trusted.
//!
//! Outputs: `actuation_time_s`, `tip_travel_max_mm` and `p_closes`. A run that never closes
//! has no actuation time: it enters the actuation indices censored at `t_end_s` (the time the
//! run ends), and `p_closes` (1 for a run that closes, 0 otherwise) has indices of its own, so
//! that how much each parameter decides *whether* the valve closes is reported, not hidden.
//! A run that fails (invalid values, over budget, a failed solver status) fails the command,
//! naming its case.

use std::path::Path;

use rayon::prelude::*;

use super::base::{base_hash, case_inputs};
use super::case_id::CaseIds;
use super::engine::{CaseResult, Engine};
use super::results::{Columns, FileFormat, Record, RowInfo};
use super::run::{for_each_row, PipelineError};
use super::spec::{Domain, Sweep};
use super::{Metric, Plan, PlanError, Sampler, SWEEP_SCHEMA_VERSION};
use crate::design::apply::{KeyedDesign, ValueError};
use crate::numerics::sobol::{self, IndexEstimate, SaltelliOutputs};
use crate::robust::stats::replicate_interval;
use crate::sim::RunOptions;

/// The outputs, in report order.
pub const OUTPUTS: [&str; 3] = ["actuation_time_s", "tip_travel_max_mm", "p_closes"];
/// The default number of rows `N`.
pub const DEFAULT_ROWS: u64 = 1024;

/// The Saltelli sweep of `sweep` with `n` rows: its `range` parameters (others are held at the
/// base value), no `[robustness]` (each point runs the nominal model), the same seed,
/// objectives and constraints. With the notes that say what was left out.
pub fn saltelli(sweep: &Sweep, n: u64) -> Result<(Sweep, Vec<String>), PlanError> {
    let mut notes = Vec::new();
    let (ranges, held): (Vec<_>, Vec<_>) =
        sweep.params.iter().cloned().partition(|p| matches!(p.domain, Domain::Range { .. }));
    for p in &held {
        notes.push(format!("`{}` has no `range`: it is held at the base value, not a parameter", p.key));
    }
    if sweep.robustness.is_some() {
        notes.push("[robustness] is not used: each point of the design runs the nominal model".into());
    }
    let out = Sweep { sampler: Sampler::Saltelli, samples: Some(n), params: ranges, robustness: None, ..sweep.clone() };
    Plan::new(&out)?;
    Ok((out, notes))
}

/// One row of the index table.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexRow {
    pub output: &'static str,
    pub parameter: String,
    pub estimate: IndexEstimate,
}

/// The result of a sensitivity run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// Base rows `N`; `runs = N (k + 2)`.
    pub samples: u32,
    pub runs: u64,
    /// Independent replicates `R` the intervals come from (1: no intervals).
    pub replicates: u32,
    /// Per output, sorted by total index (largest first, NaN last).
    pub rows: Vec<IndexRow>,
    pub warnings: Vec<String>,
}

/// Why `bmac sensitivity` has no indices.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// The Saltelli design cannot be planned from the sweep.
    #[error(transparent)]
    Design(#[from] PlanError),
    /// A run failed: its status is not `ok`, or its case cannot be built on the base design.
    #[error("sensitivity run {at} failed: {why}")]
    Failed { at: RunAt, why: String },
    /// A run's actuation time is not one of its case (a file read back may have been edited).
    #[error(
        "sensitivity run {at}: closes = {closes} with actuation_time_s = {}: a closing run has a time in (0, t_end_s = {t_end}], one that never closes has none",
        shown(*.actuation)
    )]
    Actuation { at: RunAt, closes: bool, actuation: Option<f64>, t_end: f64 },
    /// A run's maximum travel is not one of its strip.
    #[error("sensitivity run {at}: tip_travel_max_mm = {} is not a travel of a {length_mm} mm strip", shown(*.travel))]
    Travel { at: RunAt, travel: Option<f64>, length_mm: f64 },
}

/// A value of a run, or `(empty)`.
fn shown(x: Option<f64>) -> String {
    x.map_or("(empty)".to_string(), |x| x.to_string())
}

/// Which run of a Saltelli design: case `case`, run `matrix` (`0`: `A`, `1`: `B`, `2 + i`:
/// `A_B^i`) of row `row`. Shown as `case (row row, matrix matrix)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunAt {
    pub case: u64,
    pub row: u64,
    pub matrix: usize,
}

impl std::fmt::Display for RunAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (row {}, matrix {})", self.case, self.row, self.matrix)
    }
}

/// What the indices need of one finished case.
struct Finished<'a> {
    ok: bool,
    status: &'a str,
    message: &'a str,
    closes: bool,
    actuation: Option<f64>,
    travel: Option<f64>,
}

impl Finished<'_> {
    /// The three outputs of case `k`, or why it has none. The values are checked against the
    /// case's own run (a file read back may have been edited): a closing run has an actuation
    /// time in `(0, t_end]`, a run that never closes has none, and the tip travels less than
    /// twice the strip's length.
    /// Without `verify` (values straight from the engine) only a run that never closes looks
    /// up its `t_end`.
    fn outputs(&self, keyed: &KeyedDesign, plan: &Plan, k: u64, verify: bool) -> Result<[f64; 3], SensitivityError> {
        let (row, matrix) = plan.saltelli_run(k);
        let at = RunAt { case: k, row, matrix };
        if !self.ok {
            return Err(SensitivityError::Failed { at, why: format!("{}: {}", self.status, self.message) });
        }
        let (t_end, length_mm) = if verify || !self.closes {
            bounds(keyed, plan, k).map_err(|e| SensitivityError::Failed { at, why: e.to_string() })?
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let t = match (self.closes, self.actuation) {
            (true, Some(t)) if t > 0.0 && t <= t_end => t,
            (false, None) => t_end,
            (closes, actuation) => return Err(SensitivityError::Actuation { at, closes, actuation, t_end }),
        };
        let travel = self.travel.filter(|x| x.abs() <= 2.0 * length_mm).ok_or(SensitivityError::Travel {
            at,
            travel: self.travel,
            length_mm,
        })?;
        Ok([t, travel, f64::from(u8::from(self.closes))])
    }
}

/// The run time `t_end` (s; the censoring time of a case that never closes) and the strip
/// length (mm) of case `k`.
fn bounds(keyed: &KeyedDesign, plan: &Plan, k: u64) -> Result<(f64, f64), ValueError> {
    let spec = case_inputs(keyed, plan, k)?.spec();
    Ok((spec.t_end, spec.strip_length * 1e3))
}

fn from_case(r: &CaseResult) -> Finished<'_> {
    Finished {
        ok: r.status.is_ok(),
        status: r.status.name(),
        message: r.message.as_deref().unwrap_or(""),
        closes: r.closes,
        actuation: r.metrics.actuation_time_s,
        travel: r.metrics.tip_travel_max_mm,
    }
}

/// Run every case of the Saltelli sweep `sweep` (from [`saltelli`]) on the base of `keyed`
/// in memory (in parallel; each case as a sweep runs it) and estimate the indices.
pub fn run(keyed: &KeyedDesign, sweep: &Sweep) -> Result<Sensitivity, SensitivityError> {
    run_with_progress(keyed, sweep, &|_| {})
}

/// [`run`], calling `progress` with the number of runs each time some have finished.
pub fn run_with_progress(
    keyed: &KeyedDesign,
    sweep: &Sweep,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Sensitivity, SensitivityError> {
    let plan = Plan::new(sweep)?;
    let hash = base_hash(keyed.design, keyed.catalog, &sweep.params);
    let engine = Engine::new(sweep, &plan, *keyed, &hash, RunOptions::default(), FileFormat::Csv);
    let values: Vec<[f64; 3]> = (0..plan.len())
        .into_par_iter()
        .map_init(
            || engine.scratch(),
            |s, k| {
                let out = from_case(&engine.run_case(k, s)).outputs(keyed, &plan, k, false);
                progress(1);
                out
            },
        )
        .collect::<Result<_, _>>()?;
    Ok(indices(&plan, &values))
}

/// Read the runs of the Saltelli sweep `sweep` from the results file `path` (of `bmac
/// sensitivity --runs`, or of `bmac sweep merge` over its shards) and estimate the indices.
/// Every case of the plan must be present, each checked against the plan's case id.
pub fn from_results(keyed: &KeyedDesign, sweep: &Sweep, path: &Path) -> Result<Sensitivity, PipelineError> {
    let plan = Plan::new(sweep).map_err(|e| PipelineError::Usage(e.to_string()))?;
    let hash = base_hash(keyed.design, keyed.catalog, &sweep.params);
    let keys: Vec<&str> = plan.keys().collect();
    let ids = CaseIds::new(SWEEP_SCHEMA_VERSION, &hash, &keys);
    let columns = Columns::for_keys(keys.iter().copied());
    let mut values = vec![[f64::NAN; 3]; plan.len() as usize];
    let mut each = |record: &Record, info: &RowInfo| -> Result<(), String> {
        let text = |name: &str| record.text(columns.tail(name)).into_owned();
        let (status, message) = (text("status"), text("message"));
        let finished = Finished {
            ok: info.ok,
            status: &status,
            message: &message,
            closes: text("closes") == "true",
            actuation: info.metrics.get(Metric::ActuationTimeS),
            travel: info.metrics.get(Metric::TipTravelMaxMm),
        };
        values[info.case_index as usize] =
            finished.outputs(keyed, &plan, info.case_index, true).map_err(|e| e.to_string())?;
        Ok(())
    };
    let present = for_each_row(path, (&plan, &ids), &mut each)?;
    let missing = plan.len() - present.count();
    if missing > 0 {
        let first: Vec<String> =
            (0..plan.len()).filter(|&k| !present.contains(k)).take(5).map(|k| k.to_string()).collect();
        return Err(PipelineError::Usage(format!(
            "{}: {missing} of the design's {} runs are missing (case_index {}{}): run the missing shards, or merge every shard's runs (`bmac sweep merge`)",
            path.display(),
            plan.len(),
            first.join(", "),
            if missing > 5 { ", ..." } else { "" }
        )));
    }
    Ok(indices(&plan, &values))
}

/// The indices of every parameter over the outputs `f` of a Saltelli design whose rows are
/// `replicates` independent randomised-QMC replicates (row `j` in replicate `j mod R`), with
/// their 95 % intervals: the indices over all rows, `± t₀.₉₇₅,R−1 s_R / √R` with `s_R` the
/// standard deviation of the replicates' own indices
/// ([`crate::robust::stats::replicate_interval`], as for a robust design's statistics). An
/// index every replicate gives exactly has a zero-width interval; with fewer than two
/// replicates, or a replicate whose output does not vary, there is none (NaN).
pub fn estimate(f: SaltelliOutputs, replicates: u32) -> Vec<IndexEstimate> {
    let (n, r) = (f.a.len(), replicates.max(1) as usize);
    let point = sobol::indices(f, &(0..n).collect::<Vec<_>>());
    let own: Vec<sobol::Indices> = (0..r).map(|q| sobol::indices(f, &(q..n).step_by(r).collect::<Vec<_>>())).collect();
    let interval = |values: Vec<f64>, at: f64| -> [f64; 2] {
        if r < 2 || values.iter().any(|v| v.is_nan()) {
            return [f64::NAN; 2];
        }
        replicate_interval(&values, at).map_or([at, at], |(lo, hi)| [lo, hi])
    };
    (0..f.ab.len())
        .map(|i| IndexEstimate {
            s1: point.s1[i],
            s1_ci95: interval(own.iter().map(|x| x.s1[i]).collect(), point.s1[i]),
            st: point.st[i],
            st_ci95: interval(own.iter().map(|x| x.st[i]).collect(), point.st[i]),
        })
        .collect()
}

/// The indices of one output over its values `y` in the case order of a Saltelli `plan`.
pub fn output_estimates(plan: &Plan, y: &[f64]) -> Vec<IndexEstimate> {
    let k = plan.params().len();
    let n = y.len() / (k + 2);
    let col = |m: usize| -> Vec<f64> { (0..n).map(|j| y[j * (k + 2) + m]).collect() };
    let (a, b) = (col(0), col(1));
    let ab: Vec<Vec<f64>> = (0..k).map(|i| col(2 + i)).collect();
    estimate(SaltelliOutputs { a: &a, b: &b, ab: &ab }, plan.replicates())
}

/// The indices of each output over the runs `values` of a Saltelli `plan` (case order).
pub fn indices(plan: &Plan, values: &[[f64; 3]]) -> Sensitivity {
    let k = plan.params().len();
    let n = plan.len() as usize / (k + 2);
    let mut rows = Vec::new();
    for (o, name) in OUTPUTS.iter().enumerate() {
        let y: Vec<f64> = values.iter().map(|v| v[o]).collect();
        let mut part: Vec<IndexRow> = plan
            .params()
            .iter()
            .zip(output_estimates(plan, &y))
            .map(|(p, e)| IndexRow { output: name, parameter: p.key.clone(), estimate: e })
            .collect();
        part.sort_by(|x, y| y.estimate.st.total_cmp(&x.estimate.st).then(x.parameter.cmp(&y.parameter)));
        part.sort_by_key(|x| x.estimate.st.is_nan());
        rows.extend(part);
    }
    let replicates = plan.replicates();
    let mut warnings = warnings(&rows, n, replicates);
    let open = values.iter().filter(|v| v[2] == 0.0).count();
    if open > 0 {
        warnings.push(format!(
            "{open} of the {} runs never close: they enter the actuation_time_s indices censored at t_end_s; the p_closes indices say which parameters decide whether the valve closes",
            values.len()
        ));
    }
    Sensitivity { samples: n as u32, runs: plan.len(), replicates, rows, warnings }
}

/// Rows whose intervals cannot be told apart, and first-order indices negative beyond their
/// interval.
fn warnings(rows: &[IndexRow], n: usize, replicates: u32) -> Vec<String> {
    let mut out = Vec::new();
    if replicates < 2 {
        out.push(format!("N = {n} rows make one replicate: the indices have no intervals; pass --samples 16 or more"));
    }
    for pair in rows.windows(2).filter(|p| p[0].output == p[1].output) {
        let (a, b) = (&pair[0].estimate, &pair[1].estimate);
        if a.st >= 0.05 && a.st_ci95[0] <= b.st_ci95[1] {
            out.push(format!(
                "{}: the total indices of {} ({:.3} [{:.3}, {:.3}]) and {} ({:.3} [{:.3}, {:.3}]) overlap: N is too small to separate them; raise --samples",
                pair[0].output, pair[0].parameter, a.st, a.st_ci95[0], a.st_ci95[1], pair[1].parameter, b.st, b.st_ci95[0], b.st_ci95[1]
            ));
        }
    }
    for r in rows.iter().filter(|r| r.estimate.s1_ci95[1] < 0.0) {
        out.push(format!(
            "{}: the first-order index of {} is negative beyond its interval ({:.3} [{:.3}, {:.3}]): the estimate is unreliable; raise --samples",
            r.output, r.parameter, r.estimate.s1, r.estimate.s1_ci95[0], r.estimate.s1_ci95[1]
        ));
    }
    for output in OUTPUTS {
        let mut own = rows.iter().filter(|r| r.output == output).map(|r| r.estimate);
        if own.clone().any(|e| e.st.is_nan()) {
            out.push(format!("{output}: the output does not vary over the ranges: it has no indices"));
        } else if replicates >= 2 && own.any(|e| e.st_ci95[0].is_nan() || e.s1_ci95[0].is_nan()) {
            out.push(format!(
                "{output}: the output does not vary within some of the {replicates} replicates of {} rows: its indices have no intervals; raise --samples",
                n / replicates as usize
            ));
        }
    }
    out
}
