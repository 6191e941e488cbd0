//! One row: its fields split (CSV by `csv_core`, the `csv` crate's reader, and JSON by
//! `serde_json`), its text and numbers, and the fields every reader of results needs.
//!
//! A field is kept as its byte span in the line, so that one field (the rank) can be replaced
//! in place and the rest copied as written.

use std::borrow::Cow;
use std::ops::Range;

use csv_core::{ReadFieldResult, ReadRecordResult};
use serde::de::{DeserializeSeed, Deserializer, Error as _, MapAccess, Visitor};
use serde_json::value::RawValue;

use super::columns::{Columns, FileFormat};
use crate::sweep::metrics::{CaseMetrics, Metric};
use crate::sweep::objectives::{evaluate, Constraint, Objective};
use crate::sweep::sample::MAX_CASES;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// A quoted CSV field: its text is unescaped in the splitter's buffer.
    Quoted,
    /// An unquoted CSV field, or a JSON number or boolean: its text is its span.
    Plain,
    /// A JSON string (the span includes the quotes).
    JsonString,
    /// JSON `null`.
    Null,
}

#[derive(Debug, Clone, Copy)]
struct Span {
    /// The field's bytes in the line: inside the quotes of a quoted CSV field, with the quotes
    /// of a JSON string.
    start: usize,
    end: usize,
    /// A CSV field's unescaped text in the splitter's buffer.
    text: (usize, usize),
    kind: Kind,
}

/// Why a line is not a results row, or a header not a results file's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RowError {
    /// Not JSON, or not a flat object (serde_json's words).
    #[error("{0}")]
    Json(String),
    /// A line break that ends the row before its line does.
    #[error("a line break inside a row at byte {0}")]
    LineBreak(usize),
    /// A row's fields longer than the line (never, for a line CSV can read).
    #[error("a row longer than its line")]
    TooLong,
    /// Too few or too many fields.
    #[error("{found} fields, expected {expected}")]
    FieldCount {
        /// The fields found.
        found: usize,
        /// The columns.
        expected: usize,
    },
    /// Fewer fields than the one looked for.
    #[error("{found} fields, expected more than {column}")]
    TooFewFields {
        /// The fields found.
        found: usize,
        /// The field looked for (0-based).
        column: usize,
    },
    /// A JSON row whose key is not the column's name.
    #[error("field {field} is `{found}`, expected `{expected}`")]
    Key {
        /// The field, 1-based.
        field: usize,
        /// Its key.
        found: String,
        /// The column's name.
        expected: String,
    },
    /// A case index that is not a whole number.
    #[error("case_index `{0}` is not a whole number")]
    CaseIndex(String),
    /// A case index beyond any plan.
    #[error("case_index {0} is beyond the largest plan ({MAX_CASES} cases)")]
    CaseBeyond(u64),
    /// A case id that is not 16 hex digits.
    #[error("case_id `{0}` is not 16 hex digits")]
    CaseId(String),
    /// A metric's field that is not a number.
    #[error("{metric}: `{text}` is not a number")]
    NotANumber {
        /// The column.
        metric: String,
        /// Its text.
        text: String,
    },
    /// A header of an older bmac, or not of a results file (the reason in words).
    #[error("{0}")]
    Header(String),
}

/// Splits lines of one format into fields, keeping each field's span. Holds its buffers
/// across lines.
#[derive(Debug, Clone)]
pub struct Splitter {
    format: FileFormat,
    csv: csv_core::Reader,
    spans: Vec<Span>,
    keys: Vec<Range<usize>>,
    text: Vec<u8>,
    ends: Vec<usize>,
}

impl Splitter {
    /// A splitter for lines of `format`.
    pub fn new(format: FileFormat) -> Splitter {
        Splitter {
            format,
            csv: csv_core::Reader::new(),
            spans: Vec::new(),
            keys: Vec::new(),
            text: Vec::new(),
            ends: Vec::new(),
        }
    }

    /// Split `line` (without its line break) into at most `limit` fields (CSV; a JSON line is
    /// split whole).
    fn split(&mut self, line: &str, limit: usize) -> Result<(), RowError> {
        self.spans.clear();
        self.keys.clear();
        match self.format {
            FileFormat::Csv => self.split_csv(line, limit),
            FileFormat::Jsonl => {
                let fields = JsonFields { line, keys: &mut self.keys, spans: &mut self.spans };
                let mut de = serde_json::Deserializer::from_str(line);
                fields.deserialize(&mut de).and_then(|()| de.end()).map_err(|e| RowError::Json(e.to_string()))
            }
        }
    }

    /// Split a CSV line. A line without quotes (almost every row) is read whole by
    /// `read_record`, and its fields' spans are its unescaped ends; a line with quotes is read
    /// a field at a time, which gives each field's span in the line.
    fn split_csv(&mut self, line: &str, limit: usize) -> Result<(), RowError> {
        let b = line.as_bytes();
        self.csv.reset();
        // The unescaped text is never longer than the line, nor are there more fields than
        // bytes and one.
        if self.text.len() < b.len() + 1 {
            self.text.resize(b.len() + 1, 0);
            self.ends.resize(b.len() + 1, 0);
        }
        if b.contains(&b'"') {
            return self.split_quoted(b, limit);
        }
        let (mut pos, mut fields) = (0, 0);
        loop {
            let (res, nin, _, nend) = self.csv.read_record(&b[pos..], &mut self.text, &mut self.ends[fields..]);
            (pos, fields) = (pos + nin, fields + nend);
            match res {
                ReadRecordResult::InputEmpty => continue,
                ReadRecordResult::Record if pos < b.len() => return Err(RowError::LineBreak(pos)),
                ReadRecordResult::Record | ReadRecordResult::End => break,
                ReadRecordResult::OutputFull | ReadRecordResult::OutputEndsFull => return Err(RowError::TooLong),
            }
        }
        let mut start = 0;
        for (j, &end) in self.ends[..fields].iter().enumerate() {
            let span = (start, end);
            self.spans.push(Span { start: start + j, end: end + j, text: span, kind: Kind::Plain });
            start = end;
        }
        Ok(())
    }

    /// Split a CSV line with quotes a field at a time, each field's span read from the bytes
    /// it took.
    fn split_quoted(&mut self, b: &[u8], limit: usize) -> Result<(), RowError> {
        let (mut pos, mut used) = (0, 0);
        while self.spans.len() < limit {
            let (start, text_start) = (pos, used);
            let ended = loop {
                let (res, nin, nout) = self.csv.read_field(&b[pos..], &mut self.text[used..]);
                (pos, used) = (pos + nin, used + nout);
                match res {
                    ReadFieldResult::InputEmpty => continue,
                    ReadFieldResult::OutputFull => return Err(RowError::TooLong),
                    ReadFieldResult::Field { record_end } => break record_end,
                    ReadFieldResult::End => return Ok(()),
                }
            };
            if ended && pos < b.len() {
                return Err(RowError::LineBreak(pos));
            }
            let mut raw = start..if ended { pos } else { pos - 1 };
            let mut kind = Kind::Plain;
            if b.get(raw.start) == Some(&b'"') {
                kind = Kind::Quoted;
                if raw.len() >= 2 && b[raw.end - 1] == b'"' {
                    raw = raw.start + 1..raw.end - 1;
                }
            }
            self.spans.push(Span { start: raw.start, end: raw.end, text: (text_start, used), kind });
            if ended {
                break;
            }
        }
        Ok(())
    }

    /// The case index of a row and the byte span of its field `col` (its text, inside quotes
    /// for a quoted CSV field), splitting no further than that field: what rewriting a row
    /// with its rank needs.
    pub fn locate(&mut self, line: &str, col: usize) -> Result<(u64, usize, usize), RowError> {
        self.split(line, col + 1)?;
        if self.spans.len() <= col.max(1) {
            return Err(RowError::TooFewFields { found: self.spans.len(), column: col });
        }
        let record = Record { line, spans: &self.spans, text: &self.text };
        let index = record.text(1);
        let case = index.parse::<u64>().map_err(|_| RowError::CaseIndex(index.into_owned()))?;
        Ok((case, self.spans[col].start, self.spans[col].end))
    }

    /// Split `line` whole.
    pub fn fields<'a>(&'a mut self, line: &'a str) -> Result<Record<'a>, RowError> {
        self.split(line, usize::MAX)?;
        Ok(Record { line, spans: &self.spans, text: &self.text })
    }

    /// The names a first line gives: a CSV header's fields, or a JSON row's keys.
    pub fn names(&mut self, line: &str) -> Result<Vec<String>, RowError> {
        self.split(line, usize::MAX)?;
        Ok(match self.format {
            FileFormat::Jsonl => self.keys.iter().map(|k| line[k.clone()].to_string()).collect(),
            FileFormat::Csv => {
                let record = Record { line, spans: &self.spans, text: &self.text };
                (0..self.spans.len()).map(|i| record.text(i).into_owned()).collect()
            }
        })
    }
}

/// The byte offset of `part`, a slice of `line`, in `line`.
fn offset_in(line: &str, part: &str) -> usize {
    part.as_ptr() as usize - line.as_ptr() as usize
}

/// Collects the keys and value spans of a flat JSON object, borrowing from its line.
struct JsonFields<'s, 'a> {
    line: &'a str,
    keys: &'s mut Vec<Range<usize>>,
    spans: &'s mut Vec<Span>,
}

impl<'de> Visitor<'de> for JsonFields<'_, 'de> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        while let Some(key) = map.next_key::<&'de str>()? {
            let value: &'de RawValue = map.next_value()?;
            let raw = value.get();
            let kind = match raw.as_bytes().first() {
                Some(b'"') => Kind::JsonString,
                Some(b'{' | b'[') => return Err(A::Error::custom("nested values are not part of a results row")),
                _ if raw == "null" => Kind::Null,
                _ => Kind::Plain,
            };
            let (k, at) = (offset_in(self.line, key), offset_in(self.line, raw));
            self.keys.push(k..k + key.len());
            self.spans.push(Span { start: at, end: at + raw.len(), text: (0, 0), kind });
        }
        Ok(())
    }
}

impl<'de> DeserializeSeed<'de> for JsonFields<'_, 'de> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

/// Splits rows of one results file into fields and checks them against its columns.
#[derive(Debug, Clone)]
pub struct LineParser {
    columns: Columns,
    splitter: Splitter,
}

/// One parsed line.
#[derive(Debug, Clone, Copy)]
pub struct Record<'a> {
    line: &'a str,
    spans: &'a [Span],
    text: &'a [u8],
}

impl<'a> Record<'a> {
    /// The text of field `i` ("" for an empty field or `null`).
    pub fn text(&self, i: usize) -> Cow<'a, str> {
        let s = self.spans[i];
        let raw = &self.line[s.start..s.end];
        match s.kind {
            Kind::Quoted => String::from_utf8_lossy(&self.text[s.text.0..s.text.1]),
            Kind::Plain => Cow::Borrowed(raw),
            Kind::Null => Cow::Borrowed(""),
            Kind::JsonString if raw.contains('\\') => {
                Cow::Owned(serde_json::from_str::<String>(raw).unwrap_or_else(|_| raw.to_string()))
            }
            Kind::JsonString => Cow::Borrowed(&raw[1..raw.len() - 1]),
        }
    }

    /// The number of fields.
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// Whether the line has no fields.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// Field `i` as a number; `None` when empty. `Err` names the column (`metric`) and the
    /// text.
    pub fn number(&self, i: usize, metric: &str) -> Result<Option<f64>, RowError> {
        let t = self.text(i);
        if t.is_empty() {
            return Ok(None);
        }
        let not_a_number = || RowError::NotANumber { metric: metric.to_string(), text: t.to_string() };
        t.parse::<f64>().map(Some).map_err(|_| not_a_number())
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
        LineParser { columns, splitter: Splitter::new(format) }
    }

    /// The columns.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// The format.
    pub fn format(&self) -> FileFormat {
        self.splitter.format
    }

    /// Split `line` (without its newline). `Err` says what is wrong.
    pub fn parse<'a>(&'a mut self, line: &'a str) -> Result<Record<'a>, RowError> {
        let s = &mut self.splitter;
        s.split(line, usize::MAX)?;
        let names = &self.columns.names;
        if s.keys.len() == names.len() {
            if let Some(i) = (0..names.len()).find(|&i| line[s.keys[i].clone()] != names[i]) {
                let found = &line[s.keys[i].clone()];
                return Err(RowError::Key { field: i + 1, found: found.to_string(), expected: names[i].clone() });
            }
        }
        if s.spans.len() != names.len() {
            return Err(RowError::FieldCount { found: s.spans.len(), expected: names.len() });
        }
        Ok(Record { line, spans: &s.spans, text: &s.text })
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
pub fn row_info(record: &Record, columns: &Columns) -> Result<RowInfo, RowError> {
    let id = record.text(0);
    let case_id: [u8; 16] = id
        .as_bytes()
        .try_into()
        .ok()
        .filter(|b: &[u8; 16]| b.iter().all(u8::is_ascii_hexdigit))
        .ok_or_else(|| RowError::CaseId(id.to_string()))?;
    let index = record.text(1);
    let case_index = index.parse::<u64>().map_err(|_| RowError::CaseIndex(index.to_string()))?;
    if case_index >= MAX_CASES {
        return Err(RowError::CaseBeyond(case_index));
    }
    let mut metrics = CaseMetrics::default();
    for m in Metric::ALL {
        let v = record.number(columns.metric(m), m.name())?;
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
