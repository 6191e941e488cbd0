//! What a `bmac size` search costs: its runs by model with their estimated work, and the
//! refusal of a search whose work is over the limit (see [`super::size`]).

use super::SizeError;

/// How many runs of a search used one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCount {
    /// `reduced` or `full`.
    pub fidelity: &'static str,
    /// The beam model.
    pub beam_model: &'static str,
    /// Runs.
    pub runs: usize,
    /// Their estimated work, node-steps.
    pub work: f64,
}

/// The runs of a search: how many, with which models, and their estimated work.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SearchCost {
    /// Runs.
    pub runs: usize,
    /// Estimated work, node-steps.
    pub work: f64,
    /// Estimated wall time, s.
    pub seconds: f64,
    /// Runs by model, in the order first used.
    pub models: Vec<ModelCount>,
}

impl SearchCost {
    pub(super) fn add(&mut self, fidelity: &'static str, beam_model: &'static str, work: f64, seconds: f64) {
        self.runs += 1;
        self.work += work;
        self.seconds += seconds;
        match self.models.iter_mut().find(|m| m.fidelity == fidelity && m.beam_model == beam_model) {
            Some(m) => {
                m.runs += 1;
                m.work += work;
            }
            None => self.models.push(ModelCount { fidelity, beam_model, runs: 1, work }),
        }
    }
}

/// The refusal of a search over `max_work`: before it ran (`spent` None) or before the run
/// that would pass the limit (`spent`: what the search had run, and that run's work).
pub(super) fn over_limit(
    key: &str,
    estimate: &SearchCost,
    max_work: f64,
    spent: Option<(&SearchCost, f64)>,
) -> SizeError {
    let models: Vec<String> = estimate
        .models
        .iter()
        .map(|m| format!("{} {} {} ({:.1e} node-steps)", m.runs, m.fidelity, m.beam_model, m.work))
        .collect();
    let head = match spent {
        None => format!(
            "sizing `{key}` needs about {:.2e} node-steps in {} runs ({}; about {:.0} s)",
            estimate.work,
            estimate.runs,
            models.join(", "),
            estimate.seconds
        ),
        Some((cost, next)) => format!(
            "sizing `{key}` stopped after {} runs and {:.2e} node-steps (the pilot estimated {:.2e} in {} runs: {}): the next run needs {next:.2e} more",
            cost.runs,
            cost.work,
            estimate.work,
            estimate.runs,
            models.join(", ")
        ),
    };
    let message = format!(
        "{head}, over the limit of {max_work:.2e} node-steps set by --max-work (default: the design's [solver] max_work); narrow --within, raise --max-work, or lower the cost of each run ([solver] fidelity, beam_mode, cells, t_end_s)"
    );
    SizeError::SearchBudget { message, estimate: estimate.clone(), max_work }
}
