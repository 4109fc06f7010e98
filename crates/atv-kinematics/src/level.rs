//! The vehicle standing level: every unit at zero pitch, every arm at its static angle.
//!
//! These are the reference values a vehicle file is checked against (docs/model.md, "Conventions"): the
//! level sprocket height of the first unit is the highest wall the vehicle can climb
//! without pitching.

use atv_vehicle::Vehicle;

use crate::geometry::{Point, UnitKeyPoints};
use crate::mechanism::{CylinderSide, mechanism_angle};
use crate::suspension::{TorsionBar, static_wheel_load};

/// One hitch of a unit standing level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelHitch {
    /// Height above the ground, m.
    pub height: f64,
    /// Horizontal distance from the unit's centre of mass to the hitch, m, positive
    /// (l_10 behind the first unit's centre of mass, l_20 ahead of the last one's).
    pub centre_of_mass_distance: f64,
}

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
    /// Hitch to the unit ahead; `None` on the first unit.
    pub front_hitch: Option<LevelHitch>,
    /// Hitch to the unit behind; `None` on the last unit.
    pub rear_hitch: Option<LevelHitch>,
    /// Centre-of-mass height above the ground, m.
    pub centre_of_mass_height: f64,
    /// Contact length, m.
    pub contact_length: f64,
    /// The key points themselves.
    pub points: UnitKeyPoints,
}

/// One joint at its neutral strokes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelJoint {
    /// Neutral (mid-range) strokes of the front and rear cylinder, m.
    pub neutral_strokes: (f64, f64),
    /// Mechanism angles η_A1, η_A2 at the neutral strokes, rad (≈ 0).
    pub neutral_mechanism_angles: (f64, f64),
}

/// The whole vehicle standing level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelAttitude {
    /// Every unit, front to back.
    pub units: Vec<LevelUnit>,
    /// Every joint, front to back.
    pub joints: Vec<LevelJoint>,
}

fn level_unit(vehicle: &Vehicle, index: usize) -> LevelUnit {
    let unit = &vehicle.units()[index];
    let arm_angles = vec![unit.suspension.static_arm_angle; unit.road_wheels];
    let points = UnitKeyPoints::new(vehicle, index, 0.0, &arm_angles);
    let hitch = |at: Option<Point>| {
        at.map(|hitch| LevelHitch {
            height: points.height(&hitch),
            centre_of_mass_distance: (points.centre_of_mass.x - hitch.x).abs(),
        })
    };
    LevelUnit {
        free_arm_angle: TorsionBar::of(unit).free_angle,
        wheel_load: static_wheel_load(unit, vehicle.gravity()),
        sprocket_height: points.height(&points.sprocket),
        idler_height: points.height(&points.idler),
        front_hitch: hitch(points.front_hitch),
        rear_hitch: hitch(points.rear_hitch),
        centre_of_mass_height: points.height(&points.centre_of_mass),
        contact_length: points.contact_length(vehicle.track()),
        points,
    }
}

/// The level attitude of a vehicle.
pub fn level_attitude(vehicle: &Vehicle) -> LevelAttitude {
    LevelAttitude {
        units: (0..vehicle.unit_count())
            .map(|index| level_unit(vehicle, index))
            .collect(),
        joints: vehicle
            .joints()
            .iter()
            .map(|joint| {
                let neutral = CylinderSide::BOTH.map(|side| side.of(joint).neutral_stroke());
                LevelJoint {
                    neutral_strokes: (neutral[0], neutral[1]),
                    neutral_mechanism_angles: (
                        mechanism_angle(&joint.front_cylinder, neutral[0]),
                        mechanism_angle(&joint.rear_cylinder, neutral[1]),
                    ),
                }
            })
            .collect(),
    }
}
