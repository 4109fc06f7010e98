//! The chain of units as one rigid body, and what the ground does to each wheel.
//!
//! For fixed strokes every mechanism angle is fixed, so the whole chain is a rigid body
//! ([`ChainShape`]) with two in-plane coordinates that matter: the first link's angle ψ
//! (η_A of joint 0) and the height Z_A of joint 0's front hitch, placed at X = 0. Every
//! body point rotates about that hitch when ψ changes, which gives the pose derivatives
//! for free: d(X, Z)/dψ = (−(Z − Z_A), X).

use atv_kinematics::geometry::Point;
use atv_kinematics::{Arm, ArmKind, ChainPose, ChainShape, MechanismState, PitchedBar, TorsionBar};
use atv_numeric::{
    SafeguardedOptions, Sample, Stop, Stopped, bisect_sign_change, safeguarded_newton_1d,
};
use atv_terrain::{Flat, Ground};
use atv_vehicle::Vehicle;
use std::f64::consts::FRAC_PI_2;

/// A road wheel: unit and wheel index, both 0-based, front to back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct WheelId {
    /// Unit index, 0 = the first (front) unit.
    pub unit: usize,
    /// Wheel index within the unit, 0-based, front to back.
    pub wheel: usize,
}

/// One end of the first-link angles at which every arm can carry its wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LinkAngleBound {
    /// The first link's angle there, rad.
    pub link_angle: f64,
    /// The unit whose arms reach the vertical there, front = 0.
    pub unit: usize,
    /// That unit's pitch there, rad, nose-up positive.
    pub unit_pitch: f64,
}

/// The vehicle's constants the equilibrium needs, computed once per vehicle.
#[derive(Debug, Clone)]
pub(crate) struct Assembly<'a> {
    pub vehicle: &'a Vehicle,
    pub bars: Vec<TorsionBar>,
    /// Total weight, N.
    pub weight: f64,
    /// Radius of a road wheel's track envelope, m (r + h_t): on flat ground the height of
    /// a grounded wheel centre.
    pub envelope_radius: f64,
    /// The ground the wheels stand on ([`Flat::LEVEL`] unless a terrain is given).
    pub ground: &'a dyn Ground,
    /// Where every wheel centre rests when the ground is level everywhere (h + r + h_t;
    /// exactly r + h_t on flat ground): the solver's fast path, with no ground query.
    uniform_centre_height: Option<f64>,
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
    /// The unit is pitched so far up that this arm would pass the vertical to reach the
    /// ground: the pose is outside the model.
    PastVertical,
}

/// One wheel in one pose, with derivatives with respect to (ψ, Z_A).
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
    /// Wheel-centre height above where it would rest on the ground (0 when on the
    /// ground), m.
    pub lift: f64,
    /// How far below the stop's reach the pivot stands, in units of sin θ (> 0 penetrates).
    pub penetration: f64,
    pub pivot: Point,
    pub centre: Point,
}

/// A wheel resting on ground that is not level under it: the ground's slope there (the
/// centre-height slope dh/dx; a corner's is the circle's about it) and the arm angle's
/// (sin, cos) at the contact.
#[derive(Debug, Clone, Copy)]
struct Resting {
    slope: f64,
    sin: f64,
    cos: f64,
}

/// The rigid chain for one set of strokes: the mechanism and the chain's shape.
#[derive(Debug, Clone)]
pub(crate) struct Rigid<'a> {
    pub mechanism: Vec<MechanismState>,
    pub shape: ChainShape<'a>,
}

impl<'a> Assembly<'a> {
    pub fn new(vehicle: &'a Vehicle) -> Self {
        Self::on(vehicle, &Flat::LEVEL)
    }

    /// The vehicle's constants on `ground`.
    pub fn on(vehicle: &'a Vehicle, ground: &'a dyn Ground) -> Self {
        Assembly {
            vehicle,
            bars: vehicle.units().iter().map(TorsionBar::of).collect(),
            weight: vehicle.mass() * vehicle.gravity(),
            envelope_radius: vehicle.track().wheel_centre_height(),
            ground,
            uniform_centre_height: ground
                .uniform_height()
                .map(|height| height + vehicle.track().wheel_centre_height()),
        }
    }

    /// Where a road wheel's centre at `x` rests on the ground, m (r + h_t on flat ground).
    pub fn centre_height_at(&self, x: f64) -> f64 {
        match self.uniform_centre_height {
            Some(level) => level,
            None => self.ground.centre_height(x, self.envelope_radius),
        }
    }

    /// Where the centre of the wheel on an arm from a pivot at x = `pivot_x`, at arm angle
    /// `angle` from the ground, rests on the ground, m.
    pub fn centre_height_on_arm(&self, pivot_x: f64, arm_length: f64, angle: f64) -> f64 {
        match self.uniform_centre_height {
            Some(level) => level,
            None => self.centre_height_at(pivot_x - arm_length * angle.cos()),
        }
    }

    /// The centre height at which the wheel of a pivot at `pivot` meets the ground, m,
    /// for the arm law to take as its level: on a level stretch (always on flat ground)
    /// that level; elsewhere the level where the wheel's envelope, swung on its arm from
    /// the free angle towards the stop, first rests on the ground (found by secant steps on
    /// the arm angle, bisection where they stall), the free angle's level when it hangs
    /// clear, and the stop angle's
    /// when even at the stop it would cut into the ground. (The static solver's view of
    /// a profile; the track model, `crate::track`, has its own contacts.) Where the
    /// wheel rests on sloping ground or turns about a corner, with the [`Resting`] that
    /// says how that level moves with the pivot.
    fn wheel_level(
        &self,
        pitched: &PitchedBar,
        arm_length: f64,
        pivot: Point,
    ) -> (f64, Option<Resting>) {
        if let Some(level) = self.uniform_centre_height {
            return (level, None);
        }
        if let Some(level) = self.ground.level_centre_height(
            pivot.x - arm_length,
            pivot.x + arm_length,
            self.envelope_radius,
        ) {
            return (level, None);
        }
        let level_at = |(_, cos): (f64, f64)| self.centre_height_at(pivot.x - arm_length * cos);
        let clearance = |(sin, cos): (f64, f64)| pivot.y - arm_length * sin - level_at((sin, cos));
        // The level where the wheel rests at arm angle (sin, cos), with its slope.
        let resting = |(sin, cos): (f64, f64)| {
            let (level, slope) = self
                .ground
                .centre_height_and_slope(pivot.x - arm_length * cos, self.envelope_radius);
            (level, (slope != 0.0).then_some(Resting { slope, sin, cos }))
        };
        let free = pitched.free_sin_cos();
        let at_free = clearance(free);
        if at_free >= 0.0 {
            return (level_at(free), None);
        }
        let stop = pitched.stop_sin_cos();
        let at_stop = clearance(stop);
        if at_stop < 0.0 {
            return (level_at(stop), None);
        }
        let (stop_angle, free_angle) = pitched.angle_range();
        // Secant steps inside the bracket (clearance > 0 at the stop, < 0 free), to a
        // clearance of 1e-15 m (an arm angle within ~1e-14 rad, as the bisection's
        // width): ~6 evaluations of the ground under the wheel where bisection to 1e-14
        // rad took ~47, which made this most of a static solve on uneven ground. Where
        // they do not get there (a corner under the wheel), the bisection decides.
        if at_stop > 0.0 {
            let secant = |a: (f64, f64), b: (f64, f64)| (b.1 - a.1) / (b.0 - a.0);
            let mut last = (free_angle, at_free);
            let root = safeguarded_newton_1d(
                stop_angle,
                free_angle,
                Sample {
                    x: free_angle,
                    value: at_free,
                    slope: secant((stop_angle, at_stop), last),
                },
                &SafeguardedOptions {
                    value_tolerance: 1e-15,
                    width: 1e-14,
                    max_iterations: 30,
                },
                |angle: f64| {
                    let value = clearance(angle.sin_cos());
                    let slope = secant(last, (angle, value));
                    last = (angle, value);
                    Ok::<_, ()>((value, slope))
                },
            );
            if let Ok(root) = root
                && root.stopped != Stopped::Halvings
            {
                return resting(root.last.x.sin_cos());
            }
        }
        let contact = bisect_sign_change(
            stop_angle,
            free_angle,
            at_stop,
            Stop::Width(1e-14),
            true,
            |angle: f64| Ok::<f64, ()>(clearance(angle.sin_cos())),
        )
        .map_or(stop_angle, |bracket| bracket.midpoint());
        resting(contact.sin_cos())
    }

    pub fn unit_count(&self) -> usize {
        self.bars.len()
    }

    pub fn wheel_count(&self, unit: usize) -> usize {
        self.vehicle.units()[unit].road_wheels
    }

    /// Whether `id` is one of [`Self::end_wheels`].
    pub fn is_end_wheel(&self, id: WheelId) -> bool {
        id.wheel == 0 || id.wheel + 1 == self.wheel_count(id.unit)
    }

    /// The end wheels, two per unit: the only ones whose arms can reach the stop on a
    /// pitched unit (the pivots lie on a line, so the lowest is at an end).
    pub fn end_wheels(&self) -> impl Iterator<Item = WheelId> + '_ {
        (0..self.unit_count()).flat_map(move |unit| {
            [0, self.wheel_count(unit) - 1].map(move |wheel| WheelId { unit, wheel })
        })
    }

    /// The rigid chain with mechanism angles from `mechanism` (one state per joint).
    pub fn rigid(&self, mechanism: Vec<MechanismState>) -> Rigid<'a> {
        let angles: Vec<(f64, f64)> = mechanism.iter().map(MechanismState::angles).collect();
        Rigid {
            shape: ChainShape::new(self.vehicle, &angles),
            mechanism,
        }
    }

    /// The first-link angles (rad) for which every arm's free and stop angle stay within
    /// ±90° of the ground: (low, high), empty when low ≥ high. Outside it a unit may still
    /// stand if it is clear of the ground; inside it no arm can pass the vertical.
    pub fn reachable_link_angles(&self, shape: &ChainShape<'_>) -> (f64, f64) {
        let (low, high) = self.link_angle_bounds(shape);
        (low.link_angle, high.link_angle)
    }

    /// [`Self::reachable_link_angles`] with the unit that sets each end: at the low end
    /// (nose-down) that unit's arms on their stops reach −90° from the ground, at the high
    /// end (nose-up) its hanging arms reach +90°.
    pub fn link_angle_bounds(&self, shape: &ChainShape<'_>) -> (LinkAngleBound, LinkAngleBound) {
        let mut low = LinkAngleBound {
            link_angle: f64::NEG_INFINITY,
            unit: 0,
            unit_pitch: f64::NEG_INFINITY,
        };
        let mut high = LinkAngleBound {
            link_angle: f64::INFINITY,
            unit: 0,
            unit_pitch: f64::INFINITY,
        };
        for (index, (bar, unit)) in self.bars.iter().zip(shape.units()).enumerate() {
            let nose_up = FRAC_PI_2 - bar.free_angle;
            if nose_up - unit.pitch_offset < high.link_angle {
                high = LinkAngleBound {
                    link_angle: nose_up - unit.pitch_offset,
                    unit: index,
                    unit_pitch: nose_up,
                };
            }
            let nose_down = -FRAC_PI_2 - bar.stop_angle;
            if nose_down - unit.pitch_offset > low.link_angle {
                low = LinkAngleBound {
                    link_angle: nose_down - unit.pitch_offset,
                    unit: index,
                    unit_pitch: nose_down,
                };
            }
        }
        (low, high)
    }

    /// The chain at (ψ, Z_A); `None` where the model does not apply to a whole unit (an
    /// arm's stop angle at or beyond −90° from the ground, or a coordinate that is not a
    /// number). A wheel that would pass the vertical to reach the ground is reported by
    /// [`Self::unit_wheels`] as [`ArmMode::PastVertical`].
    pub fn pose<'s>(
        &self,
        shape: &'s ChainShape<'a>,
        link_angle: f64,
        hitch_height: f64,
    ) -> Option<ChainPose<'s, 'a>> {
        if !link_angle.is_finite() || !hitch_height.is_finite() {
            return None;
        }
        let pose = shape.place(link_angle, hitch_height);
        let reachable = self
            .bars
            .iter()
            .enumerate()
            .all(|(unit, bar)| bar.stop_arm_angle(pose.unit_pitch(unit)) > -FRAC_PI_2);
        reachable.then_some(pose)
    }

    /// Evaluates every wheel of `unit` in `pose`, front to back; `on_stop(wheel)` says
    /// whether a wheel is in the stop set.
    pub fn unit_wheels(
        &self,
        pose: &ChainPose<'_, '_>,
        unit: usize,
        on_stop: impl Fn(usize) -> bool,
        mut each: impl FnMut(usize, WheelEval),
    ) {
        let bar = &self.bars[unit];
        // The pose was checked by `Self::pose`, so the bar is within reach.
        let Some(pitched) = bar.pitched(pose.unit_pitch(unit)) else {
            return;
        };
        let (first_pivot, step) = pose.pivot_line(unit);
        for wheel in 0..self.wheel_count(unit) {
            let pivot = first_pivot + wheel as f64 * step;
            each(
                wheel,
                self.wheel_at(pose, &pitched, bar.arm_length, pivot, on_stop(wheel)),
            );
        }
    }

    /// One wheel whose pivot is at `pivot`, by the bar law of `pitched`.
    pub(crate) fn wheel_at(
        &self,
        pose: &ChainPose<'_, '_>,
        pitched: &PitchedBar,
        arm_length: f64,
        pivot: Point,
        on_stop: bool,
    ) -> WheelEval {
        // Pivot motion: rotation about joint 0's front hitch for ψ, translation for Z_A.
        let turn = pose.turn_rate(pivot);
        let dpivot_x = [turn.x, 0.0];
        let (level, resting) = self.wheel_level(pitched, arm_length, pivot);
        // The reach u = sin θ of the arm angle θ at which the wheel rests on the ground:
        // on level ground it moves with the pivot's height alone; where the ground under
        // it slopes by h′ (a ramp, or a corner the wheel turns about) the contact slides
        // along the ground as the pivot moves, and from p_z − L sin θ = h(p_x − L cos θ)
        // du = cos θ (dp_z − h′ dp_x) / (L (cos θ + h′ sin θ)).
        let dreach = match resting.map(|r| (r, arm_length * (r.cos + r.slope * r.sin))) {
            Some((r, across)) if across.is_finite() && across.abs() > 1e-9 * arm_length => {
                [r.cos * (turn.y - r.slope * turn.x) / across, r.cos / across]
            }
            // Level ground, or a wheel meeting the ground tangentially (no finite rate).
            _ => [turn.y / arm_length, 1.0 / arm_length],
        };
        let reach = (pivot.y - level) / arm_length;
        let penetration = pitched.stop_reach() - reach;
        let arm: Arm = pitched.arm(reach);
        let arm = if on_stop && arm.kind != ArmKind::PastVertical {
            pitched.at_stop()
        } else {
            arm
        };
        let mode = match (on_stop, arm.kind) {
            (_, ArmKind::PastVertical) => ArmMode::PastVertical,
            (true, _) => ArmMode::OnStop,
            (false, ArmKind::PastStop) => ArmMode::Penetrating,
            (false, ArmKind::Free) => ArmMode::Free,
            (false, ArmKind::Loaded) => ArmMode::Loaded,
        };
        // dθ/dψ = ∂θ/∂η · 1 + ∂θ/∂u · du/dψ (every unit pitches with ψ), dθ/dZ through u.
        let dangle = [
            arm.dangle.0 + arm.dangle.1 * dreach[0],
            arm.dangle.1 * dreach[1],
        ];
        let dload = [
            arm.dload.0 + arm.dload.1 * dreach[0],
            arm.dload.1 * dreach[1],
        ];
        let centre = Point::new(
            pivot.x - arm_length * arm.cos,
            pivot.y - arm_length * arm.sin,
        );
        let dx = [
            dpivot_x[0] + arm_length * arm.sin * dangle[0],
            dpivot_x[1] + arm_length * arm.sin * dangle[1],
        ];
        WheelEval {
            mode,
            arm_angle: arm.angle,
            spring_load: arm.load,
            dload,
            x: centre.x,
            dx,
            lift: centre.y - level,
            penetration,
            pivot,
            centre,
        }
    }

    /// Centre of mass of `unit` and its X derivative with respect to ψ.
    pub fn centre_of_mass(&self, pose: &ChainPose<'_, '_>, unit: usize) -> (Point, f64) {
        let centre = pose.body(unit).centre_of_mass();
        (centre, pose.turn_rate(centre).x)
    }
}
