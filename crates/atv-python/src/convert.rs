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

/// What `json.dumps` cannot write itself: a numpy scalar (`np.float64`, `np.int64`) as the
/// Python number it holds (`.item()`); anything else is a `TypeError`, as json.dumps says.
#[pyfunction]
fn json_default<'py>(value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let numpy_scalar = value
        .get_type()
        .module()
        .is_ok_and(|module| module == "numpy");
    if numpy_scalar && value.hasattr("item")? {
        return value.call_method0("item");
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "Object of type {} is not JSON serializable",
        value.get_type().name()?
    )))
}

/// A Python object (a vehicle-file dict) as JSON text, by `json.dumps` (numpy scalars
/// taken as the numbers they hold); NaN and infinities are refused (they are not JSON).
pub fn python_to_json(value: &Bound<'_, PyAny>) -> PyResult<String> {
    let py = value.py();
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("allow_nan", false)?;
    kwargs.set_item("default", wrap_pyfunction!(json_default, py)?)?;
    py.import("json")?
        .getattr("dumps")?
        .call((value,), Some(&kwargs))?
        .extract()
}
