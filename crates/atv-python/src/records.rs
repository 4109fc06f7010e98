//! Results as Python objects: each wraps one of the library's records (`atv::records`),
//! the types the command line's JSON is made from. `to_json()` is that JSON, byte for
//! byte; `to_dict()` is it parsed; every top-level key is also an attribute
//! (`attitude.eta1_deg`), looked up in the record, so no key is named twice.

use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;

/// The JSON text and its parsed form, shared by every result class.
struct Parsed {
    text: String,
    data: Py<PyDict>,
}

impl Parsed {
    fn new<T: Serialize>(py: Python<'_>, record: &T) -> PyResult<Parsed> {
        let text = atv::records::to_json(record)
            .map_err(|error| pyo3::exceptions::PyValueError::new_err(error.to_string()))?;
        let data = crate::convert::parse_json(py, &text)?
            .cast_into::<PyDict>()?
            .unbind();
        Ok(Parsed { text, data })
    }

    fn attribute(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.data
            .bind(py)
            .get_item(name)?
            .map(Bound::unbind)
            .ok_or_else(|| PyAttributeError::new_err(name.to_string()))
    }

    fn keys(&self, py: Python<'_>) -> Vec<String> {
        self.data
            .bind(py)
            .keys()
            .iter()
            .filter_map(|key| key.extract().ok())
            .collect()
    }
}

/// Defines a result class over a record type.
macro_rules! result_class {
    ($name:ident, $python:literal, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(module = "atv", name = $python, frozen)]
        pub struct $name {
            parsed: Parsed,
        }

        impl $name {
            /// The result of `record`.
            pub fn new<T: Serialize>(py: Python<'_>, record: &T) -> PyResult<$name> {
                Ok($name {
                    parsed: Parsed::new(py, record)?,
                })
            }
        }

        #[pymethods]
        impl $name {
            /// The command line's JSON keys and values, as a new dict.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                crate::convert::parse_json(py, &self.parsed.text)
            }

            /// The command line's `--format json` output, byte for byte.
            fn to_json(&self) -> String {
                self.parsed.text.clone()
            }

            /// The top-level keys, in the record's order.
            fn keys(&self, py: Python<'_>) -> Vec<String> {
                self.parsed.keys(py)
            }

            fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
                self.parsed.attribute(py, name)
            }

            fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
                self.parsed
                    .attribute(py, name)
                    .map_err(|_| pyo3::exceptions::PyKeyError::new_err(name.to_string()))
            }

            fn __contains__(&self, py: Python<'_>, name: &str) -> bool {
                self.parsed.attribute(py, name).is_ok()
            }

            fn __dir__(&self, py: Python<'_>) -> Vec<String> {
                let mut names = self.parsed.keys(py);
                names.extend(["keys", "to_dict", "to_json"].map(String::from));
                names
            }

            fn __repr__(&self, py: Python<'_>) -> String {
                format!(
                    concat!("atv.", $python, "({})"),
                    self.parsed.keys(py).join(", ")
                )
            }
        }
    };
}

result_class!(
    Attitude,
    "Attitude",
    "A static attitude (`atv attitude`): every unit, wheel and joint; keys as the command line's JSON."
);
result_class!(
    PressureResult,
    "Pressure",
    "Track pressures at rest (`atv pressure`), linear and/or quadratic."
);
result_class!(
    Drive,
    "Drive",
    "A driving state (`atv drive`): slip, traction per track, joint forces."
);
result_class!(
    DriveSweep,
    "DriveSweep",
    "Driving states over accelerations (`atv drive --accel-from …`), with the sign changes of each joint's force."
);
result_class!(
    CapabilityResult,
    "Capability",
    "The climbable wall (`atv capability`): each crossing phase's best, and the clearances for a wall."
);
result_class!(
    PlanResult,
    "Plan",
    "A wall-crossing plan (`atv plan`): phases, key states, samples, checks, total_duration_s."
);

result_class!(
    CrossResult,
    "Crossing",
    "A simulated crossing of a terrain (`atv cross`): crosses, failure, samples."
);

result_class!(
    ObstacleCapabilityResult,
    "ObstacleCapability",
    "The largest obstacle of a kind the crossing simulation crosses (`atv capability --obstacle`): with_pitch, without_pitch, with_pitch_candidates."
);

/// Registers the result classes.
pub fn add_classes(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<Attitude>()?;
    module.add_class::<PressureResult>()?;
    module.add_class::<Drive>()?;
    module.add_class::<DriveSweep>()?;
    module.add_class::<CapabilityResult>()?;
    module.add_class::<PlanResult>()?;
    module.add_class::<CrossResult>()?;
    module.add_class::<ObstacleCapabilityResult>()?;
    Ok(())
}
