//! Results files: the columns of a sweep's rows, CSV and JSON-lines text, reading rows back
//! with flat memory, and rewriting them in case order with the Pareto ranks filled in.
//!
//! A row is one line in both formats (messages are kept on one line), so a file can be read
//! a line at a time, a killed run's last line is recognised by its missing newline, and a
//! field is replaced in place. The columns, in order:
//!
//! `case_id`, `case_index`, each varied key by its dotted name, the metrics of
//! [`Metric::ALL`] (units in the names; `midplane_travel_max_mm`, the last, was added after the
//! others), then [`TAIL`]: `closes`, `in_window`, `feasible`,
//! `violated`, `pareto_rank`, `fidelity`, `beam_model`, `status`, `message`, `warnings`,
//! `bmac_version`, `design_hash`, `wall_time_s`.
//!
//! Numbers are written in the shortest form that reads back to the same `f64` (ryu), so
//! ranking a file re-read from disk gives the ranks of the run that wrote it. An empty CSV
//! field and a JSON `null` are the same: no value.

use std::borrow::Cow;
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::metrics::{CaseMetrics, Metric};
use super::objectives::{evaluate, Constraint, Objective};
use super::sample::MAX_CASES;

/// The columns after the metrics.
pub const TAIL: [&str; 13] = [
    "closes",
    "in_window",
    "feasible",
    "violated",
    "pareto_rank",
    "fidelity",
    "beam_model",
    "status",
    "message",
    "warnings",
    "bmac_version",
    "design_hash",
    "wall_time_s",
];

/// A results file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// Comma-separated values with a header line.
    Csv,
    /// One JSON object per line, the same fields in the same order.
    Jsonl,
}

impl FileFormat {
    /// The format's name as `--format` takes it.
    pub fn name(self) -> &'static str {
        match self {
            FileFormat::Csv => "csv",
            FileFormat::Jsonl => "jsonl",
        }
    }

    /// The format a file name suggests: `.jsonl` and `.ndjson` are JSON lines, anything else
    /// CSV.
    pub fn from_path(path: &Path) -> FileFormat {
        match path.extension().and_then(|e| e.to_str()) {
            Some("jsonl" | "ndjson") => FileFormat::Jsonl,
            _ => FileFormat::Csv,
        }
    }
}

/// The columns of a results file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// Every column name, in order.
    pub names: Vec<String>,
    keys: usize,
}

impl Columns {
    /// The columns of a sweep over `keys` (dotted names, in parameter order).
    pub fn for_keys<'a>(keys: impl IntoIterator<Item = &'a str>) -> Columns {
        let mut names: Vec<String> = vec!["case_id".into(), "case_index".into()];
        names.extend(keys.into_iter().map(str::to_string));
        let keys = names.len() - 2;
        names.extend(Metric::names().map(str::to_string));
        names.extend(TAIL.iter().map(|s| s.to_string()));
        Columns { names, keys }
    }

    /// The columns named by a file's header (or first JSON line): `case_id`, `case_index`,
    /// the keys, the metrics and [`TAIL`], in that order.
    pub fn from_names(names: Vec<String>) -> Result<Columns, String> {
        let fixed = Metric::ALL.len() + TAIL.len();
        let has = |c: &str| names.iter().any(|n| n == c);
        if has("tip_travel_max_p95_mm") && !has("p_closes_ci95_lo") {
            return Err("a results file of an older bmac: it has no interval columns (`p_closes_ci95_lo`, …, \
                        added with common random numbers); rerun the sweep with this version"
                .into());
        }
        if has("tip_travel_max_p95_mm_ci95_hi") && !has("midplane_travel_max_mm") {
            return Err("a results file of an older bmac: it has no `midplane_travel_max_mm` column (added when the \
                        gap became the clearance to the strip's facing surface, which moved `tip_travel_max_mm` to \
                        the tip's facing corner); rerun the sweep with this version"
                .into());
        }
        if names.len() < 2 + fixed || names[0] != "case_id" || names[1] != "case_index" {
            return Err(format!(
                "not a bmac sweep results file: the columns must start with case_id, case_index (found {})",
                names.iter().take(3).cloned().collect::<Vec<_>>().join(", ")
            ));
        }
        let keys = names.len() - 2 - fixed;
        let expected = Columns::for_keys(names[2..2 + keys].iter().map(String::as_str));
        if let Some(i) = (0..names.len()).find(|&i| names[i] != expected.names[i]) {
            return Err(format!(
                "not a bmac sweep results file: column {} is `{}`, expected `{}`",
                i + 1,
                names[i],
                expected.names[i]
            ));
        }
        Ok(expected)
    }

    /// The number of columns.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no columns (never).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The varied keys, in parameter order.
    pub fn keys(&self) -> &[String] {
        &self.names[2..2 + self.keys]
    }

    /// The position of a metric's column.
    pub fn metric(&self, m: Metric) -> usize {
        2 + self.keys + Metric::ALL.iter().position(|x| *x == m).expect("a metric")
    }

    /// The position of a [`TAIL`] column.
    pub fn tail(&self, name: &str) -> usize {
        2 + self.keys + Metric::ALL.len() + TAIL.iter().position(|x| *x == name).expect("a tail column")
    }

    /// The position of any column.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The CSV header line (with its newline).
    pub fn csv_header(&self) -> String {
        let mut out = String::new();
        for (i, n) in self.names.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            push_csv_text(&mut out, n);
        }
        out.push('\n');
        out
    }
}

/// `text` as one CSV field: quoted when it holds a comma, a quote or a line break.
pub fn push_csv_text(out: &mut String, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&text.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(text);
    }
}

/// [`push_csv_text`] into bytes.
pub fn put_csv_text(out: &mut Vec<u8>, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        out.push(b'"');
        out.extend_from_slice(text.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(text.as_bytes());
    }
}

/// `text` as a JSON string.
pub fn put_json_text(out: &mut Vec<u8>, text: &str) {
    // Writing a string to a Vec cannot fail.
    let _ = serde_json::to_writer(&mut *out, text);
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// Unquoted CSV text, or a JSON number or boolean.
    Plain,
    /// A quoted CSV field (the span is inside the quotes; `""` stands for `"`).
    Quoted,
    /// A JSON string (the span includes the quotes).
    JsonString,
    /// JSON `null`.
    Null,
}

#[derive(Debug, Clone, Copy)]
struct Span {
    start: usize,
    end: usize,
    kind: Kind,
}

/// Splits lines of one results file into fields.
#[derive(Debug, Clone)]
pub struct LineParser {
    format: FileFormat,
    columns: Columns,
    spans: Vec<Span>,
}

/// One parsed line.
#[derive(Debug, Clone, Copy)]
pub struct Record<'a> {
    line: &'a str,
    spans: &'a [Span],
}

impl<'a> Record<'a> {
    /// The text of field `i` ("" for an empty field or `null`).
    pub fn text(&self, i: usize) -> Cow<'a, str> {
        let s = self.spans[i];
        let raw = &self.line[s.start..s.end];
        match s.kind {
            Kind::Plain => Cow::Borrowed(raw),
            Kind::Null => Cow::Borrowed(""),
            Kind::Quoted if raw.contains('"') => Cow::Owned(raw.replace("\"\"", "\"")),
            Kind::Quoted => Cow::Borrowed(raw),
            Kind::JsonString if raw.contains('\\') => {
                Cow::Owned(serde_json::from_str::<String>(raw).unwrap_or_else(|_| raw.to_string()))
            }
            Kind::JsonString => Cow::Borrowed(&raw[1..raw.len() - 1]),
        }
    }

    /// Field `i` as a number; `None` when empty. `Err` names the text.
    pub fn number(&self, i: usize) -> Result<Option<f64>, String> {
        let t = self.text(i);
        if t.is_empty() {
            return Ok(None);
        }
        t.parse::<f64>().map(Some).map_err(|_| format!("`{t}` is not a number"))
    }

    /// The line with field `i` replaced by `text` (written as is: a number, or `null`).
    pub fn with_field(&self, i: usize, text: &str, out: &mut Vec<u8>) {
        let s = self.spans[i];
        out.extend_from_slice(&self.line.as_bytes()[..s.start]);
        out.extend_from_slice(text.as_bytes());
        out.extend_from_slice(&self.line.as_bytes()[s.end..]);
    }
}

impl LineParser {
    /// A parser for rows with `columns`.
    pub fn new(format: FileFormat, columns: Columns) -> LineParser {
        LineParser { format, columns, spans: Vec::new() }
    }

    /// The columns.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// The format.
    pub fn format(&self) -> FileFormat {
        self.format
    }

    /// Split `line` (without its newline). `Err` says what is wrong.
    pub fn parse<'a>(&'a mut self, line: &'a str) -> Result<Record<'a>, String> {
        self.spans.clear();
        match self.format {
            FileFormat::Csv => csv_spans(line, &mut self.spans)?,
            FileFormat::Jsonl => {
                let mut keys = Vec::new();
                json_spans(line, &mut keys, &mut self.spans)?;
                if keys.len() == self.columns.len() {
                    if let Some(i) = (0..keys.len()).find(|&i| line[keys[i].clone()] != self.columns.names[i]) {
                        return Err(format!(
                            "field {} is `{}`, expected `{}`",
                            i + 1,
                            &line[keys[i].clone()],
                            self.columns.names[i]
                        ));
                    }
                }
            }
        }
        if self.spans.len() != self.columns.len() {
            return Err(format!("{} fields, expected {}", self.spans.len(), self.columns.len()));
        }
        Ok(Record { line, spans: &self.spans })
    }
}

/// The case index of a row and the byte span of its field `col` (its text, inside quotes for
/// a quoted CSV field), without splitting the whole line: what rewriting a row with its rank
/// needs.
pub fn locate(format: FileFormat, line: &str, col: usize) -> Result<(u64, usize, usize), String> {
    let index = |t: &str| t.parse::<u64>().map_err(|_| format!("case_index `{t}` is not a whole number"));
    match format {
        FileFormat::Csv => {
            let b = line.as_bytes();
            let (mut i, mut field) = (0usize, 0usize);
            let mut case = None;
            loop {
                let (start, end, next) = if b.get(i) == Some(&b'"') {
                    let mut j = i + 1;
                    loop {
                        match b[j..].iter().position(|&c| c == b'"') {
                            None => return Err("an unterminated quoted field".into()),
                            Some(p) if j + p + 1 < b.len() && b[j + p + 1] == b'"' => j += p + 2,
                            Some(p) => break (i + 1, j + p, j + p + 1),
                        }
                    }
                } else {
                    let end = b[i..].iter().position(|&c| c == b',').map_or(b.len(), |p| i + p);
                    (i, end, end)
                };
                if field == 1 {
                    case = Some(index(&line[start..end])?);
                }
                if field == col {
                    return Ok((case.ok_or("no case_index")?, start, end));
                }
                if next >= b.len() {
                    return Err(format!("{} fields, expected more than {col}", field + 1));
                }
                i = next + 1;
                field += 1;
            }
        }
        FileFormat::Jsonl => {
            let value = |key: &str| -> Result<(usize, usize), String> {
                let at = line.find(key).ok_or_else(|| format!("no {key}"))? + key.len();
                let rest = &line.as_bytes()[at..];
                let skip = rest.iter().take_while(|c| c.is_ascii_whitespace()).count();
                let len = rest[skip..]
                    .iter()
                    .position(|&c| c == b',' || c == b'}' || c.is_ascii_whitespace())
                    .unwrap_or(rest.len() - skip);
                Ok((at + skip, at + skip + len))
            };
            let (a, b) = value("\"case_index\":")?;
            let (start, end) = value("\"pareto_rank\":")?;
            debug_assert!(col > 1);
            Ok((index(&line[a..b])?, start, end))
        }
    }
}

/// The fields of a CSV line.
fn csv_spans(line: &str, spans: &mut Vec<Span>) -> Result<(), String> {
    let b = line.as_bytes();
    let mut i = 0;
    loop {
        if i < b.len() && b[i] == b'"' {
            let start = i + 1;
            let mut j = start;
            loop {
                match b[j..].iter().position(|&c| c == b'"') {
                    None => return Err("an unterminated quoted field".into()),
                    Some(p) => {
                        j += p;
                        if j + 1 < b.len() && b[j + 1] == b'"' {
                            j += 2;
                        } else {
                            break;
                        }
                    }
                }
            }
            spans.push(Span { start, end: j, kind: Kind::Quoted });
            i = j + 1;
            if i < b.len() && b[i] != b',' {
                return Err("text after a quoted field".into());
            }
        } else {
            let start = i;
            let end = b[i..].iter().position(|&c| c == b',').map_or(b.len(), |p| i + p);
            spans.push(Span { start, end, kind: Kind::Plain });
            i = end;
        }
        if i >= b.len() {
            return Ok(());
        }
        i += 1;
    }
}

/// The first index at or after `i` that is not ASCII whitespace.
fn skip_whitespace(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// `b[i]` is a string's opening quote: the index after its closing one.
fn string_end(b: &[u8], i: usize) -> Result<usize, String> {
    let mut j = i + 1;
    while j < b.len() {
        match b[j] {
            b'\\' => j += 2,
            b'"' => return Ok(j + 1),
            _ => j += 1,
        }
    }
    Err("an unterminated string".into())
}

/// The keys and values of a flat JSON object on one line.
fn json_spans(line: &str, keys: &mut Vec<std::ops::Range<usize>>, spans: &mut Vec<Span>) -> Result<(), String> {
    let b = line.as_bytes();
    let skip = |i: usize| skip_whitespace(b, i);
    let string_end = |i: usize| string_end(b, i);
    let mut i = skip(0);
    if b.get(i) != Some(&b'{') {
        return Err("not a JSON object".into());
    }
    i = skip(i + 1);
    if b.get(i) == Some(&b'}') {
        return Ok(());
    }
    loop {
        if b.get(i) != Some(&b'"') {
            return Err(format!("expected a key at byte {}", i + 1));
        }
        let end = string_end(i)?;
        keys.push(i + 1..end - 1);
        i = skip(end);
        if b.get(i) != Some(&b':') {
            return Err(format!("expected `:` at byte {}", i + 1));
        }
        i = skip(i + 1);
        let (end, kind) = match b.get(i) {
            Some(b'"') => (string_end(i)?, Kind::JsonString),
            Some(b'{' | b'[') => return Err("nested values are not part of a results row".into()),
            Some(_) => {
                let end = b[i..]
                    .iter()
                    .position(|&c| c == b',' || c == b'}' || c.is_ascii_whitespace())
                    .map_or(b.len(), |p| i + p);
                let kind = if &line[i..end] == "null" { Kind::Null } else { Kind::Plain };
                (end, kind)
            }
            None => return Err("a key without a value".into()),
        };
        spans.push(Span { start: i, end, kind });
        i = skip(end);
        match b.get(i) {
            Some(b',') => i = skip(i + 1),
            Some(b'}') => return Ok(()),
            _ => return Err(format!("expected `,` or `}}` at byte {}", i + 1)),
        }
    }
}

/// Why a results file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ReadError {
    /// The file.
    pub path: String,
    /// The line, 1-based, if the error is on one.
    pub line: Option<u64>,
    /// What is wrong.
    pub message: String,
}

/// A results file open for reading a line at a time.
pub struct ResultsFile {
    /// Where it is.
    pub path: PathBuf,
    /// Its format (from its first byte: `{` is JSON lines).
    pub format: FileFormat,
    /// Its columns.
    pub columns: Columns,
    /// Byte offset of the first row.
    pub data_start: u64,
    reader: BufReader<File>,
    offset: u64,
    line_no: u64,
}

impl ResultsFile {
    /// Open `path` and read its columns. `Ok(None)` for an empty file (a run killed before
    /// its first line).
    pub fn open(path: &Path) -> Result<Option<ResultsFile>, ReadError> {
        let err = |line: Option<u64>, message: String| ReadError { path: path.display().to_string(), line, message };
        let file = File::open(path).map_err(|e| err(None, format!("cannot read: {e}")))?;
        let mut reader = BufReader::with_capacity(1 << 16, file);
        let mut first = String::new();
        let n = reader.read_line(&mut first).map_err(|e| err(Some(1), format!("cannot read: {e}")))?;
        if n == 0 || !first.ends_with('\n') {
            // Empty, or a first line cut short by a kill.
            return Ok(None);
        }
        let text = first.trim_end_matches(['\n', '\r']);
        let (format, columns, data_start) = header(text, n as u64).map_err(|m| err(Some(1), m))?;
        reader.seek(SeekFrom::Start(data_start)).map_err(|e| err(None, format!("cannot read: {e}")))?;
        Ok(Some(ResultsFile {
            path: path.to_path_buf(),
            format,
            columns,
            data_start,
            reader,
            offset: data_start,
            line_no: if data_start == 0 { 0 } else { 1 },
        }))
    }

    /// A parser for this file's rows.
    pub fn parser(&self) -> LineParser {
        LineParser::new(self.format, self.columns.clone())
    }

    /// Read the next row into `buf` (without its line break). Returns the row's byte offset
    /// and whether it ended with a newline, or `None` at the end.
    pub fn next_line(&mut self, buf: &mut String) -> Result<Option<(u64, bool)>, ReadError> {
        buf.clear();
        let at = self.offset;
        let n = self.reader.read_line(buf).map_err(|e| self.error(format!("cannot read: {e}")))?;
        if n == 0 {
            return Ok(None);
        }
        self.offset += n as u64;
        self.line_no += 1;
        let complete = buf.ends_with('\n');
        while buf.ends_with(['\n', '\r']) {
            buf.pop();
        }
        Ok(Some((at, complete)))
    }

    /// The byte offset after the last row read.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// The 1-based line number of the last row read.
    pub fn line_no(&self) -> u64 {
        self.line_no
    }

    /// An error on the last line read.
    pub fn error(&self, message: String) -> ReadError {
        ReadError { path: self.path.display().to_string(), line: Some(self.line_no), message }
    }
}

/// A results file's format, columns and the byte offset of its first row, from its first line
/// `text` (of `len` bytes with its line break): a JSON object begins a JSON Lines file, whose
/// first line is a row; anything else is a CSV header.
fn header(text: &str, len: u64) -> Result<(FileFormat, Columns, u64), String> {
    if text.trim_start().starts_with('{') {
        let mut keys = Vec::new();
        let mut spans = Vec::new();
        json_spans(text, &mut keys, &mut spans)?;
        let names = keys.into_iter().map(|k| text[k].to_string()).collect();
        Ok((FileFormat::Jsonl, Columns::from_names(names)?, 0))
    } else {
        let mut spans = Vec::new();
        csv_spans(text, &mut spans)?;
        let names =
            spans.iter().map(|s| Record { line: text, spans: std::slice::from_ref(s) }.text(0).into_owned()).collect();
        Ok((FileFormat::Csv, Columns::from_names(names)?, len))
    }
}

/// The fields every reader of results needs from a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowInfo {
    /// The case's index in its plan.
    pub case_index: u64,
    /// The case id, as 16 hex digits.
    pub case_id: [u8; 16],
    /// Whether the run's status is `ok`.
    pub ok: bool,
    /// The metrics.
    pub metrics: CaseMetrics,
    /// The `feasible` column.
    pub feasible: bool,
}

/// Read the fields of [`RowInfo`] from a record.
pub fn row_info(record: &Record, columns: &Columns) -> Result<RowInfo, String> {
    let id = record.text(0);
    let case_id: [u8; 16] = id
        .as_bytes()
        .try_into()
        .ok()
        .filter(|b: &[u8; 16]| b.iter().all(u8::is_ascii_hexdigit))
        .ok_or_else(|| format!("case_id `{id}` is not 16 hex digits"))?;
    let index = record.text(1);
    let case_index = index.parse::<u64>().map_err(|_| format!("case_index `{index}` is not a whole number"))?;
    if case_index >= MAX_CASES {
        return Err(format!("case_index {case_index} is beyond the largest plan ({MAX_CASES} cases)"));
    }
    let mut metrics = CaseMetrics::default();
    for m in Metric::ALL {
        let v = record.number(columns.metric(m)).map_err(|e| format!("{}: {e}", m.name()))?;
        metrics.set(m, v);
    }
    let ok = record.text(columns.tail("status")) == "ok";
    let feasible = record.text(columns.tail("feasible")) == "true";
    Ok(RowInfo { case_index, case_id, ok, metrics, feasible })
}

/// The objective values of a row for ranking, or `None` when it is infeasible: its run
/// failed, a constraint is violated, or an objective's metric is missing. The same rule the
/// run applied when it wrote the `feasible` column.
pub fn objective_values(
    ok: bool,
    metrics: &CaseMetrics,
    constraints: &[Constraint],
    objectives: &[Objective],
    out: &mut Vec<f64>,
) -> bool {
    if !ok || !evaluate(constraints, objectives, metrics).feasible {
        return false;
    }
    out.extend(objectives.iter().map(|o| metrics.get(o.metric).expect("feasible")));
    true
}

/// A set of case indices, one bit each.
#[derive(Debug, Clone, Default)]
pub struct CaseSet {
    words: Vec<u64>,
}

impl CaseSet {
    /// An empty set for cases `0 … n − 1`.
    pub fn new(n: u64) -> CaseSet {
        CaseSet { words: vec![0; n.div_ceil(64) as usize] }
    }

    /// Whether `k` is in the set.
    pub fn contains(&self, k: u64) -> bool {
        self.words.get((k / 64) as usize).is_some_and(|w| w >> (k % 64) & 1 == 1)
    }

    /// Add `k`; returns whether it was new.
    pub fn insert(&mut self, k: u64) -> bool {
        let w = &mut self.words[(k / 64) as usize];
        let bit = 1u64 << (k % 64);
        let new = *w & bit == 0;
        *w |= bit;
        new
    }

    /// The number of cases in the set.
    pub fn count(&self) -> u64 {
        self.words.iter().map(|w| u64::from(w.count_ones())).sum()
    }
}

/// A stretch of a file whose rows are in increasing case order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Run {
    /// The file.
    pub path: PathBuf,
    /// Byte offset of its first row.
    pub start: u64,
    /// Byte offset after its last row.
    pub end: u64,
}

/// Splits a file's rows into [`Run`]s as they are read.
#[derive(Debug, Clone)]
pub struct RunTracker {
    path: PathBuf,
    runs: Vec<Run>,
    last: Option<u64>,
}

impl RunTracker {
    /// A tracker for the rows of `path`.
    pub fn new(path: &Path) -> RunTracker {
        RunTracker { path: path.to_path_buf(), runs: Vec::new(), last: None }
    }

    /// Note the row of case `case` at bytes `start..end`.
    pub fn row(&mut self, case: u64, start: u64, end: u64) {
        match (self.last, self.runs.last_mut()) {
            (Some(prev), Some(run)) if case >= prev && run.end == start => run.end = end,
            _ => self.runs.push(Run { path: self.path.clone(), start, end }),
        }
        self.last = Some(case);
    }

    /// The runs found.
    pub fn finish(self) -> Vec<Run> {
        self.runs
    }
}

/// The most sorted runs [`merge_runs`] reads at once.
pub const MAX_RUNS: usize = 256;

struct Cursor {
    reader: BufReader<std::io::Take<File>>,
    line: String,
    case: u64,
    /// The span of the rank field in `line`.
    rank: (usize, usize),
    done: bool,
}

impl Cursor {
    fn open(run: &Run) -> Result<Self, ReadError> {
        let err = |message: String| ReadError { path: run.path.display().to_string(), line: None, message };
        let mut f = File::open(&run.path).map_err(|e| err(format!("cannot read: {e}")))?;
        f.seek(SeekFrom::Start(run.start)).map_err(|e| err(format!("cannot read: {e}")))?;
        Ok(Cursor {
            reader: BufReader::with_capacity(1 << 16, f.take(run.end - run.start)),
            line: String::new(),
            case: 0,
            rank: (0, 0),
            done: false,
        })
    }

    /// Read the next row of `run`, with its case and the span of its rank field.
    fn advance(&mut self, run: &Run, format: FileFormat, rank_at: usize) -> Result<(), ReadError> {
        let err = |message: String| ReadError { path: run.path.display().to_string(), line: None, message };
        self.line.clear();
        let n = self.reader.read_line(&mut self.line).map_err(|e| err(format!("cannot read: {e}")))?;
        if n == 0 {
            self.done = true;
            return Ok(());
        }
        while self.line.ends_with(['\n', '\r']) {
            self.line.pop();
        }
        let (case, start, end) = locate(format, &self.line, rank_at).map_err(err)?;
        (self.case, self.rank) = (case, (start, end));
        Ok(())
    }
}

/// Write the rows of `runs` to `out` in case order, each case once (the first run holding it
/// wins; later copies are dropped), with the `pareto_rank` field from `rank` (called in
/// increasing case order). Returns the number of rows written, and the rows (as written) of
/// the cases `keep` asks for. Each line is located (its case index and rank field), not split
/// whole: the rows were checked when they were first read.
pub fn merge_runs(
    runs: &[Run],
    parser: &mut LineParser,
    mut rank: impl FnMut(u64) -> Option<u32>,
    mut keep: impl FnMut(u64) -> bool,
    out: &mut impl Write,
) -> Result<(u64, Vec<(u64, String)>), ReadError> {
    assert!(runs.len() <= MAX_RUNS, "at most {MAX_RUNS} runs");
    let format = parser.format();
    let rank_at = parser.columns().tail("pareto_rank");
    let mut cursors: Vec<Cursor> = runs.iter().map(Cursor::open).collect::<Result<_, _>>()?;
    for (c, run) in cursors.iter_mut().zip(runs) {
        c.advance(run, format, rank_at)?;
    }
    let null = if format == FileFormat::Jsonl { "null" } else { "" };
    let mut last: Option<u64> = None;
    let mut written = 0u64;
    let mut kept = Vec::new();
    let io = |e: std::io::Error| ReadError { path: "output".into(), line: None, message: format!("cannot write: {e}") };
    let mut number = String::new();
    while let Some(j) = (0..cursors.len()).filter(|&j| !cursors[j].done).min_by_key(|&j| (cursors[j].case, j)) {
        let c = &cursors[j];
        if last != Some(c.case) {
            last = Some(c.case);
            number.clear();
            match rank(c.case) {
                Some(r) => {
                    use std::fmt::Write as _;
                    let _ = write!(number, "{r}");
                }
                None => number.push_str(null),
            }
            let (head, tail) = (&c.line[..c.rank.0], &c.line[c.rank.1..]);
            [head.as_bytes(), number.as_bytes(), tail.as_bytes(), b"\n"]
                .iter()
                .try_for_each(|piece| out.write_all(piece))
                .map_err(io)?;
            if keep(c.case) {
                kept.push((c.case, format!("{head}{number}{tail}")));
            }
            written += 1;
        }
        cursors[j].advance(&runs[j], format, rank_at)?;
    }
    Ok((written, kept))
}

/// A rewritten piece of a run: its bytes, its rows, and the kept rows.
type Rewritten = (Vec<u8>, u64, Vec<(u64, String)>);

/// Rewrite one run whose cases strictly increase (rows this process wrote) with their
/// ranks, like [`merge_runs`], transforming chunks of lines in parallel in the current rayon
/// pool and writing them in order. `rank` and `keep` are called from any worker thread.
pub fn rewrite_run(
    run: &Run,
    format: FileFormat,
    rank_at: usize,
    rank: &(dyn Fn(u64) -> Option<u32> + Sync),
    keep: &(dyn Fn(u64) -> bool + Sync),
    out: &mut impl Write,
) -> Result<(u64, Vec<(u64, String)>), ReadError> {
    use rayon::prelude::*;
    let err = |message: String| ReadError { path: run.path.display().to_string(), line: None, message };
    let io = |e: std::io::Error| ReadError { path: "output".into(), line: None, message: format!("cannot write: {e}") };
    let mut f = File::open(&run.path).map_err(|e| err(format!("cannot read: {e}")))?;
    f.seek(SeekFrom::Start(run.start)).map_err(|e| err(format!("cannot read: {e}")))?;
    let mut f = f.take(run.end - run.start);
    const CHUNK: usize = 2 << 20;
    let pieces = rayon::current_num_threads() * 4;
    let mut buf: Vec<u8> = Vec::with_capacity(CHUNK + 4096);
    let (mut rows, mut kept) = (0u64, Vec::new());
    loop {
        // Fill the buffer (after the partial line left from the last chunk).
        let before = buf.len();
        (&mut f)
            .take((CHUNK - before.min(CHUNK)) as u64)
            .read_to_end(&mut buf)
            .map_err(|e| err(format!("cannot read: {e}")))?;
        if buf.is_empty() {
            break;
        }
        let eof = buf.len() == before;
        let end = match buf.iter().rposition(|&b| b == b'\n') {
            Some(p) => p + 1,
            None if eof => buf.len(),
            None => continue,
        };
        let text = std::str::from_utf8(&buf[..end]).map_err(|e| err(format!("not UTF-8: {e}")))?;
        let cuts = line_cuts(text, pieces);
        let ranked = RankLines { format, rank_at, rank, keep };
        let parts: Vec<Result<Rewritten, String>> =
            cuts.par_windows(2).map(|w| ranked.rewrite(&text[w[0]..w[1]])).collect();
        for part in parts {
            let (bytes, n, k) = part.map_err(err)?;
            out.write_all(&bytes).map_err(io)?;
            rows += n;
            kept.extend(k);
        }
        buf.drain(..end);
        if eof && buf.is_empty() {
            break;
        }
    }
    Ok((rows, kept))
}

/// Cuts of `text` at line boundaries into about `pieces` parts: `[0, …, text.len()]`.
fn line_cuts(text: &str, pieces: usize) -> Vec<usize> {
    let mut cuts = vec![0usize];
    let step = text.len().div_ceil(pieces).max(1);
    while let Some(&last) = cuts.last() {
        if last >= text.len() {
            break;
        }
        let at = (last + step).min(text.len());
        let next = text.as_bytes()[at..].iter().position(|&b| b == b'\n').map_or(text.len(), |p| at + p + 1);
        cuts.push(next);
    }
    cuts
}

/// Writes each row's rank into its rank field.
struct RankLines<'a> {
    format: FileFormat,
    rank_at: usize,
    rank: &'a (dyn Fn(u64) -> Option<u32> + Sync),
    keep: &'a (dyn Fn(u64) -> bool + Sync),
}

impl RankLines<'_> {
    /// The rows of `part` with their ranks, the row count, and the kept rows.
    fn rewrite(&self, part: &str) -> Result<Rewritten, String> {
        let null = if self.format == FileFormat::Jsonl { "null" } else { "" };
        let mut out = Vec::with_capacity(part.len() + part.len() / 32);
        let (mut n, mut kept) = (0u64, Vec::new());
        for line in part.split_terminator('\n') {
            let line = line.strip_suffix('\r').unwrap_or(line);
            let (case, a, b) = locate(self.format, line, self.rank_at)?;
            let start = out.len();
            out.extend_from_slice(&line.as_bytes()[..a]);
            match (self.rank)(case) {
                Some(r) => put_whole(&mut out, r.into()),
                None => out.extend_from_slice(null.as_bytes()),
            }
            out.extend_from_slice(&line.as_bytes()[b..]);
            if (self.keep)(case) {
                kept.push((case, String::from_utf8_lossy(&out[start..]).into_owned()));
            }
            out.push(b'\n');
            n += 1;
        }
        Ok((out, n, kept))
    }
}

/// Append the decimal digits of `n`.
pub fn put_whole(out: &mut Vec<u8>, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// Read `path` whole into a string (small files: headers, plans in tests).
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let mut s = String::new();
    File::open(path)?.read_to_string(&mut s)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols() -> Columns {
        Columns::for_keys(["strip.length_mm", "paper.grade"])
    }

    #[test]
    fn whole_numbers_are_their_decimal_digits() {
        for n in [0u64, 7, 10, 99, 100, 1234567, u64::MAX] {
            let mut out = b"x".to_vec();
            put_whole(&mut out, n);
            assert_eq!(out, format!("x{n}").into_bytes());
        }
    }

    #[test]
    fn csv_fields_and_quotes() {
        let mut spans = Vec::new();
        csv_spans("a,\"b,c\",,\"d\"\"e\",", &mut spans).unwrap();
        let line = "a,\"b,c\",,\"d\"\"e\",";
        let r = Record { line, spans: &spans };
        let texts: Vec<String> = (0..spans.len()).map(|i| r.text(i).into_owned()).collect();
        assert_eq!(texts, ["a", "b,c", "", "d\"e", ""]);
        assert!(csv_spans("\"open", &mut Vec::new()).is_err());
    }

    #[test]
    fn json_fields() {
        let line = r#"{"a":1.5,"b":"x\"y","c":null, "d":true}"#;
        let (mut keys, mut spans) = (Vec::new(), Vec::new());
        json_spans(line, &mut keys, &mut spans).unwrap();
        let names: Vec<&str> = keys.iter().map(|k| &line[k.clone()]).collect();
        assert_eq!(names, ["a", "b", "c", "d"]);
        let r = Record { line, spans: &spans };
        let texts: Vec<String> = (0..4).map(|i| r.text(i).into_owned()).collect();
        assert_eq!(texts, ["1.5", "x\"y", "", "true"]);
        let mut out = Vec::new();
        r.with_field(2, "7", &mut out);
        assert_eq!(String::from_utf8(out).unwrap(), r#"{"a":1.5,"b":"x\"y","c":7, "d":true}"#);
    }

    #[test]
    fn locating_the_rank_field() {
        let line = "abc,17,\"x,\"\"y\",,5";
        assert_eq!(locate(FileFormat::Csv, line, 3), Ok((17, 15, 15)));
        assert_eq!(locate(FileFormat::Csv, line, 2).map(|(c, a, b)| (c, &line[a..b])), Ok((17, "x,\"\"y")));
        assert!(locate(FileFormat::Csv, line, 9).is_err());
        let json = r#"{"case_id":"x","case_index":4,"pareto_rank":null,"a":1}"#;
        let (c, a, b) = locate(FileFormat::Jsonl, json, 2).unwrap();
        assert_eq!((c, &json[a..b]), (4, "null"));
    }

    #[test]
    fn columns_round_trip() {
        let c = cols();
        assert_eq!(Columns::from_names(c.names.clone()).unwrap(), c);
        assert_eq!(c.keys(), ["strip.length_mm", "paper.grade"]);
        assert_eq!(c.names[c.metric(Metric::ActuationTimeS)], "actuation_time_s");
        assert_eq!(c.names[c.tail("wall_time_s")], "wall_time_s");
        let mut bad = c.names.clone();
        bad.swap(4, 5);
        assert!(Columns::from_names(bad).is_err());
        // A file written before `midplane_travel_max_mm` (its `tip_travel_max_mm` is the
        // mid-plane's) is refused with the reason, not misread by one column.
        let mut old = c.names.clone();
        old.retain(|n| n != "midplane_travel_max_mm");
        let e = Columns::from_names(old).unwrap_err();
        assert!(e.contains("older bmac") && e.contains("midplane_travel_max_mm"), "{e}");
        assert_eq!(c.names[c.metric(Metric::MidplaneTravelMaxMm) + 1], "closes");
    }

    #[test]
    fn case_sets() {
        let mut s = CaseSet::new(130);
        assert!(s.insert(0) && s.insert(129) && !s.insert(129));
        assert!(s.contains(129) && !s.contains(64) && !s.contains(1000));
        assert_eq!(s.count(), 2);
    }

    #[test]
    fn runs_split_where_the_order_falls() {
        let mut t = RunTracker::new(Path::new("x"));
        for (case, start) in [(0, 10), (2, 20), (2, 30), (1, 40), (5, 50)] {
            t.row(case, start, start + 10);
        }
        let runs = t.finish();
        assert_eq!(runs.iter().map(|r| (r.start, r.end)).collect::<Vec<_>>(), [(10, 40), (40, 60)]);
    }
}
