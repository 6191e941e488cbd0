//! `bmac size DESIGN.toml --vary KEY --target-time T`: the value of one numeric key that
//! makes the valve close at the target time (or reach a target travel).

use std::path::PathBuf;

use clap::Args;

use super::progress::Progress;
use super::{load_catalog, to_json, Cli, CliError, Format, Outcome};
use crate::design::apply::KeyedDesign;
use crate::design::keys::canonical_key;
use crate::output::size_report::{Achievable, CostReport, SizeReport};
use crate::sim::RunOptions;
use crate::size::{self, g, SearchCost, SizeError, SizeSettings, SizeTarget, RELATIVE_TOLERANCE};

/// Arguments of `bmac size`.
#[derive(Debug, Args)]
pub struct SizeArgs {
    /// The design file.
    pub design: PathBuf,
    /// The numeric key to size, by its dotted name (e.g. `feed.channel[0].length_mm`).
    #[arg(long, value_name = "KEY")]
    pub vary: String,
    /// Target actuation time, s.
    #[arg(long, value_name = "S", required_unless_present = "target_travel", conflicts_with = "target_travel")]
    pub target_time: Option<f64>,
    /// Target maximum tip travel, mm.
    #[arg(long, value_name = "MM")]
    pub target_travel: Option<f64>,
    /// The values to search, in the key's unit (default: the key's hard range). The search
    /// starts at the design's value and steps outward in ×2 steps either way.
    #[arg(long, value_name = "LO,HI", value_delimiter = ',', allow_negative_numbers = true)]
    pub within: Vec<f64>,
    /// The work limit of the whole search, node-steps (default: the design's `[solver]
    /// max_work`, 1e9 unless it sets one): a search estimated over it is refused (exit 2).
    #[arg(long, value_name = "NODE_STEPS")]
    pub max_work: Option<f64>,
    /// Stop full-model runs at actuation (the margin is then the travel up to actuation).
    #[arg(long)]
    pub stop_at_actuation: bool,
    /// No progress on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Run the command.
pub fn execute(cli: &Cli, args: &SizeArgs) -> Result<Outcome, CliError> {
    let key = canonical_key(&args.vary).map_err(|m| CliError::Usage(format!("--vary: {m}")))?;
    let target = size_target(args)?;
    let within = within(&args.within)?;
    if let Some(w) = args.max_work.filter(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(CliError::Usage(format!("--max-work must be a positive number of node-steps, but is {w}")));
    }
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let options = RunOptions { stop_at_actuation: args.stop_at_actuation, ..RunOptions::default() };
    let progress = Progress::new("runs", args.quiet);
    let (start, step) = (|n: u64| progress.set_total(n), || progress.inc(1));
    let settings = SizeSettings { within, options: &options, max_work: args.max_work, start: &start, step: &step };
    let query = Query { args, key: &key, target, default: within.is_none() };
    let result = size::size(keyed, &key, target, &settings);
    progress.finish();
    match result {
        Ok(s) => Ok(Outcome { stdout: query.found(&s), error: None }),
        Err(SizeError::Key(m)) => Err(CliError::Usage(m)),
        Err(SizeError::Budget(b)) => Err(CliError::Budget(b)),
        Err(SizeError::SearchBudget { message, estimate, max_work }) => {
            let report = SizeReport {
                estimate: Some(CostReport::of(&estimate)),
                max_work: Some(max_work),
                message: Some(message.clone()),
                ..query.report("over-budget")
            };
            Ok(Outcome { stdout: query.failed(&report), error: Some(CliError::Usage(message)) })
        }
        Err(SizeError::Unreachable { message, range, evaluations, cost }) => {
            let (_, unit) = target.quantity();
            let achievable = range.map(|((min, min_at), (max, max_at))| Achievable { max, max_at, min, min_at, unit });
            let report = SizeReport {
                achievable: Some(achievable),
                evaluations: Some(evaluations),
                message: Some(message.clone()),
                models: Some(CostReport::of(&cost).models),
                ..query.report("target-unreachable")
            };
            Ok(Outcome { stdout: query.failed(&report), error: Some(CliError::Failed(message)) })
        }
        Err(SizeError::NotConverged(message)) => {
            let report = SizeReport { message: Some(message.clone()), ..query.report("not-converged") };
            Ok(Outcome { stdout: query.failed(&report), error: Some(CliError::Failed(message)) })
        }
    }
}

/// Runs by model as text: `40 reduced (arc-exact), 3 full (fdm-dynamic)`.
fn models_text(c: &SearchCost) -> String {
    let parts: Vec<String> = c.models.iter().map(|m| format!("{} {} ({})", m.runs, m.fidelity, m.beam_model)).collect();
    parts.join(", ")
}

/// `--target-time S` or `--target-travel MM`, positive and finite.
fn size_target(args: &SizeArgs) -> Result<SizeTarget, CliError> {
    match (args.target_time, args.target_travel) {
        (Some(t), None) if t.is_finite() && t > 0.0 => Ok(SizeTarget::Time(t)),
        (None, Some(d)) if d.is_finite() && d > 0.0 => Ok(SizeTarget::Travel(d)),
        (Some(t), _) => Err(CliError::Usage(format!("--target-time must be positive, but is {t}"))),
        (_, Some(d)) => Err(CliError::Usage(format!("--target-travel must be positive, but is {d}"))),
        (None, None) => Err(CliError::Usage("give --target-time S or --target-travel MM".into())),
    }
}

/// `--within LO,HI`, if given.
fn within(within: &[f64]) -> Result<Option<(f64, f64)>, CliError> {
    match within {
        [] => Ok(None),
        [lo, hi] => Ok(Some((*lo, *hi))),
        other => Err(CliError::Usage(format!("--within takes two values LO,HI, but has {}", other.len()))),
    }
}

/// One sizing question and how to report its answer.
struct Query<'a> {
    args: &'a SizeArgs,
    key: &'a str,
    target: SizeTarget,
    default: bool,
}

impl Query<'_> {
    /// The question's report with `status` and no answer.
    fn report(&self, status: &'static str) -> SizeReport {
        SizeReport::question(self.args.design.display().to_string(), self.key, self.target, status)
    }

    /// A failed search: JSON with null results and the failure's fields; no text (the error
    /// says it).
    fn failed(&self, report: &SizeReport) -> String {
        match self.args.format {
            Format::Json => to_json(report),
            Format::Text => String::new(),
        }
    }

    fn found(&self, s: &size::Sized) -> String {
        match self.args.format {
            Format::Json => to_json(&self.report("ok").found(s, self.default)),
            Format::Text => self.found_text(s),
        }
    }

    fn found_text(&self, s: &size::Sized) -> String {
        let (e, key) = (&s.evaluation, self.key);
        let (quantity, unit) = self.target.quantity();
        let or =
            |v: Option<f64>, unit: &str, none: &str| v.map_or_else(|| none.to_string(), |t| format!("{} {unit}", g(t)));
        let mut out = format!("{key} = {}\n", g(e.value));
        out.push_str(&format!("  actuation time   {}\n", or(e.actuation_time_s, "s", "never closes")));
        out.push_str(&format!("  max tip travel   {}\n", or(e.tip_travel_max_mm, "mm", "-")));
        out.push_str(&format!("  margin           {}\n", or(e.margin_mm, "mm", "-")));
        out.push_str(&format!(
            "  target           {quantity} {} {unit} (to {RELATIVE_TOLERANCE:e} relative)\n",
            g(self.target.value())
        ));
        out.push_str(&format!(
            "  search           from {} in x2 steps within [{}, {}]{}: bracket [{}, {}], then {} regula falsi iterations\n",
            g(s.nominal),
            g(s.range.0),
            g(s.range.1),
            if self.default { " (the key's range)" } else { "" },
            g(s.bracket.0),
            g(s.bracket.1),
            s.iterations,
        ));
        out.push_str(&format!(
            "  runs             {}: {} (estimated {:.1e} node-steps, {}, of --max-work {:.1e})\n",
            s.evaluations,
            models_text(&s.cost),
            s.estimate.work,
            super::progress::approx_seconds(s.estimate.seconds),
            s.max_work
        ));
        if !s.other_roots.is_empty() {
            let r: Vec<String> = s.other_roots.iter().map(|x| g(*x)).collect();
            out.push_str(&format!(
                "  note             the target is also reached near {key} = {} (the one nearest the design's value is reported)\n",
                r.join(", ")
            ));
        }
        out
    }
}
