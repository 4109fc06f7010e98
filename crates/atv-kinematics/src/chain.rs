//! A chain of rigid units joined by pitch joints (docs/model.md, "Pitch mechanism" and "Chains of N units", generalised to N units).
//!
//! Joint k joins unit k (ahead) to unit k + 1 (behind) by a rigid link from o_A1 (behind
//! unit k's last pivot) to o_A2 (ahead of unit k + 1's first pivot). The joint's two
//! cylinders fix the mechanism angles η_A1 and η_A2, so that with link angle η_Ak
//!
//! - unit k pitches η_k = η_Ak + η_A1 (the front cylinder turns it nose-up about o_A1),
//! - unit k + 1 pitches η_{k+1} = η_Ak − η_A2.
//!
//! Once every stroke is set, every unit's pitch and every link angle differ from the first
//! link angle by constants: the whole chain is one rigid body. [`ChainShape`] is that body
//! in a frame whose origin is joint 0's front hitch and whose first link is horizontal;
//! [`ChainShape::place`] turns it by the link angle ψ about the origin and lifts it to
//! height Z, giving a [`ChainPose`]. Every body point then moves as
//! d(X, Z)/dψ = (−(Z − Z_A), X), which is what the equilibrium solvers differentiate.

use atv_vehicle::{BodyOffset, Unit, Vehicle};
use nalgebra::Vector2;

use crate::geometry::{Point, UnitBody};

/// The hitch offsets of unit `index`: (to the unit ahead, to the unit behind), each
/// `None` where the chain ends.
pub fn hitch_offsets(
    vehicle: &Vehicle,
    index: usize,
) -> (Option<&BodyOffset>, Option<&BodyOffset>) {
    let joints = vehicle.joints();
    let front = index
        .checked_sub(1)
        .and_then(|ahead| joints.get(ahead))
        .map(|joint| &joint.rear_unit_hitch);
    let rear = joints.get(index).map(|joint| &joint.front_unit_hitch);
    (front, rear)
}

/// One unit in the chain frame (first link horizontal, joint 0's front hitch at the
/// origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapedUnit {
    /// The unit's pitch minus the first link angle, rad.
    pub pitch_offset: f64,
    /// First pivot p_1 in the chain frame.
    pub first_pivot: Point,
    /// From one pivot to the next (backwards along the pivot line), chain frame.
    pub pivot_step: Vector2<f64>,
}

/// The rigid chain for fixed mechanism angles.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainShape<'a> {
    vehicle: &'a Vehicle,
    units: Vec<ShapedUnit>,
    /// Each link's angle minus the first link's, rad.
    link_offsets: Vec<f64>,
}

impl<'a> ChainShape<'a> {
    /// The chain with mechanism angles `(η_A1, η_A2)` at each joint, front to back (one
    /// pair per joint of `vehicle`).
    pub fn new(vehicle: &'a Vehicle, mechanism_angles: &[(f64, f64)]) -> Self {
        debug_assert_eq!(mechanism_angles.len(), vehicle.joints().len());
        let units = vehicle.units();
        let mut shaped = Vec::with_capacity(units.len());
        let mut link_offsets = Vec::with_capacity(vehicle.joints().len());
        // Unit 0 hangs from joint 0's front hitch at the origin.
        let mut link_offset: f64 = 0.0;
        let mut pitch_offset = mechanism_angles.first().map_or(0.0, |angles| angles.0);
        let mut body = match vehicle.joints().first() {
            Some(joint) => UnitBody::with_rear_hitch_at(
                &units[0],
                &joint.front_unit_hitch,
                Point::origin(),
                pitch_offset,
            ),
            None => UnitBody::new(&units[0], Point::origin(), pitch_offset),
        };
        shaped.push(shape_of(&body, &units[0]));
        for (k, joint) in vehicle.joints().iter().enumerate() {
            let front_hitch = body.rear_hitch(&joint.front_unit_hitch);
            link_offsets.push(link_offset);
            let rear_hitch = front_hitch
                - joint.link_length * Vector2::new(link_offset.cos(), link_offset.sin());
            // Unit k + 1 pitches η_Ak − η_A2.
            pitch_offset = link_offset - mechanism_angles[k].1;
            let unit = &units[k + 1];
            body = UnitBody::with_front_hitch_at(
                unit,
                &joint.rear_unit_hitch,
                rear_hitch,
                pitch_offset,
            );
            shaped.push(shape_of(&body, unit));
            // The next link leaves this unit's rear hitch at η_{k+1} − η_A1 of the next joint.
            if let Some(next) = mechanism_angles.get(k + 1) {
                link_offset = pitch_offset - next.0;
            }
        }
        ChainShape {
            vehicle,
            units: shaped,
            link_offsets,
        }
    }

    /// The units in the chain frame, front to back.
    pub fn units(&self) -> &[ShapedUnit] {
        &self.units
    }

    /// The chain turned to first-link angle `link_angle` (rad, nose-up) with joint 0's
    /// front hitch at X = 0, height `height` (m).
    pub fn place(&self, link_angle: f64, height: f64) -> ChainPose<'_, 'a> {
        let (sin, cos) = link_angle.sin_cos();
        ChainPose {
            shape: self,
            link_angle,
            height,
            sin,
            cos,
        }
    }
}

fn shape_of(body: &UnitBody<'_>, unit: &Unit) -> ShapedUnit {
    let pitch = body.pitch();
    ShapedUnit {
        pitch_offset: pitch,
        first_pivot: body.first_pivot(),
        pivot_step: -unit.pivot_pitch() * Vector2::new(pitch.cos(), pitch.sin()),
    }
}

/// The rigid chain at one first-link angle and reference height.
#[derive(Debug, Clone, Copy)]
pub struct ChainPose<'s, 'a> {
    shape: &'s ChainShape<'a>,
    /// First-link angle ψ, rad.
    pub link_angle: f64,
    /// Height of joint 0's front hitch, m (X = 0 there).
    pub height: f64,
    sin: f64,
    cos: f64,
}

impl<'s, 'a> ChainPose<'s, 'a> {
    /// A chain-frame vector turned into the ground frame.
    pub fn rotate(&self, v: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            self.cos * v.x - self.sin * v.y,
            self.sin * v.x + self.cos * v.y,
        )
    }

    /// A chain-frame point in the ground frame.
    pub fn map(&self, p: Point) -> Point {
        let turned = self.rotate(p.coords);
        Point::new(turned.x, turned.y + self.height)
    }

    /// How a ground-frame body point moves with the link angle: d(X, Z)/dψ.
    pub fn turn_rate(&self, p: Point) -> Vector2<f64> {
        Vector2::new(-(p.y - self.height), p.x)
    }

    /// Pitch of unit `unit`, rad.
    pub fn unit_pitch(&self, unit: usize) -> f64 {
        self.link_angle + self.shape.units[unit].pitch_offset
    }

    /// Angle of link `joint` to the ground, rad (η_A of that joint).
    pub fn link_angle_of(&self, joint: usize) -> f64 {
        self.link_angle + self.shape.link_offsets[joint]
    }

    /// Unit `unit`'s first pivot and pivot step in the ground frame.
    pub fn pivot_line(&self, unit: usize) -> (Point, Vector2<f64>) {
        let shaped = &self.shape.units[unit];
        (self.map(shaped.first_pivot), self.rotate(shaped.pivot_step))
    }

    /// Unit `unit` as a placed body (for its key points).
    pub fn body(&self, unit: usize) -> UnitBody<'a> {
        let vehicle = self.shape.vehicle;
        UnitBody::new(
            &vehicle.units()[unit],
            self.map(self.shape.units[unit].first_pivot),
            self.unit_pitch(unit),
        )
    }

    /// Joint `joint`'s two hitches: o_A1 on the unit ahead, o_A2 on the unit behind.
    pub fn joint_hitches(&self, joint: usize) -> (Point, Point) {
        let offsets = &self.shape.vehicle.joints()[joint];
        (
            self.body(joint).rear_hitch(&offsets.front_unit_hitch),
            self.body(joint + 1).front_hitch(&offsets.rear_unit_hitch),
        )
    }
}
