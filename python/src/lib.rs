//! `bmac._bmac`: the Python extension of bmac (issue 25). Every function here wires the `bmac`
//! crate's own functions (the ones the CLI calls) to Python: it parses no design, runs no model
//! and formats no number itself. The reports cross as the CLI's own JSON and CSV text, so that
//! the Python package (`python/bmac/`) sees exactly the numbers `bmac ... --format json` prints
//! (serde_json writes the shortest round-trip form of each float, which Python reads back
//! exactly).
//!
//! Long calls run on a worker thread while the calling thread waits without the GIL and checks
//! for Ctrl-C every 50 ms ([`interruptible`]).

mod errors;
mod glue;
mod run;
mod study;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use bmac::design::{self, Catalog, Design, DesignError, SourceFile};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// How often a waiting call looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Where a design comes from: a file, or a TOML text under a name (a dict arrives as TOML).
#[derive(Clone)]
pub(crate) struct Source {
    path: Option<PathBuf>,
    text: Option<String>,
    name: String,
    catalog: Option<PathBuf>,
}

impl Source {
    /// The design of the keyword arguments `path`, `text`, `name` and `catalog`.
    pub(crate) fn from_kw(kw: &glue::Kw<'_, '_>) -> PyResult<Source> {
        let name = kw.string("name")?.unwrap_or_else(|| "<string>".into());
        Ok(Source::new(kw.string("path")?, kw.string("text")?, name, kw.string("catalog")?))
    }

    pub(crate) fn new(path: Option<String>, text: Option<String>, name: String, catalog: Option<String>) -> Source {
        Source { path: path.map(PathBuf::from), text, name, catalog: catalog.map(PathBuf::from) }
    }

    /// The catalog: built-in, plus the user's file (`--catalog FILE` of the CLI).
    pub(crate) fn catalog(&self) -> Result<Catalog, DesignError> {
        match &self.catalog {
            Some(path) => Catalog::with_user_file(path),
            None => Ok(Catalog::builtin()),
        }
    }

    /// The design, read and checked as `bmac check` and `bmac run` read it.
    pub(crate) fn load(&self) -> Result<(Design, Catalog), DesignError> {
        let catalog = self.catalog()?;
        let design = match (&self.path, &self.text) {
            (Some(path), _) => design::load(path, &catalog)?,
            (None, Some(text)) => design::parse(&SourceFile::new(self.name.clone(), text.clone()), &catalog)?,
            (None, None) => design::parse(&SourceFile::new(self.name.clone(), String::new()), &catalog)?,
        };
        Ok((design, catalog))
    }
}

/// Run `work` on a worker thread; the caller waits without the GIL and, on Ctrl-C (or any
/// pending signal whose handler raises), sets `cancel` and raises at once. The worker then
/// stops at its next cancellation check (sweeps check between chunks of cases) or, for a single
/// run, finishes in the background and its answer is dropped.
pub(crate) fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    cancel: Option<Arc<AtomicBool>>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("bmac-worker".into())
        .spawn(move || {
            let _ = tx.send(work());
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    let mut rx = rx;
    loop {
        let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
        rx = back;
        match got {
            Ok(value) => return Ok(value),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    if let Some(flag) = &cancel {
                        flag.store(true, Ordering::Relaxed);
                    }
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("bmac: the worker thread panicked (a bug: please report it)"))
            }
        }
    }
}

/// Fill the module: its version, exceptions and functions.
fn populate(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    run::register(m)?;
    study::register(m)?;
    Ok(())
}
