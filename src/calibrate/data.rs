//! Measurement files: CSV with a header row, read into columns of numbers. Every error names
//! the file, the data row (1 is the first row after the header) and its line, the column and
//! the value.

use std::path::Path;
use std::sync::OnceLock;

/// Why a measurement file was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    /// The file could not be read.
    #[error("cannot read {file}: {reason}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
    /// A required column is missing.
    #[error("{file}: no column {wanted} in the header (columns: {found})")]
    MissingColumn {
        /// The file.
        file: String,
        /// What was wanted.
        wanted: String,
        /// The header's columns.
        found: String,
    },
    /// A value is not usable.
    #[error("{file}: row {row} (line {line}), column `{column}`: {reason}")]
    BadValue {
        /// The file.
        file: String,
        /// Data row, from 1.
        row: usize,
        /// Line in the file, from 1.
        line: u64,
        /// Column name.
        column: String,
        /// What is wrong, with the value.
        reason: String,
    },
    /// Too few rows.
    #[error("{file}: {rows} data row(s), but at least {needed} are needed")]
    TooShort {
        /// The file.
        file: String,
        /// Rows read.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
}

/// One column's rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Any finite number.
    Finite,
    /// A finite number `≥ 0`.
    NonNegative,
}

/// Columns of numbers read from a CSV file.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file, as given.
    pub file: String,
    /// Column names, in the order asked for.
    pub names: Vec<String>,
    /// One vector per column.
    pub columns: Vec<Vec<f64>>,
    /// File line of every row.
    pub lines: Vec<u64>,
}

impl Table {
    /// Rows read.
    pub fn rows(&self) -> usize {
        self.lines.len()
    }

    /// The column `name`.
    pub fn column(&self, name: &str) -> &[f64] {
        let i = self.names.iter().position(|n| n == name).expect("a column that was read");
        &self.columns[i]
    }

    /// An error at data row `row` (0-based) of column `column`.
    pub fn error_at(&self, row: usize, column: &str, reason: String) -> DataError {
        DataError::BadValue {
            file: self.file.clone(),
            row: row + 1,
            line: self.lines[row],
            column: column.to_string(),
            reason,
        }
    }
}

/// Read the columns `wanted` (each a list of accepted names, the first present one is read)
/// from the CSV file `path`, each checked by its rule; at least `min_rows` rows.
pub fn read(path: &Path, wanted: &[(&[&str], Rule)], min_rows: usize) -> Result<Table, DataError> {
    let file = path.display().to_string();
    let text = std::fs::read(path).map_err(|e| DataError::Read { file: file.clone(), reason: e.to_string() })?;
    parse(&file, &text, wanted, min_rows)
}

/// [`read`] on the bytes `text` of a file named `file`.
pub fn parse(file: &str, text: &[u8], wanted: &[(&[&str], Rule)], min_rows: usize) -> Result<Table, DataError> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text);
    let header = reader.headers().map_err(|e| DataError::Read { file: file.into(), reason: e.to_string() })?.clone();
    let mut indices = Vec::new();
    let mut names = Vec::new();
    for (options, _) in wanted {
        let found = options.iter().find_map(|name| header.iter().position(|h| h == *name).map(|i| (i, *name)));
        let Some((i, name)) = found else {
            return Err(DataError::MissingColumn {
                file: file.into(),
                wanted: options.iter().map(|o| format!("`{o}`")).collect::<Vec<_>>().join(" or "),
                found: header.iter().map(|h| format!("`{h}`")).collect::<Vec<_>>().join(", "),
            });
        };
        indices.push(i);
        names.push(name.to_string());
    }
    let mut columns = vec![Vec::new(); wanted.len()];
    let mut lines = Vec::new();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            DataError::BadValue { file: file.into(), row: row + 1, line, column: "-".into(), reason: e.to_string() }
        })?;
        let line = record.position().map_or(0, |p| p.line());
        for (k, (&i, (_, rule))) in indices.iter().zip(wanted).enumerate() {
            let bad = |reason: String| DataError::BadValue {
                file: file.into(),
                row: row + 1,
                line,
                column: names[k].clone(),
                reason,
            };
            let raw = record.get(i).unwrap_or("");
            let value: f64 = raw.parse().map_err(|_| bad(format!("`{raw}` is not a number")))?;
            if !value.is_finite() {
                return Err(bad(format!("must be finite, but is {raw}")));
            }
            if *rule == Rule::NonNegative && value < 0.0 {
                return Err(bad(format!("must be at least 0, but is {raw}")));
            }
            columns[k].push(value);
        }
        lines.push(line);
    }
    if lines.len() < min_rows {
        return Err(DataError::TooShort { file: file.into(), rows: lines.len(), needed: min_rows });
    }
    Ok(Table { file: file.into(), names, columns, lines })
}

/// Seed Table 3 (Kumar et al., *Micro* 2023, from their predecessor study), compiled in from
/// `data/seed-table3.csv`: measured wetted length (mm) and response deflection (mm, negative
/// toward the tape side), 20 rows.
pub fn seed_table3() -> &'static [(f64, f64)] {
    static TABLE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let columns: [(&[&str], Rule); 2] =
            [(&["wetted_length_mm"], Rule::NonNegative), (&["deflection_mm"], Rule::Finite)];
        // The file is part of the source; `seed_table3_is_the_published_table` checks it.
        let table = parse("data/seed-table3.csv", SEED_TABLE3_CSV, &columns, 20).unwrap_or_else(|e| panic!("{e}"));
        table.column("wetted_length_mm").iter().copied().zip(table.column("deflection_mm").iter().copied()).collect()
    })
}

/// The text of `data/seed-table3.csv`.
const SEED_TABLE3_CSV: &[u8] = include_bytes!("../../data/seed-table3.csv");

#[cfg(test)]
mod tests {
    use super::*;

    const COLS: [(&[&str], Rule); 2] = [(&["time_s"], Rule::NonNegative), (&["front_mm"], Rule::Finite)];

    #[test]
    fn reads_columns_in_any_order_and_names_bad_rows() {
        let t = parse("d.csv", b"front_mm,time_s\n1.0,0.5\n2.0,1.0\n3,2\n", &COLS, 3).unwrap();
        assert_eq!(t.column("time_s"), &[0.5, 1.0, 2.0]);
        assert_eq!(t.lines, vec![2, 3, 4]);
        let e = parse("d.csv", b"time_s,front_mm\n1,2\n2,x\n", &COLS, 1).unwrap_err();
        assert_eq!(e.to_string(), "d.csv: row 2 (line 3), column `front_mm`: `x` is not a number");
        let e = parse("d.csv", b"time_s,front_mm\n-1,2\n", &COLS, 1).unwrap_err();
        assert!(e.to_string().contains("row 1 (line 2), column `time_s`: must be at least 0, but is -1"), "{e}");
        let e = parse("d.csv", b"time,front_mm\n1,2\n", &COLS, 1).unwrap_err();
        assert!(e.to_string().contains("no column `time_s`"), "{e}");
        let e = parse("d.csv", b"time_s,front_mm\n1,2\n", &COLS, 3).unwrap_err();
        assert!(matches!(e, DataError::TooShort { rows: 1, needed: 3, .. }));
    }

    /// The compiled-in table is the paper's: 20 rows, the values as printed there (Table 3).
    #[test]
    fn seed_table3_is_the_published_table() {
        let t = seed_table3();
        assert_eq!(t.len(), 20);
        assert_eq!(t[0], (0.0, 0.0));
        assert_eq!(t[7], (6.6, -1.0));
        assert_eq!(t[19], (18.1, -6.6));
        let total: f64 = t.iter().map(|(_, w)| w).sum();
        assert!((total - -47.6).abs() < 1e-12, "{total}");
    }
}
