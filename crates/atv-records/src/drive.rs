//! `atv drive --format json` (and the rows of its CSV): a driving state's slip,
//! sprocket speed, each track's traction and each joint's forces; an acceleration
//! sweep's rows with where each joint's longitudinal force changes sign.

use atv_contact::PressureModel;
use atv_dynamics::{DriveMode, DriveState, JointAttitude, TrackDrive, UnitAttitude};
use atv_vehicle::Vehicle;
use serde::Serialize;

use crate::MM;
use crate::chain::{JointRecord, UnitRecord};

/// kilopascals per pascal.
const KPA: f64 = 1e-3;

/// A two-unit vehicle's value for each track, front and rear.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PerTrack {
    /// Front.
    pub front: f64,
    /// Rear.
    pub rear: f64,
}

/// A two-unit vehicle's load non-uniformity log10(q_1 / q_n) per track.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Nonuniformity {
    /// Left out when an end wheel carries nothing, with `front_undefined` saying why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_log10: Option<f64>,
    /// Rear, log10.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_log10: Option<f64>,
    /// Front undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_undefined: Option<String>,
    /// Rear undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_undefined: Option<String>,
}

/// Minimum pressure of each unit's track; left out for a unit with no wheel on the
/// ground, with `front_undefined` saying so.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct MinPressure {
    /// Front.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<f64>,
    /// Rear.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear: Option<f64>,
    /// Front undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_undefined: Option<&'static str>,
    /// Rear undefined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_undefined: Option<&'static str>,
}

/// Why a unit's load non-uniformity log10(q_1 / q_n) is not a number: an end wheel hangs
/// free (the ratio would be 0 or infinite).
pub fn nonuniformity_undefined(unit: &UnitAttitude) -> Option<String> {
    let n = unit.wheels.len();
    let free = |index: usize| unit.wheels.get(index).is_none_or(|w| w.load <= 0.0);
    let wheels = match (free(0), free(n.saturating_sub(1))) {
        (false, false) => return None,
        (true, false) => "wheel 1 carries".to_string(),
        (false, true) => format!("wheel {n} carries"),
        (true, true) => format!("wheels 1 and {n} carry"),
    };
    Some(format!(
        "{wheels} no load (hangs free), so log10(q_1 / q_{n}) is unbounded"
    ))
}

/// Why a unit has no minimum pressure.
pub const NO_CONTACT: &str = "no wheel on the ground: the track bears on nothing";

/// A two-unit vehicle's one joint and its units' pitches, at the top level (scripts read
/// them); longer chains have them per joint and unit only.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DriveTwoUnitAttitude {
    /// Front stroke change, mm.
    pub front_stroke_change_mm: f64,
    /// Rear stroke change, mm.
    pub rear_stroke_change_mm: f64,
    /// Eta a1, degrees.
    pub eta_a1_deg: f64,
    /// Eta a2, degrees.
    pub eta_a2_deg: f64,
    /// Eta1, degrees.
    pub eta1_deg: f64,
    /// Eta2, degrees.
    pub eta2_deg: f64,
    /// Link angle, degrees.
    pub link_angle_deg: f64,
}

/// A two-unit vehicle's two tracks and one joint's loads, at the top level.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DriveTwoUnitTracks {
    /// Traction, N.
    pub traction_n: PerTrack,
    /// External resistance, N.
    pub external_resistance_n: PerTrack,
    /// Track load, N.
    pub track_load_n: PerTrack,
    /// Coupling force x, N.
    pub coupling_force_x_n: f64,
    /// Coupling force z, N.
    pub coupling_force_z_n: f64,
    /// Pitch moment front, N·m.
    pub pitch_moment_front_n_m: f64,
    /// Pitch moment rear, N·m.
    pub pitch_moment_rear_n_m: f64,
    /// Load nonuniformity.
    pub load_nonuniformity: Nonuniformity,
    /// Sprocket torque, N·m.
    pub sprocket_torque_n_m: PerTrack,
    /// Min pressure, kPa.
    pub min_pressure_kpa: MinPressure,
    /// Wheel loads front, N.
    pub wheel_loads_front_n: Vec<f64>,
    /// Wheel loads rear, N.
    pub wheel_loads_rear_n: Vec<f64>,
}

/// One unit under way: the chain keys and its track (one side).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DriveUnitRecord {
    /// Chain.
    #[serde(flatten)]
    pub chain: UnitRecord,
    /// Traction, N.
    pub traction_n: f64,
    /// External resistance, N.
    pub external_resistance_n: f64,
    /// Track load, N.
    pub track_load_n: f64,
    /// Left out when an end wheel carries nothing (`not_computed` says why).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_nonuniformity_log10: Option<f64>,
    /// Sprocket torque, N·m.
    pub sprocket_torque_n_m: f64,
    /// Left out for a unit with no wheel on the ground (`not_computed` says why).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_pressure_kpa: Option<f64>,
    /// For each key left out, the key and why, e.g. "load_nonuniformity_log10: wheel 6
    /// carries no load (hangs free): …".
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_computed: Vec<String>,
}

/// One joint under way: the chain keys (force_x_n is the longitudinal force) and its
/// mechanism angles.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DriveJointRecord {
    /// Chain.
    #[serde(flatten)]
    pub chain: JointRecord,
    /// Eta a1, degrees.
    pub eta_a1_deg: f64,
    /// Eta a2, degrees.
    pub eta_a2_deg: f64,
}

/// `atv drive --format json`: one driving state.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DriveRecord {
    /// Mode.
    pub mode: &'static str,
    /// Pressure.
    pub pressure: &'static str,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Accel, m/s².
    pub accel_m_s2: f64,
    /// Two unit attitude.
    #[serde(flatten)]
    pub two_unit_attitude: Option<DriveTwoUnitAttitude>,
    /// Stroke changes, mm.
    pub stroke_changes_mm: Vec<f64>,
    /// Slip.
    pub slip: f64,
    /// Slip, percent.
    pub slip_percent: f64,
    /// Sprocket speed, rad/s.
    pub sprocket_speed_rad_s: f64,
    /// Sprocket accel, rad/s².
    pub sprocket_accel_rad_s2: f64,
    /// Two unit tracks.
    #[serde(flatten)]
    pub two_unit_tracks: Option<DriveTwoUnitTracks>,
    /// Units.
    pub units: Vec<DriveUnitRecord>,
    /// Joints.
    pub joints: Vec<DriveJointRecord>,
    /// Link balance, N·m.
    pub link_balance_n_m: f64,
    /// Ground balance, N.
    pub ground_balance_n: f64,
    /// Every track's external resistance, both sides (the CSV's total column).
    #[serde(skip)]
    pub total_external_resistance_n: f64,
}

/// `atv drive --accel-from … --format json`: an acceleration sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct DriveSweepRecord {
    /// Mode.
    pub mode: &'static str,
    /// Pressure.
    pub pressure: &'static str,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Joint 1's, for a two-unit vehicle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coupling_force_x_sign_changes_m_s2: Option<Vec<f64>>,
    /// Per joint, front to back.
    pub joint_force_x_sign_changes_m_s2: Vec<Vec<f64>>,
    /// Rows.
    pub rows: Vec<DriveRecord>,
}

/// The name of a pressure law in output.
pub fn pressure_name(model: PressureModel) -> &'static str {
    model.name()
}

/// The track's lowest pressure, kPa; `None` with no wheel on the ground.
fn min_pressure_kpa(track: &TrackDrive) -> Option<f64> {
    track.pressure.map(|p| p.minimum().1 * KPA)
}

fn joint_report(joint: &JointAttitude) -> DriveJointRecord {
    DriveJointRecord {
        chain: JointRecord::new(joint),
        eta_a1_deg: joint.mechanism.front.mechanism_angle.to_degrees(),
        eta_a2_deg: joint.mechanism.rear.mechanism_angle.to_degrees(),
    }
}

impl DriveRecord {
    /// The record of a driving state of `vehicle`.
    pub fn new(vehicle: &Vehicle, state: &DriveState) -> Self {
        let two_units = vehicle.unit_count() == 2;
        let two_unit_attitude = two_units.then(|| {
            let joint = &state.joints[0];
            DriveTwoUnitAttitude {
                front_stroke_change_mm: joint.mechanism.front.stroke_change * MM,
                rear_stroke_change_mm: joint.mechanism.rear.stroke_change * MM,
                eta_a1_deg: joint.mechanism.front.mechanism_angle.to_degrees(),
                eta_a2_deg: joint.mechanism.rear.mechanism_angle.to_degrees(),
                eta1_deg: state.units[0].pitch.to_degrees(),
                eta2_deg: state.units[1].pitch.to_degrees(),
                link_angle_deg: joint.link_angle.to_degrees(),
            }
        });
        let two_unit_tracks = two_units.then(|| {
            let (front, rear) = (&state.tracks[0], &state.tracks[1]);
            let track = |f: &dyn Fn(&TrackDrive) -> f64| PerTrack {
                front: f(front),
                rear: f(rear),
            };
            let loads = &state.joints[0].loads;
            DriveTwoUnitTracks {
                traction_n: track(&|t| t.traction),
                external_resistance_n: track(&|t| t.external_resistance),
                track_load_n: track(&|t| t.wheel_force),
                coupling_force_x_n: loads.force_x,
                coupling_force_z_n: loads.force_z,
                pitch_moment_front_n_m: loads.pitch_moment_front,
                pitch_moment_rear_n_m: loads.pitch_moment_rear,
                load_nonuniformity: Nonuniformity {
                    front_log10: front.load_nonuniformity,
                    rear_log10: rear.load_nonuniformity,
                    front_undefined: nonuniformity_undefined(&state.units[0]),
                    rear_undefined: nonuniformity_undefined(&state.units[1]),
                },
                sprocket_torque_n_m: track(&|t| t.sprocket_torque),
                min_pressure_kpa: MinPressure {
                    front: min_pressure_kpa(front),
                    rear: min_pressure_kpa(rear),
                    front_undefined: front.pressure.is_none().then_some(NO_CONTACT),
                    rear_undefined: rear.pressure.is_none().then_some(NO_CONTACT),
                },
                wheel_loads_front_n: state.units[0].wheels.iter().map(|w| w.load).collect(),
                wheel_loads_rear_n: state.units[1].wheels.iter().map(|w| w.load).collect(),
            }
        });
        DriveRecord {
            mode: state.mode.name(),
            pressure: pressure_name(state.condition.pressure),
            speed_m_s: state.condition.speed,
            accel_m_s2: state.condition.acceleration,
            two_unit_attitude,
            stroke_changes_mm: state.stroke_changes().iter().map(|c| c * MM).collect(),
            slip: state.slip,
            slip_percent: 100.0 * state.slip,
            sprocket_speed_rad_s: state.sprocket_speed,
            sprocket_accel_rad_s2: state.sprocket_acceleration,
            two_unit_tracks,
            units: state
                .units
                .iter()
                .zip(&state.tracks)
                .enumerate()
                .map(|(index, (unit, track))| DriveUnitRecord {
                    chain: UnitRecord::new(vehicle, index, unit),
                    traction_n: track.traction,
                    external_resistance_n: track.external_resistance,
                    track_load_n: track.wheel_force,
                    load_nonuniformity_log10: track.load_nonuniformity,
                    sprocket_torque_n_m: track.sprocket_torque,
                    min_pressure_kpa: min_pressure_kpa(track),
                    not_computed: nonuniformity_undefined(unit)
                        .map(|why| format!("load_nonuniformity_log10: {why}"))
                        .into_iter()
                        .chain(
                            track
                                .pressure
                                .is_none()
                                .then(|| format!("min_pressure_kpa: {NO_CONTACT}")),
                        )
                        .collect(),
                })
                .collect(),
            joints: state.joints.iter().map(joint_report).collect(),
            link_balance_n_m: state.link_balance(vehicle),
            ground_balance_n: state.ground_balance,
            total_external_resistance_n: state.total_external_resistance(),
        }
    }
}

impl DriveSweepRecord {
    /// The record of an acceleration sweep of `vehicle` in `mode` at `speed` (m/s):
    /// `sign_changes` holds, per joint, the accelerations (m/s²) at which its F_Ax changes
    /// sign; `rows` the states in order.
    pub fn new(
        vehicle: &Vehicle,
        mode: &DriveMode,
        pressure: PressureModel,
        speed: f64,
        sign_changes: Vec<Vec<f64>>,
        rows: Vec<DriveRecord>,
    ) -> Self {
        DriveSweepRecord {
            mode: mode.name(),
            pressure: pressure_name(pressure),
            speed_m_s: speed,
            coupling_force_x_sign_changes_m_s2: (vehicle.unit_count() == 2)
                .then(|| sign_changes.first().cloned().unwrap_or_default()),
            joint_force_x_sign_changes_m_s2: sign_changes,
            rows,
        }
    }
}
