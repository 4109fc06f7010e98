//! The validated vehicle, in SI units (m, rad, kg, N, Pa, s).
//!
//! Every value here has passed [`crate::validate`]; code that takes a [`Vehicle`] need not
//! check again. Fields are public for reading; a [`Vehicle`] is only made by validation.

/// A point fixed on a unit body, given by distance and angle from a pivot on the unit's
/// pivot line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyOffset {
    /// Distance from the reference pivot, m.
    pub distance: f64,
    /// Angle above the pivot line, rad (measured from the forward axis for points ahead of
    /// the pivot, from the backward axis for points behind it).
    pub angle: f64,
}

/// Torsion-bar trailing-arm suspension, the same on every road wheel of a unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Suspension {
    /// Arm length, pivot to wheel centre, m (r_b).
    pub arm_length: f64,
    /// Torsion-bar stiffness, N·m/rad (k_t).
    pub torsion_stiffness: f64,
    /// Arm angle below the unit's pivot line when the unit stands level, rad (θ_s).
    pub static_arm_angle: f64,
    /// Arm angle relative to the pivot line at the bump stop, rad (θ_x).
    pub bump_stop_angle: f64,
    /// Unloaded (installation) arm angle relative to the pivot line, rad (θ_0). Derived at
    /// validation from the static angle, the unit's weight per wheel and the stiffness
    /// (docs/model.md, "Torsion-bar suspension"), so that a stiffness override keeps θ_s and moves θ_0.
    pub free_arm_angle: f64,
}

/// One tracked unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// Free-text name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Pitch moment of inertia about the centre of mass, kg·m².
    pub pitch_inertia: f64,
    /// Road wheels per track side (n ≥ 2).
    pub road_wheels: usize,
    /// First-to-last pivot distance, m (l_p).
    pub pivot_span: f64,
    /// Centre of mass, behind the first pivot.
    pub centre_of_mass: BodyOffset,
    /// Drive-sprocket centre, ahead of the first pivot.
    pub sprocket: BodyOffset,
    /// Idler centre, behind the last pivot.
    pub idler: BodyOffset,
    /// Suspension of every road wheel.
    pub suspension: Suspension,
    /// The unit's drive limits (each optional).
    pub drive_limits: DriveLimits,
}

/// What a unit's drive can give, each limit optional (`None`: not given, so not checked).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveLimits {
    /// Largest |sprocket angular acceleration|, rad/s².
    pub max_sprocket_acceleration: Option<f64>,
    /// Fastest sprocket speed, rad/s.
    pub max_sprocket_speed: Option<f64>,
    /// Largest |torque| on each of the unit's two sprockets, N·m.
    pub max_sprocket_torque: Option<f64>,
    /// Largest |power| of the drive, both sprockets together, W.
    pub max_motor_power: Option<f64>,
}

impl Unit {
    /// Distance between neighbouring pivots, m.
    pub fn pivot_pitch(&self) -> f64 {
        // Validation guarantees road_wheels >= 2, so the divisor is at least 1.
        self.pivot_span / (self.road_wheels - 1) as f64
    }
}

/// One pitch cylinder: the triangle hitch–eye–eye with the stroke as its third side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// First fixed side, m (c1 or c3).
    pub a: f64,
    /// Second fixed side, m (c2 or c4).
    pub b: f64,
    /// Mounting angle, rad (φ_A1 or φ_A3).
    pub phi: f64,
    /// Eye-to-eye length fully retracted, m.
    pub stroke_min: f64,
    /// Eye-to-eye length fully extended, m.
    pub stroke_max: f64,
    /// Largest stroke speed in either direction, m/s (`None`: not given).
    pub max_speed: Option<f64>,
    /// Flow of the pump feeding the cylinder, m³/s (`None`: not given); the speeds it
    /// gives through the piston and annulus areas are
    /// `atv_kinematics::mechanism::stroke_speed_limit`.
    pub pump_flow: Option<f64>,
}

impl Cylinder {
    /// The stroke that stroke changes are measured from: mid-range, m.
    pub fn neutral_stroke(&self) -> f64 {
        0.5 * (self.stroke_min + self.stroke_max)
    }
}

/// The pitch joint between a unit and the next one back: joint k joins `units[k]` (the
/// unit ahead of the joint) to `units[k + 1]` (the unit behind it). "Front" and "rear"
/// here name the joint's two sides, not units of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Hitch point o_A1 on the unit ahead, behind its last pivot (that unit's rear hitch).
    pub front_unit_hitch: BodyOffset,
    /// Hitch point o_A2 on the unit behind, ahead of its first pivot (its front hitch).
    pub rear_unit_hitch: BodyOffset,
    /// Distance o_A1–o_A2, m (l_A).
    pub link_length: f64,
    /// Cylinder pitching the unit ahead about o_A1.
    pub front_cylinder: Cylinder,
    /// Cylinder pitching the unit behind about o_A2.
    pub rear_cylinder: Cylinder,
    /// Cylinder bore, m (d_c1).
    pub bore: f64,
    /// Piston-rod diameter, m (d_c2).
    pub rod: f64,
    /// Maximum working pressure, Pa (p_c).
    pub max_pressure: f64,
    /// Mechanical efficiency, in (0, 1] (e_c).
    pub efficiency: f64,
}

/// Track, wheel and resistance data shared by every unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Track width, m (b).
    pub width: f64,
    /// Track thickness, m (h_t).
    pub thickness: f64,
    /// Road-wheel radius, m (r).
    pub road_wheel_radius: f64,
    /// Drive-sprocket pitch radius, m (r_d).
    pub sprocket_radius: f64,
    /// Sprocket moment of inertia, kg·m².
    pub sprocket_inertia: f64,
    /// Road-wheel moment of inertia, kg·m².
    pub road_wheel_inertia: f64,
    /// Internal rolling-resistance coefficient (f_0).
    pub internal_resistance_f0: f64,
    /// Speed-dependent internal resistance coefficient, s/m (f_s).
    pub internal_resistance_fs: f64,
    /// External rolling-resistance coefficient (f_r).
    pub external_resistance_fr: f64,
}

impl Track {
    /// Height of a grounded road-wheel centre above the ground, m (r + h_t).
    pub fn wheel_centre_height(&self) -> f64 {
        self.road_wheel_radius + self.thickness
    }
}

/// Janosi–Wong ground parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Friction coefficient (μ).
    pub friction_coefficient: f64,
    /// Shear deformation modulus, m (K).
    pub shear_displacement: f64,
    /// Coulomb friction coefficient of the track on a rigid obstacle's corners and
    /// vertical faces (a terrain profile's edges), dimensionless.
    pub edge_friction_coefficient: f64,
}

/// A validated articulated tracked vehicle: a chain of N ≥ 2 units, front to back, joined
/// by N − 1 pitch joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub(crate) name: String,
    pub(crate) gravity: f64,
    pub(crate) units: Vec<Unit>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) track: Track,
    pub(crate) ground: Ground,
    /// The file it was validated from, kept so that [`Vehicle::to_raw`] gives it back
    /// exactly (no round trip through SI units).
    pub(crate) raw: crate::RawVehicle,
}

impl Vehicle {
    /// The vehicle's name from its file.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Gravitational acceleration, m/s².
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
    /// The units, front to back (at least two).
    pub fn units(&self) -> &[Unit] {
        &self.units
    }
    /// The joints, front to back: joint k joins unit k to unit k + 1.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// Number of units, N.
    pub fn unit_count(&self) -> usize {
        self.units.len()
    }
    /// Number of pitch cylinders, 2(N − 1), in chain order (joint 0 front, joint 0 rear,
    /// joint 1 front, …).
    pub fn cylinder_count(&self) -> usize {
        2 * self.joints.len()
    }
    /// Track and wheel data.
    pub fn track(&self) -> &Track {
        &self.track
    }
    /// Ground parameters.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }
    /// The vehicle with another Coulomb coefficient on obstacle edges (a what-if, as
    /// `atv cross --edge-friction`); the caller checks it is finite and ≥ 0.
    pub fn with_edge_friction(mut self, coefficient: f64) -> Vehicle {
        self.ground.edge_friction_coefficient = coefficient;
        self
    }
    /// Total mass, kg.
    pub fn mass(&self) -> f64 {
        self.units.iter().map(|u| u.mass).sum()
    }
}
