//! A Python value as a value written into a spec (`cohort::sweep::value::Value`): `bool`,
//! `int`, `float`, `str` (written as a RON string), a tuple or list of these (a position), or,
//! with `raw=True`, a `str` of RON text written as it is (`"Tanh(500.0)"`, `"Freeze"`).

use cohort::sweep::value::Value;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};

/// The spec value of a Python object.
pub fn to_value(v: &Bound<'_, PyAny>, raw: bool) -> PyResult<Value> {
    if raw {
        return match v.cast::<PyString>() {
            Ok(s) => Ok(Value::Raw(s.to_str()?.to_string())),
            Err(_) => Err(PyTypeError::new_err("raw=True takes the value as a str of RON text")),
        };
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(Value::Int(v.extract::<i64>()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(v.extract::<f64>()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::Str(s.to_str()?.to_string()));
    }
    if v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>() {
        let items: PyResult<Vec<Value>> = v.try_iter()?.map(|x| to_value(&x?, false)).collect();
        return Ok(Value::Seq(items?));
    }
    // numpy scalars and other numbers
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "cannot write a {} into a spec: give a bool, int, float, str, a tuple or list of them, or RON text with raw=True",
        v.get_type().name()?
    )))
}
