//! `atv vehicle --format json`: the validated vehicle file and its level geometry (the
//! reference state: every unit at zero pitch, cylinders at mid-stroke).

use atv_kinematics::{LevelAttitude, LevelHitch, LevelJoint};
use atv_vehicle::{RawVehicle, Vehicle};
use serde::Serialize;

use crate::MM;
use crate::chain::display_name;

/// One unit standing level.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct LevelUnitRecord {
    /// Name.
    pub name: String,
    /// Theta0, degrees.
    pub theta0_deg: f64,
    /// Static wheel load, N.
    pub static_wheel_load_n: f64,
    /// Level sprocket height, mm.
    pub level_sprocket_height_mm: f64,
    /// Level idler height, mm.
    pub level_idler_height_mm: f64,
    /// The unit's one hitch (first and last units); `None` for a middle unit, which has two.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_hitch_height_mm: Option<f64>,
    /// Level front hitch height, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_front_hitch_height_mm: Option<f64>,
    /// Level rear hitch height, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_rear_hitch_height_mm: Option<f64>,
    /// Level centre of mass height, mm.
    pub level_centre_of_mass_height_mm: f64,
    /// Centre of mass to hitch, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub centre_of_mass_to_hitch_mm: Option<f64>,
    /// Centre of mass to front hitch, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub centre_of_mass_to_front_hitch_mm: Option<f64>,
    /// Centre of mass to rear hitch, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub centre_of_mass_to_rear_hitch_mm: Option<f64>,
    /// Level contact length, mm.
    pub level_contact_length_mm: f64,
}

/// One joint at its neutral strokes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct LevelJointRecord {
    /// Front cylinder neutral stroke, mm.
    pub front_cylinder_neutral_stroke_mm: f64,
    /// Rear cylinder neutral stroke, mm.
    pub rear_cylinder_neutral_stroke_mm: f64,
    /// Eta a1 at neutral, degrees.
    pub eta_a1_at_neutral_deg: f64,
    /// Eta a2 at neutral, degrees.
    pub eta_a2_at_neutral_deg: f64,
}

/// The vehicle standing level: every unit at zero pitch, every arm at its static angle,
/// cylinders at mid-stroke.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct LevelRecord {
    /// Total mass, kg.
    pub total_mass_kg: f64,
    /// Unit count.
    pub unit_count: usize,
    /// The highest wall the vehicle can climb without pitching: the first unit's sprocket.
    pub level_sprocket_height_mm: f64,
    /// A two-unit vehicle's one joint, at the top level as before.
    #[serde(flatten)]
    pub two_unit: Option<LevelJointRecord>,
    /// Units.
    pub units: Vec<LevelUnitRecord>,
    /// Joints.
    pub joints: Vec<LevelJointRecord>,
}

/// `atv vehicle --format json`: the vehicle file as validated, and what follows from it
/// standing level.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct VehicleRecord<'a> {
    /// Vehicle.
    pub vehicle: &'a RawVehicle,
    /// LevelRecord.
    pub derived: LevelRecord,
}

impl LevelRecord {
    /// What follows from `vehicle` standing level (`level`, from `level_attitude`).
    pub fn new(vehicle: &Vehicle, level: &LevelAttitude) -> Self {
        let joint_of = |joint: &LevelJoint| LevelJointRecord {
            front_cylinder_neutral_stroke_mm: joint.neutral_strokes.0 * MM,
            rear_cylinder_neutral_stroke_mm: joint.neutral_strokes.1 * MM,
            eta_a1_at_neutral_deg: joint.neutral_mechanism_angles.0.to_degrees(),
            eta_a2_at_neutral_deg: joint.neutral_mechanism_angles.1.to_degrees(),
        };
        let joints: Vec<LevelJointRecord> = level.joints.iter().map(joint_of).collect();
        let two_unit = (vehicle.unit_count() == 2).then(|| joint_of(&level.joints[0]));
        LevelRecord {
            total_mass_kg: vehicle.mass(),
            unit_count: vehicle.unit_count(),
            level_sprocket_height_mm: level.units[0].sprocket_height * MM,
            two_unit,
            units: level
                .units
                .iter()
                .enumerate()
                .map(|(index, unit)| {
                    let height = |h: Option<LevelHitch>| h.map(|h| h.height * MM);
                    let distance =
                        |h: Option<LevelHitch>| h.map(|h| h.centre_of_mass_distance * MM);
                    // An end unit has one hitch: today's keys name it.
                    let only = match (unit.front_hitch, unit.rear_hitch) {
                        (Some(_), Some(_)) => None,
                        (front, rear) => front.or(rear),
                    };
                    LevelUnitRecord {
                        name: display_name(vehicle, index),
                        theta0_deg: unit.free_arm_angle.to_degrees(),
                        static_wheel_load_n: unit.wheel_load,
                        level_sprocket_height_mm: unit.sprocket_height * MM,
                        level_idler_height_mm: unit.idler_height * MM,
                        level_hitch_height_mm: height(only),
                        level_front_hitch_height_mm: height(unit.front_hitch),
                        level_rear_hitch_height_mm: height(unit.rear_hitch),
                        level_centre_of_mass_height_mm: unit.centre_of_mass_height * MM,
                        centre_of_mass_to_hitch_mm: distance(only),
                        centre_of_mass_to_front_hitch_mm: distance(unit.front_hitch),
                        centre_of_mass_to_rear_hitch_mm: distance(unit.rear_hitch),
                        level_contact_length_mm: unit.contact_length * MM,
                    }
                })
                .collect(),
            joints,
        }
    }
}

impl<'a> VehicleRecord<'a> {
    /// The record of `vehicle` (its file `raw`) standing level.
    pub fn new(raw: &'a RawVehicle, vehicle: &Vehicle, level: &LevelAttitude) -> Self {
        VehicleRecord {
            vehicle: raw,
            derived: LevelRecord::new(vehicle, level),
        }
    }
}
