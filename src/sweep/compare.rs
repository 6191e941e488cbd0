//! Two cases of a sweep rerun on the same samples, and the difference in each robust metric
//! with its 95 % interval (`bmac sweep compare`). Under common random numbers the pairs share
//! their paper, so the difference's interval is the designs' alone; docs/model.md,
//! "Robustness and sensitivity".

use serde::Serialize;

use super::base::case_inputs;
use super::objectives::Target;
use super::sample::Plan;
use crate::design::apply::{KeyedDesign, ValueError};
use crate::design::robustness::Robustness;
use crate::robust::stats::{paired_difference, paired_quantile_difference, proportion, quantile_interval};
use crate::robust::{outcomes, quantile, SampleFailure, SampleOutcome};
use crate::sim::{self, RunOptions};

/// An estimate and its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub value: Option<f64>,
    pub ci95_lo: Option<f64>,
    pub ci95_hi: Option<f64>,
}

impl Estimate {
    fn of((value, lo, hi): (f64, f64, f64)) -> Estimate {
        Estimate { value: Some(value), ci95_lo: Some(lo), ci95_hi: Some(hi) }
    }
}

/// One metric of both cases and their difference `a − b`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricComparison {
    pub metric: &'static str,
    pub a: Estimate,
    pub b: Estimate,
    pub difference: Estimate,
}

/// Both cases over the same samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub samples: u32,
    pub replicates: u32,
    pub streams: &'static str,
    pub metrics: Vec<MetricComparison>,
}

/// The samples' outcomes of case `k` (stream key `id`).
fn case_outcomes(
    keyed: &KeyedDesign,
    plan: &Plan,
    (k, id): (u64, &str),
    r: &Robustness,
) -> Result<Vec<SampleOutcome>, CompareError> {
    let inputs = case_inputs(keyed, plan, k)?;
    let spec = inputs.spec();
    let options = RunOptions::default();
    let nominal = sim::plan(&spec, &options)?.run(&options).0;
    if !nominal.status.is_ok() {
        return Err(CompareError::Failed { id: id.to_string(), detail: nominal.status.detail().unwrap_or_default() });
    }
    outcomes(keyed, &inputs, (&nominal, &options), r, id)
        .map_err(|failure| CompareError::Sample { id: id.to_string(), failure: Box::new(failure) })
}

/// Why two cases could not be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// A case's values do not apply to the base design.
    #[error(transparent)]
    Value(#[from] ValueError),
    /// A case's nominal run is over the work budget.
    #[error(transparent)]
    Budget(#[from] sim::BudgetExceeded),
    /// A case's nominal run failed.
    #[error("case {id}: {detail}")]
    Failed {
        /// The case id.
        id: String,
        /// The failed status's detail.
        detail: String,
    },
    /// A sample of a case failed.
    #[error("case {id}: {failure}")]
    Sample {
        /// The case id.
        id: String,
        /// The sample and why.
        failure: Box<SampleFailure>,
    },
}

/// A percentile of one case with its order-statistic interval.
fn percentile(values: &[f64], p: f64) -> Estimate {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (ci95_lo, ci95_hi) = quantile_interval(&sorted, p);
    Estimate { value: quantile(&sorted, p), ci95_lo, ci95_hi }
}

/// Rerun cases `a` and `b` (index and id) of `plan` on the samples of `r`, judged against
/// `target`'s window where it has one.
pub fn compare(
    keyed: &KeyedDesign,
    plan: &Plan,
    (a, b): ((u64, &str), (u64, &str)),
    r: &Robustness,
    target: Option<Target>,
) -> Result<Comparison, CompareError> {
    let (oa, ob) = (case_outcomes(keyed, plan, a, r)?, case_outcomes(keyed, plan, b, r)?);
    let reps = crate::robust::stream::replicates(r.samples);
    let mut metrics = Vec::new();
    let mut fraction = |metric: &'static str, hit: &dyn Fn(&SampleOutcome) -> bool| {
        let (ha, hb): (Vec<bool>, Vec<bool>) = (oa.iter().map(hit).collect(), ob.iter().map(hit).collect());
        let (pa, pb) = (proportion(&ha, reps), proportion(&hb, reps));
        let difference = Estimate::of(paired_difference(&ha, &hb, reps));
        metrics.push(MetricComparison { metric, a: Estimate::of(pa), b: Estimate::of(pb), difference });
    };
    fraction("p_closes", &|o| o.actuation_s.is_some());
    if let Some(t) = target.filter(|t| t.window_s.is_some()) {
        fraction("p_in_window", &|o| o.actuation_s.is_some_and(|x| t.in_window(Some(x))));
    }
    let times = |o: &[SampleOutcome]| o.iter().map(|x| x.actuation_s.unwrap_or(f64::INFINITY)).collect::<Vec<_>>();
    let travel = |o: &[SampleOutcome]| o.iter().map(|x| x.travel_mm).collect::<Vec<_>>();
    let (ta, tb, za, zb) = (times(&oa), times(&ob), travel(&oa), travel(&ob));
    let stats: [(&'static str, &[f64], &[f64], f64); 6] = [
        ("actuation_p05_s", &ta, &tb, 0.05),
        ("actuation_p50_s", &ta, &tb, 0.50),
        ("actuation_p95_s", &ta, &tb, 0.95),
        ("tip_travel_max_p05_mm", &za, &zb, 0.05),
        ("tip_travel_max_p50_mm", &za, &zb, 0.50),
        ("tip_travel_max_p95_mm", &za, &zb, 0.95),
    ];
    for (metric, x, y, p) in stats {
        let difference = paired_quantile_difference(x, y, p, reps).map(Estimate::of).unwrap_or(Estimate {
            value: None,
            ci95_lo: None,
            ci95_hi: None,
        });
        metrics.push(MetricComparison { metric, a: percentile(x, p), b: percentile(y, p), difference });
    }
    Ok(Comparison { samples: r.samples, replicates: reps, streams: r.streams.name(), metrics })
}
