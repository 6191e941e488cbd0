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

use std::fs::{File, OpenOptions};
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::case_id::CaseIds;
use super::engine::{Block, Counts, Engine};
use super::objectives::{first_interval, Constraint, Objective};
use super::pareto::ObjectiveTable;
use super::results::{
    merge_runs, objective_values, rewrite_run, row_info, CaseSet, Columns, FileFormat, LineParser, ReadError, Record,
    ResultsFile, RowInfo, Run, RunTracker, MAX_RUNS,
};
use super::sample::Plan;
use super::select::{break_ties, top, Ties, Top};
use super::spec::{ParamValue, SelectRule};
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

/// A row of a ranked table: its position, rank, score and every field's text.
#[derive(Debug, Clone, PartialEq)]
pub struct RankedRow {
    /// 1-based position in the ranked order.
    pub position: usize,
    /// The Pareto rank, `None` for an infeasible case.
    pub rank: Option<u32>,
    /// The selection rule's score (weighted sum or knee distance), where it has one.
    pub score: Option<f64>,
    /// The row's fields, as text, in the file's column order (`pareto_rank` as ranked here).
    pub fields: Vec<String>,
    /// Whether its first objective's 95 % interval overlaps the best case's.
    pub tied_with_best: bool,
}

/// The ranking of a set of results: how many were feasible, and the head of the order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranked {
    /// The columns of the rows.
    pub columns: Columns,
    /// Rows ranked.
    pub rows: u64,
    /// Feasible rows.
    pub feasible: u64,
    /// The first rows of the ranked order.
    pub top: Vec<RankedRow>,
    /// Feasible cases statistically tied with the best on the first objective, the best
    /// included (0 when it has no interval).
    pub tied: u64,
    /// How many times the samples would separate the first two cases (see
    /// [`Ties::separating_factor`]).
    pub separating_factor: Option<f64>,
}

impl Ranked {
    /// The ranking of `rows` rows whose head and ties are `head` and `ties`.
    pub fn new(columns: Columns, rows: u64, (head, ties): (&Top, &Ties), top: Vec<RankedRow>) -> Ranked {
        let (tied, separating_factor) = (ties.count as u64, ties.separating_factor);
        Ranked { columns, rows, feasible: head.feasible() as u64, top, tied, separating_factor }
    }

    /// The selected design: the first row, if it is feasible.
    pub fn selected(&self) -> Option<&RankedRow> {
        self.top.first().filter(|r| r.rank.is_some())
    }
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

/// How a file is scanned.
struct Scan<'a> {
    /// Check each row against the plan: its case_id must be the plan's (and in the shard).
    plan: Option<(&'a Plan, &'a CaseIds, (u64, u64))>,
    constraints: &'a [Constraint],
    objectives: &'a [Objective],
    /// Drop rows of cases already seen.
    seen: Option<&'a mut CaseSet>,
    /// Push every row to the table (infeasible ones as absent), not only the feasible.
    every_row: bool,
}

#[derive(Debug, Default)]
struct Scanned {
    runs: Vec<Run>,
    rows: u64,
    duplicates: u64,
    /// Byte offset after the last complete line.
    complete_end: u64,
    /// Whether the last line had no newline (a run killed while writing it).
    cut: bool,
}

fn scan(file: &mut ResultsFile, table: &mut ObjectiveTable, s: &mut Scan) -> Result<Scanned, ReadError> {
    let mut parser = file.parser();
    let columns = file.columns.clone();
    let mut line = String::new();
    let mut out = Scanned { complete_end: file.data_start, ..Scanned::default() };
    let mut tracker = RunTracker::new(&file.path);
    let mut values: Vec<ParamValue> = Vec::new();
    let mut scratch = String::new();
    let mut row: Vec<f64> = Vec::with_capacity(s.objectives.len());
    while let Some((at, complete)) = file.next_line(&mut line)? {
        if !complete {
            out.cut = true;
            break;
        }
        if line.trim().is_empty() {
            out.complete_end = file.offset();
            continue;
        }
        let record = parser.parse(&line).map_err(|m| file.error(m))?;
        let info = row_info(&record, &columns).map_err(|m| file.error(m))?;
        let k = info.case_index;
        if let Some((plan, ids, shard)) = s.plan {
            check_row(&info, (plan, ids, shard), &mut values, &mut scratch).map_err(|m| file.error(m))?;
        }
        tracker.row(k, at, file.offset());
        out.complete_end = file.offset();
        if let Some(seen) = s.seen.as_deref_mut() {
            if !seen.insert(k) {
                out.duplicates += 1;
                continue;
            }
        }
        out.rows += 1;
        row.clear();
        if objective_values(info.ok, &info.metrics, s.constraints, s.objectives, &mut row) {
            table.push_bounded(k, Some(&row), first_interval(s.objectives, &info.metrics));
        } else if s.every_row {
            table.push(k, None);
        }
    }
    out.runs = tracker.finish();
    Ok(out)
}

/// Check a row against the plan: its `case_id` must be the plan's id of its `case_index`, in
/// shard `i` of `n`.
fn check_row(
    info: &RowInfo,
    (plan, ids, (i, n)): (&Plan, &CaseIds, (u64, u64)),
    values: &mut Vec<ParamValue>,
    scratch: &mut String,
) -> Result<(), String> {
    let k = info.case_index;
    if k >= plan.len() {
        return Err(format!("case_index {k} is past the plan's {} cases", plan.len()));
    }
    plan.fill(k, values);
    let id = ids.id(values, scratch);
    if id != info.case_id {
        return Err(format!(
            "case {k} has case_id {}, but this sweep's case {k} is {}: the file comes from another sweep or base design",
            String::from_utf8_lossy(&info.case_id),
            String::from_utf8_lossy(&id)
        ));
    }
    if k % n != i {
        return Err(format!("case {k} is not in shard {i}/{n}"));
    }
    Ok(())
}

/// Read every row of the results file `path` of `plan` (each checked against the plan, as a
/// merge checks it) and give it to `each` with its [`RowInfo`]. A case that appears twice is
/// an error (a merged file holds each case once). Returns the set of cases read. An error of
/// `each` names the file and line.
pub fn for_each_row(
    path: &Path,
    (plan, ids): (&Plan, &CaseIds),
    each: &mut dyn FnMut(&Record, &RowInfo) -> Result<(), String>,
) -> Result<CaseSet, PipelineError> {
    let mut seen = CaseSet::new(plan.len());
    let Some(mut file) = ResultsFile::open(path)? else {
        return Ok(seen);
    };
    let mut parser = file.parser();
    let columns = file.columns.clone();
    let (mut line, mut values, mut scratch) = (String::new(), Vec::new(), String::new());
    while let Some((_, complete)) = file.next_line(&mut line)? {
        if !complete && !line.trim().is_empty() {
            return Err(file.error("the last row is cut short (a run killed while writing it)".into()).into());
        }
        if line.trim().is_empty() {
            continue;
        }
        let record = parser.parse(&line).map_err(|m| file.error(m))?;
        let info = row_info(&record, &columns).map_err(|m| file.error(m))?;
        check_row(&info, (plan, ids, (0, 1)), &mut values, &mut scratch).map_err(|m| file.error(m))?;
        if !seen.insert(info.case_index) {
            let k = info.case_index;
            return Err(file.error(format!(
                "case {k} appears a second time: a file of finished runs holds each case once (`bmac sweep merge` keeps the first copy)"
            ))
            .into());
        }
        each(&record, &info).map_err(|m| file.error(m))?;
    }
    Ok(seen)
}

/// The ranks of a table's rows by case index, for writing rows in case order.
struct RankLookup<'a> {
    table: &'a ObjectiveTable,
    ranks: &'a [u32],
    /// Rows in case order; `None` when the table's rows already are (a fresh run's).
    by_case: Option<Vec<u32>>,
    at: usize,
}

impl<'a> RankLookup<'a> {
    fn new(table: &'a ObjectiveTable, ranks: &'a [u32]) -> RankLookup<'a> {
        let sorted = (1..table.len()).all(|i| table.case(i - 1) <= table.case(i));
        let by_case = (!sorted).then(|| {
            let mut rows: Vec<u32> = (0..table.len() as u32).collect();
            rows.sort_unstable_by_key(|&i| (table.case(i as usize), i));
            rows
        });
        RankLookup { table, ranks, by_case, at: 0 }
    }

    fn row(&self, j: usize) -> usize {
        self.by_case.as_ref().map_or(j, |rows| rows[j] as usize)
    }

    fn found(&self, j: usize, k: u64) -> Option<u32> {
        if j >= self.table.len() {
            return None;
        }
        let i = self.row(j);
        (self.table.case(i) == k && self.ranks[i] > 0).then(|| self.ranks[i])
    }

    /// The rank of case `k`, in any order (binary search).
    fn rank_of(&self, k: u64) -> Option<u32> {
        let (mut lo, mut hi) = (0, self.table.len());
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.table.case(self.row(mid)) < k {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        self.found(lo, k)
    }

    /// The rank of case `k`; cases must be asked for in increasing order.
    fn rank(&mut self, k: u64) -> Option<u32> {
        while self.at < self.table.len() && self.table.case(self.row(self.at)) < k {
            self.at += 1;
        }
        self.found(self.at, k)
    }
}

/// Write `runs` in case order with ranks to `out` atomically (temporary file, then rename),
/// keeping the lines of the `keep` cases. Returns the rows written and the kept lines. With
/// `pool`, `runs` must be one run of strictly increasing cases, rewritten in parallel.
#[allow(clippy::too_many_arguments)]
fn write_ranked(
    out: &Path,
    overwrite: bool,
    runs: &[Run],
    parser: &mut LineParser,
    table: &ObjectiveTable,
    ranks: &[u32],
    keep: &[u64],
    pool: Option<&rayon::ThreadPool>,
) -> Result<(u64, Vec<(u64, String)>), PipelineError> {
    if runs.len() > MAX_RUNS {
        return Err(PipelineError::Usage(format!(
            "the inputs hold {} stretches of rows out of case order (at most {MAX_RUNS}); sort them by case_index first",
            runs.len()
        )));
    }
    let io = |source| WriteError::Io { path: out.to_path_buf(), source };
    let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| -> Result<(u64, Vec<(u64, String)>), PipelineError> {
        let file = File::create(&tmp).map_err(io)?;
        let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
        if parser.format() == FileFormat::Csv {
            w.write_all(parser.columns().csv_header().as_bytes()).map_err(io)?;
        }
        let mut lookup = RankLookup::new(table, ranks);
        let (rows, kept) = match (pool, runs) {
            (Some(pool), [run]) => {
                let rank_at = parser.columns().tail("pareto_rank");
                let format = parser.format();
                let lookup = &lookup;
                pool.install(|| {
                    rewrite_run(run, format, rank_at, &|k| lookup.rank_of(k), &|k| keep.contains(&k), &mut w)
                })?
            }
            _ => merge_runs(runs, parser, |k| lookup.rank(k), |k| keep.contains(&k), &mut w)?,
        };
        let file = w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        if !overwrite && out.exists() {
            return Err(WriteError::Exists(out.to_path_buf()).into());
        }
        std::fs::rename(&tmp, out).map_err(io)?;
        Ok((rows, kept))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The ranked head of `table` with the kept lines parsed into fields.
fn ranked_rows(
    (head, ties): (&Top, &Ties),
    table: &ObjectiveTable,
    kept: &[(u64, String)],
    parser: &mut LineParser,
) -> Result<Vec<RankedRow>, PipelineError> {
    let mut out = Vec::with_capacity(head.rows.len());
    for (j, &i) in head.rows.iter().enumerate() {
        let k = table.case(i);
        let Some((_, line)) = kept.iter().find(|(c, _)| *c == k) else { continue };
        let n = parser.columns().len();
        let record = parser.parse(line).map_err(PipelineError::Usage)?;
        let fields = (0..n).map(|c| record.text(c).into_owned()).collect();
        let rank = (head.ranks[i] > 0).then_some(head.ranks[i]);
        out.push(RankedRow { position: j + 1, rank, score: head.scores[j], fields, tied_with_best: ties.tied[j] });
    }
    Ok(out)
}

/// Run the cases of shard `settings.shard` of `engine`'s plan, writing `settings.out`.
pub fn run_sweep(engine: &Engine, settings: &RunSettings) -> Result<RunSummary, PipelineError> {
    let started = Instant::now();
    let out = &settings.out;
    let partial = partial_path(out);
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

    let shard_cases = if shard_i < plan.len() { (plan.len() - shard_i).div_ceil(shard_n) } else { 0 };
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
    let (rows, kept) = write_ranked(out, true, &runs, &mut parser, &table, &head.ranks, &keep, parallel)?;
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

/// What a merge did.
#[derive(Debug, Clone)]
pub struct MergeSummary {
    /// Input files read (empty ones are skipped).
    pub files: usize,
    /// Rows written.
    pub rows: u64,
    /// Rows dropped as repeats of a case already read.
    pub duplicates: u64,
    /// Cases in the plan.
    pub plan_cases: u64,
    /// The ids of the plan's cases found in no input, in case order.
    pub missing: Vec<(u64, String)>,
    /// The ranking over the union.
    pub ranked: Ranked,
}

/// Settings of [`merge`].
pub struct MergeSettings<'a> {
    /// The plan the shards come from.
    pub plan: &'a Plan,
    /// Its case ids.
    pub ids: &'a CaseIds,
    /// The inputs, in order (the first copy of a case wins).
    pub inputs: &'a [PathBuf],
    /// The output.
    pub out: &'a Path,
    /// Replace an existing output.
    pub force: bool,
    pub objectives: &'a [Objective],
    pub constraints: &'a [Constraint],
    pub rule: &'a SelectRule,
    /// Rows of the ranked table to keep.
    pub top: usize,
}

/// Join shard files of one plan into `out`: every case once, in case order, ranks over the
/// union, and the cases that none holds.
pub fn merge(s: &MergeSettings) -> Result<MergeSummary, PipelineError> {
    if !s.force && s.out.exists() {
        return Err(WriteError::Exists(s.out.to_path_buf()).into());
    }
    if let Some(input) = s.inputs.iter().find(|p| same_file(p, s.out)) {
        return Err(PipelineError::Usage(format!("{} is both an input and the output", input.display())));
    }
    check_writable(s.out, true)?;
    let columns = Columns::for_keys(s.plan.keys());
    let mut table = ObjectiveTable::for_objectives(s.objectives);
    let mut seen = CaseSet::new(s.plan.len());
    let mut runs = Vec::new();
    let mut format: Option<FileFormat> = None;
    let (mut files, mut duplicates) = (0usize, 0u64);
    for path in s.inputs {
        let Some(mut file) = ResultsFile::open(path)? else { continue };
        check_input(path, &file, &columns, &mut format)?;
        let mut scan_settings = Scan {
            plan: Some((s.plan, s.ids, (0, 1))),
            constraints: s.constraints,
            objectives: s.objectives,
            seen: Some(&mut seen),
            every_row: false,
        };
        let scanned = scan(&mut file, &mut table, &mut scan_settings)?;
        if scanned.cut {
            return Err(PipelineError::Usage(format!(
                "{} ends in a line cut short (an unfinished run?); finish it with `bmac sweep run --resume`",
                path.display()
            )));
        }
        runs.extend(scanned.runs);
        duplicates += scanned.duplicates;
        files += 1;
    }
    let format = format.unwrap_or(FileFormat::Csv);
    let (head, ties) = break_ties(&table, top(&table, s.rule, s.top), s.top);
    let keep: Vec<u64> = head.rows.iter().map(|&i| table.case(i)).collect();
    let mut parser = LineParser::new(format, columns.clone());
    let (rows, kept) = write_ranked(s.out, s.force, &runs, &mut parser, &table, &head.ranks, &keep, None)?;
    let mut missing = Vec::new();
    let mut values = Vec::new();
    for k in (0..s.plan.len()).filter(|&k| !seen.contains(k)) {
        s.plan.fill(k, &mut values);
        missing.push((k, s.ids.id_string(&values)));
    }
    let top = ranked_rows((&head, &ties), &table, &kept, &mut parser)?;
    Ok(MergeSummary {
        files,
        rows,
        duplicates,
        plan_cases: s.plan.len(),
        missing,
        ranked: Ranked::new(columns, rows, (&head, &ties), top),
    })
}

/// A merge input must have this sweep's columns and the format of the inputs before it.
fn check_input(
    path: &Path,
    file: &ResultsFile,
    columns: &Columns,
    format: &mut Option<FileFormat>,
) -> Result<(), PipelineError> {
    if file.columns != *columns {
        return Err(PipelineError::Usage(format!(
            "{} has the columns of another sweep (varied keys {}; this sweep varies {})",
            path.display(),
            file.columns.keys().join(", "),
            columns.keys().join(", ")
        )));
    }
    match *format {
        Some(f) if f != file.format => Err(PipelineError::Usage(format!(
            "{} is {}, but the inputs before it are {}: merge files of one format",
            path.display(),
            file.format.name(),
            f.name()
        ))),
        _ => {
            *format = Some(file.format);
            Ok(())
        }
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Rank the rows of a saved results file: feasible rows (status ok, every constraint held,
/// every objective's metric present) by Pareto rank, then by `rule` inside a front, then by
/// case index; the infeasible after them by case index. Keeps the first `top` rows (all rows
/// when `top` is 0).
pub fn rank_file(
    path: &Path,
    objectives: &[Objective],
    constraints: &[Constraint],
    rule: &SelectRule,
    top_k: usize,
) -> Result<Ranked, PipelineError> {
    let Some(mut file) = ResultsFile::open(path)? else {
        return Err(PipelineError::Usage(format!("{} holds no rows", path.display())));
    };
    let mut table = ObjectiveTable::for_objectives(objectives);
    let mut s = Scan { plan: None, constraints, objectives, seen: None, every_row: true };
    let scanned = scan(&mut file, &mut table, &mut s)?;
    let k = if top_k == 0 { table.len() } else { top_k };
    let (head, ties) = break_ties(&table, top(&table, rule, k), k);
    // Second pass: the lines of the head rows, by row number.
    let mut wanted: Vec<(usize, usize)> = head.rows.iter().enumerate().map(|(j, &i)| (i, j)).collect();
    wanted.sort_unstable();
    let mut file = ResultsFile::open(path)?.expect("not empty");
    let mut parser = file.parser();
    let mut line = String::new();
    let mut rows: Vec<Option<RankedRow>> = vec![None; head.rows.len()];
    let (mut row, mut w) = (0usize, 0usize);
    let rank_at = file.columns.tail("pareto_rank");
    while w < wanted.len() {
        let Some((_, complete)) = file.next_line(&mut line)? else { break };
        if !complete || line.trim().is_empty() {
            continue;
        }
        while w < wanted.len() && wanted[w].0 == row {
            let j = wanted[w].1;
            let i = head.rows[j];
            let record = parser.parse(&line).map_err(|m| file.error(m))?;
            let rank = (head.ranks[i] > 0).then_some(head.ranks[i]);
            let mut fields: Vec<String> = (0..file.columns.len()).map(|c| record.text(c).into_owned()).collect();
            fields[rank_at] = rank.map(|r| r.to_string()).unwrap_or_default();
            let tied_with_best = ties.tied[j];
            rows[j] = Some(RankedRow { position: j + 1, rank, score: head.scores[j], fields, tied_with_best });
            w += 1;
        }
        row += 1;
    }
    let top = rows.into_iter().flatten().collect();
    Ok(Ranked::new(file.columns.clone(), scanned.rows, (&head, &ties), top))
}
