//! Obstacle crossing: which walls the vehicle can climb, and how.
//!
//! - [`capability`](mod@capability): the highest vertical wall the vehicle can climb with pitch
//!   adjustment (the paper's Section 4.3.4), the best height of each crossing phase's
//!   governing point, and the smallest stroke change with which each phase clears a given
//!   wall.
//!
//! - [`plan`]: the five-phase crossing of Section 5.3 — key states, phase timing from the
//!   sprocket and idler envelopes, sprocket speeds at the key moments, PCHIP trajectories
//!   for the stroke and the sprocket speed, and feasibility checks along them (pass, fail
//!   or unchecked), at the reference speed, in a given total time or as fast as the
//!   actuator limits allow.
//! - [`obstacle_capability`](mod@obstacle_capability): the largest step, trench, slope,
//!   flight of stairs or wall the crossing simulation gets the vehicle over, with and
//!   without pitch adjustment, and what stops it just above.
//! - [`replay`]: a wall plan replayed through the crossing simulation on its wall.
//! - [`limits`]: the vehicle's actuator limits, each named by its vehicle-file field.
//! - [`timing`]: speed profiles along the path and the time-optimal one under speed caps
//!   and acceleration bounds.
//! - [`pchip`]: monotone piecewise cubic Hermite interpolation (Fritsch–Carlson).
//!
//! Builds on `atv-dynamics` for every attitude; no file or terminal I/O; SI units.
//!
//! ```
//! use atv_planning::capability::capability;
//! use atv_vehicle::Vehicle;
//!
//! let vehicle = Vehicle::paper();
//! let reach = capability(&vehicle, 0.002)?;
//! assert!((reach.wall_height() - 0.59281).abs() < 5e-5);
//! assert!(reach.improvement() > 1.25);
//! # Ok::<(), atv_planning::capability::CapabilityError>(())
//! ```

pub mod capability;
pub mod crossing;
pub mod limits;
pub mod obstacle_capability;
pub mod pchip;
pub mod plan;
pub mod replay;
pub mod timing;

pub use capability::{
    Capability, CapabilityError, Governing, Phase, PhaseClearance, PhaseReach, capability,
    clearances, phases,
};
pub use crossing::{
    CrossError, CrossFailure, CrossFailureReason, CrossRequest, CrossSample, Crossing, Schedule,
    simulate_crossing,
};
pub use obstacle_capability::{
    LimitingEvent, ObstacleCapability, ObstacleCapabilityError, ObstacleKind, Reach,
    ScheduleChoice, ScheduleReach, SearchRequest, obstacle_capability,
};
pub use plan::{
    Check, CheckKind, Knots, Plan, PlanError, PlanPhase, PlanRequest, RequestField, Sample, Status,
    Timing, plan_wall_crossing,
};
pub use replay::{
    NotProved, ReplayError, proof_of, replay_wall_plan, terrain_wall_plan, wall_terrain,
};

#[cfg(test)]
mod tests;
