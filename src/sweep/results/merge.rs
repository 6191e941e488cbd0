//! Case sets, sorted runs of rows, and writing rows back in case order with their ranks.

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::columns::{put_whole, FileFormat};
use super::file::ReadError;
use super::row::{LineParser, RowError, Splitter};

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
    splitter: Splitter,
    case: u64,
    /// The span of the rank field in `line`.
    rank: (usize, usize),
    done: bool,
}

impl Cursor {
    fn open(run: &Run, format: FileFormat) -> Result<Self, ReadError> {
        let err = |message: String| ReadError { path: run.path.display().to_string(), line: None, message };
        let mut f = File::open(&run.path).map_err(|e| err(format!("cannot read: {e}")))?;
        f.seek(SeekFrom::Start(run.start)).map_err(|e| err(format!("cannot read: {e}")))?;
        Ok(Cursor {
            reader: BufReader::with_capacity(1 << 16, f.take(run.end - run.start)),
            line: String::new(),
            splitter: Splitter::new(format),
            case: 0,
            rank: (0, 0),
            done: false,
        })
    }

    /// Read the next row of `run`, with its case and the span of its rank field.
    fn advance(&mut self, run: &Run, rank_at: usize) -> Result<(), ReadError> {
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
        let (case, start, end) = self.splitter.locate(&self.line, rank_at).map_err(|e| err(e.to_string()))?;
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
    let mut cursors: Vec<Cursor> = runs.iter().map(|r| Cursor::open(r, format)).collect::<Result<_, _>>()?;
    for (c, run) in cursors.iter_mut().zip(runs) {
        c.advance(run, rank_at)?;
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
        cursors[j].advance(&runs[j], rank_at)?;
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
        let parts: Vec<Result<Rewritten, RowError>> =
            cuts.par_windows(2).map(|w| ranked.rewrite(&text[w[0]..w[1]])).collect();
        for part in parts {
            let (bytes, n, k) = part.map_err(|e| err(e.to_string()))?;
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
    fn rewrite(&self, part: &str) -> Result<Rewritten, RowError> {
        let null = if self.format == FileFormat::Jsonl { "null" } else { "" };
        let mut out = Vec::with_capacity(part.len() + part.len() / 32);
        let mut splitter = Splitter::new(self.format);
        let (mut n, mut kept) = (0u64, Vec::new());
        for line in part.split_terminator('\n') {
            let line = line.strip_suffix('\r').unwrap_or(line);
            let (case, a, b) = splitter.locate(line, self.rank_at)?;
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
