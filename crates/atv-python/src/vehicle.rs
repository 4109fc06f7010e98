//! `atv.Vehicle`: a validated vehicle, made from the paper's, a file or a dict, changed by
//! `with_set` as on the command line.

use std::path::PathBuf;

use atv::vehicle::{
    Override, RawVehicle, Vehicle as RustVehicle, VehicleError as RustVehicleError,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};

use crate::convert::{json_to_python, python_to_json};
use crate::errors::vehicle_error;

/// A vehicle that passed validation (every `Vehicle` does): the chain of tracked units and
/// their pitch joints. Immutable; `with_set` returns a changed copy.
#[pyclass(module = "atv", frozen)]
pub struct Vehicle {
    pub(crate) inner: RustVehicle,
}

impl Vehicle {
    /// Validates `raw` (from `origin`, for messages).
    fn validated(py: Python<'_>, origin: &str, raw: &RawVehicle) -> PyResult<Vehicle> {
        raw.validate()
            .map(|inner| Vehicle { inner })
            .map_err(|errors| vehicle_error(py, origin, &RustVehicleError::Invalid(errors)))
    }

    /// Reads vehicle-file text the way the command line reads a file.
    fn from_text(py: Python<'_>, origin: &str, text: &str) -> PyResult<Vehicle> {
        let raw =
            atv::vehicle::parse_raw(text).map_err(|error| vehicle_error(py, origin, &error))?;
        Vehicle::validated(py, origin, &raw)
    }
}

/// A value for `with_set`, written as the command line's `--set PATH=VALUE` would be.
fn override_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    // bool is an int in Python; no vehicle field takes one.
    if value.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(
            "with_set: value must be a number or a string, not a bool",
        ));
    }
    if value.is_instance_of::<PyInt>() || value.is_instance_of::<PyFloat>() {
        // repr gives the shortest text that reads back as the same float.
        return Ok(value.repr()?.to_string());
    }
    if let Ok(text) = value.cast::<PyString>() {
        return Ok(text.to_string());
    }
    Err(PyTypeError::new_err(format!(
        "with_set: value must be a number or a string, not {}",
        value.get_type().name()?
    )))
}

#[pymethods]
impl Vehicle {
    /// The paper's vehicle (Li et al., Biomimetics 2026, Tables 3–4).
    #[staticmethod]
    fn paper() -> Vehicle {
        Vehicle {
            inner: RustVehicle::paper(),
        }
    }

    /// Reads and validates a vehicle file (JSON, file units in field names).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Vehicle> {
        let text = std::fs::read_to_string(&path)?;
        Vehicle::from_text(py, &format!("vehicle file {}", path.display()), &text)
    }

    /// Reads and validates vehicle-file text (JSON).
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Vehicle> {
        Vehicle::from_text(py, "vehicle JSON", text)
    }

    /// Validates a vehicle file held as a dict (the form `to_dict` returns): unknown fields
    /// are refused and every problem is listed with its field path.
    #[staticmethod]
    fn from_dict(py: Python<'_>, data: &Bound<'_, PyAny>) -> PyResult<Vehicle> {
        let text = python_to_json(data)?;
        let origin = "vehicle dict";
        let raw = atv::vehicle::parse_raw(&text).map_err(|error| {
            // Lines and columns of the JSON text made from the dict mean nothing to its
            // author: the field path says where.
            let error = match error {
                RustVehicleError::Schema { path, message, .. } => RustVehicleError::Schema {
                    path,
                    position: None,
                    message,
                },
                other => other,
            };
            vehicle_error(py, origin, &error)
        })?;
        Vehicle::validated(py, origin, &raw)
    }

    /// The vehicle file this vehicle was validated from, as a dict (file units in field
    /// names, e.g. `units[0]["mass_kg"]`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(py, &self.inner.to_raw())
    }

    /// The vehicle file as JSON text.
    fn to_json(&self) -> PyResult<String> {
        crate::convert::to_json(&self.inner.to_raw())
    }

    /// A copy with one vehicle-file field changed, as the command line's
    /// `--set PATH=VALUE`: `path` as the file spells it (`units[1].mass_kg`, `[*]` for
    /// every element), `value` in the field's own unit; then validated like a file.
    fn with_set(&self, py: Python<'_>, path: &str, value: &Bound<'_, PyAny>) -> PyResult<Vehicle> {
        let assignment = format!("{path}={}", override_text(value)?);
        let origin = format!("with_set({path:?})");
        let item: Override = assignment
            .parse()
            .map_err(|error| vehicle_error(py, &origin, &RustVehicleError::Override(error)))?;
        let raw = atv::vehicle::apply_overrides(&self.inner.to_raw(), &[item])
            .map_err(|error| vehicle_error(py, &origin, &error))?;
        Vehicle::validated(py, &origin, &raw)
    }

    /// Number of tracked units, front to back.
    #[getter]
    fn unit_count(&self) -> usize {
        self.inner.unit_count()
    }

    /// Number of pitch cylinders, 2 per joint, in chain order (joint 1 front, joint 1 rear, …).
    #[getter]
    fn cylinder_count(&self) -> usize {
        self.inner.cylinder_count()
    }

    /// The stroke changes every cylinder can take, mm: (full retraction, full extension).
    #[getter]
    fn stroke_change_range_mm(&self) -> (f64, f64) {
        let (low, high) =
            atv::kinematics::mechanism::common_stroke_change_range(self.inner.joints());
        (low * crate::MM_PER_M, high * crate::MM_PER_M)
    }

    /// The static attitude at every stroke change from `from_mm` to `to_mm` (default: the
    /// whole range every cylinder takes) by `step_mm`, all cylinders moved together: a
    /// mapping of unit-named numpy float64 columns (`s["eta1_deg"]`). Solved in parallel
    /// with the GIL released.
    #[pyo3(signature = (step_mm=0.5, from_mm=None, to_mm=None))]
    fn sweep(
        &self,
        py: Python<'_>,
        step_mm: f64,
        from_mm: Option<f64>,
        to_mm: Option<f64>,
    ) -> PyResult<crate::sweep::Sweep> {
        crate::sweep::run(py, &self.inner, step_mm, from_mm, to_mm)
    }

    fn __repr__(&self) -> String {
        format!(
            "atv.Vehicle({} units, {} cylinders)",
            self.inner.unit_count(),
            self.inner.cylinder_count()
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Vehicle>()
            .is_ok_and(|other| other.get().inner.to_raw() == self.inner.to_raw())
    }
}
