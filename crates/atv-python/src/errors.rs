//! Library errors as Python exceptions: one class per kind of failure, each carrying the
//! library error's fields as attributes, never only a sentence.

use atv::vehicle::VehicleError as RustVehicleError;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _atv,
    AtvError,
    PyException,
    "Base class of every error the atv library raises."
);
create_exception!(
    _atv,
    VehicleError,
    AtvError,
    "A vehicle that cannot be read, changed or validated. `problems` lists every problem as \
     a dict with `path` (the field path, e.g. `units[1].mass_kg`), `value` and `expected`."
);
create_exception!(
    _atv,
    SolveError,
    AtvError,
    "No static attitude at the strokes asked for. `kind` says why: `stroke_out_of_range`, \
     `no_equilibrium`, `cannot_stand` or `below_ground`; `stroke_changes_mm` are the strokes."
);

/// One problem of a [`VehicleError`], as Python sees it: a dict with `path`, `value`,
/// `expected`.
fn problem<'py>(
    py: Python<'py>,
    path: &str,
    value: &str,
    expected: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let item = PyDict::new(py);
    item.set_item("path", path)?;
    item.set_item("value", value)?;
    item.set_item("expected", expected)?;
    Ok(item)
}

/// `atv.VehicleError` for a vehicle that could not be loaded, with every problem and its
/// field path; `origin` names where the vehicle came from, for the message.
pub fn vehicle_error(py: Python<'_>, origin: &str, error: &RustVehicleError) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let problems: Vec<Bound<'_, PyDict>> = match error {
            RustVehicleError::Invalid(errors) => errors
                .problems()
                .iter()
                .map(|p| problem(py, &p.path, &p.value, &p.expected))
                .collect::<PyResult<_>>()?,
            RustVehicleError::Schema { path, message, .. } => {
                vec![problem(py, path, "", message)?]
            }
            RustVehicleError::Syntax { message, .. } => {
                vec![problem(py, "(top level)", "", message)?]
            }
            RustVehicleError::Override(error) => {
                use atv::vehicle::OverrideError as O;
                let (path, value) = match error {
                    O::NotAnAssignment { text } => (text.as_str(), ""),
                    O::BadPath { path, .. } | O::NoSuchField { path, .. } => (path.as_str(), ""),
                    O::BadValue { path, value, .. } => (path.as_str(), value.as_str()),
                    _ => ("", ""),
                };
                vec![problem(py, path, value, &error.to_string())?]
            }
            other => vec![problem(py, "", "", &other.to_string())?],
        };
        let exception = VehicleError::new_err(format!("{origin}: {error}"));
        exception.value(py).setattr("problems", problems)?;
        Ok(exception)
    };
    build().unwrap_or_else(|failure| failure)
}

/// The `kind` of a [`SolveError`]: why a static solve found no attitude.
pub fn solve_kind(error: &atv::dynamics::SolveError) -> &'static str {
    use atv::dynamics::SolveError as S;
    match error {
        S::Stroke(_) => "stroke_out_of_range",
        S::NoEquilibrium { .. } => "no_equilibrium",
        S::CannotStand { .. } => "cannot_stand",
        S::BelowGround { .. } => "below_ground",
        _ => "other",
    }
}

/// A Python argument outside what the call takes: `ValueError` naming the argument.
pub fn bad_argument(name: &str, why: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {why}"))
}
