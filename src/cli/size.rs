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
    let target = match (args.target_time, args.target_travel) {
        (Some(t), None) if t.is_finite() && t > 0.0 => SizeTarget::Time(t),
        (None, Some(d)) if d.is_finite() && d > 0.0 => SizeTarget::Travel(d),
        (Some(t), _) => return Err(CliError::Usage(format!("--target-time must be positive, but is {t}"))),
        (_, Some(d)) => return Err(CliError::Usage(format!("--target-travel must be positive, but is {d}"))),
        (None, None) => return Err(CliError::Usage("give --target-time S or --target-travel MM".into())),
    };
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    let base = design.resolved.iter().find(|v| v.key == key).map(|v| v.value);
    let (within, default) = match args.within.as_slice() {
        [] => (
            match base {
                Some(v) if v > 0.0 => (v / 10.0, v * 10.0),
                Some(v) if v < 0.0 => (v * 10.0, v / 10.0),
                _ => (0.0, 100.0),
            },
            true,
        ),
        [lo, hi] => ((*lo, *hi), false),
        other => {
            return Err(CliError::Usage(format!("--within takes two values LO,HI, but has {}", other.len())));
        }
    };
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let options = RunOptions { stop_at_actuation: args.stop_at_actuation, ..RunOptions::default() };
    let (quantity, unit) = target.quantity();
    let target_json = match target {
        SizeTarget::Time(t) => json!({"actuation_time_s": t}),
        SizeTarget::Travel(d) => json!({"tip_travel_max_mm": d}),
    };
    let head = json!({
        "schema": "bmac.size/1",
        "design": args.design.display().to_string(),
        "key": key,
        "target": target_json,
        "within": [within.0, within.1],
    });
    let with = |extra: Value| -> Value {
        let mut m = head.as_object().cloned().unwrap_or_default();
        if let Value::Object(e) = extra {
            m.extend(e);
        }
        Value::Object(m)
    };
    match size::size(keyed, &key, target, within, &options) {
        Ok(s) => {
            let e = &s.evaluation;
            let stdout = match args.format {
                Format::Json => to_json(&with(json!({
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
                Format::Text => {
                    let mut out = format!("{key} = {}\n", g(e.value));
                    out.push_str(&format!(
                        "  actuation time   {}\n",
                        e.actuation_time_s.map(|t| format!("{} s", g(t))).unwrap_or_else(|| "never closes".into())
                    ));
                    out.push_str(&format!(
                        "  max tip travel   {}\n",
                        e.tip_travel_max_mm.map(|t| format!("{} mm", g(t))).unwrap_or_else(|| "-".into())
                    ));
                    out.push_str(&format!(
                        "  margin           {}\n",
                        e.margin_mm.map(|t| format!("{} mm", g(t))).unwrap_or_else(|| "-".into())
                    ));
                    out.push_str(&format!(
                        "  target           {quantity} {} {unit} (to {RELATIVE_TOLERANCE:e} relative)\n",
                        g(target.value())
                    ));
                    out.push_str(&format!(
                        "  search           [{}, {}]{}: {} samples, then {} regula falsi iterations ({} runs, model {})\n",
                        g(within.0),
                        g(within.1),
                        if default { " (default --within)" } else { "" },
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
            };
            Ok(Outcome { stdout, error: None })
        }
        Err(SizeError::Key(m)) => Err(CliError::Usage(m)),
        Err(SizeError::Budget(b)) => Err(CliError::Budget(b)),
        Err(SizeError::Unreachable { message, range, evaluations }) => {
            let message = if default {
                format!("{message} (searched the default --within {},{})", g(within.0), g(within.1))
            } else {
                message
            };
            let stdout = match args.format {
                Format::Json => to_json(&with(json!({
                    "value": null,
                    "actuation_time_s": null,
                    "margin_mm": null,
                    "status": "target-unreachable",
                    "message": message,
                    "achievable": range.map(|((qmin, xmin), (qmax, xmax))| json!({
                        "min": qmin, "min_at": xmin, "max": qmax, "max_at": xmax, "unit": unit,
                    })),
                    "evaluations": evaluations,
                }))),
                Format::Text => String::new(),
            };
            Ok(Outcome { stdout, error: Some(CliError::Failed(message)) })
        }
        Err(SizeError::NotConverged(message)) => {
            let stdout = match args.format {
                Format::Json => to_json(&with(json!({
                    "value": null,
                    "actuation_time_s": null,
                    "margin_mm": null,
                    "status": "not-converged",
                    "message": message,
                }))),
                Format::Text => String::new(),
            };
            Ok(Outcome { stdout, error: Some(CliError::Failed(message)) })
        }
    }
}
