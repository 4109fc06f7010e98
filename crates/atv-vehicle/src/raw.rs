//! The vehicle file exactly as written: file units in every field name, nothing checked
//! beyond JSON types. [`crate::Vehicle`] is made from it by validation.

use serde::{Deserialize, Serialize};

/// A vehicle file: a chain of tracked units joined by pitch joints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawVehicle {
    /// Free-text name, shown in reports.
    pub name: String,
    /// Gravitational acceleration, m/s².
    pub gravity_m_s2: f64,
    /// The units front to back, at least two.
    pub units: Vec<RawUnit>,
    /// The joints between neighbouring units: joint k joins `units[k]` to `units[k + 1]`.
    pub joints: Vec<RawJoint>,
    /// Track and road-wheel data shared by every unit.
    pub track: RawTrack,
    /// Ground (soil) parameters.
    pub ground: RawGround,
}

/// One tracked unit: its body, its road-wheel chain and its hitch points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawUnit {
    /// Free-text name ("front", "rear").
    pub name: String,
    /// Mass of the unit, kg.
    pub mass_kg: f64,
    /// Pitch moment of inertia about the centre of mass, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// Road wheels on each of the two track sides.
    pub road_wheels_per_side: u32,
    /// Distance between the first and last suspension-arm pivots, mm (the paper's l_p).
    pub pivot_span_mm: f64,
    /// Centre of mass, behind the first pivot (l_o, β_o).
    pub centre_of_mass: RawOffset,
    /// Drive-sprocket centre, ahead of the first pivot (l_s, β_s).
    pub sprocket: RawOffset,
    /// Idler centre, behind the last pivot (l_I, β_I).
    pub idler: RawOffset,
    /// Hitch to the unit ahead, measured forward from the first pivot (l_A2, β_A2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_hitch: Option<RawOffset>,
    /// Hitch to the unit behind, measured backward from the last pivot (l_A1, β_A1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_hitch: Option<RawOffset>,
    /// Torsion-bar trailing-arm suspension, the same on every wheel of the unit.
    pub suspension: RawSuspension,
    /// Largest |sprocket angular acceleration| the unit's drive gives, rad/s² (optional;
    /// `null` or absent: not checked). Every sprocket turns at one ω, so the chain is held
    /// to the smallest of these.
    #[serde(default)]
    pub max_sprocket_accel_rad_s2: Option<f64>,
    /// Fastest sprocket speed of the unit's drive, rad/s (optional).
    #[serde(default)]
    pub max_sprocket_speed_rad_s: Option<f64>,
    /// Largest |torque| on each of the unit's two sprockets, N·m (optional).
    #[serde(default)]
    pub max_sprocket_torque_n_m: Option<f64>,
    /// Largest |power| of the unit's drive, both sprockets together, W (optional).
    #[serde(default)]
    pub max_motor_power_w: Option<f64>,
}

/// A point on the unit body given by distance and angle from a pivot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOffset {
    /// Distance from the reference pivot, mm.
    pub distance_mm: f64,
    /// Angle above the unit's pivot line, degrees.
    pub angle_deg: f64,
}

/// Torsion-bar suspension of one unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSuspension {
    /// Trailing-arm length, pivot to wheel centre, mm (r_b).
    pub arm_length_mm: f64,
    /// Torsion-bar stiffness, N·m/rad (k_t).
    pub torsion_stiffness_n_m_per_rad: f64,
    /// Arm angle below the pivot line when the unit stands level, degrees (θ_s).
    pub static_arm_angle_deg: f64,
    /// Arm angle at the bump stop, degrees (θ_x).
    pub bump_stop_angle_deg: f64,
}

/// A pitch joint: a rigid link between two hitches, each unit pitched about its hitch by
/// its own hydraulic cylinder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    /// Distance between the two hitch points, mm (l_A).
    pub link_length_mm: f64,
    /// Cylinder that pitches the unit ahead of the joint (c1, c2, φ_A1, s1).
    pub front_cylinder: RawCylinder,
    /// Cylinder that pitches the unit behind the joint (c3, c4, φ_A3, s2).
    pub rear_cylinder: RawCylinder,
    /// Cylinder bore, mm (d_c1).
    pub bore_mm: f64,
    /// Piston-rod diameter, mm (d_c2).
    pub rod_mm: f64,
    /// Maximum working pressure, MPa (p_c).
    pub max_pressure_mpa: f64,
    /// Mechanical efficiency of the cylinders, 0–1 (e_c).
    pub efficiency: f64,
}

/// One pitch cylinder: a triangle of two fixed sides and the cylinder's stroke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCylinder {
    /// First fixed side, hitch to one cylinder eye, mm.
    pub a_mm: f64,
    /// Second fixed side, hitch to the other cylinder eye, mm.
    pub b_mm: f64,
    /// Mounting angle φ: the mechanism angle is φ minus the triangle angle at the hitch,
    /// degrees.
    pub phi_deg: f64,
    /// Eye-to-eye length fully retracted, mm.
    pub stroke_min_mm: f64,
    /// Eye-to-eye length fully extended, mm.
    pub stroke_max_mm: f64,
    /// Largest stroke speed in either direction, mm/s (optional; `null` or absent: not
    /// checked unless `pump_flow_l_min` is given).
    #[serde(default)]
    pub max_speed_mm_s: Option<f64>,
    /// Flow of the pump feeding the cylinder, L/min (optional): it extends at most at
    /// flow / piston area and retracts at most at flow / annulus area (the joint's bore
    /// and rod), each also held to `max_speed_mm_s` when both are given.
    #[serde(default)]
    pub pump_flow_l_min: Option<f64>,
}

/// Track, wheel and resistance data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrack {
    /// Track width, mm (b).
    pub width_mm: f64,
    /// Track thickness, mm (h_t).
    pub thickness_mm: f64,
    /// Road-wheel radius, mm (r).
    pub road_wheel_radius_mm: f64,
    /// Drive-sprocket pitch radius, mm (r_d).
    pub sprocket_radius_mm: f64,
    /// Sprocket moment of inertia, kg·m².
    pub sprocket_inertia_kg_m2: f64,
    /// Road-wheel moment of inertia, kg·m².
    pub road_wheel_inertia_kg_m2: f64,
    /// Internal rolling-resistance coefficient, dimensionless (f_0).
    pub internal_resistance_f0: f64,
    /// Speed-dependent internal resistance coefficient, s/m (f_s).
    pub internal_resistance_fs_s_per_m: f64,
    /// External (ground) rolling-resistance coefficient, dimensionless (f_r).
    pub external_resistance_fr: f64,
}

/// Ground parameters of the Janosi–Wong shear model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGround {
    /// Track–ground friction coefficient, dimensionless (μ).
    pub friction_coefficient: f64,
    /// Shear deformation modulus, m (K).
    pub shear_displacement_m: f64,
    /// Coulomb friction coefficient of the track on a rigid obstacle's corners and
    /// vertical faces, dimensionless (absent: [`DEFAULT_EDGE_FRICTION`], rubber on
    /// concrete).
    #[serde(default = "default_edge_friction")]
    pub edge_friction_coefficient: f64,
}

/// The Coulomb coefficient on obstacle edges when a vehicle file gives none: rubber track
/// pads on dry concrete are commonly taken at 0.8.
pub const DEFAULT_EDGE_FRICTION: f64 = 0.8;

fn default_edge_friction() -> f64 {
    DEFAULT_EDGE_FRICTION
}
