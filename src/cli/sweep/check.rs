//! `bmac sweep check`: the sweep checked against its base design, the plan's size, first cases
//! and estimated cost.

use serde_json::Value;

use crate::cli::progress::{approx_seconds, grouped};
use crate::cli::{to_json, Cli, CliError, Format};
use crate::output::sweep_reports::{CaseJson, CheckReport, CostReport, ParamReport};
use crate::sim::RunOptions;
use crate::size::g;
use crate::sweep::cost::{self, SweepCost};
use crate::sweep::{self, Constraint};

use super::{aligned, domain_text, load, sampler_text, CheckArgs, Loaded};

/// The first cases of a plan: index, id and the parameter values as text.
pub(super) type FirstCases = Vec<(u64, String, Vec<String>)>;

/// The estimated cost of the cases `(i, n)` of `loaded`'s plan, planning at most `limit`.
pub(super) fn sweep_cost(loaded: &Loaded, options: &RunOptions, (i, n): (u64, u64), limit: u64) -> SweepCost {
    let keyed = crate::design::apply::KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let samples = loaded.sweep.robustness.as_ref().map_or(0, |r| r.samples);
    cost::estimate(&keyed, &loaded.plan, options, samples, (i, n, limit))
}

/// The cost line: `200 cases: 60 full/fdm-dynamic (≈ 28 min 47 s), 140 reduced/arc-exact
/// (< 1 ms); ≈ 28 min 47 s in all on one core`, with what was sampled and how many runs a case makes.
pub fn cost_text(c: &SweepCost) -> String {
    let count = |x: f64| grouped(x.round() as u64);
    let mut parts: Vec<String> = c
        .models
        .iter()
        .map(|m| format!("{} {}/{} ({})", count(m.cases), m.fidelity, m.beam_model, approx_seconds(m.seconds)))
        .collect();
    if c.over_budget > 0.0 {
        parts.push(format!("{} over their work budget (refused)", count(c.over_budget)));
    }
    if c.invalid > 0.0 {
        parts.push(format!("{} invalid", count(c.invalid)));
    }
    let mut out =
        format!("{} cases: {}; {} in all on one core", grouped(c.cases), parts.join(", "), approx_seconds(c.seconds));
    if c.runs_per_case > 1 {
        out.push_str(&format!(" (each case runs 1 + {} robustness samples)", c.runs_per_case - 1));
    }
    if c.sampled() {
        out.push_str(&format!(
            " (estimated from a sample of {} of the {} cases)",
            grouped(c.planned),
            grouped(c.cases)
        ));
    }
    out
}

pub(super) fn check(cli: &Cli, args: &CheckArgs) -> Result<String, CliError> {
    let loaded = load(cli, &args.sweep)?;
    let cost = sweep_cost(&loaded, &RunOptions::default(), (0, 1), cost::CHECK_CASES);
    let ids = loaded.ids();
    let n = args.first.min(loaded.plan.len());
    let cases: FirstCases = (0..n)
        .map(|k| {
            let c = loaded.plan.case(k);
            (k, ids.id_string(&c.values), c.values.iter().map(|v| v.to_string()).collect())
        })
        .collect();
    Ok(match args.format {
        Format::Json => check_json(args, &loaded, &cases, &cost),
        Format::Text => check_text(args, &loaded, cases, &cost),
    })
}

pub(super) fn check_json(args: &CheckArgs, loaded: &Loaded, cases: &FirstCases, cost: &SweepCost) -> String {
    let s = &loaded.sweep;
    let params = s
        .params
        .iter()
        .map(|p| ParamReport { domain: domain_text(&p.domain), key: p.key.clone(), values: p.domain.grid_len() })
        .collect();
    let first_cases = cases
        .iter()
        .map(|(k, id, _)| {
            let mut m = CaseJson::new();
            m.insert("case_index".into(), Value::from(*k));
            m.insert("case_id".into(), Value::from(id.as_str()));
            for (p, v) in loaded.plan.params().iter().zip(loaded.plan.case(*k).values) {
                let value = match v {
                    sweep::ParamValue::Number(x) => Value::from(x),
                    sweep::ParamValue::Name(n) => Value::from(n),
                };
                m.insert(p.key.clone(), value);
            }
            m
        })
        .collect();
    to_json(&CheckReport {
        base: s.base_path(&args.sweep).display().to_string(),
        base_hash: &loaded.base_hash,
        base_name: &loaded.design.name,
        cases: loaded.plan.len(),
        constraints: s.constraints.iter().map(constraint_text).collect(),
        cost: CostReport::new(cost, cost_text(cost)),
        design_hash: loaded.design.inputs.hash(),
        first_cases,
        objectives: s.objectives.iter().map(|o| format!("{}:{}", o.metric, o.sense.name())).collect(),
        params,
        // Through a JSON value, whose keys are sorted as the rest of the report's are.
        robustness: s
            .robustness
            .as_ref()
            .and_then(|r| serde_json::to_value(crate::cli::check::RobustnessJson::new(r)).ok()),
        rule: s.select.name(),
        sampler: s.sampler.name(),
        schema: "bmac.sweep-check/1",
        seed: s.seed,
        sweep: args.sweep.display().to_string(),
        warnings: resolution_warning(s).into_iter().collect(),
    })
}

pub(super) fn check_text(args: &CheckArgs, loaded: &Loaded, cases: FirstCases, cost: &SweepCost) -> String {
    let s = &loaded.sweep;
    let base = s.base_path(&args.sweep);
    let mut out = format!(
        "{}: valid sweep of base {} (design `{}`, design_hash {})\n",
        args.sweep.display(),
        base.display(),
        loaded.design.name,
        loaded.design.inputs.hash()
    );
    out.push_str(&format!("plan: {} cases ({})\n", loaded.plan.len(), sampler_text(s, &loaded.plan)));
    let width = s.params.iter().map(|p| p.key.len()).max().unwrap_or(0);
    for p in &s.params {
        out.push_str(&format!("  {:<width$}  {}\n", p.key, domain_text(&p.domain)));
    }
    if let Some(t) = &s.target {
        out.push_str(&format!(
            "target: actuation at {} s{}\n",
            g(t.actuation_time_s),
            t.window_s.map(|w| format!(" +- {} s", g(w))).unwrap_or_default()
        ));
    }
    if !s.objectives.is_empty() {
        let o: Vec<String> = s.objectives.iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
        out.push_str(&format!("objectives: {}; rule {}\n", o.join(", "), s.select.name()));
    }
    if !s.constraints.is_empty() {
        let c: Vec<String> = s.constraints.iter().map(constraint_text).collect();
        out.push_str(&format!("constraints: {}\n", c.join(", ")));
    }
    if let Some(r) = &s.robustness {
        out.push_str(&crate::cli::check::robustness_text(r));
    }
    if let Some(w) = resolution_warning(s) {
        out.push_str(&format!("warning: {w}\n"));
    }
    out.push_str(&format!("estimated cost: {}\n", cost_text(cost)));
    out.push_str(&format!("\nfirst {} case(s):\n", cases.len()));
    let mut rows: Vec<Vec<String>> = vec![["case_index", "case_id"]
        .iter()
        .map(|s| s.to_string())
        .chain(loaded.plan.keys().map(str::to_string))
        .collect()];
    for (k, id, vals) in cases {
        rows.push([k.to_string(), id].into_iter().chain(vals).collect());
    }
    out.push_str(&aligned(&rows));
    out
}

/// The warning `samples-too-few` when a sweep ranks by its target window over too few
/// samples to resolve it: the 95 % interval of `p_in_window` at 0.9 (Wilson's) wider than
/// ±0.05.
pub(super) fn resolution_warning(s: &sweep::Sweep) -> Option<String> {
    let r = s.robustness.as_ref()?;
    s.target.filter(|t| t.window_s.is_some())?;
    let half = crate::robust::stats::wilson_half_width(0.9, r.samples);
    (half > 0.05).then(|| {
        format!(
            "samples-too-few: with {} samples the 95 % interval of p_in_window at 0.9 is +-{:.3} (over 0.05), too wide to resolve the target window; {} samples would bring it to 0.05",
            r.samples,
            half,
            crate::robust::stats::samples_for_half_width(0.9, 0.05)
        )
    })
}

pub(super) fn constraint_text(c: &Constraint) -> String {
    match (c.min, c.max) {
        (Some(lo), Some(hi)) => format!("{} <= {} <= {}", g(lo), c.metric, g(hi)),
        (Some(lo), None) => format!("{} >= {}", c.metric, g(lo)),
        (None, Some(hi)) => format!("{} <= {}", c.metric, g(hi)),
        (None, None) => c.metric.to_string(),
    }
}
