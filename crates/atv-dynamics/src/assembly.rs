//! The two units and the link as one rigid body, and what the ground does to each wheel.
//!
//! For fixed strokes the mechanism angles η_A1, η_A2 are fixed, so the whole vehicle is a
//! rigid body with two in-plane coordinates that matter: the link angle η_A and the height
//! Z_A of the front hitch o_A1 (placed at X = 0). Every body point rotates about o_A1 when
//! η_A changes, which gives the pose derivatives for free: d(X, Z)/dη_A = (−(Z − Z_A), X).

use atv_kinematics::TorsionBar;
use atv_kinematics::geometry::{Point, UnitBody, UnitRole};
use atv_vehicle::Vehicle;
use nalgebra::Vector2;
use std::f64::consts::FRAC_PI_2;

/// A road wheel: unit (0 front, 1 rear) and wheel index (0-based, front to back).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct WheelId {
    /// 0 for the front unit, 1 for the rear.
    pub unit: usize,
    /// 0-based, front to back.
    pub wheel: usize,
}

/// The vehicle's constants the equilibrium needs, computed once per vehicle.
#[derive(Debug, Clone)]
pub(crate) struct Assembly<'a> {
    pub vehicle: &'a Vehicle,
    pub bars: [TorsionBar; 2],
    /// Total weight, N.
    pub weight: f64,
    /// Height of a grounded wheel centre, m (r + h_t).
    pub centre_height: f64,
}

/// The rigid vehicle at one (η_A, Z_A).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pose<'a> {
    pub link_angle: f64,
    pub hitch_height: f64,
    pub pitches: [f64; 2],
    pub bodies: [UnitBody<'a>; 2],
    pub hitches: [Point; 2],
    /// Per unit, what every wheel evaluation needs, computed once per pose: the step
    /// from one pivot to the next, and sin of the free and stop arm angles.
    pivot_step: [Vector2<f64>; 2],
    free_reach: [f64; 2],
    free_cos: [f64; 2],
    stop_reach: [f64; 2],
    stop_cos: [f64; 2],
    /// Bar load at the stop and its η_A derivative, the same for every wheel of a unit.
    stop_load: [(f64, f64); 2],
}

/// How a wheel's arm is treated in one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ArmMode {
    /// Hanging free, no load.
    Free,
    /// On the ground, carried by the bar.
    Loaded,
    /// Not in the stop set but its arm would pass the stop: held at the stop with the
    /// bar's load there (the active-set search then adds it).
    Penetrating,
    /// In the stop set: at the stop, load = bar + stop reaction.
    OnStop,
}

/// One wheel in one pose, with derivatives with respect to (η_A, Z_A).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelEval {
    pub mode: ArmMode,
    pub arm_angle: f64,
    /// Bar load (without any stop reaction), N.
    pub spring_load: f64,
    pub dload: [f64; 2],
    /// Wheel-centre X, m.
    pub x: f64,
    pub dx: [f64; 2],
    /// Wheel-centre height above the ground minus r + h_t (0 when on the ground), m.
    pub lift: f64,
    /// How far below the stop's reach the pivot stands, in units of sin θ (> 0 penetrates).
    pub penetration: f64,
    pub pivot: Point,
    pub centre: Point,
}

impl<'a> Assembly<'a> {
    pub fn new(vehicle: &'a Vehicle) -> Self {
        Assembly {
            vehicle,
            bars: [
                TorsionBar::of(vehicle.front()),
                TorsionBar::of(vehicle.rear()),
            ],
            weight: vehicle.mass() * vehicle.gravity(),
            centre_height: vehicle.track().wheel_centre_height(),
        }
    }

    pub fn wheel_count(&self, unit: usize) -> usize {
        self.vehicle.units()[unit].road_wheels
    }

    pub fn wheels(&self) -> impl Iterator<Item = WheelId> + '_ {
        (0..2).flat_map(move |unit| {
            (0..self.wheel_count(unit)).map(move |wheel| WheelId { unit, wheel })
        })
    }

    /// The end wheels: the only ones whose arms can reach the stop on a pitched unit
    /// (the pivots lie on a line, so the lowest is at an end).
    pub fn end_wheels(&self) -> [WheelId; 4] {
        let last = |unit| self.wheel_count(unit) - 1;
        [
            WheelId { unit: 0, wheel: 0 },
            WheelId {
                unit: 0,
                wheel: last(0),
            },
            WheelId { unit: 1, wheel: 0 },
            WheelId {
                unit: 1,
                wheel: last(1),
            },
        ]
    }

    /// The link angles (rad) for which every arm's free and stop angle stay within ±90°
    /// of the ground: (low, high), empty when low ≥ high.
    pub fn reachable_link_angles(&self, angles: [f64; 2]) -> (f64, f64) {
        let offsets = [angles[0], -angles[1]];
        let mut low = f64::NEG_INFINITY;
        let mut high = f64::INFINITY;
        for (bar, offset) in self.bars.iter().zip(offsets) {
            high = high.min(FRAC_PI_2 - bar.free_angle - offset);
            low = low.max(-FRAC_PI_2 - bar.stop_angle - offset);
        }
        (low, high)
    }

    /// The pose for mechanism angles `angles` = (η_A1, η_A2), so that the unit pitches are
    /// η1 = η_A + η_A1 and η2 = η_A − η_A2; `None` where the model does not apply (an
    /// arm's free or stop angle beyond ±90° from the ground).
    pub fn pose(&self, angles: [f64; 2], link_angle: f64, hitch_height: f64) -> Option<Pose<'a>> {
        let pitches = [link_angle + angles[0], link_angle - angles[1]];
        let reachable = (0..2).all(|i| {
            let bar = &self.bars[i];
            bar.free_arm_angle(pitches[i]) < FRAC_PI_2
                && bar.stop_arm_angle(pitches[i]) > -FRAC_PI_2
        });
        if !reachable || !link_angle.is_finite() || !hitch_height.is_finite() {
            return None;
        }
        let joint = self.vehicle.joint();
        let front_hitch = Point::new(0.0, hitch_height);
        let rear_hitch =
            front_hitch - joint.link_length * Vector2::new(link_angle.cos(), link_angle.sin());
        let bodies = [
            UnitBody::with_hitch_at(
                self.vehicle.front(),
                UnitRole::Front,
                &joint.front_unit_hitch,
                front_hitch,
                pitches[0],
            ),
            UnitBody::with_hitch_at(
                self.vehicle.rear(),
                UnitRole::Rear,
                &joint.rear_unit_hitch,
                rear_hitch,
                pitches[1],
            ),
        ];
        let pivot_step = [0, 1].map(|i| {
            let unit = &self.vehicle.units()[i];
            -unit.pivot_pitch() * Vector2::new(pitches[i].cos(), pitches[i].sin())
        });
        Some(Pose {
            link_angle,
            hitch_height,
            pitches,
            bodies,
            hitches: [front_hitch, rear_hitch],
            pivot_step,
            free_reach: [0, 1].map(|i| self.bars[i].free_arm_angle(pitches[i]).sin()),
            free_cos: [0, 1].map(|i| self.bars[i].free_arm_angle(pitches[i]).cos()),
            stop_reach: [0, 1].map(|i| self.bars[i].stop_arm_angle(pitches[i]).sin()),
            stop_cos: [0, 1].map(|i| self.bars[i].stop_arm_angle(pitches[i]).cos()),
            stop_load: [0, 1].map(|i| {
                let bar = &self.bars[i];
                let angle = bar.stop_arm_angle(pitches[i]);
                let (sin, cos) = angle.sin_cos();
                let load = bar.load(pitches[i], angle);
                // At the stop the arm turns with the body, so only cos θ changes with η_A.
                let dload = bar.stiffness * (bar.free_angle - bar.stop_angle) * sin
                    / (bar.arm_length * cos * cos);
                (load, dload)
            }),
        })
    }

    /// Evaluates one wheel; `on_stop` says whether it is in the stop set.
    pub fn wheel(&self, pose: &Pose<'_>, id: WheelId, on_stop: bool) -> WheelEval {
        let bar = &self.bars[id.unit];
        let pitch = pose.pitches[id.unit];
        let arm = bar.arm_length;
        let pivot = pose.bodies[id.unit].first_pivot() + id.wheel as f64 * pose.pivot_step[id.unit];
        // Pivot motion: rotation about o_A1 for η_A, translation for Z_A.
        let dpivot_z = [pivot.x, 1.0];
        let dpivot_x = [-(pivot.y - pose.hitch_height), 0.0];
        let reach = (pivot.y - self.centre_height) / arm;
        let free = bar.free_arm_angle(pitch);
        let u = id.unit;
        let penetration = pose.stop_reach[u] - reach;

        // Per-unit trigonometry comes from the pose; a loaded arm needs one asin, and its
        // cosine follows from sin θ = reach.
        let (mode, arm_angle, sin, cos, spring_load, dload, dangle) =
            if on_stop || penetration > 0.0 {
                // At the stop the arm turns with the body: dθ/dη_A = 1.
                let (load, dload_deta) = pose.stop_load[u];
                let mode = if on_stop {
                    ArmMode::OnStop
                } else {
                    ArmMode::Penetrating
                };
                let angle = bar.stop_arm_angle(pitch);
                (
                    mode,
                    angle,
                    pose.stop_reach[u],
                    pose.stop_cos[u],
                    load,
                    [dload_deta, 0.0],
                    [1.0, 0.0],
                )
            } else if reach >= pose.free_reach[u] {
                (
                    ArmMode::Free,
                    free,
                    pose.free_reach[u],
                    pose.free_cos[u],
                    0.0,
                    [0.0, 0.0],
                    [1.0, 0.0],
                )
            } else {
                let angle = reach.asin();
                let cos = (1.0 - reach * reach).sqrt();
                let load = bar.stiffness * (free - angle) / (arm * cos);
                let dangle = [dpivot_z[0] / (arm * cos), dpivot_z[1] / (arm * cos)];
                // q = k (θ0 + η − θ) / (r_b cos θ): explicit in η, and through θ.
                let dq_dtheta = bar.stiffness * (-cos + (free - angle) * reach) / (arm * cos * cos);
                let dq_dpitch = bar.stiffness / (arm * cos);
                let dload = [dq_dpitch + dq_dtheta * dangle[0], dq_dtheta * dangle[1]];
                (ArmMode::Loaded, angle, reach, cos, load, dload, dangle)
            };
        let centre = Point::new(pivot.x - arm * cos, pivot.y - arm * sin);
        let dx = [
            dpivot_x[0] + arm * sin * dangle[0],
            dpivot_x[1] + arm * sin * dangle[1],
        ];
        WheelEval {
            mode,
            arm_angle,
            spring_load,
            dload,
            x: centre.x,
            dx,
            lift: centre.y - self.centre_height,
            penetration,
            pivot,
            centre,
        }
    }

    /// Centre of mass of unit `unit` and its X derivative with respect to η_A.
    pub fn centre_of_mass(&self, pose: &Pose<'_>, unit: usize) -> (Point, f64) {
        let centre = pose.bodies[unit].centre_of_mass();
        (centre, -(centre.y - pose.hitch_height))
    }
}
