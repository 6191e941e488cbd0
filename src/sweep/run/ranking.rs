//! The ranking pass over a results file: the rows scanned and checked, the Pareto ranks and
//! the selection over them, and the file rewritten with its ranks.

use std::fs::File;
use std::io::Write;
use std::path::Path;

use crate::files::atomic::WriteError;
use crate::sweep::case_id::CaseIds;
use crate::sweep::objectives::{first_interval, Constraint, Objective};
use crate::sweep::pareto::ObjectiveTable;
use crate::sweep::results::{
    merge_runs, objective_values, rewrite_run, row_info, CaseSet, Columns, FileFormat, LineParser, ReadError, Record,
    ResultsFile, RowInfo, Run, RunTracker, MAX_RUNS,
};
use crate::sweep::sample::Plan;
use crate::sweep::select::{Ties, Top};
use crate::sweep::spec::ParamValue;

use super::PipelineError;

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

/// How a file is scanned.
pub(super) struct Scan<'a> {
    /// Check each row against the plan: its case_id must be the plan's (and in the shard).
    pub(super) plan: Option<(&'a Plan, &'a CaseIds, (u64, u64))>,
    pub(super) constraints: &'a [Constraint],
    pub(super) objectives: &'a [Objective],
    /// Drop rows of cases already seen.
    pub(super) seen: Option<&'a mut CaseSet>,
    /// Push every row to the table (infeasible ones as absent), not only the feasible.
    pub(super) every_row: bool,
}

#[derive(Debug, Default)]
pub(super) struct Scanned {
    pub(super) runs: Vec<Run>,
    pub(super) rows: u64,
    pub(super) duplicates: u64,
    /// Byte offset after the last complete line.
    pub(super) complete_end: u64,
    /// Whether the last line had no newline (a run killed while writing it).
    pub(super) cut: bool,
}

pub(super) fn scan(file: &mut ResultsFile, table: &mut ObjectiveTable, s: &mut Scan) -> Result<Scanned, ReadError> {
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
pub(super) fn check_row(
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
            return Err(file.error("the last row is cut short (a run killed while writing it)").into());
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
pub(super) struct RankLookup<'a> {
    pub(super) table: &'a ObjectiveTable,
    pub(super) ranks: &'a [u32],
    /// Rows in case order; `None` when the table's rows already are (a fresh run's).
    pub(super) by_case: Option<Vec<u32>>,
    pub(super) at: usize,
}

impl<'a> RankLookup<'a> {
    pub(super) fn new(table: &'a ObjectiveTable, ranks: &'a [u32]) -> RankLookup<'a> {
        let sorted = (1..table.len()).all(|i| table.case(i - 1) <= table.case(i));
        let by_case = (!sorted).then(|| {
            let mut rows: Vec<u32> = (0..table.len() as u32).collect();
            rows.sort_unstable_by_key(|&i| (table.case(i as usize), i));
            rows
        });
        RankLookup { table, ranks, by_case, at: 0 }
    }

    pub(super) fn row(&self, j: usize) -> usize {
        self.by_case.as_ref().map_or(j, |rows| rows[j] as usize)
    }

    pub(super) fn found(&self, j: usize, k: u64) -> Option<u32> {
        if j >= self.table.len() {
            return None;
        }
        let i = self.row(j);
        (self.table.case(i) == k && self.ranks[i] > 0).then(|| self.ranks[i])
    }

    /// The rank of case `k`, in any order (binary search).
    pub(super) fn rank_of(&self, k: u64) -> Option<u32> {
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
    pub(super) fn rank(&mut self, k: u64) -> Option<u32> {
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
pub(super) fn write_ranked(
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
pub(super) fn ranked_rows(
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
        let record = parser.parse(line).map_err(|e| PipelineError::Usage(e.to_string()))?;
        let fields = (0..n).map(|c| record.text(c).into_owned()).collect();
        let rank = (head.ranks[i] > 0).then_some(head.ranks[i]);
        out.push(RankedRow { position: j + 1, rank, score: head.scores[j], fields, tied_with_best: ties.tied[j] });
    }
    Ok(out)
}
