//! `bmac run DESIGN.toml`.

use std::path::PathBuf;

use clap::Args;

use super::{load_catalog, to_json, Cli, CliError, Format};
use crate::output::{csv::series_csv, json::RunReport, table::run_summary, write_atomic};

/// Arguments of `bmac run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The design file.
    pub design: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Write the time series (time, front, wetted length, tip and front-point travel) to a CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub series: Option<PathBuf>,
    /// Number of intervals of the time series.
    #[arg(long, default_value_t = 400, value_name = "N")]
    pub series_samples: usize,
    /// Write pressure, saturation and Darcy velocity per cell at `--field-times` to a CSV file.
    #[arg(long, value_name = "FILE.csv", requires = "field_times")]
    pub fields: Option<PathBuf>,
    /// Times of the fields, s, comma-separated (e.g. 8,24,32,48).
    #[arg(long, value_name = "T1,T2,...", value_delimiter = ',')]
    pub field_times: Vec<f64>,
    /// Stop the full model at actuation (for sweeps that need only the actuation time); the
    /// maximum travel is then the largest up to actuation. Ignored with --series or --fields.
    #[arg(long)]
    pub stop_at_actuation: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Run the command.
pub fn execute(cli: &Cli, args: &RunArgs) -> Result<String, CliError> {
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    if args.series_samples == 0 {
        return Err(CliError::Usage("--series-samples must be at least 1, but is 0".into()));
    }
    for path in args.series.iter().chain(args.fields.iter()) {
        if path.exists() && !args.force {
            return Err(crate::output::atomic::WriteError::Exists(path.clone()).into());
        }
    }
    if let Some(bad) = args.field_times.iter().find(|t| !(t.is_finite() && **t >= 0.0 && **t <= design.spec.t_end)) {
        return Err(CliError::Usage(format!(
            "--field-times must lie in [0, t_end_s = {}], but one is {bad}",
            design.spec.t_end
        )));
    }
    let options = crate::sim::RunOptions {
        stop_at_actuation: args.stop_at_actuation && args.series.is_none() && args.fields.is_none(),
    };
    let result = crate::sim::run_with(&design.spec, options).map_err(|e| CliError::Usage(e.to_string()))?;
    let report = RunReport::new(&design.name, &design.spec, &result);
    if let Some(path) = &args.series {
        let rows = crate::sim::series(&design.spec, args.series_samples)
            .map_err(|s| CliError::Failed(crate::output::json::status_detail(&s).unwrap_or_default()))?;
        let bytes = series_csv(&rows).map_err(|e| CliError::Failed(format!("cannot format the series: {e}")))?;
        write_atomic(path, &bytes, args.force)?;
    }
    if let Some(path) = &args.fields {
        let snaps = crate::sim::fields(&design.spec, &args.field_times)
            .map_err(|s| CliError::Failed(crate::output::json::status_detail(&s).unwrap_or_default()))?;
        let bytes = crate::output::csv::fields_csv(&snaps)
            .map_err(|e| CliError::Failed(format!("cannot format the fields: {e}")))?;
        write_atomic(path, &bytes, args.force)?;
    }
    let text = match args.format {
        Format::Text => run_summary(&report),
        Format::Json => to_json(&report),
    };
    if !result.status.is_ok() {
        // Print the report, then fail: the numbers above are not trustworthy.
        print!("{text}");
        return Err(CliError::Failed(format!(
            "the run failed: {}",
            report.status_detail.clone().unwrap_or_else(|| report.status.to_string())
        )));
    }
    Ok(text)
}
