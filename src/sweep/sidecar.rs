//! The `.sweep` sidecar beside a results file: the sweep file that produced the rows (its
//! absolute path), `saltelli N` for the runs of `bmac sensitivity`, and what the rows were
//! computed from, so that a changed sweep file or base design is caught before the rows are
//! ranked, merged, exported or read back:
//!
//! ```text
//! /abs/path/sweep.toml
//! saltelli 1024                  (sensitivity runs only)
//! sweep_sha256 <64 hex digits>   (the sweep file's bytes)
//! base_design_hash <16 hex>      (the resolved base design, as `bmac run` prints it)
//! base_hash <16 hex>             (the case ids' base: also the catalog entries swapped in)
//! target 60 5                    (the [target] in force: time and window, or `none`)
//! ```
//!
//! A sidecar written before the hashes existed (path and `saltelli` only) reads as
//! [`RecordedHashes::None`]; the CLI accepts it with a warning.

use std::path::{Path, PathBuf};

use crate::files::WriteError;
use crate::sweep::run;
use crate::sweep::study::Loaded;
use crate::sweep::Target;

/// The sidecar beside a results file.
pub fn sidecar(results: &Path) -> PathBuf {
    let mut name = results.as_os_str().to_owned();
    name.push(".sweep");
    PathBuf::from(name)
}

pub use crate::sweep::study::sweep_sha256;

/// What rows were computed from: the sweep file's content, the resolved base design, the
/// case ids' base and the target in force.
#[derive(Debug, Clone, PartialEq)]
pub struct Hashes {
    pub sweep_sha256: String,
    pub base_design_hash: String,
    pub base_hash: String,
    pub target: Option<Target>,
}

impl Hashes {
    /// The hashes of a loaded sweep.
    pub fn of(loaded: &Loaded) -> Hashes {
        Hashes {
            sweep_sha256: loaded.sweep_sha256.clone(),
            base_design_hash: loaded.design.inputs.hash(),
            base_hash: loaded.base_hash.clone(),
            target: loaded.sweep.target,
        }
    }

    fn lines(&self) -> String {
        let target = match self.target {
            None => "none".to_string(),
            Some(t) => match t.window_s {
                Some(w) => format!("{} {w}", t.actuation_time_s),
                None => t.actuation_time_s.to_string(),
            },
        };
        format!(
            "sweep_sha256 {}\nbase_design_hash {}\nbase_hash {}\ntarget {target}\n",
            self.sweep_sha256, self.base_design_hash, self.base_hash
        )
    }

    fn parse(text: &str) -> Option<Hashes> {
        let value = |key: &str| text.lines().find_map(|l| l.trim().strip_prefix(key)?.strip_prefix(' ')).map(str::trim);
        let target = match value("target")? {
            "none" => None,
            t => {
                let mut parts = t.split_whitespace().map(str::parse::<f64>);
                let actuation_time_s = parts.next()?.ok()?;
                let window_s = parts.next().transpose().ok()?;
                Some(Target { actuation_time_s, window_s })
            }
        };
        Some(Hashes {
            sweep_sha256: value("sweep_sha256")?.to_string(),
            base_design_hash: value("base_design_hash")?.to_string(),
            base_hash: value("base_hash")?.to_string(),
            target,
        })
    }

    /// What changed from `self` (recorded) to `now`, in words; empty when nothing did.
    pub fn changes(&self, now: &Hashes, loaded: &Loaded) -> Vec<String> {
        let mut out = Vec::new();
        if self.sweep_sha256 != now.sweep_sha256 {
            out.push(format!("the sweep file {} changed since the rows were written", loaded.path.display()));
        }
        if self.target != now.target {
            out.push(format!("its [target] was {} and is now {}", target_text(self.target), target_text(now.target)));
        }
        let base = loaded.sweep.base_path(&loaded.path);
        if self.base_design_hash != now.base_design_hash {
            out.push(format!(
                "the base design {} resolves to design_hash {}, not {} as when the rows were written",
                base.display(),
                now.base_design_hash,
                self.base_design_hash
            ));
        } else if self.base_hash != now.base_hash {
            out.push(format!(
                "the catalog entries the sweep's names swap in changed (base_hash {}, was {})",
                now.base_hash, self.base_hash
            ));
        }
        out
    }
}

fn target_text(t: Option<Target>) -> String {
    match t {
        None => "none".into(),
        Some(t) => match t.window_s {
            Some(w) => format!("{} s +- {w} s", t.actuation_time_s),
            None => format!("{} s", t.actuation_time_s),
        },
    }
}

/// Record beside `results` the sweep that produced it: the sweep file's absolute path, then
/// `saltelli N` when the rows are the runs of `bmac sensitivity --samples N`, then the
/// [`Hashes`] of `loaded`.
pub fn record_sweep(results: &Path, loaded: &Loaded, saltelli: Option<u64>) -> Result<(), WriteError> {
    let sweep = &loaded.path;
    let absolute = std::fs::canonicalize(sweep).unwrap_or_else(|_| sweep.to_path_buf());
    let mut text = format!("{}\n", absolute.display());
    if let Some(n) = saltelli {
        text.push_str(&format!("saltelli {n}\n"));
    }
    text.push_str(&Hashes::of(loaded).lines());
    crate::files::write_atomic(&sidecar(results), text.as_bytes(), true)?;
    Ok(())
}

/// What the sidecar beside a results file records.
#[derive(Debug, Clone, PartialEq)]
pub enum Recorded {
    /// No sidecar (or an empty one).
    Nothing,
    /// The rows of `bmac sweep run` (or `merge`) of this sweep file.
    Sweep(PathBuf),
    /// The runs of `bmac sensitivity --samples N` of this sweep file.
    Saltelli(PathBuf, u64),
}

/// What the sidecar beside `results` records.
pub fn recorded(results: &Path) -> Recorded {
    let Ok(text) = std::fs::read_to_string(sidecar(results)) else { return Recorded::Nothing };
    let mut lines = text.lines();
    let Some(path) = lines.next().map(|l| PathBuf::from(l.trim())).filter(|p| !p.as_os_str().is_empty()) else {
        return Recorded::Nothing;
    };
    match lines.find_map(|l| l.trim().strip_prefix("saltelli ")?.trim().parse().ok()) {
        Some(n) => Recorded::Saltelli(path, n),
        None => Recorded::Sweep(path),
    }
}

/// The hashes recorded beside a results file.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordedHashes {
    /// No sidecar.
    NoSidecar,
    /// A sidecar of an older bmac, without hashes.
    None,
    /// The hashes.
    Hashes(Hashes),
}

/// The hashes recorded beside `results`.
pub fn recorded_hashes(results: &Path) -> RecordedHashes {
    let Ok(text) = std::fs::read_to_string(sidecar(results)) else { return RecordedHashes::NoSidecar };
    Hashes::parse(&text).map(RecordedHashes::Hashes).unwrap_or(RecordedHashes::None)
}

/// The sweep file recorded beside `results`, if it still exists.
pub fn recorded_sweep(results: &Path) -> Option<PathBuf> {
    match recorded(results) {
        Recorded::Sweep(p) | Recorded::Saltelli(p, _) => p.exists().then_some(p),
        Recorded::Nothing => None,
    }
}

/// The Saltelli rows `N` recorded beside `results` (the runs of `bmac sensitivity`), if any.
pub fn recorded_saltelli(results: &Path) -> Option<u64> {
    match recorded(results) {
        Recorded::Saltelli(_, n) => Some(n),
        _ => None,
    }
}

/// Record the sidecar before a run into `out` starts, so that a killed run's partial file
/// resumes and merges with what it was: unless the run may yet refuse to replace rows that
/// are there (without --force, an existing output or partial file keeps its sidecar until
/// the run has finished).
pub fn record_at_start(
    out: &Path,
    loaded: &Loaded,
    saltelli: Option<u64>,
    (resume, force): (bool, bool),
) -> Result<(), WriteError> {
    let fresh = !out.exists() && !run::partial_path(out).exists();
    if force || fresh || (resume && recorded(out) == Recorded::Nothing) {
        record_sweep(out, loaded, saltelli)?;
    }
    Ok(())
}
