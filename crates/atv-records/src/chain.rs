//! The chain in records: every unit and every joint of a solved attitude, the same keys
//! for every command and every number of units.
//!
//! `units[i]`: `name`, `mass_kg`, `pitch_deg`, `centre_of_mass_mm` `[x, z]`, and
//! `wheels[j]` with `centre_mm` `[x, z]`, `load_n` (per track side) and `state`
//! (`free` / `spring` / `stop`). `joints[k]`: `front_stroke_change_mm`,
//! `rear_stroke_change_mm`, `relative_pitch_deg`, `link_angle_deg`, `force_x_n`,
//! `force_z_n`, `pitch_moment_front_n_m`, `pitch_moment_rear_n_m`. x is horizontal,
//! forward positive, z up, both in the ground frame of the solve (x = 0 at the first
//! joint's front hitch, z = 0 on the ground).

use atv_dynamics::{JointAttitude, UnitAttitude, WheelAttitude, WheelState};
use atv_kinematics::Point;
use atv_vehicle::Vehicle;
use serde::Serialize;

use crate::MM;

/// The name of a wheel state in output: `free`, `spring` or `stop`
/// ([`WheelState::name`]).
pub fn state_name(state: WheelState) -> &'static str {
    state.name()
}

/// A point as `[x, z]` in millimetres.
pub fn mm(point: Point) -> [f64; 2] {
    [point.x * MM, point.y * MM]
}

/// One road wheel (per track side).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct WheelRecord {
    /// Wheel centre [x, z], mm.
    pub centre_mm: [f64; 2],
    /// Load per track side, N.
    pub load_n: f64,
    /// `free`, `spring` or `stop`.
    pub state: &'static str,
}

impl WheelRecord {
    /// The record of one wheel of an attitude.
    pub fn new(wheel: &WheelAttitude) -> Self {
        WheelRecord {
            centre_mm: mm(wheel.centre),
            load_n: wheel.load,
            state: state_name(wheel.state),
        }
    }
}

/// What every command says of a unit, but its wheels.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct UnitHeadRecord {
    /// The unit's name from the vehicle file.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Pitch, degrees, nose-up positive.
    pub pitch_deg: f64,
    /// Centre of mass [x, z], mm.
    pub centre_of_mass_mm: [f64; 2],
}

impl UnitHeadRecord {
    /// Unit `index` of `vehicle` in an attitude, but its wheels.
    pub fn new(vehicle: &Vehicle, index: usize, unit: &UnitAttitude) -> Self {
        let data = &vehicle.units()[index];
        UnitHeadRecord {
            name: data.name.clone(),
            mass_kg: data.mass,
            pitch_deg: unit.pitch.to_degrees(),
            centre_of_mass_mm: mm(unit.centre_of_mass),
        }
    }
}

/// What every command says of a unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct UnitRecord {
    /// Name, mass, pitch, centre of mass.
    #[serde(flatten)]
    pub head: UnitHeadRecord,
    /// Its road wheels, front to back.
    pub wheels: Vec<WheelRecord>,
}

impl UnitRecord {
    /// Unit `index` of `vehicle` in an attitude.
    pub fn new(vehicle: &Vehicle, index: usize, unit: &UnitAttitude) -> Self {
        UnitRecord {
            head: UnitHeadRecord::new(vehicle, index, unit),
            wheels: unit.wheels.iter().map(WheelRecord::new).collect(),
        }
    }

    /// Every unit of an attitude, front to back.
    pub fn all(vehicle: &Vehicle, units: &[UnitAttitude]) -> Vec<UnitRecord> {
        units
            .iter()
            .enumerate()
            .map(|(index, attitude)| UnitRecord::new(vehicle, index, attitude))
            .collect()
    }
}

/// What every command says of a joint.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct JointRecord {
    /// Front cylinder's stroke change, mm.
    pub front_stroke_change_mm: f64,
    /// Rear cylinder's stroke change, mm.
    pub rear_stroke_change_mm: f64,
    /// η_ahead − η_behind, degrees.
    pub relative_pitch_deg: f64,
    /// Link angle, degrees.
    pub link_angle_deg: f64,
    /// F_Ax on the units ahead, N.
    pub force_x_n: f64,
    /// F_Az on the units ahead, N.
    pub force_z_n: f64,
    /// M_A1, N·m.
    pub pitch_moment_front_n_m: f64,
    /// M_A2, N·m.
    pub pitch_moment_rear_n_m: f64,
}

impl JointRecord {
    /// One joint of an attitude.
    pub fn new(j: &JointAttitude) -> Self {
        JointRecord {
            front_stroke_change_mm: j.mechanism.front.stroke_change * MM,
            rear_stroke_change_mm: j.mechanism.rear.stroke_change * MM,
            relative_pitch_deg: j.relative_pitch().to_degrees(),
            link_angle_deg: j.link_angle.to_degrees(),
            force_x_n: j.loads.force_x,
            force_z_n: j.loads.force_z,
            pitch_moment_front_n_m: j.loads.pitch_moment_front,
            pitch_moment_rear_n_m: j.loads.pitch_moment_rear,
        }
    }

    /// Every joint of an attitude, front to back.
    pub fn all(joints: &[JointAttitude]) -> Vec<JointRecord> {
        joints.iter().map(JointRecord::new).collect()
    }
}

/// A unit's display name: its name from the file, or "unit k".
pub fn display_name(vehicle: &Vehicle, index: usize) -> String {
    let name = &vehicle.units()[index].name;
    if name.is_empty() {
        format!("unit {}", index + 1)
    } else {
        name.clone()
    }
}
