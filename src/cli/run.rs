//! `bmac run DESIGN.toml`: plan the run (model choice and budgets), check the outputs can be
//! written, run it once recording what was asked for, write the outputs, print the report.

use std::path::PathBuf;

use clap::Args;

use super::{load_catalog, to_json, Cli, CliError, Format, Outcome};
use crate::materials::section::seed_groups;
use crate::output::atomic::check_writable;
use crate::output::{csv, json::RunReport, table::run_summary, write_atomic};
use crate::sim::{self, Request, RunOptions};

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
    /// maximum travel is then the largest up to actuation, and the series ends there.
    #[arg(long)]
    pub stop_at_actuation: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

fn options(args: &RunArgs, t_end: f64) -> Result<RunOptions, CliError> {
    if args.series_samples == 0 {
        return Err(CliError::Usage("--series-samples must be at least 1, but is 0".into()));
    }
    if let Some(bad) = args.field_times.iter().find(|t| !(t.is_finite() && **t >= 0.0 && **t <= t_end)) {
        return Err(CliError::Usage(format!("--field-times must lie in [0, t_end_s = {t_end}], but one is {bad}")));
    }
    let series_times = if args.series.is_some() { Request::series(t_end, args.series_samples) } else { Vec::new() };
    Ok(RunOptions {
        stop_at_actuation: args.stop_at_actuation,
        request: Request { series_times, field_times: args.field_times.clone(), ..Request::default() },
    })
}

/// Run the command.
pub fn execute(cli: &Cli, args: &RunArgs) -> Result<Outcome, CliError> {
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    let options = options(args, design.spec.t_end)?;
    let plan = sim::plan(&design.spec, &options)?;
    for path in args.series.iter().chain(args.fields.iter()) {
        check_writable(path, args.force)?;
    }
    let (result, recording) = plan.run(&options);
    let hash = design.inputs.hash();
    let groups = seed_groups(&design.spec.laminate, design.spec.strip_length);
    let report = RunReport::new(&design.name, &hash, &design.spec, &result, &groups);
    let from = csv::Provenance { design_hash: &hash };
    if let Some(path) = &args.series {
        let bytes = csv::series_csv(&recording.series, from)
            .map_err(|e| CliError::Failed(format!("cannot format the series: {e}")))?;
        write_atomic(path, &bytes, args.force)?;
    }
    if let Some(path) = &args.fields {
        let bytes = csv::fields_csv(&recording.fields, from)
            .map_err(|e| CliError::Failed(format!("cannot format the fields: {e}")))?;
        write_atomic(path, &bytes, args.force)?;
    }
    let stdout = match args.format {
        Format::Text => run_summary(&report),
        Format::Json => to_json(&report),
    };
    let error = (!result.status.is_ok()).then(|| {
        CliError::Failed(format!(
            "the run failed: {}",
            result.status.detail().unwrap_or_else(|| result.status.name().into())
        ))
    });
    Ok(Outcome { stdout, error })
}
