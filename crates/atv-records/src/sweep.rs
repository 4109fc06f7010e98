//! One row of `atv sweep`: an attitude as flat, unit-named columns (CSV with a header
//! line, or JSON lines), led by the values of a design sweep's `--over` fields.
//!
//! The column names depend on the vehicle only (its numbers of units, joints and
//! wheels), so they are built once per sweep ([`SweepColumns`]) and every row is a list
//! of cells in that order ([`SweepRow`]); building names per row would dominate a
//! million-row sweep.

use std::fmt::Write as _;

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, WheelState};
use atv_vehicle::Vehicle;
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::chain::state_name;
use crate::{MM, echo_mm};

/// One cell of a sweep row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepCell {
    /// A quantity, in the unit its column names.
    Number(f64),
    /// A count (wheels).
    Count(usize),
    /// A word (a wheel state, the row's status).
    Word(&'static str),
    /// No value: the row's attitude could not be found.
    Empty,
}

/// The column names of a vehicle's sweep rows, in order (the `--over` columns not
/// included).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepColumns {
    /// The names, e.g. `stroke_change_mm`, `eta1_deg`, …, `status`.
    pub names: Vec<String>,
    /// Whether the per-wheel columns are left out.
    pub compact: bool,
}

impl SweepColumns {
    /// The columns of `vehicle`'s rows (from its attitude at neutral strokes);
    /// `compact` leaves out the per-wheel columns.
    ///
    /// # Errors
    ///
    /// The solver's, for a vehicle with no attitude at neutral strokes.
    pub fn of(vehicle: &Vehicle, compact: bool) -> Result<SweepColumns, SolveError> {
        let neutral = StaticSolver::new(vehicle).solve_common(0.0)?;
        let mut names = Vec::new();
        cells(0.0, &neutral, compact, Some(&mut names));
        Ok(SweepColumns { names, compact })
    }
}

/// One row: the cells of [`SweepColumns`], in order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The cells.
    pub cells: Vec<SweepCell>,
}

/// What a sweep row's `status` says of a stroke with no attitude.
pub fn failure_status(error: &SolveError) -> &'static str {
    match error {
        SolveError::BelowGround { .. } => "below-ground",
        SolveError::CannotStand { .. } => "cannot-stand",
        SolveError::Stroke(_) => "stroke-out-of-range",
        _ => "no-equilibrium",
    }
}

impl SweepRow {
    /// The row of an attitude solved with every cylinder at `stroke_change` (m).
    pub fn solved(columns: &SweepColumns, stroke_change: f64, attitude: &StaticAttitude) -> Self {
        SweepRow {
            cells: cells(stroke_change, attitude, columns.compact, None),
        }
    }

    /// The row of a stroke (m) at which there is no attitude: the stroke, empty cells and
    /// the status ([`failure_status`]).
    pub fn unsolved(columns: &SweepColumns, stroke_change: f64, error: &SolveError) -> Self {
        let mut cells = vec![SweepCell::Number(echo_mm(stroke_change))];
        cells.resize_with(columns.names.len().saturating_sub(1), || SweepCell::Empty);
        cells.push(SweepCell::Word(failure_status(error)));
        SweepRow { cells }
    }

    /// The row of one sweep result.
    pub fn of_result(
        columns: &SweepColumns,
        stroke_change: f64,
        result: &Result<StaticAttitude, SolveError>,
    ) -> Self {
        match result {
            Ok(attitude) => SweepRow::solved(columns, stroke_change, attitude),
            Err(error) => SweepRow::unsolved(columns, stroke_change, error),
        }
    }

    /// Whether the row has an attitude.
    pub fn is_solved(&self) -> bool {
        matches!(self.cells.last(), Some(SweepCell::Word("ok")))
    }

    /// Appends the row as a CSV line (6 decimals, empty cells empty), after `prefix` (the
    /// `--over` values, see [`csv_prefix`]).
    pub fn write_csv(&self, prefix: &str, out: &mut String) {
        out.push_str(prefix);
        for (i, cell) in self.cells.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let _ = match cell {
                SweepCell::Number(value) => write!(out, "{value:.6}"),
                SweepCell::Count(count) => write!(out, "{count}"),
                SweepCell::Word(word) => write!(out, "{word}"),
                SweepCell::Empty => Ok(()),
            };
        }
        out.push('\n');
    }

    /// Appends the row as one JSON line (full precision; a row without an attitude has
    /// its stroke and status only: no key stands for a number that could not be
    /// computed), after `prefix` (see [`json_prefix`]).
    pub fn write_json(&self, columns: &SweepColumns, prefix: &str, out: &mut String) {
        out.push('{');
        out.push_str(prefix);
        let mut first = true;
        for (i, cell) in self.cells.iter().enumerate() {
            if matches!(cell, SweepCell::Empty) {
                continue;
            }
            if !first {
                out.push(',');
            }
            first = false;
            let _ = write!(
                out,
                "\"{}\":",
                columns.names.get(i).map_or("", String::as_str)
            );
            let _ = match cell {
                SweepCell::Number(value) if value.is_finite() => write!(out, "{value}"),
                SweepCell::Number(_) => write!(out, "null"),
                SweepCell::Count(count) => write!(out, "{count}"),
                SweepCell::Word(word) => write!(out, "\"{word}\""),
                SweepCell::Empty => Ok(()),
            };
        }
        out.push_str("}\n");
    }

    /// The row with its column names, for `serde` (a map; empty cells left out).
    pub fn named<'a>(&'a self, columns: &'a SweepColumns) -> NamedSweepRow<'a> {
        NamedSweepRow { columns, row: self }
    }
}

/// A row with its column names: serialises as a map of column to value.
#[derive(Debug, Clone, Copy)]
pub struct NamedSweepRow<'a> {
    columns: &'a SweepColumns,
    row: &'a SweepRow,
}

impl Serialize for NamedSweepRow<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(None)?;
        for (name, cell) in self.columns.names.iter().zip(&self.row.cells) {
            match cell {
                SweepCell::Number(value) => map.serialize_entry(name, value)?,
                SweepCell::Count(count) => map.serialize_entry(name, count)?,
                SweepCell::Word(word) => map.serialize_entry(name, word)?,
                SweepCell::Empty => {}
            }
        }
        map.end()
    }
}

/// The CSV header line of a sweep: the `--over` paths, then the columns.
pub fn csv_header(over: &[&str], columns: &SweepColumns) -> String {
    let mut names: Vec<&str> = over.to_vec();
    names.extend(columns.names.iter().map(String::as_str));
    names.join(",") + "\n"
}

/// The CSV cells leading a design sweep's row: each `--over` value, then a comma.
pub fn csv_prefix(values: &[(&str, f64)]) -> String {
    values
        .iter()
        .map(|(_, value)| format!("{value},"))
        .collect()
}

/// The JSON keys leading a design sweep's row: `"path":value,` for each `--over` field.
pub fn json_prefix(values: &[(&str, f64)]) -> String {
    values
        .iter()
        .map(|(path, value)| format!("\"{path}\":{value},"))
        .collect()
}

/// Collects one row's cells, and its column names only when asked.
struct Columns<'a> {
    names: Option<&'a mut Vec<String>>,
    cells: Vec<SweepCell>,
}

impl Columns<'_> {
    fn push(&mut self, name: impl FnOnce() -> String, cell: SweepCell) {
        if let Some(names) = self.names.as_deref_mut() {
            names.push(name());
        }
        self.cells.push(cell);
    }
}

/// The flat row of an attitude solved at `stroke_change` (m) on every cylinder; with
/// `names`, also the column names.
fn cells(
    stroke_change: f64,
    a: &StaticAttitude,
    compact: bool,
    names: Option<&mut Vec<String>>,
) -> Vec<SweepCell> {
    use SweepCell::{Count, Number, Word};
    let mut c = Columns {
        names,
        cells: Vec::with_capacity(128),
    };
    c.push(
        || "stroke_change_mm".to_string(),
        Number(echo_mm(stroke_change)),
    );
    // A two-unit vehicle keeps its one joint's columns unprefixed, as scripts expect;
    // longer chains get them per joint, joint1_… front to back.
    let two_units = a.units.len() == 2;
    for (index, joint) in a.joints.iter().enumerate() {
        let k = index + 1;
        let (front, rear) = joint.capacities();
        let name = |column: &'static str| {
            move || {
                if two_units {
                    column.to_string()
                } else {
                    format!("joint{k}_{column}")
                }
            }
        };
        let mechanism = &joint.mechanism;
        c.push(
            name("eta_a1_deg"),
            Number(mechanism.front.mechanism_angle.to_degrees()),
        );
        c.push(
            name("eta_a2_deg"),
            Number(mechanism.rear.mechanism_angle.to_degrees()),
        );
        if two_units {
            c.push(name("eta1_deg"), Number(a.units[0].pitch.to_degrees()));
            c.push(name("eta2_deg"), Number(a.units[1].pitch.to_degrees()));
        }
        c.push(
            name("link_angle_deg"),
            Number(joint.link_angle.to_degrees()),
        );
        c.push(
            name("relative_pitch_deg"),
            Number(joint.relative_pitch().to_degrees()),
        );
        c.push(
            name(if two_units {
                "coupling_force_z_n"
            } else {
                "force_z_n"
            }),
            Number(joint.loads.force_z),
        );
        c.push(
            name("pitch_moment_front_n_m"),
            Number(joint.loads.pitch_moment_front),
        );
        c.push(
            name("pitch_moment_rear_n_m"),
            Number(joint.loads.pitch_moment_rear),
        );
        c.push(name("capacity_front_n_m"), Number(front));
        c.push(name("capacity_rear_n_m"), Number(rear));
    }
    c.push(
        || "lowest_hitch_height_mm".to_string(),
        Number(a.lowest_hitch_height() * MM),
    );
    c.push(
        || "wall_height_mm".to_string(),
        Number(a.wall_height() * MM),
    );
    for (index, unit) in a.units.iter().enumerate() {
        let u = index + 1;
        c.push(
            || format!("unit{u}_pitch_deg"),
            Number(unit.pitch.to_degrees()),
        );
        c.push(
            || format!("unit{u}_unloaded_wheels"),
            Count(unit.unloaded_wheels),
        );
        c.push(
            || format!("unit{u}_contact_length_mm"),
            Number(unit.contact_length * MM),
        );
        c.push(
            || format!("unit{u}_sprocket_height_mm"),
            Number(unit.sprocket_height() * MM),
        );
        c.push(
            || format!("unit{u}_idler_height_mm"),
            Number(unit.idler_height() * MM),
        );
        c.push(
            || format!("unit{u}_hitch_height_mm"),
            Number(unit.hitch_height() * MM),
        );
        if compact {
            continue;
        }
        for (wheel, w) in unit.wheels.iter().enumerate() {
            let k = wheel + 1;
            let reaction = match w.state {
                WheelState::OnStop { stop_reaction } => stop_reaction,
                _ => 0.0,
            };
            c.push(|| format!("unit{u}_wheel{k}_load_n"), Number(w.load));
            c.push(
                || format!("unit{u}_wheel{k}_arm_angle_deg"),
                Number(w.arm_angle.to_degrees()),
            );
            c.push(
                || format!("unit{u}_wheel{k}_state"),
                Word(state_name(w.state)),
            );
            c.push(
                || format!("unit{u}_wheel{k}_stop_reaction_n"),
                Number(reaction),
            );
        }
    }
    c.push(|| "status".to_string(), Word("ok"));
    c.cells
}
