//! Command-line interface: clap definitions and one module per subcommand.

pub mod check;
pub mod fit;
pub mod init;
pub mod materials;
pub mod progress;
pub mod reproduce;
pub mod run;
pub mod sensitivity;
pub mod size;
pub mod sweep;

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

use crate::design::{Catalog, DesignError};
use crate::files::atomic::WriteError;
use crate::output::plot::PlotError;
use crate::output::vtk::VtkError;
use crate::sweep::run::PipelineError;

/// bmac: design paper-microfluidic B-MaC valves.
#[derive(Debug, Parser)]
#[command(name = "bmac", version, about, long_about = None)]
pub struct Cli {
    /// Extra catalog file (same format as the built-in one); its entries are added.
    #[arg(long, global = true, value_name = "FILE")]
    pub catalog: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Command,
}

/// Output format of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Format {
    /// Readable text.
    #[default]
    Text,
    /// One JSON document.
    Json,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a valve design: actuation time, tip travel, wetting time.
    Run(run::RunArgs),
    /// Validate a design and print it resolved, with where each value came from.
    Check(check::CheckArgs),
    /// Write a commented starter design file.
    Init(init::InitArgs),
    /// List the materials catalog.
    Materials(materials::MaterialsArgs),
    /// Calibrate a paper from measurements: a wetting front or a deflection curve.
    Fit(fit::FitArgs),
    /// Rerun the seed paper's results (Table 3, Fig. 7, Figs. 10-13, Table 1) beside its numbers.
    Reproduce(reproduce::ReproduceArgs),
    /// Design-space sweeps: run, check, plan, merge and rank.
    Sweep(sweep::SweepArgs),
    /// Find the value of one numeric key that makes the valve close at a target time.
    Size(size::SizeArgs),
    /// Sobol sensitivity indices of the actuation time, travel and p_closes to a sweep's ranges.
    Sensitivity(sensitivity::SensitivityArgs),
}

/// A failed command. [`CliError::exit_code`] is the one place that maps failures to exit
/// codes: 2 for bad input or usage (nothing was run), 1 for a run that failed or an output that
/// could not be written.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum CliError {
    /// Bad design or catalog input (exit 2).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Design(#[from] DesignError),
    /// Bad usage (exit 2).
    #[error("{0}")]
    Usage(String),
    /// The run would exceed its work or output budget (exit 2): refused before solving.
    #[error("{0}")]
    Budget(#[from] crate::sim::BudgetExceeded),
    /// An output file could not be written (exit 2 if it exists and --force is absent, else 1).
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The run finished with a failed solver status (exit 1).
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// Process exit code: 2 for bad input or usage, 1 for a run that failed.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Design(_) | CliError::Usage(_) | CliError::Budget(_) | CliError::Write(WriteError::Exists(_)) => {
                2
            }
            CliError::Write(_) | CliError::Failed(_) => 1,
        }
    }
}

/// A plot that could not be written: a refused overwrite or an I/O error is a
/// [`CliError::Write`] (exit 2 or 1, as for any output file), anything else a failed run.
impl From<PlotError> for CliError {
    fn from(e: PlotError) -> Self {
        match e {
            PlotError::Write(w) => CliError::Write(w),
            other => CliError::Failed(format!("cannot write the plots: {other}")),
        }
    }
}

/// A VTK animation that could not be written: a refused overwrite or an I/O error is a
/// [`CliError::Write`], anything else a failed run.
impl From<VtkError> for CliError {
    fn from(e: VtkError) -> Self {
        match e {
            VtkError::Write(w) => CliError::Write(w),
            other => CliError::Failed(format!("cannot write the VTK animation: {other}")),
        }
    }
}

/// A sweep pipeline that stopped: unreadable or mismatched inputs are usage errors (exit 2),
/// an output that could not be written a [`CliError::Write`].
impl From<PipelineError> for CliError {
    fn from(e: PipelineError) -> Self {
        match e {
            PipelineError::Read(e) => CliError::Usage(e.to_string()),
            PipelineError::Usage(m) => CliError::Usage(m),
            PipelineError::Write(w) => CliError::Write(w),
            PipelineError::Cancelled => CliError::Failed(e.to_string()),
        }
    }
}

/// A sweep that cannot be loaded: a bad file is a design error, a plan that cannot be made a
/// usage error (exit 2 both).
impl From<crate::sweep::study::StudyError> for CliError {
    fn from(e: crate::sweep::study::StudyError) -> Self {
        match e {
            crate::sweep::study::StudyError::Design(d) => CliError::Design(d),
            e @ (crate::sweep::study::StudyError::Plan(_) | crate::sweep::study::StudyError::Saltelli { .. }) => {
                CliError::Usage(e.to_string())
            }
        }
    }
}

/// `bmac reproduce` that could not make its report: the compiled-in seed design's error is a
/// design error, a refused run a budget error, a failed run or fit a failed run (exit 1).
impl From<crate::reproduce::ReproduceError> for CliError {
    fn from(e: crate::reproduce::ReproduceError) -> Self {
        use crate::reproduce::ReproduceError;
        match e {
            ReproduceError::Design(e) => CliError::Design(e),
            ReproduceError::Budget(e) => CliError::Budget(e),
            other @ (ReproduceError::Run(_) | ReproduceError::Fit(_)) => CliError::Failed(other.to_string()),
        }
    }
}

/// What a command prints: its standard output, and the failure that ends it, if any (a failed
/// run still prints its report).
pub struct Outcome {
    /// Text for stdout.
    pub stdout: String,
    /// The failure, if the command failed after producing output.
    pub error: Option<CliError>,
}

impl From<String> for Outcome {
    fn from(stdout: String) -> Outcome {
        Outcome { stdout, error: None }
    }
}

/// The catalog the command uses: built-in, plus `--catalog FILE`.
pub fn load_catalog(cli: &Cli) -> Result<Catalog, CliError> {
    Ok(match &cli.catalog {
        Some(path) => Catalog::with_user_file(path)?,
        None => Catalog::builtin(),
    })
}

/// Run the parsed command line.
pub fn execute(cli: &Cli) -> Result<Outcome, CliError> {
    match &cli.command {
        Command::Run(args) => run::execute(cli, args),
        Command::Check(args) => check::execute(cli, args).map(Outcome::from),
        Command::Init(args) => init::execute(args).map(Outcome::from),
        Command::Materials(args) => materials::execute(cli, args).map(Outcome::from),
        Command::Fit(args) => fit::execute(cli, args),
        Command::Reproduce(args) => reproduce::execute(args),
        Command::Sweep(args) => sweep::execute(cli, args),
        Command::Size(args) => size::execute(cli, args),
        Command::Sensitivity(args) => sensitivity::execute(cli, args),
    }
}

/// JSON text of a serializable value, pretty-printed with a final newline.
pub fn to_json<T: serde::Serialize>(value: &T) -> String {
    // Serializing plain data structs cannot fail; a failure would be a bug in a Serialize impl.
    let mut s = serde_json::to_string_pretty(value).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn exists() -> WriteError {
        WriteError::Exists(PathBuf::from("out/fig7.png"))
    }

    fn io() -> WriteError {
        WriteError::Io { path: PathBuf::from("out/fig7.png"), source: std::io::ErrorKind::PermissionDenied.into() }
    }

    /// One error, one exit code: a refused overwrite is 2 and an I/O error 1 whichever writer
    /// (a plain file, a plot, a VTK animation, a sweep pipeline) reports it.
    #[test]
    fn write_errors_give_one_exit_code_whichever_writer_reports_them() {
        let codes = |w: fn() -> WriteError| {
            [
                CliError::from(w()).exit_code(),
                CliError::from(PlotError::Write(w())).exit_code(),
                CliError::from(VtkError::Write(w())).exit_code(),
                CliError::from(PipelineError::Write(w())).exit_code(),
            ]
        };
        assert_eq!(codes(exists), [2; 4]);
        assert_eq!(codes(io), [1; 4]);
    }

    #[test]
    fn other_plot_vtk_and_pipeline_errors_keep_their_exit_codes() {
        assert_eq!(CliError::from(PlotError::NoData("t".into())).exit_code(), 1);
        assert_eq!(CliError::from(PlotError::Font).exit_code(), 1);
        assert_eq!(CliError::from(VtkError::NoFrames).exit_code(), 1);
        assert_eq!(CliError::from(VtkError::Encode("e".into())).exit_code(), 1);
        assert_eq!(CliError::from(PipelineError::Usage("u".into())).exit_code(), 2);
        let run = crate::reproduce::ReproduceError::Run("hsmac-stalled");
        assert_eq!(CliError::from(run).exit_code(), 1);
    }
}
