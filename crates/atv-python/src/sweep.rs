//! `vehicle.sweep(step_mm=0.5)`: the static attitude over a range of common stroke
//! changes, solved by the library's parallel sweep with the GIL released, as named numpy
//! columns.

use std::collections::HashMap;

use atv::dynamics::{SolveError, StaticSolver, sweep_common};
use atv::records::{SweepCell, SweepColumns, SweepRow};
use atv::vehicle::Vehicle as RustVehicle;
use numpy::PyArray1;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::MM_PER_M;
use crate::errors::bad_argument;

/// Most points a sweep from Python may have: it is held in memory, about a kilobyte a
/// point for a two-unit vehicle (the command line streams up to 10 million rows).
pub const MAX_SWEEP_POINTS: usize = 1_000_000;

/// One column's values: the kind of its cells in the first row.
enum Column {
    Float(Vec<f64>),
    Int(Vec<i64>),
    /// Words, as indices into the column's distinct words (a wheel state is one of three):
    /// numpy builds the str array from them in one indexing, not one object per row.
    Text {
        words: Vec<&'static str>,
        codes: Vec<u8>,
    },
}

/// The `status` column of the command line's rows: every row here is solved ("ok"), and
/// the strokes without an attitude are in `failures`, so it is left out.
const STATUS: &str = "status";

/// A point of the sweep at which the vehicle has no attitude.
struct Failure {
    stroke_change_mm: f64,
    kind: &'static str,
    message: String,
}

/// What a sweep computed, before it is handed to Python.
struct Computed {
    names: Vec<String>,
    columns: Vec<Column>,
    rows: usize,
    failures: Vec<Failure>,
}

/// Why a sweep gave no columns.
enum ComputeError {
    /// No attitude at neutral strokes, where the columns are named.
    Neutral(SolveError),
    /// A row that does not fit the columns (a bug: the records hold finite numbers).
    Cell(String),
}

/// Solves the sweep on the library's thread pool and collects the library's sweep rows
/// (`atv::records::SweepRow`, the command line's `atv sweep` rows) into columns; called
/// with the GIL released.
fn compute(
    vehicle: &RustVehicle,
    changes_mm: &[f64],
    compact: bool,
) -> Result<Computed, ComputeError> {
    let layout = SweepColumns::of(vehicle, compact).map_err(ComputeError::Neutral)?;
    let changes: Vec<f64> = changes_mm.iter().map(|mm| mm / MM_PER_M).collect();
    let results = sweep_common(vehicle, &changes);
    let keep: Vec<bool> = layout.names.iter().map(|name| name != STATUS).collect();
    // The kind of each column from the row at neutral strokes (where the columns are
    // named), so that a sweep with no solved stroke still has every column, empty.
    let neutral = StaticSolver::new(vehicle)
        .solve_common(0.0)
        .map_err(ComputeError::Neutral)?;
    let mut columns: Vec<Column> = SweepRow::solved(&layout, 0.0, &neutral)
        .cells
        .iter()
        .zip(&keep)
        .filter(|(_, keep)| **keep)
        .map(|(cell, _)| match cell {
            SweepCell::Count(_) => Column::Int(Vec::with_capacity(changes.len())),
            SweepCell::Word(_) => Column::Text {
                words: Vec::new(),
                codes: Vec::with_capacity(changes.len()),
            },
            SweepCell::Number(_) | SweepCell::Empty => {
                Column::Float(Vec::with_capacity(changes.len()))
            }
        })
        .collect();
    let mut rows = 0;
    let mut failures = Vec::new();
    for (result, (&change, &change_mm)) in results.iter().zip(changes.iter().zip(changes_mm)) {
        let attitude = match result {
            Ok(attitude) => attitude,
            Err(error) => {
                failures.push(Failure {
                    stroke_change_mm: change_mm,
                    kind: crate::errors::kind_of(error),
                    message: error.to_string(),
                });
                continue;
            }
        };
        let row = SweepRow::solved(&layout, change, attitude);
        let cells = row.cells.iter().zip(&keep).filter(|(_, keep)| **keep);
        for (column, (cell, _)) in columns.iter_mut().zip(cells) {
            match (column, cell) {
                (Column::Float(values), SweepCell::Number(v)) if v.is_finite() => values.push(*v),
                (Column::Int(values), SweepCell::Count(n)) => {
                    values.push(i64::try_from(*n).unwrap_or(i64::MAX));
                }
                (Column::Text { words, codes }, SweepCell::Word(word)) => {
                    let code = match words.iter().position(|w| w == word) {
                        Some(code) => code,
                        None => {
                            words.push(word);
                            words.len() - 1
                        }
                    };
                    codes.push(u8::try_from(code).map_err(|_| {
                        ComputeError::Cell(format!(
                            "more than 256 distinct words in a column, at {change_mm} mm"
                        ))
                    })?);
                }
                // A solved row has a finite number in every number column (the records
                // hold no NaN); anything else would misalign the columns, so it is a
                // failure of this stroke, not a silent gap.
                (_, cell) => {
                    return Err(ComputeError::Cell(format!(
                        "the sweep row at {change_mm} mm has {cell:?} where the row at neutral strokes has another kind of cell"
                    )));
                }
            }
        }
        rows += 1;
    }
    let names = layout
        .names
        .into_iter()
        .zip(keep)
        .filter_map(|(name, keep)| keep.then_some(name))
        .collect();
    Ok(Computed {
        names,
        columns,
        rows,
        failures,
    })
}

/// The stroke changes of a sweep, mm, checked against the vehicle's range.
fn grid(
    vehicle: &RustVehicle,
    step_mm: f64,
    from_mm: Option<f64>,
    to_mm: Option<f64>,
) -> PyResult<Vec<f64>> {
    let (low_mm, high_mm) = stroke_range_mm(vehicle);
    // A value typed by hand may miss a range end by a few ulps; a nanometre takes them.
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
    Ok(points
        .map(|mm| crate::round_grid(mm).clamp(low_mm, high_mm))
        .collect())
}

/// The stroke changes every cylinder takes, mm, rounded to a nanometre as the command
/// line's default range is (the paper vehicle's runs from -50 mm, not from
/// -49.999999999999986).
pub fn stroke_range_mm(vehicle: &RustVehicle) -> (f64, f64) {
    let (low, high) = atv::kinematics::mechanism::common_stroke_change_range(vehicle.joints());
    let to_mm = |metres: f64| (metres * MM_PER_M * 1e6).round() / 1e6;
    (to_mm(low), to_mm(high))
}

/// Runs a sweep: the grid checked, the solves with the GIL released, the columns handed
/// to numpy without a copy.
pub fn run(
    py: Python<'_>,
    vehicle: &RustVehicle,
    step_mm: f64,
    from_mm: Option<f64>,
    to_mm: Option<f64>,
    compact: bool,
) -> PyResult<Sweep> {
    let changes_mm = grid(vehicle, step_mm, from_mm, to_mm)?;
    let computed = py
        .detach(|| compute(vehicle, &changes_mm, compact))
        .map_err(|error| match error {
            ComputeError::Neutral(error) => crate::errors::solve_error(py, &error),
            ComputeError::Cell(message) => crate::errors::AtvError::new_err(message),
        })?;
    let rows = computed.rows;
    let mut names = Vec::new();
    let mut arrays = Vec::new();
    for (name, column) in computed.names.into_iter().zip(computed.columns) {
        let array: Py<PyAny> = match column {
            Column::Float(values) => PyArray1::from_vec(py, values).into_any().unbind(),
            Column::Int(values) => PyArray1::from_vec(py, values).into_any().unbind(),
            Column::Text { words, codes } => numpy_text(py, &words, codes)?.unbind(),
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

/// A column of words as a numpy array of str: `numpy.array(words)[codes]`.
fn numpy_text<'py>(
    py: Python<'py>,
    words: &[&'static str],
    codes: Vec<u8>,
) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "str")?;
    let words = py
        .import("numpy")?
        .getattr("array")?
        .call((PyList::new(py, words)?,), Some(&kwargs))?;
    words.get_item(PyArray1::from_vec(py, codes))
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
