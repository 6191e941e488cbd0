//! What a sweep will cost, estimated before it runs: each case is planned ([`sim::plan`]: the
//! reduced model's answer, the model choice and the work in node-steps, about the cost of a
//! reduced run) and its work converted to seconds by [`estimated_seconds`], the one
//! conversion, with the constants measured per model family. A case with `[robustness]`
//! costs its nominal run and one run per sample of the model the nominal chose.
//!
//! A plan too large to plan every case quickly is estimated from a sample of its cases (a
//! Weyl sequence over the case indices, so no grid axis is aliased) and scaled to the whole;
//! [`SweepCost::planned`] says how many were planned.

use rayon::prelude::*;

use super::base::case_inputs;
use super::sample::Plan;
use crate::design::apply::KeyedDesign;
use crate::sim::budget::estimated_seconds;
use crate::sim::{self, RunOptions};

/// The cases `sweep check` plans at most (about 0.1–0.4 s on two cores).
pub const CHECK_CASES: u64 = 20_000;
/// The cases `sweep run` plans at most before it starts (a few ms: planning a reduced case
/// costs about as much as running it, so the run itself is not slowed).
pub const RUN_CASES: u64 = 2_000;

/// The estimated cost of the cases of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCost {
    /// `reduced` (the closed-form front) or `full` (HSMAC).
    pub fidelity: &'static str,
    /// The beam model.
    pub beam_model: &'static str,
    /// Cases (scaled to the whole plan when sampled).
    pub cases: f64,
    /// Work, node-steps (robustness samples included).
    pub work: f64,
    /// Estimated wall time on one core, s.
    pub seconds: f64,
}

/// The estimated cost of a sweep's cases.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepCost {
    /// The cases estimated for (the plan's, or one shard's).
    pub cases: u64,
    /// The cases planned to estimate it (all of them, or a sample).
    pub planned: u64,
    /// Runs per case: 1, plus the `[robustness]` samples.
    pub runs_per_case: u64,
    /// By model, the most expensive first.
    pub models: Vec<ModelCost>,
    /// Cases over their work budget (refused, cost nothing), scaled.
    pub over_budget: f64,
    /// Cases whose values the design rejects, scaled.
    pub invalid: f64,
    /// Estimated wall time of every case on one core, s.
    pub seconds: f64,
}

impl SweepCost {
    /// Whether the estimate comes from a sample of the cases.
    pub fn sampled(&self) -> bool {
        self.planned < self.cases
    }
}

/// Plan the cases `shard` (`i` of `n`) of `plan` on the base of `keyed`, at most `limit` of
/// them (a sample beyond), and estimate their cost.
pub fn estimate(
    keyed: &KeyedDesign,
    plan: &Plan,
    options: &RunOptions,
    robust_samples: u32,
    (shard_i, shard_n, limit): (u64, u64, u64),
) -> SweepCost {
    let cases = plan.shard_len(shard_i, shard_n);
    let planned = cases.min(limit.max(1));
    let runs_per_case = 1 + u64::from(robust_samples);
    // Case j of the shard is plan case shard_i + j shard_n; a sample takes j along a Weyl sequence.
    let pick = |m: u64| -> u64 {
        if planned == cases {
            m
        } else {
            let u = (0.5 + m as f64 * 0.618_033_988_749_894_9).fract();
            ((u * cases as f64) as u64).min(cases - 1)
        }
    };
    let tally = (0..planned)
        .into_par_iter()
        .fold(Tally::default, |mut t, m| {
            t.case(keyed, plan, shard_i + pick(m) * shard_n, options, runs_per_case);
            t
        })
        .reduce(Tally::default, Tally::merge);
    let scale = if planned > 0 { cases as f64 / planned as f64 } else { 0.0 };
    let mut models: Vec<ModelCost> = tally
        .models
        .into_iter()
        .map(|m| ModelCost { cases: m.cases * scale, work: m.work * scale, seconds: m.seconds * scale, ..m })
        .collect();
    models.sort_by(|a, b| b.seconds.total_cmp(&a.seconds));
    let seconds = models.iter().map(|m| m.seconds).sum();
    SweepCost {
        cases,
        planned,
        runs_per_case,
        models,
        over_budget: tally.over_budget * scale,
        invalid: tally.invalid * scale,
        seconds,
    }
}

/// Counts of planned cases, unscaled.
#[derive(Debug, Default)]
struct Tally {
    models: Vec<ModelCost>,
    over_budget: f64,
    invalid: f64,
}

impl Tally {
    fn case(&mut self, keyed: &KeyedDesign, plan: &Plan, k: u64, options: &RunOptions, runs: u64) {
        let Ok(inputs) = case_inputs(keyed, plan, k) else {
            self.invalid += 1.0;
            return;
        };
        let spec = inputs.spec();
        let Ok(p) = sim::plan(&spec, options) else {
            self.over_budget += 1.0;
            return;
        };
        let fidelity = p.choice.flow.fidelity();
        let work = p.work * runs as f64;
        let seconds = estimated_seconds(work, p.choice.flow, p.choice.beam);
        self.add(ModelCost { fidelity, beam_model: p.choice.beam.name(), cases: 1.0, work, seconds });
    }

    fn add(&mut self, c: ModelCost) {
        match self.models.iter_mut().find(|m| m.fidelity == c.fidelity && m.beam_model == c.beam_model) {
            Some(m) => {
                m.cases += c.cases;
                m.work += c.work;
                m.seconds += c.seconds;
            }
            None => self.models.push(c),
        }
    }

    fn merge(mut self, other: Tally) -> Tally {
        for m in other.models {
            self.add(m);
        }
        self.over_budget += other.over_budget;
        self.invalid += other.invalid;
        self
    }
}
