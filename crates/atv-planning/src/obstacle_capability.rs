//! The largest obstacle of a kind the vehicle crosses, found by the crossing simulation
//! itself (docs/model.md, "Capability over obstacles").
//!
//! An [`ObstacleKind`] maps one size (m, or rad for a slope) to a terrain through the
//! `atv_terrain` shorthand, the obstacle starting at x = 1 m as `atv terrain` places it,
//! the vehicle's leading edge at 0. Crossing is assumed monotone in the size: a coarse
//! scan over a grid of sizes (in parallel) finds the first size that fails, then
//! bisection between it and the grid size below narrows the bracket to the resolution.
//! Every size tried is a whole number of resolutions, so the sizes reported are the ones a
//! user types into `atv terrain` (123 mm, 12.3°), and `simulate_crossing` at the answer
//! crosses and at the first failing size fails, with the reported limiting event.
//!
//! Each search runs under one [`ScheduleChoice`]: without pitch adjustment every cylinder
//! at neutral; with it the best of the wall planner's schedule for each size (a wall or a
//! step up) and a few fixed common strokes across the cylinders' range. The plan and
//! neutral are searched first; every other schedule only above what their scans crossed
//! (it must cross more to win), so that one failing crossing there settles it
//! ([`Reach::Outdone`]) unless [`SearchRequest::every_schedule`] asks for each one's own
//! bracket.

use std::sync::atomic::{AtomicUsize, Ordering};

use atv_kinematics::mechanism::common_stroke_change_range;
use atv_numeric::{Stop, bisect_predicate, by_count, by_step};
use atv_terrain::{Obstacle, Profile};
use atv_vehicle::{ValidationErrors, Vehicle};
use rayon::prelude::*;
use thiserror::Error;

use crate::crossing::{CrossError, CrossFailure, CrossRequest, Schedule, simulate_crossing};
use crate::plan::PlanError;
use crate::replay::{ReplayError, file_units, terrain_wall_plan};

const MM: f64 = 1e3;

/// Where each obstacle starts, m: `atv terrain`'s default (the paper's start distance).
pub const OBSTACLE_AT: f64 = atv_terrain::DEFAULT_AT_MM / MM;

/// How many fixed common strokes (evenly over the cylinders' common range, both ends
/// included) the search with pitch adjustment tries besides the planner's schedule.
pub const FIXED_STROKES: usize = 5;

/// Most coarse-scan intervals a search asks for by default.
pub const DEFAULT_COARSE_INTERVALS: usize = 8;

/// A wall's thickness unless given, m: the paper's wall (Section 5.3).
pub const DEFAULT_WALL_WIDTH: f64 = 0.1;
/// A trench's depth unless given, m: deeper than a road wheel or span dips into a trench
/// the vehicle bridges, so the width is what limits.
pub const DEFAULT_TRENCH_DEPTH: f64 = 1.0;
/// A stair tread's depth unless given, m (a common building stair).
pub const DEFAULT_STAIR_RUN: f64 = 0.29;
/// Steps in a flight unless given.
pub const DEFAULT_STAIR_COUNT: u32 = 4;
/// A slope's length along the ramp unless given, m.
pub const DEFAULT_SLOPE_LENGTH: f64 = 2.0;

/// A kind of obstacle, with every size but the one searched.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ObstacleKind {
    /// A step up; the size is its height, m.
    StepUp,
    /// A step down; the size is its drop, m.
    StepDown,
    /// A wall `width` thick (m); the size is its height, m.
    Wall {
        /// Thickness along the travel, m.
        width: f64,
    },
    /// A trench `depth` deep (m); the size is its width, m (a deep trench is crossed by
    /// bridging it, so its width is what limits).
    Trench {
        /// Depth, m.
        depth: f64,
    },
    /// `count` steps with treads `run` deep (m); the size is each step's rise, m.
    Stairs {
        /// Depth of each tread, m.
        run: f64,
        /// Number of steps.
        count: u32,
    },
    /// A ramp `length` long along the slope (m), level beyond; the size is its angle, rad.
    Slope {
        /// Length along the slope, m.
        length: f64,
    },
}

impl ObstacleKind {
    /// The kind as `atv terrain` names it (`step-up`, `trench`, …).
    pub fn name(&self) -> &'static str {
        self.obstacle(1.0).kind()
    }

    /// Whether the size is an angle (rad; a slope) rather than a length (m).
    pub fn size_is_angle(&self) -> bool {
        matches!(self, ObstacleKind::Slope { .. })
    }

    /// The size's name in output, with its unit: `height_mm`, `width_mm`, `rise_mm`,
    /// `angle_deg`.
    pub fn size_key(&self) -> &'static str {
        match self {
            ObstacleKind::StepUp | ObstacleKind::StepDown | ObstacleKind::Wall { .. } => {
                "height_mm"
            }
            ObstacleKind::Trench { .. } => "width_mm",
            ObstacleKind::Stairs { .. } => "rise_mm",
            ObstacleKind::Slope { .. } => "angle_deg",
        }
    }

    /// The size in file units (mm or degrees), rounded to 1e-9 as a user would type it.
    pub fn size_in_file_units(&self, size: f64) -> f64 {
        file_units(if self.size_is_angle() {
            size.to_degrees()
        } else {
            size * MM
        })
    }

    /// Whether the wall planner has a schedule for this kind (a wall, a step up).
    pub fn plannable(&self) -> bool {
        matches!(self, ObstacleKind::StepUp | ObstacleKind::Wall { .. })
    }

    /// The shorthand obstacle of size `size` (m or rad).
    pub fn obstacle(&self, size: f64) -> Obstacle {
        let mm = |value: f64| file_units(value * MM);
        let size_file = self.size_in_file_units(size);
        match *self {
            ObstacleKind::StepUp => Obstacle::StepUp {
                height_mm: size_file,
            },
            ObstacleKind::StepDown => Obstacle::StepDown {
                height_mm: size_file,
            },
            ObstacleKind::Wall { width } => Obstacle::Wall {
                height_mm: size_file,
                width_mm: mm(width),
            },
            ObstacleKind::Trench { depth } => Obstacle::Trench {
                width_mm: size_file,
                depth_mm: mm(depth),
            },
            ObstacleKind::Stairs { run, count } => Obstacle::Stairs {
                rise_mm: size_file,
                run_mm: mm(run),
                count,
            },
            ObstacleKind::Slope { length } => Obstacle::Slope {
                angle_deg: size_file,
                length_mm: mm(length),
            },
        }
    }

    /// The terrain of the obstacle of size `size` (m or rad), starting at
    /// [`OBSTACLE_AT`]: the profile `atv terrain KIND` writes for the same sizes.
    ///
    /// # Errors
    ///
    /// The shorthand's problems for a size out of its range.
    pub fn terrain(&self, size: f64) -> Result<Profile, ValidationErrors> {
        let raw = self.obstacle(size).terrain(file_units(OBSTACLE_AT * MM))?;
        Profile::try_from(&raw)
    }
}

/// What the search tries, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchRequest {
    /// The largest size tried, m (rad for a slope).
    pub max: f64,
    /// The bracket the search ends with is this wide, m (rad); every size tried is a whole
    /// number of it, the smallest one of it.
    pub resolution: f64,
    /// Most intervals of the coarse scan (a power-of-two number of resolutions each).
    pub coarse_intervals: usize,
    /// The crossing simulated at each size (its `start`, the leading edge, is 0 m by
    /// default: the obstacle 1 m ahead).
    pub cross: CrossRequest,
    /// Search every candidate schedule to its own bracket; `false` (the default): a
    /// schedule after the plan and neutral is searched only above the best of them, which
    /// is all the answer needs.
    pub every_schedule: bool,
}

impl SearchRequest {
    /// The defaults for `kind`: 1 mm (0.1°) resolution, 5 mm steps of travel, up to 1 m
    /// (2 m for a trench's width, 60° for a slope).
    pub fn for_kind(kind: &ObstacleKind) -> SearchRequest {
        let (max, resolution) = match kind {
            ObstacleKind::Slope { .. } => (60f64.to_radians(), 0.1f64.to_radians()),
            ObstacleKind::Trench { .. } => (2.0, 1e-3),
            _ => (1.0, 1e-3),
        };
        SearchRequest {
            max,
            resolution,
            coarse_intervals: DEFAULT_COARSE_INTERVALS,
            cross: CrossRequest::default(),
            every_schedule: false,
        }
    }
}

/// The strokes one search holds.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ScheduleChoice {
    /// The wall planner's plan for each size's terrain (`atv cross --plan`).
    Plan,
    /// Every cylinder at this stroke change all the way, m (0: neutral, no pitch
    /// adjustment).
    Fixed(f64),
}

impl std::fmt::Display for ScheduleChoice {
    /// `plan`, or `fixed stroke_change_mm = X`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScheduleChoice::Plan => f.write_str("plan"),
            ScheduleChoice::Fixed(stroke) => {
                write!(f, "fixed stroke_change_mm = {}", file_units(stroke * MM))
            }
        }
    }
}

/// What stops the vehicle at a size.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum LimitingEvent {
    /// The crossing's first failure.
    Crossing(CrossFailure),
    /// The vehicle has no attitude at the start under the schedule's first strokes.
    NoStart(String),
    /// The wall planner gives no plan for this size.
    NoPlan(PlanError),
}

impl LimitingEvent {
    /// Where the crossing fails, m (the leading edge as [`CrossFailure::position`]); `None`
    /// when it never starts.
    pub fn position(&self) -> Option<f64> {
        match self {
            LimitingEvent::Crossing(failure) => Some(failure.position),
            _ => None,
        }
    }
}

impl std::fmt::Display for LimitingEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LimitingEvent::Crossing(failure) => write!(f, "{}", failure.reason),
            LimitingEvent::NoStart(why) => write!(f, "no attitude at the start: {why}"),
            LimitingEvent::NoPlan(error) => write!(f, "the wall planner gives no plan: {error}"),
        }
    }
}

/// The answer of one search.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Reach {
    /// The vehicle crosses at `crosses` and fails at `fails`, one resolution or less
    /// above (m or rad).
    Bracketed {
        /// The largest size found to cross.
        crosses: f64,
        /// The smallest size found to fail.
        fails: f64,
        /// What stops it at `fails`.
        event: LimitingEvent,
    },
    /// Even the smallest size tried fails: no size is claimed.
    NoneCrosses {
        /// The smallest size tried (one resolution).
        smallest: f64,
        /// What stops it there.
        event: LimitingEvent,
    },
    /// The largest size tried crosses: the capability is at least that.
    AllCross {
        /// The largest size tried.
        largest: f64,
    },
    /// Not searched through: to beat the schedules earlier in the list it must cross
    /// `needed` (one resolution above the most their coarse scans crossed, so at most one
    /// above their best answer), and it fails there (so, crossing being monotone in the
    /// size, its own answer is below `needed` and does not win).
    Outdone {
        /// The size it was tried at, m or rad.
        needed: f64,
        /// What stops it there; `None`: not simulated, as the earlier schedule crosses the
        /// largest size tried (a tie goes to the earlier).
        event: Option<LimitingEvent>,
    },
}

impl Reach {
    /// The largest size found to cross, if any.
    pub fn crosses(&self) -> Option<f64> {
        match self {
            Reach::Bracketed { crosses, .. } => Some(*crosses),
            Reach::AllCross { largest } => Some(*largest),
            Reach::NoneCrosses { .. } | Reach::Outdone { .. } => None,
        }
    }

    /// The smallest size found to fail, if any.
    pub fn fails(&self) -> Option<f64> {
        match self {
            Reach::Bracketed { fails, .. } => Some(*fails),
            Reach::NoneCrosses { smallest, .. } => Some(*smallest),
            Reach::Outdone {
                needed,
                event: Some(_),
            } => Some(*needed),
            Reach::AllCross { .. } | Reach::Outdone { event: None, .. } => None,
        }
    }

    /// What stops the vehicle at [`Reach::fails`].
    pub fn event(&self) -> Option<&LimitingEvent> {
        match self {
            Reach::Bracketed { event, .. } | Reach::NoneCrosses { event, .. } => Some(event),
            Reach::Outdone { event, .. } => event.as_ref(),
            Reach::AllCross { .. } => None,
        }
    }

    /// Ordering for "best": anything crossing beats nothing; larger beats smaller.
    fn rank(&self) -> (u8, f64) {
        match self {
            Reach::NoneCrosses { .. } | Reach::Outdone { .. } => (0, 0.0),
            Reach::Bracketed { crosses, .. } => (1, *crosses),
            Reach::AllCross { largest } => (2, *largest),
        }
    }
}

/// One search: a schedule and what it reaches.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduleReach {
    /// The strokes.
    pub schedule: ScheduleChoice,
    /// The answer.
    pub reach: Reach,
    /// A size above the first failing grid size that crosses again (the search assumes
    /// crossing is monotone in the size; this says where the scan saw otherwise).
    pub crosses_again: Option<f64>,
    /// Crossings whose outcome the search used (one simulated ahead of its turn and not
    /// needed is not counted: whether it ran can depend on the timing).
    pub simulations: usize,
}

/// The capability over one kind of obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleCapability {
    /// The obstacle.
    pub kind: ObstacleKind,
    /// The search.
    pub request: SearchRequest,
    /// Every cylinder at neutral.
    pub without_pitch: ScheduleReach,
    /// The best of [`ObstacleCapability::candidates`].
    pub with_pitch: ScheduleReach,
    /// Every schedule tried with pitch adjustment: the plan (a wall, a step up), neutral,
    /// then the fixed strokes from the range's retracted end to its extended end.
    pub candidates: Vec<ScheduleReach>,
}

/// Why no capability can be given.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ObstacleCapabilityError {
    /// A search value out of range.
    #[error("{field} = {value} is out of range: {rule}")]
    BadRequest {
        /// The field of [`SearchRequest`].
        field: &'static str,
        /// Its value, SI.
        value: f64,
        /// The rule.
        rule: String,
    },
    /// The obstacle at some size is not a terrain the shorthand makes.
    #[error("the {kind} at {size_file_units} {unit}: {source}")]
    Terrain {
        /// The kind.
        kind: &'static str,
        /// The size, mm or degrees.
        size_file_units: f64,
        /// `mm` or `deg`.
        unit: &'static str,
        /// The shorthand's problems.
        source: ValidationErrors,
    },
    /// The simulation cannot run at all (a bad crossing request).
    #[error(transparent)]
    Cross(CrossError),
}

/// Whether the vehicle crosses the obstacle of `kind` at `size` under `schedule`: `None`
/// when it does, else why not.
///
/// # Errors
///
/// [`ObstacleCapabilityError::Terrain`] for a size the shorthand refuses,
/// [`ObstacleCapabilityError::Cross`] for a request the simulation refuses.
pub fn try_size(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    size: f64,
    schedule: ScheduleChoice,
    cross: &CrossRequest,
) -> Result<Option<LimitingEvent>, ObstacleCapabilityError> {
    let terrain = kind
        .terrain(size)
        .map_err(|source| ObstacleCapabilityError::Terrain {
            kind: kind.name(),
            size_file_units: kind.size_in_file_units(size),
            unit: if kind.size_is_angle() { "deg" } else { "mm" },
            source,
        })?;
    let schedule = match schedule {
        ScheduleChoice::Fixed(stroke) => Schedule::Fixed(vec![stroke; vehicle.cylinder_count()]),
        ScheduleChoice::Plan => match terrain_wall_plan(vehicle, &terrain, cross.start) {
            Ok(plan) => Schedule::Plan(Box::new(plan)),
            Err(ReplayError::Plan(error)) => return Ok(Some(LimitingEvent::NoPlan(error))),
            Err(other) => return Ok(Some(LimitingEvent::NoStart(other.to_string()))),
        },
    };
    match simulate_crossing(vehicle, &terrain, &schedule, cross) {
        Ok(crossing) => Ok(crossing.failure.map(LimitingEvent::Crossing)),
        Err(CrossError::Start(error)) => Ok(Some(LimitingEvent::NoStart(error.to_string()))),
        Err(other) => Err(ObstacleCapabilityError::Cross(other)),
    }
}

fn check(request: &SearchRequest) -> Result<(), ObstacleCapabilityError> {
    let bad = |field, value, rule: &str| {
        Err(ObstacleCapabilityError::BadRequest {
            field,
            value,
            rule: rule.to_string(),
        })
    };
    if !(request.resolution.is_finite() && request.resolution > 0.0) {
        return bad("resolution", request.resolution, "a number > 0");
    }
    if !(request.max.is_finite() && request.max >= request.resolution) {
        return bad("max", request.max, "a number ≥ the resolution");
    }
    // Sizes are counted in resolutions; a million of them keeps every count exact and
    // the bisection short.
    if request.max / request.resolution > MAX_RESOLUTIONS {
        return bad(
            "resolution",
            request.resolution,
            "at most a million resolutions up to max",
        );
    }
    if request.coarse_intervals == 0 {
        return bad("coarse_intervals", 0.0, "at least 1");
    }
    Ok(())
}

/// Most resolutions up to [`SearchRequest::max`].
const MAX_RESOLUTIONS: f64 = 1e6;

/// The largest size of `kind` the vehicle crosses under `schedule`.
///
/// Sizes are `k · resolution` for whole k from 1 to the largest not above `max`. The
/// smallest is tried first (if it fails, so does the search: [`Reach::NoneCrosses`]);
/// then the coarse scan takes k = 1 + s, 1 + 2s, … and the top (s the least whole step
/// giving at most `coarse_intervals` intervals), solved in parallel. Between the last
/// crossing and the first failing scan size, bisection runs on whole k: the bracket is
/// widened to a power of two above its failing end, where every k counts as failing
/// unsimulated (the monotone assumption), so every midpoint is whole and the search ends
/// on adjacent k.
///
/// # Errors
///
/// As [`try_size`].
pub fn search(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    schedule: ScheduleChoice,
    request: &SearchRequest,
) -> Result<ScheduleReach, ObstacleCapabilityError> {
    check(request)?;
    search_from(vehicle, kind, schedule, request, 0.0, Speculation::Always)
}

/// [`search`] knowing that the schedule crosses `known` resolutions (0: nothing known):
/// the scan's sizes at or below it count as crossing unsimulated (the monotone
/// assumption), and the bisection starts no lower; `speculation` as [`finish`].
fn search_from(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    schedule: ScheduleChoice,
    request: &SearchRequest,
    known: f64,
    speculation: Speculation<'_>,
) -> Result<ScheduleReach, ObstacleCapabilityError> {
    let scanned = scan(vehicle, kind, schedule, request, known)?;
    finish(vehicle, kind, request, scanned, speculation)
}

/// When a bisection simulates the midpoint after next alongside the next ([`finish`]).
#[derive(Clone, Copy)]
enum Speculation<'a> {
    /// Always: the bisection runs alone.
    Always,
    /// Once the searches counted here (this one among them) are down to this one: before,
    /// they keep the cores busy; after, its rounds would leave one idle.
    WhenAlone(&'a AtomicUsize),
}

impl Speculation<'_> {
    fn now(self) -> bool {
        match self {
            Speculation::Always => true,
            Speculation::WhenAlone(running) => running.load(Ordering::Acquire) == 1,
        }
    }
}

/// Counts a search done (its [`Speculation::WhenAlone`] counter down by one) when dropped,
/// however it ends.
struct Done<'a>(&'a AtomicUsize);

impl Drop for Done<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

/// A search after its coarse scan: answered, or the bracket bisection narrows.
enum Scanned {
    /// No bisection needed (none crosses, or all do).
    Answered(ScheduleReach),
    /// The bracket to bisect.
    Bracket(ScanBracket),
}

/// A scan that crosses at `crossing` resolutions and first fails at `failing`, with that
/// failure's event, the size above it that crossed again, and the crossings so far.
struct ScanBracket {
    schedule: ScheduleChoice,
    crossing: f64,
    failing: f64,
    event: LimitingEvent,
    crosses_again: Option<f64>,
    simulations: usize,
}

impl Scanned {
    /// The most resolutions the schedule is known to cross, if any.
    fn crosses(&self, request: &SearchRequest) -> Option<f64> {
        match self {
            Scanned::Answered(found) => found
                .reach
                .crosses()
                .map(|size| (size / request.resolution).round()),
            Scanned::Bracket(bracket) => Some(bracket.crossing),
        }
    }
}

/// [`search_from`]'s smallest size and coarse scan.
fn scan(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    schedule: ScheduleChoice,
    request: &SearchRequest,
    known: f64,
) -> Result<Scanned, ObstacleCapabilityError> {
    let size = |k: f64| k * request.resolution;
    let trial = |k: f64| try_size(vehicle, kind, size(k), schedule, &request.cross);
    let top = top_count(request);
    let step = ((top - 1.0) / request.coarse_intervals as f64)
        .ceil()
        .max(1.0);
    let mut grid: Vec<f64> = by_step(1.0, top, step, request.coarse_intervals + 2)
        .map_err(|error| ObstacleCapabilityError::BadRequest {
            field: "coarse_intervals",
            value: request.coarse_intervals as f64,
            rule: error.to_string(),
        })?
        .collect();
    if grid.last().is_some_and(|&last| last < top) {
        grid.push(top);
    }
    let answered = |reach, crosses_again, simulations| {
        Ok(Scanned::Answered(ScheduleReach {
            schedule,
            reach,
            crosses_again,
            simulations,
        }))
    };
    // The smallest size first, alone: where even it fails (today's model, often) the
    // scan above it would be wasted.
    if grid[0] > known
        && let Some(event) = trial(grid[0])?
    {
        let smallest = size(grid[0]);
        return answered(Reach::NoneCrosses { smallest, event }, None, 1);
    }
    let unknown = |k: f64| k > known;
    let mut scanned: Vec<Option<LimitingEvent>> = vec![None];
    scanned.extend(
        grid[1..]
            .par_iter()
            .map(|&k| if unknown(k) { trial(k) } else { Ok(None) })
            .collect::<Result<Vec<_>, _>>()?,
    );
    let simulations = grid.iter().filter(|&&k| unknown(k)).count();
    let first_fail = scanned
        .iter()
        .enumerate()
        .find_map(|(i, event)| event.as_ref().map(|event| (i, event.clone())));
    let crosses_again = first_fail.as_ref().and_then(|(first, _)| {
        (first + 1..grid.len())
            .find(|&i| scanned[i].is_none())
            .map(|i| size(grid[i]))
    });
    match first_fail {
        None => answered(Reach::AllCross { largest: size(top) }, None, simulations),
        Some((0, event)) => {
            let smallest = size(grid[0]);
            answered(
                Reach::NoneCrosses { smallest, event },
                crosses_again,
                simulations,
            )
        }
        Some((first, event)) => Ok(Scanned::Bracket(ScanBracket {
            schedule,
            crossing: grid[first - 1].max(known),
            failing: grid[first],
            event,
            crosses_again,
            simulations,
        })),
    }
}

/// [`search_from`]'s bisection of the scan's bracket. Where `speculation` says so, each
/// midpoint's crossing is simulated together with the next midpoint's should it fail: the
/// same midpoints and answer, in fewer rounds. The simulations counted are those whose
/// outcome the bisection used (whether a guess ran may depend on the timing).
fn finish(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    request: &SearchRequest,
    scanned: Scanned,
    speculation: Speculation<'_>,
) -> Result<ScheduleReach, ObstacleCapabilityError> {
    let ScanBracket {
        schedule,
        crossing,
        failing,
        mut event,
        crosses_again,
        mut simulations,
    } = match scanned {
        Scanned::Answered(found) => return Ok(found),
        Scanned::Bracket(bracket) => bracket,
    };
    let size = |k: f64| k * request.resolution;
    let trial = |k: f64| try_size(vehicle, kind, size(k), schedule, &request.cross);
    let padded = crossing + (failing - crossing).log2().ceil().exp2();
    // The bracket's crossing end as the bisection narrows it, and a crossing simulated
    // ahead of its turn.
    let mut a = crossing;
    let mut ahead: Option<(f64, Result<Option<LimitingEvent>, ObstacleCapabilityError>)> = None;
    // a: crosses (the predicate "fails" false), b: fails.
    let bracket = bisect_predicate(crossing, padded, Stop::Width(1.0), |k| {
        if k >= failing {
            return Ok(true);
        }
        let result = match ahead.take() {
            Some((at, result)) if at.to_bits() == k.to_bits() => {
                simulations += 1;
                result?
            }
            _ => {
                // The midpoint the bisection takes next if this one fails (at least as
                // likely as not: the bracket is padded above its failing end), simulated
                // alongside it on a core the bisection would leave idle.
                let next = 0.5 * (a + k);
                simulations += 1;
                if k - a > 1.0 && speculation.now() {
                    let (here, there) = rayon::join(|| trial(k), || trial(next));
                    ahead = Some((next, there));
                    here?
                } else {
                    trial(k)?
                }
            }
        };
        Ok(match result {
            Some(failed) => {
                event = failed;
                true
            }
            None => {
                a = k;
                false
            }
        })
    })
    .map_err(|interrupted| interrupted.error)?;
    // The last failing midpoint is the bracket's b unless none failed (b stayed at the
    // scan's failing size, whose event `event` still holds).
    Ok(ScheduleReach {
        schedule,
        reach: Reach::Bracketed {
            crosses: size(bracket.a),
            fails: size(bracket.b.min(failing)),
            event,
        },
        crosses_again,
        simulations,
    })
}

/// The largest size counted in resolutions (the slack forgives round-off in
/// max / resolution: 1 m over 1 mm is 1000, not 999).
fn top_count(request: &SearchRequest) -> f64 {
    (request.max / request.resolution + 1e-9).floor()
}

/// [`search`] for a schedule that must cross `needed` resolutions (a whole number ≥ 1)
/// to beat the best so far: one crossing there first, and where it fails the schedule is
/// [`Reach::Outdone`]; where it crosses, the search on [`search`]'s scan sizes above it
/// (so that, crossing being monotone, its answer does not depend on the best it beat).
fn search_to_beat(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    schedule: ScheduleChoice,
    request: &SearchRequest,
    needed: f64,
    speculation: Speculation<'_>,
) -> Result<ScheduleReach, ObstacleCapabilityError> {
    if needed > 1.0 {
        let size = needed * request.resolution;
        if let Some(event) = try_size(vehicle, kind, size, schedule, &request.cross)? {
            return Ok(ScheduleReach {
                schedule,
                reach: Reach::Outdone {
                    needed: size,
                    event: Some(event),
                },
                crosses_again: None,
                simulations: 1,
            });
        }
        let mut found = search_from(vehicle, kind, schedule, request, needed, speculation)?;
        found.simulations += 1;
        return Ok(found);
    }
    search_from(vehicle, kind, schedule, request, 0.0, speculation)
}

/// The schedules tried with pitch adjustment: the plan (for a wall or a step up), neutral,
/// then [`FIXED_STROKES`] common strokes evenly over the cylinders' common range.
pub fn candidate_schedules(vehicle: &Vehicle, kind: &ObstacleKind) -> Vec<ScheduleChoice> {
    let (low, high) = common_stroke_change_range(vehicle.joints());
    let mut schedules = Vec::new();
    if kind.plannable() {
        schedules.push(ScheduleChoice::Plan);
    }
    schedules.push(ScheduleChoice::Fixed(0.0));
    schedules.extend(
        by_count(low, high, FIXED_STROKES - 1)
            // Neutral is tried already.
            .filter(|stroke| stroke.abs() > 1e-12)
            .map(ScheduleChoice::Fixed),
    );
    schedules
}

/// The capability over `kind`: without pitch adjustment (neutral) and with it (the best
/// of [`candidate_schedules`]; a tie goes to the earlier, so the plan before a fixed
/// stroke and neutral before the others).
///
/// The plan and neutral, first in the list, are searched in full (in parallel); every
/// other schedule, once their coarse scans are done and alongside their bisections, is
/// tried at one resolution above the most those scans crossed (at most one above their
/// best answer, the least it must cross to win): one crossing that fails there settles it
/// ([`Reach::Outdone`]), and one that crosses is searched in full. With
/// [`SearchRequest::every_schedule`], every schedule in full.
///
/// # Errors
///
/// As [`search`].
pub fn obstacle_capability(
    vehicle: &Vehicle,
    kind: &ObstacleKind,
    request: &SearchRequest,
) -> Result<ObstacleCapability, ObstacleCapabilityError> {
    check(request)?;
    let schedules = candidate_schedules(vehicle, kind);
    let leading = if request.every_schedule {
        schedules.len()
    } else {
        schedules
            .iter()
            .take_while(|s| matches!(s, ScheduleChoice::Plan | ScheduleChoice::Fixed(0.0)))
            .count()
    };
    let (first, rest) = schedules.split_at(leading);
    let scans: Vec<Scanned> = first
        .par_iter()
        .map(|&schedule| scan(vehicle, kind, schedule, request, 0.0))
        .collect::<Result<_, _>>()?;
    // A later schedule must cross one resolution more than the most the leading scans
    // crossed (their answers are no lower) to have a chance; none can when one crosses the
    // top (a tie goes to the earlier).
    let top = top_count(request);
    let most = scans
        .iter()
        .filter_map(|scanned| scanned.crosses(request))
        .fold(0.0, f64::max);
    let floor = (most < top).then_some(most + 1.0);
    // The leading bisections and the later schedules side by side: a bisection is one
    // crossing after another, so the last search running simulates ahead.
    let running = AtomicUsize::new(scans.len() + rest.len());
    let speculation = Speculation::WhenAlone(&running);
    let (leading, later) = rayon::join(
        || {
            scans
                .into_par_iter()
                .map(|scanned| {
                    let _done = Done(&running);
                    finish(vehicle, kind, request, scanned, speculation)
                })
                .collect::<Result<Vec<_>, _>>()
        },
        || {
            rest.par_iter()
                .map(|&schedule| {
                    let _done = Done(&running);
                    match floor {
                        Some(floor) => {
                            search_to_beat(vehicle, kind, schedule, request, floor, speculation)
                        }
                        None => Ok(ScheduleReach {
                            schedule,
                            reach: Reach::Outdone {
                                needed: top * request.resolution,
                                event: None,
                            },
                            crosses_again: None,
                            simulations: 0,
                        }),
                    }
                })
                .collect::<Result<Vec<_>, _>>()
        },
    );
    let mut candidates = leading?;
    candidates.extend(later?);
    let without_pitch = candidates
        .iter()
        .find(|c| c.schedule == ScheduleChoice::Fixed(0.0))
        .cloned()
        .ok_or_else(|| ObstacleCapabilityError::BadRequest {
            field: "schedules",
            value: 0.0,
            rule: "neutral is always a candidate".to_string(),
        })?;
    let with_pitch = best_of(&candidates).clone();
    Ok(ObstacleCapability {
        kind: *kind,
        request: request.clone(),
        with_pitch,
        without_pitch,
        candidates,
    })
}

/// The best of `candidates` (not empty: neutral is always one), a tie to the earlier.
fn best_of(candidates: &[ScheduleReach]) -> &ScheduleReach {
    let mut best = &candidates[0];
    for candidate in &candidates[1..] {
        if candidate.reach.rank().0 > best.reach.rank().0
            || (candidate.reach.rank().0 == best.reach.rank().0
                && candidate.reach.rank().1 > best.reach.rank().1)
        {
            best = candidate;
        }
    }
    best
}
