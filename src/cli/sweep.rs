//! `bmac sweep run|check|plan|merge|rank`: design-space sweeps (issue 13).
//!
//! Every subcommand that reads a sweep file checks it whole, against its base design, before
//! anything runs or is written: a bad file exits 2 with its line and column.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};
use serde_json::Value;

use super::progress::{approx_seconds, grouped, Progress};
use super::{load_catalog, to_json, Cli, CliError, Format, Outcome};
use crate::files::atomic::check_writable;
use crate::files::write_atomic;
use crate::output::sweep_reports::{
    CaseJson, CheckReport, CostReport, MergeReport, MissingCase, ParamReport, RankReport,
};
use crate::sim::RunOptions;
use crate::sweep::cost::{self, SweepCost};
use crate::sweep::engine::Engine;
use crate::sweep::results::{push_csv_text, FileFormat};
use crate::sweep::run::{self, cpu_time, peak_memory, MergeSettings, PipelineError, Ranked, RunSettings};
use crate::sweep::size::g;
use crate::sweep::{self, Constraint, Domain, Metric, Objective, Plan, SelectRule, Sweep};

pub use super::sweep_sidecar::{
    check_fresh, load_for, record_at_start, record_sweep, recorded, recorded_saltelli, recorded_sweep, sweep_for,
    Recorded,
};
pub use crate::sweep::study::Loaded;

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
    Export(super::sweep_export::ExportArgs),
    /// Rerun two cases of a results file on the same samples and print each robust metric
    /// of both and their paired difference, with 95 % intervals.
    Compare(super::sweep_compare::CompareArgs),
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
        SweepCommand::Export(a) => super::sweep_export::export(cli, a).map(Outcome::from),
        SweepCommand::Compare(a) => super::sweep_compare::compare(cli, a).map(Outcome::from),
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

fn run(cli: &Cli, args: &RunArgs) -> Result<String, CliError> {
    let shard = args.shard.get()?;
    let threads = threads(args.threads)?;
    let loaded = load(cli, &args.sweep)?;
    let format = match args.format {
        Some(RowFormat::Csv) => FileFormat::Csv,
        Some(RowFormat::Jsonl) => FileFormat::Jsonl,
        None => FileFormat::from_path(&args.out),
    };
    let keyed = crate::design::apply::KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let options = RunOptions { stop_at_actuation: args.stop_at_actuation, ..RunOptions::default() };
    if !args.quiet {
        let cost = sweep_cost(&loaded, &options, shard, cost::RUN_CASES);
        eprintln!(
            "estimated cost: {}; {} on {threads} thread(s)",
            cost_text(&cost),
            approx_seconds(cost.seconds / threads as f64)
        );
    }
    let engine = Engine::new(&loaded.sweep, &loaded.plan, keyed, &loaded.base_hash, options, format);
    let bar = Progress::new("cases", args.quiet);
    let progress = |n: u64| bar.inc(n);
    let start = |n: u64| bar.set_total(n);
    let settings = RunSettings {
        out: args.out.clone(),
        threads,
        shard,
        resume: args.resume,
        force: args.force,
        top: args.top,
        rule: loaded.sweep.select.clone(),
        constraints: loaded.sweep.constraints.clone(),
        progress: &progress,
        start: &start,
        cancel: None,
    };
    record_at_start(&args.out, &loaded, None, (args.resume, args.force))?;
    let summary = run::run_sweep(&engine, &settings).map_err(CliError::from)?;
    record_sweep(&args.out, &loaded, None)?;
    bar.finish();
    Ok(run_text(args, &loaded, &summary, (threads, format, shard)))
}

/// What `bmac sweep run` prints: the plan, the run, the file, the phases, the statuses and the
/// ranked table.
fn run_text(
    args: &RunArgs,
    loaded: &Loaded,
    summary: &run::RunSummary,
    (threads, format, shard): (usize, FileFormat, (u64, u64)),
) -> String {
    let c = &summary.counts;
    let mut out = String::new();
    let shard_text = if shard.1 > 1 {
        format!(", shard {}/{}: {} cases", shard.0, shard.1, summary.shard_cases)
    } else {
        String::new()
    };
    out.push_str(&format!(
        "{}: {} cases ({}{shard_text}); ran {}{} on {threads} thread(s) in {:.3} s ({:.0} cases/s)\n",
        args.sweep.display(),
        summary.plan_cases,
        sampler_text(&loaded.sweep, &loaded.plan),
        c.cases,
        if summary.resumed > 0 { format!(", {} already done (--resume)", summary.resumed) } else { String::new() },
        summary.wall_time,
        c.cases as f64 / summary.wall_time.max(1e-9),
    ));
    out.push_str(&format!(
        "wrote {} ({} rows, {}){}{}\n",
        args.out.display(),
        summary.rows,
        format.name(),
        peak_memory().map(|b| format!("; peak memory {:.1} MB", b as f64 / 1e6)).unwrap_or_default(),
        cpu_time().map(|s| format!("; cpu {s:.2} s")).unwrap_or_default()
    ));
    let phases: Vec<String> = summary.phases.iter().map(|(name, s)| format!("{name} {s:.3} s")).collect();
    out.push_str(&format!("time: {}\n", phases.join(", ")));
    let mut statuses = vec![format!("{} ok", c.ok)];
    for (n, name) in [
        (c.not_converged, "not-converged"),
        (c.unstable, "unstable"),
        (c.over_budget, "over-budget"),
        (c.invalid, "invalid"),
    ] {
        if n > 0 {
            statuses.push(format!("{n} {name}"));
        }
    }
    out.push_str(&format!(
        "cases run: {}; {} close the gap; {} feasible of {} rows\n\n",
        statuses.join(", "),
        c.closes,
        summary.ranked.feasible,
        summary.rows
    ));
    out.push_str(&ranked_text(
        &summary.ranked,
        &loaded.sweep.objectives,
        &loaded.sweep.constraints,
        &loaded.sweep.select,
    ));
    out
}

fn sampler_text(sweep: &Sweep, plan: &Plan) -> String {
    match sweep.sampler {
        crate::sweep::Sampler::Grid => {
            let counts: Vec<String> =
                plan.params().iter().map(|p| p.domain.grid_len().unwrap_or(0).to_string()).collect();
            format!("grid {}", counts.join(" x "))
        }
        s => format!("{} with seed {}", s.name(), sweep.seed),
    }
}

fn domain_text(d: &Domain) -> String {
    match d {
        Domain::Values(v) => {
            let shown: Vec<String> = v.iter().take(8).map(|x| x.to_string()).collect();
            format!("values [{}{}] ({})", shown.join(", "), if v.len() > 8 { ", ..." } else { "" }, v.len())
        }
        Domain::Linspace { start, stop, count } => format!("linspace {} to {}, {count} values", g(*start), g(*stop)),
        Domain::Logspace { start, stop, count } => format!("logspace {} to {}, {count} values", g(*start), g(*stop)),
        Domain::Range { lo, hi, scale } => {
            format!("range [{}, {}]{}", g(*lo), g(*hi), if *scale == sweep::Scale::Log { " log-uniform" } else { "" })
        }
    }
}

/// The first cases of a plan: index, id and the parameter values as text.
type FirstCases = Vec<(u64, String, Vec<String>)>;

/// The estimated cost of the cases `(i, n)` of `loaded`'s plan, planning at most `limit`.
fn sweep_cost(loaded: &Loaded, options: &RunOptions, (i, n): (u64, u64), limit: u64) -> SweepCost {
    let keyed = crate::design::apply::KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let samples = loaded.sweep.robustness.as_ref().map_or(0, |r| r.samples);
    cost::estimate(&keyed, &loaded.plan, options, samples, (i, n, limit))
}

/// The cost line: `200 cases: 60 full/fdm-dynamic (≈ 28 min 47 s), 140 reduced/arc-exact
/// (< 1 ms); ≈ 28 min 47 s in all on one core`, with what was sampled and how many runs a case makes.
pub fn cost_text(c: &SweepCost) -> String {
    let count = |x: f64| grouped(x.round() as u64);
    let mut parts: Vec<String> = c
        .models
        .iter()
        .map(|m| format!("{} {}/{} ({})", count(m.cases), m.fidelity, m.beam_model, approx_seconds(m.seconds)))
        .collect();
    if c.over_budget > 0.0 {
        parts.push(format!("{} over their work budget (refused)", count(c.over_budget)));
    }
    if c.invalid > 0.0 {
        parts.push(format!("{} invalid", count(c.invalid)));
    }
    let mut out =
        format!("{} cases: {}; {} in all on one core", grouped(c.cases), parts.join(", "), approx_seconds(c.seconds));
    if c.runs_per_case > 1 {
        out.push_str(&format!(" (each case runs 1 + {} robustness samples)", c.runs_per_case - 1));
    }
    if c.sampled() {
        out.push_str(&format!(
            " (estimated from a sample of {} of the {} cases)",
            grouped(c.planned),
            grouped(c.cases)
        ));
    }
    out
}

fn check(cli: &Cli, args: &CheckArgs) -> Result<String, CliError> {
    let loaded = load(cli, &args.sweep)?;
    let cost = sweep_cost(&loaded, &RunOptions::default(), (0, 1), cost::CHECK_CASES);
    let ids = loaded.ids();
    let n = args.first.min(loaded.plan.len());
    let cases: FirstCases = (0..n)
        .map(|k| {
            let c = loaded.plan.case(k);
            (k, ids.id_string(&c.values), c.values.iter().map(|v| v.to_string()).collect())
        })
        .collect();
    Ok(match args.format {
        Format::Json => check_json(args, &loaded, &cases, &cost),
        Format::Text => check_text(args, &loaded, cases, &cost),
    })
}

fn check_json(args: &CheckArgs, loaded: &Loaded, cases: &FirstCases, cost: &SweepCost) -> String {
    let s = &loaded.sweep;
    let params = s
        .params
        .iter()
        .map(|p| ParamReport { domain: domain_text(&p.domain), key: p.key.clone(), values: p.domain.grid_len() })
        .collect();
    let first_cases = cases
        .iter()
        .map(|(k, id, _)| {
            let mut m = CaseJson::new();
            m.insert("case_index".into(), Value::from(*k));
            m.insert("case_id".into(), Value::from(id.as_str()));
            for (p, v) in loaded.plan.params().iter().zip(loaded.plan.case(*k).values) {
                let value = match v {
                    sweep::ParamValue::Number(x) => Value::from(x),
                    sweep::ParamValue::Name(n) => Value::from(n),
                };
                m.insert(p.key.clone(), value);
            }
            m
        })
        .collect();
    to_json(&CheckReport {
        base: s.base_path(&args.sweep).display().to_string(),
        base_hash: &loaded.base_hash,
        base_name: &loaded.design.name,
        cases: loaded.plan.len(),
        constraints: s.constraints.iter().map(constraint_text).collect(),
        cost: CostReport::new(cost, cost_text(cost)),
        design_hash: loaded.design.inputs.hash(),
        first_cases,
        objectives: s.objectives.iter().map(|o| format!("{}:{}", o.metric, o.sense.name())).collect(),
        params,
        // Through a JSON value, whose keys are sorted as the rest of the report's are.
        robustness: s.robustness.as_ref().and_then(|r| serde_json::to_value(super::check::RobustnessJson::new(r)).ok()),
        rule: s.select.name(),
        sampler: s.sampler.name(),
        schema: "bmac.sweep-check/1",
        seed: s.seed,
        sweep: args.sweep.display().to_string(),
        warnings: resolution_warning(s).into_iter().collect(),
    })
}

fn check_text(args: &CheckArgs, loaded: &Loaded, cases: FirstCases, cost: &SweepCost) -> String {
    let s = &loaded.sweep;
    let base = s.base_path(&args.sweep);
    let mut out = format!(
        "{}: valid sweep of base {} (design `{}`, design_hash {})\n",
        args.sweep.display(),
        base.display(),
        loaded.design.name,
        loaded.design.inputs.hash()
    );
    out.push_str(&format!("plan: {} cases ({})\n", loaded.plan.len(), sampler_text(s, &loaded.plan)));
    let width = s.params.iter().map(|p| p.key.len()).max().unwrap_or(0);
    for p in &s.params {
        out.push_str(&format!("  {:<width$}  {}\n", p.key, domain_text(&p.domain)));
    }
    if let Some(t) = &s.target {
        out.push_str(&format!(
            "target: actuation at {} s{}\n",
            g(t.actuation_time_s),
            t.window_s.map(|w| format!(" +- {} s", g(w))).unwrap_or_default()
        ));
    }
    if !s.objectives.is_empty() {
        let o: Vec<String> = s.objectives.iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
        out.push_str(&format!("objectives: {}; rule {}\n", o.join(", "), s.select.name()));
    }
    if !s.constraints.is_empty() {
        let c: Vec<String> = s.constraints.iter().map(constraint_text).collect();
        out.push_str(&format!("constraints: {}\n", c.join(", ")));
    }
    if let Some(r) = &s.robustness {
        out.push_str(&super::check::robustness_text(r));
    }
    if let Some(w) = resolution_warning(s) {
        out.push_str(&format!("warning: {w}\n"));
    }
    out.push_str(&format!("estimated cost: {}\n", cost_text(cost)));
    out.push_str(&format!("\nfirst {} case(s):\n", cases.len()));
    let mut rows: Vec<Vec<String>> = vec![["case_index", "case_id"]
        .iter()
        .map(|s| s.to_string())
        .chain(loaded.plan.keys().map(str::to_string))
        .collect()];
    for (k, id, vals) in cases {
        rows.push([k.to_string(), id].into_iter().chain(vals).collect());
    }
    out.push_str(&aligned(&rows));
    out
}

/// The warning `samples-too-few` when a sweep ranks by its target window over too few
/// samples to resolve it: the 95 % interval of `p_in_window` at 0.9 (Wilson's) wider than
/// ±0.05.
fn resolution_warning(s: &sweep::Sweep) -> Option<String> {
    let r = s.robustness.as_ref()?;
    s.target.filter(|t| t.window_s.is_some())?;
    let half = crate::robust::stats::wilson_half_width(0.9, r.samples);
    (half > 0.05).then(|| {
        format!(
            "samples-too-few: with {} samples the 95 % interval of p_in_window at 0.9 is +-{:.3} (over 0.05), too wide to resolve the target window; {} samples would bring it to 0.05",
            r.samples,
            half,
            crate::robust::stats::samples_for_half_width(0.9, 0.05)
        )
    })
}

fn constraint_text(c: &Constraint) -> String {
    match (c.min, c.max) {
        (Some(lo), Some(hi)) => format!("{} <= {} <= {}", g(lo), c.metric, g(hi)),
        (Some(lo), None) => format!("{} >= {}", c.metric, g(lo)),
        (None, Some(hi)) => format!("{} <= {}", c.metric, g(hi)),
        (None, None) => c.metric.to_string(),
    }
}

fn plan(cli: &Cli, args: &PlanArgs) -> Result<String, CliError> {
    let loaded = load(cli, &args.sweep)?;
    check_writable(&args.out, args.force)?;
    let ids = loaded.ids();
    let mut text = String::new();
    text.push_str("case_index,case_id");
    for k in loaded.plan.keys() {
        text.push(',');
        push_csv_text(&mut text, k);
    }
    text.push('\n');
    // The plan file is written whole (atomically); it holds no results, about 40 bytes a case.
    let mut values = Vec::new();
    let mut scratch = String::new();
    let mut ryu = ryu::Buffer::new();
    for k in 0..loaded.plan.len() {
        loaded.plan.fill(k, &mut values);
        let id = ids.id(&values, &mut scratch);
        text.push_str(&k.to_string());
        text.push(',');
        text.push_str(std::str::from_utf8(&id).unwrap_or(""));
        for v in &values {
            text.push(',');
            match v {
                sweep::ParamValue::Number(x) => text.push_str(ryu.format_finite(*x + 0.0)),
                sweep::ParamValue::Name(n) => push_csv_text(&mut text, n),
            }
        }
        text.push('\n');
    }
    write_atomic(&args.out, text.as_bytes(), args.force)?;
    Ok(format!(
        "wrote {} ({} cases, {})\n",
        args.out.display(),
        loaded.plan.len(),
        sampler_text(&loaded.sweep, &loaded.plan)
    ))
}

/// `loaded` made the Saltelli sweep of `n` rows that `bmac sensitivity` runs
/// ([`crate::sweep::study::into_saltelli`]).
pub fn into_saltelli(loaded: Loaded, n: u64) -> Result<(Loaded, Vec<String>), CliError> {
    Ok(crate::sweep::study::into_saltelli(loaded, n)?)
}

fn merge(cli: &Cli, args: &MergeArgs) -> Result<Outcome, CliError> {
    let sweep_path = sweep_for(&args.sweep, &args.parts[0])?;
    let (loaded, saltelli) = load_for(cli, &sweep_path, &args.parts[0])?;
    for part in &args.parts {
        check_fresh(
            part,
            &loaded,
            "merge the parts with the sweep file and base design they ran, or rerun the stale parts",
        )?;
    }
    let ids = loaded.ids();
    let s = &loaded.sweep;
    let summary = run::merge(&MergeSettings {
        plan: &loaded.plan,
        ids: &ids,
        inputs: &args.parts,
        out: &args.out,
        force: args.force,
        objectives: &s.objectives,
        constraints: &s.constraints,
        rule: &s.select,
        top: args.top,
    })
    .map_err(CliError::from)?;
    record_sweep(&args.out, &loaded, saltelli)?;
    let missing = summary.missing.len();
    let stdout = match args.format {
        Format::Json => {
            let (selected, ranked) = MergeReport::rows(&summary.ranked);
            to_json(&MergeReport {
                complete: missing == 0,
                duplicates: summary.duplicates,
                files: summary.files,
                missing: (summary.missing.iter())
                    .map(|(k, id)| MissingCase { case_id: id.clone(), case_index: *k })
                    .collect(),
                out: args.out.display().to_string(),
                plan_cases: summary.plan_cases,
                ranked,
                rows: summary.rows,
                schema: "bmac.sweep-merge/1",
                selected,
            })
        }
        Format::Text => merge_text(args, &summary, s),
    };
    let error = (missing > 0).then(|| {
        CliError::Failed(format!(
            "{missing} of the plan's {} cases are missing from the inputs (listed above)",
            summary.plan_cases
        ))
    });
    Ok(Outcome { stdout, error })
}

/// What `bmac sweep merge` prints as text: the counts, the missing cases and the ranked table.
fn merge_text(args: &MergeArgs, summary: &run::MergeSummary, s: &Sweep) -> String {
    let mut out = format!(
        "merged {} file(s) into {}: {} rows of the plan's {} cases, {} repeated row(s) dropped, {} feasible\n",
        summary.files,
        args.out.display(),
        summary.rows,
        summary.plan_cases,
        summary.duplicates,
        summary.ranked.feasible
    );
    let missing = summary.missing.len();
    if missing > 0 {
        out.push_str(&format!("missing {missing} case(s) (case_index case_id):\n"));
        for (k, id) in &summary.missing {
            out.push_str(&format!("{k} {id}\n"));
        }
    } else {
        out.push_str("complete: every case of the plan is present\n");
    }
    out.push('\n');
    out.push_str(&ranked_text(&summary.ranked, &s.objectives, &s.constraints, &s.select));
    out
}

fn rank(cli: &Cli, args: &RankArgs) -> Result<String, CliError> {
    let recorded = if args.sweep.is_none() { recorded_sweep(&args.results) } else { None };
    let path = args.sweep.clone().or_else(|| if args.objectives.is_empty() { recorded.clone() } else { None });
    let loaded = match &path {
        Some(p) => Some(load_for(cli, p, &args.results)?.0),
        None => None,
    };
    let retarget = rank_check(cli, args, loaded.as_ref(), recorded.as_deref())?;
    let objectives = rank_objectives(args, loaded.as_ref())?;
    let constraints: Vec<Constraint> = loaded.as_ref().map(|l| l.sweep.constraints.clone()).unwrap_or_default();
    let rule = rank_rule(args, loaded.as_ref(), &objectives)?;
    let vtk_top = k_dir_arg("--vtk-top", &args.vtk_top, loaded.is_some())?;
    let export_top = k_dir_arg("--export-top", &args.export_top, loaded.is_some())?;
    // The plot shows the first PLOT_ROWS ranked rows (every row of any but the largest
    // sweeps: feasible ones first); the table, its own count.
    let table = if args.top == 0 { usize::MAX } else { args.top };
    let tops = vtk_top.as_ref().map_or(0, |v| v.0).max(export_top.as_ref().map_or(0, |v| v.0));
    let wanted = table.max(tops).max(if args.plot.is_some() { PLOT_ROWS } else { 0 });
    let wanted = if wanted == usize::MAX { 0 } else { wanted };
    let ranked = match retarget {
        None => run::rank_file(&args.results, &objectives, &constraints, &rule, wanted),
        Some(target) => rank_retargeted(&args.results, target, |rows| {
            run::rank_file(rows, &objectives, &constraints, &rule, wanted)
        }),
    }
    .map_err(CliError::from)?;
    let mut notes = Vec::new();
    if let (Some((k, dir)), Some(l)) = (&vtk_top, &loaded) {
        let frames = super::sweep_outputs::TopFrames {
            frames: args.vtk_frames,
            every: args.vtk_every,
            until: args.vtk_until,
            zlib: args.vtk_zlib,
        };
        for folder in super::sweep_outputs::write_top_animations(l, &ranked, (*k, dir), &frames, args.force)? {
            notes.push(format!("animation: {folder}"));
        }
    }
    if let (Some((k, dir)), Some(l)) = (&export_top, &loaded) {
        let cases = top_cases(&ranked, *k)?;
        for file in super::sweep_export::export_top(l, &args.results, &cases, dir, args.force)? {
            notes.push(format!("design: {file}"));
        }
    }
    if let Some(dir) = &args.plot {
        for file in super::sweep_outputs::write_pareto_plot(&ranked, &objectives, dir, args.force)? {
            notes.push(format!("plot: {file}"));
        }
    }
    let ranked = run::Ranked { top: ranked.top.into_iter().take(table).collect(), ..ranked };
    let text = rank_output(args, &ranked, &objectives, &constraints, &rule)?;
    Ok(if notes.is_empty() { text } else { format!("{text}\n{}\n", notes.join("\n")) })
}

/// What to tell a user whose rows are stale.
const STALE_RANK: &str = "pass --sweep SWEEP.toml to re-rank these rows on purpose with its objectives, constraints and [target] (actuation_error_s and in_window are recomputed from the rows' times), or rerun the sweep";

/// Check the rows against the sweep that ranks them. Without `--sweep`, the sweep file
/// recorded beside them must be the one that wrote them (exit 2, saying what changed,
/// otherwise). With `--sweep FILE` the rows are re-ranked on purpose: a warning says what
/// changed, and when FILE's target is not the rows' one, the target to measure them against
/// again is returned (`Some(target)`). `p_in_window` cannot be recounted from the rows.
fn rank_check(
    cli: &Cli,
    args: &RankArgs,
    loaded: Option<&Loaded>,
    recorded: Option<&Path>,
) -> Result<Option<Option<sweep::Target>>, CliError> {
    if args.sweep.is_none() {
        match (loaded, recorded) {
            (Some(l), _) => check_fresh(&args.results, l, STALE_RANK)?,
            // --objective without --sweep: the recorded sweep still says whether the rows'
            // actuation_error_s and in_window hold (a recorded file that no longer loads is
            // not this command's to judge).
            (None, Some(p)) => {
                if let Ok((l, _)) = load_for(cli, p, &args.results) {
                    check_fresh(&args.results, &l, STALE_RANK)?;
                }
            }
            (None, None) => {}
        }
        return Ok(None);
    }
    let Some(l) = loaded else { return Ok(None) };
    let changes = super::sweep_sidecar::changes_since(&args.results, l);
    if changes.is_empty() {
        return Ok(None);
    }
    eprintln!(
        "WARNING: re-ranking {} with {} on purpose: {}",
        args.results.display(),
        l.path.display(),
        changes.join("; ")
    );
    let super::sweep_sidecar::RecordedHashes::Hashes(rows) = super::sweep_sidecar::recorded_hashes(&args.results)
    else {
        return Ok(None);
    };
    if rows.target == l.sweep.target {
        return Ok(None);
    }
    let mut metrics = l.sweep.objectives.iter().map(|o| o.metric).chain(l.sweep.constraints.iter().map(|c| c.metric));
    if metrics.any(|m| m == Metric::PInWindow) {
        return Err(CliError::Usage(format!(
            "{} ranks by `p_in_window`, which counts the [robustness] samples inside target +- window: the rows counted them against another target, and the samples are not in the rows; rerun the sweep",
            l.path.display()
        )));
    }
    Ok(Some(l.sweep.target))
}

/// Rank the rows of `results` measured against `target`: through a copy with
/// `actuation_error_s` and `in_window` recomputed ([`crate::sweep::retarget`]), removed after.
fn rank_retargeted(
    results: &Path,
    target: Option<sweep::Target>,
    rank: impl FnOnce(&Path) -> Result<Ranked, PipelineError>,
) -> Result<Ranked, PipelineError> {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    let ext = results.extension().and_then(|e| e.to_str()).unwrap_or("csv");
    let copy = std::env::temp_dir().join(format!("bmac-rank-{}-{nanos}.{ext}", std::process::id()));
    let ranked = crate::sweep::retarget::retarget(results, &copy, target).and_then(|_| rank(&copy));
    let _ = std::fs::remove_file(&copy);
    ranked
}

/// The objectives: `--objective metric:min|max`, or the sweep file's.
fn rank_objectives(args: &RankArgs, loaded: Option<&Loaded>) -> Result<Vec<Objective>, CliError> {
    Ok(if args.objectives.is_empty() {
        match loaded {
            Some(l) => l.sweep.objectives.clone(),
            None => {
                return Err(CliError::Usage(
                    "rank by the sweep file's objectives (--sweep SWEEP.toml) or give --objective metric:min|max"
                        .into(),
                ))
            }
        }
    } else {
        args.objectives
            .iter()
            .map(|o| o.parse::<Objective>().map_err(|e| CliError::Usage(format!("--objective {o}: {e}"))))
            .collect::<Result<_, _>>()?
    })
}

/// The selection rule: `--rule` (knee needs two objectives, weighted one weight each), or the
/// sweep file's when its objectives are used; `--weights` only with `--rule weighted`.
fn rank_rule(args: &RankArgs, loaded: Option<&Loaded>, objectives: &[Objective]) -> Result<SelectRule, CliError> {
    let rule = match (args.rule, loaded) {
        (None, Some(l)) if args.objectives.is_empty() => l.sweep.select.clone(),
        (None, _) | (Some(RuleFlag::Lexicographic), _) => SelectRule::Lexicographic,
        (Some(RuleFlag::Knee), _) => {
            if objectives.len() < 2 {
                return Err(CliError::Usage(format!(
                    "--rule knee needs at least 2 objectives, but there are {}",
                    objectives.len()
                )));
            }
            SelectRule::Knee
        }
        (Some(RuleFlag::Weighted), _) => {
            if args.weights.len() != objectives.len() || args.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
                return Err(CliError::Usage(format!(
                    "--rule weighted needs --weights with one weight >= 0 per objective ({}), but has {:?}",
                    objectives.len(),
                    args.weights
                )));
            }
            SelectRule::Weighted(args.weights.clone())
        }
    };
    if !args.weights.is_empty() && !matches!(rule, SelectRule::Weighted(_)) {
        return Err(CliError::Usage("--weights are for --rule weighted".into()));
    }
    Ok(rule)
}

/// `--vtk-top K DIR` or `--export-top K DIR` (`flag`), which need the sweep file to rebuild
/// the designs.
fn k_dir_arg(flag: &str, values: &[String], have_sweep: bool) -> Result<Option<(usize, PathBuf)>, CliError> {
    let parsed = match values {
        [k, dir] => Some((
            k.parse::<usize>()
                .map_err(|_| CliError::Usage(format!("{flag} K DIR: K must be a count, but is `{k}`")))?,
            PathBuf::from(dir),
        )),
        _ => None,
    };
    if parsed.is_some() && !have_sweep {
        return Err(CliError::Usage(format!(
            "{flag} needs the sweep file (--sweep SWEEP.toml) to rebuild the designs"
        )));
    }
    Ok(parsed)
}

/// The first `k` ranked rows as (position, case_index, case_id).
fn top_cases(ranked: &Ranked, k: usize) -> Result<Vec<(usize, u64, String)>, CliError> {
    let (Some(index), Some(id)) = (ranked.columns.position("case_index"), ranked.columns.position("case_id")) else {
        return Err(CliError::Usage("the results have no case_index and case_id columns".into()));
    };
    ranked
        .top
        .iter()
        .take(k)
        .map(|row| {
            let case_index = row.fields[index]
                .parse()
                .map_err(|_| CliError::Failed(format!("bad case_index `{}`", row.fields[index])))?;
            Ok((row.position, case_index, row.fields[id].clone()))
        })
        .collect()
}

/// Rows of a results file the Pareto plot shows at most.
pub const PLOT_ROWS: usize = 20_000;

fn rank_output(
    args: &RankArgs,
    ranked: &run::Ranked,
    objectives: &[Objective],
    constraints: &[Constraint],
    rule: &SelectRule,
) -> Result<String, CliError> {
    Ok(match args.format {
        TableFormat::Text => {
            let mut out = format!("{}: {} rows, {} feasible\n\n", args.results.display(), ranked.rows, ranked.feasible);
            out.push_str(&ranked_text(ranked, objectives, constraints, rule));
            out
        }
        TableFormat::Csv => {
            let mut out = String::from("position,score");
            for n in &ranked.columns.names {
                out.push(',');
                push_csv_text(&mut out, n);
            }
            // Added after the row's columns, so that scripts reading by position keep working.
            out.push_str(",tied_with_best\n");
            for r in &ranked.top {
                out.push_str(&format!("{},{}", r.position, r.score.map(|s| s.to_string()).unwrap_or_default()));
                for f in &r.fields {
                    out.push(',');
                    push_csv_text(&mut out, f);
                }
                out.push_str(&format!(",{}\n", r.tied_with_best));
            }
            out
        }
        TableFormat::Json => {
            to_json(&RankReport::new(args.results.display().to_string(), ranked, (objectives, constraints, rule)))
        }
    })
}

/// The ranked table as text, and the selected design with the rule that selected it.
pub fn ranked_text(r: &Ranked, objectives: &[Objective], constraints: &[Constraint], rule: &SelectRule) -> String {
    let mut metrics: Vec<Metric> = vec![Metric::ActuationTimeS];
    for m in objectives.iter().map(|o| o.metric).chain(constraints.iter().map(|c| c.metric)) {
        if !metrics.contains(&m) {
            metrics.push(m);
        }
    }
    let score_name = match rule {
        SelectRule::Weighted(_) => Some("score_S"),
        SelectRule::Knee => Some("knee_D"),
        SelectRule::Lexicographic => None,
    };
    let mut out = String::new();
    let objectives_text: Vec<String> = objectives.iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
    if r.top.is_empty() {
        out.push_str("no rows to rank\n");
        return out;
    }
    out.push_str(&format!(
        "ranked top {} (feasible first, by Pareto rank, then by the {} rule{}; then by case index):\n",
        r.top.len(),
        rule.name(),
        if objectives.is_empty() {
            String::from(": no objectives, every feasible case is rank 1")
        } else {
            format!(" over {}", objectives_text.join(", "))
        }
    ));
    let rows = ranked_rows_text(r, &metrics, score_name);
    out.push_str(&aligned(&rows));
    out.push('\n');
    out.push_str(&ties_text(r, objectives));
    match r.selected() {
        None => out.push_str("selected: none (no feasible case)\n"),
        Some(s) => out.push_str(&selected_text(r, s, objectives, rule)),
    }
    out
}

/// How many cases the samples cannot tell from the best, and what would.
fn ties_text(r: &Ranked, objectives: &[Objective]) -> String {
    let Some(first) = objectives.first().filter(|_| r.tied > 0) else { return String::new() };
    let next: Vec<String> = objectives[1..].iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
    let by = if next.is_empty() { format!("its estimate of {}", first.metric) } else { next.join(", then ") };
    let mut out = match r.tied {
        1 => format!("tied: none; no other feasible case's 95 % interval on {} overlaps the best's\n", first.metric),
        n => format!(
            "tied: {n} feasible cases are statistically tied with the best on {} (95 % intervals overlap; `=` in the table), selected among them by {by}\n",
            first.metric
        ),
    };
    if r.tied > 1 {
        match r.separating_factor {
            Some(f) => out.push_str(&format!(
                "      about {} times the [robustness] samples would separate the first two (intervals shrink as 1/sqrt(samples))\n",
                g(f.max(1.0).ceil())
            )),
            None => out.push_str("      the first two have the same estimate: no sample count separates them\n"),
        }
    }
    out.push('\n');
    out
}

/// The ranked table: position, case id, rank, the varied keys, the metrics, the score, the status.
fn ranked_rows_text(r: &Ranked, metrics: &[Metric], score_name: Option<&str>) -> Vec<Vec<String>> {
    let c = &r.columns;
    let mut header: Vec<String> = vec!["#".into(), "case_id".into(), "rank".into()];
    header.extend(c.keys().iter().cloned());
    header.extend(metrics.iter().map(|m| m.name().to_string()));
    if let Some(s) = score_name {
        header.push(s.into());
    }
    header.push("status".into());
    let mut rows = vec![header];
    for row in &r.top {
        let position = if row.tied_with_best { format!("{}=", row.position) } else { row.position.to_string() };
        let mut cells =
            vec![position, row.fields[0].clone(), row.rank.map(|x| x.to_string()).unwrap_or_else(|| "-".into())];
        for i in 2..2 + c.keys().len() {
            cells.push(number_cell(&row.fields[i]));
        }
        for m in metrics {
            cells.push(number_cell(&row.fields[c.metric(*m)]));
        }
        if score_name.is_some() {
            cells.push(row.score.map(|s| format!("{s:.4}")).unwrap_or_else(|| "-".into()));
        }
        cells.push(row.fields[c.tail("status")].clone());
        rows.push(cells);
    }
    rows
}

/// The selected case: the rule's reason, its keys and every metric it has.
fn selected_text(r: &Ranked, s: &run::RankedRow, objectives: &[Objective], rule: &SelectRule) -> String {
    let c = &r.columns;
    let objectives_text: Vec<String> = objectives.iter().map(|o| format!("{} {}", o.metric, o.sense.name())).collect();
    let mut out = String::new();
    let how = match rule {
        SelectRule::Lexicographic if objectives.is_empty() => "the first feasible case".to_string(),
        SelectRule::Lexicographic => format!(
            "among the non-dominated feasible cases, the best {} (ties by the next objective)",
            objectives_text.join(", then ")
        ),
        SelectRule::Weighted(w) => {
            let terms: Vec<String> =
                objectives.iter().zip(w).map(|(o, w)| format!("{}*n({})", g(*w), o.metric)).collect();
            format!(
                "the smallest S = {} over objectives normalised to [0, 1] on the feasible cases{}",
                terms.join(" + "),
                s.score.map(|x| format!(" (S = {x:.4})")).unwrap_or_default()
            )
        }
        SelectRule::Knee => format!(
            "the first-front case farthest from the hyperplane through the front's extremes{}",
            s.score.map(|x| format!(" (D = {x:.4} in normalised objectives)")).unwrap_or_default()
        ),
    };
    out.push_str(&format!(
        "selected by rule {}: case {} (case_index {}): {}\n",
        rule.name(),
        s.fields[0],
        s.fields[1],
        how
    ));
    let keys: Vec<String> = c.keys().iter().enumerate().map(|(j, k)| format!("{k} = {}", s.fields[2 + j])).collect();
    out.push_str(&format!("  {}\n", keys.join(", ")));
    let ms: Vec<String> = Metric::ALL
        .iter()
        .filter(|m| !s.fields[c.metric(**m)].is_empty())
        .map(|m| format!("{} = {}", m.name(), number_cell(&s.fields[c.metric(*m)])))
        .collect();
    out.push_str(&format!("  {}\n", ms.join(", ")));
    out
}

fn number_cell(text: &str) -> String {
    if text.is_empty() {
        return "-".into();
    }
    match text.parse::<f64>() {
        Ok(x) => sig(x, 6),
        Err(_) => text.to_string(),
    }
}

/// `x` with `n` significant digits, no trailing zeros.
fn sig(x: f64, n: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", x + 0.0);
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..=9).contains(&e) {
        return format!("{:.*e}", (n - 1).max(0) as usize, x);
    }
    let digits = (n - 1 - e).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Rows of cells as left-aligned columns.
pub(super) fn aligned(rows: &[Vec<String>]) -> String {
    let n = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> =
        (0..n).map(|j| rows.iter().filter_map(|r| r.get(j)).map(|c| c.chars().count()).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for r in rows {
        let mut line = String::new();
        for (j, cell) in r.iter().enumerate() {
            if j > 0 {
                line.push_str("  ");
            }
            line.push_str(cell);
            if j + 1 < r.len() {
                line.push_str(&" ".repeat(widths[j] - cell.chars().count()));
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}
