//! Saved rows measured against another `[target]`: what `bmac sweep rank --sweep FILE` does
//! when FILE's target is not the one the rows were written with. `actuation_error_s` and
//! `in_window` are recomputed from each row's own `actuation_time_s` by the rules the run
//! applies ([`Target::error`], [`Target::in_window`]); every other field is kept as written.
//! The rows are streamed into a new file, so memory stays flat.

use std::io::Write;
use std::path::Path;

use super::metrics::Metric;
use super::objectives::Target;
use super::results::{FileFormat, ResultsFile};
use super::run::PipelineError;
use crate::files::atomic::WriteError;

/// Write the rows of `input` to `output` with `actuation_error_s` and `in_window` measured
/// against `target` (empty without one, or without a window for `in_window`). Returns the
/// rows written.
pub fn retarget(input: &Path, output: &Path, target: Option<Target>) -> Result<u64, PipelineError> {
    let Some(mut file) = ResultsFile::open(input)? else {
        return Err(PipelineError::Usage(format!("{} holds no rows", input.display())));
    };
    let io = |source| PipelineError::Write(WriteError::Io { path: output.to_path_buf(), source });
    let mut out = std::io::BufWriter::new(std::fs::File::create(output).map_err(io)?);
    if file.format == FileFormat::Csv {
        out.write_all(file.columns.csv_header().as_bytes()).map_err(io)?;
    }
    let null = if file.format == FileFormat::Jsonl { "null" } else { "" };
    let (time_at, error_at) =
        (file.columns.metric(Metric::ActuationTimeS), file.columns.metric(Metric::ActuationErrorS));
    let window_at = file.columns.tail("in_window");
    let mut parser = file.parser();
    let (mut line, mut first, mut rows) = (String::new(), Vec::new(), 0u64);
    while let Some((_, complete)) = file.next_line(&mut line)? {
        if !complete || line.trim().is_empty() {
            continue;
        }
        let record = parser.parse(&line).map_err(|m| file.error(m))?;
        let time = record.number(time_at, "actuation_time_s").map_err(|m| file.error(m))?;
        let error = target.and_then(|t| time.map(|a| t.error(a)));
        let inside = target.filter(|t| t.window_s.is_some()).map(|t| t.in_window(time));
        first.clear();
        record.with_field(
            error_at,
            &error.map(|e| ryu::Buffer::new().format_finite(e + 0.0).to_string()).unwrap_or(null.into()),
            &mut first,
        );
        let text = String::from_utf8(std::mem::take(&mut first))
            .map_err(|_| file.error("a row is not UTF-8 after setting actuation_error_s"))?;
        let record = parser.parse(&text).map_err(|m| file.error(m))?;
        let mut bytes = Vec::with_capacity(text.len() + 8);
        record.with_field(window_at, inside.map(|b| if b { "true" } else { "false" }).unwrap_or(null), &mut bytes);
        bytes.push(b'\n');
        out.write_all(&bytes).map_err(io)?;
        rows += 1;
    }
    out.flush().map_err(io)?;
    Ok(rows)
}
