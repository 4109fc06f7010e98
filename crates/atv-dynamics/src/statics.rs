//! Static pitch attitude for given cylinder strokes (paper Section 4.3, docs/model.md, "Static attitude").
//!
//! With every stroke set the chain of units is one rigid body (see
//! [`atv_kinematics::chain`]), whatever the number of units. Unknowns: the first link's
//! angle ψ (η_A of joint 0), the height Z_A of joint 0's front hitch and one stop reaction
//! λ per wheel on its bump stop. Equations: total vertical force, total pitch moment, and one
//! "on the ground at the stop angle" condition per stop wheel. Which wheels sit on their
//! stops (the active set) is searched: Newton for a set, then add a wheel whose arm would
//! pass its stop, drop a stop pulling the wheel down (λ < 0); if that does not settle
//! from the warm or cold start (or, on ground that is not level, one turned by the
//! ground's pitch), a bracketed search on ψ alone (the height follows from the force
//! balance, which is monotone in it), then for more than two units the cold start with
//! each unit level in turn, then every set of at most two end wheels (two per unit) from
//! every cold start, and last a scan of every reachable ψ. An equilibrium is accepted
//! only where the potential energy has a minimum (not a chain balanced upright on one
//! wheel), and refused as an answer when it puts a rigid part of a unit below the ground
//! ([`SolveError::BelowGround`]).

use std::f64::consts::FRAC_PI_2;

use atv_kinematics::geometry::{Point, contact_length};
use atv_kinematics::mechanism::cylinder_eyes;
use atv_kinematics::{
    ChainPose, CylinderEyes, CylinderSide, KinematicsError, MechanismState, PitchDirection,
};
use atv_numeric::{
    Evaluation, NewtonOptions, SafeguardedOptions, Sample, Side, Stop, Termination, bisect,
    damped_newton, grid, safeguarded_newton_1d,
};
use atv_terrain::{Flat, Ground};
use atv_vehicle::{Joint, Vehicle};
use thiserror::Error;

use crate::assembly::{ArmMode, Assembly, Rigid, WheelEval, WheelId};
use crate::joints::{JointLoads, UnitForces, joint_loads};

/// Most wheels on their stops at once. A third would make the rigid-stop problem
/// statically indeterminate.
pub const MAX_STOPS: usize = 2;
pub(crate) const DIM: usize = 2 + MAX_STOPS;
const MAX_NEWTON_ITERATIONS: usize = 60;
const MAX_ACTIVE_SET_ROUNDS: usize = 8;
/// Converged when every scaled residual is below this (force / W, moment / (W l_p),
/// contact / r_b).
const TOLERANCE: f64 = 1e-13;
/// A Newton run that stalls below this is accepted (round-off in the sums).
const ACCEPTABLE: f64 = 1e-12;
/// The same for Newton polishing a bisected root in the last-resort scan.
const POLISH_ACCEPTABLE: f64 = 1e-10;
/// An arm this far past its stop (in units of sin θ) counts as passing it.
const PENETRATION_TOLERANCE: f64 = 1e-12;
/// During the active-set search, an iterate that pushes a wheel this far past its stop
/// (in units of sin θ, about 1°) ends the Newton run so the wheel joins the set at once.
const EARLY_PENETRATION: f64 = 0.02;
/// A stop reaction this negative (relative to the weight) counts as pulling.
const REACTION_TOLERANCE: f64 = 1e-10;

/// Final residuals of a solve, in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Residuals {
    /// Vertical force imbalance, N.
    pub force: f64,
    /// Pitch moment imbalance, N·m.
    pub moment: f64,
    /// Largest distance of a stop wheel from the ground, m (0 without stops).
    pub contact: f64,
}

impl std::fmt::Display for Residuals {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "force {:.3e} N, moment {:.3e} N·m, contact {:.3e} m",
            self.force, self.moment, self.contact
        )
    }
}

/// Why no attitude could be given.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SolveError {
    /// A stroke outside its cylinder's range.
    #[error(transparent)]
    Stroke(#[from] KinematicsError),
    /// No equilibrium was found; the best residual reached is attached.
    #[error(
        "no static equilibrium for stroke changes {} mm (chain order: joint 1 front, joint 1 rear, …): {reason}; best residual: {residuals}",
        show_mm(stroke_changes)
    )]
    NoEquilibrium {
        /// The stroke changes, m, one per cylinder in chain order.
        stroke_changes: Vec<f64>,
        /// What failed.
        reason: NoEquilibriumReason,
        /// The smallest residual any attempt reached.
        residuals: Residuals,
    },
    /// The chain tips until a unit's road-wheel arms would pass the vertical: the
    /// trailing-arm suspension cannot carry it there, so the model has no attitude (the
    /// vehicle would come to rest on its hull or topple). The pitch moment has one sign
    /// over every attitude in which all arms can carry their wheels.
    #[error(
        "at stroke changes {} mm the vehicle cannot stand on its road wheels: it tips until units[{unit}] \
         pitches past {:.2}° {}, where its {} road-wheel arms would pass the vertical and no trailing arm can \
         carry a wheel",
        show_mm(stroke_changes),
        pitch_limit.abs().to_degrees(),
        if *pitch_limit >= 0.0 { "nose-up" } else { "nose-down" },
        if *free_arms { "hanging" } else { "stopped" }
    )]
    CannotStand {
        /// The stroke changes, m, one per cylinder in chain order.
        stroke_changes: Vec<f64>,
        /// The unit whose arms reach the vertical first, front = 0.
        unit: usize,
        /// Its pitch there, rad, nose-up positive.
        pitch_limit: f64,
        /// Whether its free (hanging) arms reach the vertical (the unit tips nose-up);
        /// otherwise the arms on their bump stops do (nose-down).
        free_arms: bool,
    },
    /// The equilibrium puts a rigid part below the ground: not a physical answer.
    #[error(
        "at stroke changes {} mm the vehicle would rest with its {point} {:.2} mm below the ground: no physical attitude",
        show_mm(stroke_changes), -height * 1e3
    )]
    BelowGround {
        /// The stroke changes, m, one per cylinder in chain order.
        stroke_changes: Vec<f64>,
        /// Which point, e.g. `units[0] rear hitch`.
        point: String,
        /// Its height, m (< 0).
        height: f64,
    },
}

fn show_mm(changes: &[f64]) -> String {
    changes
        .iter()
        .map(|c| format!("{:.3}", c * 1e3))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// How far below the ground (m) a rigid point may sit before the attitude is refused:
/// round-off only.
const GROUND_CLEARANCE: f64 = 1e-9;

/// Why the static solver found no equilibrium ([`SolveError::NoEquilibrium`]). The first
/// two carry the first-link angles (rad) between which every arm stays within ±90° of the
/// ground, the attitudes the trailing-arm model can carry; the others are the terrain's.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NoEquilibriumReason {
    /// Neither Newton on any stop set from any start nor the bracketed search converged.
    NotConverged {
        /// Smallest such first-link angle, rad.
        min_link_angle: f64,
        /// Largest, rad.
        max_link_angle: f64,
    },
    /// Every attitude tried puts a suspension arm past the vertical where it would have to
    /// carry a wheel.
    ArmPastVertical {
        /// Smallest such first-link angle, rad.
        min_link_angle: f64,
        /// Largest, rad.
        max_link_angle: f64,
    },
    /// On a terrain, the track model's Newton (contacts on corners, spans and envelopes)
    /// did not converge from any start.
    TrackModel {
        /// The smallest scaled residual it reached (force / W, moment / (W l_p), …).
        norm: f64,
    },
    /// On a terrain, more contacts held as unknowns of the pose (pressed spans, sprocket,
    /// idler, wheels on stops) than the track model takes would bear at once.
    TooManyRigidContacts,
}

impl std::fmt::Display for NoEquilibriumReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            NoEquilibriumReason::NotConverged {
                min_link_angle,
                max_link_angle,
            } => write!(
                f,
                "neither Newton on any stop set from any start nor the bracketed search converged (every \
                 arm stays within ±90° of the ground for first-link angles from {:.2}° to {:.2}° here; beyond, \
                 a unit can only stand clear of the ground, since an arm past the vertical cannot carry a wheel)",
                min_link_angle.to_degrees(),
                max_link_angle.to_degrees()
            ),
            NoEquilibriumReason::ArmPastVertical {
                min_link_angle,
                max_link_angle,
            } => write!(
                f,
                "every attitude tried puts a suspension arm past the vertical where it would have to carry \
                 a wheel (the trailing-arm model needs θ0 + η < 90° and θx + η > −90° for a wheel on the \
                 ground; here that holds for first-link angles from {:.2}° to {:.2}° only)",
                min_link_angle.to_degrees(),
                max_link_angle.to_degrees()
            ),
            NoEquilibriumReason::TrackModel { norm } => write!(
                f,
                "the track model's Newton did not converge on the terrain (scaled residual {norm:.2e})"
            ),
            NoEquilibriumReason::TooManyRigidContacts => write!(
                f,
                "more track parts held rigid (pressed spans, sprocket, idler, wheels on stops) than the track model takes would bear on the terrain at once"
            ),
        }
    }
}

/// The state of one road wheel at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WheelState {
    /// Hanging free at θ0 + η, no load.
    Free,
    /// On the ground, carried by its torsion bar alone.
    Spring,
    /// On the ground with the arm against its bump stop.
    OnStop {
        /// Load carried by the stop on top of the bar's, N.
        stop_reaction: f64,
    },
}

impl WheelState {
    /// Short name for output: `free`, `spring` or `stop`.
    pub fn name(self) -> &'static str {
        match self {
            WheelState::Free => "free",
            WheelState::Spring => "spring",
            WheelState::OnStop { .. } => "stop",
        }
    }
}

impl std::fmt::Display for WheelState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One road wheel (per track side) at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct WheelAttitude {
    /// Arm angle from the ground, rad.
    pub arm_angle: f64,
    /// Ground load on the wheel, N (bar plus any stop reaction).
    pub load: f64,
    /// Free, spring or on stop.
    pub state: WheelState,
    /// Suspension-arm pivot, m.
    pub pivot: Point,
    /// Wheel centre, m.
    pub centre: Point,
    /// Where its envelope bears on the ground, m: straight below the centre on level
    /// ground (the point the ground's force acts at).
    pub contact_point: Point,
}

/// One unit at rest. Points are in the ground frame: X forward from joint 0's front hitch
/// (the first unit's rear hitch), Z up from the ground.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct UnitAttitude {
    /// Pitch η_i to the ground, rad.
    pub pitch: f64,
    /// Road wheels front to back, per track side.
    pub wheels: Vec<WheelAttitude>,
    /// Number of free (unloaded) wheels, k_i.
    pub unloaded_wheels: usize,
    /// 0-based indices of the wheels on their bump stops.
    pub wheels_on_stop: Vec<usize>,
    /// X distance between the first and last grounded wheel centres, m (L_i).
    pub contact_length: f64,
    /// Sum of the wheel loads of one track side, N.
    pub track_load: f64,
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
    /// Every ground force on one track side, as (contact point m, force (x, z) N), when
    /// the attitude comes from the terrain's track model (road wheels, spans pressed by
    /// terrain corners, sprocket and idler envelopes; with their tangential parts). Empty
    /// from the level-ground solver, whose ground forces are the wheel loads, vertical.
    pub ground_forces: Vec<(Point, (f64, f64))>,
}

impl UnitAttitude {
    /// Unit `unit` of `pose` with its `wheels`, its (contact length m, track load N) and
    /// its ground forces; the free and stopped wheels are counted from the wheels' states,
    /// the key points and hitches (`hitches`: every joint's (o_A1, o_A2)) taken from the pose.
    pub(crate) fn from_parts(
        pose: &ChainPose<'_, '_>,
        unit: usize,
        hitches: &[(Point, Point)],
        wheels: Vec<WheelAttitude>,
        (contact_length, track_load): (f64, f64),
        ground_forces: Vec<(Point, (f64, f64))>,
    ) -> UnitAttitude {
        let body = pose.body(unit);
        UnitAttitude {
            pitch: pose.unit_pitch(unit),
            unloaded_wheels: wheels
                .iter()
                .filter(|w| w.state == WheelState::Free)
                .count(),
            wheels_on_stop: wheels
                .iter()
                .enumerate()
                .filter(|(_, w)| matches!(w.state, WheelState::OnStop { .. }))
                .map(|(i, _)| i)
                .collect(),
            contact_length,
            track_load,
            sprocket: body.sprocket(),
            idler: body.idler(),
            centre_of_mass: body.centre_of_mass(),
            front_hitch: unit.checked_sub(1).map(|ahead| hitches[ahead].1),
            rear_hitch: hitches.get(unit).map(|joint| joint.0),
            wheels,
            ground_forces,
        }
    }

    /// The grounded wheels as (wheel-centre X m, load N) pairs, front to back: what a
    /// pressure distribution is built from.
    pub fn grounded_wheels(&self) -> Vec<(f64, f64)> {
        self.wheels
            .iter()
            .filter(|w| w.state != WheelState::Free)
            .map(|w| (w.centre.x, w.load))
            .collect()
    }

    /// Sprocket-centre height above the ground, m (h_si).
    pub fn sprocket_height(&self) -> f64 {
        self.sprocket.y
    }
    /// Idler-centre height above the ground, m (h_Ii).
    pub fn idler_height(&self) -> f64 {
        self.idler.y
    }
    /// Height above the ground of the unit's lowest hitch, m (h_Ai of a two-unit
    /// vehicle, where each unit has one hitch).
    pub fn hitch_height(&self) -> f64 {
        [self.front_hitch, self.rear_hitch]
            .into_iter()
            .flatten()
            .map(|h| h.y)
            .fold(f64::INFINITY, f64::min)
    }
}

/// How the solution was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveMethod {
    /// Newton on the active set reached from the start.
    Newton,
    /// Newton on every admissible stop set in turn (after the bracketed search).
    StopSetSearch,
    /// The bracketed search on the link angle.
    Bracketed,
}

impl SolveMethod {
    /// Short name for output: `newton`, `stop-set-search` or `bracketed`.
    pub fn name(self) -> &'static str {
        match self {
            SolveMethod::Newton => "newton",
            SolveMethod::StopSetSearch => "stop-set-search",
            SolveMethod::Bracketed => "bracketed",
        }
    }
}

impl std::fmt::Display for SolveMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Every cylinder's stroke change, m, in chain order, from the joints front to back.
pub fn chain_stroke_changes(joints: &[JointAttitude]) -> Vec<f64> {
    joints
        .iter()
        .flat_map(|j| {
            [
                j.mechanism.front.stroke_change,
                j.mechanism.rear.stroke_change,
            ]
        })
        .collect()
}

/// The link balance of the joint where it is worst (signed), N·m: zero for massless links.
pub fn worst_link_balance(joints: &[JointAttitude], vehicle: &Vehicle) -> f64 {
    joints
        .iter()
        .zip(vehicle.joints())
        .map(|(attitude, joint)| attitude.link_balance(joint.link_length))
        .fold(
            0.0,
            |worst: f64, b| if b.abs() > worst.abs() { b } else { worst },
        )
}

/// A rigid point of a unit, by unit index and name ("rear hitch", "sprocket centre", …);
/// displayed as `units[1] front hitch`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RigidPoint {
    /// Unit index, 0-based.
    pub unit: usize,
    /// Which point of the unit.
    pub part: &'static str,
}

impl std::fmt::Display for RigidPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "units[{}] {}", self.unit, self.part)
    }
}

/// One joint at rest.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct JointAttitude {
    /// Its two cylinders at the given stroke changes (η_A1, η_A2, capacities).
    pub mechanism: MechanismState,
    /// Link angle to the ground, rad (η_A, nose-up positive).
    pub link_angle: f64,
    /// Hitch o_A1 on the unit ahead.
    pub front_hitch: Point,
    /// Hitch o_A2 on the unit behind.
    pub rear_hitch: Point,
    /// Forces and pitch moments the joint carries.
    pub loads: JointLoads,
}

impl JointAttitude {
    /// Relative pitch of the two units, η_ahead − η_behind = η_A1 + η_A2, rad.
    pub fn relative_pitch(&self) -> f64 {
        self.mechanism.relative_pitch()
    }
    /// The lower of the two hitches, m above the ground (h_Amin of a two-unit vehicle).
    pub fn lowest_hitch_height(&self) -> f64 {
        self.front_hitch.y.min(self.rear_hitch.y)
    }
    /// Capacity of each cylinder (front, rear) in the direction its moment demands, N·m:
    /// pitch-up (rod side) for a positive moment, pitch-down (full bore) for a negative one.
    pub fn capacities(&self) -> (f64, f64) {
        let pick = |moment: f64, state: &atv_kinematics::CylinderState| {
            if moment >= 0.0 {
                state.pitch_up_capacity
            } else {
                state.pitch_down_capacity
            }
        };
        (
            pick(self.loads.pitch_moment_front, &self.mechanism.front),
            pick(self.loads.pitch_moment_rear, &self.mechanism.rear),
        )
    }
    /// Each pitch moment over its cylinder's capacity in the demanded direction (front,
    /// rear): above 1, the mechanism cannot hold it.
    pub fn capacity_ratios(&self) -> (f64, f64) {
        let (front, rear) = self.capacities();
        (
            self.loads.pitch_moment_front.abs() / front,
            self.loads.pitch_moment_rear.abs() / rear,
        )
    }
    /// The cylinder direction each moment needs (front, rear).
    pub fn demanded_directions(&self) -> (PitchDirection, PitchDirection) {
        let direction = |m: f64| {
            if m >= 0.0 {
                PitchDirection::Up
            } else {
                PitchDirection::Down
            }
        };
        (
            direction(self.loads.pitch_moment_front),
            direction(self.loads.pitch_moment_rear),
        )
    }
    /// M_A1 − M_A2 − l_A (F_Az cos η_A + F_Ax sin η_A), N·m: zero for a massless rigid link.
    pub fn link_balance(&self, link_length: f64) -> f64 {
        self.loads.link_balance(link_length, self.link_angle)
    }
    /// Where each cylinder's eyes are (front, rear), for `joint`, this joint's parameters
    /// in the vehicle: [`cylinder_eyes`] at each hitch, at this link angle and these
    /// mechanism angles.
    pub fn cylinder_eyes(&self, joint: &Joint) -> (CylinderEyes, CylinderEyes) {
        let eyes = |side: CylinderSide, hitch: Point, state: &atv_kinematics::CylinderState| {
            cylinder_eyes(
                side.of(joint),
                side,
                hitch,
                self.link_angle,
                state.mechanism_angle,
            )
        };
        (
            eyes(CylinderSide::Front, self.front_hitch, &self.mechanism.front),
            eyes(CylinderSide::Rear, self.rear_hitch, &self.mechanism.rear),
        )
    }
}

/// The vehicle at rest for given strokes.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct StaticAttitude {
    /// Every unit, front to back.
    pub units: Vec<UnitAttitude>,
    /// Every joint, front to back.
    pub joints: Vec<JointAttitude>,
    /// Final residuals.
    pub residuals: Residuals,
    /// Newton steps taken by the run that gave the answer (0 for the bracketed search,
    /// whose Newton polish is counted).
    pub iterations: usize,
    /// How it was found.
    pub method: SolveMethod,
}

impl StaticAttitude {
    /// The stroke changes, m, one per cylinder in chain order.
    pub fn stroke_changes(&self) -> Vec<f64> {
        chain_stroke_changes(&self.joints)
    }
    /// Lowest hitch height over every joint, m (h_Amin).
    pub fn lowest_hitch_height(&self) -> f64 {
        self.joints
            .iter()
            .map(JointAttitude::lowest_hitch_height)
            .fold(f64::INFINITY, f64::min)
    }
    /// Highest wall that every crossing phase could clear in this one attitude, m: the
    /// lowest of every sprocket, idler and hitch.
    pub fn wall_height(&self) -> f64 {
        self.units
            .iter()
            .map(|u| u.sprocket_height().min(u.idler_height()))
            .fold(self.lowest_hitch_height(), f64::min)
    }
    /// The largest |M_A1 − M_A2 − l_A (F_Az cos η_A + F_Ax sin η_A)| over the joints, N·m
    /// (signed).
    pub fn link_balance(&self, vehicle: &Vehicle) -> f64 {
        worst_link_balance(&self.joints, vehicle)
    }

    /// The lowest of the rigid points of every unit (pivots, sprocket, idler, centre of
    /// mass, hitches — not the wheels, which stand on the ground) and its height, m.
    pub fn lowest_rigid_point(&self) -> Option<(RigidPoint, f64)> {
        self.lowest_rigid_clearance(&Flat::LEVEL)
    }

    /// [`Self::lowest_rigid_point`] over `ground`: the rigid point nearest to (or deepest
    /// below) the ground straight under it, and its height above the ground there, m.
    pub fn lowest_rigid_clearance(&self, ground: &dyn Ground) -> Option<(RigidPoint, f64)> {
        let uniform = ground.uniform_height();
        let under = |p: Point| uniform.unwrap_or_else(|| ground.height_at(p.x));
        let mut lowest: Option<(usize, &'static str, f64)> = None;
        for (index, unit) in self.units.iter().enumerate() {
            let points = [
                ("sprocket centre", Some(unit.sprocket)),
                ("idler centre", Some(unit.idler)),
                ("centre of mass", Some(unit.centre_of_mass)),
                ("front hitch", unit.front_hitch),
                ("rear hitch", unit.rear_hitch),
            ]
            .into_iter()
            .filter_map(|(name, point)| point.map(|p| (name, p.y - under(p))))
            .chain(
                unit.wheels
                    .iter()
                    .map(|w| ("suspension pivot", w.pivot.y - under(w.pivot))),
            );
            for (name, height) in points {
                if lowest.is_none_or(|(_, _, h)| height < h) {
                    lowest = Some((index, name, height));
                }
            }
        }
        lowest.map(|(unit, part, height)| (RigidPoint { unit, part }, height))
    }

    /// Where the solve ended, to warm-start the next one.
    pub fn hint(&self) -> Hint {
        hint_of(&self.units, &self.joints)
    }
}

/// The warm start an attitude of these units and joints gives: joint 0's link angle and
/// front hitch height, and every wheel on its stop.
pub(crate) fn hint_of(units: &[UnitAttitude], joints: &[JointAttitude]) -> Hint {
    let mut stops = StopSet::default();
    for (unit, attitude) in units.iter().enumerate() {
        for &wheel in &attitude.wheels_on_stop {
            stops = stops.with(WheelId { unit, wheel });
        }
    }
    Hint {
        link_angle: joints[0].link_angle,
        hitch_height: joints[0].front_hitch.y,
        stops,
    }
}

/// A set of at most [`MAX_STOPS`] wheels on their stops, kept sorted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StopSet {
    ids: [Option<WheelId>; MAX_STOPS],
}

impl StopSet {
    fn len(&self) -> usize {
        self.ids.iter().flatten().count()
    }
    fn slot(&self, id: WheelId) -> Option<usize> {
        self.ids.iter().position(|slot| *slot == Some(id))
    }
    fn iter(&self) -> impl Iterator<Item = (usize, WheelId)> + '_ {
        self.ids
            .iter()
            .enumerate()
            .filter_map(|(slot, id)| id.map(|id| (slot, id)))
    }
    /// The set with `id` added (unchanged when full or present).
    pub(crate) fn with(mut self, id: WheelId) -> StopSet {
        if self.slot(id).is_none() {
            if let Some(free) = self.ids.iter_mut().find(|slot| slot.is_none()) {
                *free = Some(id);
            }
            self.ids.sort_by_key(|slot| {
                slot.map_or((usize::MAX, usize::MAX), |id| (id.unit, id.wheel))
            });
        }
        self
    }
    fn without(mut self, id: WheelId) -> StopSet {
        if let Some(slot) = self.slot(id) {
            self.ids[slot] = None;
        }
        self.ids
            .sort_by_key(|slot| slot.map_or((usize::MAX, usize::MAX), |id| (id.unit, id.wheel)));
        self
    }
}

/// A warm start: the first link angle, hitch height and stop set of a nearby solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hint {
    /// ψ, the angle of joint 0's link, rad.
    pub link_angle: f64,
    /// Z_A of joint 0's front hitch, m.
    pub hitch_height: f64,
    /// Wheels on their stops.
    pub stops: StopSet,
}

/// The linearised equations at one point.
pub(crate) struct System {
    pub(crate) residual: [f64; DIM],
    pub(crate) jacobian: [[f64; DIM]; DIM],
    pub(crate) dim: usize,
    /// The non-stop wheel furthest past its stop, with how far.
    deepest: Option<(WheelId, f64)>,
}

impl System {
    /// Whether an equilibrium here is stable: the potential energy V(ψ, Z_A) (weights and
    /// torsion bars) has a minimum, not a saddle or a maximum, along every motion the stop
    /// wheels allow. The residuals are −∂V/∂Z_A (force) and −∂V/∂ψ (moment), so the
    /// Hessian is minus the Jacobian's (ψ, Z_A) block; it must be positive definite with
    /// no stop, positive along the one free direction with one stop (the wheel's contact
    /// holds it on the ground), and with two stops the attitude is fixed (stability is the
    /// stops' reactions being non-negative, checked elsewhere). A chain balanced upright
    /// on one end wheel is an equilibrium too, and this is what tells it apart.
    fn stable(&self) -> bool {
        let j = &self.jacobian;
        // Rows ψ, Z_A; columns ψ, Z_A; symmetrised (inertia makes it slightly asymmetric).
        let h = [
            [-j[1][0], -0.5 * (j[1][1] + j[0][0])],
            [-0.5 * (j[1][1] + j[0][0]), -j[0][1]],
        ];
        let scale = h[0][0].abs().max(h[1][1].abs()).max(h[0][1].abs());
        let margin = -1e-9 * scale;
        match self.dim - 2 {
            0 => {
                h[0][0] > margin
                    && h[1][1] > margin
                    && h[0][0] * h[1][1] - h[0][1] * h[0][1] > margin * scale
            }
            1 => {
                // The stop row's gradient (∂lift/∂ψ, ∂lift/∂Z_A); the free motion is normal to it.
                let (gx, gz) = (j[2][0], j[2][1]);
                let (tx, tz) = (gz, -gx);
                let curvature = h[0][0] * tx * tx + 2.0 * h[0][1] * tx * tz + h[1][1] * tz * tz;
                curvature > margin * (tx * tx + tz * tz)
            }
            _ => true,
        }
    }
}

/// How Newton from a bisected sign change ended.
enum Polish {
    /// At an equilibrium the vehicle rests in.
    AtRest(Converged),
    /// Converged, but not at rest: a stop that pulls, a wheel through the ground, or an
    /// energy that is not a minimum.
    NotAtRest,
    /// Did not converge.
    Failed,
}

/// Where a chain that cannot stand on its wheels tips to (see `StaticSolver::tipping`).
#[derive(Debug, Clone, Copy)]
struct Tipping {
    unit: usize,
    pitch_limit: f64,
    free_arms: bool,
}

/// A converged Newton run for one stop set.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Converged {
    pub(crate) x: [f64; DIM],
    stops: StopSet,
    pub(crate) iterations: usize,
    pub(crate) deepest: Option<(WheelId, f64)>,
    /// The residuals at `x`, kept so the attitude need not evaluate again.
    residuals: Residuals,
    /// Whether the equilibrium is stable (see [`System::stable`]).
    stable: bool,
}

/// The static solver for one vehicle: constants computed once, solves in microseconds.
#[derive(Debug, Clone)]
pub struct StaticSolver<'a> {
    pub(crate) assembly: Assembly<'a>,
    moment_scale: f64,
    /// Steady longitudinal acceleration, m/s²: its inertia forces −m a act at the centres
    /// of mass (zero for the static attitude).
    acceleration: f64,
}

impl<'a> StaticSolver<'a> {
    /// Prepares the solver for `vehicle`.
    pub fn new(vehicle: &'a Vehicle) -> Self {
        Self::with_acceleration(vehicle, 0.0)
    }

    /// The solver for the vehicle under a steady longitudinal acceleration (m/s², > 0
    /// forward): the rigid vehicle's wheel loads then also balance the inertia moment
    /// Σ m_i a h_i. Ground shear forces act at ground level and so do not enter the
    /// whole-vehicle moment about a ground point; they matter only for the joint forces,
    /// which [`crate::drive`] computes.
    pub(crate) fn with_acceleration(vehicle: &'a Vehicle, acceleration: f64) -> Self {
        Self::build(Assembly::new(vehicle), acceleration)
    }

    /// The solver for the vehicle standing on `ground` instead of flat level ground: every
    /// road wheel rests where its track envelope meets the ground (see
    /// [`atv_terrain::Ground::centre_height`]), in the solver's frame (X forward from
    /// joint 0's front hitch). On [`atv_terrain::Flat::LEVEL`] it is [`Self::new`].
    pub fn on_ground(vehicle: &'a Vehicle, ground: &'a dyn Ground) -> Self {
        Self::build(Assembly::on(vehicle, ground), 0.0)
    }

    fn build(assembly: Assembly<'a>, acceleration: f64) -> Self {
        let vehicle = assembly.vehicle;
        let moment_scale = assembly.weight * vehicle.units()[0].pivot_span;
        StaticSolver {
            assembly,
            moment_scale,
            acceleration,
        }
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &'a Vehicle {
        self.assembly.vehicle
    }

    /// Solves for the attitude at `stroke_changes` (m, one per cylinder in chain order:
    /// joint 0 front, joint 0 rear, joint 1 front, …), from a cold start.
    ///
    /// ```
    /// use atv_dynamics::{SolveError, StaticSolver};
    /// use atv_vehicle::Vehicle;
    ///
    /// let vehicle = Vehicle::paper();
    /// // Front cylinder retracted 10 mm, rear extended 5 mm.
    /// let attitude = StaticSolver::new(&vehicle).solve(&[-0.010, 0.005])?;
    /// let joint = &attitude.joints[0];
    /// assert!((joint.mechanism.front.stroke_change + 0.010).abs() < 1e-15);
    /// // An equilibrium: the force residual is round-off.
    /// assert!(attitude.residuals.force < 1e-6);
    /// // A stroke beyond the cylinder is the caller's error, not a failure to solve.
    /// let beyond = StaticSolver::new(&vehicle).solve(&[-0.5, -0.5]).unwrap_err();
    /// assert!(matches!(beyond, SolveError::Stroke(_)));
    /// # Ok::<(), SolveError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`SolveError`]: a stroke out of range, a chain that cannot stand or would rest
    /// below the ground, or no equilibrium found.
    pub fn solve(&self, stroke_changes: &[f64]) -> Result<StaticAttitude, SolveError> {
        self.solve_from(stroke_changes, None)
    }

    /// Solves with every cylinder at the same stroke change (m), as the paper does.
    ///
    /// ```
    /// use atv_dynamics::StaticSolver;
    /// use atv_vehicle::Vehicle;
    ///
    /// let vehicle = Vehicle::paper();
    /// let level = StaticSolver::new(&vehicle).solve_common(0.0)?;
    /// // At mid-stroke the paper's vehicle stands (nearly) level.
    /// assert!(level.units[0].pitch.abs().to_degrees() < 0.01);
    /// // Retracting 26 mm lifts the front unit's nose by 13.77° (the paper's Table 7, phase 4).
    /// let pitched = StaticSolver::new(&vehicle).solve_common(-0.026)?;
    /// assert!((pitched.units[0].pitch.to_degrees() - 13.77).abs() < 0.01);
    /// # Ok::<(), atv_dynamics::SolveError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// As [`StaticSolver::solve`].
    pub fn solve_common(&self, stroke_change: f64) -> Result<StaticAttitude, SolveError> {
        self.solve_common_from(stroke_change, None)
    }

    /// [`Self::solve_common`] from a warm start.
    pub fn solve_common_from(
        &self,
        stroke_change: f64,
        hint: Option<&Hint>,
    ) -> Result<StaticAttitude, SolveError> {
        // On the stack: a sweep calls this for every point.
        let changes = [stroke_change; 2 * (atv_vehicle::MAX_UNITS - 1)];
        self.solve_from(&changes[..self.vehicle().cylinder_count()], hint)
    }

    /// The rigid chain at `stroke_changes` (m, chain order).
    pub(crate) fn rigid(&self, stroke_changes: &[f64]) -> Result<Rigid<'a>, SolveError> {
        let mechanism = MechanismState::chain(self.assembly.vehicle, stroke_changes)?;
        Ok(self.assembly.rigid(mechanism))
    }

    /// Solves, starting from `hint` when given (a nearby solution). An equilibrium that
    /// puts a rigid part of a unit below the ground is refused
    /// ([`SolveError::BelowGround`]).
    pub fn solve_from(
        &self,
        stroke_changes: &[f64],
        hint: Option<&Hint>,
    ) -> Result<StaticAttitude, SolveError> {
        let attitude = self.equilibrium(stroke_changes, hint)?;
        match attitude.lowest_rigid_clearance(self.assembly.ground) {
            Some((point, height)) if height < -GROUND_CLEARANCE => Err(SolveError::BelowGround {
                stroke_changes: stroke_changes.to_vec(),
                point: point.to_string(),
                height,
            }),
            _ => Ok(attitude),
        }
    }

    /// The equilibrium at `stroke_changes`, physical or not.
    fn equilibrium(
        &self,
        stroke_changes: &[f64],
        hint: Option<&Hint>,
    ) -> Result<StaticAttitude, SolveError> {
        let rigid = self.rigid(stroke_changes)?;
        let mut best = Residuals {
            force: f64::INFINITY,
            moment: f64::INFINITY,
            contact: f64::INFINITY,
        };
        let fail = |reason: NoEquilibriumReason, best: Residuals| SolveError::NoEquilibrium {
            stroke_changes: stroke_changes.to_vec(),
            reason,
            residuals: best,
        };

        // 1. Newton with the active-set updates, from the hint or a cold start, then (after
        //    a hint) from the cold start, and on ground that is not level from a start
        //    turned by the ground's pitch (on a steep ramp the bracket below takes 10–14 ms
        //    to find what this start finds in a few iterations).
        let starts = self.start_angles(&rigid);
        let first = match hint {
            Some(hint) => Some(self.start_with(hint)),
            None => self.cold_start(&rigid, starts[0]),
        };
        if let Some((x, stops)) = first
            && let Some(done) = self.active_set_search(&rigid, x, stops, &mut best)
        {
            return Ok(self.attitude(&rigid, &done, SolveMethod::Newton));
        }
        let newton_from = |angle: f64, best: &mut Residuals| {
            let (x, stops) = self.cold_start(&rigid, angle)?;
            self.active_set_search(&rigid, x, stops, best)
        };
        let skip = usize::from(hint.is_none());
        let pitched = self.ground_pitched(&rigid, starts[0]);
        for &angle in starts[skip..1].iter().chain(&pitched) {
            if let Some(done) = newton_from(angle, &mut best) {
                return Ok(self.attitude(&rigid, &done, SolveMethod::Newton));
            }
        }

        // 2. Bracketed search on the link angle: one sign change of the pitch moment,
        //    bisected (a few hundred evaluations), before the Newton runs from the other
        //    starts and stop sets below, which mostly fail where this finds the attitude:
        //    each run up to 60 iterations, the stop sets one per set of at most two of
        //    the 2N end wheels from every start (88 runs for three units; 21 ms against
        //    this search's 0.3 ms a solve on a trench's edge).
        if let Some(done) = self.bracketed(&rigid, &mut best) {
            return Ok(self.attitude(&rigid, &done, SolveMethod::Bracketed));
        }

        // 3. For a chain of more than two units, starts with each unit in turn level (a
        //    chain bent into an arch or a trough stands on some of its units).
        for &angle in &starts[1..] {
            if let Some(done) = newton_from(angle, &mut best) {
                return Ok(self.attitude(&rigid, &done, SolveMethod::Newton));
            }
        }

        // 4. Every admissible stop set, each from every cold start.
        if let Some(done) = self.stop_set_search(&rigid, &starts, &mut best) {
            return Ok(self.attitude(&rigid, &done, SolveMethod::StopSetSearch));
        }

        match self.scan_reachable(&rigid, &mut best) {
            Ok(done) => Ok(self.attitude(&rigid, &done, SolveMethod::Bracketed)),
            Err(Some(tipping)) => Err(SolveError::CannotStand {
                stroke_changes: stroke_changes.to_vec(),
                unit: tipping.unit,
                pitch_limit: tipping.pitch_limit,
                free_arms: tipping.free_arms,
            }),
            Err(None) => {
                let (low, high) = self.assembly.reachable_link_angles(&rigid.shape);
                let (min_link_angle, max_link_angle) = (low, high);
                let reason = if best.force.is_finite() {
                    NoEquilibriumReason::NotConverged {
                        min_link_angle,
                        max_link_angle,
                    }
                } else {
                    NoEquilibriumReason::ArmPastVertical {
                        min_link_angle,
                        max_link_angle,
                    }
                };
                Err(fail(reason, best))
            }
        }
    }

    /// Newton on every admissible stop set (none, one or two of the 2N end wheels), each
    /// from the cold start at each of `starts`: the first feasible equilibrium.
    pub(crate) fn stop_set_search(
        &self,
        rigid: &Rigid<'_>,
        starts: &[f64],
        best: &mut Residuals,
    ) -> Option<Converged> {
        let ends: Vec<WheelId> = self.assembly.end_wheels().collect();
        let mut sets = vec![StopSet::default()];
        for (i, &a) in ends.iter().enumerate() {
            sets.push(StopSet::default().with(a));
            for &b in &ends[i + 1..] {
                sets.push(StopSet::default().with(a).with(b));
            }
        }
        for &angle in starts {
            let Some((x, _)) = self.cold_start(rigid, angle) else {
                continue;
            };
            for &stops in &sets {
                let x = self.seed_reactions(x, stops);
                if let Some(done) = self.newton(rigid, stops, x, best)
                    && self.feasible(&done)
                {
                    return Some(done);
                }
            }
        }
        None
    }

    fn residuals_of(&self, system: &System) -> Residuals {
        let contact = (2..system.dim)
            .map(|i| system.residual[i].abs())
            .fold(0.0, f64::max);
        Residuals {
            force: system.residual[0].abs(),
            moment: system.residual[1].abs(),
            contact,
        }
    }

    /// Assembles residual and Jacobian for a stop set at x = (ψ, Z_A, λ…).
    pub(crate) fn evaluate(
        &self,
        rigid: &Rigid<'_>,
        stops: StopSet,
        x: &[f64; DIM],
    ) -> Option<System> {
        let asm = &self.assembly;
        let pose = asm.pose(&rigid.shape, x[0], x[1])?;
        let dim = 2 + stops.len();
        let mut residual = [0.0; DIM];
        let mut jacobian = [[0.0; DIM]; DIM];
        residual[0] = -asm.weight;
        let gravity = asm.vehicle.gravity();
        let mut deepest: Option<(WheelId, f64)> = None;
        let mut past_vertical = false;
        for (unit, data) in asm.vehicle.units().iter().enumerate() {
            let weight = data.mass * gravity;
            let (centre, dx) = asm.centre_of_mass(&pose, unit);
            residual[1] -= weight * centre.x;
            jacobian[1][0] -= weight * dx;
            // Inertia −m a at height Z: moment +m a Z about a ground point; the centre of
            // mass rises X per unit ψ and 1 per unit Z_A.
            let inertia = data.mass * self.acceleration;
            residual[1] += inertia * centre.y;
            jacobian[1][0] += inertia * centre.x;
            jacobian[1][1] += inertia;
            asm.unit_wheels(
                &pose,
                unit,
                |wheel| stops.slot(WheelId { unit, wheel }).is_some(),
                |wheel, eval| {
                    past_vertical |= eval.mode == ArmMode::PastVertical;
                    let id = WheelId { unit, wheel };
                    let slot = stops.slot(id);
                    let reaction = slot.map_or(0.0, |s| x[2 + s]);
                    let load = eval.spring_load + reaction;
                    // Two identical track sides: every wheel stands for two.
                    residual[0] += 2.0 * load;
                    residual[1] += 2.0 * load * eval.x;
                    for (j, (dload, dx)) in eval.dload.iter().zip(eval.dx).enumerate() {
                        jacobian[0][j] += 2.0 * dload;
                        jacobian[1][j] += 2.0 * (dload * eval.x + load * dx);
                    }
                    if let Some(s) = slot {
                        let row = 2 + s;
                        jacobian[0][row] = 2.0;
                        jacobian[1][row] = 2.0 * eval.x;
                        // The wheel centre at the stop is a body point: it rises X per
                        // unit ψ.
                        residual[row] = eval.lift;
                        jacobian[row][0] = eval.x;
                        jacobian[row][1] = 1.0;
                    } else if eval.mode == ArmMode::Penetrating
                        && deepest.is_none_or(|(_, d)| eval.penetration > d)
                    {
                        deepest = Some((id, eval.penetration));
                    }
                },
            );
        }
        if past_vertical {
            return None;
        }
        Some(System {
            residual,
            jacobian,
            dim,
            deepest,
        })
    }

    /// Newton with backtracking for one stop set.
    pub(crate) fn newton(
        &self,
        rigid: &Rigid<'_>,
        stops: StopSet,
        x: [f64; DIM],
        best: &mut Residuals,
    ) -> Option<Converged> {
        self.newton_with(rigid, stops, x, best, false, ACCEPTABLE)
    }

    /// [`Self::newton`], accepting a stalled run whose scaled residual is at most
    /// `acceptable`.
    fn newton_accepting(
        &self,
        rigid: &Rigid<'_>,
        stops: StopSet,
        x: [f64; DIM],
        best: &mut Residuals,
        acceptable: f64,
    ) -> Option<Converged> {
        self.newton_with(rigid, stops, x, best, false, acceptable)
    }

    /// Newton for one stop set. With `early`, return as soon as an iterate pushes a wheel
    /// outside the set well past its stop, so the active-set search can add it without
    /// first converging on a set it is about to leave.
    fn newton_with(
        &self,
        rigid: &Rigid<'_>,
        stops: StopSet,
        x: [f64; DIM],
        best: &mut Residuals,
        early: bool,
        acceptable: f64,
    ) -> Option<Converged> {
        let arm = self.assembly.bars[0].arm_length;
        let mut options = NewtonOptions::new(
            2 + stops.len(),
            [self.assembly.weight, self.moment_scale, arm, arm],
        );
        options.tolerance = TOLERANCE;
        options.acceptable = acceptable;
        options.max_iterations = MAX_NEWTON_ITERATIONS;
        // Keep each step local: the equations are only piecewise smooth (wheels lift off
        // and land), so a long step can jump to another piece.
        options.max_step = [0.1, 0.05, f64::INFINITY, f64::INFINITY];
        let outcome = damped_newton(
            x,
            &options,
            |x| {
                self.evaluate(rigid, stops, x).map(|system| Evaluation {
                    residual: system.residual,
                    extra: system,
                })
            },
            |_, evaluation| Some(evaluation.extra.jacobian),
            |_, evaluation, iteration| {
                early
                    && iteration > 0
                    && stops.len() < MAX_STOPS
                    && evaluation
                        .extra
                        .deepest
                        .is_some_and(|(_, depth)| depth > EARLY_PENETRATION)
            },
        )
        .ok()?;
        let system = &outcome.evaluation.extra;
        let residuals = self.residuals_of(system);
        let interrupted = outcome.termination == Termination::Interrupted;
        if !interrupted
            && outcome.termination != Termination::Converged
            && residuals.force + residuals.moment < best.force + best.moment
        {
            *best = residuals;
        }
        (interrupted || outcome.accepted()).then_some(Converged {
            x: outcome.x,
            stops,
            iterations: outcome.iterations,
            deepest: system.deepest,
            residuals,
            stable: system.stable(),
        })
    }

    fn feasible(&self, done: &Converged) -> bool {
        let penetrates = done
            .deepest
            .is_some_and(|(_, depth)| depth > PENETRATION_TOLERANCE);
        let pulls = done
            .stops
            .iter()
            .any(|(slot, _)| done.x[2 + slot] < -REACTION_TOLERANCE * self.assembly.weight);
        !penetrates && !pulls && done.stable
    }

    /// Newton, then add a wheel that passes its stop or drop a stop that pulls, until
    /// the set is consistent.
    fn active_set_search(
        &self,
        rigid: &Rigid<'_>,
        mut x: [f64; DIM],
        mut stops: StopSet,
        best: &mut Residuals,
    ) -> Option<Converged> {
        let mut visited: Vec<StopSet> = Vec::with_capacity(MAX_ACTIVE_SET_ROUNDS);
        for _ in 0..MAX_ACTIVE_SET_ROUNDS {
            if visited.contains(&stops) {
                return None;
            }
            visited.push(stops);
            let done = self.newton_with(rigid, stops, x, best, true, ACCEPTABLE)?;
            x = done.x;
            if let Some((id, _)) = done.deepest.filter(|(_, d)| *d > PENETRATION_TOLERANCE) {
                if stops.len() == MAX_STOPS {
                    return None;
                }
                stops = stops.with(id);
                x = self.seed_reactions(x, stops);
                continue;
            }
            let pulling = done
                .stops
                .iter()
                .map(|(slot, id)| (done.x[2 + slot], id))
                .filter(|(reaction, _)| *reaction < -REACTION_TOLERANCE * self.assembly.weight)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((_, id)) = pulling {
                let old = stops;
                stops = stops.without(id);
                x = self.remap(x, old, stops);
                continue;
            }
            // A consistent set at an unstable equilibrium: not the attitude; other starts
            // and stop sets are tried.
            return done.stable.then_some(done);
        }
        None
    }

    /// Moves reactions to their slots in a new set (new stops start at zero).
    fn remap(&self, x: [f64; DIM], old: StopSet, new: StopSet) -> [f64; DIM] {
        let mut out = [x[0], x[1], 0.0, 0.0];
        for (slot, id) in new.iter() {
            if let Some(previous) = old.slot(id) {
                out[2 + slot] = x[2 + previous];
            }
        }
        out
    }

    /// Reactions for a new stop set: what was there, never negative; the Newton step
    /// then corrects them.
    fn seed_reactions(&self, x: [f64; DIM], stops: StopSet) -> [f64; DIM] {
        let mut out = [x[0], x[1], 0.0, 0.0];
        for (slot, _) in stops.iter() {
            out[2 + slot] = x[2 + slot].max(0.0);
        }
        out
    }

    fn start_with(&self, hint: &Hint) -> ([f64; DIM], StopSet) {
        let x = [hint.link_angle, hint.hitch_height, 0.0, 0.0];
        (self.seed_reactions(x, hint.stops), hint.stops)
    }

    /// The first link angle to try: the one that puts the chain's pitch offsets, on
    /// average, level (for two units halfway between the mechanism angles' effects),
    /// moved inside the range where every arm stays within ±90° of the ground (near that
    /// edge a vehicle with arms hanging almost vertically still has an equilibrium).
    fn start_angle(&self, rigid: &Rigid<'_>) -> f64 {
        let units = rigid.shape.units();
        let guess = -units.iter().map(|u| u.pitch_offset).sum::<f64>() / units.len() as f64;
        self.within_reach(rigid, guess).unwrap_or(guess)
    }

    /// `angle` moved inside the range where every arm stays within ±90° of the ground, a
    /// little in from its ends; `None` where there is no such range.
    fn within_reach(&self, rigid: &Rigid<'_>, angle: f64) -> Option<f64> {
        let (low, high) = self.assembly.reachable_link_angles(&rigid.shape);
        let margin = (0.25 * (high - low)).min(0.01);
        (low < high).then(|| angle.clamp(low + margin, high - margin))
    }

    /// On ground that is not level, `angle` turned by the ground's pitch under the chain
    /// there (the slope from the ground below the rearmost road-wheel pivot to the ground
    /// below the foremost), within the reachable range: on a 35° ramp the chain stands
    /// pitched about 35°, which Newton from a level start does not reach in its steps.
    fn ground_pitched(&self, rigid: &Rigid<'_>, angle: f64) -> Option<f64> {
        let asm = &self.assembly;
        if asm.ground.uniform_height().is_some() {
            return None;
        }
        let pose = asm.pose(&rigid.shape, angle, 0.0)?;
        let last = asm.unit_count() - 1;
        let (front, _) = pose.pivot_line(0);
        let (first, step) = pose.pivot_line(last);
        let rear = first + step * asm.wheel_count(last).saturating_sub(1) as f64;
        let run = front.x - rear.x;
        let pitch = (asm.ground.height_at(front.x) - asm.ground.height_at(rear.x)).atan2(run);
        // Under a micro-radian of pitch it would be the level start again.
        if !(run > 0.0 && pitch.abs() > 1e-6) {
            return None;
        }
        self.within_reach(rigid, angle + pitch)
    }

    /// The first link angles to start from: [`Self::start_angle`] first, then, for a chain
    /// of more than two units, each unit level in turn.
    pub(crate) fn start_angles(&self, rigid: &Rigid<'_>) -> Vec<f64> {
        let mut angles = vec![self.start_angle(rigid)];
        if rigid.shape.units().len() > 2 {
            angles.extend(rigid.shape.units().iter().map(|unit| -unit.pitch_offset));
        }
        angles
    }

    pub(crate) fn cold_start(
        &self,
        rigid: &Rigid<'_>,
        link_angle: f64,
    ) -> Option<([f64; DIM], StopSet)> {
        // A start for Newton, which polishes it: a loose force balance will do.
        let support = self.support(rigid, link_angle, 1e-3)?;
        let mut stops = StopSet::default();
        let mut x = [link_angle, support.hitch_height, 0.0, 0.0];
        if let Some((id, reaction)) = support.stop {
            stops = stops.with(id);
            x[2] = reaction;
        }
        Some((x, stops))
    }

    /// Total bar force (both sides) and its slope with the hitch height, at (ψ, z).
    pub(crate) fn bar_force(
        &self,
        rigid: &Rigid<'_>,
        link_angle: f64,
        z: f64,
    ) -> Option<(f64, f64)> {
        let asm = &self.assembly;
        let pose = asm.pose(&rigid.shape, link_angle, z)?;
        let mut total = (0.0, 0.0);
        for unit in 0..asm.unit_count() {
            asm.unit_wheels(
                &pose,
                unit,
                |_| false,
                |_, wheel| {
                    total.0 += 2.0 * wheel.spring_load;
                    total.1 += 2.0 * wheel.dload[1];
                },
            );
        }
        Some(total)
    }

    /// For a fixed link angle: the hitch height at which the bars carry the weight, or,
    /// if they cannot before an arm reaches its stop, the height where the first arm
    /// does, with that stop taking the rest. The total bar force falls monotonically with
    /// the height, so a bracketed search is safe.
    pub(crate) fn support(
        &self,
        rigid: &Rigid<'_>,
        link_angle: f64,
        tolerance: f64,
    ) -> Option<Support> {
        let asm = &self.assembly;
        let pose = asm.pose(&rigid.shape, link_angle, 0.0)?;
        // With Z_A = 0 each pivot's height is its offset from the hitch.
        let mut lowest_stop: Option<(WheelId, f64)> = None;
        let mut highest_free = f64::NEG_INFINITY;
        // On level ground a unit's first wheel to reach its stop is an end wheel (the
        // pivots lie on a line); on a unit standing level they all reach it at once, and
        // round-off must not pick a middle one.
        let level = asm.ground.uniform_height().is_some();
        for unit in 0..asm.unit_count() {
            let bar = &asm.bars[unit];
            let pitch = pose.unit_pitch(unit);
            let (first, step) = pose.pivot_line(unit);
            for wheel in 0..asm.wheel_count(unit) {
                let pivot = first + wheel as f64 * step;
                let offset = pivot.y;
                // The hitch height at which the wheel touches at its stop (resp. free)
                // angle; the wheel centre's x does not depend on the hitch height.
                let (stop, free) = (bar.stop_arm_angle(pitch), bar.free_arm_angle(pitch));
                let at_stop = asm.centre_height_on_arm(pivot.x, bar.arm_length, stop)
                    + bar.arm_length * stop.sin()
                    - offset;
                let at_free = asm.centre_height_on_arm(pivot.x, bar.arm_length, free)
                    + bar.arm_length * free.sin()
                    - offset;
                let id = WheelId { unit, wheel };
                if (!level || asm.is_end_wheel(id)) && lowest_stop.is_none_or(|(_, z)| at_stop > z)
                {
                    lowest_stop = Some((id, at_stop));
                }
                highest_free = highest_free.max(at_free);
            }
        }
        let (stop_id, low) = lowest_stop?;
        let (at_low, slope_low) = self.bar_force(rigid, link_angle, low)?;
        if at_low <= asm.weight {
            return Some(Support {
                hitch_height: low,
                stop: Some((stop_id, 0.5 * (asm.weight - at_low))),
            });
        }
        // Newton on g(z) = F(z) − W inside the bracket g(low) > 0 ≥ g(highest_free),
        // bisecting when a step would leave it (F is only piecewise smooth: wheels lift off).
        let root = safeguarded_newton_1d(
            low,
            highest_free,
            Sample {
                x: low,
                value: at_low - asm.weight,
                slope: slope_low,
            },
            &SafeguardedOptions {
                value_tolerance: tolerance * asm.weight,
                width: 1e-15,
                max_iterations: 100,
            },
            |z| {
                self.bar_force(rigid, link_angle, z)
                    .map(|(f, df)| (f - asm.weight, df))
                    .ok_or(())
            },
        )
        .ok()?;
        Some(Support {
            hitch_height: root.last.x,
            stop: None,
        })
    }

    /// Pitch-moment imbalance at a link angle with the height from [`Self::support`].
    pub(crate) fn moment_at(&self, rigid: &Rigid<'_>, link_angle: f64) -> Option<(f64, Support)> {
        let support = self.support(rigid, link_angle, 1e-14)?;
        let mut stops = StopSet::default();
        let mut x = [link_angle, support.hitch_height, 0.0, 0.0];
        if let Some((id, reaction)) = support.stop {
            stops = stops.with(id);
            x[2] = reaction;
        }
        let system = self.evaluate(rigid, stops, &x)?;
        Some((system.residual[1], support))
    }

    /// The final search, over every link angle at which all arms can carry a wheel and
    /// on, nose-up, to a unit upright (sampled finely): each sign change of the pitch moment is bisected
    /// and polished; an equilibrium is returned. Failing that, when the moment keeps one
    /// sign throughout, the potential energy falls all the way to the end where a unit's
    /// arms reach the vertical: the chain tips out of the model (`Err(Some(tipping))`).
    /// `Err(None)`: a sign change that gave no equilibrium, or nothing to evaluate.
    fn scan_reachable(
        &self,
        rigid: &Rigid<'_>,
        best: &mut Residuals,
    ) -> Result<Converged, Option<Tipping>> {
        let (low_end, high_end) = self.assembly.link_angle_bounds(&rigid.shape);
        let tips = |free_arms: bool| {
            let end = if free_arms { high_end } else { low_end };
            Some(Tipping {
                unit: end.unit,
                pitch_limit: end.unit_pitch,
                free_arms,
            })
        };
        let (low, high) = (low_end.link_angle, high_end.link_angle);
        if low >= high {
            // No attitude keeps every arm able to carry: one unit's nose-up limit lies
            // below another's nose-down limit.
            return Err(tips(true));
        }
        // Past the nose-up end a unit whose hanging arms point past the vertical may still
        // stand, on other wheels with those in the air: scan on until a unit would stand
        // upright (where the evaluation fails, the sample is skipped).
        let upright = rigid
            .shape
            .units()
            .iter()
            .map(|unit| FRAC_PI_2 - unit.pitch_offset)
            .fold(f64::INFINITY, f64::min);
        let end = upright.max(high);
        const SAMPLES: usize = 512;
        let inside = 1e-9 * (end - low);
        let mut previous: Option<(f64, f64)> = None;
        let mut arm_at_vertical: Option<Option<Tipping>> = None;
        let mut unexplained = 0;
        // The moment nearest the cold start says which way the chain tips from there.
        let start = self.start_angle(rigid);
        let mut nearest_start: Option<(f64, f64)> = None;
        for angle in grid::by_count(low, end, SAMPLES) {
            // Just inside the ends: at them an arm or a unit is exactly vertical.
            let angle = angle.clamp(low + inside, end - inside);
            let Some((moment, _)) = self.moment_at(rigid, angle) else {
                // No attitude at this angle (an arm on the ground past the vertical): no
                // bracket spans the gap.
                previous = None;
                continue;
            };
            if nearest_start.is_none_or(|(at, _)| (angle - start).abs() < (at - start).abs()) {
                nearest_start = Some((angle, moment));
            }
            // M from + to − as ψ grows: the energy has a minimum in between (from − to +,
            // a maximum: a chain balanced on its wheels, not at rest).
            if let Some((last_angle, last_moment)) = previous
                && last_moment > 0.0
                && moment <= 0.0
            {
                // Where bisection fails, the moment cannot be evaluated somewhere between
                // the samples (an arm on the ground past the vertical): a gap, as above.
                if let Some((a, b)) = self.bisect_moment(rigid, last_angle, angle) {
                    match self.polish_bracket(rigid, a, b, best) {
                        Polish::AtRest(done) => return Ok(done),
                        // Converged on the stops either side, but not at rest (a stop that
                        // pulls, a balance that is not a minimum): no equilibrium here.
                        Polish::NotAtRest => {}
                        // A jump, not a root, with the same support either side: across it
                        // a wheel the chain stood on has its arm past the vertical and
                        // drops its load. The balance needs that arm at the vertical,
                        // beyond the trailing-arm model.
                        Polish::Failed if self.is_arm_jump(rigid, a, b) => {
                            arm_at_vertical.get_or_insert_with(|| {
                                self.past_vertical(rigid, b)
                                    .or_else(|| self.past_vertical(rigid, a))
                            });
                        }
                        Polish::Failed => unexplained += 1,
                    }
                }
            }
            previous = Some((angle, moment));
        }
        match nearest_start {
            _ if unexplained > 0 => Err(None),
            _ if let Some(Some(tipping)) = arm_at_vertical => Err(Some(tipping)),
            // No minimum (or only at an arm's vertical): M = −∂V/∂ψ > 0, the chain tips
            // towards larger ψ, nose-up.
            Some((_, moment)) => Err(tips(moment > 0.0)),
            None => Err(None),
        }
    }

    /// Whether the bisected sign change (a, b) is a jump of the moment with the same
    /// support on both sides (not the stop passing from one end wheel to another, which
    /// is the two-stop attitude).
    fn is_arm_jump(&self, rigid: &Rigid<'_>, a: f64, b: f64) -> bool {
        let (Some((m_a, at_a)), Some((m_b, at_b))) =
            (self.moment_at(rigid, a), self.moment_at(rigid, b))
        else {
            return false;
        };
        let jump = m_a.abs().min(m_b.abs()) > 1e-6 * self.moment_scale;
        let same_support = match (at_a.stop, at_b.stop) {
            (Some((wheel_a, _)), Some((wheel_b, _))) => wheel_a == wheel_b,
            _ => true,
        };
        jump && same_support
    }

    /// The first unit with a wheel whose arm points past the vertical at this link angle
    /// (the height from the force balance), as a [`Tipping`] at that unit's limit.
    fn past_vertical(&self, rigid: &Rigid<'_>, link_angle: f64) -> Option<Tipping> {
        let asm = &self.assembly;
        let support = self.support(rigid, link_angle, 1e-12)?;
        let pose = asm.pose(&rigid.shape, link_angle, support.hitch_height)?;
        (0..asm.unit_count()).find_map(|unit| {
            let mut past = false;
            asm.unit_wheels(
                &pose,
                unit,
                |_| false,
                |_, wheel| {
                    past |= wheel.mode == ArmMode::PastVertical;
                },
            );
            // Reported at the unit's own limit (its hanging or stopped arms vertical), a
            // property of the design, not of where the search met the jump.
            let bar = &asm.bars[unit];
            let free_arms = pose.unit_pitch(unit) >= 0.0;
            past.then_some(Tipping {
                unit,
                pitch_limit: if free_arms {
                    FRAC_PI_2 - bar.free_angle
                } else {
                    -FRAC_PI_2 - bar.stop_angle
                },
                free_arms,
            })
        })
    }

    /// Bisection on ψ for the moment balance (after the active-set Newton, before the
    /// stop sets). A sign change across a jump (the stop moving from one end wheel to
    /// another) is the two-stop attitude.
    pub(crate) fn bracketed(&self, rigid: &Rigid<'_>, best: &mut Residuals) -> Option<Converged> {
        let start = self.start_angle(rigid);
        let (m0, _) = self.moment_at(rigid, start)?;
        // Expand outwards on both sides until the moment changes sign.
        let mut bracket = None;
        let mut step = 0.005;
        'search: while step < 1.6 {
            for direction in [1.0, -1.0] {
                let angle = start + direction * step;
                let Some((m, _)) = self.moment_at(rigid, angle) else {
                    continue;
                };
                if m.signum() != m0.signum() {
                    let (low, high) = if direction > 0.0 {
                        (start, angle)
                    } else {
                        (angle, start)
                    };
                    bracket = Some((low, high));
                    break 'search;
                }
            }
            step *= 1.5;
        }
        let (low, high) = bracket?;
        self.solve_in_bracket(rigid, low, high, best)
    }

    /// The equilibrium between two link angles at which the pitch moment has opposite
    /// signs: bisection, then Newton on the stop set found.
    fn solve_in_bracket(
        &self,
        rigid: &Rigid<'_>,
        low: f64,
        high: f64,
        best: &mut Residuals,
    ) -> Option<Converged> {
        let (low, high) = self.bisect_moment(rigid, low, high)?;
        match self.polish_bracket(rigid, low, high, best) {
            Polish::AtRest(done) => Some(done),
            Polish::NotAtRest | Polish::Failed => None,
        }
    }

    /// Bisects the pitch moment's sign change between two link angles to round-off: the
    /// final (low, high).
    fn bisect_moment(&self, rigid: &Rigid<'_>, low: f64, high: f64) -> Option<(f64, f64)> {
        let (m_low, _) = self.moment_at(rigid, low)?;
        let low_negative = m_low < 0.0;
        let found = bisect(low, high, Stop::RelativeWidth(1e-15), |angle| {
            let (m, _) = self.moment_at(rigid, angle).ok_or(())?;
            Ok::<_, ()>(if m == 0.0 {
                Side::Root
            } else if (m < 0.0) == low_negative {
                Side::A
            } else {
                Side::B
            })
        })
        .ok()?;
        Some((found.a, found.b))
    }

    /// Newton from a bisected sign change, on the stop set either side of it has.
    fn polish_bracket(
        &self,
        rigid: &Rigid<'_>,
        low: f64,
        high: f64,
        best: &mut Residuals,
    ) -> Polish {
        let (Some((_, at_low)), Some((_, at_high))) =
            (self.moment_at(rigid, low), self.moment_at(rigid, high))
        else {
            return Polish::Failed;
        };
        let mut stops = StopSet::default();
        let mut x = [
            0.5 * (low + high),
            0.5 * (at_low.hitch_height + at_high.hitch_height),
            0.0,
            0.0,
        ];
        for support in [at_low, at_high] {
            if let Some((id, _)) = support.stop {
                stops = stops.with(id);
            }
        }
        for (slot, _) in stops.iter() {
            x[2 + slot] = 0.25 * self.assembly.weight / stops.len() as f64;
        }
        // Polish with Newton on the set the bracket found.
        // A bisected root is exact to round-off; Newton may stall just short of the
        // tolerance on a non-smooth piece (an arm near the vertical), which still balances
        // to 1e-10 of the weight.
        match self.newton_accepting(rigid, stops, x, best, POLISH_ACCEPTABLE) {
            Some(done) if self.feasible(&done) => Polish::AtRest(done),
            Some(_) => Polish::NotAtRest,
            None => Polish::Failed,
        }
    }

    /// The full attitude from a converged state.
    pub(crate) fn attitude(
        &self,
        rigid: &Rigid<'_>,
        done: &Converged,
        method: SolveMethod,
    ) -> StaticAttitude {
        let asm = &self.assembly;
        let pose = asm
            .pose(&rigid.shape, done.x[0], done.x[1])
            .expect("a converged state is a valid pose");
        let units = unit_attitudes(asm, &pose, |id| done.stops.slot(id).map(|s| done.x[2 + s]));
        let forces: Vec<UnitForces> = units
            .iter()
            .map(|_| UnitForces { net_traction: 0.0 })
            .collect();
        let joints = joint_attitudes(asm, rigid, &pose, &units, &forces, self.acceleration);
        StaticAttitude {
            units,
            joints,
            residuals: done.residuals,
            iterations: done.iterations,
            method,
        }
    }
}

/// Every joint's link, hitches and loads in a pose.
pub(crate) fn joint_attitudes(
    asm: &Assembly<'_>,
    rigid: &Rigid<'_>,
    pose: &ChainPose<'_, '_>,
    units: &[UnitAttitude],
    forces: &[UnitForces],
    acceleration: f64,
) -> Vec<JointAttitude> {
    let hitches: Vec<(Point, Point)> = (0..rigid.mechanism.len())
        .map(|k| pose.joint_hitches(k))
        .collect();
    let loads = joint_loads(asm.vehicle, units, &hitches, forces, acceleration);
    rigid
        .mechanism
        .iter()
        .zip(hitches)
        .zip(loads)
        .enumerate()
        .map(
            |(k, ((mechanism, (front_hitch, rear_hitch)), loads))| JointAttitude {
                mechanism: *mechanism,
                link_angle: pose.link_angle_of(k),
                front_hitch,
                rear_hitch,
                loads,
            },
        )
        .collect()
}

/// Every wheel and key point of every unit in a pose; `reaction_of` gives the stop
/// reaction (N, per side) of each wheel in the stop set, `None` for the others.
pub(crate) fn unit_attitudes(
    asm: &Assembly<'_>,
    pose: &ChainPose<'_, '_>,
    reaction_of: impl Fn(WheelId) -> Option<f64>,
) -> Vec<UnitAttitude> {
    let joints = asm.vehicle.joints().len();
    let hitches: Vec<(Point, Point)> = (0..joints).map(|k| pose.joint_hitches(k)).collect();
    (0..asm.unit_count())
        .map(|unit| {
            let mut wheels: Vec<WheelAttitude> = Vec::with_capacity(asm.wheel_count(unit));
            asm.unit_wheels(
                pose,
                unit,
                |wheel| reaction_of(WheelId { unit, wheel }).is_some(),
                |wheel, eval: WheelEval| {
                    let reaction = reaction_of(WheelId { unit, wheel });
                    let (state, load) = match (reaction, eval.mode) {
                        (Some(reaction), _) => {
                            let reaction = reaction.max(0.0);
                            (
                                WheelState::OnStop {
                                    stop_reaction: reaction,
                                },
                                eval.spring_load + reaction,
                            )
                        }
                        // A converged pose has no arm past the vertical; were there one, it
                        // would hang clear of the ground.
                        (None, ArmMode::Free | ArmMode::PastVertical) => (WheelState::Free, 0.0),
                        (None, _) => (WheelState::Spring, eval.spring_load),
                    };
                    wheels.push(WheelAttitude {
                        arm_angle: eval.arm_angle,
                        load,
                        state,
                        pivot: eval.pivot,
                        centre: eval.centre,
                        contact_point: Point::new(
                            eval.centre.x,
                            eval.centre.y - asm.envelope_radius,
                        ),
                    });
                },
            );
            let contact = contact_length(
                wheels
                    .iter()
                    .filter(|w| w.state != WheelState::Free)
                    .map(|w| w.centre.x),
            );
            let wheels_load = wheels.iter().map(|w| w.load).sum();
            UnitAttitude::from_parts(
                pose,
                unit,
                &hitches,
                wheels,
                (contact, wheels_load),
                Vec::new(),
            )
        })
        .collect()
}

/// The force balance at a fixed link angle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Support {
    pub(crate) hitch_height: f64,
    /// The wheel on its stop and its reaction (per side), when the bars alone cannot
    /// carry the weight.
    pub(crate) stop: Option<(WheelId, f64)>,
}
