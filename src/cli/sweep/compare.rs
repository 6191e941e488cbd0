//! `bmac sweep compare RESULTS CASE_A CASE_B`: rerun two cases of a sweep on the same samples
//! and print each robust metric of both, and their difference, with 95 % intervals.

use std::path::PathBuf;

use clap::Args;

use super::export::find_case;
use super::{check_fresh, load_for, sweep_for};
use crate::cli::{to_json, Cli, CliError, Format};
use crate::design::apply::KeyedDesign;
use crate::sweep::compare::{compare as compare_cases, Comparison, Estimate};

/// `bmac sweep compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The results file both cases are rows of.
    pub results: PathBuf,
    /// The first case's id (16 hex digits, the first column).
    pub case_a: String,
    /// The second case's id.
    pub case_b: String,
    /// The sweep file that wrote the results (by default, the one its `.sweep` sidecar names).
    #[arg(long, value_name = "SWEEP.toml")]
    pub sweep: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

const STALE_COMPARE: &str =
    "the cases would not be rerun as their rows were: rerun the sweep, or compare from the sweep file and base design that wrote the rows";

pub fn compare(cli: &Cli, args: &CompareArgs) -> Result<String, CliError> {
    let sweep_path = sweep_for(&args.sweep, &args.results)?;
    let (loaded, _) = load_for(cli, &sweep_path, &args.results)?;
    check_fresh(&args.results, &loaded, STALE_COMPARE)?;
    let r = loaded.sweep.robustness.as_ref().ok_or_else(|| {
        CliError::Usage(format!("{} has no [robustness]: there are no samples to compare on", sweep_path.display()))
    })?;
    let ka = find_case(&loaded, &args.results, &args.case_a)?;
    let kb = find_case(&loaded, &args.results, &args.case_b)?;
    let keyed = KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let target = loaded.sweep.target.or(loaded.design.target);
    let c = compare_cases(&keyed, &loaded.plan, ((ka, &args.case_a), (kb, &args.case_b)), r, target)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    Ok(match args.format {
        Format::Json => to_json(&serde_json::json!({
            "schema": "bmac.sweep-compare/1",
            "results": args.results.display().to_string(),
            "case_a": args.case_a,
            "case_b": args.case_b,
            "comparison": c,
        })),
        Format::Text => text(args, &c),
    })
}

fn text(args: &CompareArgs, c: &Comparison) -> String {
    let v = |e: &Estimate| {
        let x = |x: Option<f64>| x.map(|v| format!("{v:.4}")).unwrap_or_else(|| "?".into());
        format!("{} [{}, {}]", x(e.value), x(e.ci95_lo), x(e.ci95_hi))
    };
    let mut rows = vec![vec![
        "metric".to_string(),
        format!("A {}", args.case_a),
        format!("B {}", args.case_b),
        "A - B (paired)".to_string(),
    ]];
    for m in &c.metrics {
        rows.push(vec![m.metric.to_string(), v(&m.a), v(&m.b), v(&m.difference)]);
    }
    format!(
        "{} and {} on the same {} samples ({} streams, {} replicates); each with its 95 % interval:\n{}\n\
         The difference's interval comes from the replicates' paired differences: on common paper it is the designs' alone, \
         tighter than the two intervals beside it.\n",
        args.case_a,
        args.case_b,
        c.samples,
        c.streams,
        c.replicates,
        super::aligned(&rows)
    )
}
