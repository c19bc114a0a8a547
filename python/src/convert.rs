//! JSON-shaped answers into Python: objects into dicts, numbers into floats (ints where
//! JSON has integers), and an array of numbers into a numpy float64 array, which is what
//! a user plots or sums.

use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    match v {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(n) => match n.as_i64() {
            Some(i) if !n.is_f64() => i.into_bound_py_any(py),
            _ => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_number) => {
            let xs: Vec<f64> = a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
            Ok(PyArray1::from_vec(py, xs).into_any())
        }
        Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_py(py, x)?)?;
            }
            Ok(l.into_any())
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            Ok(d.into_any())
        }
    }
}

/// A session's answer computed without the GIL (a mission or a performance sweep takes
/// milliseconds), then as Python; its refusal as a `TaillessError`.
pub fn answer<'py>(
    py: Python<'py>,
    work: impl FnOnce() -> Result<Value, String> + pyo3::marker::Ungil,
) -> PyResult<Bound<'py, PyAny>> {
    let v = py.detach(work).map_err(crate::refused)?;
    to_py(py, &v)
}

/// A serde value (a reader's answer) as Python, through its JSON form.
pub fn serialized<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(v).map_err(crate::refused)?;
    to_py(py, &json)
}
