//! Running a robust design: its samples, each the nominal inputs with every spread's key set
//! to its perturbed value, run with the model the nominal run chose (so that a sample near a
//! threshold of the `auto` choice does not switch models), in parallel with the results kept
//! in sample order.

use rayon::prelude::*;

use super::stats::{summarise, RobustSummary, SampleOutcome};
use super::stream::{perturb, replicates, SampleStream};
use crate::design::apply::{KeyError, KeyValue, KeyedDesign, ValueError};
use crate::design::robustness::Robustness;
use crate::design::rules::Rule;
use crate::design::DesignInputs;
use crate::sim::{self, BeamMode, BeamModel, Fidelity, FlowModel, RunOptions, RunResult};

/// `inputs` with the model pinned to what `nominal` ran.
pub fn pinned(inputs: &DesignInputs, nominal: &RunResult) -> DesignInputs {
    let mut out = inputs.clone();
    let s = &mut out.solver;
    match (nominal.flow_model, nominal.beam_model) {
        (FlowModel::WashburnExact, BeamModel::ArcModal) => {
            (s.fidelity, s.beam_mode) = (Fidelity::Reduced, BeamMode::Dynamic)
        }
        (FlowModel::WashburnExact, _) => (s.fidelity, s.beam_mode) = (Fidelity::Reduced, BeamMode::QuasiStatic),
        (_, BeamModel::FdmDynamic) => (s.fidelity, s.beam_mode) = (Fidelity::Full, BeamMode::Dynamic),
        _ => (s.fidelity, s.beam_mode) = (Fidelity::Full, BeamMode::QuasiStatic),
    }
    out
}

/// The nominal value and rule of every spread's key, looked up once for all the samples.
type Nominals = Vec<(f64, Rule)>;

fn nominals(keyed: &KeyedDesign, base: &DesignInputs, r: &Robustness) -> Result<Nominals, KeyError> {
    r.spreads.iter().map(|s| keyed.number(base, &s.key)).collect()
}

/// The inputs of sample `i` of the stream `seed`: `base` with every spread applied.
fn sample_inputs(
    keyed: &KeyedDesign,
    (base, nominal): (&DesignInputs, &Nominals),
    r: &Robustness,
    stream: &SampleStream,
    i: u32,
) -> Result<DesignInputs, ValueError> {
    let mut inputs = base.clone();
    for (d, (s, (x0, rule))) in r.spreads.iter().zip(nominal).enumerate() {
        if s.relative_sd == 0.0 {
            continue;
        }
        let x = perturb(r.distribution, *x0, s.relative_sd, rule, stream.unit(i, d));
        keyed.apply(&mut inputs, &s.key, KeyValue::Number(x)).map_err(|why| ValueError {
            key: s.key.clone(),
            value: x.to_string(),
            why,
        })?;
    }
    Ok(inputs)
}

/// Run one sample with the nominal run's options: its actuation time and maximum travel, or
/// why it failed.
fn run_sample(
    keyed: &KeyedDesign,
    base: (&DesignInputs, &Nominals),
    (r, options): (&Robustness, &RunOptions),
    stream: &SampleStream,
    i: u32,
) -> Result<SampleOutcome, SampleError> {
    let inputs = sample_inputs(keyed, base, r, stream, i)?;
    let spec = inputs.spec();
    let plan = sim::plan(&spec, options).map_err(|e| SampleError::Budget(e.to_string()))?;
    let (result, _) = plan.run(options);
    if !result.status.is_ok() {
        let detail = result.status.detail().unwrap_or_default();
        return Err(SampleError::Solver { kind: result.status.kind().unwrap_or("failed"), detail });
    }
    Ok(SampleOutcome { actuation_s: result.actuation_time, travel_mm: result.tip_travel_max * 1e3 })
}

/// Why a sample gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    /// A spread's key has no nominal value to perturb.
    #[error(transparent)]
    Key(#[from] KeyError),
    /// The design rejects a sample's value.
    #[error(transparent)]
    Value(#[from] ValueError),
    /// The sample is over the work budget (the budget's message).
    #[error("{0}")]
    Budget(String),
    /// A solver failed: its status's kind and detail.
    #[error("{kind}: {detail}")]
    Solver {
        /// The failure's machine name.
        kind: &'static str,
        /// Its counters.
        detail: String,
    },
}

/// A sample that did not give a result.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleFailure {
    /// The sample's index.
    pub sample: u32,
    /// Why: values the design rejects, a work budget, or a failed solver status.
    pub message: SampleError,
}

impl std::fmt::Display for SampleFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "robustness sample {} failed: {}", self.sample, self.message)
    }
}

/// The samples' outcomes of the design `inputs` (whose nominal run is `nominal`, made with
/// `options`, whose stop the samples share) with stream key `case_key`, in sample order. Any
/// failed sample fails the whole set (the first failure, by index, is reported): statistics
/// are never taken over a silently smaller set.
pub fn outcomes(
    keyed: &KeyedDesign,
    inputs: &DesignInputs,
    (nominal, options): (&RunResult, &RunOptions),
    r: &Robustness,
    case_key: &str,
) -> Result<Vec<SampleOutcome>, SampleFailure> {
    let base = pinned(inputs, nominal);
    let values = nominals(keyed, &base, r).map_err(|e| SampleFailure { sample: 0, message: e.into() })?;
    let stream = SampleStream::new(r, case_key);
    // The samples stop where the nominal run stops, and record nothing.
    let options = &RunOptions { stop_at_actuation: options.stop_at_actuation, ..RunOptions::default() };
    let outcomes: Vec<Result<SampleOutcome, SampleError>> =
        (0..r.samples).into_par_iter().map(|i| run_sample(keyed, (&base, &values), (r, options), &stream, i)).collect();
    let mut ok = Vec::with_capacity(outcomes.len());
    for (i, o) in outcomes.into_iter().enumerate() {
        ok.push(o.map_err(|message| SampleFailure { sample: i as u32, message })?);
    }
    Ok(ok)
}

/// The robust summary of the design `inputs` over its samples ([`outcomes`]); `in_window`
/// tells whether a closing time lies in the target window.
pub fn evaluate(
    keyed: &KeyedDesign,
    inputs: &DesignInputs,
    run: (&RunResult, &RunOptions),
    r: &Robustness,
    case_key: &str,
    in_window: Option<&(dyn Fn(f64) -> bool + Sync)>,
) -> Result<RobustSummary, SampleFailure> {
    let ok = outcomes(keyed, inputs, run, r, case_key)?;
    let window = in_window.map(|w| w as &dyn Fn(f64) -> bool);
    Ok(summarise(&ok, replicates(r.samples), window))
}
