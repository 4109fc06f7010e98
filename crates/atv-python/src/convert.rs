//! Library values to Python objects and back, through JSON: `to_dict()` is exactly what
//! `json.loads` makes of the command line's `--format json` output, since both come from
//! the same `Serialize` types by the same serializer (serde_json).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::Serialize;

/// `value` as JSON text.
pub fn to_json<T: Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|error| PyValueError::new_err(error.to_string()))
}

/// `value` as Python objects (dicts, lists, floats, ints, strings, None), by `json.loads`.
pub fn json_to_python<'py, T: Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    parse_json(py, &to_json(value)?)
}

/// JSON text as Python objects, by `json.loads`.
pub fn parse_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.getattr("loads")?.call1((text,))
}

/// A Python object (a vehicle-file dict) as JSON text, by `json.dumps`; NaN and infinities
/// are refused (they are not JSON).
pub fn python_to_json(value: &Bound<'_, PyAny>) -> PyResult<String> {
    let py = value.py();
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("allow_nan", false)?;
    py.import("json")?
        .getattr("dumps")?
        .call((value,), Some(&kwargs))?
        .extract()
}
