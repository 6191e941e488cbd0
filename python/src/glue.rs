//! The module's plumbing without pyo3's proc macros (pyo3 is built with `default-features =
//! false`): `PyInit__bmac` by hand, and functions registered as closures over keyword
//! arguments. The macros would bring `syn` with features the test build of the `bmac` crate
//! does not have, and so a second build of every dependency in CI (BENCHMARKS.md, "The Python
//! wheel"); without them the wheel reuses the test build's compiled dependencies.

use std::ffi::CStr;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::{PyCFunction, PyDict};

/// The keyword arguments of a call.
pub(crate) struct Kw<'a, 'py> {
    dict: Option<&'a Bound<'py, PyDict>>,
}

impl<'py> Kw<'_, 'py> {
    /// The argument `name` when given and not `None`.
    fn get(&self, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.dict {
            Some(d) => Ok(d.get_item(name)?.filter(|v| !v.is_none())),
            None => Ok(None),
        }
    }

    pub(crate) fn string(&self, name: &str) -> PyResult<Option<String>> {
        self.get(name)?.map(|v| v.extract::<String>()).transpose()
    }

    pub(crate) fn usize(&self, name: &str) -> PyResult<Option<usize>> {
        self.get(name)?.map(|v| v.extract::<usize>()).transpose()
    }

    pub(crate) fn f64(&self, name: &str) -> PyResult<Option<f64>> {
        self.get(name)?.map(|v| v.extract::<f64>()).transpose()
    }

    pub(crate) fn flag(&self, name: &str) -> PyResult<bool> {
        Ok(self.get(name)?.map(|v| v.extract::<bool>()).transpose()?.unwrap_or(false))
    }

    pub(crate) fn floats(&self, name: &str) -> PyResult<Vec<f64>> {
        Ok(self.get(name)?.map(|v| v.extract::<Vec<f64>>()).transpose()?.unwrap_or_default())
    }

    pub(crate) fn strings(&self, name: &str) -> PyResult<Vec<String>> {
        Ok(self.get(name)?.map(|v| v.extract::<Vec<String>>()).transpose()?.unwrap_or_default())
    }

    pub(crate) fn pair(&self, name: &str) -> PyResult<Option<(u64, u64)>> {
        self.get(name)?.map(|v| v.extract::<(u64, u64)>()).transpose()
    }

    pub(crate) fn object(&self, name: &str) -> PyResult<Option<Py<PyAny>>> {
        Ok(self.get(name)?.map(Bound::unbind))
    }

    /// A required argument's value.
    pub(crate) fn required<T>(value: Option<T>, name: &str) -> PyResult<T> {
        value.ok_or_else(|| PyValueError::new_err(format!("the argument `{name}` is required")))
    }
}

/// A function of the module: keyword arguments in, a Python object out.
pub(crate) type Function = fn(Python<'_>, &Kw<'_, '_>) -> PyResult<Py<PyAny>>;

/// Add `f` to `m` as `name`, with its docstring.
pub(crate) fn add(m: &Bound<'_, PyModule>, name: &'static CStr, doc: &'static CStr, f: Function) -> PyResult<()> {
    let closure = move |args: &Bound<'_, pyo3::types::PyTuple>, kwargs: Option<&Bound<'_, PyDict>>| {
        if !args.is_empty() {
            return Err(PyTypeError::new_err(format!("_bmac.{} takes keyword arguments only", name.to_string_lossy())));
        }
        f(args.py(), &Kw { dict: kwargs })
    };
    let function = PyCFunction::new_closure(m.py(), Some(name), Some(doc), closure)?;
    m.add(name.to_string_lossy().as_ref(), function)
}

/// The module's definition (one static, as CPython's single-phase initialisation wants).
static mut MODULE: ffi::PyModuleDef = ffi::PyModuleDef {
    m_base: ffi::PyModuleDef_HEAD_INIT,
    m_name: c"_bmac".as_ptr(),
    m_doc: c"The compiled extension of bmac: the CLI's code paths, returning its JSON and CSV texts.".as_ptr(),
    m_size: 0,
    m_methods: std::ptr::null_mut(),
    m_slots: std::ptr::null_mut(),
    m_traverse: None,
    m_clear: None,
    m_free: None,
};

/// The entry point CPython calls on `import bmac._bmac`.
///
/// # Safety
/// Called by the interpreter only, with the GIL held.
#[allow(non_snake_case)]
#[no_mangle]
pub unsafe extern "C" fn PyInit__bmac() -> *mut ffi::PyObject {
    let module = ffi::PyModule_Create(std::ptr::addr_of_mut!(MODULE));
    if module.is_null() {
        return module;
    }
    Python::attach(|py| {
        let bound = Bound::from_owned_ptr(py, module);
        let filled = bound.cast::<PyModule>().map_err(PyErr::from).and_then(|m| crate::populate(m));
        match filled {
            Ok(()) => bound.into_ptr(),
            Err(e) => {
                e.restore(py);
                std::ptr::null_mut()
            }
        }
    })
}
