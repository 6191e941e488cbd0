//! `sweep` (the rows of `bmac sweep run`, with progress callbacks and cancellation) and
//! `command` (any other command of the CLI, run in this process on its own argument list: the
//! package's `rank`, `size`, `sensitivity` and `fit_wetting` give the CLI's flags and read its
//! `--format json` report).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use bmac::cli::{self, Cli, CliError};
use bmac::design::apply::KeyedDesign;
use bmac::files::atomic::WriteError;
use bmac::sim::RunOptions;
use bmac::sweep::engine::Engine;
use bmac::sweep::results::FileFormat;
use bmac::sweep::run::{run_sweep, PipelineError, RunSettings};
use bmac::sweep::study;
use clap::Parser;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

use crate::errors::{cli_error, pipeline_error, write_error};
use crate::glue::{add, Kw};
use crate::{interruptible, Source};

/// Why a sweep stopped.
enum Stopped {
    Cli(CliError),
    Pipeline(PipelineError),
}

impl From<CliError> for Stopped {
    fn from(e: CliError) -> Self {
        Stopped::Cli(e)
    }
}

impl From<PipelineError> for Stopped {
    fn from(e: PipelineError) -> Self {
        Stopped::Pipeline(e)
    }
}

/// Call an optional Python callback with `n` (a progress bar's `total` or `update`); its
/// errors are dropped (a progress bar does not stop a sweep: Ctrl-C does).
fn notify(callback: &Option<Py<PyAny>>, n: u64) {
    if let Some(cb) = callback {
        Python::attach(|py| {
            let _ = cb.call1(py, (n,));
        });
    }
}

/// `sweep(path, threads, shard, catalog, stop_at_actuation, start, progress)`: the results file
/// `bmac sweep run SWEEP --out FILE.csv [--threads T] [--shard I/N] [--stop-at-actuation]`
/// writes, as text: the same pipeline, into a private temporary folder that is removed after.
/// `start(total)` is called once with the cases to run, `progress(n)` after each chunk of `n`
/// cases; Ctrl-C stops the run between chunks.
fn sweep(py: Python<'_>, kw: &Kw<'_, '_>) -> PyResult<Py<PyAny>> {
    let path = Kw::required(kw.string("path")?, "path")?;
    let (threads, shard, stop_at_actuation) = (kw.usize("threads")?, kw.pair("shard")?, kw.flag("stop_at_actuation")?);
    let (start, progress) = (kw.object("start")?, kw.object("progress")?);
    let catalog = kw.string("catalog")?;
    if let Some((i, n)) = shard {
        if n == 0 || i >= n {
            return Err(PyValueError::new_err(format!(
                "shard ({i}, {n}): the shard index counts from 0 and must be below the number of shards"
            )));
        }
    }
    let dir =
        tempfile::tempdir().map_err(|source| write_error(WriteError::Io { path: std::env::temp_dir(), source }))?;
    let out = dir.path().join("results.csv");
    let source = Source::new(None, None, String::new(), catalog);
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    let done = interruptible(py, Some(cancel), move || -> Result<String, Stopped> {
        let threads = cli::sweep::threads(threads)?;
        let loaded =
            study::load(&PathBuf::from(&path), source.catalog().map_err(CliError::from)?).map_err(CliError::from)?;
        let keyed = KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
        let options = RunOptions { stop_at_actuation, ..RunOptions::default() };
        let engine = Engine::new(&loaded.sweep, &loaded.plan, keyed, &loaded.base_hash, options, FileFormat::Csv);
        let on_start = |n: u64| notify(&start, n);
        let on_progress = |n: u64| notify(&progress, n);
        let settings = RunSettings {
            out: out.clone(),
            threads,
            shard: shard.unwrap_or((0, 1)),
            resume: false,
            force: false,
            top: 10,
            rule: loaded.sweep.select.clone(),
            constraints: loaded.sweep.constraints.clone(),
            progress: &on_progress,
            start: &on_start,
            cancel: Some(&flag),
        };
        run_sweep(&engine, &settings)?;
        std::fs::read_to_string(&out)
            .map_err(|source| CliError::Write(WriteError::Io { path: out.clone(), source }).into())
    })?;
    match done {
        Ok(text) => text.into_py_any(py),
        Err(Stopped::Cli(e)) => Err(cli_error(e)),
        Err(Stopped::Pipeline(e)) => Err(pipeline_error(e)),
    }
}

/// `command(args)`: run `bmac ARGS...` in this process and return what it prints on stdout;
/// its error, if any, as the Python exception of its kind.
fn command(py: Python<'_>, kw: &Kw<'_, '_>) -> PyResult<Py<PyAny>> {
    let args = kw.strings("args")?;
    let parsed = Cli::try_parse_from(std::iter::once("bmac".to_string()).chain(args))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let outcome = interruptible(py, None, move || cli::execute(&parsed))?.map_err(cli_error)?;
    match outcome.error {
        Some(e) => Err(cli_error(e)),
        None => outcome.stdout.into_py_any(py),
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    add(m, c"sweep", c"sweep(*, path, threads=None, shard=None, catalog=None, stop_at_actuation=False, start=None, progress=None) -> str: the results CSV", sweep)?;
    add(m, c"command", c"command(*, args) -> str: what `bmac ARGS...` prints on stdout", command)?;
    Ok(())
}
