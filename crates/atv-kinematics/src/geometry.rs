//! Where the points of a unit are for a given pitch and arm angles (Table 2, docs/model.md, "Conventions").
//!
//! A unit's rigid body is its pivot line p_1 … p_n, pitched η nose-up. Points on the body
//! are given by distance and angle from a pivot: ahead of the first pivot (sprocket, front
//! hitch) at angle β + η from the forward axis, behind a pivot (centre of mass from the
//! first, idler and rear hitch from the last) at β − η from the backward axis. Road-wheel
//! centres hang from their pivots on arms at θ from the ground.
//!
//! Points are [`Point`]s in a ground-aligned frame: `x` forward, `y` up (the paper's Z).

use atv_vehicle::{BodyOffset, Track, Unit, Vehicle};

use crate::chain::hitch_offsets;
use nalgebra::{Point2, Vector2};

/// A point in the X–Z plane: `x` forward, `y` up, metres.
pub type Point = Point2<f64>;

/// Wheel centres closer than this (m) to the lowest one count as on the ground.
pub const GROUND_TOLERANCE: f64 = 1e-7;

/// A point `offset` ahead of `from` on a body pitched `pitch`.
fn ahead(from: Point, offset: &BodyOffset, pitch: f64) -> Point {
    let angle = offset.angle + pitch;
    from + offset.distance * Vector2::new(angle.cos(), angle.sin())
}

/// A point `offset` behind `from` on a body pitched `pitch`.
fn behind(from: Point, offset: &BodyOffset, pitch: f64) -> Point {
    let angle = offset.angle - pitch;
    from + offset.distance * Vector2::new(-angle.cos(), angle.sin())
}

/// A unit body placed in the plane: its first pivot and its pitch.
#[derive(Debug, Clone, Copy)]
pub struct UnitBody<'a> {
    unit: &'a Unit,
    first_pivot: Point,
    pitch: f64,
}

impl<'a> UnitBody<'a> {
    /// The body with its first pivot at `first_pivot`, pitched `pitch` (rad) nose-up.
    pub fn new(unit: &'a Unit, first_pivot: Point, pitch: f64) -> Self {
        UnitBody {
            unit,
            first_pivot,
            pitch,
        }
    }

    /// The body placed as Table 2 does: origin at the first wheel centre o_i1, whose arm
    /// is at `first_arm_angle` from the ground.
    pub fn from_first_wheel(unit: &'a Unit, pitch: f64, first_arm_angle: f64) -> Self {
        let arm = unit.suspension.arm_length;
        let pivot = Point::new(arm * first_arm_angle.cos(), arm * first_arm_angle.sin());
        UnitBody::new(unit, pivot, pitch)
    }

    /// The body placed so that its rear hitch (at `offset`, behind the last pivot) is at
    /// `hitch`, pitched `pitch`: how a chain hangs the unit ahead of a joint on its link.
    pub fn with_rear_hitch_at(
        unit: &'a Unit,
        offset: &BodyOffset,
        hitch: Point,
        pitch: f64,
    ) -> Self {
        let at_origin = UnitBody::new(unit, Point::origin(), pitch).rear_hitch(offset);
        UnitBody::new(unit, hitch - at_origin.coords, pitch)
    }

    /// The body placed so that its front hitch (at `offset`, ahead of the first pivot) is
    /// at `hitch`, pitched `pitch`: the unit behind a joint, hung on the link's far end.
    pub fn with_front_hitch_at(
        unit: &'a Unit,
        offset: &BodyOffset,
        hitch: Point,
        pitch: f64,
    ) -> Self {
        let at_origin = UnitBody::new(unit, Point::origin(), pitch).front_hitch(offset);
        UnitBody::new(unit, hitch - at_origin.coords, pitch)
    }

    /// The first pivot p_i1.
    pub fn first_pivot(&self) -> Point {
        self.first_pivot
    }

    /// The unit.
    pub fn unit(&self) -> &'a Unit {
        self.unit
    }

    /// Pitch η, rad.
    pub fn pitch(&self) -> f64 {
        self.pitch
    }

    /// Pivot of wheel `index` (0-based, front to back): p_ik.
    pub fn pivot(&self, index: usize) -> Point {
        let along = self.unit.pivot_pitch() * index as f64;
        self.first_pivot - along * Vector2::new(self.pitch.cos(), self.pitch.sin())
    }

    /// The last pivot p_in.
    pub fn last_pivot(&self) -> Point {
        self.pivot(self.unit.road_wheels - 1)
    }

    /// Centre of wheel `index` with its arm at `arm_angle` from the ground: o_ik.
    pub fn wheel_centre(&self, index: usize, arm_angle: f64) -> Point {
        let arm = self.unit.suspension.arm_length;
        self.pivot(index) - arm * Vector2::new(arm_angle.cos(), arm_angle.sin())
    }

    /// Drive-sprocket centre o_si, ahead of the first pivot.
    pub fn sprocket(&self) -> Point {
        ahead(self.first_pivot, &self.unit.sprocket, self.pitch)
    }

    /// Idler centre o_Ii, behind the last pivot.
    pub fn idler(&self) -> Point {
        behind(self.last_pivot(), &self.unit.idler, self.pitch)
    }

    /// Centre of mass o_i, behind the first pivot.
    pub fn centre_of_mass(&self) -> Point {
        behind(self.first_pivot, &self.unit.centre_of_mass, self.pitch)
    }

    /// A hitch ahead of the first pivot (o_A2 of the joint ahead of this unit).
    pub fn front_hitch(&self, offset: &BodyOffset) -> Point {
        ahead(self.first_pivot, offset, self.pitch)
    }

    /// A hitch behind the last pivot (o_A1 of the joint behind this unit).
    pub fn rear_hitch(&self, offset: &BodyOffset) -> Point {
        behind(self.last_pivot(), offset, self.pitch)
    }
}

/// Track–ground contact length, m: the X distance between the first and the last grounded
/// wheel centre, given the grounded centres' X front to back (0 with fewer than two).
/// The one definition every layer uses (docs/model.md, "Conventions": stop wheels count as grounded).
pub fn contact_length(grounded_centre_xs: impl IntoIterator<Item = f64>) -> f64 {
    let mut xs = grounded_centre_xs.into_iter();
    match xs.next() {
        Some(first) => xs.last().map_or(0.0, |last| first - last),
        None => 0.0,
    }
}

/// The key points of one unit standing on flat ground, with heights above it.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitKeyPoints {
    /// Pitch η, rad.
    pub pitch: f64,
    /// Arm angles from the ground, rad, front to back.
    pub arm_angles: Vec<f64>,
    /// Pivots p_ik, front to back.
    pub pivots: Vec<Point>,
    /// Road-wheel centres o_ik, front to back.
    pub wheel_centres: Vec<Point>,
    /// Drive-sprocket centre.
    pub sprocket: Point,
    /// Idler centre.
    pub idler: Point,
    /// Centre of mass.
    pub centre_of_mass: Point,
    /// Hitch to the unit ahead (o_A2 of the joint ahead); `None` on the first unit.
    pub front_hitch: Option<Point>,
    /// Hitch to the unit behind (o_A1 of the joint behind); `None` on the last unit.
    pub rear_hitch: Option<Point>,
    /// Height of the ground in this frame, m: the lowest wheel centre less r + h_t.
    pub ground: f64,
}

impl UnitKeyPoints {
    /// Key points of unit `index` (0-based, front to back) at `pitch` with the given arm
    /// angles (one per wheel, front to back; missing ones hang at the unit's free angle),
    /// in Table 2's frame (origin at the first wheel centre). The ground is put under the
    /// lowest wheel.
    pub fn new(vehicle: &Vehicle, index: usize, pitch: f64, arm_angles: &[f64]) -> Self {
        let unit = &vehicle.units()[index];
        let (front_offset, rear_offset) = hitch_offsets(vehicle, index);
        let free = unit.suspension.free_arm_angle + pitch;
        let arm_angles: Vec<f64> = (0..unit.road_wheels)
            .map(|index| arm_angles.get(index).copied().unwrap_or(free))
            .collect();
        let body = UnitBody::from_first_wheel(unit, pitch, arm_angles[0]);
        let wheel_centres: Vec<Point> = arm_angles
            .iter()
            .enumerate()
            .map(|(index, &angle)| body.wheel_centre(index, angle))
            .collect();
        let lowest = wheel_centres
            .iter()
            .map(|c| c.y)
            .fold(f64::INFINITY, f64::min);
        UnitKeyPoints {
            pitch,
            pivots: (0..unit.road_wheels)
                .map(|index| body.pivot(index))
                .collect(),
            sprocket: body.sprocket(),
            idler: body.idler(),
            centre_of_mass: body.centre_of_mass(),
            front_hitch: front_offset.map(|offset| body.front_hitch(offset)),
            rear_hitch: rear_offset.map(|offset| body.rear_hitch(offset)),
            ground: lowest - vehicle.track().wheel_centre_height(),
            wheel_centres,
            arm_angles,
        }
    }

    /// Height of a point above the ground, m.
    pub fn height(&self, point: &Point) -> f64 {
        point.y - self.ground
    }

    /// Whether wheel `index` is on the ground (within [`GROUND_TOLERANCE`]).
    pub fn is_grounded(&self, index: usize, track: &Track) -> bool {
        let centre_height = self.height(&self.wheel_centres[index]);
        (centre_height - track.wheel_centre_height()).abs() <= GROUND_TOLERANCE
    }

    /// Track–ground contact length, m ([`contact_length`] of the grounded wheels).
    pub fn contact_length(&self, track: &Track) -> f64 {
        contact_length(
            (0..self.wheel_centres.len())
                .filter(|&index| self.is_grounded(index, track))
                .map(|index| self.wheel_centres[index].x),
        )
    }
}
