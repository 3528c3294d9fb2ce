//! The package's exceptions: `SpecError` (a spec, a path into it or a sweep that is wrong, with
//! `file`, `line`, `column` and `message`, the message the command line prints), `PathError`
//! (a `SpecError` for a path of `Spec.set`, with its `path`) and `RunError` (a run that cannot
//! start, or failed).

use std::path::Path;

use cohort::error::{Location, SpecError as CohortSpecError};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(cohort, SpecError, PyValueError, "A spec, a path into it or a sweep is wrong.");
pyo3::create_exception!(cohort, PathError, SpecError, "A path of `Spec.set` names no value of the spec.");
pyo3::create_exception!(cohort, RunError, PyRuntimeError, "A run could not start, or failed.");

/// A `SpecError` (or a subclass) with its attributes set.
pub fn located<E: pyo3::PyTypeInfo>(
    py: Python<'_>,
    message: String,
    file: Option<&Path>,
    location: Option<&Location>,
) -> PyErr {
    let err = PyErr::new::<E, _>(message.clone());
    let value = err.value(py);
    let set = |name: &str, v: Py<PyAny>| {
        let _ = value.setattr(name, v);
    };
    set("message", message.into_pyobject(py).map(|s| s.into_any().unbind()).unwrap_or_else(|_| py.None()));
    set(
        "file",
        match file {
            Some(f) => {
                f.display().to_string().into_pyobject(py).map(|s| s.into_any().unbind()).unwrap_or_else(|_| py.None())
            }
            None => py.None(),
        },
    );
    let number = |n: Option<usize>| match n {
        Some(n) => n.into_pyobject(py).map(|v| v.into_any().unbind()).unwrap_or_else(|_| py.None()),
        None => py.None(),
    };
    set("line", number(location.map(|l| l.line)));
    set("column", number(location.map(|l| l.column)));
    err
}

/// The Python error of a spec error: its message is what `cohort check` prints first.
pub fn spec_error(py: Python<'_>, e: &CohortSpecError) -> PyErr {
    match e {
        CohortSpecError::Io { path, .. } => located::<SpecError>(py, e.to_string(), Some(path), None),
        CohortSpecError::Parse { file, location, .. } => {
            located::<SpecError>(py, e.to_string(), Some(file), Some(location))
        }
        CohortSpecError::Invalid { file, location, .. } => {
            located::<SpecError>(py, e.to_string(), Some(file), location.as_ref())
        }
    }
}

/// A run that cannot start or failed.
pub fn run_error(message: impl Into<String>) -> PyErr {
    RunError::new_err(message.into())
}
