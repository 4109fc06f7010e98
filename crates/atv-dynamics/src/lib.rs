//! Whole-vehicle equilibrium: where the articulated vehicle comes to rest, and what the
//! pitch mechanism must hold.
//!
//! - [`statics`]: the static pitch attitude for given cylinder strokes (the paper's
//!   Section 4.3, for a chain of any number of units): the rigid chain on its torsion-bar
//!   wheels, with the active-set
//!   search for wheels on their bump stops and the free-wheel rule, Newton steps solved
//!   with faer, a bracketed fallback; [`StaticSolver`], [`StaticAttitude`].
//! - [`drive`]: driving at a steady speed and acceleration (Sections 3 and 5.1–5.2): the
//!   common sprocket slip from the ground balance, each track's Janosi–Wong traction from
//!   its pressure distribution, the joint forces; active, locked and compliant modes.
//! - [`joints`]: what each joint carries (forces, pitch moments), the one law for statics
//!   and driving;
//! - [`sweep`]: many strokes in parallel (rayon), results in order; design sweeps
//!   ([`DesignSweep`]: vehicle-file fields as outer axes, in fixed chunks);
//! - [`design`]: whether a vehicle stands on its wheels at mid-stroke, and where it does.
//! - [`terrain`]: the static attitude on a terrain profile at a position along it, with
//!   its contacts ([`solve_on_terrain`]); [`StaticSolver::on_ground`] stands the chain on
//!   any [`atv_terrain::Ground`].
//!
//! Its Newton runs, root finders and linear solves are `atv-numeric`'s (which holds the
//! workspace's one faer call); no faer type appears here. No file or terminal I/O. SI
//! units throughout.
//!
//! ```
//! use atv_dynamics::StaticSolver;
//! use atv_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! // Both cylinders of the paper vehicle's one joint retracted 26 mm.
//! let attitude = StaticSolver::new(&vehicle).solve(&[-0.026, -0.026])?;
//! // Pitch-up: the front unit noses up, the rear one down.
//! assert!(attitude.units[0].pitch > 0.0 && attitude.units[1].pitch < 0.0);
//! assert!(attitude.link_balance(&vehicle).abs() < 1e-6);
//! # Ok::<(), atv_dynamics::SolveError>(())
//! ```

mod assembly;
pub mod design;
pub mod drive;
pub mod joints;
pub mod statics;
pub mod sweep;
pub mod terrain;
pub mod track;

pub use assembly::WheelId;
pub use design::{
    DesignError, DesignSpace, MAX_MID_STROKE_MECHANISM_ANGLE, StandOutcome, check_design,
};
pub use drive::{
    CompliantFailure, Condition, DriveCondition, DriveError, DriveMode, DriveState, TrackDrive,
    acceleration_sweep, coupling_sign_changes, locked_stroke_changes, solve_drive,
    solve_drive_at_rest, solve_drive_from, stroke_change_for_relative_pitch,
    stroke_change_for_unit_pitch,
};
pub use joints::{JointLoads, UnitForces, joint_loads};
pub use statics::{
    Hint, JointAttitude, NoEquilibriumReason, Residuals, RigidPoint, SolveError, SolveMethod,
    StaticAttitude, StaticSolver, StopSet, UnitAttitude, WheelAttitude, WheelState,
};
pub use sweep::{
    DESIGN_CHUNK, DesignAxis, DesignChunk, DesignSweep, DesignSweepError, Strokes, SweepResult,
    common_stroke_grid, sweep_common, sweep_strokes, sweep_strokes_serial,
};
pub use terrain::{
    Anchor, Clearance, Contact, ContactPart, FrictionCheck, TerrainAttitude, TerrainSolveError,
    continue_on_terrain_at, remembering_failed_solves, settle_on_terrain_at, solve_on_terrain,
    solve_on_terrain_at, solve_on_terrain_from,
};

#[cfg(test)]
mod tests;
