//! `bmac sweep run|check|plan|merge|rank`: design-space sweeps (issue 13).
//!
//! Every subcommand that reads a sweep file checks it whole, against its base design, before
//! anything runs or is written: a bad file exits 2 with its line and column.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};

use super::{load_catalog, Cli, CliError, Format, Outcome};

mod check;
pub mod compare;
pub mod export;
mod merge;
pub mod outputs;
mod plan;
mod rank;
mod ranked;
mod run;
pub mod sidecar;

use check::check;
pub use check::cost_text;
use check::sweep_cost;
use merge::merge;
pub use plan::into_saltelli;
use plan::plan;
use rank::rank;
pub use rank::PLOT_ROWS;
pub(super) use ranked::aligned;
pub use ranked::ranked_text;
use run::{domain_text, run, sampler_text};

pub use crate::sweep::study::Loaded;
pub use sidecar::{
    check_fresh, load_for, record_at_start, record_sweep, recorded, recorded_saltelli, recorded_sweep, sweep_for,
    Recorded,
};

/// Arguments of `bmac sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: SweepCommand,
}

/// The sweep subcommands.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Run every case of a sweep (or of one shard) and write one row per case.
    Run(RunArgs),
    /// Check a sweep file against its base design; print the plan's size and first cases.
    Check(CheckArgs),
    /// Write the plan: every case's index, id and parameter values, as CSV.
    Plan(PlanArgs),
    /// Join shard results: drop repeated cases, recompute the Pareto ranks over the union,
    /// and list the plan's cases that no shard holds (exit 1 when any are missing).
    Merge(MergeArgs),
    /// Rank saved results and print the ranked table.
    Rank(RankArgs),
    /// Write one case of a results file as a complete design file (`bmac run` on it gives
    /// the row's metrics).
    Export(export::ExportArgs),
    /// Rerun two cases of a results file on the same samples and print each robust metric
    /// of both and their paired difference, with 95 % intervals.
    Compare(compare::CompareArgs),
}

/// The format of a results file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RowFormat {
    /// Comma-separated values with a header line.
    Csv,
    /// One JSON object per line.
    Jsonl,
}

/// The format of a ranked table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum TableFormat {
    /// Aligned text.
    #[default]
    Text,
    /// CSV: position, score, then the results columns.
    Csv,
    /// One JSON document.
    Json,
}

/// Arguments of `bmac sweep run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The sweep file.
    pub sweep: PathBuf,
    /// Where to write the results (one row per case).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Format of the results; by default JSON lines for a `.jsonl` file, CSV otherwise.
    #[arg(long, value_enum)]
    pub format: Option<RowFormat>,
    /// Worker threads (default: the machine's cores). Results do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub shard: ShardArgs,
    /// Skip the cases already in --out (or in the partial file a killed run left).
    #[arg(long)]
    pub resume: bool,
    /// Overwrite an existing output (and drop a killed run's partial file).
    #[arg(long)]
    pub force: bool,
    /// Stop full-model runs at actuation (the margin is then the travel up to actuation).
    #[arg(long)]
    pub stop_at_actuation: bool,
    /// Rows of the ranked table to print.
    #[arg(long, default_value_t = 10, value_name = "K")]
    pub top: usize,
    /// No cost estimate and no progress on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// Which shard of the cases to run.
#[derive(Debug, Args)]
pub struct ShardArgs {
    /// Run only shard I of N (0-based): the cases I, I + N, I + 2N, …
    #[arg(long, value_name = "I/N", conflicts_with = "shard_from_env")]
    pub shard: Option<String>,
    /// Take the shard index from this environment variable (e.g. SLURM_ARRAY_TASK_ID, 0-based).
    #[arg(long, value_name = "VAR", requires = "shards")]
    pub shard_from_env: Option<String>,
    /// The number of shards, with --shard-from-env.
    #[arg(long, value_name = "N", requires = "shard_from_env")]
    pub shards: Option<u64>,
}

impl ShardArgs {
    /// Whether a shard was asked for.
    pub fn given(&self) -> bool {
        self.shard.is_some() || self.shard_from_env.is_some()
    }

    /// The shard `(i, n)`; `(0, 1)` when none is asked for.
    pub fn get(&self) -> Result<(u64, u64), CliError> {
        if let Some(s) = &self.shard {
            return parse_shard(s);
        }
        match (&self.shard_from_env, self.shards) {
            (Some(_), Some(0)) => Err(CliError::Usage("--shards must be at least 1, but is 0".into())),
            (Some(var), Some(n)) => {
                let value = std::env::var(var)
                    .map_err(|_| CliError::Usage(format!("--shard-from-env {var}: the variable is not set")))?;
                parse_shard(&format!("{}/{n}", value.trim())).map_err(|_| {
                    CliError::Usage(format!("--shard-from-env {var}: `{value}` is not a shard index in 0..{n}"))
                })
            }
            _ => Ok((0, 1)),
        }
    }
}

/// Arguments of `bmac sweep check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The sweep file.
    pub sweep: PathBuf,
    /// How many of the first cases to print.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub first: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Arguments of `bmac sweep plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep file.
    pub sweep: PathBuf,
    /// Where to write the plan (CSV: case_index, case_id, then each varied key).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `bmac sweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard results (all CSV or all JSON lines); the first copy of a case wins.
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
    /// The sweep file the shards ran (its plan, objectives and constraints); by default the one
    /// recorded beside the first part (`PART.sweep`, written by `bmac sweep run`).
    #[arg(long, value_name = "SWEEP.toml")]
    pub sweep: Option<PathBuf>,
    /// Where to write the merged results.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Overwrite an existing output.
    #[arg(long)]
    pub force: bool,
    /// Rows of the ranked table to print.
    #[arg(long, default_value_t = 10, value_name = "K")]
    pub top: usize,
    /// Output format of the report.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// The selection rules, as flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RuleFlag {
    Lexicographic,
    Weighted,
    Knee,
}

/// Arguments of `bmac sweep rank`.
#[derive(Debug, Args)]
pub struct RankArgs {
    /// A results file of `bmac sweep run` or `merge`.
    pub results: PathBuf,
    /// The sweep file: its objectives, constraints and selection rule; by default the one
    /// recorded beside the results (`RESULTS.sweep`), unless `--objective` is given.
    #[arg(long, value_name = "SWEEP.toml")]
    pub sweep: Option<PathBuf>,
    /// An objective `metric:min` or `metric:max` (repeat for several); replaces the sweep's.
    #[arg(long = "objective", value_name = "METRIC:SENSE")]
    pub objectives: Vec<String>,
    /// The selection rule inside a front (default: the sweep's, else lexicographic).
    #[arg(long, value_enum)]
    pub rule: Option<RuleFlag>,
    /// Weights of the weighted rule, one per objective (comma-separated).
    #[arg(long, value_delimiter = ',', value_name = "W1,W2,...")]
    pub weights: Vec<f64>,
    /// Rows to print (0: every row).
    #[arg(long, default_value_t = 10, value_name = "K")]
    pub top: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Text)]
    pub format: TableFormat,
    /// Write a VTK animation of each of the first K ranked designs, one folder each named by
    /// rank and case id (`DIR/rank-01-CASEID/strip.pvd`); needs the sweep file.
    #[arg(long, num_args = 2, value_names = ["K", "DIR"])]
    pub vtk_top: Vec<String>,
    /// Frames of each --vtk-top animation, evenly spaced over [0, --vtk-until], both ends
    /// included [default: 100]; the actuation time is added when the valve closes.
    #[arg(long, value_name = "N", requires = "vtk_top", conflicts_with = "vtk_every")]
    pub vtk_frames: Option<usize>,
    /// A frame every SECONDS from 0 to --vtk-until, instead of --vtk-frames.
    #[arg(long, value_name = "SECONDS", requires = "vtk_top")]
    pub vtk_every: Option<f64>,
    /// End of each --vtk-top animation, s [default: each design's t_end_s].
    #[arg(long, value_name = "SECONDS", requires = "vtk_top")]
    pub vtk_until: Option<f64>,
    /// Compress the --vtk-top animations' arrays with zlib.
    #[arg(long, requires = "vtk_top")]
    pub vtk_zlib: bool,
    /// Write the design file of each of the first K ranked cases (`DIR/rank-01-CASEID.toml`,
    /// …), as `bmac sweep export` writes one; needs the sweep file.
    #[arg(long, num_args = 2, value_names = ["K", "DIR"])]
    pub export_top: Vec<String>,
    /// Write the Pareto scatter of the first two objectives (SVG and PNG) to this folder.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Overwrite existing animation or plot files.
    #[arg(long)]
    pub force: bool,
}

/// Run the command.
pub fn execute(cli: &Cli, args: &SweepArgs) -> Result<Outcome, CliError> {
    match &args.command {
        SweepCommand::Run(a) => run(cli, a).map(Outcome::from),
        SweepCommand::Check(a) => check(cli, a).map(Outcome::from),
        SweepCommand::Plan(a) => plan(cli, a).map(Outcome::from),
        SweepCommand::Merge(a) => merge(cli, a),
        SweepCommand::Rank(a) => rank(cli, a).map(Outcome::from),
        SweepCommand::Export(a) => export::export(cli, a).map(Outcome::from),
        SweepCommand::Compare(a) => compare::compare(cli, a).map(Outcome::from),
    }
}

/// Read the sweep at `path`, its base design (with the command's catalog), and check one
/// against the other ([`crate::sweep::study::load`]).
pub fn load(cli: &Cli, path: &Path) -> Result<Loaded, CliError> {
    Ok(crate::sweep::study::load(path, load_catalog(cli)?)?)
}

fn parse_shard(text: &str) -> Result<(u64, u64), CliError> {
    let bad = || CliError::Usage(format!("--shard takes I/N with 0 <= I < N (e.g. 0/4), but is `{text}`"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (u64, u64) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(CliError::Usage(format!(
            "--shard {text}: the shard index counts from 0 and must be below the number of shards {n}"
        )));
    }
    Ok((i, n))
}

/// `--threads`: at least 1; by default the machine's cores.
pub fn threads(given: Option<usize>) -> Result<usize, CliError> {
    match given {
        Some(0) => Err(CliError::Usage("--threads must be at least 1, but is 0".into())),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)),
    }
}
