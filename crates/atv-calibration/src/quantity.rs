//! What can be measured: quantities of a static attitude, named by their `atv attitude`
//! JSON keys (`eta1_deg`, `units[0].sprocket_height_mm`, `units[1].wheel_loads_n[2]`,
//! `joints[0].pitch_moment_front_n_m`), each with the unit its name carries.

use std::fmt;

use atv_dynamics::StaticAttitude;
use atv_vehicle::Vehicle;

/// The unit a key carries in its name; values are converted to SI once, on reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyUnit {
    /// `_deg`: degrees (rad inside).
    Degrees,
    /// `_mm`: millimetres (m inside).
    Millimetres,
    /// `_n`: newtons.
    Newtons,
    /// `_n_m`: newton metres.
    NewtonMetres,
    /// A count (`unloaded_wheels`).
    Count,
}

impl fmt::Display for KeyUnit {
    /// The key suffix that names the unit (`_deg`, `_mm`, `_n`, `_n_m`; empty for a count).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            KeyUnit::Degrees => "_deg",
            KeyUnit::Millimetres => "_mm",
            KeyUnit::Newtons => "_n",
            KeyUnit::NewtonMetres => "_n_m",
            KeyUnit::Count => "",
        })
    }
}

impl KeyUnit {
    /// SI value per file unit.
    pub fn to_si(self) -> f64 {
        match self {
            KeyUnit::Degrees => std::f64::consts::PI / 180.0,
            KeyUnit::Millimetres => 1e-3,
            KeyUnit::Newtons | KeyUnit::NewtonMetres | KeyUnit::Count => 1.0,
        }
    }
}

/// One quantity of a static attitude. Indices are 0-based, as in the JSON keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Quantity {
    /// A unit's pitch η, rad.
    UnitPitch(usize),
    /// A unit's sprocket-centre height, m.
    SprocketHeight(usize),
    /// A unit's idler-centre height, m.
    IdlerHeight(usize),
    /// A unit's lowest hitch height, m.
    HitchHeight(usize),
    /// A unit's centre-of-mass height, m.
    CentreOfMassHeight(usize),
    /// A unit's contact length L, m.
    ContactLength(usize),
    /// A unit's track load (one side), N.
    TrackLoad(usize),
    /// A unit's number of unloaded wheels.
    UnloadedWheels(usize),
    /// One wheel's load (one side), N.
    WheelLoad {
        /// Unit index.
        unit: usize,
        /// Wheel index, front to back.
        wheel: usize,
    },
    /// One wheel's arm angle from the ground, rad.
    ArmAngle {
        /// Unit index.
        unit: usize,
        /// Wheel index, front to back.
        wheel: usize,
    },
    /// A joint's relative pitch η_ahead − η_behind, rad.
    RelativePitch(usize),
    /// A joint's link angle η_A, rad.
    LinkAngle(usize),
    /// A joint's mechanism angle η_A1, rad.
    MechanismAngleFront(usize),
    /// A joint's mechanism angle η_A2, rad.
    MechanismAngleRear(usize),
    /// A joint's vertical force F_Az on the units ahead, N.
    ForceZ(usize),
    /// A joint's pitch moment M_A1, N·m.
    PitchMomentFront(usize),
    /// A joint's pitch moment M_A2, N·m.
    PitchMomentRear(usize),
    /// A joint's lower hitch height, m.
    JointLowestHitch(usize),
    /// The lowest hitch height over every joint, m (h_Amin).
    LowestHitchHeight,
    /// The highest wall every phase could clear in this attitude, m.
    WallHeight,
}

impl Quantity {
    /// Its value in an attitude, SI.
    pub fn value(self, a: &StaticAttitude) -> f64 {
        match self {
            Quantity::UnitPitch(u) => a.units[u].pitch,
            Quantity::SprocketHeight(u) => a.units[u].sprocket_height(),
            Quantity::IdlerHeight(u) => a.units[u].idler_height(),
            Quantity::HitchHeight(u) => a.units[u].hitch_height(),
            Quantity::CentreOfMassHeight(u) => a.units[u].centre_of_mass.y,
            Quantity::ContactLength(u) => a.units[u].contact_length,
            Quantity::TrackLoad(u) => a.units[u].track_load,
            Quantity::UnloadedWheels(u) => a.units[u].unloaded_wheels as f64,
            Quantity::WheelLoad { unit, wheel } => a.units[unit].wheels[wheel].load,
            Quantity::ArmAngle { unit, wheel } => a.units[unit].wheels[wheel].arm_angle,
            Quantity::RelativePitch(k) => a.joints[k].relative_pitch(),
            Quantity::LinkAngle(k) => a.joints[k].link_angle,
            Quantity::MechanismAngleFront(k) => a.joints[k].mechanism.front.mechanism_angle,
            Quantity::MechanismAngleRear(k) => a.joints[k].mechanism.rear.mechanism_angle,
            Quantity::ForceZ(k) => a.joints[k].loads.force_z,
            Quantity::PitchMomentFront(k) => a.joints[k].loads.pitch_moment_front,
            Quantity::PitchMomentRear(k) => a.joints[k].loads.pitch_moment_rear,
            Quantity::JointLowestHitch(k) => a.joints[k].lowest_hitch_height(),
            Quantity::LowestHitchHeight => a.lowest_hitch_height(),
            Quantity::WallHeight => a.wall_height(),
        }
    }
}

/// A measured key: its text, what it names and its unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Key {
    /// The key as written, e.g. `units[0].sprocket_height_mm`.
    pub text: String,
    /// What it names.
    pub quantity: Quantity,
    /// The unit in its name.
    pub unit: KeyUnit,
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// The top-level keys of `atv attitude` that can be measured (the two-unit ones name
/// joint 0 and units 0 and 1).
pub const TOP_LEVEL_KEYS: [&str; 11] = [
    "eta1_deg",
    "eta2_deg",
    "eta_a1_deg",
    "eta_a2_deg",
    "link_angle_deg",
    "relative_pitch_deg",
    "coupling_force_z_n",
    "pitch_moment_front_n_m",
    "pitch_moment_rear_n_m",
    "lowest_hitch_height_mm",
    "wall_height_mm",
];

/// The keys under `units[i].` (`wheel_loads_n` and `arm_angles_deg` take `[j]`).
pub const UNIT_KEYS: [&str; 10] = [
    "pitch_deg",
    "sprocket_height_mm",
    "idler_height_mm",
    "hitch_height_mm",
    "centre_of_mass_height_mm",
    "contact_length_mm",
    "track_load_n",
    "unloaded_wheels",
    "wheel_loads_n[j]",
    "arm_angles_deg[j]",
];

/// The keys under `joints[k].`.
pub const JOINT_KEYS: [&str; 8] = [
    "relative_pitch_deg",
    "link_angle_deg",
    "eta_a1_deg",
    "eta_a2_deg",
    "force_z_n",
    "pitch_moment_front_n_m",
    "pitch_moment_rear_n_m",
    "lowest_hitch_height_mm",
];

/// `name[index]` → (name, index); `name` → (name, None).
fn indexed(text: &str) -> Result<(&str, Option<usize>), String> {
    match text.split_once('[') {
        None => Ok((text, None)),
        Some((name, rest)) => {
            let digits = rest
                .strip_suffix(']')
                .ok_or_else(|| format!("`{text}`: unbalanced [ ]"))?;
            let index = digits
                .parse()
                .map_err(|_| format!("`{text}`: an index is a whole number"))?;
            Ok((name, Some(index)))
        }
    }
}

fn known() -> String {
    format!(
        "measurable keys: {}; units[i].{{{}}}; joints[k].{{{}}}",
        TOP_LEVEL_KEYS.join(", "),
        UNIT_KEYS.join(", "),
        JOINT_KEYS.join(", ")
    )
}

/// Reads a key for `vehicle`: every index must exist, and the two-unit top-level keys
/// need a two-unit vehicle. The error says what is wrong and what keys exist.
pub fn parse_key(text: &str, vehicle: &Vehicle) -> Result<Key, String> {
    use KeyUnit::*;
    use Quantity::*;
    let units = vehicle.unit_count();
    let joints = vehicle.joints().len();
    let unknown = || format!("`{text}` is not a measurable key ({})", known());
    let key = |quantity, unit| {
        Ok(Key {
            text: text.to_string(),
            quantity,
            unit,
        })
    };
    let (head, tail) = match text.split_once('.') {
        Some((head, tail)) => (head, Some(tail)),
        None => (text, None),
    };
    let Some(tail) = tail else {
        let two_unit = |quantity, unit| {
            if units == 2 {
                key(quantity, unit)
            } else {
                Err(format!(
                    "`{text}` is a two-unit key; this vehicle has {units} units: name the unit or joint, \
                     e.g. units[0].pitch_deg or joints[0].relative_pitch_deg"
                ))
            }
        };
        return match text {
            "eta1_deg" => two_unit(UnitPitch(0), Degrees),
            "eta2_deg" => two_unit(UnitPitch(1), Degrees),
            "eta_a1_deg" => two_unit(MechanismAngleFront(0), Degrees),
            "eta_a2_deg" => two_unit(MechanismAngleRear(0), Degrees),
            "link_angle_deg" => two_unit(LinkAngle(0), Degrees),
            "relative_pitch_deg" => two_unit(RelativePitch(0), Degrees),
            "coupling_force_z_n" => two_unit(ForceZ(0), Newtons),
            "pitch_moment_front_n_m" => two_unit(PitchMomentFront(0), NewtonMetres),
            "pitch_moment_rear_n_m" => two_unit(PitchMomentRear(0), NewtonMetres),
            "lowest_hitch_height_mm" => key(LowestHitchHeight, Millimetres),
            "wall_height_mm" => key(WallHeight, Millimetres),
            _ => Err(unknown()),
        };
    };
    let (group, index) = indexed(head)?;
    let Some(index) = index else {
        return Err(unknown());
    };
    match group {
        "units" => {
            if index >= units {
                return Err(format!(
                    "`{text}`: the vehicle has {units} units (units[0] to units[{}])",
                    units - 1
                ));
            }
            let (name, wheel) = indexed(tail)?;
            let wheels = vehicle.units()[index].road_wheels;
            let wheel_index = |wheel: Option<usize>| match wheel {
                Some(j) if j < wheels => Ok(j),
                Some(j) => Err(format!(
                    "`{text}`: units[{index}] has {wheels} road wheels; index {j} is out of range"
                )),
                None => Err(format!("`{text}`: name a wheel, e.g. {name}[0]")),
            };
            match (name, wheel) {
                ("pitch_deg", None) => key(UnitPitch(index), Degrees),
                ("sprocket_height_mm", None) => key(SprocketHeight(index), Millimetres),
                ("idler_height_mm", None) => key(IdlerHeight(index), Millimetres),
                ("hitch_height_mm", None) => key(HitchHeight(index), Millimetres),
                ("centre_of_mass_height_mm", None) => key(CentreOfMassHeight(index), Millimetres),
                ("contact_length_mm", None) => key(ContactLength(index), Millimetres),
                ("track_load_n", None) => key(TrackLoad(index), Newtons),
                ("unloaded_wheels", None) => key(UnloadedWheels(index), Count),
                ("wheel_loads_n", wheel) => key(
                    WheelLoad {
                        unit: index,
                        wheel: wheel_index(wheel)?,
                    },
                    Newtons,
                ),
                ("arm_angles_deg", wheel) => key(
                    ArmAngle {
                        unit: index,
                        wheel: wheel_index(wheel)?,
                    },
                    Degrees,
                ),
                _ => Err(unknown()),
            }
        }
        "joints" => {
            if index >= joints {
                return Err(format!(
                    "`{text}`: the vehicle has {joints} joint(s) (joints[0] to joints[{}])",
                    joints - 1
                ));
            }
            match tail {
                "relative_pitch_deg" => key(RelativePitch(index), Degrees),
                "link_angle_deg" => key(LinkAngle(index), Degrees),
                "eta_a1_deg" => key(MechanismAngleFront(index), Degrees),
                "eta_a2_deg" => key(MechanismAngleRear(index), Degrees),
                "force_z_n" => key(ForceZ(index), Newtons),
                "pitch_moment_front_n_m" => key(PitchMomentFront(index), NewtonMetres),
                "pitch_moment_rear_n_m" => key(PitchMomentRear(index), NewtonMetres),
                "lowest_hitch_height_mm" => key(JointLowestHitch(index), Millimetres),
                _ => Err(unknown()),
            }
        }
        _ => Err(unknown()),
    }
}
