//! The results of `atv` as records: plain data with the unit in every field's name
//! (`eta1_deg`, `load_n`, `wall_height_mm`), converted once from the SI results of the
//! model crates and `Serialize`. The `atv` command's JSON and CSV are made from these
//! types, so a program that saves a result through them writes what the command writes,
//! key for key and byte for byte.
//!
//! - [`chain`]: a unit, a wheel, a joint of any attitude (the keys every command shares);
//! - [`attitude`]: [`AttitudeRecord`], `atv attitude --format json`;
//! - [`pressure`]: [`PressureRecord`], `atv pressure --format json`;
//! - [`terrain`]: [`TerrainCheckRecord`], `atv terrain check --format json`;
//! - [`vehicle`]: [`VehicleRecord`], `atv vehicle --format json`;
//! - [`sweep`]: [`SweepColumns`] and [`SweepRow`], one row of `atv sweep` (CSV or JSON
//!   lines, with the `--over` values leading);
//! - [`capability`]: [`CapabilityRecord`], `atv capability --format json`;
//! - [`obstacle`]: [`ObstacleCapabilityRecord`], `atv capability --obstacle KIND --format json`;
//! - [`cross`]: [`CrossRecord`], `atv cross --format json`;
//! - [`drive`]: [`DriveRecord`], [`DriveSweepRecord`], `atv drive --format json`;
//! - [`fit`]: [`FitRecord`], `atv fit --format json`;
//! - [`mechanism`]: [`MechanismRecord`], `atv mechanism --format json`;
//! - [`plan`]: [`PlanRecord`], `atv plan --format json` and its CSV trajectory.
//!
//! It knows no physics: every number is a model crate's, converted (m → mm, rad → deg)
//! and renamed. No file or terminal I/O; [`to_json`] gives the text.
//!
//! ```
//! use atv_dynamics::StaticSolver;
//! use atv_records::{AttitudeRecord, to_json};
//! use atv_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! let attitude = StaticSolver::new(&vehicle).solve_common(-0.026)?;
//! let record = AttitudeRecord::new(&vehicle, &attitude);
//! assert_eq!(record.stroke_changes_mm, [-26.0, -26.0]);
//! // Exactly what `atv attitude --stroke-change-mm -26 --format json` prints.
//! let text = to_json(&record)?;
//! assert!(text.contains("\"eta1_deg\": "));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod attitude;
pub mod capability;
pub mod chain;
pub mod cross;
pub mod drive;
pub mod fit;
pub mod mechanism;
pub mod obstacle;
pub mod plan;
pub mod pressure;
pub mod sweep;
pub mod terrain;
pub mod vehicle;

pub use attitude::{
    AttitudeJointRecord, AttitudeRecord, AttitudeUnitRecord, ContactRecord, TerrainKeys,
    TwoUnitKeys,
};
pub use capability::{CapabilityRecord, ClearanceRecord, PhaseReachRecord};
pub use chain::{JointRecord, UnitHeadRecord, UnitRecord, WheelRecord};
pub use cross::{
    CrossContactRecord, CrossFailureRecord, CrossRecord, CrossSampleRecord, CrossUnitRecord,
};
pub use drive::{DriveRecord, DriveSweepRecord};
pub use fit::FitRecord;
pub use mechanism::{MechanismCurveRecord, MechanismRecord};
pub use obstacle::{ObstacleCapabilityRecord, ObstacleReachRecord};
pub use plan::{CheckRecord, PhaseRecord, PlanRecord, SampleRecord};
pub use pressure::PressureRecord;
pub use sweep::{NamedSweepRow, SweepCell, SweepColumns, SweepRow};
pub use terrain::TerrainCheckRecord;
pub use vehicle::{LevelRecord, VehicleRecord};

/// `serde_json`, for programs that write records without naming it themselves.
pub use serde_json;

/// Millimetres per metre: the one conversion factor of lengths in records.
pub(crate) const MM: f64 = 1e3;

/// A length in metres as millimetres rounded to a picometre (1e-9 mm): a value given in
/// millimetres (a flag, a grid point) comes back as given, not as
/// 17.299999999999997 after its m → mm round trip.
pub(crate) fn echo_mm(metres: f64) -> f64 {
    (metres * MM * 1e9).round() / 1e9
}

/// Pretty JSON with a trailing newline: the text `atv … --format json` prints.
///
/// # Errors
///
/// `serde_json`'s, for a value it cannot write (none of the records here: their numbers
/// are finite and their keys strings).
pub fn to_json(value: &impl serde::Serialize) -> Result<String, serde_json::Error> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests;
