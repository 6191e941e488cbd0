//! `check`, `run`, `record` (the `--series` and `--fields` files) and `animation` (the `--vtk`
//! files) of one design: the CLI's own functions (`bmac::cli::check::json_report`,
//! `bmac::cli::run::{report, csv_outputs, animation_vtus}`), on a worker thread. Each takes the
//! design as the keywords `path` or `text` (with `name`), and `catalog`.

use std::path::PathBuf;

use bmac::cli::run::{animation_vtus, csv_outputs, report, RunArgs};
use bmac::cli::{to_json, CliError, Format};
use bmac::sim::{self, RunOptions};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use pyo3::IntoPyObjectExt;

use crate::errors::{cli_error, solver_error};
use crate::glue::{add, Kw};
use crate::{interruptible, Source};

/// A run's report, or a failed run's (the status, failure and message of the error).
enum Ran {
    Ok(String),
    Failed { report: String, status: &'static str, failure: Option<&'static str>, message: String },
}

/// The arguments of `bmac run` with no output files (the series, fields and VTK paths are set
/// by the callers that want those outputs, as markers only: nothing is written).
fn run_args(stop_at_actuation: bool) -> RunArgs {
    RunArgs {
        design: PathBuf::new(),
        format: Format::Json,
        series: None,
        series_samples: 400,
        fields: None,
        field_times: Vec::new(),
        stop_at_actuation,
        vtk: None,
        vtk_frames: None,
        vtk_every: None,
        vtk_until: None,
        vtk_zlib: false,
        plot: None,
        force: false,
    }
}

/// `check(path|text, name, catalog)`: the `bmac check --format json` report.
fn check(py: Python<'_>, kw: &Kw<'_, '_>) -> PyResult<Py<PyAny>> {
    let source = Source::from_kw(kw)?;
    let done = interruptible(py, None, move || -> Result<String, CliError> {
        let (design, _) = source.load()?;
        Ok(bmac::cli::check::json_report(&design))
    })?;
    done.map_err(cli_error)?.into_py_any(py)
}

fn simulate(source: &Source, stop_at_actuation: bool) -> Result<Ran, CliError> {
    let (design, catalog) = source.load()?;
    let options = RunOptions { stop_at_actuation, ..RunOptions::default() };
    let (mut result, _) = sim::plan(&design.spec, &options)?.run(&options);
    let (report, robust_error) = report(&design, &catalog, &mut result, &options);
    let json = to_json(&report);
    if !result.status.is_ok() {
        let detail = result.status.detail().unwrap_or_else(|| result.status.name().into());
        let message = format!("the run failed: {detail}");
        return Ok(Ran::Failed { report: json, status: report.status, failure: report.failure, message });
    }
    match robust_error {
        Some(e) => Ok(Ran::Failed { report: json, status: "failed", failure: None, message: e.to_string() }),
        None => Ok(Ran::Ok(json)),
    }
}

/// `run(path|text, name, catalog, stop_at_actuation)`: the `bmac run --format json` report; a
/// failed run raises `SolverError` carrying its report.
fn run(py: Python<'_>, kw: &Kw<'_, '_>) -> PyResult<Py<PyAny>> {
    let source = Source::from_kw(kw)?;
    let stop = kw.flag("stop_at_actuation")?;
    match interruptible(py, None, move || simulate(&source, stop))?.map_err(cli_error)? {
        Ran::Ok(json) => json.into_py_any(py),
        Ran::Failed { report, status, failure, message } => Err(solver_error(message, status, failure, Some(report))),
    }
}

/// `record(path|text, name, catalog, stop_at_actuation, series_samples, field_times)`: the
/// `--series FILE --series-samples N` (when `series_samples` is given) and `--fields FILE
/// --field-times ...` (when `field_times` is not empty) CSV texts of `bmac run`, as a pair.
fn record(py: Python<'_>, kw: &Kw<'_, '_>) -> PyResult<Py<PyAny>> {
    let source = Source::from_kw(kw)?;
    let mut args = run_args(kw.flag("stop_at_actuation")?);
    if let Some(n) = kw.usize("series_samples")? {
        (args.series, args.series_samples) = (Some(PathBuf::from("series.csv")), n);
    }
    let field_times = kw.floats("field_times")?;
    if !field_times.is_empty() {
        (args.fields, args.field_times) = (Some(PathBuf::from("fields.csv")), field_times);
    }
    let done = interruptible(py, None, move || -> Result<_, CliError> {
        let (design, _) = source.load()?;
        csv_outputs(&design, &args)
    })?;
    let [series, fields] = done.map_err(cli_error)?;
    let text = |b: Option<Vec<u8>>| b.map(|b| String::from_utf8_lossy(&b).into_owned());
    (text(series), text(fields)).into_py_any(py)
}

/// `animation(path|text, name, catalog, stop_at_actuation, frames, every, until, zlib)`: the
/// `.vtu` files of `bmac run --vtk DIR` with `--vtk-frames`, `--vtk-every`, `--vtk-until` and
/// `--vtk-zlib`, as `([(time, bytes), ...], pad bytes)`.
fn animation(py: Python<'_>, kw: &Kw<'_, '_>) -> PyResult<Py<PyAny>> {
    let source = Source::from_kw(kw)?;
    let mut args = run_args(kw.flag("stop_at_actuation")?);
    (args.vtk, args.vtk_frames, args.vtk_every, args.vtk_until, args.vtk_zlib) =
        (Some(PathBuf::from("anim")), kw.usize("frames")?, kw.f64("every")?, kw.f64("until")?, kw.flag("zlib")?);
    let done = interruptible(py, None, move || -> Result<_, CliError> {
        let (design, _) = source.load()?;
        animation_vtus(&design, &args)
    })?;
    let files = done.map_err(cli_error)?;
    let frames: Vec<(f64, Bound<'_, PyBytes>)> =
        files.frames.into_iter().map(|(t, b)| (t, PyBytes::new(py, &b))).collect();
    (frames, PyBytes::new(py, &files.pad)).into_py_any(py)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    add(
        m,
        c"check",
        c"check(*, path=None, text=None, name='<string>', catalog=None) -> str: the bmac check JSON",
        check,
    )?;
    add(m, c"run", c"run(*, path=None, text=None, name='<string>', catalog=None, stop_at_actuation=False) -> str: the bmac run JSON", run)?;
    add(m, c"record", c"record(*, design..., stop_at_actuation=False, series_samples=None, field_times=[]) -> (series CSV, fields CSV)", record)?;
    add(m, c"animation", c"animation(*, design..., frames=None, every=None, until=None, zlib=False) -> ([(t, vtu bytes)], pad vtu bytes)", animation)?;
    Ok(())
}
