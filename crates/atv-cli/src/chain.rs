//! The chain in JSON: every unit and every joint of a solved attitude, the same keys for
//! every command and every number of units.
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

const MM: f64 = 1e3;

/// The name of a wheel state in output.
pub fn state_name(state: WheelState) -> &'static str {
    match state {
        WheelState::Free => "free",
        WheelState::Spring => "spring",
        WheelState::OnStop { .. } => "stop",
    }
}

/// A point as `[x, z]` in millimetres.
pub fn mm(point: Point) -> [f64; 2] {
    [point.x * MM, point.y * MM]
}

/// One road wheel (per track side).
#[derive(Debug, Serialize)]
pub struct ChainWheel {
    /// Wheel centre [x, z], mm.
    pub centre_mm: [f64; 2],
    /// Load per track side, N.
    pub load_n: f64,
    /// `free`, `spring` or `stop`.
    pub state: &'static str,
}

/// What every command says of a unit, but its wheels.
#[derive(Debug, Serialize)]
pub struct ChainUnitHead {
    /// The unit's name from the vehicle file.
    pub name: String,
    mass_kg: f64,
    /// Pitch, degrees, nose-up positive.
    pub pitch_deg: f64,
    centre_of_mass_mm: [f64; 2],
}

/// What every command says of a unit.
#[derive(Debug, Serialize)]
pub struct ChainUnit {
    /// Name, mass, pitch, centre of mass.
    #[serde(flatten)]
    pub head: ChainUnitHead,
    wheels: Vec<ChainWheel>,
}

/// One wheel of an attitude.
pub fn wheel(w: &WheelAttitude) -> ChainWheel {
    ChainWheel {
        centre_mm: mm(w.centre),
        load_n: w.load,
        state: state_name(w.state),
    }
}

/// Unit `index` of `vehicle` in an attitude, but its wheels.
pub fn unit_head(vehicle: &Vehicle, index: usize, unit: &UnitAttitude) -> ChainUnitHead {
    let data = &vehicle.units()[index];
    ChainUnitHead {
        name: data.name.clone(),
        mass_kg: data.mass,
        pitch_deg: unit.pitch.to_degrees(),
        centre_of_mass_mm: mm(unit.centre_of_mass),
    }
}

/// Unit `index` of `vehicle` in an attitude.
pub fn unit(vehicle: &Vehicle, index: usize, unit: &UnitAttitude) -> ChainUnit {
    ChainUnit {
        head: unit_head(vehicle, index, unit),
        wheels: unit.wheels.iter().map(wheel).collect(),
    }
}

/// Every unit of an attitude, front to back.
pub fn units(vehicle: &Vehicle, units: &[UnitAttitude]) -> Vec<ChainUnit> {
    units
        .iter()
        .enumerate()
        .map(|(index, attitude)| unit(vehicle, index, attitude))
        .collect()
}

/// What every command says of a joint.
#[derive(Debug, Serialize)]
pub struct ChainJoint {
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

/// Every joint of an attitude, front to back.
pub fn joints(joints: &[JointAttitude]) -> Vec<ChainJoint> {
    joints.iter().map(joint).collect()
}

/// One joint of an attitude.
pub fn joint(j: &JointAttitude) -> ChainJoint {
    ChainJoint {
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

/// A unit's display name in tables: its name from the file, or "unit k".
pub fn display_name(vehicle: &Vehicle, index: usize) -> String {
    let name = &vehicle.units()[index].name;
    if name.is_empty() {
        format!("unit {}", index + 1)
    } else {
        name.clone()
    }
}
