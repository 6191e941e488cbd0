//! The sweep pipelines behind `bmac sweep run`, `merge` and `rank`: running the cases of a
//! shard in parallel with rows streamed to disk, resuming a killed run, merging shards, and
//! ranking saved results, all with memory flat in the number of rows apart from a compact
//! table of the feasible cases' objective values (see [`ObjectiveTable`]).
//!
//! **Run.** Rows are appended, in case order, to `OUT.partial` beside the output in chunks
//! computed in parallel (each chunk sized to take about a quarter of a second, so a killed run
//! loses little and the progress bar moves). When every case has run, the Pareto ranks are
//! computed from the table, and the rows are rewritten in case order with `pareto_rank`
//! filled in to a temporary file that is renamed to `OUT`; the partial file is then removed.
//! A killed run leaves `OUT.partial`: `--resume` reads it (and `OUT`, if a finished run left
//! one), drops a last line cut short, skips the cases it holds, appends the rest, and
//! finishes as above.
//!
//! **Merge.** Shards are read twice: once for the objective table, the set of cases present
//! and the sorted runs of each file; once more to write every case once, in case order, with
//! the ranks over the union. Rows are checked against the plan (each `case_id` must be the
//! plan's id of its `case_index`).

mod merge;
mod ranking;

pub use merge::*;
pub use ranking::*;

use std::fs::{File, OpenOptions};
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::engine::{Block, Counts, Engine};
use super::objectives::Constraint;
use super::pareto::ObjectiveTable;
use super::results::{CaseSet, FileFormat, LineParser, ReadError, ResultsFile, Run};
use super::select::{break_ties, top};
use super::spec::SelectRule;
use crate::files::atomic::{check_writable, WriteError};

/// Why a pipeline stopped.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// An input file is unreadable or not what it should be (exit 2).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The inputs do not fit together, or the command is misused (exit 2).
    #[error("{0}")]
    Usage(String),
    /// An output could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The caller cancelled the run ([`RunSettings::cancel`]): the cases run so far are in the
    /// partial file, as after a kill, for a resumed run to continue.
    #[error("the sweep was cancelled; the cases run so far are kept for a resumed run")]
    Cancelled,
}

/// The partial file of a run writing `out`: `OUT.partial` beside it.
pub fn partial_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_else(|| "out".into());
    name.push(".partial");
    out.with_file_name(name)
}

/// CPU time of this process so far (user and system, all threads), s, where the system
/// reports it (`/proc/self/stat`, in the kernel's 100 Hz user ticks).
pub fn cpu_time() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let (user, system): (f64, f64) = (fields.get(11)?.parse().ok()?, fields.get(12)?.parse().ok()?);
    Some((user + system) / 100.0)
}

/// Peak resident memory of this process, bytes (`VmHWM` of `/proc/self/status`), where the
/// system reports it.
pub fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Cases in the plan.
    pub plan_cases: u64,
    /// Cases of this shard.
    pub shard_cases: u64,
    /// Cases found already done (`--resume`).
    pub resumed: u64,
    /// How the cases run now ended.
    pub counts: Counts,
    /// Rows in the output.
    pub rows: u64,
    /// Wall time of the whole run, s.
    pub wall_time: f64,
    /// Wall time of its phases, s: reading what a resumed run had done, running the cases
    /// (and streaming their rows), ranking, and rewriting the rows with their ranks.
    pub phases: [(&'static str, f64); 4],
    /// The ranking over the output's rows.
    pub ranked: Ranked,
}

/// Settings of [`run_sweep`].
pub struct RunSettings<'a> {
    /// The output file.
    pub out: PathBuf,
    /// Worker threads.
    pub threads: usize,
    /// Shard `i` of `n` (0-based).
    pub shard: (u64, u64),
    /// Continue a killed run (or re-finish a finished one).
    pub resume: bool,
    /// Replace an existing output (and partial file).
    pub force: bool,
    /// Rows of the ranked table to keep.
    pub top: usize,
    /// The selection rule.
    pub rule: SelectRule,
    /// The constraints (feasibility of re-read rows).
    pub constraints: Vec<Constraint>,
    /// Called with the number of cases each chunk finished.
    pub progress: &'a (dyn Fn(u64) + Sync),
    /// Called once with the number of cases left to run.
    pub start: &'a dyn Fn(u64),
    /// When set, the run stops before its next chunk of cases (the Python API's Ctrl-C).
    pub cancel: Option<&'a std::sync::atomic::AtomicBool>,
}

impl RunSettings<'_> {
    fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// Run the cases of shard `settings.shard` of `engine`'s plan, writing `settings.out`.
pub fn run_sweep(engine: &Engine, settings: &RunSettings) -> Result<RunSummary, PipelineError> {
    let started = Instant::now();
    let partial = partial_path(&settings.out);
    let plan = engine.plan();
    let (shard_i, shard_n) = settings.shard;
    check_outputs(settings, &partial)?;
    let mut table = ObjectiveTable::for_objectives(engine.objectives());
    let mut done = CaseSet::new(plan.len());
    let (mut runs, partial_end) =
        if settings.resume { resume(engine, settings, &partial, &mut table, &mut done)? } else { (Vec::new(), None) };
    let resumed = done.count();
    let (writer, new_start) = open_partial(engine, &partial, partial_end)?;
    let io = |source| WriteError::Io { path: partial.clone(), source };
    let mut offset = new_start;
    let shard_cases = plan.shard_len(shard_i, shard_n);
    let todo = shard_cases - resumed.min(shard_cases);
    let t_resume = started.elapsed().as_secs_f64();
    (settings.start)(todo);
    let pool = thread_pool(settings.threads)?;
    // Room for every case's objective values: pages never written (infeasible cases) cost no
    // memory, and the table never grows by copying.
    table.reserve(usize::try_from(todo).unwrap_or(0));
    let pending = plan.shard(shard_i, shard_n).filter(|&k| !done.contains(k));
    let (counts, written) = run_cases(engine, settings, &pool, pending, &mut table, writer);
    offset += written.map_err(io)?;
    if settings.cancelled() {
        return Err(PipelineError::Cancelled);
    }
    let fresh = offset > new_start;
    if fresh {
        runs.push(Run { path: partial.clone(), start: new_start, end: offset });
    }
    let t_cases = started.elapsed().as_secs_f64();
    let (rule, top_k) = (&settings.rule, settings.top);
    let (head, ties) = pool.install(|| break_ties(&table, top(&table, rule, top_k), top_k));
    let keep: Vec<u64> = head.rows.iter().map(|&i| table.case(i)).collect();
    let t_rank = started.elapsed().as_secs_f64();
    let mut parser = LineParser::new(engine.format(), engine.columns().clone());
    // Rows of this process alone (no resumed rows) are one run in case order: rewrite them in parallel.
    let parallel = (fresh && runs.len() == 1).then_some(&pool);
    let (rows, kept) = write_ranked(&settings.out, true, &runs, &mut parser, &table, &head.ranks, &keep, parallel)?;
    let _ = std::fs::remove_file(&partial);
    let top = ranked_rows((&head, &ties), &table, &kept, &mut parser)?;
    let wall_time = started.elapsed().as_secs_f64();
    Ok(RunSummary {
        plan_cases: plan.len(),
        shard_cases,
        resumed,
        counts,
        rows,
        wall_time,
        phases: [
            ("resume", t_resume),
            ("cases", t_cases - t_resume),
            ("ranking", t_rank - t_cases),
            ("rewrite", wall_time - t_rank),
        ],
        ranked: Ranked::new(engine.columns().clone(), rows, (&head, &ties), top),
    })
}

/// A pool of `threads` workers (at least one).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, PipelineError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| PipelineError::Usage(format!("cannot start {threads} threads: {e}")))
}

/// Without `--resume`, an existing output or unfinished partial file needs `--force`; both must
/// be writable.
fn check_outputs(settings: &RunSettings, partial: &Path) -> Result<(), PipelineError> {
    let out = &settings.out;
    if !settings.resume {
        if !settings.force && out.exists() {
            return Err(WriteError::Exists(out.clone()).into());
        }
        if !settings.force && partial.exists() {
            return Err(PipelineError::Usage(format!(
                "{} holds the rows of an unfinished run of {}: pass --resume to finish it, or --force to start over",
                partial.display(),
                out.display()
            )));
        }
    }
    check_writable(out, true)?;
    check_writable(partial, true)?;
    Ok(())
}

/// The rows already written by an earlier run of this sweep (the output, then the partial
/// file): their runs, into `table` and `done`; and where the partial file's last complete line ends.
fn resume(
    engine: &Engine,
    settings: &RunSettings,
    partial: &Path,
    table: &mut ObjectiveTable,
    done: &mut CaseSet,
) -> Result<(Vec<Run>, Option<u64>), PipelineError> {
    let (plan, ids, format, out) = (engine.plan(), engine.ids(), engine.format(), &settings.out);
    let mut runs = Vec::new();
    let mut partial_end = None;
    for (path, is_partial) in [(out.as_path(), false), (partial, true)] {
        if !path.exists() {
            continue;
        }
        let Some(mut file) = ResultsFile::open(path)? else {
            continue;
        };
        if file.columns != *engine.columns() || file.format != format {
            return Err(PipelineError::Usage(format!(
                "{} was written by another sweep (its columns or format differ from this sweep's {} rows); use --force to start over",
                path.display(),
                format.name()
            )));
        }
        let mut s = Scan {
            plan: Some((plan, ids, settings.shard)),
            constraints: &settings.constraints,
            objectives: engine.objectives(),
            seen: Some(&mut *done),
            every_row: false,
        };
        let scanned = scan(&mut file, table, &mut s)?;
        runs.extend(scanned.runs);
        if is_partial {
            partial_end = Some(scanned.complete_end);
        }
    }
    Ok((runs, partial_end))
}

/// The partial file: continue the one found (cut back to its last complete line), or start one;
/// with the offset where this run's rows begin.
fn open_partial(engine: &Engine, partial: &Path, partial_end: Option<u64>) -> Result<(File, u64), PipelineError> {
    let io = |source| WriteError::Io { path: partial.to_path_buf(), source };
    let file = match partial_end {
        Some(end) => {
            let mut f = OpenOptions::new().write(true).open(partial).map_err(io)?;
            f.set_len(end).map_err(io)?;
            f.seek(std::io::SeekFrom::End(0)).map_err(io)?;
            f
        }
        None => {
            let mut f = File::create(partial).map_err(io)?;
            if engine.format() == FileFormat::Csv {
                f.write_all(engine.columns().csv_header().as_bytes()).map_err(io)?;
            }
            f
        }
    };
    let offset = (&file).stream_position().map_err(io)?;
    Ok((file, offset))
}

/// Run the `pending` cases in chunks sized to about a quarter second, in parallel in `pool`,
/// while a writer thread appends each chunk's rows to `file`; feasible objective values go
/// into `table`. The counts, and the bytes written or the writer's error.
fn run_cases(
    engine: &Engine,
    settings: &RunSettings,
    pool: &rayon::ThreadPool,
    mut pending: impl Iterator<Item = u64>,
    table: &mut ObjectiveTable,
    file: File,
) -> (Counts, Result<u64, std::io::Error>) {
    let threads = settings.threads.max(1);
    let mut counts = Counts::default();
    let mut cases: Vec<u64> = Vec::new();
    let mut chunk = 8 * threads;
    let m = engine.objectives().len();
    // A writer thread appends each chunk's rows while the workers run the next chunk.
    let written: Result<u64, std::io::Error> = std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Vec<u8>>>(1);
        let mut file = file;
        let writer = scope.spawn(move || -> Result<u64, std::io::Error> {
            let mut bytes = 0u64;
            for chunk in rx {
                for b in chunk {
                    file.write_all(&b)?;
                    bytes += b.len() as u64;
                }
            }
            file.sync_data()?;
            Ok(bytes)
        });
        while !settings.cancelled() {
            cases.clear();
            cases.extend(pending.by_ref().take(chunk));
            if cases.is_empty() {
                break;
            }
            let t = Instant::now();
            let block = cases.len().div_ceil(4 * threads).max(1);
            let blocks: Vec<Block> = pool.install(|| cases.par_chunks(block).map(|c| engine.run_block(c)).collect());
            let seconds = t.elapsed().as_secs_f64();
            let mut bytes = Vec::with_capacity(blocks.len());
            for b in blocks {
                counts.add(&b.counts);
                for (j, &k) in b.feasible.iter().enumerate() {
                    table.push_bounded(k, Some(&b.values[j * m..(j + 1) * m]), b.bounds[j]);
                }
                bytes.push(b.bytes);
            }
            if tx.send(bytes).is_err() {
                break; // the writer failed; its error is returned below
            }
            (settings.progress)(cases.len() as u64);
            chunk = next_chunk(seconds / cases.len() as f64, threads, chunk);
        }
        drop(tx);
        writer.join().unwrap_or_else(|_| Err(std::io::Error::other("the writer thread panicked")))
    });
    (counts, written)
}

/// The next chunk's size: about [`CHUNK_SECONDS`] of cases at `per_case` seconds each, at
/// least one per thread, at most [`MAX_CHUNK`] and twice the last chunk `last`.
fn next_chunk(per_case: f64, threads: usize, last: usize) -> usize {
    let fit = if per_case > 0.0 { (CHUNK_SECONDS / per_case) as usize } else { MAX_CHUNK };
    fit.clamp(threads, MAX_CHUNK).min(2 * last)
}

/// Seconds of cases a chunk aims at.
const CHUNK_SECONDS: f64 = 0.25;
/// The largest chunk, cases.
const MAX_CHUNK: usize = 1 << 13;
