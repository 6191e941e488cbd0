//! A results file open for reading a row at a time, and its header.

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use super::columns::{Columns, FileFormat};
use super::row::{LineParser, RowError, Splitter};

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
        let (format, columns, data_start) = header(text, n as u64).map_err(|m| err(Some(1), m.to_string()))?;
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
    pub fn error(&self, message: impl std::fmt::Display) -> ReadError {
        ReadError { path: self.path.display().to_string(), line: Some(self.line_no), message: message.to_string() }
    }
}

/// A results file's format, columns and the byte offset of its first row, from its first line
/// `text` (of `len` bytes with its line break): a JSON object begins a JSON Lines file, whose
/// first line is a row; anything else is a CSV header.
fn header(text: &str, len: u64) -> Result<(FileFormat, Columns, u64), RowError> {
    let (format, start) =
        if text.trim_start().starts_with('{') { (FileFormat::Jsonl, 0) } else { (FileFormat::Csv, len) };
    let names = Splitter::new(format).names(text)?;
    Ok((format, Columns::from_names(names)?, start))
}

/// Read `path` whole into a string (small files: headers, plans in tests).
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let mut s = String::new();
    File::open(path)?.read_to_string(&mut s)?;
    Ok(s)
}
