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
//!
//! - [`columns`]: the columns and how a field is written;
//! - [`row`]: a row split into fields, and what readers need from it;
//! - [`file`]: a results file read a line at a time;
//! - [`merge`]: sorted runs of rows, merged and rewritten with their ranks.
//!
//! [`Metric::ALL`]: crate::sweep::metrics::Metric::ALL

pub mod columns;
pub mod file;
pub mod merge;
pub mod row;

pub use columns::{push_csv_text, put_csv_text, put_json_text, put_whole, Columns, FileFormat, TAIL};
pub use file::{read_text, ReadError, ResultsFile};
pub use merge::{merge_runs, rewrite_run, CaseSet, Run, RunTracker, MAX_RUNS};
pub use row::{objective_values, row_info, LineParser, Record, RowError, RowInfo, Splitter};

#[cfg(test)]
mod tests;
