//! Library errors as Python exceptions: one class per kind of failure, each carrying the
//! library error's fields as attributes, never only a sentence.

use atv::vehicle::VehicleError as RustVehicleError;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    atv,
    AtvError,
    PyException,
    "Base class of every error the atv library raises."
);
create_exception!(
    atv,
    VehicleError,
    AtvError,
    "A vehicle that cannot be read, changed or validated. `problems` lists every problem as \
     a dict with `path` (the field path, e.g. `units[1].mass_kg`), `value` and `expected`."
);
create_exception!(
    atv,
    SolveError,
    AtvError,
    "No static attitude at the strokes asked for. `kind` says why: `stroke_out_of_range`, \
     `no_equilibrium`, `cannot_stand` or `below_ground`; `stroke_changes_mm` are the strokes."
);

create_exception!(
    atv,
    DriveError,
    AtvError,
    "No driving state for the condition asked (`kind`: e.g. `bad_condition`, `traction_limit`, \
     `overturns`); a failed attitude raises `SolveError` instead."
);
create_exception!(
    atv,
    CapabilityError,
    AtvError,
    "No climbing capability or clearance (`kind`: e.g. `not_climbable`, `nowhere_stands`)."
);
create_exception!(
    atv,
    PlanError,
    AtvError,
    "No wall-crossing plan for the request (`kind`: e.g. `too_short`, `no_feasible_speed`); \
     request values out of range are ValueError naming the argument."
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

/// `atv.SolveError` for a static solve that found no attitude.
pub fn solve_error(py: Python<'_>, error: &atv::dynamics::SolveError) -> PyErr {
    use atv::dynamics::SolveError as S;
    let build = || -> PyResult<PyErr> {
        let strokes: Option<&[f64]> = match error {
            S::NoEquilibrium { stroke_changes, .. }
            | S::CannotStand { stroke_changes, .. }
            | S::BelowGround { stroke_changes, .. } => Some(stroke_changes),
            _ => None,
        };
        let exception = SolveError::new_err(error.to_string());
        let value = exception.value(py);
        value.setattr("kind", kind_of(error))?;
        value.setattr(
            "stroke_changes_mm",
            strokes.map(|s| s.iter().map(|m| m * 1e3).collect::<Vec<f64>>()),
        )?;
        Ok(exception)
    };
    build().unwrap_or_else(|failure| failure)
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
pub fn kind_of(error: &atv::dynamics::SolveError) -> &'static str {
    use atv::dynamics::SolveError as S;
    match error {
        S::Stroke(_) => "stroke_out_of_range",
        S::NoEquilibrium { .. } => "no_equilibrium",
        S::CannotStand { .. } => "cannot_stand",
        S::BelowGround { .. } => "below_ground",
        _ => "other",
    }
}

/// A library error's variant name in snake case (`TractionLimit` → `traction_limit`),
/// read from its `Debug` form, which starts with it: the `kind` of the exception.
fn variant_kind(error: &impl std::fmt::Debug) -> String {
    let debug = format!("{error:?}");
    let name = debug
        .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
        .next()
        .unwrap_or_default();
    let mut kind = String::with_capacity(name.len() + 4);
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                kind.push('_');
            }
            kind.push(c.to_ascii_lowercase());
        } else {
            kind.push(c);
        }
    }
    kind
}

/// An exception of class `E` with the library error's message and `kind`.
fn with_kind<E: pyo3::PyTypeInfo>(
    py: Python<'_>,
    error: &(impl std::fmt::Display + std::fmt::Debug),
) -> PyErr {
    let exception = PyErr::new::<E, _>(error.to_string());
    match exception.value(py).setattr("kind", variant_kind(error)) {
        Ok(()) => exception,
        Err(failure) => failure,
    }
}

/// `atv.DriveError`, or `atv.SolveError` for an attitude that could not be solved.
pub fn drive_error(py: Python<'_>, error: &atv::dynamics::DriveError) -> PyErr {
    match error {
        atv::dynamics::DriveError::Attitude(error) => solve_error(py, error),
        other => with_kind::<DriveError>(py, other),
    }
}

/// `atv.CapabilityError`, or `atv.SolveError` for an attitude that could not be solved.
pub fn capability_error(py: Python<'_>, error: &atv::planning::CapabilityError) -> PyErr {
    match error {
        atv::planning::CapabilityError::Solve(error) => solve_error(py, error),
        other => with_kind::<CapabilityError>(py, other),
    }
}

/// `atv.PlanError`, or the error of the capability search or driving state inside it.
pub fn plan_error(py: Python<'_>, error: &atv::planning::PlanError) -> PyErr {
    use atv::planning::PlanError as P;
    match error {
        P::Capability(error) => capability_error(py, error),
        P::Drive(error) => drive_error(py, error),
        other => with_kind::<PlanError>(py, other),
    }
}

/// A Python argument outside what the call takes: `ValueError` naming the argument.
pub fn bad_argument(name: &str, why: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {why}"))
}
