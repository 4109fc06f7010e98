//! `vehicle.sweep(step_mm=0.5)`: the static attitude over a range of common stroke
//! changes, solved by the library's parallel sweep with the GIL released, as named numpy
//! columns.

use std::collections::HashMap;

use atv::dynamics::{StaticAttitude, sweep_common};
use atv::vehicle::Vehicle as RustVehicle;
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Serialize;

use crate::MM_PER_M;
use crate::errors::bad_argument;
use crate::table::{Column, Table};

/// Most points a sweep from Python may have: it is held in memory, about a kilobyte a
/// point for a two-unit vehicle (the command line streams up to 10 million rows).
pub const MAX_SWEEP_POINTS: usize = 1_000_000;

/// One row of a sweep: a provisional set of the command line's sweep columns, until the
/// library's own sweep records (issue 12) give every column.
#[derive(Serialize)]
struct Row {
    stroke_change_mm: f64,
    eta1_deg: f64,
    eta2_deg: f64,
    link_angle_deg: f64,
    wall_height_mm: f64,
    lowest_hitch_height_mm: f64,
}

impl Row {
    fn new(change_mm: f64, attitude: &StaticAttitude) -> Row {
        let pitch = |unit: usize| {
            attitude
                .units
                .get(unit)
                .map_or(0.0, |u| u.pitch.to_degrees())
        };
        Row {
            stroke_change_mm: change_mm,
            eta1_deg: pitch(0),
            eta2_deg: pitch(1),
            link_angle_deg: attitude
                .joints
                .first()
                .map_or(0.0, |j| j.link_angle.to_degrees()),
            wall_height_mm: attitude.wall_height() * MM_PER_M,
            lowest_hitch_height_mm: attitude.lowest_hitch_height() * MM_PER_M,
        }
    }
}

/// A point of the sweep at which the vehicle has no attitude.
struct Failure {
    stroke_change_mm: f64,
    kind: &'static str,
    message: String,
}

/// What a sweep computed, before it is handed to Python.
struct Computed {
    table: Table,
    failures: Vec<Failure>,
}

/// Solves the sweep on the library's thread pool; called with the GIL released.
fn compute(vehicle: &RustVehicle, changes_mm: &[f64]) -> Result<Computed, String> {
    let changes: Vec<f64> = changes_mm.iter().map(|mm| mm / MM_PER_M).collect();
    let results = sweep_common(vehicle, &changes);
    let mut table = Table::new();
    let mut failures = Vec::new();
    for (result, &change_mm) in results.iter().zip(changes_mm) {
        match result {
            Ok(attitude) => table
                .push(&Row::new(change_mm, attitude))
                .map_err(|error| error.to_string())?,
            Err(error) => failures.push(Failure {
                stroke_change_mm: change_mm,
                kind: crate::errors::solve_kind(error),
                message: error.to_string(),
            }),
        }
    }
    Ok(Computed { table, failures })
}

/// The stroke changes of a sweep, mm, checked against the vehicle's range.
fn grid(
    vehicle: &RustVehicle,
    step_mm: f64,
    from_mm: Option<f64>,
    to_mm: Option<f64>,
) -> PyResult<Vec<f64>> {
    let (low, high) = atv::kinematics::mechanism::common_stroke_change_range(vehicle.joints());
    let (low_mm, high_mm) = (low * MM_PER_M, high * MM_PER_M);
    // The range ends computed in metres and scaled may miss a millimetre value typed by
    // hand by a few ulps; a nanometre of slack takes them.
    let slack_mm = 1e-6;
    let from = from_mm.unwrap_or(low_mm);
    let to = to_mm.unwrap_or(high_mm);
    for (name, value) in [("from_mm", from), ("to_mm", to)] {
        if !(value >= low_mm - slack_mm && value <= high_mm + slack_mm) {
            return Err(bad_argument(
                name,
                format!(
                    "{value} is outside the stroke-change range every cylinder takes, {low_mm} to {high_mm} mm"
                ),
            ));
        }
    }
    let points = atv::numeric::by_step(from, to, step_mm, MAX_SWEEP_POINTS).map_err(|error| {
        use atv::numeric::GridError as G;
        match error {
            G::BadStep { .. } => {
                bad_argument("step_mm", format!("{step_mm}: must be a number > 0"))
            }
            G::TooManyPoints { .. } => bad_argument(
                "step_mm",
                format!(
                    "{step_mm} from {from} to {to} mm gives more than {MAX_SWEEP_POINTS} points"
                ),
            ),
            _ => bad_argument("from_mm", format!("{from} to {to}: need from_mm ≤ to_mm")),
        }
    })?;
    Ok(points.map(|mm| mm.clamp(low_mm, high_mm)).collect())
}

/// Runs a sweep: the grid checked, the solves with the GIL released, the columns handed
/// to numpy without a copy.
pub fn run(
    py: Python<'_>,
    vehicle: &RustVehicle,
    step_mm: f64,
    from_mm: Option<f64>,
    to_mm: Option<f64>,
) -> PyResult<Sweep> {
    let changes_mm = grid(vehicle, step_mm, from_mm, to_mm)?;
    let computed = py
        .detach(|| compute(vehicle, &changes_mm))
        .map_err(PyRuntimeError::new_err)?;
    let rows = computed.table.rows();
    let mut names = Vec::new();
    let mut arrays = Vec::new();
    for (name, column) in computed.table.into_columns() {
        let array: Py<PyAny> = match column {
            Column::Float(values) => PyArray1::from_vec(py, values).into_any().unbind(),
            Column::Int(values) => PyArray1::from_vec(py, values).into_any().unbind(),
            Column::Text(values) => numpy_text(py, values)?.unbind(),
        };
        names.push(name);
        arrays.push(array);
    }
    let failures = computed
        .failures
        .into_iter()
        .map(|failure| {
            let item = PyDict::new(py);
            item.set_item("stroke_change_mm", failure.stroke_change_mm)?;
            item.set_item("kind", failure.kind)?;
            item.set_item("message", failure.message)?;
            Ok(item.into_any().unbind())
        })
        .collect::<PyResult<Vec<_>>>()?;
    let index = names
        .iter()
        .enumerate()
        .map(|(i, name)| (name.clone(), i))
        .collect();
    Ok(Sweep {
        names,
        arrays,
        index,
        rows,
        failures,
    })
}

/// A column of words as a numpy array of str.
fn numpy_text<'py>(py: Python<'py>, values: Vec<String>) -> PyResult<Bound<'py, PyAny>> {
    let list = PyList::new(py, values)?;
    py.import("numpy")?.getattr("array")?.call1((list,))
}

/// The result of `Vehicle.sweep`: a read-only mapping from column name (its unit in its
/// name, e.g. `eta1_deg`) to a numpy array with one value per solved stroke, in stroke
/// order. `failures` lists the strokes at which the vehicle has no attitude (left out of
/// the columns).
#[pyclass(module = "atv", frozen)]
pub struct Sweep {
    names: Vec<String>,
    arrays: Vec<Py<PyAny>>,
    index: HashMap<String, usize>,
    rows: usize,
    failures: Vec<Py<PyAny>>,
}

#[pymethods]
impl Sweep {
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.index
            .get(name)
            .map(|&i| self.arrays[i].clone_ref(py))
            .ok_or_else(|| PyKeyError::new_err(name.to_string()))
    }

    fn __len__(&self) -> usize {
        self.names.len()
    }

    fn __contains__(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyList::new(py, &self.names)?
            .as_any()
            .try_iter()?
            .into_any())
    }

    /// The column names, in row order.
    fn keys(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The columns, in the order of `keys()`.
    fn values(&self, py: Python<'_>) -> Vec<Py<PyAny>> {
        self.arrays.iter().map(|a| a.clone_ref(py)).collect()
    }

    /// (name, column) pairs.
    fn items(&self, py: Python<'_>) -> Vec<(String, Py<PyAny>)> {
        self.names
            .iter()
            .cloned()
            .zip(self.arrays.iter().map(|a| a.clone_ref(py)))
            .collect()
    }

    /// The column `name`, or `default`.
    #[pyo3(signature = (name, default=None))]
    fn get(&self, py: Python<'_>, name: &str, default: Option<Py<PyAny>>) -> Option<Py<PyAny>> {
        match self.index.get(name) {
            Some(&i) => Some(self.arrays[i].clone_ref(py)),
            None => default,
        }
    }

    /// Number of solved strokes (the length of every column).
    #[getter]
    fn row_count(&self) -> usize {
        self.rows
    }

    /// The strokes at which the vehicle has no attitude: dicts with `stroke_change_mm`,
    /// `kind` (as `SolveError.kind`) and `message`.
    #[getter]
    fn failures(&self, py: Python<'_>) -> Vec<Py<PyAny>> {
        self.failures.iter().map(|f| f.clone_ref(py)).collect()
    }

    /// The columns as a dict of numpy arrays.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, array) in self.names.iter().zip(&self.arrays) {
            dict.set_item(name, array.bind(py))?;
        }
        Ok(dict)
    }

    /// The columns as a pandas DataFrame (pandas must be installed).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas")?;
        pandas.getattr("DataFrame")?.call1((self.to_dict(py)?,))
    }

    fn __repr__(&self) -> String {
        format!(
            "atv.Sweep({} rows × {} columns{})",
            self.rows,
            self.names.len(),
            if self.failures.is_empty() {
                String::new()
            } else {
                format!(", {} strokes without an attitude", self.failures.len())
            }
        )
    }
}
