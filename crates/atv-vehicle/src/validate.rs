//! From [`RawVehicle`] (file units, unchecked) to [`Vehicle`] (SI, valid), collecting every
//! problem rather than stopping at the first, so that `atv vehicle check` can list them all.

use std::f64::consts::FRAC_PI_2;
use std::fmt;

use crate::model::{
    BodyOffset, Cylinder, DriveLimits, Ground, Joint, Suspension, Track, Unit, Vehicle,
};
use crate::raw::{RawCylinder, RawJoint, RawOffset, RawSuspension, RawTrack, RawUnit, RawVehicle};

/// Largest length accepted, mm. Far beyond any tracked vehicle, it keeps squares and
/// products of lengths finite in every later computation.
pub const MAX_LENGTH_MM: f64 = 1.0e5;
/// Largest unit mass accepted, kg.
pub const MAX_MASS_KG: f64 = 1.0e6;
/// Most road wheels per side accepted.
pub const MAX_ROAD_WHEELS: u32 = 64;
/// Fastest cylinder speed accepted, mm/s (10 m/s: far beyond any hydraulic cylinder).
pub const MAX_CYLINDER_SPEED_MM_S: f64 = 1.0e4;
/// Largest sprocket acceleration limit accepted, rad/s².
pub const MAX_SPROCKET_ACCEL_RAD_S2: f64 = 1.0e4;
/// Fastest sprocket speed limit accepted, rad/s.
pub const MAX_SPROCKET_SPEED_RAD_S: f64 = 1.0e4;
/// Most units in a chain. The solvers keep their per-solve state on the stack, sized by
/// this (a myriapod of eight segments is already far beyond any built vehicle).
pub const MAX_UNITS: usize = 8;

/// One thing wrong with a vehicle file: where, what it is, and what was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Field path in the file, e.g. `units[1].suspension.arm_length_mm`.
    pub path: String,
    /// The offending value as written (or derived), e.g. `-130.5`.
    pub value: String,
    /// What the value must satisfy, e.g. `must be > 0`.
    pub expected: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.path, self.value, self.expected)
    }
}

/// Every problem found in one file (a vehicle, a terrain), in file order. Never empty.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ValidationErrors {
    /// What the file describes, for the message ("vehicle", "terrain").
    subject: &'static str,
    problems: Vec<Problem>,
}

impl ValidationErrors {
    /// The problems found in a `subject` file ("terrain"); `None` when there are none, so
    /// that a `ValidationErrors` is never empty.
    pub fn new(subject: &'static str, problems: Vec<Problem>) -> Option<ValidationErrors> {
        (!problems.is_empty()).then_some(ValidationErrors { subject, problems })
    }

    /// The problems, in file order.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }
}

impl fmt::Display for ValidationErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let count = self.problems.len();
        write!(
            f,
            "{count} problem{} in the {}",
            if count == 1 { "" } else { "s" },
            self.subject
        )?;
        for problem in &self.problems {
            write!(f, "\n  {problem}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ValidationErrors {}

/// Number formatting for messages: as short as round-trips, so `-130.5` stays `-130.5`;
/// huge or tiny magnitudes in exponent form (`1e308`, not 309 digits). Shared by every
/// file's validation (re-exported as `show_value`).
pub fn show(value: f64) -> String {
    let plain = format!("{value}");
    if plain.len() > 20 {
        format!("{value:e}")
    } else {
        plain
    }
}

/// A value computed from the file (a limit, a mid-stroke), rounded so that round-off
/// (`170.76000000000002`) does not reach the message.
fn show_derived(value: f64) -> String {
    let text = format!("{value:.6}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Collects problems while converting; each check returns the converted value (garbage
/// when the check failed, which is fine: a vehicle with problems is never built).
#[derive(Default)]
struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    fn report(
        &mut self,
        path: impl Into<String>,
        value: impl Into<String>,
        expected: impl Into<String>,
    ) {
        self.problems.push(Problem {
            path: path.into(),
            value: value.into(),
            expected: expected.into(),
        });
    }

    /// A finite value in the open-closed interval (0, max]; returns it times `scale`.
    fn positive(&mut self, path: &str, value: f64, max: f64, unit: &str, scale: f64) -> f64 {
        if !value.is_finite() {
            self.report(path, show(value), "must be a finite number");
        } else if value <= 0.0 {
            self.report(path, show(value), "must be > 0");
        } else if value > max {
            self.report(path, show(value), format!("must be ≤ {max} {unit}"));
        }
        value * scale
    }

    /// An optional limit: absent stays absent; given, a finite value in (0, max], returned
    /// times `scale`.
    fn limit(
        &mut self,
        path: &str,
        value: Option<f64>,
        max: f64,
        unit: &str,
        scale: f64,
    ) -> Option<f64> {
        value.map(|value| self.positive(path, value, max, unit, scale))
    }

    /// A positive length in mm; returns metres.
    fn length_mm(&mut self, path: &str, value: f64) -> f64 {
        self.positive(path, value, MAX_LENGTH_MM, "mm", 1e-3)
    }

    /// A finite value in [0, max].
    fn non_negative(&mut self, path: &str, value: f64, max: f64) -> f64 {
        if !value.is_finite() {
            self.report(path, show(value), "must be a finite number");
        } else if !(0.0..=max).contains(&value) {
            self.report(path, show(value), format!("must be in [0, {max}]"));
        }
        value
    }

    /// An angle in degrees within [-180, 180]; returns radians.
    fn angle_deg(&mut self, path: &str, value: f64) -> f64 {
        if !value.is_finite() {
            self.report(path, show(value), "must be a finite number");
        } else if !(-180.0..=180.0).contains(&value) {
            self.report(path, show(value), "must be in [-180, 180] degrees");
        }
        value.to_radians()
    }

    fn offset(&mut self, path: &str, raw: &RawOffset) -> BodyOffset {
        BodyOffset {
            distance: self.length_mm(&format!("{path}.distance_mm"), raw.distance_mm),
            angle: self.angle_deg(&format!("{path}.angle_deg"), raw.angle_deg),
        }
    }

    /// A hitch the joint needs must be present; one with no joint behind it must not be.
    fn hitch(
        &mut self,
        path: &str,
        raw: Option<&RawOffset>,
        needed: bool,
        why: &str,
    ) -> BodyOffset {
        match (raw, needed) {
            (Some(raw), true) => self.offset(path, raw),
            (None, true) => {
                self.report(path, "missing", format!("required: {why}"));
                BodyOffset {
                    distance: f64::NAN,
                    angle: f64::NAN,
                }
            }
            (Some(_), false) => {
                self.report(path, "given", format!("must be absent: {why}"));
                BodyOffset {
                    distance: f64::NAN,
                    angle: f64::NAN,
                }
            }
            (None, false) => BodyOffset {
                distance: f64::NAN,
                angle: f64::NAN,
            },
        }
    }

    fn suspension(&mut self, path: &str, raw: &RawSuspension, wheel_load: f64) -> Suspension {
        let arm_length = self.length_mm(&format!("{path}.arm_length_mm"), raw.arm_length_mm);
        let torsion_stiffness = self.positive(
            &format!("{path}.torsion_stiffness_n_m_per_rad"),
            raw.torsion_stiffness_n_m_per_rad,
            1.0e9,
            "N·m/rad",
            1.0,
        );
        let static_arm_angle = self.angle_deg(
            &format!("{path}.static_arm_angle_deg"),
            raw.static_arm_angle_deg,
        );
        let bump_stop_angle = self.angle_deg(
            &format!("{path}.bump_stop_angle_deg"),
            raw.bump_stop_angle_deg,
        );
        // θ0: the torsion bar's torque k_t (θ0 − θs) carries the static wheel load on the
        // lever r_b cos θs (docs/model.md, "Torsion-bar suspension"; the printed eq 1 inverts the lever).
        let free_arm_angle =
            static_arm_angle + wheel_load * arm_length * static_arm_angle.cos() / torsion_stiffness;

        if raw.bump_stop_angle_deg >= raw.static_arm_angle_deg {
            self.report(
                format!("{path}.bump_stop_angle_deg"),
                show(raw.bump_stop_angle_deg),
                format!(
                    "must be < static_arm_angle_deg ({}): the arm must be able to rise from its static position",
                    show(raw.static_arm_angle_deg)
                ),
            );
        }
        // Only meaningful when its inputs were; otherwise the problem is already reported.
        if free_arm_angle.is_finite() && free_arm_angle >= FRAC_PI_2 {
            self.report(
                format!("{path}.torsion_stiffness_n_m_per_rad"),
                show(raw.torsion_stiffness_n_m_per_rad),
                format!(
                    "too soft for the unit's weight: the derived installation angle θ0 = {:.3}° must be < 90° (static angle {}°)",
                    free_arm_angle.to_degrees(),
                    show(raw.static_arm_angle_deg)
                ),
            );
        }
        Suspension {
            arm_length,
            torsion_stiffness,
            static_arm_angle,
            bump_stop_angle,
            free_arm_angle,
        }
    }

    /// A name shown in tables and reports: no control characters (they would reach the
    /// terminal raw).
    fn name(&mut self, path: &str, name: &str) {
        if name.chars().any(char::is_control) {
            self.report(
                path,
                format!("{name:?}"),
                "must not contain control characters (tabs, newlines, escapes)",
            );
        }
    }

    fn unit(
        &mut self,
        index: usize,
        raw: &RawUnit,
        gravity: f64,
        hitches: (bool, bool),
        count: usize,
    ) -> (Unit, BodyOffset, BodyOffset) {
        let path = format!("units[{index}]");
        self.name(&format!("{path}.name"), &raw.name);
        let mass = self.positive(
            &format!("{path}.mass_kg"),
            raw.mass_kg,
            MAX_MASS_KG,
            "kg",
            1.0,
        );
        let pitch_inertia = self.positive(
            &format!("{path}.pitch_inertia_kg_m2"),
            raw.pitch_inertia_kg_m2,
            1.0e9,
            "kg·m²",
            1.0,
        );
        if !(2..=MAX_ROAD_WHEELS).contains(&raw.road_wheels_per_side) {
            self.report(
                format!("{path}.road_wheels_per_side"),
                raw.road_wheels_per_side.to_string(),
                format!("must be between 2 and {MAX_ROAD_WHEELS}"),
            );
        }
        let road_wheels = raw.road_wheels_per_side as usize;
        let pivot_span = self.length_mm(&format!("{path}.pivot_span_mm"), raw.pivot_span_mm);
        let centre_of_mass = self.offset(&format!("{path}.centre_of_mass"), &raw.centre_of_mass);
        let sprocket = self.offset(&format!("{path}.sprocket"), &raw.sprocket);
        let idler = self.offset(&format!("{path}.idler"), &raw.idler);
        let (needs_front, needs_rear) = hitches;
        let front_hitch = self.hitch(
            &format!("{path}.front_hitch"),
            raw.front_hitch.as_ref(),
            needs_front,
            if needs_front {
                "a joint connects this unit to the one ahead"
            } else {
                "the first unit has no joint ahead of it"
            },
        );
        let last = if index + 1 == count {
            "the last unit has no joint behind it"
        } else {
            ""
        };
        let rear_hitch = self.hitch(
            &format!("{path}.rear_hitch"),
            raw.rear_hitch.as_ref(),
            needs_rear,
            if needs_rear {
                "a joint connects this unit to the one behind"
            } else {
                last
            },
        );
        // A wheel count already reported as wrong would only add a consequential θ0 problem.
        let wheel_load = if (2..=MAX_ROAD_WHEELS).contains(&raw.road_wheels_per_side) {
            mass * gravity / (2.0 * road_wheels as f64)
        } else {
            f64::NAN
        };
        let suspension =
            self.suspension(&format!("{path}.suspension"), &raw.suspension, wheel_load);
        let drive_limits = DriveLimits {
            max_sprocket_acceleration: self.limit(
                &format!("{path}.max_sprocket_accel_rad_s2"),
                raw.max_sprocket_accel_rad_s2,
                MAX_SPROCKET_ACCEL_RAD_S2,
                "rad/s²",
                1.0,
            ),
            max_sprocket_speed: self.limit(
                &format!("{path}.max_sprocket_speed_rad_s"),
                raw.max_sprocket_speed_rad_s,
                MAX_SPROCKET_SPEED_RAD_S,
                "rad/s",
                1.0,
            ),
            max_sprocket_torque: self.limit(
                &format!("{path}.max_sprocket_torque_n_m"),
                raw.max_sprocket_torque_n_m,
                1.0e7,
                "N·m",
                1.0,
            ),
            max_motor_power: self.limit(
                &format!("{path}.max_motor_power_w"),
                raw.max_motor_power_w,
                1.0e9,
                "W",
                1.0,
            ),
        };
        let unit = Unit {
            drive_limits,
            name: raw.name.clone(),
            mass,
            pitch_inertia,
            road_wheels,
            pivot_span,
            centre_of_mass,
            sprocket,
            idler,
            suspension,
        };
        (unit, front_hitch, rear_hitch)
    }

    fn cylinder(&mut self, path: &str, raw: &RawCylinder) -> Cylinder {
        let a = self.length_mm(&format!("{path}.a_mm"), raw.a_mm);
        let b = self.length_mm(&format!("{path}.b_mm"), raw.b_mm);
        let phi = self.angle_deg(&format!("{path}.phi_deg"), raw.phi_deg);
        let stroke_min = self.length_mm(&format!("{path}.stroke_min_mm"), raw.stroke_min_mm);
        let stroke_max = self.length_mm(&format!("{path}.stroke_max_mm"), raw.stroke_max_mm);
        if raw.stroke_min_mm >= raw.stroke_max_mm {
            self.report(
                format!("{path}.stroke_max_mm"),
                show(raw.stroke_max_mm),
                format!("must be > stroke_min_mm ({})", show(raw.stroke_min_mm)),
            );
        }
        // The mechanism angle comes from the triangle (a, b, stroke): it exists only for
        // |a − b| < stroke < a + b. The allowed strokes form one interval, so the two ends
        // decide; mid-stroke is checked too because it is the neutral position.
        let (low, high) = ((raw.a_mm - raw.b_mm).abs(), raw.a_mm + raw.b_mm);
        let mid = 0.5 * (raw.stroke_min_mm + raw.stroke_max_mm);
        for (field, value, stroke) in [
            (
                format!("{path}.stroke_min_mm"),
                show(raw.stroke_min_mm),
                raw.stroke_min_mm,
            ),
            (
                format!("{path}.stroke_max_mm"),
                show(raw.stroke_max_mm),
                raw.stroke_max_mm,
            ),
            (
                path.to_string(),
                format!("mid-stroke {}", show_derived(mid)),
                mid,
            ),
        ] {
            if stroke.is_finite() && !(stroke > low && stroke < high) {
                self.report(
                    field,
                    value,
                    format!(
                        "must satisfy the cylinder triangle inequality |a_mm − b_mm| < stroke < a_mm + b_mm, i.e. {} < stroke < {} mm",
                        show_derived(low),
                        show_derived(high)
                    ),
                );
            }
        }
        Cylinder {
            a,
            b,
            phi,
            stroke_min,
            stroke_max,
            max_speed: self.limit(
                &format!("{path}.max_speed_mm_s"),
                raw.max_speed_mm_s,
                MAX_CYLINDER_SPEED_MM_S,
                "mm/s",
                1e-3,
            ),
            // L/min → m³/s.
            pump_flow: self.limit(
                &format!("{path}.pump_flow_l_min"),
                raw.pump_flow_l_min,
                1.0e5,
                "L/min",
                1e-3 / 60.0,
            ),
        }
    }

    fn joint(
        &mut self,
        index: usize,
        raw: &RawJoint,
        front_hitch: BodyOffset,
        rear_hitch: BodyOffset,
    ) -> Joint {
        let path = &format!("joints[{index}]");
        let link_length = self.length_mm(&format!("{path}.link_length_mm"), raw.link_length_mm);
        let front_cylinder = self.cylinder(&format!("{path}.front_cylinder"), &raw.front_cylinder);
        let rear_cylinder = self.cylinder(&format!("{path}.rear_cylinder"), &raw.rear_cylinder);
        let bore = self.length_mm(&format!("{path}.bore_mm"), raw.bore_mm);
        let rod = self.length_mm(&format!("{path}.rod_mm"), raw.rod_mm);
        if raw.rod_mm >= raw.bore_mm {
            self.report(
                format!("{path}.rod_mm"),
                show(raw.rod_mm),
                format!(
                    "must be < bore_mm ({}): the rod side needs an annulus",
                    show(raw.bore_mm)
                ),
            );
        }
        let max_pressure = self.positive(
            &format!("{path}.max_pressure_mpa"),
            raw.max_pressure_mpa,
            1.0e3,
            "MPa",
            1.0e6,
        );
        let efficiency = raw.efficiency;
        if !efficiency.is_finite() || efficiency <= 0.0 || efficiency > 1.0 {
            self.report(
                format!("{path}.efficiency"),
                show(efficiency),
                "must be in (0, 1]",
            );
        }
        Joint {
            front_unit_hitch: front_hitch,
            rear_unit_hitch: rear_hitch,
            link_length,
            front_cylinder,
            rear_cylinder,
            bore,
            rod,
            max_pressure,
            efficiency,
        }
    }

    fn track(&mut self, raw: &RawTrack) -> Track {
        Track {
            width: self.length_mm("track.width_mm", raw.width_mm),
            thickness: self.length_mm("track.thickness_mm", raw.thickness_mm),
            road_wheel_radius: self
                .length_mm("track.road_wheel_radius_mm", raw.road_wheel_radius_mm),
            sprocket_radius: self.length_mm("track.sprocket_radius_mm", raw.sprocket_radius_mm),
            sprocket_inertia: self.non_negative(
                "track.sprocket_inertia_kg_m2",
                raw.sprocket_inertia_kg_m2,
                1.0e6,
            ),
            road_wheel_inertia: self.non_negative(
                "track.road_wheel_inertia_kg_m2",
                raw.road_wheel_inertia_kg_m2,
                1.0e6,
            ),
            internal_resistance_f0: self.non_negative(
                "track.internal_resistance_f0",
                raw.internal_resistance_f0,
                1.0,
            ),
            internal_resistance_fs: self.non_negative(
                "track.internal_resistance_fs_s_per_m",
                raw.internal_resistance_fs_s_per_m,
                1.0,
            ),
            external_resistance_fr: self.non_negative(
                "track.external_resistance_fr",
                raw.external_resistance_fr,
                1.0,
            ),
        }
    }
}

impl TryFrom<&RawVehicle> for Vehicle {
    type Error = ValidationErrors;

    fn try_from(raw: &RawVehicle) -> Result<Self, Self::Error> {
        let mut check = Checker::default();
        check.name("name", &raw.name);
        let gravity = check.positive("gravity_m_s2", raw.gravity_m_s2, 100.0, "m/s²", 1.0);

        if raw.units.len() < 2 {
            check.report(
                "units",
                format!("{} unit(s)", raw.units.len()),
                "a vehicle is a chain of at least 2 units, front to back",
            );
        } else if raw.units.len() > MAX_UNITS {
            check.report(
                "units",
                format!("{} units", raw.units.len()),
                format!("at most {MAX_UNITS} units"),
            );
        }
        let count = raw.units.len();
        let expected_joints = count.saturating_sub(1);
        if raw.joints.len() != expected_joints {
            // Name every missing or extra joint by its path, as other problems are.
            for index in raw.joints.len()..expected_joints {
                check.report(
                    format!("joints[{index}]"),
                    "missing",
                    format!(
                        "required: joint {index} joins units[{index}] to units[{}]",
                        index + 1
                    ),
                );
            }
            for index in expected_joints..raw.joints.len() {
                check.report(
                    format!("joints[{index}]"),
                    "given",
                    format!(
                        "must be absent: {count} unit(s) take {expected_joints} joint(s) (joint k joins units[k] to units[k + 1])"
                    ),
                );
            }
        }
        let mut units = Vec::with_capacity(count);
        let mut hitches = Vec::with_capacity(count);
        for (index, unit) in raw.units.iter().enumerate() {
            let needs = (index > 0, index + 1 < count);
            let (unit, front_hitch, rear_hitch) = check.unit(index, unit, gravity, needs, count);
            units.push(unit);
            hitches.push((front_hitch, rear_hitch));
        }
        let joints: Vec<Joint> = raw
            .joints
            .iter()
            .enumerate()
            .filter_map(|(index, joint)| {
                let ahead: &(BodyOffset, BodyOffset) = hitches.get(index)?;
                let behind: &(BodyOffset, BodyOffset) = hitches.get(index + 1)?;
                Some(check.joint(index, joint, ahead.1, behind.0))
            })
            .collect();
        let track = check.track(&raw.track);
        let ground = Ground {
            friction_coefficient: check.positive(
                "ground.friction_coefficient",
                raw.ground.friction_coefficient,
                10.0,
                "",
                1.0,
            ),
            shear_displacement: check.positive(
                "ground.shear_displacement_m",
                raw.ground.shear_displacement_m,
                100.0,
                "m",
                1.0,
            ),
            edge_friction_coefficient: check.non_negative(
                "ground.edge_friction_coefficient",
                raw.ground.edge_friction_coefficient,
                10.0,
            ),
        };

        let built = check.problems.is_empty().then(|| Vehicle {
            name: raw.name.clone(),
            gravity,
            units,
            joints,
            track,
            ground,
            raw: raw.clone(),
        });
        built.ok_or(ValidationErrors {
            subject: "vehicle",
            problems: check.problems,
        })
    }
}

impl TryFrom<RawVehicle> for Vehicle {
    type Error = ValidationErrors;

    fn try_from(raw: RawVehicle) -> Result<Self, Self::Error> {
        Vehicle::try_from(&raw)
    }
}
