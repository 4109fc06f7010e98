//! `atv`: pitch dynamics of articulated tracked vehicles — chains of tracked units joined
//! by hydraulic pitch mechanisms — as a library. One dependency line gives every layer:
//!
//! | module | crate | what it owns |
//! |---|---|---|
//! | [`vehicle`] | `atv-vehicle` | vehicle files: parsing, `--set`-style overrides, validation, the paper's vehicle |
//! | [`kinematics`] | `atv-kinematics` | pitch-mechanism and torsion-bar geometry, the rigid chain |
//! | [`contact`] | `atv-contact` | track–ground pressure and Janosi–Wong traction |
//! | [`dynamics`] | `atv-dynamics` | static attitudes, driving states, sweeps, the design space |
//! | [`terrain`] | `atv-terrain` | ground profiles (terrain files, obstacle shorthands), the `Ground` the solvers stand on |
//! | [`planning`] | `atv-planning` | wall-climbing capability, crossing plans, crossings of a terrain simulated |
//! | [`report`] | `atv-report` | the paper comparison and figures |
//! | [`calibration`] | `atv-calibration` | fitting vehicle-file fields to measured attitudes |
//! | [`numeric`] | `atv-numeric` | the one Newton, root finders, grids |
//! | [`records`] | `atv-records` | every result as unit-named, serialisable records: the `atv` command's JSON and CSV keys (feature `serde`, on by default) |
//!
//! [`prelude`] has the types most programs need; [`nalgebra`] is re-exported for
//! [`kinematics::Point`]. Quantities are SI (m, rad, N, kg, s) throughout; vehicle files
//! carry their units in their field names (`mass_kg`, `arm_length_mm`).
//!
//! ```
//! use atv::prelude::*;
//!
//! // The paper's vehicle with a heavier rear unit, edited in code and validated again.
//! let mut raw = RawVehicle::paper();
//! raw.units[1].mass_kg = 540.0;
//! let vehicle = raw.validate()?;
//!
//! // Where it comes to rest with every cylinder retracted 26 mm.
//! let attitude = StaticSolver::new(&vehicle).solve_common(-0.026)?;
//! assert!(attitude.units[0].pitch > 0.0);
//!
//! // The highest wall it climbs, and a plan for a 400 mm one.
//! let reach = capability(&vehicle, 0.002)?;
//! assert!(reach.wall_height() > 0.5);
//! let plan = plan_wall_crossing(&vehicle, &PlanRequest::paper(0.4))?;
//! assert!(plan.total_duration() > 5.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use atv_calibration as calibration;
pub use atv_contact as contact;
pub use atv_dynamics as dynamics;
pub use atv_kinematics as kinematics;
pub use atv_numeric as numeric;
pub use atv_planning as planning;
pub use atv_report as report;
pub use atv_terrain as terrain;
pub use atv_vehicle as vehicle;
pub use nalgebra;

#[cfg(feature = "serde")]
pub use atv_records as records;
/// `serde_json`, to write [`records`] (feature `serde`).
#[cfg(feature = "serde")]
pub use atv_records::serde_json;

/// The types and functions most programs use, for `use atv::prelude::*`.
pub mod prelude {
    pub use atv_contact::{Pressure, PressureModel};
    pub use atv_dynamics::{
        DesignError, DriveCondition, DriveError, DriveMode, DriveState, SolveError, StaticAttitude,
        StaticSolver, check_design, solve_drive, sweep_common, sweep_strokes,
    };
    pub use atv_kinematics::{MechanismState, Point, level_attitude};
    pub use atv_planning::{
        Capability, CapabilityError, Plan, PlanError, PlanRequest, Status, capability, clearances,
        plan_wall_crossing,
    };
    pub use atv_vehicle::{
        Override, PAPER_VEHICLE_JSON, RawVehicle, ValidationErrors, Vehicle, VehicleError, load,
    };

    pub use atv_dynamics::{DesignAxis, DesignSweep};

    #[cfg(feature = "serde")]
    pub use atv_records::{
        AttitudeRecord, CapabilityRecord, DriveRecord, MechanismRecord, PlanRecord, PressureRecord,
        SweepColumns, SweepRow, to_json,
    };
}
