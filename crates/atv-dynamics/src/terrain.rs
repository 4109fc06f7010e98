//! The static attitude on a terrain profile, at a given position along it.
//!
//! The vehicle's frame (X forward from joint 0's front hitch, Z up) is placed on the
//! terrain so that the first unit's track leading edge — the foremost point of its
//! sprocket envelope, radius r + h_t — lies at the terrain's x = `position`. The ground
//! under the frame is the terrain shifted ([`Shifted`]); the static solver stands each
//! road wheel where its envelope meets that ground. On level ground the static solver's
//! attitude is the answer, today's bit for bit, moved along the level to its position.
//! Elsewhere the track model places every pose it evaluates: the anchor is rigid on the
//! first unit, so the frame's offset along the terrain is a function of the pose, and the
//! placement holds at every Newton iterate (no placement loop around the solve). From no
//! nearby attitude, where that Newton fails (it must climb a corner with an envelope held
//! against its face), the frame is held still through each solve and moved by
//! `atv-numeric`'s safeguarded 1-D Newton on its offset, slope −1 (the fixed point of
//! "solve, measure the leading edge, move the frame"). A crossing's steps are started
//! from the secant through the last two solutions.
//!
//! Contacts (`docs/model.md`, "Contact on a profile", and [`crate::track`]): road wheels
//! on any ground (level, sloped, on a corner), terrain corners pressing on the straight
//! spans of the lower run (shared between the span's ends by the lever rule), and the
//! sprocket and idler envelopes resting on the terrain. Every ground force is vertical, at
//! its contact point; its normal and tangential components and the friction coefficient
//! it needs are reported with it. Where the ground under the vehicle is level and nothing
//! but road wheels bears, the attitude is the static solver's, bit for bit; elsewhere the
//! track model's Newton ([`crate::track`]) starts from it (or from a warm start).

use std::borrow::Cow;

use atv_kinematics::geometry::Point;
use atv_numeric::{SafeguardedOptions, Sample, Stopped, safeguarded_newton_1d};
use atv_terrain::{Ground, Shifted};
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::joints::UnitForces;
use crate::statics::{
    Hint, NoEquilibriumReason, Residuals, SolveError, SolveMethod, StaticAttitude, StaticSolver,
    UnitAttitude, WheelAttitude, WheelState, joint_attitudes,
};
pub use crate::track::ContactPart;
use crate::track::{
    Bearing, PlacedAt, Placement, PoseJacobian, TrackSolution, TrackSolveFailure, TrackWheelState,
};
use crate::track::{COMPLIANCE_DEPTH, CONTACT_TOLERANCE};

/// How many failed pose solves [`remembering_failed_solves`] keeps (the latest).
const REMEMBERED_FAILURES: usize = 32;

/// Failed pose solves, each with every input it was made from ([`solve_key`]).
type FailedSolves = Vec<(Vec<u64>, TrackSolveFailure)>;

thread_local! {
    /// The failed track-model pose solves of the current [`remembering_failed_solves`]
    /// scope on this thread; `None` outside one.
    static FAILED_SOLVES: std::cell::RefCell<Option<FailedSolves>> =
        const { std::cell::RefCell::new(None) };
}

/// Runs `f` with the track model's failed pose solves remembered: inside it, a pose
/// solve made again from every input the same bit for bit (strokes, where the ground
/// lies, the placement, the start, the arms' reaches, the carried Jacobian) returns the
/// failure it gave, without being made again. A crossing's step makes some twice: where
/// the last sample is the static solver's attitude (as the vehicle meets an obstacle),
/// the direct solve, the settle from that attitude and the fresh start all begin with
/// the same Newton from the same level pose. The answers are those without it.
///
/// For one vehicle on one ground (the caller's scope: a crossing's step): the vehicle
/// and the ground are not part of what is compared.
pub fn remembering_failed_solves<R>(f: impl FnOnce() -> R) -> R {
    /// Puts the enclosing scope's memo (or none) back, however `f` ends: a memo must not
    /// outlive its scope, where another vehicle or ground may be solved.
    struct Restore(Option<FailedSolves>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let outer = self.0.take();
            let _ = FAILED_SOLVES.try_with(|memo| {
                if let Ok(mut memo) = memo.try_borrow_mut() {
                    *memo = outer;
                }
            });
        }
    }
    let _restore = Restore(FAILED_SOLVES.with_borrow_mut(|memo| memo.replace(Vec::new())));
    f()
}

/// Every input of a pose solve but the vehicle and the ground, as bits.
fn solve_key(
    stroke_changes: &[f64],
    offset: f64,
    placement: &Placement<'_>,
    attempt: &Attempt<'_>,
    jacobian: Option<&PoseJacobian>,
) -> Vec<u64> {
    let mut key = Vec::with_capacity(48);
    key.extend(stroke_changes.iter().map(|v| v.to_bits()));
    key.push(offset.to_bits());
    match placement.at {
        PlacedAt::Anchor(anchor, at) => key.extend([anchor as u64, at.to_bits()]),
        PlacedAt::Offset(at) => key.extend([u64::MAX, at.to_bits()]),
    }
    let (psi, z, lambda) = attempt.start;
    key.extend([psi.to_bits(), z.to_bits(), lambda.to_bits()]);
    key.push(u64::from(attempt.thorough));
    match jacobian {
        Some(rows) => {
            key.push(1);
            key.extend(rows.iter().flatten().map(|v| v.to_bits()));
        }
        None => key.push(0),
    }
    for unit in attempt.reaches.iter() {
        key.push(unit.len() as u64);
        key.extend(unit.iter().map(|v| v.to_bits()));
    }
    key
}

/// A placement by a frame held still ([`placed_by_frame`]) converges when the anchor is
/// within this of the position, m.
const PLACEMENT_TOLERANCE: f64 = 1e-7;
/// A placement that stops short of the tolerance still stands within this, m.
const PLACEMENT_ACCEPTABLE: f64 = 1e-6;
/// Most solves spent on the placement.
const MAX_PLACEMENT_SOLVES: usize = 60;
/// How far below the ground a rigid point may sit: round-off only, m.
const GROUND_CLEARANCE: f64 = 1e-9;

/// One contact between a track side and the ground (forces per track side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// What touches.
    pub part: ContactPart,
    /// The contact point in the vehicle frame, m.
    pub point: Point,
    /// Unit normal out of the ground, (x, z).
    pub normal: (f64, f64),
    /// Normal force on the track, N, ≥ 0.
    pub normal_force: f64,
    /// Tangential force on the track along the ground, N, forward positive (the
    /// tangent is the normal turned clockwise: (1, 0) on level ground).
    pub tangential_force: f64,
    /// Whether the contact is at a terrain vertex or on a vertical face (an obstacle's
    /// edge, where a Coulomb coefficient applies) rather than on a straight stretch.
    pub on_edge: bool,
}

impl Contact {
    /// The friction coefficient the contact needs, |tangential| / normal (infinite when it
    /// has no normal force, as against a vertical face).
    pub fn required_friction(&self) -> f64 {
        if self.normal_force > 0.0 {
            self.tangential_force.abs() / self.normal_force
        } else if self.tangential_force.abs() > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// The friction a terrain attitude needs against what its contacts offer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCheck {
    /// The contact nearest to slipping (largest required / available), if any carries.
    pub part: Option<ContactPart>,
    /// The coefficient it needs.
    pub required: f64,
    /// The coefficient it has.
    pub available: f64,
}

impl FrictionCheck {
    /// Whether every contact has the friction it needs.
    pub fn holds(&self) -> bool {
        self.required <= self.available
    }
}

/// The smallest gap between the vehicle and the terrain, other than at its contacts.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// What comes closest, e.g. `units[0].sprocket envelope`, `units[1].rear hitch`.
    pub part: String,
    /// The gap, m (≥ 0 in any attitude returned).
    pub distance: f64,
}

/// The vehicle at rest on a terrain.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainAttitude {
    /// The attitude, points in the vehicle frame (X from joint 0's front hitch, Z the
    /// terrain's height).
    pub attitude: StaticAttitude,
    /// The terrain x of the vehicle frame's origin, m: terrain x = frame X + this.
    pub origin_x: f64,
    /// Every contact, front to back, per track side.
    pub contacts: Vec<Contact>,
    /// The smallest gap between a sprocket or idler envelope, a hanging wheel's envelope
    /// or a rigid point of a unit (pivots, hitches, centre of mass) and the terrain.
    pub clearance: Clearance,
    /// Solves spent placing the vehicle: static solves and track-model starts (one on level
    /// ground; a frame-held placement's every solve counted).
    pub placement_solves: usize,
    /// The rigid contacts (sprocket, idler, wheels on stops) held, to warm-start a
    /// neighbouring solve.
    start: TerrainStart,
}

/// Where a terrain solve ended, to start the next from.
#[derive(Debug, Clone, PartialEq)]
struct TerrainStart {
    hint: Hint,
    traction: f64,
    /// Every road wheel's reach (sin of its arm angle), per unit: where the arms'
    /// balance starts (which side of a corner a wheel is on).
    reaches: Vec<Vec<f64>>,
    /// The track model's last Jacobian, to start the next solve with.
    jacobian: Option<PoseJacobian>,
    /// Whether the track model (not the static solver) gave the attitude.
    track_model: bool,
    /// Where it was placed: the anchor and its terrain x, m.
    placed: Option<(Anchor, f64)>,
    /// The track model's solution the step before, at the same anchor: its position (m),
    /// (ψ, Z_A, λ) and reaches. With this one, the secant predictor of the next.
    before: Option<(f64, TrackStart, ArmReaches)>,
}

impl TerrainStart {
    /// (ψ, Z_A, λ) where it ended.
    fn pose(&self) -> TrackStart {
        (self.hint.link_angle, self.hint.hitch_height, self.traction)
    }

    /// The secant predictor at `anchor`'s terrain x = `position`: (ψ, Z_A, λ) and the
    /// reaches carried on along the line through the last two solutions, when both are
    /// the track model's and the new position is no further from the last than twice
    /// their distance. (The reaches carried too, not held: at 1 mm steps on the 400 mm
    /// wall the arms' balance before the coupled Newton then takes fewer force runs.)
    fn predicted(&self, anchor: Anchor, position: f64) -> Option<(TrackStart, ArmReaches)> {
        let (placed, at) = self.placed?;
        let (before_at, before, before_reaches) = self.before.as_ref()?;
        let before_at = *before_at;
        let run = at - before_at;
        if placed != anchor || !self.track_model || run.abs() < 1e-12 {
            return None;
        }
        let f = (position - at) / run;
        if !(0.0..=2.0).contains(&f) {
            return None;
        }
        let now = self.pose();
        let pose = (
            now.0 + f * (now.0 - before.0),
            now.1 + f * (now.1 - before.1),
            now.2 + f * (now.2 - before.2),
        );
        let reaches = self
            .reaches
            .iter()
            .zip(before_reaches)
            .map(|(now, before)| {
                if now.len() == before.len() {
                    now.iter()
                        .zip(before)
                        .map(|(n, b)| n + f * (n - b))
                        .collect()
                } else {
                    now.clone()
                }
            })
            .collect();
        Some((pose, reaches))
    }
}

impl TerrainAttitude {
    /// Drops what only the next step's warm start uses (the arms' reaches, the carried
    /// Jacobian, the predictor's last solution): for an attitude kept as a record once a
    /// later one is the start (a crossing's every sample but the last). As a start it
    /// is then a cold one (the pose alone, every arm hanging free).
    pub fn forget_warm_start(&mut self) {
        self.start.reaches = Vec::new();
        self.start.jacobian = None;
        self.start.before = None;
    }

    /// The contact nearest to slipping against what `ground` offers there: its
    /// `friction_coefficient` on straight stretches, its `edge_friction_coefficient` on
    /// terrain vertices and vertical faces. Every contact uses the same fraction of its
    /// own (the traction model), so where several are as near, the one needing the most.
    pub fn friction_check(&self, ground: &atv_vehicle::Ground) -> FrictionCheck {
        let soil = ground.friction_coefficient;
        let edge = ground.edge_friction_coefficient;
        let mut worst = FrictionCheck {
            part: None,
            required: 0.0,
            available: soil,
        };
        let mut worst_ratio = -1.0;
        for contact in &self.contacts {
            let available = if contact.on_edge { edge } else { soil };
            let required = contact.required_friction();
            let ratio = if available > 0.0 {
                required / available
            } else if required > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            // Equal within round-off: the same utilisation; then the one needing more, and
            // of those needing as much (within round-off) the first listed, so that the
            // part named does not turn on the last bit of a solve.
            let nearer = ratio > worst_ratio + 1e-12
                || (ratio >= worst_ratio - 1e-12 && required > worst.required + 1e-12);
            if nearer {
                worst_ratio = worst_ratio.max(ratio);
                worst = FrictionCheck {
                    part: Some(contact.part),
                    required,
                    available,
                };
            }
        }
        worst
    }
}

/// Why there is no attitude on the terrain at the position.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TerrainSolveError {
    /// The static solve failed (strokes, cannot stand, below the ground, no equilibrium).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A sprocket or idler envelope runs into a face of the terrain: the vehicle cannot
    /// stand there without climbing it (no contact force at a face can hold it up).
    #[error(
        "at position {:.1} mm {part} would cut {:.2} mm into a face of the terrain (at x = {:.1} mm, z = {:.1} mm): \
         the vehicle runs into the obstacle there",
        position * 1e3, depth * 1e3, point_x * 1e3, point_z * 1e3
    )]
    Blocked {
        /// The position asked for, m.
        position: f64,
        /// The part, e.g. `units[0].sprocket envelope`.
        part: String,
        /// How far it cuts in, m.
        depth: f64,
        /// Where, terrain x, m.
        point_x: f64,
        /// Where, z, m.
        point_z: f64,
    },
    /// The placement did not converge (the attitude jumps as the vehicle moves).
    #[error(
        "no attitude puts the track's leading edge at {:.3} mm: the nearest placement leaves it {:.3} mm away",
        position * 1e3, miss * 1e3
    )]
    Placement {
        /// The position asked for, m.
        position: f64,
        /// The leading edge's distance from it at the last placement, m.
        miss: f64,
    },
}

/// The first unit's track leading edge in the vehicle frame: its sprocket centre's X plus
/// the envelope radius.
fn leading_edge(vehicle: &Vehicle, attitude: &StaticAttitude) -> f64 {
    attitude.units[0].sprocket.x + vehicle.track().wheel_centre_height()
}

/// Solves the static attitude at `stroke_changes` (m, chain order) on `ground` (in its own
/// x), with the first unit's track leading edge at ground x = `position` (m).
///
/// ```
/// use atv_dynamics::{StaticSolver, solve_on_terrain};
/// use atv_terrain::Flat;
/// use atv_vehicle::Vehicle;
///
/// let vehicle = Vehicle::paper();
/// // On level ground the terrain solve is the flat one, wherever the vehicle stands.
/// let on = solve_on_terrain(&vehicle, &Flat::LEVEL, &[-0.026, -0.026], 1.5)?;
/// let flat = StaticSolver::new(&vehicle).solve_common(-0.026)?;
/// assert!((on.attitude.units[0].pitch - flat.units[0].pitch).abs() < 1e-9);
/// assert!(on.contacts.iter().all(|c| c.normal_force >= 0.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// [`TerrainSolveError`]: the strokes, no attitude (cannot stand, a rigid part below the
/// ground, no equilibrium), a sprocket or idler into a face ([`TerrainSolveError::Blocked`]),
/// or no placement.
pub fn solve_on_terrain(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    position: f64,
) -> Result<TerrainAttitude, TerrainSolveError> {
    solve_on_terrain_from(vehicle, ground, stroke_changes, position, None)
}

/// The point of the vehicle a terrain position places.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Anchor {
    /// The first unit's track leading edge: the foremost point of its sprocket envelope
    /// (`atv attitude --position-mm`, the paper's start distance).
    #[default]
    LeadingEdge,
    /// The first unit's first suspension pivot p_11: the point whose travel the wall
    /// planner's path measures.
    FrontPivot,
}

impl Anchor {
    /// The anchor's x in the frame of `pose` (as [`Anchor::x`] of its attitude), with the
    /// envelope radius `radius`.
    pub(crate) fn pose_x(self, pose: &atv_kinematics::ChainPose<'_, '_>, radius: f64) -> f64 {
        match self {
            Anchor::LeadingEdge => pose.body(0).sprocket().x + radius,
            Anchor::FrontPivot => pose.pivot_line(0).0.x,
        }
    }

    /// ∂[`Anchor::pose_x`]/∂ψ: the leading edge moves with the sprocket's centre.
    pub(crate) fn pose_x_rate(self, pose: &atv_kinematics::ChainPose<'_, '_>) -> f64 {
        let point = match self {
            Anchor::LeadingEdge => pose.body(0).sprocket(),
            Anchor::FrontPivot => pose.pivot_line(0).0,
        };
        pose.turn_rate(point).x
    }

    /// The anchor's x in the frame of `attitude`.
    fn x(self, vehicle: &Vehicle, attitude: &StaticAttitude) -> f64 {
        match self {
            Anchor::LeadingEdge => leading_edge(vehicle, attitude),
            Anchor::FrontPivot => attitude.units[0].wheels[0].pivot.x,
        }
    }
}

/// [`solve_on_terrain`] from a nearby attitude (the last step of a crossing): its
/// placement, pose and rigid contacts start the solve, so that the vehicle follows the
/// branch it is on as it moves.
///
/// # Errors
///
/// As [`solve_on_terrain`].
pub fn solve_on_terrain_from(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    position: f64,
    near: Option<&TerrainAttitude>,
) -> Result<TerrainAttitude, TerrainSolveError> {
    solve_on_terrain_at(
        vehicle,
        ground,
        stroke_changes,
        Anchor::LeadingEdge,
        position,
        near,
    )
}

/// [`solve_on_terrain_from`] with the vehicle's `anchor` point at terrain x = `position`.
///
/// # Errors
///
/// As [`solve_on_terrain`].
pub fn solve_on_terrain_at(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    anchor: Anchor,
    position: f64,
    near: Option<&TerrainAttitude>,
) -> Result<TerrainAttitude, TerrainSolveError> {
    solve_placed(
        vehicle,
        ground,
        stroke_changes,
        anchor,
        position,
        near,
        Settling::No,
    )
}

/// [`solve_on_terrain_at`] from `near` by the Newton starts that continue its branch
/// only: the coupled Newton and the nested one with the carried Jacobian, not the
/// nested Newton with a Jacobian differenced at every iterate that is their last resort.
/// For a start whose branch has ended, asked again further on (a crossing's drop: each
/// step tries the attitude before the drop, then settles or starts afresh): over the six
/// obstacle capabilities of the paper vehicle that last resort failed there every time it
/// was tried (195 times, 54,700 evaluations; 7 % of the trench capability's instructions).
/// Where a branch may still go on (a sub-step towards its end) it is no substitute: the
/// last resort finds the branch again there (without it the three-unit chain's step-down
/// capability fell from 698 to 110 mm). From an attitude of the static solver's (level
/// ground under the vehicle) its track-model starts go without the last resort too, and
/// the frame-held placement that follows where they fail is [`solve_on_terrain_at`]'s.
///
/// # Errors
///
/// As [`solve_on_terrain`].
pub fn continue_on_terrain_at(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    anchor: Anchor,
    position: f64,
    near: &TerrainAttitude,
) -> Result<TerrainAttitude, TerrainSolveError> {
    solve_placed(
        vehicle,
        ground,
        stroke_changes,
        anchor,
        position,
        Some(near),
        Settling::Continuing,
    )
}

/// [`solve_on_terrain_at`] where the branch of `near` has ended (the pose it stood in
/// stops existing as the vehicle moves: it tips over an edge, or drops off a corner):
/// the equilibrium the vehicle settles into, the nearest stable one found turning the
/// chain from `near` either way (up to ±30°); none where that nearest one has no
/// equilibrium to solve (the moment jumps through zero).
///
/// `failed`: what [`solve_on_terrain_at`] from the same `near`, under the same strokes at
/// the same position, returned, where the caller has it. A `NoEquilibrium` there says
/// how the Newton starts this solve begins with end (the same inputs, the same failure):
/// they are not made again, only the settling, and the answer or error is the one they
/// would give. (Where `near` is not the track model's, or the ground under it is level
/// again, this solve's starts differ from that one's, and are made.)
///
/// # Errors
///
/// As [`solve_on_terrain`].
pub fn settle_on_terrain_at(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    anchor: Anchor,
    position: f64,
    near: &TerrainAttitude,
    failed: Option<&TerrainSolveError>,
) -> Result<TerrainAttitude, TerrainSolveError> {
    let settling = match failed {
        Some(failed @ TerrainSolveError::Solve(SolveError::NoEquilibrium { .. })) => {
            Settling::Only(failed)
        }
        _ => Settling::AfterNewton,
    };
    solve_placed(
        vehicle,
        ground,
        stroke_changes,
        anchor,
        position,
        Some(near),
        settling,
    )
}

/// Whether a solve settles (the scan for the nearest stable attitude) where its Newton
/// starts find none.
#[derive(Clone, Copy)]
enum Settling<'e> {
    /// The Newton starts only.
    No,
    /// The Newton starts that continue a branch only ([`continue_on_terrain_at`]).
    Continuing,
    /// The Newton starts, then the settling.
    AfterNewton,
    /// The settling only: the Newton starts from the same start failed with this.
    Only(&'e TerrainSolveError),
}

fn solve_placed(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    anchor: Anchor,
    position: f64,
    near: Option<&TerrainAttitude>,
    settle: Settling<'_>,
) -> Result<TerrainAttitude, TerrainSolveError> {
    // Frame x = terrain x + offset (Shifted's offset is where the terrain's x = 0 lies in
    // the frame): the anchor at frame x a stands at terrain a − offset. The static
    // solver's answer is placed after it is solved (it stands on level ground, where the
    // placement does not change it); the track model places every pose it evaluates.
    let offset = match near {
        Some(near) => anchor.x(vehicle, &near.attitude) - position,
        None => {
            let level = StaticSolver::new(vehicle).solve(stroke_changes)?;
            anchor.x(vehicle, &level) - position
        }
    };
    let anchored = Placement {
        terrain: ground,
        at: PlacedAt::Anchor(anchor, position),
    };
    // Back on ground level under the whole vehicle after an obstacle, the static solver's
    // answer stands again, as it did before the vehicle met the obstacle: the track
    // model's start is handed on as a level one.
    let level_again = near
        .filter(|n| {
            n.start.track_model
                && level_height_under(vehicle, &anchored.ground(-n.origin_x), &n.attitude).is_some()
        })
        .map(|n| TerrainStart {
            track_model: false,
            jacobian: None,
            ..n.start.clone()
        });
    // A known failure of the Newton starts is that of these starts only.
    let settle = match settle {
        Settling::Only(_)
            if level_again.is_some() || !near.is_some_and(|n| n.start.track_model) =>
        {
            Settling::AfterNewton
        }
        other => other,
    };
    let mut memo = StaticMemo::default();
    let solved = solve_placed_at(
        vehicle,
        &anchored,
        offset,
        stroke_changes,
        level_again.as_ref().or(near.map(|n| &n.start)),
        position,
        settle,
        &mut memo,
    );
    let mut solved = match solved {
        Ok(solved) => solved,
        // From no nearby attitude of the track model (a fresh start, or the static
        // solver's on level ground as the vehicle meets an obstacle) the anchored Newton
        // may have to climb a corner with an envelope held against its face; a frame held
        // still lets the pose leave the face first, then the frame is moved on.
        Err(error) if !near.is_some_and(|n| n.start.track_model) => placed_by_frame(
            vehicle,
            ground,
            stroke_changes,
            (anchor, position),
            offset,
            near.map(|n| &n.start),
            &mut memo,
        )
        .map_err(|_| error)?,
        Err(error) => return Err(error),
    };
    solved.start.placed = Some((anchor, position));
    solved.start.before = near
        .map(|n| &n.start)
        .filter(|s| s.track_model && solved.start.track_model)
        .and_then(|s| {
            let (placed, at) = s.placed?;
            (placed == anchor).then(|| (at, s.pose(), s.reaches.clone()))
        });
    let shifted = anchored.ground(solved.offset);
    let contacts = solved
        .bearings
        .iter()
        .map(|b| contact_of(b, solved.start.traction))
        .collect::<Vec<_>>();
    let clearance = clearance(vehicle, &shifted, &solved.attitude, &solved.bearings);
    Ok(TerrainAttitude {
        attitude: solved.attitude,
        origin_x: -solved.offset,
        contacts,
        clearance,
        placement_solves: solved.solves,
        start: solved.start,
    })
}

/// The attitude with `anchor` at terrain x = `position`, found by moving a frame held
/// still through each solve: safeguarded Newton on the frame's offset (from `start`),
/// each solve started from the last (the first from `near`).
fn placed_by_frame(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    stroke_changes: &[f64],
    (anchor, position): (Anchor, f64),
    start: f64,
    near: Option<&TerrainStart>,
    memo: &mut StaticMemo,
) -> Result<Solved, TerrainSolveError> {
    let mut solves = 0;
    let mut last: Option<Solved> = None;
    let mut failure: Option<TerrainSolveError> = None;
    let mut solve = |offset: f64| -> Result<f64, SolveError> {
        let placement = Placement {
            terrain: ground,
            at: PlacedAt::Offset(offset),
        };
        let from = last.as_ref().map(|s| &s.start).or(near);
        let solved = match solve_placed_at(
            vehicle,
            &placement,
            offset,
            stroke_changes,
            from,
            position,
            Settling::No,
            memo,
        ) {
            Ok(solved) => solved,
            Err(TerrainSolveError::Solve(error)) => return Err(error),
            Err(other) => {
                failure = Some(other);
                return Err(SolveError::NoEquilibrium {
                    stroke_changes: stroke_changes.to_vec(),
                    // Never shown: the closure's real failure is kept in `failure`.
                    reason: NoEquilibriumReason::TrackModel { norm: f64::NAN },
                    residuals: Residuals::default(),
                });
            }
        };
        solves += solved.solves;
        let miss = anchor.x(vehicle, &solved.attitude) - offset - position;
        last = Some(solved);
        Ok(miss)
    };
    let first = match solve(start) {
        Ok(first) => first,
        Err(error) => return Err(failure.take().unwrap_or(TerrainSolveError::Solve(error))),
    };
    if first.abs() > PLACEMENT_TOLERANCE {
        // g(offset) = miss falls with slope −1 (plus the attitude's small dependence on
        // the placement): Newton inside a bracket of ±10 m, the slope −1 at first and then
        // the secant of the last two solves (held within [−2, −0.5]).
        let span = 10.0;
        let mut previous = (start, first);
        let root = safeguarded_newton_1d(
            start - span,
            start + span,
            Sample {
                x: start,
                value: first,
                slope: -1.0,
            },
            &SafeguardedOptions {
                value_tolerance: PLACEMENT_TOLERANCE,
                width: 1e-15,
                max_iterations: MAX_PLACEMENT_SOLVES,
            },
            |offset| {
                let miss = solve(offset)?;
                let run = offset - previous.0;
                let slope = if run.abs() > 1e-12 {
                    ((miss - previous.1) / run).clamp(-2.0, -0.5)
                } else {
                    -1.0
                };
                previous = (offset, miss);
                Ok((miss, slope))
            },
        );
        let root = match root {
            Ok(root) => root,
            Err(error) => return Err(failure.take().unwrap_or(TerrainSolveError::Solve(error))),
        };
        // A placement that stalls within a micrometre (the compliant contacts' round-off
        // moving the attitude with the frame) stands.
        if root.stopped != Stopped::Root && root.last.value.abs() > PLACEMENT_ACCEPTABLE {
            return Err(TerrainSolveError::Placement {
                position,
                miss: root.last.value,
            });
        }
    }
    let mut solved = last.ok_or(TerrainSolveError::Placement {
        position,
        miss: first,
    })?;
    solved.solves = solves;
    Ok(solved)
}

/// The static solver's answer from no start at one frame offset (its bits), kept through
/// one placement: a fresh start's frame-held placement ([`placed_by_frame`]) begins at
/// the offset the anchored solve was tried at, and on ground that is not level the
/// static solver can take milliseconds (every stop set, the bracketed scan) to give it.
#[derive(Default)]
struct StaticMemo(Option<(u64, Result<StaticAttitude, SolveError>)>);

/// One placed solve.
struct Solved {
    attitude: StaticAttitude,
    bearings: Vec<Bearing>,
    start: TerrainStart,
    /// Where the terrain's x = 0 lies in the frame, m.
    offset: f64,
    /// Static solves and track-model solves spent.
    solves: usize,
}

/// A bearing's force (x, z), N per side, at traction utilisation λ.
fn force_of(bearing: &Bearing, utilisation: f64) -> (f64, f64) {
    let force = bearing.force(utilisation);
    (force.x, force.y)
}

/// The contact as reported: its normal force and its tangential one, λ μ_i times it
/// along the tangent t = (n_z, −n_x) (forward along level ground).
fn contact_of(bearing: &Bearing, utilisation: f64) -> Contact {
    let n = bearing.normal;
    Contact {
        part: bearing.part,
        point: bearing.point,
        normal: (n.x, n.y),
        normal_force: bearing.normal_force,
        tangential_force: bearing.tangential_force(utilisation),
        on_edge: bearing.on_edge,
    }
}

/// The static solver's attitude placed on level ground: solved with the terrain's x = 0
/// at frame x = `offset`, then moved so that the anchor is at the position. It stands
/// when the ground is level under the whole vehicle, at the same height, both where it
/// was solved and where it is placed (only road wheels bear there, each on a vertical
/// normal, and the attitude does not depend on where along the level it stands).
fn level_placed(
    vehicle: &Vehicle,
    placement: &Placement<'_>,
    offset: f64,
    attitude: &StaticAttitude,
) -> Option<f64> {
    let height = |offset: f64| level_height_under(vehicle, &placement.ground(offset), attitude);
    let solved_on = height(offset)?;
    let placed = placed_offset(vehicle, placement, attitude);
    let placed_on = height(placed)?;
    (placed_on.to_bits() == solved_on.to_bits()).then_some(placed)
}

/// Where `placement` puts the terrain's x = 0 in the frame of `attitude`.
fn placed_offset(vehicle: &Vehicle, placement: &Placement<'_>, attitude: &StaticAttitude) -> f64 {
    match placement.at {
        PlacedAt::Anchor(anchor, position) => anchor.x(vehicle, attitude) - position,
        PlacedAt::Offset(offset) => offset,
    }
}

/// The attitude placed by `placement`, the static solver tried first with the terrain's
/// x = 0 at frame x = `offset`; `position` is the position asked for (to report); `memo`
/// keeps the static solver's answer from no start for another solve at the same offset.
#[allow(clippy::too_many_arguments)]
fn solve_placed_at(
    vehicle: &Vehicle,
    placement: &Placement<'_>,
    offset: f64,
    stroke_changes: &[f64],
    start: Option<&TerrainStart>,
    position: f64,
    settle: Settling<'_>,
    memo: &mut StaticMemo,
) -> Result<Solved, TerrainSolveError> {
    let mut solves = 0;
    // The static solver where the start was not the track model's, placed where the
    // ground under it is level (moved there when it was solved on another level).
    let mut offset = offset;
    let mut standard = None;
    if !start.is_some_and(|s| s.track_model) {
        for _ in 0..2 {
            let shifted = placement.ground(offset);
            let solver = StaticSolver::on_ground(vehicle, &shifted);
            let solved = match (start, &memo.0) {
                (None, Some((at, known))) if *at == offset.to_bits() => known.clone(),
                _ => solver.solve_from(stroke_changes, start.map(|s| &s.hint)),
            };
            if start.is_none() {
                memo.0 = Some((offset.to_bits(), solved.clone()));
            }
            solves += 1;
            let placed = match &solved {
                Ok(attitude) => level_placed(vehicle, placement, offset, attitude),
                Err(_) => None,
            };
            if let Some(placed) = placed
                && let Ok(attitude) = solved
            {
                return Ok(level_solved(vehicle, placement, placed, attitude, solves));
            }
            // Level where it would be placed but not where it was solved: once more there.
            let retry = solved.as_ref().ok().and_then(|attitude| {
                let placed = placed_offset(vehicle, placement, attitude);
                level_height_under(vehicle, &placement.ground(placed), attitude).map(|_| placed)
            });
            standard = Some(solved);
            match retry {
                Some(placed) if (placed - offset).abs() > 0.0 => offset = placed,
                _ => break,
            }
        }
    }
    let shifted = placement.ground(offset);
    let solver = StaticSolver::on_ground(vehicle, &shifted);
    let asm = &solver.assembly;
    let rigid = solver.rigid(stroke_changes)?;
    // A prediction is tried once, with the carried Jacobian only; a continuing solve tries
    // every start without the every-iterate Jacobian.
    let mut attempts: Vec<Attempt<'_>> = Vec::new();
    let continuing = matches!(settle, Settling::Continuing);
    // Where the Newton starts are known to fail, only the settling is tried.
    if !matches!(settle, Settling::Only(_)) {
        if let Some(start) = start
            && let PlacedAt::Anchor(anchor, at) = placement.at
            && let Some((predicted, reaches)) = start.predicted(anchor, at)
        {
            attempts.push(Attempt::new(predicted, Cow::Owned(reaches)).quick());
        }
        if let Some(start) = start {
            attempts.push(Attempt {
                thorough: !continuing,
                ..Attempt::new(start.pose(), Cow::Borrowed(&start.reaches))
            });
        }
        if let Some(Ok(attitude)) = &standard {
            let hint = attitude.hint();
            attempts.push(Attempt {
                thorough: !continuing,
                ..Attempt::new(
                    (hint.link_angle, hint.hitch_height, 0.0),
                    Cow::Owned(arm_reaches(attitude)),
                )
            });
        }
        if attempts.is_empty() {
            // A start on the level attitude, raised until no road wheel is below the ground
            // under it (raised to the ground under the leading edge, a vehicle whose nose is
            // over a trench would start with its rear unit a trench deep in the ground, and
            // the track model would climb out of it in short steps and fail).
            let level = StaticSolver::new(vehicle).solve(stroke_changes)?;
            let hint = level.hint();
            let radius = vehicle.track().wheel_centre_height();
            let raise = level
                .units
                .iter()
                .flat_map(|unit| &unit.wheels)
                .map(|wheel| shifted.centre_height(wheel.centre.x, radius) - wheel.centre.y)
                .fold(f64::NEG_INFINITY, f64::max);
            attempts.push(Attempt::new(
                (hint.link_angle, hint.hitch_height + raise, 0.0),
                Cow::Owned(arm_reaches(&level)),
            ));
        }
    }
    if let Some(start) = start.filter(|_| !matches!(settle, Settling::No | Settling::Continuing)) {
        attempts.push(Attempt {
            settle: true,
            ..Attempt::new(start.pose(), Cow::Borrowed(&start.reaches))
        });
    }
    // The Newton starts' failure comes first, as it would had they been made here.
    let mut failure = match settle {
        Settling::Only(failed) => Some(failed.clone()),
        _ => None,
    };
    let mut blocked_at = None;
    let jacobian = start.and_then(|s| s.jacobian);
    for attempt in attempts {
        if attempt.predicted && jacobian.is_none() {
            continue;
        }
        solves += 1;
        let solution = if attempt.settle {
            asm.settle_tracks(&rigid, placement, attempt.start, &attempt.reaches)
        } else {
            let key = FAILED_SOLVES.with_borrow(Option::is_some).then(|| {
                solve_key(
                    stroke_changes,
                    offset,
                    placement,
                    &attempt,
                    jacobian.as_ref(),
                )
            });
            let known = key.as_ref().and_then(|key| {
                FAILED_SOLVES.with_borrow(|memo| {
                    memo.as_ref()?
                        .iter()
                        .find(|(made, _)| made == key)
                        .map(|(_, failure)| failure.clone())
                })
            });
            match known {
                Some(failure) => Err(failure),
                None => {
                    let solved = asm.solve_tracks(
                        &rigid,
                        placement,
                        attempt.start,
                        &attempt.reaches,
                        jacobian.as_ref(),
                        attempt.thorough,
                    );
                    if let (Some(key), Err(failure)) = (key, &solved) {
                        FAILED_SOLVES.with_borrow_mut(|memo| {
                            if let Some(memo) = memo {
                                if memo.len() == REMEMBERED_FAILURES {
                                    memo.remove(0);
                                }
                                memo.push((key, failure.clone()));
                            }
                        });
                    }
                    solved
                }
            }
        };
        match solution {
            Ok(solution) => {
                let offset = solution.offset;
                let shifted = placement.ground(offset);
                let attitude = track_attitude(&solver, &rigid, &solution);
                if let Some((point, height)) = attitude.lowest_rigid_clearance(&shifted)
                    && height < -GROUND_CLEARANCE
                {
                    failure = Some(TerrainSolveError::Solve(SolveError::BelowGround {
                        stroke_changes: stroke_changes.to_vec(),
                        point: point.to_string(),
                        height,
                    }));
                    continue;
                }
                let bearings: Vec<Bearing> = solution
                    .tracks
                    .iter()
                    .flat_map(|t| t.bearings.clone())
                    .collect();
                // A sprocket or idler pressed further into a face than the contact's
                // compliance (its whole weight's sinking) is not leaning on the obstacle
                // but running into it.
                let blocked = bearings.iter().find(|b| {
                    matches!(
                        b.part,
                        ContactPart::Sprocket { .. } | ContactPart::Idler { .. }
                    ) && b.normal.x.abs() > b.normal.y.abs()
                        && b.depth > COMPLIANCE_DEPTH
                });
                // Another start may find the vehicle climbing instead: the blocked
                // answer stands only when none does.
                if let Some(b) = blocked {
                    blocked_at.get_or_insert(TerrainSolveError::Blocked {
                        position,
                        part: format!("{} envelope", b.part),
                        depth: b.depth,
                        point_x: b.point.x - offset,
                        point_z: b.point.y,
                    });
                    continue;
                }
                return Ok(Solved {
                    start: TerrainStart {
                        hint: attitude.hint(),
                        traction: solution.traction_utilisation,
                        reaches: solution.tracks.iter().map(|t| t.reaches.clone()).collect(),
                        jacobian: solution.jacobian,
                        track_model: true,
                        placed: None,
                        before: None,
                    },
                    attitude,
                    bearings,
                    offset,
                    solves,
                });
            }
            Err(TrackSolveFailure::NoEquilibrium { norm }) => {
                failure.get_or_insert(TerrainSolveError::Solve(SolveError::NoEquilibrium {
                    stroke_changes: stroke_changes.to_vec(),
                    reason: NoEquilibriumReason::TrackModel { norm },
                    residuals: Residuals::default(),
                }));
            }
        }
    }
    if let Some(blocked) = blocked_at {
        return Err(blocked);
    }
    // A sprocket or idler pushed into a face says why better than the Newton's failure.
    if let Some(Ok(attitude)) = &standard {
        let radius = vehicle.track().wheel_centre_height();
        for (unit, body) in attitude.units.iter().enumerate() {
            for (name, centre) in [("sprocket", body.sprocket), ("idler", body.idler)] {
                let near = shifted.nearest(centre);
                let depth = near.penetration(radius);
                if depth > CONTACT_TOLERANCE && near.normal.x.abs() > near.normal.y.abs() {
                    return Err(TerrainSolveError::Blocked {
                        position,
                        part: format!("units[{unit}].{name} envelope"),
                        depth,
                        point_x: near.point.x - offset,
                        point_z: near.point.y,
                    });
                }
            }
        }
    }
    // The static solver's own refusal says more than the track model's failure when the
    // vehicle cannot stand at all.
    if let Some(Err(error)) = standard
        && !matches!(error, SolveError::NoEquilibrium { .. })
        && failure.as_ref().is_none_or(|f| {
            matches!(
                f,
                TerrainSolveError::Solve(SolveError::NoEquilibrium { .. })
            )
        })
    {
        return Err(TerrainSolveError::Solve(error));
    }
    Err(
        failure.unwrap_or(TerrainSolveError::Solve(SolveError::NoEquilibrium {
            stroke_changes: stroke_changes.to_vec(),
            reason: NoEquilibriumReason::TrackModel {
                norm: f64::INFINITY,
            },
            residuals: Residuals::default(),
        })),
    )
}

/// The static solver's attitude on level ground, placed at `offset`: its contacts are
/// its own wheel loads.
fn level_solved(
    vehicle: &Vehicle,
    placement: &Placement<'_>,
    offset: f64,
    attitude: StaticAttitude,
    solves: usize,
) -> Solved {
    let shifted = placement.ground(offset);
    let mut bearings = Vec::new();
    for (unit, body) in attitude.units.iter().enumerate() {
        for (wheel, w) in body.wheels.iter().enumerate() {
            if w.load > 0.0 {
                let near = shifted.nearest(w.centre);
                bearings.push(Bearing {
                    part: ContactPart::Wheel(crate::WheelId { unit, wheel }),
                    point: near.point,
                    normal: near.normal,
                    normal_force: w.load,
                    depth: 0.0,
                    on_edge: false,
                    friction: vehicle.ground().friction_coefficient,
                });
            }
        }
    }
    Solved {
        start: TerrainStart {
            hint: attitude.hint(),
            traction: 0.0,
            reaches: arm_reaches(&attitude),
            jacobian: None,
            track_model: false,
            placed: None,
            before: None,
        },
        attitude,
        bearings,
        offset,
        solves,
    }
}

/// One start of the track model.
struct Attempt<'a> {
    /// (ψ, Z_A, λ).
    start: TrackStart,
    /// Borrowed from the nearby attitude's warm start where they are its (every step
    /// lists that start after the prediction, which usually stands).
    reaches: Cow<'a, [Vec<f64>]>,
    /// Whether every fallback is tried (not only the carried Jacobian).
    thorough: bool,
    /// A prediction: tried only with a carried Jacobian.
    predicted: bool,
    /// Whether it is a settling scan rather than a Newton from the start.
    settle: bool,
}

impl<'a> Attempt<'a> {
    fn new(start: TrackStart, reaches: Cow<'a, [Vec<f64>]>) -> Self {
        Attempt {
            start,
            reaches,
            thorough: true,
            predicted: false,
            settle: false,
        }
    }

    /// Tried once, with the carried Jacobian only (a prediction).
    fn quick(self) -> Self {
        Attempt {
            thorough: false,
            predicted: true,
            ..self
        }
    }
}

/// Every road wheel's reach (sin of its arm angle), unit by unit.
fn arm_reaches(attitude: &StaticAttitude) -> Vec<Vec<f64>> {
    attitude
        .units
        .iter()
        .map(|unit| unit.wheels.iter().map(|w| w.arm_angle.sin()).collect())
        .collect()
}

/// Every road wheel's reach, per unit (see [`arm_reaches`]).
type ArmReaches = Vec<Vec<f64>>;

/// (ψ, Z_A, μ) to start the track model from.
type TrackStart = (f64, f64, f64);

/// The wheel-centre height of the ground under the whole vehicle of `attitude` where it
/// is level there, from behind the rearmost envelope and arm to ahead of the foremost.
fn level_height_under(
    vehicle: &Vehicle,
    ground: &dyn Ground,
    attitude: &StaticAttitude,
) -> Option<f64> {
    let radius = vehicle.track().wheel_centre_height();
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for body in &attitude.units {
        let points = [body.sprocket, body.idler]
            .into_iter()
            .chain(body.wheels.iter().flat_map(|w| [w.pivot, w.centre]));
        for p in points {
            low = low.min(p.x);
            high = high.max(p.x);
        }
    }
    if !low.is_finite() {
        return None;
    }
    ground.level_centre_height(low, high, radius)
}

/// The static attitude of a track-model solution.
fn track_attitude(
    solver: &StaticSolver<'_>,
    rigid: &crate::assembly::Rigid<'_>,
    solution: &TrackSolution,
) -> StaticAttitude {
    let asm = &solver.assembly;
    let pose = rigid
        .shape
        .place(solution.link_angle, solution.hitch_height);
    let joints = asm.vehicle.joints().len();
    let hitches: Vec<(Point, Point)> = (0..joints).map(|k| pose.joint_hitches(k)).collect();
    let units: Vec<UnitAttitude> = solution
        .tracks
        .iter()
        .enumerate()
        .map(|(unit, track)| {
            let wheel_points: Vec<Option<Point>> = track
                .wheels
                .iter()
                .enumerate()
                .map(|(wheel, _)| {
                    track
                        .bearings
                        .iter()
                        .find(|b| b.part == ContactPart::Wheel(crate::WheelId { unit, wheel }))
                        .map(|b| b.point)
                })
                .collect();
            let wheels: Vec<WheelAttitude> = track
                .wheels
                .iter()
                .zip(&wheel_points)
                .map(|(w, point)| WheelAttitude {
                    arm_angle: w.arm_angle,
                    load: w.ground_load,
                    state: match w.state {
                        TrackWheelState::Free => WheelState::Free,
                        TrackWheelState::Resting => WheelState::Spring,
                        TrackWheelState::OnStop { reaction } => WheelState::OnStop {
                            stop_reaction: reaction,
                        },
                    },
                    pivot: w.pivot,
                    centre: w.centre,
                    contact_point: point
                        .unwrap_or(Point::new(w.centre.x, w.centre.y - asm.envelope_radius)),
                })
                .collect();
            let ground_forces: Vec<(Point, (f64, f64))> = track
                .bearings
                .iter()
                .map(|b| (b.point, force_of(b, solution.traction_utilisation)))
                .collect();
            let contact = atv_kinematics::contact_length(
                wheels.iter().filter(|w| w.load > 0.0).map(|w| w.centre.x),
            );
            let vertical = ground_forces.iter().map(|(_, (_, fz))| fz).sum();
            UnitAttitude::from_parts(
                &pose,
                unit,
                &hitches,
                wheels,
                (contact, vertical),
                ground_forces,
            )
        })
        .collect();
    let forces: Vec<UnitForces> = units
        .iter()
        .map(|_| UnitForces { net_traction: 0.0 })
        .collect();
    let joints = joint_attitudes(asm, rigid, &pose, &units, &forces, 0.0);
    StaticAttitude {
        units,
        joints,
        residuals: Residuals {
            force: solution.residuals[0],
            moment: solution.residuals[1],
            contact: 0.0,
        },
        iterations: solution.iterations,
        method: SolveMethod::Newton,
    }
}

/// The smallest gap to the terrain of the envelopes that do not bear on it and of the
/// rigid points (measured to the nearest ground point, not straight down).
fn clearance(
    vehicle: &Vehicle,
    ground: &Shifted<'_>,
    attitude: &StaticAttitude,
    bearings: &[Bearing],
) -> Clearance {
    let radius = vehicle.track().wheel_centre_height();
    // An envelope sinks into the ground where it bears (the compliant contact), and
    // beside a span that bears, whose corner stands a little inside it near the span's
    // tangent point: neither is a gap.
    let span_bears = |unit: usize, span: usize| {
        bearings.iter().any(|b| {
            matches!(b.part, ContactPart::Span { unit: u, span: s, .. } if u == unit && s == span)
        })
    };
    let bears = |part: ContactPart| {
        bearings.iter().any(|b| b.part == part)
            || match part {
                ContactPart::Sprocket { unit } => span_bears(unit, 0),
                ContactPart::Idler { unit } => span_bears(unit, attitude.units[unit].wheels.len()),
                ContactPart::Wheel(id) => {
                    span_bears(id.unit, id.wheel) || span_bears(id.unit, id.wheel + 1)
                }
                _ => false,
            }
    };
    // The closest part is named once, at the end: a name formatted at every part that
    // came closer than the last was ~2 % of a crossing.
    #[derive(Clone, Copy)]
    enum Closest {
        None,
        Sprocket(usize),
        Idler(usize),
        CentreOfMass(usize),
        Hitch(usize, &'static str),
        Pivot(usize, usize),
        Wheel(usize, usize),
    }
    let (mut closest, mut distance) = (Closest::None, f64::INFINITY);
    let mut consider = |part: Closest, centre: Point, radius: f64| {
        let gap = ground.nearest(centre).distance - radius;
        if gap < distance {
            (closest, distance) = (part, gap);
        }
    };
    for (unit, body) in attitude.units.iter().enumerate() {
        if !bears(ContactPart::Sprocket { unit }) {
            consider(Closest::Sprocket(unit), body.sprocket, radius);
        }
        if !bears(ContactPart::Idler { unit }) {
            consider(Closest::Idler(unit), body.idler, radius);
        }
        consider(Closest::CentreOfMass(unit), body.centre_of_mass, 0.0);
        for (name, hitch) in [
            ("front hitch", body.front_hitch),
            ("rear hitch", body.rear_hitch),
        ] {
            if let Some(hitch) = hitch {
                consider(Closest::Hitch(unit, name), hitch, 0.0);
            }
        }
        for (wheel, w) in body.wheels.iter().enumerate() {
            consider(Closest::Pivot(unit, wheel), w.pivot, 0.0);
            if !bears(ContactPart::Wheel(crate::WheelId { unit, wheel })) {
                consider(Closest::Wheel(unit, wheel), w.centre, radius);
            }
        }
    }
    let part = match closest {
        Closest::None => String::new(),
        Closest::Sprocket(unit) => format!("units[{unit}].sprocket envelope"),
        Closest::Idler(unit) => format!("units[{unit}].idler envelope"),
        Closest::CentreOfMass(unit) => format!("units[{unit}].centre of mass"),
        Closest::Hitch(unit, name) => format!("units[{unit}].{name}"),
        Closest::Pivot(unit, wheel) => format!("units[{unit}].wheels[{wheel}] pivot"),
        Closest::Wheel(unit, wheel) => format!("units[{unit}].wheels[{wheel}] envelope"),
    };
    Clearance { part, distance }
}

/// The profile of `obstacle` placed at x = 1 m, as `atv terrain` makes it (the unit tests').
#[cfg(test)]
fn placed_at_a_metre(obstacle: atv_terrain::Obstacle) -> atv_terrain::Profile {
    let raw = obstacle.terrain(1000.0).expect("a valid obstacle");
    atv_terrain::Profile::try_from(&raw).expect("a valid profile")
}

#[cfg(test)]
mod settling {
    use super::*;
    use crate::track::SETTLE_TURNS;

    #[test]
    fn a_settle_whose_nearest_stable_turn_has_no_equilibrium_looks_no_further() {
        // The paper vehicle at neutral bridging a 1506 mm trench (at 1 m), p_11 stepped 5
        // mm at a time, settling where a branch ends. With p_11 at 2.33 m (the front unit
        // pitched down over the far bank) the nearest stable turn of the chain, within
        // 1.5°, is a jump of the moment through zero, no equilibrium: the settle fails
        // having turned to it, six turns in all (the scan that went on turned 95 times
        // and found none either).
        let vehicle = Vehicle::paper();
        let trench = placed_at_a_metre(atv_terrain::Obstacle::Trench {
            width_mm: 1506.0,
            depth_mm: 1000.0,
        });
        let at = |x: f64, near: Option<&TerrainAttitude>| {
            solve_on_terrain_at(&vehicle, &trench, &[0.0, 0.0], Anchor::FrontPivot, x, near)
        };
        let mut near = at(0.0, None).expect("an attitude at the start");
        let mut failed_settle = None;
        for k in 1..=600 {
            let x = 5e-3 * f64::from(k);
            match at(x, Some(&near)) {
                Ok(next) => near = next,
                Err(failed) => {
                    SETTLE_TURNS.set(0);
                    let settled = settle_on_terrain_at(
                        &vehicle,
                        &trench,
                        &[0.0, 0.0],
                        Anchor::FrontPivot,
                        x,
                        &near,
                        Some(&failed),
                    );
                    match settled {
                        Ok(next) => near = next,
                        Err(error) => {
                            failed_settle = Some((x, error, SETTLE_TURNS.get()));
                            break;
                        }
                    }
                }
            }
        }
        let (x, error, turns) = failed_settle.expect("a settle that fails");
        assert!((x - 2.33).abs() < 1e-9, "at {x} m");
        assert!(
            matches!(
                error,
                TerrainSolveError::Solve(SolveError::NoEquilibrium { .. })
            ),
            "at {x} m: {error}"
        );
        assert_eq!(turns, 6);
    }
}

#[cfg(test)]
mod remembered {
    use super::*;

    /// The paper vehicle's solve at neutral from `near` with p_11 at `x`, off a 300 mm
    /// step down at 1 m.
    fn off_the_step(
        step: &atv_terrain::Profile,
        x: f64,
        near: Option<&TerrainAttitude>,
    ) -> Result<TerrainAttitude, TerrainSolveError> {
        solve_on_terrain_at(
            &Vehicle::paper(),
            step,
            &[0.0, 0.0],
            Anchor::FrontPivot,
            x,
            near,
        )
    }

    /// The track model's best residual a failure reports.
    fn norm(error: &TerrainSolveError) -> Option<f64> {
        match error {
            TerrainSolveError::Solve(SolveError::NoEquilibrium {
                reason: NoEquilibriumReason::TrackModel { norm },
                ..
            }) => Some(*norm),
            _ => None,
        }
    }

    #[test]
    fn a_solve_made_again_in_the_scope_is_the_remembered_failure_and_only_there() {
        // The front unit tips off the edge between 2.295 and 2.3 m (p_11): the solve from
        // the last attitude fails. Inside the scope it is remembered, and a remembered
        // failure (here marked) is what the same solve returns; outside, it is solved.
        let step = placed_at_a_metre(atv_terrain::Obstacle::StepDown { height_mm: 300.0 });
        let mut near = None;
        for k in 0..=359 {
            near = Some(
                off_the_step(&step, 0.5 + 5e-3 * f64::from(k), near.as_ref()).expect("an attitude"),
            );
        }
        let made = off_the_step(&step, 2.3, near.as_ref()).expect_err("the branch ends");
        let made_norm = norm(&made).expect("the track model's failure");
        let marked = remembering_failed_solves(|| {
            let again = off_the_step(&step, 2.3, near.as_ref()).expect_err("the branch ends");
            assert_eq!(again, made);
            FAILED_SOLVES.with_borrow_mut(|memo| {
                let memo = memo.as_mut().expect("inside the scope");
                assert!(!memo.is_empty());
                for (_, failure) in memo.iter_mut() {
                    *failure = TrackSolveFailure::NoEquilibrium { norm: 12345.0 };
                }
            });
            off_the_step(&step, 2.3, near.as_ref()).expect_err("the branch ends")
        });
        assert_eq!(norm(&marked), Some(12345.0));
        assert!(FAILED_SOLVES.with_borrow(Option::is_none));
        let outside = off_the_step(&step, 2.3, near.as_ref()).expect_err("the branch ends");
        assert_eq!(norm(&outside), Some(made_norm));
    }
}
