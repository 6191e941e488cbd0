//! `bmac sensitivity SWEEP.toml`: Sobol first-order and total indices of the actuation time,
//! the maximum travel and `p_closes` with respect to the sweep's `range` parameters, over the
//! `N (k + 2)` runs of its Saltelli sweep. The runs go through the sweep machinery: in memory,
//! or with `--runs FILE` (or `--out DIR`) into a results file that shards (`--shard I/N`),
//! resumes (`--resume`) and merges (`bmac sweep merge`) like any sweep's; `--from FILE` reads
//! merged runs back.

use std::path::{Path, PathBuf};

use clap::Args;

use super::progress::Progress;
use super::sweep::{
    into_saltelli, load, record_at_start, record_sweep, recorded, threads, Loaded, Recorded, ShardArgs,
};
use super::{to_json, Cli, CliError, Format, Outcome};
use crate::design::apply::KeyedDesign;
use crate::files::atomic::check_writable;
use crate::files::write_atomic;
use crate::output::sensitivity::{self as table, ShardJson};
use crate::sim::RunOptions;
use crate::sweep::engine::Engine;
use crate::sweep::results::FileFormat;
use crate::sweep::run::{partial_path, run_sweep, thread_pool, RunSettings};
use crate::sweep::sensitivity::{from_results, run_with_progress, Sensitivity, SensitivityError, DEFAULT_ROWS};

/// Arguments of `bmac sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// The sweep file; its `[[vary]]` entries with `range` are the parameters.
    pub sweep: PathBuf,
    /// Rows N of the Saltelli design (N (k + 2) runs; 2 to 65536 rows, 1 to 128 ranges);
    /// default 1024, or the N that the runs file of --from or --resume was written with. The
    /// sweep file's own `samples` is for `bmac sweep run`, not for this.
    #[arg(long, value_name = "N")]
    pub samples: Option<u64>,
    /// Write `sensitivity.csv` and `sensitivity.json` into this folder, and the runs into
    /// `DIR/runs.csv` (unless --runs names another file).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write every run's row to this results file (as `bmac sweep run` writes them: JSON lines
    /// for a `.jsonl` name, CSV otherwise), so that a killed run resumes and shards merge.
    #[arg(long, value_name = "FILE", conflicts_with = "from")]
    pub runs: Option<PathBuf>,
    #[command(flatten)]
    pub shard: ShardArgs,
    /// Skip the runs already in the runs file (or in the partial file a killed run left).
    #[arg(long, conflicts_with = "from")]
    pub resume: bool,
    /// Compute the indices from this results file (the merged runs of every shard) without
    /// running anything.
    #[arg(long, value_name = "FILE")]
    pub from: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Worker threads (default: every core); the indices are the same for any number.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// Overwrite existing output files (and a runs file).
    #[arg(long)]
    pub force: bool,
    /// No cost estimate and no progress on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// Refuse flags that do not go together (`has_runs`: a runs file is named or implied by --out).
fn check_flags(args: &SensitivityArgs, has_runs: bool) -> Result<(), CliError> {
    if args.from.is_some() && args.shard.given() {
        return Err(CliError::Usage("--from reads finished runs; it takes no --shard".into()));
    }
    if !has_runs && (args.shard.given() || args.resume) {
        return Err(CliError::Usage("--shard and --resume need a runs file: pass --runs FILE or --out DIR".into()));
    }
    Ok(())
}

/// Run the command.
pub fn execute(cli: &Cli, args: &SensitivityArgs) -> Result<Outcome, CliError> {
    let threads = threads(args.threads)?;
    let shard = args.shard.get()?;
    let runs = args.runs.clone().or_else(|| args.out.as_ref().map(|d| d.join("runs.csv")));
    check_flags(args, runs.is_some())?;
    let rows = rows(args, runs.as_deref())?;
    let (loaded, notes) = into_saltelli(load(cli, &args.sweep)?, rows)?;
    let files = args.out.as_ref().map(|d| (d.join("sensitivity.csv"), d.join("sensitivity.json")));
    if let (Some(dir), Some((c, j))) = (&args.out, &files) {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
        if let Some(r) = runs.as_deref().filter(|r| same_path(r, c) || same_path(r, j)) {
            return Err(CliError::Usage(format!(
                "--runs {} is one of the outputs of --out {}: name another runs file",
                r.display(),
                dir.display()
            )));
        }
        if shard.1 == 1 {
            check_writable(c, args.force)?;
            check_writable(j, args.force)?;
        }
    }
    let pool = thread_pool(threads).map_err(CliError::from)?;
    let keyed = KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let started = std::time::Instant::now();
    let result = match (&args.from, &runs) {
        (Some(from), _) => {
            super::sweep::check_fresh(from, &loaded, "rerun the sensitivity runs with this sweep file")?;
            pool.install(|| from_results(&keyed, &loaded.sweep, from)).map_err(CliError::from)?
        }
        (None, Some(file)) => {
            let shard_text = run_into(args, &loaded, file, (threads, shard, rows))?;
            if shard.1 > 1 {
                return Ok(Outcome::from(shard_text));
            }
            pool.install(|| from_results(&keyed, &loaded.sweep, file)).map_err(CliError::from)?
        }
        (None, None) => {
            let bar = Progress::new("runs", args.quiet);
            bar.set_total(loaded.plan.len());
            let done = pool.install(|| run_with_progress(&keyed, &loaded.sweep, &|n| bar.inc(n)));
            bar.finish();
            done.map_err(cli_error)?
        }
    };
    let result = Sensitivity { warnings: notes.into_iter().chain(result.warnings).collect(), ..result };
    let wall = started.elapsed().as_secs_f64();
    let doc = table::json(&result, wall);
    if let Some((c, j)) = &files {
        write_atomic(c, &table::csv(&result), args.force)?;
        write_atomic(j, to_json(&doc).as_bytes(), args.force)?;
    }
    Ok(Outcome::from(match args.format {
        Format::Text => table::text(&result, wall),
        Format::Json => to_json(&doc),
    }))
}

/// A design that cannot be planned is misuse (exit 2); a failed run fails the command.
fn cli_error(e: SensitivityError) -> CliError {
    match e {
        SensitivityError::Design(e) => CliError::Usage(e.to_string()),
        e => CliError::Failed(e.to_string()),
    }
}

/// The rows `N`: `--samples`, else the N recorded beside the runs file that `--from` or
/// `--resume` reads (an N that differs from the recorded one is an error, and so is a file
/// that records none), else 1024.
fn rows(args: &SensitivityArgs, runs: Option<&Path>) -> Result<u64, CliError> {
    let resumed = runs.filter(|r| args.resume && (r.exists() || partial_path(r).exists()));
    let Some(file) = args.from.as_deref().or(resumed) else {
        return Ok(args.samples.unwrap_or(DEFAULT_ROWS));
    };
    let shown = if file.exists() || args.from.is_some() { file.to_path_buf() } else { partial_path(file) };
    match (recorded(file), args.samples) {
        (Recorded::Saltelli(_, r), Some(n)) if n != r => Err(CliError::Usage(format!(
            "{} holds the runs of --samples {r} (recorded beside it in {}.sweep), not {n}: pass --samples {r}",
            shown.display(),
            file.display()
        ))),
        (Recorded::Saltelli(_, r), _) => Ok(r),
        (Recorded::Sweep(_), _) => Err(CliError::Usage(format!(
            "{} holds the rows of `bmac sweep run`, not the runs of `bmac sensitivity` (its {}.sweep records no `saltelli N`)",
            shown.display(),
            file.display()
        ))),
        (Recorded::Nothing, Some(n)) => Ok(n),
        (Recorded::Nothing, None) => Err(CliError::Usage(format!(
            "{} has no {}.sweep beside it to say how many rows N its design has: pass --samples N",
            shown.display(),
            file.display()
        ))),
    }
}

/// Whether `a` and `b` name the same file (both made absolute; neither need exist).
fn same_path(a: &Path, b: &Path) -> bool {
    match (std::path::absolute(a), std::path::absolute(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Run (shard `shard` of) the Saltelli sweep into the results file `file` with the sweep
/// pipeline, and record its sidecar. What a shard prints: the file and how to finish.
fn run_into(
    args: &SensitivityArgs,
    loaded: &Loaded,
    file: &Path,
    (threads, shard, rows): (usize, (u64, u64), u64),
) -> Result<String, CliError> {
    let keyed = KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let format = FileFormat::from_path(file);
    let engine = Engine::new(&loaded.sweep, &loaded.plan, keyed, &loaded.base_hash, RunOptions::default(), format);
    let bar = Progress::new("runs", args.quiet);
    let progress = |n: u64| bar.inc(n);
    let start = |n: u64| bar.set_total(n);
    let settings = RunSettings {
        out: file.to_path_buf(),
        threads,
        shard,
        resume: args.resume,
        force: args.force,
        top: 0,
        rule: loaded.sweep.select.clone(),
        constraints: loaded.sweep.constraints.clone(),
        progress: &progress,
        start: &start,
        cancel: None,
    };
    record_at_start(file, loaded, Some(rows), (args.resume, args.force))?;
    let summary = run_sweep(&engine, &settings).map_err(CliError::from)?;
    record_sweep(file, loaded, Some(rows))?;
    bar.finish();
    let finish = format!(
        "when every shard has run: bmac sweep merge PART... --out RUNS.csv, then bmac sensitivity {} --samples {} --from RUNS.csv",
        args.sweep.display(),
        rows
    );
    Ok(match args.format {
        Format::Json => to_json(&ShardJson {
            next: finish,
            plan_runs: summary.plan_cases,
            resumed: summary.resumed,
            rows: summary.rows,
            runs_file: file.display().to_string(),
            schema: "bmac.sensitivity-shard/1",
            shard: [shard.0, shard.1],
            shard_runs: summary.shard_cases,
        }),
        Format::Text => format!(
            "{}: shard {}/{} of the sensitivity design ({} runs): ran {}{}; wrote {} ({} rows)\n{finish}\n",
            args.sweep.display(),
            shard.0,
            shard.1,
            summary.plan_cases,
            summary.counts.cases,
            if summary.resumed > 0 { format!(", {} already done (--resume)", summary.resumed) } else { String::new() },
            file.display(),
            summary.rows
        ),
    })
}
