//! Sobol sensitivity of a sweep's base design to its `range` parameters: the Saltelli design
//! of `N (k + 2)` runs (rows of the matrices `A`, `B` and `A_B^i` from a scrambled Sobol
//! sequence of `2k` dimensions, seeded by the sweep's `seed`, mapped to each range uniformly
//! or log-uniformly), the indices of [`crate::numerics::sobol`] with bootstrap intervals, and
//! the warnings that say when they cannot be trusted.
//!
//! Outputs: `actuation_time_s`, `tip_travel_max_mm` and `p_closes`. A run that never closes
//! has no actuation time: it enters the actuation indices censored at `t_end_s` (the time the
//! run ends), and `p_closes` (1 for a run that closes, 0 otherwise) has indices of its own, so
//! that how much each parameter decides *whether* the valve closes is reported, not hidden.
//! A run that fails (invalid values, over budget, a failed solver status) fails the command.

use rayon::prelude::*;

use super::stream::{stream_seed, unit};
use crate::design::apply::{KeyValue, KeyedDesign};
use crate::numerics::sobol::{estimate, IndexEstimate, SaltelliOutputs};
use crate::sim::{self, RunOptions};
use crate::sweep::parse::{Domain, Sweep};
use crate::sweep::sample::map_range;
use crate::sweep::Scale;

/// The outputs, in report order.
pub const OUTPUTS: [&str; 3] = ["actuation_time_s", "tip_travel_max_mm", "p_closes"];
/// Bootstrap resamples of the intervals.
pub const BOOTSTRAP_REPS: usize = 500;

/// One parameter: a `range` of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    pub key: String,
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
}

/// The factors of `sweep`: its `range` parameters (others are held at the base value).
pub fn factors(sweep: &Sweep) -> Vec<Factor> {
    sweep
        .params
        .iter()
        .filter_map(|p| match p.domain {
            Domain::Range { lo, hi, scale } => Some(Factor { key: p.key.clone(), lo, hi, scale }),
            _ => None,
        })
        .collect()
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
    /// Per output, sorted by total index (largest first, NaN last).
    pub rows: Vec<IndexRow>,
    pub warnings: Vec<String>,
}

/// The three outputs of one run, or why it failed.
fn run_one(keyed: &KeyedDesign, factors: &[Factor], x: &[f64]) -> Result<[f64; 3], String> {
    let mut inputs = keyed.design.inputs.clone();
    for (f, &v) in factors.iter().zip(x) {
        keyed.apply(&mut inputs, &f.key, KeyValue::Number(v)).map_err(|m| format!("`{}` = {v}: {m}", f.key))?;
    }
    let spec = inputs.spec();
    let options = RunOptions::default();
    let (r, _) = sim::plan(&spec, &options).map_err(|e| e.to_string())?.run(&options);
    if !r.status.is_ok() {
        return Err(format!("{}: {}", r.status.kind().unwrap_or("failed"), r.status.detail().unwrap_or_default()));
    }
    let t = r.actuation_time.unwrap_or(spec.t_end);
    Ok([t, r.tip_travel_max * 1e3, f64::from(u8::from(r.actuation_time.is_some()))])
}

/// The parameter values of run `m` of row `j` (`m = 0`: A, `1`: B, `2 + i`: `A_B^i`).
fn point(factors: &[Factor], seed: u32, j: u32, m: usize) -> Vec<f64> {
    let k = factors.len();
    (0..k)
        .map(|d| {
            let from_b = m == 1 || m == 2 + d;
            let u = unit(seed, j, (if from_b { k + d } else { d }) as u32);
            map_range(factors[d].lo, factors[d].hi, factors[d].scale, u)
        })
        .collect()
}

/// Run the Saltelli design of `n` rows on the base design of `keyed` (in parallel, results
/// in run order) and estimate the indices.
pub fn run(keyed: &KeyedDesign, factors: &[Factor], n: u32, master_seed: u64) -> Result<Sensitivity, String> {
    let k = factors.len();
    let seed = stream_seed(master_seed, "sensitivity");
    let runs = n as usize * (k + 2);
    let out: Vec<Result<[f64; 3], String>> = (0..runs)
        .into_par_iter()
        .map(|r| run_one(keyed, factors, &point(factors, seed, (r / (k + 2)) as u32, r % (k + 2))))
        .collect();
    let mut values = Vec::with_capacity(runs);
    for (r, o) in out.into_iter().enumerate() {
        values.push(
            o.map_err(|m| format!("sensitivity run {r} (row {}, matrix {}) failed: {m}", r / (k + 2), r % (k + 2)))?,
        );
    }
    let mut rows = Vec::new();
    for (o, name) in OUTPUTS.iter().enumerate() {
        let col = |m: usize| -> Vec<f64> { (0..n as usize).map(|j| values[j * (k + 2) + m][o]).collect() };
        let (a, b) = (col(0), col(1));
        let ab: Vec<Vec<f64>> = (0..k).map(|i| col(2 + i)).collect();
        let est = estimate(SaltelliOutputs { a: &a, b: &b, ab: &ab }, BOOTSTRAP_REPS, master_seed);
        let mut part: Vec<IndexRow> = factors
            .iter()
            .zip(est)
            .map(|(f, e)| IndexRow { output: name, parameter: f.key.clone(), estimate: e })
            .collect();
        part.sort_by(|x, y| y.estimate.st.total_cmp(&x.estimate.st).then(x.parameter.cmp(&y.parameter)));
        part.sort_by_key(|x| x.estimate.st.is_nan());
        rows.extend(part);
    }
    let warnings = warnings(&rows);
    Ok(Sensitivity { samples: n, runs: runs as u64, rows, warnings })
}

/// Rows whose intervals cannot be told apart, and first-order indices negative beyond their
/// interval.
fn warnings(rows: &[IndexRow]) -> Vec<String> {
    let mut out = Vec::new();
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
        if rows.iter().any(|r| r.output == output && r.estimate.st.is_nan()) {
            out.push(format!("{output}: the output does not vary over the ranges: it has no indices"));
        }
    }
    out
}
