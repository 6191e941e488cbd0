//! `bmac check DESIGN.toml`: validate and print the resolved design.

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use super::{load_catalog, to_json, Cli, CliError, Format};
use crate::design::plausible;
use crate::design::robustness::Robustness;
use crate::design::{ResolvedName, ResolvedValue};
use crate::output::json::WarningReport;
use crate::output::table::shortest;

/// Arguments of `bmac check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The design file.
    pub design: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Serialize)]
struct CheckReport<'a> {
    schema: &'static str,
    name: &'a str,
    valid: bool,
    values: &'a [ResolvedValue],
    /// The name-valued keys (grades, kinds, feed side, gravity, fidelity, beam mode).
    names: &'a [ResolvedName],
    catalog_entries: Vec<String>,
    /// `[robustness]`, when the design has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    robustness: Option<RobustnessJson>,
    /// `[target]`, when the design has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    target: Option<crate::design::target::Target>,
    /// Values no real B-MaC valve has (`implausible-value`), as `bmac run` reports them.
    warnings: Vec<WarningReport>,
}

/// `[robustness]` as `bmac check` reports it.
#[derive(Serialize)]
pub struct RobustnessJson {
    samples: u32,
    distribution: &'static str,
    seed: u64,
    relative_sd: std::collections::BTreeMap<String, f64>,
}

impl RobustnessJson {
    pub fn new(r: &Robustness) -> RobustnessJson {
        RobustnessJson {
            samples: r.samples,
            distribution: r.distribution.name(),
            seed: r.seed,
            relative_sd: r.spreads.iter().map(|s| (s.key.clone(), s.relative_sd)).collect(),
        }
    }
}

/// The text lines of `[robustness]`.
pub fn robustness_text(r: &Robustness) -> String {
    let mut out = format!(
        "robustness: {} {} samples per design, seed {}; relative standard deviations:\n",
        r.samples,
        r.distribution.name(),
        r.seed
    );
    let width = r.spreads.iter().map(|s| s.key.len()).max().unwrap_or(0);
    for s in &r.spreads {
        out.push_str(&format!("  {:<width$}  {}\n", s.key, s.relative_sd));
    }
    out
}

/// The text line of `[target]`, as `bmac sweep check` prints a sweep's.
pub fn target_text(t: &crate::design::target::Target) -> String {
    let window = t.window_s.map(|w| format!(" +- {w} s")).unwrap_or_default();
    format!("target: actuation at {} s{window} (design file)\n", t.actuation_time_s)
}

/// The text rows `(key, value, origin)`, padded: each number in its shortest exact form, and
/// each name before the first number of its table (a channel's grade before its length), in
/// the order given.
fn rows<'a>(values: impl Iterator<Item = &'a ResolvedValue>, names: &[ResolvedName]) -> Vec<(String, String, String)> {
    let mut out: Vec<(String, String, String)> =
        values.map(|v| (v.key.clone(), shortest(v.value), v.origin.to_string())).collect();
    for n in names.iter().rev() {
        let table = n.key.rsplit_once('.').map_or("", |(t, _)| t);
        let at = out.iter().position(|r| r.0.rsplit_once('.').is_some_and(|(t, _)| t == table)).unwrap_or(out.len());
        out.insert(at, (n.key.clone(), n.value.clone(), n.origin.to_string()));
    }
    let key_width = out.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let value_width = out.iter().map(|r| r.1.len()).max().unwrap_or(0).max(12);
    out.into_iter().map(|(k, v, o)| (format!("{k:<key_width$}"), format!("{v:>value_width$}"), o)).collect()
}

/// The warnings `bmac check` prints: values no real valve has, and what the reduced model's
/// plan says of the gap.
fn warnings(design: &crate::design::Design) -> Vec<WarningReport> {
    // The plan is the reduced model's answer (microseconds unloaded): what it says of the gap.
    let plan = crate::sim::plan(&design.spec, &crate::sim::RunOptions::default()).ok();
    plausible::warnings(&design.inputs)
        .into_iter()
        .chain(plan.and_then(|p| p.gap_warning()))
        .map(|w| WarningReport { code: w.code, message: w.message, estimated_error: w.estimated_error })
        .collect()
}

/// The `bmac check --format json` report of a valid design (`bmac.check/1`): what the Python
/// API's `bmac.check` returns.
pub fn json_report(design: &crate::design::Design) -> String {
    let entries: Vec<String> = design.catalog_entries.iter().map(|(s, n)| format!("{s}.{n}")).collect();
    to_json(&CheckReport {
        schema: "bmac.check/1",
        name: &design.name,
        valid: true,
        values: &design.resolved,
        names: &design.names,
        catalog_entries: entries,
        robustness: design.robustness.as_ref().map(RobustnessJson::new),
        target: design.target,
        warnings: warnings(design),
    })
}

/// Run the command.
pub fn execute(cli: &Cli, args: &CheckArgs) -> Result<String, CliError> {
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    Ok(match args.format {
        Format::Json => json_report(&design),
        Format::Text => {
            let warnings = warnings(&design);
            let mut out = format!("{}: valid design `{}`\n\n", args.design.display(), design.name);
            for (key, value, origin) in rows(design.resolved.iter(), &design.names) {
                out.push_str(&format!("{key}  {value}  {origin}\n"));
            }
            if let Some(t) = &design.target {
                out.push('\n');
                out.push_str(&target_text(t));
            }
            if let Some(r) = &design.robustness {
                out.push('\n');
                out.push_str(&robustness_text(r));
            }
            for (i, w) in warnings.iter().enumerate() {
                out.push_str(if i == 0 { "\nwarning: " } else { "warning: " });
                out.push_str(&format!("{}: {}\n", w.code, w.message));
            }
            out
        }
    })
}
