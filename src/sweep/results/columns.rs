//! The columns of a results file and how a field is written: CSV text, JSON text and whole
//! numbers.

use std::path::Path;

use super::row::RowError;
use crate::sweep::metrics::Metric;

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
    pub fn from_names(names: Vec<String>) -> Result<Columns, RowError> {
        let fixed = Metric::ALL.len() + TAIL.len();
        let has = |c: &str| names.iter().any(|n| n == c);
        if has("tip_travel_max_p95_mm") && !has("p_closes_ci95_lo") {
            return Err(RowError::Header(
                "a results file of an older bmac: it has no interval columns (`p_closes_ci95_lo`, …, \
                        added with common random numbers); rerun the sweep with this version"
                    .into(),
            ));
        }
        if has("tip_travel_max_p95_mm_ci95_hi") && !has("midplane_travel_max_mm") {
            return Err(RowError::Header(
                "a results file of an older bmac: it has no `midplane_travel_max_mm` column (added when the \
                        gap became the clearance to the strip's facing surface, which moved `tip_travel_max_mm` to \
                        the tip's facing corner); rerun the sweep with this version"
                    .into(),
            ));
        }
        if names.len() < 2 + fixed || names[0] != "case_id" || names[1] != "case_index" {
            return Err(RowError::Header(format!(
                "not a bmac sweep results file: the columns must start with case_id, case_index (found {})",
                names.iter().take(3).cloned().collect::<Vec<_>>().join(", ")
            )));
        }
        let keys = names.len() - 2 - fixed;
        let expected = Columns::for_keys(names[2..2 + keys].iter().map(String::as_str));
        if let Some(i) = (0..names.len()).find(|&i| names[i] != expected.names[i]) {
            return Err(RowError::Header(format!(
                "not a bmac sweep results file: column {} is `{}`, expected `{}`",
                i + 1,
                names[i],
                expected.names[i]
            )));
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
