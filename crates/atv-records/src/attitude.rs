//! `atv attitude --format json`: an attitude with every unit, wheel and joint, the
//! heights that decide what it could climb, and the solver's residuals.

use atv_dynamics::{
    Contact, JointAttitude, SolveMethod, StaticAttitude, TerrainAttitude, UnitAttitude, WheelState,
};
use atv_vehicle::Vehicle;
use serde::Serialize;

use crate::chain::{JointRecord, UnitRecord, state_name};
use crate::{MM, echo_mm};

/// A unit of an attitude: the chain keys plus per-wheel lists and heights.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct AttitudeUnitRecord {
    /// Name, mass, pitch, centre of mass, wheels.
    #[serde(flatten)]
    pub chain: UnitRecord,
    /// Every wheel's load per track side, N, front to back.
    pub wheel_loads_n: Vec<f64>,
    /// Every wheel's arm angle, degrees.
    pub arm_angles_deg: Vec<f64>,
    /// Every wheel's state: `free`, `spring` or `stop`.
    pub wheel_states: Vec<&'static str>,
    /// Every wheel's bump-stop reaction, N (0 off the stop).
    pub stop_reactions_n: Vec<f64>,
    /// Wheels carrying no load.
    pub unloaded_wheels: usize,
    /// Wheels on their bump stops, 1-based.
    pub wheels_on_bump_stop: Vec<usize>,
    /// Track contact length, mm.
    pub contact_length_mm: f64,
    /// Load on the track side, N.
    pub track_load_n: f64,
    /// Sprocket centre height, mm.
    pub sprocket_height_mm: f64,
    /// Idler centre height, mm.
    pub idler_height_mm: f64,
    /// Height of the unit's lowest hitch, mm.
    pub hitch_height_mm: f64,
    /// Height of its centre of mass, mm.
    pub centre_of_mass_height_mm: f64,
}

impl AttitudeUnitRecord {
    /// Unit `index` of `vehicle` in an attitude.
    pub fn new(vehicle: &Vehicle, index: usize, unit: &UnitAttitude) -> Self {
        AttitudeUnitRecord {
            chain: UnitRecord::new(vehicle, index, unit),
            wheel_loads_n: unit.wheels.iter().map(|w| w.load).collect(),
            arm_angles_deg: unit
                .wheels
                .iter()
                .map(|w| w.arm_angle.to_degrees())
                .collect(),
            wheel_states: unit.wheels.iter().map(|w| state_name(w.state)).collect(),
            stop_reactions_n: unit
                .wheels
                .iter()
                .map(|w| match w.state {
                    WheelState::OnStop { stop_reaction } => stop_reaction,
                    _ => 0.0,
                })
                .collect(),
            unloaded_wheels: unit.unloaded_wheels,
            wheels_on_bump_stop: unit.wheels_on_stop.iter().map(|w| w + 1).collect(),
            contact_length_mm: unit.contact_length * MM,
            track_load_n: unit.track_load,
            sprocket_height_mm: unit.sprocket_height() * MM,
            idler_height_mm: unit.idler_height() * MM,
            hitch_height_mm: unit.hitch_height() * MM,
            centre_of_mass_height_mm: unit.centre_of_mass.y * MM,
        }
    }
}

/// A joint of an attitude: the chain keys plus mechanism angles and capacities.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct AttitudeJointRecord {
    /// Strokes, angles, forces and moments.
    #[serde(flatten)]
    pub chain: JointRecord,
    /// Front mechanism angle η_A1, degrees.
    pub eta_a1_deg: f64,
    /// Rear mechanism angle η_A2, degrees.
    pub eta_a2_deg: f64,
    /// Front cylinder's moment capacity, N·m.
    pub capacity_front_n_m: f64,
    /// Rear cylinder's moment capacity, N·m.
    pub capacity_rear_n_m: f64,
    /// |M_A1| / capacity (1 = at capacity).
    pub capacity_ratio_front: f64,
    /// |M_A2| / capacity.
    pub capacity_ratio_rear: f64,
    /// Height of the joint's lower hitch, mm.
    pub lowest_hitch_height_mm: f64,
    /// Moment balance of the link, N·m (0 at equilibrium).
    pub link_balance_n_m: f64,
}

impl AttitudeJointRecord {
    /// Joint `index` of `vehicle` in an attitude.
    pub fn new(vehicle: &Vehicle, index: usize, joint: &JointAttitude) -> Self {
        let (front, rear) = joint.capacities();
        let (ratio_front, ratio_rear) = joint.capacity_ratios();
        AttitudeJointRecord {
            chain: JointRecord::new(joint),
            eta_a1_deg: joint.mechanism.front.mechanism_angle.to_degrees(),
            eta_a2_deg: joint.mechanism.rear.mechanism_angle.to_degrees(),
            capacity_front_n_m: front,
            capacity_rear_n_m: rear,
            capacity_ratio_front: ratio_front,
            capacity_ratio_rear: ratio_rear,
            lowest_hitch_height_mm: joint.lowest_hitch_height() * MM,
            link_balance_n_m: joint.link_balance(vehicle.joints()[index].link_length),
        }
    }
}

/// The keys of a two-unit vehicle's one joint and two units, kept at the top level
/// (scripts read them); longer chains have them per joint and unit only.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TwoUnitKeys {
    /// Front cylinder's stroke change, mm, as asked.
    pub front_stroke_change_mm: f64,
    /// Rear cylinder's stroke change, mm, as asked.
    pub rear_stroke_change_mm: f64,
    /// Front cylinder's stroke, mm.
    pub front_stroke_mm: f64,
    /// Rear cylinder's stroke, mm.
    pub rear_stroke_mm: f64,
    /// η_A1, degrees.
    pub eta_a1_deg: f64,
    /// η_A2, degrees.
    pub eta_a2_deg: f64,
    /// Front unit's pitch η1, degrees.
    pub eta1_deg: f64,
    /// Rear unit's pitch η2, degrees.
    pub eta2_deg: f64,
    /// Link angle, degrees.
    pub link_angle_deg: f64,
    /// η1 − η2, degrees.
    pub relative_pitch_deg: f64,
    /// F_Az, N.
    pub coupling_force_z_n: f64,
    /// M_A1, N·m.
    pub pitch_moment_front_n_m: f64,
    /// M_A2, N·m.
    pub pitch_moment_rear_n_m: f64,
    /// Front capacity, N·m.
    pub capacity_front_n_m: f64,
    /// Rear capacity, N·m.
    pub capacity_rear_n_m: f64,
    /// |M_A1| / capacity.
    pub capacity_ratio_front: f64,
    /// |M_A2| / capacity.
    pub capacity_ratio_rear: f64,
}

/// One contact on a terrain, per track side.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ContactRecord {
    /// The part, e.g. `units[0].wheels[5]`.
    pub part: String,
    /// Contact point [x, z], mm, vehicle frame.
    pub point_mm: [f64; 2],
    /// Unit normal out of the ground [x, z].
    pub normal: [f64; 2],
    /// Normal force, N.
    pub normal_force_n: f64,
    /// Force along the ground, forward positive, N.
    pub tangential_force_n: f64,
}

impl ContactRecord {
    /// The record of one contact.
    pub fn new(contact: &Contact) -> Self {
        ContactRecord {
            part: contact.part.to_string(),
            point_mm: [contact.point.x * MM, contact.point.y * MM],
            normal: [contact.normal.0, contact.normal.1],
            normal_force_n: contact.normal_force,
            tangential_force_n: contact.tangential_force,
        }
    }
}

/// What a terrain adds to the attitude.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TerrainKeys {
    /// The terrain's name.
    pub terrain: String,
    /// Terrain x of the first track's leading edge, mm, as asked.
    pub position_mm: f64,
    /// Terrain x of the vehicle frame's origin, mm.
    pub origin_x_mm: f64,
    /// Smallest clearance to the terrain, mm.
    pub min_clearance_mm: f64,
    /// The part at the smallest clearance.
    pub min_clearance_part: String,
    /// Every contact, front to back.
    pub contacts: Vec<ContactRecord>,
}

/// `atv attitude --format json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct AttitudeRecord {
    /// A two-unit vehicle's joint at the top level.
    #[serde(flatten)]
    pub two_unit: Option<TwoUnitKeys>,
    /// The terrain keys, on a terrain.
    #[serde(flatten)]
    pub on_terrain: Option<TerrainKeys>,
    /// Every cylinder's stroke change, mm, chain order (joint 1 front, joint 1 rear, …).
    pub stroke_changes_mm: Vec<f64>,
    /// Lowest hitch height h_Amin, mm.
    pub lowest_hitch_height_mm: f64,
    /// The highest wall every crossing phase could clear in this attitude, mm.
    pub wall_height_mm: f64,
    /// Every unit, front to back.
    pub units: Vec<AttitudeUnitRecord>,
    /// Every joint, front to back.
    pub joints: Vec<AttitudeJointRecord>,
    /// Force residual, N.
    pub residual_force_n: f64,
    /// Moment residual, N·m.
    pub residual_moment_n_m: f64,
    /// Contact residual, mm.
    pub residual_contact_mm: f64,
    /// Largest link moment imbalance, N·m.
    pub link_balance_n_m: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// `newton`, `stop-set-search` or `bracketed`.
    pub method: &'static str,
}

/// The name of a solve method in output.
pub fn method_name(method: SolveMethod) -> &'static str {
    method.name()
}

impl AttitudeRecord {
    /// The record of an attitude of `vehicle` on level ground.
    pub fn new(vehicle: &Vehicle, a: &StaticAttitude) -> Self {
        let stroke_changes_mm: Vec<f64> = a
            .joints
            .iter()
            .flat_map(|j| {
                [
                    j.mechanism.front.stroke_change,
                    j.mechanism.rear.stroke_change,
                ]
            })
            .map(echo_mm)
            .collect();
        let two_unit = (vehicle.unit_count() == 2).then(|| {
            let joint = &a.joints[0];
            let (front, rear) = joint.capacities();
            let (ratio_front, ratio_rear) = joint.capacity_ratios();
            TwoUnitKeys {
                front_stroke_change_mm: stroke_changes_mm[0],
                rear_stroke_change_mm: stroke_changes_mm[1],
                front_stroke_mm: joint.mechanism.front.stroke * MM,
                rear_stroke_mm: joint.mechanism.rear.stroke * MM,
                eta_a1_deg: joint.mechanism.front.mechanism_angle.to_degrees(),
                eta_a2_deg: joint.mechanism.rear.mechanism_angle.to_degrees(),
                eta1_deg: a.units[0].pitch.to_degrees(),
                eta2_deg: a.units[1].pitch.to_degrees(),
                link_angle_deg: joint.link_angle.to_degrees(),
                relative_pitch_deg: (a.units[0].pitch - a.units[1].pitch).to_degrees(),
                coupling_force_z_n: joint.loads.force_z,
                pitch_moment_front_n_m: joint.loads.pitch_moment_front,
                pitch_moment_rear_n_m: joint.loads.pitch_moment_rear,
                capacity_front_n_m: front,
                capacity_rear_n_m: rear,
                capacity_ratio_front: ratio_front,
                capacity_ratio_rear: ratio_rear,
            }
        });
        AttitudeRecord {
            two_unit,
            on_terrain: None,
            stroke_changes_mm,
            lowest_hitch_height_mm: a.lowest_hitch_height() * MM,
            wall_height_mm: a.wall_height() * MM,
            units: a
                .units
                .iter()
                .enumerate()
                .map(|(index, unit)| AttitudeUnitRecord::new(vehicle, index, unit))
                .collect(),
            joints: a
                .joints
                .iter()
                .enumerate()
                .map(|(index, joint)| AttitudeJointRecord::new(vehicle, index, joint))
                .collect(),
            residual_force_n: a.residuals.force,
            residual_moment_n_m: a.residuals.moment,
            residual_contact_mm: a.residuals.contact * MM,
            link_balance_n_m: a.link_balance(vehicle),
            iterations: a.iterations,
            method: method_name(a.method),
        }
    }

    /// The record of an attitude on terrain `terrain` (its name) with the first track's
    /// leading edge at terrain x = `position` (m): the level-ground keys plus the
    /// terrain's.
    pub fn on_terrain(
        vehicle: &Vehicle,
        terrain: &str,
        position: f64,
        on: &TerrainAttitude,
    ) -> Self {
        let mut out = AttitudeRecord::new(vehicle, &on.attitude);
        out.on_terrain = Some(TerrainKeys {
            terrain: terrain.to_string(),
            position_mm: echo_mm(position),
            origin_x_mm: on.origin_x * MM,
            min_clearance_mm: on.clearance.distance * MM,
            min_clearance_part: on.clearance.part.clone(),
            contacts: on.contacts.iter().map(ContactRecord::new).collect(),
        });
        out
    }
}
