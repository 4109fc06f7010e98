//! Torsion-bar trailing-arm suspension (paper eq 1–3, MODEL.md §3).
//!
//! Arm angles θ are measured from the **ground** horizontal, wheel hanging below its pivot;
//! relative to the unit's pivot line the arm stands at θ − η. The bar is unloaded at
//! θ0 + η and the bump stop is at θx + η. Between them the wheel load is the bar's torque
//! over the arm's horizontal lever: q = k_t (θ0 + η − θ) / (r_b cos θ).

use std::f64::consts::FRAC_PI_2;

use atv_vehicle::{Suspension, Unit};

use crate::KinematicsError;

/// The suspension of one road wheel, as the equilibrium needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsionBar {
    /// Arm length, m (r_b).
    pub arm_length: f64,
    /// Stiffness, N·m/rad (k_t).
    pub stiffness: f64,
    /// Unloaded arm angle relative to the pivot line, rad (θ0).
    pub free_angle: f64,
    /// Bump-stop arm angle relative to the pivot line, rad (θx).
    pub stop_angle: f64,
}

/// Where a wheel's arm sits for a given pivot height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmState {
    /// The pivot is too high for the wheel to reach the ground: the arm hangs unloaded at
    /// θ0 + η.
    Free {
        /// Arm angle from the ground, rad.
        arm_angle: f64,
    },
    /// The wheel is on the ground and the bar carries it.
    Loaded {
        /// Arm angle from the ground, rad.
        arm_angle: f64,
        /// Wheel load from the bar, N (≥ 0).
        load: f64,
    },
    /// Keeping the wheel above ground would push the arm past its stop: the wheel belongs
    /// in the stop set, where it sits at θx + η and the stop adds a reaction.
    PastStop {
        /// The stop's arm angle from the ground, rad.
        arm_angle: f64,
        /// The bar's share of the load at the stop, N.
        spring_load: f64,
    },
}

impl ArmState {
    /// The arm angle from the ground, rad.
    pub fn arm_angle(&self) -> f64 {
        match *self {
            ArmState::Free { arm_angle }
            | ArmState::Loaded { arm_angle, .. }
            | ArmState::PastStop { arm_angle, .. } => arm_angle,
        }
    }
}

impl TorsionBar {
    /// The bar of every wheel of `unit`.
    pub fn of(unit: &Unit) -> TorsionBar {
        let Suspension {
            arm_length,
            torsion_stiffness,
            bump_stop_angle,
            free_arm_angle,
            ..
        } = unit.suspension;
        TorsionBar {
            arm_length,
            stiffness: torsion_stiffness,
            free_angle: free_arm_angle,
            stop_angle: bump_stop_angle,
        }
    }

    /// Arm angle from the ground at which the bar is unloaded, for unit pitch η (rad).
    pub fn free_arm_angle(&self, pitch: f64) -> f64 {
        self.free_angle + pitch
    }

    /// Arm angle from the ground at the bump stop, for unit pitch η (rad).
    pub fn stop_arm_angle(&self, pitch: f64) -> f64 {
        self.stop_angle + pitch
    }

    /// Wheel load (N) from the bar at arm angle θ for unit pitch η (eq 3).
    pub fn load(&self, pitch: f64, arm_angle: f64) -> f64 {
        self.stiffness * (self.free_angle + pitch - arm_angle) / (self.arm_length * arm_angle.cos())
    }

    /// The arm's state when its pivot stands `pivot_lift` (m) above the height of a grounded
    /// wheel centre (r + h_t above the ground), for unit pitch η.
    ///
    /// The arm angle follows from sin θ = pivot_lift / r_b. The model's arms hang between
    /// −90° and 90° from the ground; a pitch that puts the free or stop angle outside that
    /// interval is an error rather than a silently mirrored arm.
    pub fn arm_state(&self, pitch: f64, pivot_lift: f64) -> Result<ArmState, KinematicsError> {
        let free = self.free_arm_angle(pitch);
        let stop = self.stop_arm_angle(pitch);
        if !(free < FRAC_PI_2 && stop > -FRAC_PI_2) {
            return Err(KinematicsError::ArmOutOfReach {
                pitch,
                free_arm_angle: free,
                stop_arm_angle: stop,
            });
        }
        let reach = pivot_lift / self.arm_length;
        Ok(if reach >= free.sin() {
            ArmState::Free { arm_angle: free }
        } else if reach < stop.sin() {
            ArmState::PastStop {
                arm_angle: stop,
                spring_load: self.load(pitch, stop),
            }
        } else {
            let arm_angle = reach.asin();
            ArmState::Loaded {
                arm_angle,
                load: self.load(pitch, arm_angle),
            }
        })
    }
}

/// Load on each road wheel (N) when the unit stands level on its own: its weight shared
/// equally by the 2n wheels of both sides.
pub fn static_wheel_load(unit: &Unit, gravity: f64) -> f64 {
    unit.mass * gravity / (2 * unit.road_wheels) as f64
}
