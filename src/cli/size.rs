//! `bmac size DESIGN.toml --vary KEY --target-time T`: the value of one numeric key that
//! makes the valve close at the target time (or reach a target travel).

use std::path::PathBuf;

use clap::Args;
use serde_json::{json, Value};

use super::{load_catalog, to_json, Cli, CliError, Format, Outcome};
use crate::design::apply::KeyedDesign;
use crate::sim::RunOptions;
use crate::sweep::parse::canonical_key;
use crate::sweep::size::{self, g, SizeError, SizeTarget, RELATIVE_TOLERANCE, SAMPLES};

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
    /// The values to search, in the key's unit (default: a tenth to ten times the design's
    /// value, or 0 to 100 where it is zero).
    #[arg(long, value_name = "LO,HI", value_delimiter = ',', allow_negative_numbers = true)]
    pub within: Vec<f64>,
    /// Stop full-model runs at actuation (the margin is then the travel up to actuation).
    #[arg(long)]
    pub stop_at_actuation: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Run the command.
pub fn execute(cli: &Cli, args: &SizeArgs) -> Result<Outcome, CliError> {
    let key = canonical_key(&args.vary).map_err(|m| CliError::Usage(format!("--vary: {m}")))?;
    let target = size_target(args)?;
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    let base = design.resolved.iter().find(|v| v.key == key).map(|v| v.value);
    let (within, default) = search_range(base, &args.within)?;
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let options = RunOptions { stop_at_actuation: args.stop_at_actuation, ..RunOptions::default() };
    let query = Query { args, key: &key, target, within, default };
    match size::size(keyed, &key, target, within, &options) {
        Ok(s) => Ok(Outcome { stdout: query.found(&s), error: None }),
        Err(SizeError::Key(m)) => Err(CliError::Usage(m)),
        Err(SizeError::Budget(b)) => Err(CliError::Budget(b)),
        Err(SizeError::Unreachable { message, range, evaluations }) => {
            let message = if default {
                format!("{message} (searched the default --within {},{})", g(within.0), g(within.1))
            } else {
                message
            };
            let (_, unit) = target.quantity();
            let stdout = query.failed(json!({
                "status": "target-unreachable",
                "message": message,
                "achievable": range.map(|((qmin, xmin), (qmax, xmax))| json!({
                    "min": qmin, "min_at": xmin, "max": qmax, "max_at": xmax, "unit": unit,
                })),
                "evaluations": evaluations,
            }));
            Ok(Outcome { stdout, error: Some(CliError::Failed(message)) })
        }
        Err(SizeError::NotConverged(message)) => {
            let stdout = query.failed(json!({"status": "not-converged", "message": message}));
            Ok(Outcome { stdout, error: Some(CliError::Failed(message)) })
        }
    }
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

/// The search interval: `--within LO,HI`, or a decade either side of the design's value (0..100
/// when it is zero or absent); and whether it is the default.
fn search_range(base: Option<f64>, within: &[f64]) -> Result<((f64, f64), bool), CliError> {
    match within {
        [] => Ok((
            match base {
                Some(v) if v > 0.0 => (v / 10.0, v * 10.0),
                Some(v) if v < 0.0 => (v * 10.0, v / 10.0),
                _ => (0.0, 100.0),
            },
            true,
        )),
        [lo, hi] => Ok(((*lo, *hi), false)),
        other => Err(CliError::Usage(format!("--within takes two values LO,HI, but has {}", other.len()))),
    }
}

/// One sizing question and how to report its answer.
struct Query<'a> {
    args: &'a SizeArgs,
    key: &'a str,
    target: SizeTarget,
    within: (f64, f64),
    default: bool,
}

impl Query<'_> {
    /// The JSON object: the question's fields, then `extra`'s.
    fn json(&self, extra: Value) -> Value {
        let target = match self.target {
            SizeTarget::Time(t) => json!({"actuation_time_s": t}),
            SizeTarget::Travel(d) => json!({"tip_travel_max_mm": d}),
        };
        let mut m = json!({
            "schema": "bmac.size/1",
            "design": self.args.design.display().to_string(),
            "key": self.key,
            "target": target,
            "within": [self.within.0, self.within.1],
        })
        .as_object()
        .cloned()
        .unwrap_or_default();
        if let Value::Object(e) = extra {
            m.extend(e);
        }
        Value::Object(m)
    }

    /// A failed search: JSON with null results and the failure's fields; no text (the error says it).
    fn failed(&self, extra: Value) -> String {
        match self.args.format {
            Format::Json => {
                let nulls = json!({"value": null, "actuation_time_s": null, "margin_mm": null});
                let mut v = self.json(nulls);
                if let (Value::Object(m), Value::Object(e)) = (&mut v, extra) {
                    m.extend(e);
                }
                to_json(&v)
            }
            Format::Text => String::new(),
        }
    }

    fn found(&self, s: &size::Sized) -> String {
        let e = &s.evaluation;
        match self.args.format {
            Format::Json => to_json(&self.json(json!({
                "value": e.value,
                "actuation_time_s": e.actuation_time_s,
                "tip_travel_max_mm": e.tip_travel_max_mm,
                "margin_mm": e.margin_mm,
                "status": "ok",
                "run_status": e.status,
                "fidelity": e.fidelity,
                "iterations": s.iterations,
                "evaluations": s.evaluations,
                "relative_tolerance": RELATIVE_TOLERANCE,
                "other_roots": s.other_roots,
            }))),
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
            "  search           [{}, {}]{}: {} samples, then {} regula falsi iterations ({} runs, model {})\n",
            g(self.within.0),
            g(self.within.1),
            if self.default { " (default --within)" } else { "" },
            SAMPLES + 1,
            s.iterations,
            s.evaluations,
            e.fidelity
        ));
        if !s.other_roots.is_empty() {
            let r: Vec<String> = s.other_roots.iter().map(|x| g(*x)).collect();
            out.push_str(&format!(
                "  note             the target is also reached near {key} = {} (the smallest value is reported)\n",
                r.join(", ")
            ));
        }
        out
    }
}
