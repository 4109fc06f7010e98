//! `atv.Vehicle`: a validated vehicle, made from the paper's, a file or a dict, changed by
//! `with_set` as on the command line.

use std::path::PathBuf;

use atv::contact::PressureModel;
use atv::dynamics::{DriveCondition, DriveError, DriveMode, StaticSolver, solve_drive};
use atv::planning::pchip::EndSlopes;
use atv::planning::{
    CapabilityError, PlanError, PlanRequest, Timing, capability, clearances, plan_wall_crossing,
};
use atv::records::{
    AttitudeRecord, CapabilityRecord, CrossRecord, DriveRecord, DriveSweepRecord, PlanRecord,
    PressureRecord,
};
use atv::vehicle::{
    Override, RawVehicle, Vehicle as RustVehicle, VehicleError as RustVehicleError,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};

use crate::convert::{json_to_python, python_to_json};
use crate::errors::{
    bad_argument, capability_error, drive_error, plan_error, solve_error, vehicle_error,
};
use crate::records::{
    Attitude, CapabilityResult, CrossResult, Drive, DriveSweep, ObstacleCapabilityResult,
    PlanResult, PressureResult,
};
use crate::strokes::Strokes;

/// Largest vehicle file read, bytes (as the command line: a real one is a few kilobytes).
const MAX_VEHICLE_FILE_BYTES: u64 = 1 << 20;
/// Most samples along a pressure contact (as the command line's `--points`).
const MAX_PRESSURE_POINTS: usize = 100_000;
/// Most accelerations of a drive sweep (as the command line).
const MAX_ACCELERATIONS: usize = 100_000;
/// Most samples of a plan (as the command line's `--sample-s` bound).
const MAX_PLAN_SAMPLES: f64 = 2e6;

/// `"quadratic"` or `"linear"`, the `pressure` argument.
fn pressure_model(name: &str) -> PyResult<PressureModel> {
    match name {
        "quadratic" => Ok(PressureModel::Quadratic),
        "linear" => Ok(PressureModel::Linear),
        other => Err(bad_argument(
            "pressure",
            format!("{other:?}: \"quadratic\" or \"linear\""),
        )),
    }
}

/// The pitch-mechanism mode of `drive`, from its `mode` and stroke arguments.
fn drive_mode(
    py: Python<'_>,
    vehicle: &RustVehicle,
    mode: &str,
    strokes: &Strokes,
    eta1_deg: Option<f64>,
    relative_pitch_deg: Option<f64>,
) -> PyResult<DriveMode> {
    use atv::dynamics::drive::{stroke_change_for_relative_pitch, stroke_change_for_unit_pitch};
    let given = [
        (strokes.given(), "the stroke arguments"),
        (eta1_deg.is_some(), "eta1_deg"),
        (relative_pitch_deg.is_some(), "relative_pitch_deg"),
    ];
    let named: Vec<&str> = given
        .iter()
        .filter(|(set, _)| *set)
        .map(|(_, n)| *n)
        .collect();
    match mode {
        "locked" | "compliant" if !named.is_empty() => Err(bad_argument(
            "mode",
            format!(
                "{mode:?} takes no strokes; {} only go with mode=\"active\"",
                named.join(", ")
            ),
        )),
        "locked" => Ok(DriveMode::Locked),
        "compliant" => Ok(DriveMode::Compliant),
        "active" if named.len() > 1 => Err(bad_argument(
            named[1],
            format!("give one of {}, not several", named.join(", ")),
        )),
        "active" => {
            if strokes.given() {
                return Ok(DriveMode::Active {
                    stroke_changes: strokes.changes(vehicle)?,
                });
            }
            let finite = |name: &str, value: f64| {
                if value.is_finite() {
                    Ok(value)
                } else {
                    Err(bad_argument(
                        name,
                        format!("{value}: must be a finite number"),
                    ))
                }
            };
            let change = match (eta1_deg, relative_pitch_deg) {
                (Some(eta), _) => {
                    let pitch = finite("eta1_deg", eta)?.to_radians();
                    py.detach(|| stroke_change_for_unit_pitch(vehicle, 0, pitch))
                }
                (None, Some(eta)) => {
                    let pitch = finite("relative_pitch_deg", eta)?.to_radians();
                    py.detach(|| stroke_change_for_relative_pitch(vehicle, 0, pitch))
                }
                (None, None) => Ok(0.0),
            }
            .map_err(|error| drive_error(py, &error))?;
            Ok(DriveMode::active_common(vehicle, change))
        }
        other => Err(bad_argument(
            "mode",
            format!("{other:?}: \"active\", \"locked\" or \"compliant\""),
        )),
    }
}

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
    if let Ok(text) = value.cast::<PyString>() {
        return Ok(text.to_string());
    }
    // Whole numbers exactly (int, numpy integers: anything with __index__), other numbers
    // (float, numpy floats: anything with __float__) in the shortest text that reads back
    // as the same f64. Not repr: numpy 2 writes `np.float64(500.0)`.
    if value.is_instance_of::<PyInt>() || value.hasattr("__index__")? {
        let whole = value
            .py()
            .import("operator")?
            .call_method1("index", (value,))?;
        return Ok(whole.str()?.to_string());
    }
    if value.is_instance_of::<PyFloat>() || value.hasattr("__float__")? {
        let number: f64 = value.extract()?;
        return Ok(format!("{number}"));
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
        use std::io::Read as _;
        let origin = format!("vehicle file {}", path.display());
        let mut text = String::new();
        // One byte past the cap tells an oversized file from one exactly at it.
        std::fs::File::open(&path)?
            .take(MAX_VEHICLE_FILE_BYTES + 1)
            .read_to_string(&mut text)?;
        if text.len() as u64 > MAX_VEHICLE_FILE_BYTES {
            return Err(bad_argument(
                "path",
                format!(
                    "{origin} is larger than {MAX_VEHICLE_FILE_BYTES} bytes, far beyond any vehicle file"
                ),
            ));
        }
        Vehicle::from_text(py, &origin, &text)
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
        crate::sweep::stroke_range_mm(&self.inner)
    }

    /// The static attitude (`atv attitude`) with the cylinders at the stroke changes
    /// given: `stroke_change_mm` for every cylinder, `front_stroke_change_mm` with
    /// `rear_stroke_change_mm` on a two-unit vehicle, or `cylinder_stroke_changes_mm`, one
    /// per cylinder in chain order; none is 0 mm. Raises `SolveError` where the vehicle has
    /// no attitude.
    #[pyo3(signature = (stroke_change_mm=None, *, cylinder_stroke_changes_mm=None, front_stroke_change_mm=None, rear_stroke_change_mm=None))]
    fn attitude(
        &self,
        py: Python<'_>,
        stroke_change_mm: Option<f64>,
        cylinder_stroke_changes_mm: Option<Vec<f64>>,
        front_stroke_change_mm: Option<f64>,
        rear_stroke_change_mm: Option<f64>,
    ) -> PyResult<Attitude> {
        let changes = Strokes {
            every_mm: stroke_change_mm,
            each_mm: cylinder_stroke_changes_mm,
            front_mm: front_stroke_change_mm,
            rear_mm: rear_stroke_change_mm,
        }
        .changes(&self.inner)?;
        let vehicle = &self.inner;
        let attitude = py
            .detach(|| StaticSolver::new(vehicle).solve(&changes))
            .map_err(|error| solve_error(py, &error))?;
        Attitude::new(py, &AttitudeRecord::new(vehicle, &attitude))
    }

    /// Track–ground pressure under each unit at rest (`atv pressure`): strokes as
    /// `attitude`; `model` `"linear"`, `"quadratic"` or `"both"`; `points` samples along
    /// each contact.
    #[pyo3(signature = (stroke_change_mm=None, *, cylinder_stroke_changes_mm=None, front_stroke_change_mm=None, rear_stroke_change_mm=None, model="both", points=201))]
    #[allow(clippy::too_many_arguments)]
    fn pressure(
        &self,
        py: Python<'_>,
        stroke_change_mm: Option<f64>,
        cylinder_stroke_changes_mm: Option<Vec<f64>>,
        front_stroke_change_mm: Option<f64>,
        rear_stroke_change_mm: Option<f64>,
        model: &str,
        points: usize,
    ) -> PyResult<PressureResult> {
        let models: &[PressureModel] = match model {
            "linear" => &[PressureModel::Linear],
            "quadratic" => &[PressureModel::Quadratic],
            "both" => &[PressureModel::Linear, PressureModel::Quadratic],
            other => {
                return Err(bad_argument(
                    "model",
                    format!("{other:?}: one of \"linear\", \"quadratic\", \"both\""),
                ));
            }
        };
        if !(2..=MAX_PRESSURE_POINTS).contains(&points) {
            return Err(bad_argument(
                "points",
                format!("{points}: must be between 2 and {MAX_PRESSURE_POINTS}"),
            ));
        }
        let changes = Strokes {
            every_mm: stroke_change_mm,
            each_mm: cylinder_stroke_changes_mm,
            front_mm: front_stroke_change_mm,
            rear_mm: rear_stroke_change_mm,
        }
        .changes(&self.inner)?;
        let vehicle = &self.inner;
        let attitude = py
            .detach(|| StaticSolver::new(vehicle).solve(&changes))
            .map_err(|error| solve_error(py, &error))?;
        PressureResult::new(py, &PressureRecord::new(vehicle, &attitude, models, points))
    }

    /// The driving state (`atv drive`) at `speed_m_s` and `accel_m_s2`. `mode`:
    /// `"active"` (cylinders held: strokes as `attitude`, or `eta1_deg`, the common stroke
    /// giving the first unit that pitch at rest, or `relative_pitch_deg`, the common stroke
    /// giving joint 1 that inter-unit angle; default 0 mm), `"locked"` or `"compliant"`.
    /// `pressure`: `"quadratic"` or `"linear"`.
    #[pyo3(signature = (speed_m_s=3.0, accel_m_s2=0.0, *, mode="active", stroke_change_mm=None, cylinder_stroke_changes_mm=None, front_stroke_change_mm=None, rear_stroke_change_mm=None, eta1_deg=None, relative_pitch_deg=None, pressure="quadratic"))]
    #[allow(clippy::too_many_arguments)]
    fn drive(
        &self,
        py: Python<'_>,
        speed_m_s: f64,
        accel_m_s2: f64,
        mode: &str,
        stroke_change_mm: Option<f64>,
        cylinder_stroke_changes_mm: Option<Vec<f64>>,
        front_stroke_change_mm: Option<f64>,
        rear_stroke_change_mm: Option<f64>,
        eta1_deg: Option<f64>,
        relative_pitch_deg: Option<f64>,
        pressure: &str,
    ) -> PyResult<Drive> {
        let strokes = Strokes {
            every_mm: stroke_change_mm,
            each_mm: cylinder_stroke_changes_mm,
            front_mm: front_stroke_change_mm,
            rear_mm: rear_stroke_change_mm,
        };
        let vehicle = &self.inner;
        let mode = drive_mode(py, vehicle, mode, &strokes, eta1_deg, relative_pitch_deg)?;
        let condition = DriveCondition::new(speed_m_s, accel_m_s2, pressure_model(pressure)?)
            .map_err(|error| drive_error(py, &error))?;
        let state = py
            .detach(|| solve_drive(vehicle, mode, condition))
            .map_err(|error| drive_error(py, &error))?;
        Drive::new(py, &DriveRecord::new(vehicle, &state))
    }

    /// Driving states over accelerations `accel_from_m_s2` to `accel_to_m_s2` by
    /// `accel_step_m_s2` (`atv drive --accel-from …`), with the accelerations at which each
    /// joint's longitudinal force changes sign; other arguments as `drive`. Solved in
    /// parallel with the GIL released.
    #[pyo3(signature = (accel_from_m_s2, accel_to_m_s2, accel_step_m_s2, *, speed_m_s=3.0, mode="active", stroke_change_mm=None, cylinder_stroke_changes_mm=None, front_stroke_change_mm=None, rear_stroke_change_mm=None, eta1_deg=None, relative_pitch_deg=None, pressure="quadratic"))]
    #[allow(clippy::too_many_arguments)]
    fn drive_sweep(
        &self,
        py: Python<'_>,
        accel_from_m_s2: f64,
        accel_to_m_s2: f64,
        accel_step_m_s2: f64,
        speed_m_s: f64,
        mode: &str,
        stroke_change_mm: Option<f64>,
        cylinder_stroke_changes_mm: Option<Vec<f64>>,
        front_stroke_change_mm: Option<f64>,
        rear_stroke_change_mm: Option<f64>,
        eta1_deg: Option<f64>,
        relative_pitch_deg: Option<f64>,
        pressure: &str,
    ) -> PyResult<DriveSweep> {
        let strokes = Strokes {
            every_mm: stroke_change_mm,
            each_mm: cylinder_stroke_changes_mm,
            front_mm: front_stroke_change_mm,
            rear_mm: rear_stroke_change_mm,
        };
        let vehicle = &self.inner;
        let mode = drive_mode(py, vehicle, mode, &strokes, eta1_deg, relative_pitch_deg)?;
        let pressure = pressure_model(pressure)?;
        let accelerations: Vec<f64> = atv::numeric::by_step(
            accel_from_m_s2,
            accel_to_m_s2,
            accel_step_m_s2,
            MAX_ACCELERATIONS,
        )
        .map_err(|error| bad_argument("accel_step_m_s2", error))?
        .map(crate::round_grid)
        .collect();
        let record = py.detach(|| -> Result<DriveSweepRecord, DriveError> {
            use atv::dynamics::drive::{acceleration_sweep, coupling_sign_changes};
            let results = acceleration_sweep(vehicle, &mode, speed_m_s, pressure, &accelerations);
            let mut sweep = Vec::with_capacity(results.len());
            for (&a, result) in accelerations.iter().zip(results) {
                sweep.push((a, Ok(result?)));
            }
            let changes = (0..vehicle.joints().len())
                .map(|joint| {
                    coupling_sign_changes(vehicle, &mode, joint, speed_m_s, pressure, &sweep, 1e-4)
                })
                .collect();
            let rows = sweep
                .iter()
                .filter_map(|(_, state)| state.as_ref().ok())
                .map(|state| DriveRecord::new(vehicle, state))
                .collect();
            Ok(DriveSweepRecord::new(
                vehicle, &mode, pressure, speed_m_s, changes, rows,
            ))
        });
        let record = record.map_err(|error| drive_error(py, &error))?;
        DriveSweep::new(py, &record)
    }

    /// The highest wall the vehicle climbs (`atv capability`), searched over the stroke
    /// range on a grid of `step_mm` (each best refined between grid points); with
    /// `wall_height_mm`, also the strokes each crossing phase needs for that wall.
    #[pyo3(signature = (wall_height_mm=None, *, step_mm=0.5))]
    fn capability(
        &self,
        py: Python<'_>,
        wall_height_mm: Option<f64>,
        step_mm: f64,
    ) -> PyResult<CapabilityResult> {
        if let Some(wall) = wall_height_mm
            && !(wall.is_finite() && wall > 0.0)
        {
            return Err(bad_argument(
                "wall_height_mm",
                format!("{wall}: must be a number > 0"),
            ));
        }
        if !(step_mm.is_finite() && step_mm > 0.0) {
            return Err(bad_argument(
                "step_mm",
                format!("{step_mm}: must be a number > 0"),
            ));
        }
        let vehicle = &self.inner;
        let step = step_mm / crate::MM_PER_M;
        let wall = wall_height_mm.map(|mm| mm / crate::MM_PER_M);
        let record = py.detach(|| -> Result<CapabilityRecord, CapabilityError> {
            let reach = capability(vehicle, step)?;
            let needs = match wall {
                Some(height) => Some((height, clearances(vehicle, height, step)?)),
                None => None,
            };
            Ok(CapabilityRecord::new(
                vehicle,
                &reach,
                needs.as_ref().map(|(height, c)| (*height, c.as_slice())),
            ))
        });
        let record = record.map_err(|error| capability_error(py, &error))?;
        CapabilityResult::new(py, &record)
    }

    /// A wall-crossing plan (`atv plan`) for a wall `wall_height_mm` high and
    /// `wall_width_mm` wide, `start_distance_mm` ahead: the paper's case by default (0.5 m/s,
    /// 1 s recovery, 10 ms samples). Timing: the reference speed, `total_time_s` for a
    /// crossing of that duration, or `fastest=True` under every actuator limit. `prove`
    /// (default, as `atv plan`): the plan is replayed through the crossing simulation on its
    /// wall and a `ValueError` names the first failing instant if the vehicle does not
    /// cross under it. Solved with the GIL released.
    #[pyo3(signature = (wall_height_mm=400.0, *, wall_width_mm=100.0, start_distance_mm=1000.0, speed_m_s=0.5, recovery_s=1.0, sample_s=0.01, end_slopes="pchip", max_stroke_rate_mm_s=None, max_sprocket_accel_rad_s2=None, pressure="quadratic", total_time_s=None, fastest=false, prove=true))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        py: Python<'_>,
        wall_height_mm: f64,
        wall_width_mm: f64,
        start_distance_mm: f64,
        speed_m_s: f64,
        recovery_s: f64,
        sample_s: f64,
        end_slopes: &str,
        max_stroke_rate_mm_s: Option<f64>,
        max_sprocket_accel_rad_s2: Option<f64>,
        pressure: &str,
        total_time_s: Option<f64>,
        fastest: bool,
        prove: bool,
    ) -> PyResult<PlanResult> {
        let mm = |value: f64| value / crate::MM_PER_M;
        let timing = match (total_time_s, fastest) {
            (Some(_), true) => {
                return Err(bad_argument(
                    "total_time_s",
                    "give total_time_s or fastest=True, not both",
                ));
            }
            (Some(total), false) => Timing::TotalTime(total),
            (None, true) => Timing::Fastest,
            (None, false) => Timing::Reference,
        };
        // Each value checked by the library's validated setter, its error naming the
        // argument as given (in the argument's unit).
        let argument = |name: &'static str, value: f64| {
            move |error: PlanError| match error {
                PlanError::BadRequest { reason, .. } => {
                    bad_argument(name, format!("{value}: {reason}"))
                }
                other => plan_error(py, &other),
            }
        };
        let end_slopes = match end_slopes {
            "pchip" => EndSlopes::Pchip,
            "zero" => EndSlopes::Zero,
            other => {
                return Err(bad_argument(
                    "end_slopes",
                    format!("{other:?}: \"pchip\" or \"zero\""),
                ));
            }
        };
        let mut request = PlanRequest::default()
            .with_wall_height(mm(wall_height_mm))
            .map_err(argument("wall_height_mm", wall_height_mm))?
            .with_wall_width(mm(wall_width_mm))
            .map_err(argument("wall_width_mm", wall_width_mm))?
            .with_start_distance(mm(start_distance_mm))
            .map_err(argument("start_distance_mm", start_distance_mm))?
            .with_speed(speed_m_s)
            .map_err(argument("speed_m_s", speed_m_s))?
            .with_recovery_duration(recovery_s)
            .map_err(argument("recovery_s", recovery_s))?
            .with_sample_step(sample_s)
            .map_err(argument("sample_s", sample_s))?
            .with_timing(timing)
            .map_err(argument("total_time_s", total_time_s.unwrap_or_default()))?
            .with_end_slopes(end_slopes)
            .with_pressure(pressure_model(pressure)?);
        if let Some(rate) = max_stroke_rate_mm_s {
            request = request
                .with_max_stroke_rate(mm(rate))
                .map_err(argument("max_stroke_rate_mm_s", rate))?;
        }
        if let Some(limit) = max_sprocket_accel_rad_s2 {
            request = request
                .with_max_sprocket_acceleration(limit)
                .map_err(argument("max_sprocket_accel_rad_s2", limit))?;
        }
        // The samples a plan would hold, bounded before anything is solved (the plan's
        // duration is not known yet: the reference speed's gives the scale).
        let duration = total_time_s.unwrap_or(request.start_distance / speed_m_s + 10.0);
        let samples = 1.0 + duration / sample_s;
        if !(samples.is_finite() && samples <= MAX_PLAN_SAMPLES) {
            return Err(bad_argument(
                "sample_s",
                format!("{sample_s}: about {samples:.0} samples; use a coarser step"),
            ));
        }
        let vehicle = &self.inner;
        let plan = py
            .detach(|| plan_wall_crossing(vehicle, &request))
            .map_err(|error| plan_error(py, &error))?;
        if prove {
            py.detach(|| {
                let replay = atv::planning::replay_wall_plan(
                    vehicle,
                    &plan,
                    &atv::planning::CrossRequest::default(),
                )
                .map_err(|error| error.to_string())?;
                atv::planning::proof_of(&plan, &replay).map_err(|error| error.to_string())
            })
            .map_err(pyo3::exceptions::PyValueError::new_err)?;
        }
        PlanResult::new(py, &PlanRecord::new(vehicle, &plan))
    }

    /// A simulated crossing (`atv cross`) of the terrain file `terrain` (JSON, see `atv
    /// terrain`): the vehicle starts with its front track's leading edge at `start_mm` and
    /// travels at `speed_m_s`, the attitude solved every `step_mm` (≤ 5) with every
    /// cylinder held at `stroke_changes_mm` (chain order; default neutral) or, with
    /// `plan=True`, under the wall planner's schedule for the terrain's highest stretch (as
    /// `atv cross --plan`), `edge_friction` in place of the vehicle's
    /// `ground.edge_friction_coefficient` if given. The result's
    /// keys are the command line's JSON keys (`crosses`, `failure`, `samples`). Solved
    /// with the GIL released.
    #[pyo3(signature = (terrain, *, stroke_changes_mm=None, start_mm=0.0, speed_m_s=0.5, step_mm=5.0, distance_mm=None, edge_friction=None, plan=false))]
    #[allow(clippy::too_many_arguments)]
    fn cross(
        &self,
        py: Python<'_>,
        terrain: PathBuf,
        stroke_changes_mm: Option<Vec<f64>>,
        start_mm: f64,
        speed_m_s: f64,
        step_mm: f64,
        distance_mm: Option<f64>,
        edge_friction: Option<f64>,
        plan: bool,
    ) -> PyResult<CrossResult> {
        use atv::planning::{CrossError, CrossRequest, Schedule, simulate_crossing};
        let text = std::fs::read_to_string(&terrain)
            .map_err(|error| bad_argument("terrain", format!("{}: {error}", terrain.display())))?;
        let profile = atv::terrain::load(&text)
            .map_err(|error| bad_argument("terrain", format!("{}: {error}", terrain.display())))?;
        let vehicle = &self.inner;
        let cylinders = vehicle.cylinder_count();
        let fixed_given = stroke_changes_mm.is_some();
        let strokes = match stroke_changes_mm {
            Some(mm) if mm.len() != cylinders => {
                return Err(bad_argument(
                    "stroke_changes_mm",
                    format!("{} values for {cylinders} cylinders", mm.len()),
                ));
            }
            Some(mm) => mm.iter().map(|v| v / crate::MM_PER_M).collect(),
            None => vec![0.0; cylinders],
        };
        let request = CrossRequest {
            start: start_mm / crate::MM_PER_M,
            speed: speed_m_s,
            step: step_mm / crate::MM_PER_M,
            distance: distance_mm.map(|d| d / crate::MM_PER_M),
            edge_friction,
        };
        let schedule = if plan {
            if fixed_given {
                return Err(bad_argument(
                    "plan",
                    "give stroke_changes_mm or plan=True, not both",
                ));
            }
            let plan = py
                .detach(|| atv::planning::terrain_wall_plan(vehicle, &profile, request.start))
                .map_err(|error| bad_argument("plan", error))?;
            Schedule::Plan(Box::new(plan))
        } else {
            Schedule::Fixed(strokes)
        };
        let record = py
            .detach(|| {
                simulate_crossing(vehicle, &profile, &schedule, &request)
                    .map(|crossing| CrossRecord::new(profile.name(), &crossing))
            })
            .map_err(|error| match error {
                CrossError::BadRequest { field, value, rule } => {
                    let name = match field {
                        "start" => "start_mm",
                        "speed" => "speed_m_s",
                        "step" => "step_mm",
                        "distance" => "distance_mm",
                        other => other,
                    };
                    bad_argument(name, format!("{value}: {rule}"))
                }
                CrossError::Start(error) => crate::errors::solve_error(py, &error),
                other => bad_argument("stroke_changes_mm", other),
            })?;
        CrossResult::new(py, &record)
    }

    /// The largest obstacle of `kind` (`"step-up"`, `"step-down"`, `"trench"`, `"slope"`,
    /// `"stairs"`, `"wall"`) the crossing simulation gets the vehicle over, with and without
    /// pitch adjustment (`atv capability --obstacle`): the same search, defaults and keys.
    /// Each size argument applies to its kinds only (`width_mm` a wall's thickness,
    /// `depth_mm` a trench's depth, `run_mm` and `count` the stairs', `length_mm` a
    /// slope's; `max_deg` / `resolution_deg` for a slope, `max_mm` / `resolution_mm` for
    /// the rest; `every_schedule` as `--every-schedule`). Solved with the GIL released; it
    /// takes as long as the command.
    #[pyo3(signature = (kind, *, width_mm=None, depth_mm=None, run_mm=None, count=None, length_mm=None, max_mm=None, max_deg=None, resolution_mm=None, resolution_deg=None, every_schedule=false))]
    #[allow(clippy::too_many_arguments)]
    fn obstacle_capability(
        &self,
        py: Python<'_>,
        kind: &str,
        width_mm: Option<f64>,
        depth_mm: Option<f64>,
        run_mm: Option<f64>,
        count: Option<u32>,
        length_mm: Option<f64>,
        max_mm: Option<f64>,
        max_deg: Option<f64>,
        resolution_mm: Option<f64>,
        resolution_deg: Option<f64>,
        every_schedule: bool,
    ) -> PyResult<ObstacleCapabilityResult> {
        use atv::planning::obstacle_capability::{
            DEFAULT_SLOPE_LENGTH, DEFAULT_STAIR_COUNT, DEFAULT_STAIR_RUN, DEFAULT_TRENCH_DEPTH,
            DEFAULT_WALL_WIDTH, ObstacleKind, SearchRequest, obstacle_capability,
        };
        use atv::records::ObstacleCapabilityRecord;
        let length = |name: &str, value: Option<f64>, default: f64| -> PyResult<f64> {
            match value {
                None => Ok(default),
                Some(mm)
                    if mm.is_finite()
                        && (atv::terrain::MIN_SIZE_MM..=atv::terrain::MAX_SIZE_MM)
                            .contains(&mm) =>
                {
                    Ok(mm / crate::MM_PER_M)
                }
                Some(mm) => Err(bad_argument(
                    name,
                    format!(
                        "{mm}: must be a number ≥ {} and ≤ {} mm",
                        atv::terrain::MIN_SIZE_MM,
                        atv::terrain::MAX_SIZE_MM
                    ),
                )),
            }
        };
        let given = [
            ("width_mm", width_mm.is_some()),
            ("depth_mm", depth_mm.is_some()),
            ("run_mm", run_mm.is_some()),
            ("count", count.is_some()),
            ("length_mm", length_mm.is_some()),
            ("max_mm", max_mm.is_some()),
            ("resolution_mm", resolution_mm.is_some()),
            ("max_deg", max_deg.is_some()),
            ("resolution_deg", resolution_deg.is_some()),
        ];
        let (obstacle, applies): (ObstacleKind, &[&str]) = match kind {
            "step-up" => (ObstacleKind::StepUp, &["max_mm", "resolution_mm"]),
            "step-down" => (ObstacleKind::StepDown, &["max_mm", "resolution_mm"]),
            "wall" => (
                ObstacleKind::Wall {
                    width: length("width_mm", width_mm, DEFAULT_WALL_WIDTH)?,
                },
                &["width_mm", "max_mm", "resolution_mm"],
            ),
            "trench" => (
                ObstacleKind::Trench {
                    depth: length("depth_mm", depth_mm, DEFAULT_TRENCH_DEPTH)?,
                },
                &["depth_mm", "max_mm", "resolution_mm"],
            ),
            "stairs" => {
                let count = count.unwrap_or(DEFAULT_STAIR_COUNT);
                if !(1..=atv::terrain::MAX_STAIRS).contains(&count) {
                    return Err(bad_argument(
                        "count",
                        format!(
                            "{count}: must be between 1 and {}",
                            atv::terrain::MAX_STAIRS
                        ),
                    ));
                }
                (
                    ObstacleKind::Stairs {
                        run: length("run_mm", run_mm, DEFAULT_STAIR_RUN)?,
                        count,
                    },
                    &["run_mm", "count", "max_mm", "resolution_mm"],
                )
            }
            "slope" => (
                ObstacleKind::Slope {
                    length: length("length_mm", length_mm, DEFAULT_SLOPE_LENGTH)?,
                },
                &["length_mm", "max_deg", "resolution_deg"],
            ),
            other => {
                return Err(bad_argument(
                    "kind",
                    format!("{other:?}: one of step-up, step-down, trench, slope, stairs, wall"),
                ));
            }
        };
        if let Some((name, _)) = given
            .iter()
            .find(|(name, given)| *given && !applies.contains(name))
        {
            return Err(bad_argument(
                name,
                format!("does not apply to kind {kind:?}"),
            ));
        }
        let mut request = SearchRequest::for_kind(&obstacle);
        let in_range = |name: &str, value: f64, low: f64, high: f64| {
            if value.is_finite() && (low..=high).contains(&value) {
                Ok(value)
            } else {
                Err(bad_argument(
                    name,
                    format!("{value}: must be a number ≥ {low} and ≤ {high}"),
                ))
            }
        };
        if let Some(mm) = max_mm {
            request.max = length("max_mm", Some(mm), 0.0)?;
        }
        if let Some(mm) = resolution_mm {
            request.resolution = in_range("resolution_mm", mm, atv::terrain::MIN_SIZE_MM, 1_000.0)?
                / crate::MM_PER_M;
        }
        if let Some(deg) = max_deg {
            request.max = in_range("max_deg", deg, 0.01, 89.0)?.to_radians();
        }
        if let Some(deg) = resolution_deg {
            request.resolution = in_range("resolution_deg", deg, 0.01, 10.0)?.to_radians();
        }
        request.every_schedule = every_schedule;
        let vehicle = &self.inner;
        let record = py
            .detach(|| {
                obstacle_capability(vehicle, &obstacle, &request)
                    .map(|found| ObstacleCapabilityRecord::new(&found))
            })
            .map_err(|error| {
                use atv::planning::ObstacleCapabilityError as E;
                let unit = if obstacle.size_is_angle() {
                    "deg"
                } else {
                    "mm"
                };
                match &error {
                    E::BadRequest { field, .. } => bad_argument(&format!("{field}_{unit}"), &error),
                    _ => bad_argument("kind", &error),
                }
            })?;
        ObstacleCapabilityResult::new(py, &record)
    }

    /// The static attitude at every stroke change from `from_mm` to `to_mm` (default: the
    /// whole range every cylinder takes) by `step_mm`, all cylinders moved together: a
    /// mapping of unit-named numpy float64 columns (`s["eta1_deg"]`). Solved in parallel
    /// with the GIL released.
    /// `compact=True` leaves out the per-wheel columns.
    #[pyo3(signature = (step_mm=0.5, from_mm=None, to_mm=None, *, compact=false))]
    fn sweep(
        &self,
        py: Python<'_>,
        step_mm: f64,
        from_mm: Option<f64>,
        to_mm: Option<f64>,
        compact: bool,
    ) -> PyResult<crate::sweep::Sweep> {
        crate::sweep::run(py, &self.inner, step_mm, from_mm, to_mm, compact)
    }

    /// Pickled as its vehicle file (for multiprocessing and saving).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = py.get_type::<Vehicle>().getattr("from_json")?;
        Ok((from_json, (self.to_json()?,)))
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
