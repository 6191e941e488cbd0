//! The `.sweep` sidecar as the commands use it: the sweep file to read rows with, and a
//! refusal of stale rows. The format is [`crate::sweep::sidecar`]'s.

use std::path::{Path, PathBuf};

use super::{into_saltelli, load, Loaded};
use crate::cli::{Cli, CliError};
pub use crate::sweep::sidecar::*;

/// The sweep file given, or the one recorded beside `results`.
pub fn sweep_for(given: &Option<PathBuf>, results: &Path) -> Result<PathBuf, CliError> {
    if let Some(p) = given.clone().or_else(|| recorded_sweep(results)) {
        return Ok(p);
    }
    let why = match recorded(results) {
        Recorded::Sweep(p) | Recorded::Saltelli(p, _) => format!("names {}, which no longer exists", p.display()),
        Recorded::Nothing => "is missing".into(),
    };
    Err(CliError::Usage(format!(
        "no sweep file is recorded beside {}: {} {why}; pass --sweep SWEEP.toml",
        results.display(),
        sidecar(results).display()
    )))
}

/// The sweep at `path` as the results file `results` ran it: its Saltelli sweep when the
/// sidecar says the rows are sensitivity runs.
pub fn load_for(cli: &Cli, path: &Path, results: &Path) -> Result<(Loaded, Option<u64>), CliError> {
    let loaded = load(cli, path)?;
    match recorded_saltelli(results) {
        Some(n) => Ok((into_saltelli(loaded, n)?.0, Some(n))),
        None => Ok((loaded, None)),
    }
}

/// What changed since the rows of `results` were written, against `loaded` (the sweep that
/// reads them): empty when the sidecar's hashes match, or when there is no sidecar. A
/// sidecar without hashes (an older bmac's) is accepted with a warning on stderr.
pub fn changes_since(results: &Path, loaded: &Loaded) -> Vec<String> {
    match recorded_hashes(results) {
        RecordedHashes::NoSidecar => Vec::new(),
        RecordedHashes::Hashes(recorded) => recorded.changes(&Hashes::of(loaded), loaded),
        RecordedHashes::None => {
            eprintln!(
                "WARNING: {} records no hashes (an older bmac wrote it): the rows of {} are not checked against the sweep file and base design",
                sidecar(results).display(),
                results.display()
            );
            Vec::new()
        }
    }
}

/// Refuse (exit 2) rows written by another version of the sweep file or base design than
/// `loaded`, saying what changed and what to do.
pub fn check_fresh(results: &Path, loaded: &Loaded, what_to_do: &str) -> Result<(), CliError> {
    let changes = changes_since(results, loaded);
    if changes.is_empty() {
        return Ok(());
    }
    Err(CliError::Usage(format!(
        "the rows of {} are stale (recorded in {}): {}; {what_to_do}",
        results.display(),
        sidecar(results).display(),
        changes.join("; ")
    )))
}
