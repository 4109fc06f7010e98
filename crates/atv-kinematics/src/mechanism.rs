//! The hydraulic pitch mechanism (paper eq 4–7, docs/model.md, "Pitch mechanism").
//!
//! Each cylinder closes a triangle with two fixed sides `a`, `b` meeting at the hitch; the
//! stroke `s` is the third side. The angle at the hitch is γ = acos((a² + b² − s²)/2ab),
//! the mechanism angle η_A = φ − γ (nose-up positive, ≈ 0 at mid-stroke), and the lever arm
//! of the cylinder force about the hitch is the triangle's altitude onto `s`:
//! l_c = a b sin γ / s.
//!
//! Placed in the plane ([`cylinder_eyes`]), the side `a` is fixed to the link and `b` lies
//! along the axis of the unit the cylinder pitches, so the cylinder's two eyes are where
//! a drawing puts its ends.

use std::fmt;

use atv_vehicle::{Cylinder, Joint, Vehicle};
use nalgebra::Vector2;

use crate::KinematicsError;
use crate::geometry::Point;

/// A stroke this close outside the cylinder's range (m) is taken as the range end: stroke
/// changes arrive as `neutral ± change` and land a few ulps off the ends.
pub const STROKE_TOLERANCE: f64 = 1e-9;

/// Which of a joint's two cylinders: the sides of the joint, not units of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CylinderSide {
    /// The cylinder that pitches the unit ahead about its hitch o_A1 (stroke s1).
    Front,
    /// The cylinder that pitches the unit behind about its hitch o_A2 (stroke s2).
    Rear,
}

/// One cylinder of the vehicle: its joint (0-based, front to back) and side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CylinderId {
    /// Joint index, 0-based.
    pub joint: usize,
    /// Which of the joint's cylinders.
    pub side: CylinderSide,
}

impl fmt::Display for CylinderId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "joints[{}] {}", self.joint, self.side)
    }
}

impl CylinderSide {
    /// Both cylinders, front first.
    pub const BOTH: [CylinderSide; 2] = [CylinderSide::Front, CylinderSide::Rear];

    /// This cylinder of a joint.
    pub fn of(self, joint: &Joint) -> &Cylinder {
        match self {
            CylinderSide::Front => &joint.front_cylinder,
            CylinderSide::Rear => &joint.rear_cylinder,
        }
    }
}

impl fmt::Display for CylinderSide {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CylinderSide::Front => "front",
            CylinderSide::Rear => "rear",
        })
    }
}

/// Which way the mechanism pushes, which decides the cylinder's working area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PitchDirection {
    /// Retracting: pressure on the rod side (annulus area), nose-up moment.
    Up,
    /// Extending: pressure on the full bore, nose-down moment.
    Down,
}

/// `pitch-up` (retracting) or `pitch-down` (extending).
impl std::fmt::Display for PitchDirection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PitchDirection::Up => "pitch-up",
            PitchDirection::Down => "pitch-down",
        })
    }
}

impl PitchDirection {
    /// The direction a stroke change from neutral drives: retraction (≤ 0) pitches up.
    pub fn of_stroke_change(stroke_change: f64) -> PitchDirection {
        if stroke_change <= 0.0 {
            PitchDirection::Up
        } else {
            PitchDirection::Down
        }
    }
}

/// The stroke (m) for a change from the neutral stroke, checked against the range.
pub fn stroke_from_change(
    cylinder: &Cylinder,
    id: CylinderId,
    stroke_change: f64,
) -> Result<f64, KinematicsError> {
    let stroke = cylinder.neutral_stroke() + stroke_change;
    let (min, max) = (cylinder.stroke_min, cylinder.stroke_max);
    if !stroke.is_finite() || stroke < min - STROKE_TOLERANCE || stroke > max + STROKE_TOLERANCE {
        return Err(KinematicsError::StrokeOutOfRange {
            cylinder: id,
            stroke_change,
            min_change: min - cylinder.neutral_stroke(),
            max_change: max - cylinder.neutral_stroke(),
        });
    }
    Ok(stroke.clamp(min, max))
}

/// The triangle angle γ at the hitch (rad) for a stroke inside the cylinder's range.
///
/// Validation guarantees the triangle inequality over the whole range, so the cosine is
/// in (−1, 1); it is clamped only against round-off.
fn hitch_angle(cylinder: &Cylinder, stroke: f64) -> f64 {
    let Cylinder { a, b, .. } = *cylinder;
    ((a * a + b * b - stroke * stroke) / (2.0 * a * b))
        .clamp(-1.0, 1.0)
        .acos()
}

/// Mechanism angle η_A = φ − γ (rad) at a stroke (m) within range.
pub fn mechanism_angle(cylinder: &Cylinder, stroke: f64) -> f64 {
    cylinder.phi - hitch_angle(cylinder, stroke)
}

/// The stroke (m) that gives mechanism angle `angle` (rad): the inverse of
/// [`mechanism_angle`], s² = a² + b² − 2ab cos(φ − η_A). Not range-checked.
pub fn stroke_for_mechanism_angle(cylinder: &Cylinder, angle: f64) -> f64 {
    let Cylinder { a, b, phi, .. } = *cylinder;
    (a * a + b * b - 2.0 * a * b * (phi - angle).cos())
        .max(0.0)
        .sqrt()
}

/// Where one cylinder's two eyes are, in the ground frame (m): the ends of its triangle's
/// fixed sides, whose distance is the stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderEyes {
    /// The hitch the triangle turns about (o_A1 for the front cylinder, o_A2 for the rear).
    pub hitch: Point,
    /// The end of side `a` (c1 or c3), fixed to the link.
    pub link_eye: Point,
    /// The end of side `b` (c2 or c4), on the axis of the unit the cylinder pitches.
    pub unit_eye: Point,
}

impl CylinderEyes {
    /// Eye-to-eye length, m: the stroke.
    pub fn length(&self) -> f64 {
        (self.unit_eye - self.link_eye).norm()
    }
}

/// One cylinder's triangle placed at its hitch, for a link at `link_angle` to the ground
/// and the cylinder's mechanism angle η_A (rad; [`mechanism_angle`] of its stroke).
///
/// Measured from the link's direction towards the unit the cylinder pitches (forward for
/// the front cylinder, backward for the rear) and turning upwards, side `a` stands at the
/// mounting angle φ and side `b` at η_A, along that unit's axis (η_k = η_Ak + η_A1 ahead,
/// η_{k+1} = η_Ak − η_A2 behind). The angle between them is φ − η_A = γ, so the eyes lie a
/// stroke apart and the hitch is a lever arm from the line between them. The paper gives
/// only the triangle (eq 4–5), not how it sits on the link and the unit; this placement
/// is the model's (docs/model.md, "Drawings") and no computed number depends on it.
pub fn cylinder_eyes(
    cylinder: &Cylinder,
    side: CylinderSide,
    hitch: Point,
    link_angle: f64,
    mechanism_angle: f64,
) -> CylinderEyes {
    let (towards_unit, upwards) = match side {
        CylinderSide::Front => (link_angle, 1.0),
        CylinderSide::Rear => (link_angle + std::f64::consts::PI, -1.0),
    };
    let end = |length: f64, angle: f64| {
        let angle = towards_unit + upwards * angle;
        hitch + length * Vector2::new(angle.cos(), angle.sin())
    };
    CylinderEyes {
        hitch,
        link_eye: end(cylinder.a, cylinder.phi),
        unit_eye: end(cylinder.b, mechanism_angle),
    }
}

/// Lever arm of the cylinder force about the hitch (m) at a stroke (m) within range.
pub fn lever_arm(cylinder: &Cylinder, stroke: f64) -> f64 {
    cylinder.a * cylinder.b * hitch_angle(cylinder, stroke).sin() / stroke
}

/// The area the oil pushes on in a direction, m²: the annulus π/4 (d_bore² − d_rod²)
/// retracting (pitch-up), the full bore π/4 d_bore² extending (pitch-down).
pub fn working_area(joint: &Joint, direction: PitchDirection) -> f64 {
    match direction {
        PitchDirection::Up => {
            std::f64::consts::FRAC_PI_4 * (joint.bore.powi(2) - joint.rod.powi(2))
        }
        PitchDirection::Down => std::f64::consts::FRAC_PI_4 * joint.bore.powi(2),
    }
}

/// Largest cylinder force (N) in a direction: pressure × working area × efficiency.
pub fn cylinder_force(joint: &Joint, direction: PitchDirection) -> f64 {
    working_area(joint, direction) * joint.max_pressure * joint.efficiency
}

/// Fastest stroke speed (m/s, magnitude) of a cylinder in a direction, `None` when the
/// vehicle gives no limit: the cylinder's `max_speed`, and its pump flow over the working
/// area of that direction ([`working_area`]: a pump extends a cylinder more slowly than
/// it retracts it), the smaller of the two when both are given.
pub fn stroke_speed_limit(
    joint: &Joint,
    cylinder: &Cylinder,
    direction: PitchDirection,
) -> Option<f64> {
    let by_flow = cylinder
        .pump_flow
        .map(|flow| flow / working_area(joint, direction));
    match (cylinder.max_speed, by_flow) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Largest pitch moment (N·m, magnitude) one cylinder can hold at a stroke (m).
pub fn moment_capacity(
    joint: &Joint,
    cylinder: &Cylinder,
    stroke: f64,
    direction: PitchDirection,
) -> f64 {
    cylinder_force(joint, direction) * lever_arm(cylinder, stroke)
}

/// The stroke changes (m) every cylinder of `joints` can take, (full retraction, full
/// extension): the intersection of their ranges about their neutral strokes, for moving
/// every cylinder by the same change as the paper does.
pub fn common_stroke_change_range(joints: &[Joint]) -> (f64, f64) {
    joints
        .iter()
        .flat_map(|joint| CylinderSide::BOTH.map(|side| *side.of(joint)))
        .fold(
            (f64::NEG_INFINITY, f64::INFINITY),
            |(low, high), cylinder| {
                let neutral = cylinder.neutral_stroke();
                (
                    low.max(cylinder.stroke_min - neutral),
                    high.min(cylinder.stroke_max - neutral),
                )
            },
        )
}

/// One cylinder at one stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderState {
    /// Change from the neutral stroke, m (> 0 extends).
    pub stroke_change: f64,
    /// Eye-to-eye length, m.
    pub stroke: f64,
    /// Mechanism angle η_A1 or η_A2, rad.
    pub mechanism_angle: f64,
    /// Lever arm of the cylinder force about the hitch, m.
    pub lever_arm: f64,
    /// Largest nose-up moment it can hold here (retracting), N·m.
    pub pitch_up_capacity: f64,
    /// Largest nose-down moment magnitude it can hold here (extending), N·m.
    pub pitch_down_capacity: f64,
}

impl CylinderState {
    /// Evaluates cylinder `id` of `joint` at a stroke change from neutral.
    pub fn at(joint: &Joint, id: CylinderId, stroke_change: f64) -> Result<Self, KinematicsError> {
        let cylinder = id.side.of(joint);
        let stroke = stroke_from_change(cylinder, id, stroke_change)?;
        Ok(CylinderState {
            stroke_change,
            stroke,
            mechanism_angle: mechanism_angle(cylinder, stroke),
            lever_arm: lever_arm(cylinder, stroke),
            pitch_up_capacity: moment_capacity(joint, cylinder, stroke, PitchDirection::Up),
            pitch_down_capacity: moment_capacity(joint, cylinder, stroke, PitchDirection::Down),
        })
    }

    /// Capacity in the direction the stroke change drives, signed nose-up positive (the
    /// paper's Figure 12): pitch-up capacity when retracted, minus pitch-down when extended.
    pub fn driven_capacity(&self) -> f64 {
        match PitchDirection::of_stroke_change(self.stroke_change) {
            PitchDirection::Up => self.pitch_up_capacity,
            PitchDirection::Down => -self.pitch_down_capacity,
        }
    }
}

/// Both cylinders of one joint at given stroke changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanismState {
    /// Front cylinder (η_A1, pitching the unit ahead).
    pub front: CylinderState,
    /// Rear cylinder (η_A2, pitching the unit behind).
    pub rear: CylinderState,
}

impl MechanismState {
    /// Evaluates both cylinders of joint `index`; either stroke out of range is an error
    /// naming the cylinder.
    pub fn at(
        joint: &Joint,
        index: usize,
        front_change: f64,
        rear_change: f64,
    ) -> Result<Self, KinematicsError> {
        let id = |side| CylinderId { joint: index, side };
        Ok(MechanismState {
            front: CylinderState::at(joint, id(CylinderSide::Front), front_change)?,
            rear: CylinderState::at(joint, id(CylinderSide::Rear), rear_change)?,
        })
    }

    /// Every joint of `vehicle` at `stroke_changes` (m), one per cylinder in chain order
    /// (joint 0 front, joint 0 rear, joint 1 front, …).
    pub fn chain(vehicle: &Vehicle, stroke_changes: &[f64]) -> Result<Vec<Self>, KinematicsError> {
        let joints = vehicle.joints();
        if stroke_changes.len() != 2 * joints.len() {
            return Err(KinematicsError::StrokeCount {
                given: stroke_changes.len(),
                cylinders: 2 * joints.len(),
            });
        }
        joints
            .iter()
            .enumerate()
            .map(|(k, joint)| {
                MechanismState::at(joint, k, stroke_changes[2 * k], stroke_changes[2 * k + 1])
            })
            .collect()
    }

    /// The mechanism angles (η_A1, η_A2), rad.
    pub fn angles(&self) -> (f64, f64) {
        (self.front.mechanism_angle, self.rear.mechanism_angle)
    }

    /// Relative pitch between the joint's two units, η_ahead − η_behind = η_A1 + η_A2
    /// (rad, nose-up positive).
    pub fn relative_pitch(&self) -> f64 {
        self.front.mechanism_angle + self.rear.mechanism_angle
    }
}

/// Where a capacity extreme is reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapacityExtreme {
    /// The moment, N·m (magnitude).
    pub moment: f64,
    /// The cylinder that gives it.
    pub cylinder: CylinderSide,
    /// Its stroke change from neutral, m.
    pub stroke_change: f64,
}

/// Smallest and largest capacity over a set of strokes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapacityRange {
    /// Smallest capacity.
    pub min: CapacityExtreme,
    /// Largest capacity.
    pub max: CapacityExtreme,
}

/// What the mechanism can do over its whole stroke range (the paper's Section 4.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanismRange {
    /// Relative pitch η_A1 + η_A2 with both cylinders fully retracted, rad (nose-up).
    pub relative_pitch_full_retraction: f64,
    /// Magnitude of the relative pitch with both cylinders fully extended, rad (nose-down).
    pub relative_pitch_full_extension: f64,
    /// Pitch-up capacity over both cylinders' retraction halves (stroke ≤ neutral).
    pub pitch_up: CapacityRange,
    /// Pitch-down capacity over both cylinders' extension halves (stroke ≥ neutral).
    pub pitch_down: CapacityRange,
}

/// Strokes where the lever arm of `cylinder` can be extreme on [low, high]: the ends, and
/// the stroke that makes the cylinder perpendicular to the longer fixed side, where the
/// altitude (lever arm) peaks at the shorter side's length.
fn lever_candidates(cylinder: &Cylinder, low: f64, high: f64) -> impl Iterator<Item = f64> {
    let perpendicular = (cylinder.a * cylinder.a - cylinder.b * cylinder.b)
        .abs()
        .sqrt();
    [low, high, perpendicular]
        .into_iter()
        .filter(move |s| (low..=high).contains(s))
}

fn capacity_range(joint: &Joint, direction: PitchDirection) -> CapacityRange {
    let mut extremes: Option<CapacityRange> = None;
    for side in CylinderSide::BOTH {
        let cylinder = side.of(joint);
        let neutral = cylinder.neutral_stroke();
        let (low, high) = match direction {
            PitchDirection::Up => (cylinder.stroke_min, neutral),
            PitchDirection::Down => (neutral, cylinder.stroke_max),
        };
        for stroke in lever_candidates(cylinder, low, high) {
            let here = CapacityExtreme {
                moment: moment_capacity(joint, cylinder, stroke, direction),
                cylinder: side,
                stroke_change: stroke - neutral,
            };
            extremes = Some(match extremes {
                None => CapacityRange {
                    min: here,
                    max: here,
                },
                Some(range) => CapacityRange {
                    min: if here.moment < range.min.moment {
                        here
                    } else {
                        range.min
                    },
                    max: if here.moment > range.max.moment {
                        here
                    } else {
                        range.max
                    },
                },
            });
        }
    }
    // Both range ends are always candidates, so at least two strokes were looked at.
    extremes.expect("every stroke half has two ends")
}

/// The mechanism's reach and capacity over the full stroke range.
pub fn mechanism_range(joint: &Joint) -> MechanismRange {
    let relative = |pick: fn(&Cylinder) -> f64| {
        CylinderSide::BOTH
            .iter()
            .map(|side| {
                let cylinder = side.of(joint);
                mechanism_angle(cylinder, pick(cylinder))
            })
            .sum::<f64>()
    };
    MechanismRange {
        relative_pitch_full_retraction: relative(|c| c.stroke_min),
        relative_pitch_full_extension: -relative(|c| c.stroke_max),
        pitch_up: capacity_range(joint, PitchDirection::Up),
        pitch_down: capacity_range(joint, PitchDirection::Down),
    }
}
