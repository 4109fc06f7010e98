//! The vehicle standing level: both units at zero pitch, every arm at its static angle.
//!
//! These are the reference values a vehicle file is checked against (MODEL.md §4): the
//! level sprocket height is the highest wall the vehicle can climb without pitching.

use atv_vehicle::Vehicle;

use crate::geometry::{UnitKeyPoints, UnitRole};
use crate::mechanism::{CylinderSide, mechanism_angle};
use crate::suspension::{TorsionBar, static_wheel_load};

/// One unit standing level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelUnit {
    /// Unloaded arm angle θ0 relative to the pivot line, rad.
    pub free_arm_angle: f64,
    /// Load on every road wheel, N (m g / 2n).
    pub wheel_load: f64,
    /// Sprocket-centre height above the ground, m.
    pub sprocket_height: f64,
    /// Idler-centre height above the ground, m.
    pub idler_height: f64,
    /// Hitch height above the ground, m.
    pub hitch_height: f64,
    /// Centre-of-mass height above the ground, m.
    pub centre_of_mass_height: f64,
    /// Horizontal distance from the centre of mass to the unit's hitch, m (l_10, l_20).
    pub centre_of_mass_to_hitch: f64,
    /// Contact length, m.
    pub contact_length: f64,
    /// The key points themselves.
    pub points: UnitKeyPoints,
}

/// The whole vehicle standing level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelAttitude {
    /// Front and rear unit.
    pub units: [LevelUnit; 2],
    /// Neutral (mid-range) strokes of the front and rear cylinder, m.
    pub neutral_strokes: [f64; 2],
    /// Mechanism angles η_A1, η_A2 at the neutral strokes, rad (≈ 0).
    pub neutral_mechanism_angles: [f64; 2],
}

fn level_unit(vehicle: &Vehicle, role: UnitRole) -> LevelUnit {
    let unit = role.of(vehicle);
    let arm_angles = vec![unit.suspension.static_arm_angle; unit.road_wheels];
    let points = UnitKeyPoints::new(vehicle, role, 0.0, &arm_angles);
    let centre_of_mass_to_hitch = match role {
        UnitRole::Front => points.centre_of_mass.x - points.hitch.x,
        UnitRole::Rear => points.hitch.x - points.centre_of_mass.x,
    };
    LevelUnit {
        free_arm_angle: TorsionBar::of(unit).free_angle,
        wheel_load: static_wheel_load(unit, vehicle.gravity()),
        sprocket_height: points.height(&points.sprocket),
        idler_height: points.height(&points.idler),
        hitch_height: points.height(&points.hitch),
        centre_of_mass_height: points.height(&points.centre_of_mass),
        centre_of_mass_to_hitch,
        contact_length: points.contact_length(vehicle.track()),
        points,
    }
}

/// The level attitude of a vehicle.
pub fn level_attitude(vehicle: &Vehicle) -> LevelAttitude {
    let joint = vehicle.joint();
    let neutral = CylinderSide::BOTH.map(|side| side.of(joint).neutral_stroke());
    LevelAttitude {
        units: UnitRole::BOTH.map(|role| level_unit(vehicle, role)),
        neutral_strokes: neutral,
        neutral_mechanism_angles: [
            mechanism_angle(&joint.front_cylinder, neutral[0]),
            mechanism_angle(&joint.rear_cylinder, neutral[1]),
        ],
    }
}
