//! `sweep merge` and `sweep rank` on files: shard results joined with repeated cases dropped
//! and the plan's missing cases listed, and a saved file re-ranked.

use std::path::{Path, PathBuf};

use crate::files::atomic::{check_writable, WriteError};
use crate::sweep::case_id::CaseIds;
use crate::sweep::objectives::{Constraint, Objective};
use crate::sweep::pareto::ObjectiveTable;
use crate::sweep::results::{CaseSet, Columns, FileFormat, LineParser, ResultsFile};
use crate::sweep::sample::Plan;
use crate::sweep::select::{break_ties, top};
use crate::sweep::spec::SelectRule;

use super::{ranked_rows, scan, write_ranked, PipelineError, Ranked, RankedRow, Scan};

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
pub(super) fn check_input(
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

pub(super) fn same_file(a: &Path, b: &Path) -> bool {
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
