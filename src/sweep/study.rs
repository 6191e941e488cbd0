//! A sweep file loaded for a study: the sweep checked against its base design, its plan and
//! the hashes its results are recorded with. What every `bmac sweep` subcommand, `bmac
//! sensitivity` and the Python API's `bmac.sweep` start from (issue 21: moved from `cli/`).

use std::path::{Path, PathBuf};

use crate::design::{Catalog, Design, DesignError, SourceFile};
use crate::sweep::base::{base_hash, BaseKeys};
use crate::sweep::case_id::CaseIds;
use crate::sweep::{self, Plan, PlanError, Sweep, SWEEP_SCHEMA_VERSION};

/// Why a sweep could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The sweep file or its base design is bad (located).
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The sweep's plan cannot be made (too many cases, a sampler's limits), or its Saltelli
    /// sweep cannot.
    #[error("{0}")]
    Plan(#[from] PlanError),
    /// The Saltelli sweep of the sweep file cannot be planned.
    #[error("{}: sensitivity: {source}", path.display())]
    Saltelli {
        /// The sweep file.
        path: PathBuf,
        /// Why.
        source: PlanError,
    },
}

/// A sweep file checked against its base design.
pub struct Loaded {
    pub path: PathBuf,
    pub sweep: Sweep,
    pub file: SourceFile,
    pub catalog: Catalog,
    pub design: Design,
    pub plan: Plan,
    pub base_hash: String,
    /// The SHA-256 of the sweep file's text (recorded in the results' sidecar).
    pub sweep_sha256: String,
}

impl Loaded {
    /// The case ids of the plan.
    pub fn ids(&self) -> CaseIds {
        let keys: Vec<&str> = self.plan.keys().collect();
        CaseIds::new(SWEEP_SCHEMA_VERSION, &self.base_hash, &keys)
    }
}

/// Read the sweep at `path`, its base design (resolved with `catalog`), and check one against
/// the other.
pub fn load(path: &Path, catalog: Catalog) -> Result<Loaded, StudyError> {
    let (mut sweep, file) = sweep::load(path)?;
    let base = sweep.base_path(path);
    let design = crate::design::load(&base, &catalog).map_err(|e| base_unreadable(e, &file))?;
    // The sweep file's [target] replaces the base design's; without one, the base's holds.
    sweep.target = sweep.target.or(design.target);
    sweep::validate(&sweep, &file, &BaseKeys::new(&design, &catalog))?;
    let plan = sweep.plan()?;
    let base_hash = base_hash(&design, &catalog, &sweep.params);
    let sweep_sha256 = sweep_sha256(&file.text);
    Ok(Loaded { path: path.to_path_buf(), sweep, file, catalog, design, plan, base_hash, sweep_sha256 })
}

/// The SHA-256 of a sweep file's text, as 64 hex digits (recorded in the results' sidecar).
pub fn sweep_sha256(text: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

/// A base design that cannot be read, located at the sweep file's `base =` value (its line
/// and column); other errors of the base design name the base file itself.
fn base_unreadable(e: DesignError, sweep_file: &SourceFile) -> DesignError {
    match e {
        DesignError::Io { path, source } => sweep_file.error(
            &["base"],
            format!("cannot read the base design {}: {source}", path.display()),
            Some("`base` is relative to the folder of the sweep file".into()),
        ),
        other => other,
    }
}

/// `loaded` made the Saltelli sweep of `n` rows that `bmac sensitivity` runs (its plan and
/// base hash with it), with the notes on what it leaves out.
pub fn into_saltelli(loaded: Loaded, n: u64) -> Result<(Loaded, Vec<String>), StudyError> {
    let at = |source: PlanError| StudyError::Saltelli { path: loaded.path.clone(), source };
    let (sweep, notes) = crate::sweep::sensitivity::saltelli(&loaded.sweep, n).map_err(at)?;
    let plan = Plan::new(&sweep).map_err(at)?;
    let base_hash = base_hash(&loaded.design, &loaded.catalog, &sweep.params);
    Ok((Loaded { sweep, plan, base_hash, ..loaded }, notes))
}
