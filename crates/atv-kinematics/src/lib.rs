//! Kinematics of an articulated tracked vehicle — a chain of tracked units joined by
//! pitch joints: the pitch mechanism, the torsion-bar suspension, where every key point of
//! a unit is, and the chain as one rigid body once the strokes are set.
//!
//! Pure functions and small value types, SI in and out (m, rad, N, N·m). These are the
//! building blocks the equilibrium solver (`atv-dynamics`) calls; this crate solves no
//! systems, knows nothing of how loads are shared between wheels, and does no I/O.
//!
//! - [`mechanism`]: η_A1, η_A2 from strokes, lever arms, cylinder force, moment capacity
//!   and the whole stroke range (paper eq 4–7);
//! - [`suspension`]: the torsion-bar load law and the free / loaded / past-stop state of
//!   an arm (eq 1–3);
//! - [`geometry`]: pivots, wheel centres, sprocket, idler, centre of mass and hitches of a
//!   unit, heights and contact length (Table 2);
//! - [`chain`]: the units placed through the joints ([`ChainShape`], [`ChainPose`]);
//! - [`level`]: the vehicle standing level, the reference for everything else.
//!
//! ```
//! use atv_kinematics::mechanism::mechanism_range;
//! use atv_vehicle::Vehicle;
//!
//! let range = mechanism_range(&Vehicle::paper().joints()[0]);
//! assert!((range.relative_pitch_full_retraction.to_degrees() - 47.515).abs() < 1e-3);
//! assert!((range.pitch_up.max.moment - 2650.72).abs() < 0.01);
//! ```

pub mod chain;
pub mod geometry;
pub mod level;
pub mod mechanism;
pub mod suspension;

pub use chain::{ChainPose, ChainShape, ShapedUnit};
pub use geometry::{Point, UnitBody, UnitKeyPoints, contact_length};
pub use level::{LevelAttitude, LevelHitch, LevelJoint, LevelUnit, level_attitude};
pub use mechanism::{
    CylinderEyes, CylinderId, CylinderSide, CylinderState, MechanismRange, MechanismState,
    PitchDirection,
};
pub use suspension::{Arm, ArmKind, ArmState, PitchedBar, TorsionBar};

use thiserror::Error;

/// Why a kinematic quantity cannot be computed.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A stroke change outside the cylinder's range.
    #[error(
        "{cylinder} cylinder stroke change {:.3} mm is outside its range {:.3} to {:.3} mm",
        stroke_change * 1e3, min_change * 1e3, max_change * 1e3
    )]
    StrokeOutOfRange {
        /// Which cylinder.
        cylinder: CylinderId,
        /// The change asked for, m.
        stroke_change: f64,
        /// Full retraction as a change from neutral, m (negative).
        min_change: f64,
        /// Full extension as a change from neutral, m (positive).
        max_change: f64,
    },
    /// Not one stroke change per cylinder.
    #[error(
        "{given} stroke change(s) given; the vehicle has {cylinders} cylinders (2 per joint, in chain order)"
    )]
    StrokeCount {
        /// How many were given.
        given: usize,
        /// How many cylinders the vehicle has.
        cylinders: usize,
    },
    /// The unit pitch puts the arm's free or stop angle beyond ±90° from the ground, where
    /// the trailing-arm model no longer applies.
    #[error(
        "unit pitch {:.3}° puts the arms outside ±90° from the ground (free {:.3}°, stop {:.3}°)",
        pitch.to_degrees(), free_arm_angle.to_degrees(), stop_arm_angle.to_degrees()
    )]
    ArmOutOfReach {
        /// The unit pitch, rad.
        pitch: f64,
        /// θ0 + η, rad.
        free_arm_angle: f64,
        /// θx + η, rad.
        stop_arm_angle: f64,
    },
}

#[cfg(test)]
mod tests;
