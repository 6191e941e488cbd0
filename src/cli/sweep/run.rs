//! `bmac sweep run`: every case of a sweep (or of one shard), one row a case, and its summary.

use crate::cli::progress::{approx_seconds, Progress};
use crate::cli::{Cli, CliError};
use crate::sim::RunOptions;
use crate::size::g;
use crate::sweep::cost::{self};
use crate::sweep::engine::Engine;
use crate::sweep::results::FileFormat;
use crate::sweep::run::{self, cpu_time, peak_memory, RunSettings};
use crate::sweep::{self, Domain, Plan, Sweep};

use super::{
    cost_text, load, ranked_text, record_at_start, record_sweep, sweep_cost, threads, Loaded, RowFormat, RunArgs,
};

pub(super) fn run(cli: &Cli, args: &RunArgs) -> Result<String, CliError> {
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
pub(super) fn run_text(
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

pub(super) fn sampler_text(sweep: &Sweep, plan: &Plan) -> String {
    match sweep.sampler {
        crate::sweep::Sampler::Grid => {
            let counts: Vec<String> =
                plan.params().iter().map(|p| p.domain.grid_len().unwrap_or(0).to_string()).collect();
            format!("grid {}", counts.join(" x "))
        }
        s => format!("{} with seed {}", s.name(), sweep.seed),
    }
}

pub(super) fn domain_text(d: &Domain) -> String {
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
