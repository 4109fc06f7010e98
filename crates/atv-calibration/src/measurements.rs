//! The measurements file: CSV text, one row per condition (the cylinder strokes), the
//! measured quantities in the other columns.
//!
//! ```text
//! stroke_change_mm,eta1_deg,eta1_deg_sigma,units[0].sprocket_height_mm
//! -19,9.77,0.01,404.65
//! 10,-5.00,0.01,
//! ```
//!
//! The stroke columns are either `stroke_change_mm` (every cylinder), or one
//! `cylinder_stroke_changes_mm[i]` per cylinder in chain order (the columns of
//! `--cylinder-stroke-changes-mm`), or for a two-unit vehicle `front_stroke_change_mm`
//! with `rear_stroke_change_mm`. Every other column is a measured key
//! ([`crate::quantity::parse_key`]) or `<key>_sigma`, its standard deviation in the key's
//! unit (default 1). A blank cell means "not measured in this row"; blank lines and lines
//! starting with `#` are skipped. Every problem is reported, with its line and column.

use std::fmt;

use atv_dynamics::{SolveError, StaticSolver};
use atv_vehicle::{RawVehicle, Vehicle};
use thiserror::Error;

use crate::fit::{Model, Observed, PredictError};
use crate::quantity::{Key, parse_key};

/// One problem in a measurements file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MeasurementProblem {
    /// 1-based line of the file.
    pub line: usize,
    /// 1-based column, and its header, when the problem is in one column.
    pub column: Option<(usize, String)>,
    /// What is wrong, with the value.
    pub message: String,
}

impl fmt::Display for MeasurementProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.column {
            Some((column, header)) => write!(
                f,
                "line {}, column {column} ({header}): {}",
                self.line, self.message
            ),
            None => write!(f, "line {}: {}", self.line, self.message),
        }
    }
}

/// Every problem of a measurements file.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{} problem(s) in the measurements:\n{}", .0.len(), .0.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
pub struct MeasurementErrors(pub Vec<MeasurementProblem>);

/// One measured value, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// What was measured.
    pub key: Key,
    /// The value, SI.
    pub value: f64,
    /// Its standard deviation, SI (> 0).
    pub sigma: f64,
}

/// One row: a condition and what was measured in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// 1-based line in the file.
    pub line: usize,
    /// Every cylinder's stroke change, m, chain order.
    pub stroke_changes: Vec<f64>,
    /// The measured values of this row.
    pub measurements: Vec<Measurement>,
}

/// A validated measurements file.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// The rows, in file order.
    pub conditions: Vec<Condition>,
}

enum Column {
    EveryStroke,
    Cylinder(usize),
    Front,
    Rear,
    Value(Key),
    Sigma(usize),
}

/// The largest measurements file read, rows: far beyond any test programme.
pub const MAX_ROWS: usize = 100_000;

impl Measurements {
    /// Reads CSV text for `vehicle` (its unit, wheel, joint and cylinder counts decide
    /// which keys and stroke columns exist).
    pub fn from_csv(text: &str, vehicle: &Vehicle) -> Result<Measurements, MeasurementErrors> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut problems = Vec::new();
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            return Err(MeasurementErrors(vec![MeasurementProblem {
                line: 1,
                column: None,
                message:
                    "the file is empty: expected a header line such as stroke_change_mm,eta1_deg"
                        .into(),
            }]));
        };
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let cylinders = vehicle.cylinder_count();
        let mut columns: Vec<Option<Column>> = Vec::new();
        for (index, name) in names.iter().enumerate() {
            let problem = |message: String| MeasurementProblem {
                line: header_line,
                column: Some((index + 1, name.clone())),
                message,
            };
            if names[..index].contains(name) {
                problems.push(problem("the column appears twice".into()));
                columns.push(None);
                continue;
            }
            let column = match name.as_str() {
                "stroke_change_mm" => Ok(Column::EveryStroke),
                "front_stroke_change_mm" if cylinders == 2 => Ok(Column::Front),
                "rear_stroke_change_mm" if cylinders == 2 => Ok(Column::Rear),
                "front_stroke_change_mm" | "rear_stroke_change_mm" => Err(format!(
                    "names a two-unit vehicle's cylinder; this vehicle has {cylinders} cylinders: use \
                     cylinder_stroke_changes_mm[0] to cylinder_stroke_changes_mm[{}]",
                    cylinders - 1
                )),
                other if other.starts_with("cylinder_stroke_changes_mm[") => {
                    match other
                        .strip_prefix("cylinder_stroke_changes_mm[")
                        .and_then(|rest| rest.strip_suffix(']'))
                        .and_then(|digits| digits.parse::<usize>().ok())
                    {
                        Some(i) if i < cylinders => Ok(Column::Cylinder(i)),
                        _ => Err(format!(
                            "the vehicle has {cylinders} cylinders: cylinder_stroke_changes_mm[0] to [{}]",
                            cylinders - 1
                        )),
                    }
                }
                other => match other.strip_suffix("_sigma") {
                    Some(key) => match names.iter().position(|n| n == key) {
                        Some(of) => Ok(Column::Sigma(of)),
                        None => Err(format!("the sigma of `{key}`, which has no column")),
                    },
                    None => parse_key(other, vehicle).map(Column::Value),
                },
            };
            match column {
                Ok(column) => columns.push(Some(column)),
                Err(message) => {
                    problems.push(problem(message));
                    columns.push(None);
                }
            }
        }
        let has = |f: fn(&Column) -> bool| columns.iter().flatten().any(f);
        let every = has(|c| matches!(c, Column::EveryStroke));
        let per_cylinder = has(|c| matches!(c, Column::Cylinder(_)));
        let two = has(|c| matches!(c, Column::Front | Column::Rear));
        let header_problem = |message: String| MeasurementProblem {
            line: header_line,
            column: None,
            message,
        };
        match (every, per_cylinder, two) {
            (true, false, false) => {}
            (false, true, false) => {
                let missing: Vec<String> = (0..cylinders)
                    .filter(|i| !columns.iter().flatten().any(|c| matches!(c, Column::Cylinder(j) if j == i)))
                    .map(|i| format!("cylinder_stroke_changes_mm[{i}]"))
                    .collect();
                if !missing.is_empty() {
                    problems.push(header_problem(format!(
                        "per-cylinder strokes need every cylinder; missing {}",
                        missing.join(", ")
                    )));
                }
            }
            (false, false, true) => {
                if !(has(|c| matches!(c, Column::Front)) && has(|c| matches!(c, Column::Rear))) {
                    problems.push(header_problem(
                        "front_stroke_change_mm and rear_stroke_change_mm go together".into(),
                    ));
                }
            }
            (false, false, false) => problems.push(header_problem(
                "no stroke column: give stroke_change_mm, or cylinder_stroke_changes_mm[0] … per cylinder, \
                 or (two units) front_stroke_change_mm and rear_stroke_change_mm"
                    .into(),
            )),
            _ => problems.push(header_problem(
                "give the strokes one way only: stroke_change_mm, per-cylinder columns, or front/rear".into(),
            )),
        }
        if !has(|c| matches!(c, Column::Value(_))) {
            problems.push(header_problem(
                "no measured quantity: add a column named by an `atv attitude` key, e.g. eta1_deg"
                    .into(),
            ));
        }

        let mut conditions = Vec::new();
        for (line, text) in lines {
            if conditions.len() >= MAX_ROWS {
                problems.push(MeasurementProblem {
                    line,
                    column: None,
                    message: format!("more than {MAX_ROWS} rows"),
                });
                break;
            }
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                problems.push(MeasurementProblem {
                    line,
                    column: None,
                    message: format!(
                        "{} cell(s); the header has {} columns",
                        cells.len(),
                        names.len()
                    ),
                });
                continue;
            }
            let mut strokes = vec![f64::NAN; cylinders];
            let mut values: Vec<Option<f64>> = vec![None; names.len()];
            let mut sigmas: Vec<Option<f64>> = vec![None; names.len()];
            let mut row_ok = true;
            for (index, cell) in cells.iter().enumerate() {
                let Some(column) = &columns[index] else {
                    continue;
                };
                let mut problem = |message: String| {
                    row_ok = false;
                    problems.push(MeasurementProblem {
                        line,
                        column: Some((index + 1, names[index].clone())),
                        message,
                    });
                };
                let number = if cell.is_empty() {
                    None
                } else {
                    match cell.parse::<f64>() {
                        Ok(v) if v.is_finite() => Some(v),
                        _ => {
                            problem(format!("`{cell}` is not a finite number"));
                            continue;
                        }
                    }
                };
                const MM: f64 = 1e-3;
                match column {
                    Column::EveryStroke | Column::Cylinder(_) | Column::Front | Column::Rear => {
                        let Some(mm) = number else {
                            problem("a stroke cell cannot be blank".into());
                            continue;
                        };
                        match column {
                            Column::EveryStroke => strokes.fill(mm * MM),
                            Column::Cylinder(i) => strokes[*i] = mm * MM,
                            Column::Front => strokes[0] = mm * MM,
                            _ => strokes[1] = mm * MM,
                        }
                    }
                    Column::Value(_) => values[index] = number,
                    Column::Sigma(of) => match number {
                        Some(s) if s > 0.0 => sigmas[*of] = Some(s),
                        Some(s) => problem(format!("sigma {s}: must be > 0")),
                        None => {}
                    },
                }
            }
            let mut measurements = Vec::new();
            for (index, column) in columns.iter().enumerate() {
                if let Some(Column::Value(key)) = column {
                    match (values[index], sigmas[index]) {
                        (Some(value), sigma) => measurements.push(Measurement {
                            key: key.clone(),
                            value: value * key.unit.to_si(),
                            sigma: sigma.unwrap_or(1.0) * key.unit.to_si(),
                        }),
                        (None, Some(_)) => {
                            row_ok = false;
                            problems.push(MeasurementProblem {
                                line,
                                column: Some((index + 1, names[index].clone())),
                                message: "blank, but its sigma is given".into(),
                            });
                        }
                        (None, None) => {}
                    }
                }
            }
            if row_ok && measurements.is_empty() {
                problems.push(MeasurementProblem {
                    line,
                    column: None,
                    message: "nothing measured in this row".into(),
                });
                row_ok = false;
            }
            if row_ok {
                conditions.push(Condition {
                    line,
                    stroke_changes: strokes,
                    measurements,
                });
            }
        }
        if conditions.is_empty() && problems.is_empty() {
            problems.push(MeasurementProblem {
                line: header_line,
                column: None,
                message: "no data rows after the header".into(),
            });
        }
        if problems.is_empty() {
            Ok(Measurements { conditions })
        } else {
            Err(MeasurementErrors(problems))
        }
    }

    /// Number of measured values.
    pub fn len(&self) -> usize {
        self.conditions.iter().map(|c| c.measurements.len()).sum()
    }

    /// Whether nothing was measured (a validated file never is).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Model for Measurements {
    fn observed(&self) -> Vec<Observed> {
        self.conditions
            .iter()
            .flat_map(|c| {
                c.measurements.iter().map(move |m| Observed {
                    label: format!("line {} {}", c.line, m.key),
                    line: Some(c.line),
                    value: m.value,
                    sigma: m.sigma,
                })
            })
            .collect()
    }

    fn predict(&self, raw: &RawVehicle) -> Result<Vec<f64>, PredictError> {
        let vehicle = Vehicle::try_from(raw).map_err(|e| PredictError::Vehicle(e.to_string()))?;
        let solver = StaticSolver::new(&vehicle);
        let mut out = Vec::with_capacity(self.len());
        for condition in &self.conditions {
            let attitude =
                solver
                    .solve(&condition.stroke_changes)
                    .map_err(|error: SolveError| PredictError::Solve {
                        line: Some(condition.line),
                        message: error.to_string(),
                        refused: matches!(
                            error,
                            SolveError::Stroke(_)
                                | SolveError::CannotStand { .. }
                                | SolveError::BelowGround { .. }
                        ),
                    })?;
            out.extend(
                condition
                    .measurements
                    .iter()
                    .map(|m| m.key.quantity.value(&attitude)),
            );
        }
        Ok(out)
    }
}
