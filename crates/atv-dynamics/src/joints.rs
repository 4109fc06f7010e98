//! What each joint carries: the one law for statics and driving.
//!
//! Cut the chain at joint k. The units ahead (0 … k) are held by the joint with a force
//! (F_Ax, F_Az) at o_A1 and the front cylinder's pitch moment M_A1 about it; the units
//! behind (k + 1 … N − 1) by the opposite force at o_A2 and the rear cylinder's M_A2.
//! Each side's external loads fix them:
//!
//! - weight −m g and inertia −m a at each centre of mass,
//! - wheel loads 2q upward at the wheel centres' X (two track sides),
//! - net ground traction 2(F_J − F_f) forward at ground level (Z = 0).
//!
//! F_Ax = Σ_ahead (m a − 2(F_J − F_f)) (< 0: the units ahead pull, > 0: those behind push),
//! F_Az = Σ_ahead (2Σq − m g) (> 0: load is transferred forward), M_A1 = the nose-up moment
//! the joint must give the units ahead about o_A1, M_A2 the nose-down moment it gives the
//! units behind about o_A2. A massless rigid link balances them:
//! M_A1 − M_A2 = l_A (F_Az cos η_A + F_Ax sin η_A). At rest (a = 0, no traction) these are
//! the paper's Section 4.3 loads; driving, Section 5.

use atv_kinematics::geometry::Point;
use atv_vehicle::Vehicle;

use crate::statics::UnitAttitude;

/// The longitudinal ground force on one unit, per track side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitForces {
    /// Traction less external resistance, F_J − F_f, N per track side (0 at rest).
    pub net_traction: f64,
}

/// The forces and pitch moments one joint carries.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointLoads {
    /// Longitudinal force on the units ahead, N (F_Ax; < 0 they pull, > 0 they are pushed).
    pub force_x: f64,
    /// Vertical force on the units ahead, N (F_Az; > 0: the units behind transfer load
    /// forward).
    pub force_z: f64,
    /// Nose-up moment the mechanism applies to the unit ahead about o_A1, N·m (M_A1).
    pub pitch_moment_front: f64,
    /// Nose-down moment the mechanism applies to the unit behind about o_A2, N·m (M_A2).
    pub pitch_moment_rear: f64,
}

impl JointLoads {
    /// M_A1 − M_A2 − l_A (F_Az cos η_A + F_Ax sin η_A), N·m: zero for a massless link of
    /// length `link_length` (m) at angle `link_angle` (rad).
    pub fn link_balance(&self, link_length: f64, link_angle: f64) -> f64 {
        self.pitch_moment_front
            - self.pitch_moment_rear
            - link_length * (self.force_z * link_angle.cos() + self.force_x * link_angle.sin())
    }

    /// The link force's component across the link, N: zero when the cylinders float
    /// (a pin-ended link carries force only along its axis).
    pub fn across_link(&self, link_angle: f64) -> f64 {
        self.force_z * link_angle.cos() + self.force_x * link_angle.sin()
    }
}

/// External loads of a set of units, as a force and a moment about the origin.
#[derive(Debug, Clone, Copy, Default)]
struct Wrench {
    x: f64,
    z: f64,
    /// Nose-up moment about (0, 0), N·m.
    moment: f64,
}

impl Wrench {
    fn add(self, other: Wrench) -> Wrench {
        Wrench {
            x: self.x + other.x,
            z: self.z + other.z,
            moment: self.moment + other.moment,
        }
    }

    /// Nose-up moment about `point`.
    fn moment_about(&self, point: Point) -> f64 {
        self.moment - (point.x * self.z - point.y * self.x)
    }
}

fn unit_wrench(mass: f64, gravity: f64, unit: &UnitAttitude, net_traction: f64, a: f64) -> Wrench {
    let com = unit.centre_of_mass;
    if !unit.ground_forces.is_empty() {
        // The terrain's track model: every ground force with its point and direction.
        let (mut x, mut z, mut moment) = (0.0, 0.0, 0.0);
        for (point, (fx, fz)) in &unit.ground_forces {
            x += 2.0 * fx;
            z += 2.0 * fz;
            moment += 2.0 * (point.x * fz - point.y * fx);
        }
        return Wrench {
            x: x - mass * a,
            z: z - mass * gravity,
            moment: moment - mass * gravity * com.x + mass * a * com.y,
        };
    }
    // r × F = x F_z − z F_x: wheels push up at their X; the weight pulls down at the
    // centre of mass, where inertia −m a also acts; traction acts at Z = 0 (no moment
    // about a ground point).
    let wheels: f64 = unit
        .wheels
        .iter()
        .map(|w| 2.0 * w.load * w.contact_point.x)
        .sum();
    Wrench {
        x: 2.0 * net_traction - mass * a,
        z: 2.0 * unit.track_load - mass * gravity,
        moment: wheels - mass * gravity * com.x + mass * a * com.y,
    }
}

/// The loads of every joint (front to back) from the units' attitudes, each joint's
/// hitches (o_A1, o_A2), each unit's net traction and the acceleration (m/s²).
pub fn joint_loads(
    vehicle: &Vehicle,
    units: &[UnitAttitude],
    hitches: &[(Point, Point)],
    forces: &[UnitForces],
    acceleration: f64,
) -> Vec<JointLoads> {
    let gravity = vehicle.gravity();
    let wrenches: Vec<Wrench> = units
        .iter()
        .zip(vehicle.units())
        .zip(forces)
        .map(|((unit, data), force)| {
            unit_wrench(data.mass, gravity, unit, force.net_traction, acceleration)
        })
        .collect();
    let mut ahead = Wrench::default();
    hitches
        .iter()
        .enumerate()
        .map(|(k, &(front_hitch, rear_hitch))| {
            ahead = ahead.add(wrenches[k]);
            // Summed afresh rather than as total − ahead, which would lose digits when
            // the two sides nearly cancel.
            let behind = wrenches[k + 1..]
                .iter()
                .fold(Wrench::default(), |s, w| s.add(*w));
            JointLoads {
                force_x: -ahead.x,
                force_z: ahead.z,
                pitch_moment_front: -ahead.moment_about(front_hitch),
                pitch_moment_rear: behind.moment_about(rear_hitch),
            }
        })
        .collect()
}
