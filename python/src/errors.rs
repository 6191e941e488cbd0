//! The Python exceptions: `DesignError` (a bad design, catalog or sweep file, with `file`,
//! `line`, `column`, `key`, `rule` and `value`), `SolverError` (a run that failed, with `status`,
//! `failure` and the run's `report`), and `BudgetError` (a run refused by its work or output
//! budget). The CLI's other errors (usage, files) become `ValueError` and `OSError`.

use bmac::cli::CliError;
use bmac::design::DesignError as BmacDesignError;
use bmac::files::atomic::WriteError;
use bmac::sweep::run::PipelineError;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(_bmac, DesignError, PyValueError, "A bad design, catalog or sweep file.");
pyo3::create_exception!(_bmac, SolverError, pyo3::exceptions::PyRuntimeError, "A run that failed.");
pyo3::create_exception!(_bmac, BudgetError, PyValueError, "A run refused by its work or output budget.");

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DesignError", py.get_type::<DesignError>())?;
    m.add("SolverError", py.get_type::<SolverError>())?;
    m.add("BudgetError", py.get_type::<BudgetError>())?;
    Ok(())
}

/// The rule and the actual value of a located message: the design layer writes them as
/// `RULE, but is VALUE` or `RULE, but is VALUE (MORE RULE)` (`must be positive and finite,
/// but is -3 (it must lie in [1e-6, 1e6] ...)`); a message without a value is all rule.
fn rule_and_value(message: &str) -> (String, Option<String>) {
    match message.rsplit_once(", but is ") {
        Some((rule, rest)) => match rest.split_once(" (") {
            Some((value, more)) => (format!("{rule} ({more}"), Some(value.to_string())),
            None => (rule.to_string(), Some(rest.trim_end_matches('.').to_string())),
        },
        None => (message.to_string(), None),
    }
}

/// A design error as `bmac.DesignError`, its place and message as attributes.
pub(crate) fn design_error(e: BmacDesignError) -> PyErr {
    let message = e.to_string();
    let (file, line, column, key, rule, value) = match &e {
        BmacDesignError::Io { path, source } => {
            (path.display().to_string(), None, None, None, format!("cannot read the file: {source}"), None)
        }
        BmacDesignError::Invalid(l) => {
            let (rule, value) = rule_and_value(&l.message);
            let known = |n: usize| (n > 0).then_some(n);
            (l.file.clone(), known(l.line), known(l.column), (!l.key.is_empty()).then(|| l.key.clone()), rule, value)
        }
    };
    let err = DesignError::new_err(message);
    Python::attach(|py| {
        let v = err.value(py);
        let _ = v.setattr("file", file);
        let _ = v.setattr("line", line);
        let _ = v.setattr("column", column);
        let _ = v.setattr("key", key);
        let _ = v.setattr("rule", rule);
        let _ = v.setattr("value", value);
    });
    err
}

/// A failed run as `bmac.SolverError`: its `status`, `failure` and the whole `report` (JSON
/// text, as `bmac run --format json` prints a failed run's report; the package makes it a
/// `Result`).
pub(crate) fn solver_error(message: String, status: &str, failure: Option<&str>, report: Option<String>) -> PyErr {
    let err = SolverError::new_err(message);
    Python::attach(|py| {
        let v = err.value(py);
        let _ = v.setattr("status", status);
        let _ = v.setattr("failure", failure);
        let _ = v.setattr("report_json", report);
    });
    err
}

/// Any error of a CLI code path, as the Python exception of its kind.
pub(crate) fn cli_error(e: CliError) -> PyErr {
    match e {
        CliError::Design(d) => design_error(d),
        CliError::Usage(m) => PyValueError::new_err(m),
        CliError::Budget(b) => BudgetError::new_err(b.to_string()),
        CliError::Write(w) => write_error(w),
        CliError::Failed(m) => solver_error(m, "failed", None, None),
    }
}

pub(crate) fn write_error(e: WriteError) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// A sweep pipeline's error; an interrupted pipeline is Ctrl-C's `KeyboardInterrupt`.
pub(crate) fn pipeline_error(e: PipelineError) -> PyErr {
    match e {
        PipelineError::Cancelled => PyKeyboardInterrupt::new_err("the sweep was interrupted"),
        other => cli_error(CliError::from(other)),
    }
}
