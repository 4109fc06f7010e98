//! `atv mechanism --format json`: what a joint's pitch mechanism can reach and hold, and
//! its stroke-change curve (the paper's Figures 11-12).

use atv_kinematics::mechanism::{CapacityExtreme, cylinder_force, mechanism_range};
use atv_kinematics::{MechanismState, PitchDirection};
use atv_vehicle::Joint;
use serde::Serialize;

use crate::{MM, echo_mm};

/// One point of the curve: both cylinders at the same stroke change.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct MechanismCurveRecord {
    /// Stroke change of both cylinders, mm.
    pub stroke_change_mm: f64,
    /// Front cylinder's stroke, mm.
    pub front_stroke_mm: f64,
    /// Rear cylinder's stroke, mm.
    pub rear_stroke_mm: f64,
    /// Front mechanism angle η_A1, degrees.
    pub eta_a1_deg: f64,
    /// Rear mechanism angle η_A2, degrees.
    pub eta_a2_deg: f64,
    /// η_A1 + η_A2, degrees.
    pub relative_pitch_deg: f64,
    /// Front cylinder's lever arm, mm.
    pub lever_arm_front_mm: f64,
    /// Rear cylinder's lever arm, mm.
    pub lever_arm_rear_mm: f64,
    /// Front capacity in the direction the stroke drives, nose-up positive, N·m.
    pub capacity_front_n_m: f64,
    /// Rear capacity, N·m.
    pub capacity_rear_n_m: f64,
}

impl MechanismCurveRecord {
    /// The record of a mechanism state with both cylinders at `stroke_change` (m).
    pub fn new(stroke_change: f64, state: &MechanismState) -> Self {
        MechanismCurveRecord {
            stroke_change_mm: echo_mm(stroke_change),
            front_stroke_mm: state.front.stroke * MM,
            rear_stroke_mm: state.rear.stroke * MM,
            eta_a1_deg: state.front.mechanism_angle.to_degrees(),
            eta_a2_deg: state.rear.mechanism_angle.to_degrees(),
            relative_pitch_deg: state.relative_pitch().to_degrees(),
            lever_arm_front_mm: state.front.lever_arm * MM,
            lever_arm_rear_mm: state.rear.lever_arm * MM,
            capacity_front_n_m: state.front.driven_capacity(),
            capacity_rear_n_m: state.rear.driven_capacity(),
        }
    }

    /// The values in column order (as the CSV header names them).
    pub fn values(&self) -> [f64; 10] {
        [
            self.stroke_change_mm,
            self.front_stroke_mm,
            self.rear_stroke_mm,
            self.eta_a1_deg,
            self.eta_a2_deg,
            self.relative_pitch_deg,
            self.lever_arm_front_mm,
            self.lever_arm_rear_mm,
            self.capacity_front_n_m,
            self.capacity_rear_n_m,
        ]
    }
}

/// The curve's column names, in the order of [`MechanismCurveRecord::values`].
pub const CURVE_COLUMNS: [&str; 10] = [
    "stroke_change_mm",
    "front_stroke_mm",
    "rear_stroke_mm",
    "eta_a1_deg",
    "eta_a2_deg",
    "relative_pitch_deg",
    "lever_arm_front_mm",
    "lever_arm_rear_mm",
    "capacity_front_n_m",
    "capacity_rear_n_m",
];

/// `atv mechanism --format json`: magnitudes, the direction in the name.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct MechanismRecord {
    /// 1-based joint number.
    pub joint: usize,
    /// Relative pitch at full retraction (pitch-up), degrees.
    pub relative_pitch_full_retraction_deg: f64,
    /// Relative pitch at full extension (pitch-down), degrees.
    pub relative_pitch_full_extension_deg: f64,
    /// Smallest pitch-up capacity, N·m.
    pub pitch_up_capacity_min_n_m: f64,
    /// The cylinder where it occurs.
    pub pitch_up_capacity_min_cylinder: String,
    /// The stroke change where it occurs, mm.
    pub pitch_up_capacity_min_stroke_change_mm: f64,
    /// Largest pitch-up capacity, N·m.
    pub pitch_up_capacity_max_n_m: f64,
    /// The cylinder where it occurs.
    pub pitch_up_capacity_max_cylinder: String,
    /// The stroke change where it occurs, mm.
    pub pitch_up_capacity_max_stroke_change_mm: f64,
    /// Smallest pitch-down capacity, N·m.
    pub pitch_down_capacity_min_n_m: f64,
    /// The cylinder where it occurs.
    pub pitch_down_capacity_min_cylinder: String,
    /// The stroke change where it occurs, mm.
    pub pitch_down_capacity_min_stroke_change_mm: f64,
    /// Largest pitch-down capacity, N·m.
    pub pitch_down_capacity_max_n_m: f64,
    /// The cylinder where it occurs.
    pub pitch_down_capacity_max_cylinder: String,
    /// The stroke change where it occurs, mm.
    pub pitch_down_capacity_max_stroke_change_mm: f64,
    /// Cylinder force retracting (rod-side annulus), N.
    pub pitch_up_cylinder_force_n: f64,
    /// Cylinder force extending (full bore), N.
    pub pitch_down_cylinder_force_n: f64,
    /// Front cylinder's shortest stroke, mm.
    pub front_stroke_min_mm: f64,
    /// Its longest, mm.
    pub front_stroke_max_mm: f64,
    /// Rear cylinder's shortest stroke, mm.
    pub rear_stroke_min_mm: f64,
    /// Its longest, mm.
    pub rear_stroke_max_mm: f64,
    /// The stroke-change curve, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve: Option<Vec<MechanismCurveRecord>>,
}

impl MechanismRecord {
    /// The record of joint `number` (1-based), without its curve.
    pub fn new(number: usize, joint: &Joint) -> Self {
        let range = mechanism_range(joint);
        let parts = |extreme: CapacityExtreme| {
            (
                extreme.moment,
                extreme.cylinder.to_string(),
                extreme.stroke_change * MM,
            )
        };
        let (up_min, up_min_cyl, up_min_at) = parts(range.pitch_up.min);
        let (up_max, up_max_cyl, up_max_at) = parts(range.pitch_up.max);
        let (down_min, down_min_cyl, down_min_at) = parts(range.pitch_down.min);
        let (down_max, down_max_cyl, down_max_at) = parts(range.pitch_down.max);
        MechanismRecord {
            joint: number,
            relative_pitch_full_retraction_deg: range.relative_pitch_full_retraction.to_degrees(),
            relative_pitch_full_extension_deg: range.relative_pitch_full_extension.to_degrees(),
            pitch_up_capacity_min_n_m: up_min,
            pitch_up_capacity_min_cylinder: up_min_cyl,
            pitch_up_capacity_min_stroke_change_mm: up_min_at,
            pitch_up_capacity_max_n_m: up_max,
            pitch_up_capacity_max_cylinder: up_max_cyl,
            pitch_up_capacity_max_stroke_change_mm: up_max_at,
            pitch_down_capacity_min_n_m: down_min,
            pitch_down_capacity_min_cylinder: down_min_cyl,
            pitch_down_capacity_min_stroke_change_mm: down_min_at,
            pitch_down_capacity_max_n_m: down_max,
            pitch_down_capacity_max_cylinder: down_max_cyl,
            pitch_down_capacity_max_stroke_change_mm: down_max_at,
            pitch_up_cylinder_force_n: cylinder_force(joint, PitchDirection::Up),
            pitch_down_cylinder_force_n: cylinder_force(joint, PitchDirection::Down),
            front_stroke_min_mm: joint.front_cylinder.stroke_min * MM,
            front_stroke_max_mm: joint.front_cylinder.stroke_max * MM,
            rear_stroke_min_mm: joint.rear_cylinder.stroke_min * MM,
            rear_stroke_max_mm: joint.rear_cylinder.stroke_max * MM,
            curve: None,
        }
    }
}
