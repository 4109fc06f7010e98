//! Driving over a terrain: the quasi-static attitude at every step of travel under a
//! stroke schedule, with the verdict — crosses, or the first instant it fails and why
//! (docs/model.md, "Crossing a terrain").
//!
//! The vehicle starts with its front track's leading edge at `start` and travels at a
//! reference speed; its first pivot p_11 moves forward by the travel (the wall planner's
//! path). At each step the attitude on the terrain is solved from the last one
//! ([`atv_dynamics::solve_on_terrain_at`]), so the vehicle follows the branch it is on;
//! where that branch ends (it tips over an edge) it settles into the next
//! ([`atv_dynamics::settle_on_terrain_at`]), and a drop no equilibrium follows is
//! tracked for up to [`MAX_DROP`] of travel. Braking beyond the ground's friction is
//! sliding forward ([`CrossSample::slides`]), not a failure.

use std::ops::ControlFlow;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

use atv_dynamics::{
    Anchor, ContactPart, SolveError, StaticSolver, TerrainAttitude, TerrainSolveError,
    continue_on_terrain_at, remembering_failed_solves, settle_on_terrain_at, solve_on_terrain_at,
};
use atv_terrain::Profile;
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::plan::Plan;

/// Largest step of travel the simulation takes, m.
pub const MAX_STEP: f64 = 0.005;
/// How far past the terrain's last vertex the rear of the vehicle travels before the
/// crossing counts as done, m.
const RUN_OUT: f64 = 0.2;
/// A gap this negative (m) is interference, not round-off.
const INTERFERENCE: f64 = 1e-6;
/// Longest travel a sliding vehicle is followed without an equilibrium before the crossing
/// is judged to have none, m.
pub const MAX_DROP: f64 = 0.5;

/// The strokes along the crossing.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Schedule {
    /// Every cylinder held at these stroke changes (m, chain order).
    Fixed(Vec<f64>),
    /// Stroke changes (m, chain order) at times (s, increasing), linear between and held
    /// beyond the ends.
    Timed {
        /// Times, s.
        times: Vec<f64>,
        /// Stroke changes at each time.
        strokes: Vec<Vec<f64>>,
    },
    /// A wall plan's strokes along its path (by travel of p_11) and its timing.
    Plan(Box<Plan>),
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossRequest {
    /// Terrain x of the front track's leading edge at the start, m.
    pub start: f64,
    /// Reference speed, m/s (the plan's own timing under [`Schedule::Plan`]).
    pub speed: f64,
    /// Step of travel, m (at most [`MAX_STEP`]).
    pub step: f64,
    /// Travel to simulate, m; `None`: until the rear of the vehicle is past the terrain's
    /// last vertex (or the plan's end).
    pub distance: Option<f64>,
    /// Coulomb friction coefficient on terrain vertices and vertical faces, in place of
    /// the vehicle's `ground.edge_friction_coefficient` (a what-if); `None`: the
    /// vehicle's.
    pub edge_friction: Option<f64>,
}

impl Default for CrossRequest {
    fn default() -> Self {
        CrossRequest {
            start: 0.0,
            speed: 0.5,
            step: MAX_STEP,
            distance: None,
            edge_friction: None,
        }
    }
}

/// One instant of the crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossSample {
    /// Time, s.
    pub time: f64,
    /// Where the leading edge would be had the vehicle kept its start attitude: start +
    /// travel of p_11, m.
    pub position: f64,
    /// Stroke changes, m, chain order.
    pub stroke_changes: Vec<f64>,
    /// The attitude there.
    pub attitude: TerrainAttitude,
    /// The friction coefficient the contact nearest to slipping uses (its tangential over
    /// its normal force; every contact uses the same fraction of the friction it offers).
    pub required_friction: f64,
    /// The available coefficient at the contact nearest to slipping.
    pub available_friction: f64,
    /// Whether the tracks would have to brake harder than the ground allows to hold the
    /// vehicle here: it slides (or tips) forward, the way it is going, rather than
    /// stopping — not a failure to cross (docs/model.md, "Crossing a terrain").
    pub slides: bool,
}

/// Why a crossing stops.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CrossFailureReason {
    /// A rigid part of the vehicle runs into the terrain.
    #[error("interference: {part} {detail}")]
    Interference {
        /// The part, e.g. `units[0].sprocket envelope`.
        part: String,
        /// What, e.g. `cuts 2.1 mm into the terrain`.
        detail: String,
    },
    /// The contacts need more friction than the ground offers.
    #[error(
        "not enough traction: {part} needs a friction coefficient of {required:.3}, the ground offers {available:.3}"
    )]
    Traction {
        /// The contact nearest to slipping.
        part: String,
        /// Needed.
        required: f64,
        /// Offered.
        available: f64,
    },
    /// The vehicle cannot stand on its wheels there (it would tip onto its hull or over).
    #[error("tips over: {0}")]
    TipsOver(String),
    /// A stroke outside its cylinder's range.
    #[error("stroke limit: {0}")]
    Stroke(String),
    /// The model finds no equilibrium to continue from: the crossing is not proven.
    #[error("no equilibrium: {0}")]
    NoEquilibrium(String),
}

/// The first failing instant.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossFailure {
    /// Time, s.
    pub time: f64,
    /// Position, m (as [`CrossSample::position`]).
    pub position: f64,
    /// Why.
    pub reason: CrossFailureReason,
}

/// A simulated crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// Every instant solved, in order (up to the failure).
    pub samples: Vec<CrossSample>,
    /// `None` when the vehicle crosses.
    pub failure: Option<CrossFailure>,
    /// Travel ranges (positions, m, from–to) where the vehicle slid forward off its last
    /// equilibrium with none to be found until the next sample: it tips or drops the way
    /// it is going (off an edge), faster than the quasi-static model follows.
    pub drops: Vec<(f64, f64)>,
}

impl Crossing {
    /// Whether the vehicle crosses.
    pub fn crosses(&self) -> bool {
        self.failure.is_none()
    }
}

/// Why no crossing could be simulated.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CrossError {
    /// A request value out of range.
    #[error("{field} = {value} is out of range: {rule}")]
    BadRequest {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
    /// A schedule whose stroke count is not the vehicle's cylinder count, or is empty.
    #[error("the stroke schedule has {got} strokes per row, the vehicle {expected} cylinders")]
    Schedule {
        /// Per row in the schedule.
        got: usize,
        /// Cylinders.
        expected: usize,
    },
    /// A schedule row that breaks a rule (times not increasing, a stroke not a number).
    #[error("stroke schedule row {row}: {rule}")]
    ScheduleRows {
        /// The row, 0-based.
        row: usize,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The vehicle has no attitude at the start.
    #[error("the vehicle has no attitude at the start: {0}")]
    Start(#[from] SolveError),
}

impl Schedule {
    /// The stroke changes (m) at `travel` (m) and `time` (s).
    fn strokes_at(&self, travel: f64, time: f64) -> Vec<f64> {
        match self {
            Schedule::Fixed(strokes) => strokes.clone(),
            Schedule::Timed { times, strokes } => {
                let (i, j, f) = bracket(times.len(), |k| times[k], time);
                mix(&strokes[i], &strokes[j], f)
            }
            Schedule::Plan(plan) => {
                let samples = &plan.trajectory;
                let (i, j, f) = bracket(samples.len(), |k| samples[k].position, travel);
                mix(&samples[i].stroke_changes, &samples[j].stroke_changes, f)
            }
        }
    }

    /// The time (s) at `travel` (m): the plan's own timing, else at the reference speed.
    fn time_at(&self, travel: f64, speed: f64) -> f64 {
        match self {
            Schedule::Plan(plan) => {
                let samples = &plan.trajectory;
                let (i, j, f) = bracket(samples.len(), |k| samples[k].position, travel);
                samples[i].time + f * (samples[j].time - samples[i].time)
            }
            _ => travel / speed,
        }
    }

    /// Checks that every row has one finite stroke per cylinder and the knots increase.
    fn check(&self, cylinders: usize) -> Result<(), CrossError> {
        let rows: Vec<&[f64]> = match self {
            Schedule::Fixed(strokes) => vec![strokes.as_slice()],
            Schedule::Timed { times, strokes } => {
                if times.len() != strokes.len() || times.is_empty() {
                    return Err(CrossError::ScheduleRows {
                        row: times.len().min(strokes.len()),
                        rule: "one row of strokes per time, at least one",
                    });
                }
                if let Some(row) = (0..times.len())
                    .find(|&k| !times[k].is_finite() || (k > 0 && times[k] <= times[k - 1]))
                {
                    return Err(CrossError::ScheduleRows {
                        row,
                        rule: "times finite and increasing",
                    });
                }
                strokes.iter().map(Vec::as_slice).collect()
            }
            Schedule::Plan(plan) => plan
                .trajectory
                .iter()
                .map(|s| s.stroke_changes.as_slice())
                .collect(),
        };
        if rows.is_empty() {
            return Err(CrossError::Schedule {
                got: 0,
                expected: cylinders,
            });
        }
        for (row, strokes) in rows.iter().enumerate() {
            if strokes.len() != cylinders {
                return Err(CrossError::Schedule {
                    got: strokes.len(),
                    expected: cylinders,
                });
            }
            if !strokes.iter().all(|v| v.is_finite()) {
                return Err(CrossError::ScheduleRows {
                    row,
                    rule: "every stroke change a finite number",
                });
            }
        }
        Ok(())
    }
}

/// For knots `key(0..count)` (increasing, count ≥ 1), the interval holding `x` as
/// (i, j, f): the value at `x` is (1 − f) v_i + f v_j; beyond the ends the end's (i = j).
fn bracket(count: usize, key: impl Fn(usize) -> f64, x: f64) -> (usize, usize, f64) {
    let last = count.saturating_sub(1);
    if count < 2 || x <= key(0) {
        return (0, 0, 0.0);
    }
    if x >= key(last) {
        return (last, last, 0.0);
    }
    // key(low) < x < key(high): bisect on the index.
    let (mut low, mut high) = (0, last);
    while high - low > 1 {
        let middle = (low + high) / 2;
        if key(middle) <= x {
            low = middle;
        } else {
            high = middle;
        }
    }
    let (a, b) = (key(low), key(high));
    (low, high, if b > a { (x - a) / (b - a) } else { 0.0 })
}

/// (1 − f) a + f b, entry by entry.
fn mix(a: &[f64], b: &[f64], f: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(p, q)| p + f * (q - p)).collect()
}

/// Whether a solve lost the branch it followed: no equilibrium near the last one, or none
/// placed where asked (the attitude jumps as the vehicle moves). Either way the crossing
/// approaches in smaller steps, settles, starts afresh, or follows a drop.
fn lost(result: &Result<TerrainAttitude, TerrainSolveError>) -> bool {
    matches!(
        result,
        Err(TerrainSolveError::Solve(SolveError::NoEquilibrium { .. })
            | TerrainSolveError::Placement { .. })
    )
}

/// Whether a solve found an envelope running into a face: from a step too long to
/// follow the contact starting (the envelope jumps several millimetres into the face),
/// smaller steps may find the vehicle climbing instead.
fn blocked(result: &Result<TerrainAttitude, TerrainSolveError>) -> bool {
    matches!(result, Err(TerrainSolveError::Blocked { .. }))
}

/// Solves at `travel` by smaller steps from the attitude `near` at travel `from`: steps of
/// a quarter, a sixteenth then a sixty-fourth of the way, each warm-started from the
/// last, while `direct` (the solve in one step, `solve_at(travel, near)`, already made)
/// and then each sub-stepped march loses the branch or runs an envelope into a face;
/// with the furthest attitude the sub-steps reached (where the branch was last followed).
/// A finer march starts where the coarser one last followed the branch (the same points
/// of its finer grid), not from `near` again: at most 4 + 4 + 4 sub-steps to find where a
/// branch ends, not 4 + 16 + 64.
fn approach(
    solve_at: &dyn Fn(f64, &TerrainAttitude) -> Result<TerrainAttitude, TerrainSolveError>,
    near: &TerrainAttitude,
    from: f64,
    travel: f64,
    direct: Result<TerrainAttitude, TerrainSolveError>,
) -> (
    Result<TerrainAttitude, TerrainSolveError>,
    Option<TerrainAttitude>,
) {
    let mut last = direct;
    // The furthest grid point the branch was followed to (its index on the current
    // grid) and the attitude there.
    let mut reached: (usize, Option<TerrainAttitude>) = (0, None);
    let mut pieces = 1;
    for _ in 0..3 {
        if !lost(&last) && !blocked(&last) {
            break;
        }
        pieces *= 4;
        reached.0 *= 4;
        let mut current = reached.1.clone().unwrap_or_else(|| near.clone());
        for k in reached.0 + 1..=pieces {
            let at = from + (travel - from) * k as f64 / pieces as f64;
            last = solve_at(at, &current);
            match &last {
                Ok(attitude) => {
                    current = attitude.clone();
                    reached = (k, Some(attitude.clone()));
                }
                Err(_) => break,
            }
        }
    }
    (last, reached.1)
}

/// Simulates the crossing of `terrain` under `schedule`.
///
/// # Errors
///
/// [`CrossError`] for a bad request or schedule, or no attitude at the start; every
/// failure on the way is the crossing's [`Crossing::failure`], not an error.
pub fn simulate_crossing(
    vehicle: &Vehicle,
    terrain: &Profile,
    schedule: &Schedule,
    request: &CrossRequest,
) -> Result<Crossing, CrossError> {
    simulate_with(vehicle, terrain, schedule, request, true)
}

/// [`simulate_crossing`]; `split`: whether a long crossing may be simulated in two parts
/// at once ([`Course::simulate`]).
fn simulate_with(
    vehicle: &Vehicle,
    terrain: &Profile,
    schedule: &Schedule,
    request: &CrossRequest,
    split: bool,
) -> Result<Crossing, CrossError> {
    let bad = |field, value, rule| Err(CrossError::BadRequest { field, value, rule });
    if !(request.step > 0.0 && request.step <= MAX_STEP) {
        return bad("step", request.step, "0 < step ≤ 5 mm");
    }
    if !(request.speed > 0.0 && request.speed.is_finite()) {
        return bad("speed", request.speed, "a positive speed");
    }
    let with_edge;
    let vehicle = match request.edge_friction {
        Some(mu) if !(0.0..=10.0).contains(&mu) => {
            return bad("edge_friction", mu, "a coefficient in [0, 10]");
        }
        Some(mu) => {
            with_edge = vehicle.clone().with_edge_friction(mu);
            &with_edge
        }
        None => vehicle,
    };
    if !request.start.is_finite() {
        return bad("start", request.start, "a finite position");
    }
    schedule.check(vehicle.cylinder_count())?;
    // The start attitude on level ground sets p_11's offset from the leading edge.
    let strokes0 = schedule.strokes_at(0.0, 0.0);
    let level = StaticSolver::new(vehicle).solve(&strokes0)?;
    let edge0 = level.units[0].sprocket.x + vehicle.track().wheel_centre_height();
    let pivot0 = level.units[0].wheels[0].pivot.x;
    let behind = edge0
        - level
            .units
            .last()
            .map_or(edge0, |u| u.idler.x - vehicle.track().wheel_centre_height());
    let distance = match (request.distance, schedule) {
        (Some(distance), _) => distance,
        (None, Schedule::Plan(plan)) => plan.trajectory.last().map_or(0.0, |s| s.position),
        (None, _) => {
            let last_x = terrain.points().last().map_or(0.0, |p| p.x);
            (last_x - request.start + behind + RUN_OUT).max(0.0)
        }
    };
    if !(distance.is_finite() && distance >= 0.0) {
        return bad("distance", distance, "a travel ≥ 0");
    }
    let steps = (distance / request.step).ceil() as usize;
    let course = Course {
        vehicle,
        terrain,
        schedule,
        request,
        distance,
        steps,
        anchor_offset: pivot0 - edge0,
        split,
    };
    let run = course.simulate();
    Ok(Crossing {
        samples: run.samples,
        failure: run.failure,
        drops: run.drops,
    })
}

/// Fewest steps of a crossing simulated in two parts at once ([`Course::simulate`]):
/// more than the obstacle capability's default searches take at their 5 mm steps (their
/// crossings run side by side already, where a split would only add its fresh starts).
const MIN_SPLIT_STEPS: usize = 2500;
/// Where the second part of a long crossing may start, as fractions of its steps, in
/// the order tried: past halfway first, as the later part of a climb costs more a step
/// (the rear unit on the obstacle): on the 400 mm wall replay the steps after 0.585 take
/// 366 M instructions, the ones before 335 M (after 0.55: 380 M and 321 M; at 0.595 no
/// fresh start stands). A fresh start stands at 0.585 on every fixture crossed at 1 mm
/// (on the stairs 0.55, 0.5 and 0.6 do not).
const SPLIT_CANDIDATES: [f64; 6] = [0.585, 0.55, 0.5, 0.6, 0.45, 0.65];
/// How near (rad, m) two attitudes at the same place must be to be the same equilibrium:
/// two Newton solves of one root differ by their tolerance, far less than this; two
/// roots, far more.
const SAME_EQUILIBRIUM: f64 = 1e-7;

/// A crossing being simulated: who drives over what, and the steps of travel.
struct Course<'a> {
    vehicle: &'a Vehicle,
    terrain: &'a Profile,
    schedule: &'a Schedule,
    request: &'a CrossRequest,
    /// Travel simulated, m, in `steps` steps of the request's step.
    distance: f64,
    steps: usize,
    /// p_11's terrain x less the leading edge's at the start, m.
    anchor_offset: f64,
    /// Whether a long crossing may be simulated in two parts at once.
    split: bool,
}

/// A crossing simulated so far, and the state its next step starts from.
struct Run {
    samples: Vec<CrossSample>,
    failure: Option<CrossFailure>,
    drops: Vec<(f64, f64)>,
    /// Where the vehicle slid off its last equilibrium with no next one found yet.
    dropping: Option<f64>,
}

impl Run {
    fn new(steps: usize) -> Self {
        Run {
            samples: Vec::with_capacity(steps),
            failure: None,
            drops: Vec::new(),
            dropping: None,
        }
    }
}

impl Course<'_> {
    /// The strokes at `travel` and where p_11 stands then.
    fn placed(&self, travel: f64) -> (Vec<f64>, f64) {
        let strokes = self
            .schedule
            .strokes_at(travel, self.schedule.time_at(travel, self.request.speed));
        (strokes, self.request.start + self.anchor_offset + travel)
    }

    /// The attitude at `travel` from a nearby one.
    fn solve_at(
        &self,
        travel: f64,
        near: Option<&TerrainAttitude>,
    ) -> Result<TerrainAttitude, TerrainSolveError> {
        let (strokes, anchor_x) = self.placed(travel);
        solve_on_terrain_at(
            self.vehicle,
            self.terrain,
            &strokes,
            Anchor::FrontPivot,
            anchor_x,
            near,
        )
    }

    /// The attitude at `travel` on `near`'s branch, by the Newton starts that continue it
    /// only ([`continue_on_terrain_at`]): for a drop's step from the attitude before it.
    fn continue_at(
        &self,
        travel: f64,
        near: &TerrainAttitude,
    ) -> Result<TerrainAttitude, TerrainSolveError> {
        let (strokes, anchor_x) = self.placed(travel);
        continue_on_terrain_at(
            self.vehicle,
            self.terrain,
            &strokes,
            Anchor::FrontPivot,
            anchor_x,
            near,
        )
    }

    /// The attitude the vehicle settles into at `travel` when `near`'s branch has ended
    /// (`failed`: the direct solve from `near` there, where it was made and lost).
    fn settle_at(
        &self,
        travel: f64,
        near: &TerrainAttitude,
        failed: Option<&TerrainSolveError>,
    ) -> Result<TerrainAttitude, TerrainSolveError> {
        let (strokes, anchor_x) = self.placed(travel);
        settle_on_terrain_at(
            self.vehicle,
            self.terrain,
            &strokes,
            Anchor::FrontPivot,
            anchor_x,
            near,
            failed,
        )
    }

    /// The steps `steps` of `run`, in order, until one stops the crossing.
    fn steps_over(&self, run: &mut Run, steps: std::ops::RangeInclusive<usize>) -> ControlFlow<()> {
        for k in steps {
            self.step(run, k)?;
        }
        ControlFlow::Continue(())
    }

    /// Travel (m) and time (s) at step `k`.
    fn travel_time(&self, k: usize) -> (f64, f64) {
        let travel = (k as f64 * self.request.step).min(self.distance);
        (travel, self.schedule.time_at(travel, self.request.speed))
    }

    /// The whole crossing. A long one is simulated in two parts at once (a rayon join):
    /// one thread steps on from the start while the other finds where a fresh start
    /// stands ([`Course::split`]) and steps on from there. The parts join only where the
    /// first arrives there on the fresh start's equilibrium ([`same_equilibrium`]);
    /// otherwise the first goes on alone, as one run would. Which thread gets where first
    /// never matters: the answer depends on the attitudes alone (the split is found once,
    /// by whichever thread asks first, and the second part, where its thread had not
    /// begun, is stepped then).
    fn simulate(&self) -> Run {
        let steps = self.steps;
        let mut first = Run::new(steps + 1);
        if steps < MIN_SPLIT_STEPS || !self.split {
            let _ = self.steps_over(&mut first, 0..=steps);
            return first;
        }
        let split: OnceLock<Option<(usize, CrossSample)>> = OnceLock::new();
        let give_up = AtomicBool::new(false);
        // The rest of the crossing from the split's fresh start, until the first part's
        // thread gives up on joining it (`None` then).
        let second_part = |(k, start): (usize, CrossSample)| {
            let mut second = Run::new(steps - k + 1);
            second.samples.push(start);
            for k in k + 1..=steps {
                if give_up.load(Ordering::Acquire) {
                    return None;
                }
                if self.step(&mut second, k).is_break() {
                    break;
                }
            }
            Some(second)
        };
        let earliest = SPLIT_CANDIDATES
            .iter()
            .map(|&f| self.candidate(f))
            .min()
            .unwrap_or(steps);
        let ((joins, next), second) = rayon::join(
            || {
                // The first part to the earliest split there could be, then to the split.
                let mut next = earliest + 1;
                let mut joins = false;
                if self.steps_over(&mut first, 0..=earliest).is_continue()
                    && let Some((k, start)) = split.get_or_init(|| self.split())
                {
                    next = k + 1;
                    joins = self.steps_over(&mut first, earliest + 1..=*k).is_continue()
                        && first.dropping.is_none()
                        && first
                            .samples
                            .last()
                            .is_some_and(|last| same_equilibrium(last, start));
                }
                if !joins {
                    give_up.store(true, Ordering::Release);
                }
                (joins, next)
            },
            || {
                split
                    .get_or_init(|| self.split())
                    .clone()
                    .and_then(second_part)
            },
        );
        match (joins, second) {
            // The second part's thread gives up only where the parts do not join.
            (true, Some(mut second)) => {
                if let Some(last) = first.samples.last_mut() {
                    last.attitude.forget_warm_start();
                }
                first.samples.extend(second.samples.drain(1..));
                first.failure = second.failure;
                first.drops.append(&mut second.drops);
            }
            _ => {
                if first.failure.is_none() {
                    let _ = self.steps_over(&mut first, next..=steps);
                }
            }
        }
        first
    }

    /// The step at `fraction` of the crossing.
    fn candidate(&self, fraction: f64) -> usize {
        ((self.steps as f64 * fraction) as usize).min(self.steps)
    }

    /// Where a long crossing splits ([`Course::simulate`]): the first of
    /// [`SPLIT_CANDIDATES`] where a fresh start stands (an attitude found with no nearby
    /// one, passing the crossing's checks), with that attitude.
    fn split(&self) -> Option<(usize, CrossSample)> {
        SPLIT_CANDIDATES.iter().find_map(|&fraction| {
            let k = self.candidate(fraction);
            let attitude = self.solve_at(self.travel_time(k).0, None).ok()?;
            let mut run = Run::new(1);
            self.record(&mut run, k, attitude)
                .is_continue()
                .then_some(())?;
            run.samples.pop().map(|start| (k, start))
        })
    }

    /// Records the attitude found at step `k` in `run`, with its verdict: `Break` where
    /// the crossing fails there.
    fn record(&self, run: &mut Run, k: usize, attitude: TerrainAttitude) -> ControlFlow<()> {
        let (travel, time) = self.travel_time(k);
        let position = self.request.start + travel;
        let strokes = self.schedule.strokes_at(travel, time);
        let fail = |reason| CrossFailure {
            time,
            position,
            reason,
        };
        let friction = attitude.friction_check(self.vehicle.ground());
        // Tangential forces pointing back: the tracks brake to hold the vehicle.
        let braking = attitude
            .contacts
            .iter()
            .map(|c| c.tangential_force)
            .sum::<f64>()
            < 0.0;
        let slides = braking && !friction.holds();
        let sample = CrossSample {
            time,
            position,
            stroke_changes: strokes,
            required_friction: friction.required,
            available_friction: friction.available,
            slides,
            attitude,
        };
        let clearance = &sample.attitude.clearance;
        let verdict = if clearance.distance < -INTERFERENCE {
            Some(CrossFailureReason::Interference {
                part: clearance.part.clone(),
                detail: format!("cuts {:.2} mm into the terrain", -clearance.distance * 1e3),
            })
        } else if !friction.holds() && !slides {
            Some(CrossFailureReason::Traction {
                part: friction
                    .part
                    .map_or_else(String::new, |p: ContactPart| p.to_string()),
                required: friction.required,
                available: friction.available,
            })
        } else {
            None
        };
        // Only the last sample starts the next step (and a drop's approach
        // keeps its own copy): the one before is a record from now on.
        if let Some(previous) = run.samples.last_mut() {
            previous.attitude.forget_warm_start();
        }
        run.samples.push(sample);
        match verdict {
            Some(reason) => {
                run.failure = Some(fail(reason));
                ControlFlow::Break(())
            }
            None => ControlFlow::Continue(()),
        }
    }

    /// Step `k` of the crossing, from `run`'s state: `Break` where the crossing stops. A
    /// pose solve the step makes again from the same inputs is not made again
    /// ([`remembering_failed_solves`]).
    fn step(&self, run: &mut Run, k: usize) -> ControlFlow<()> {
        // One vehicle on one terrain, and no parallel work inside a step (nothing of
        // another crossing can run on this thread within the scope).
        remembering_failed_solves(|| self.step_at(run, k))
    }

    /// [`Self::step`].
    fn step_at(&self, run: &mut Run, k: usize) -> ControlFlow<()> {
        let (travel, time) = self.travel_time(k);
        let position = self.request.start + travel;
        let near = run.samples.last().map(|s| &s.attitude);
        let fail = |reason| CrossFailure {
            time,
            position,
            reason,
        };
        // In a drop the last sample is the attitude before it, whose branch has ended: from
        // it only the continuing starts (the fresh start below looks for where the vehicle
        // comes to rest).
        let solved = match (near, run.dropping) {
            (Some(near), Some(_)) => self.continue_at(travel, near),
            _ => self.solve_at(travel, near),
        };
        // Where Newton loses the branch (a contact appearing or leaving), approach the
        // position in smaller steps from the last attitude: continuation, not a new start;
        // where the branch ends, settle into the next. Only at a drop's first step: after
        // it the last sample is still the one before the drop, whose branch that step
        // approached to its end and settled from, and the sub-steps would walk the same
        // branch to the same end step after step (the settles, from the same attitudes,
        // ended a drop in 11 of its 2,726 later steps over the obstacle capabilities, at
        // up to two settling scans a step: docs/model.md, "A drop").
        let drop_goes_on = run.dropping.is_some() && lost(&solved);
        let solved = match near {
            Some(near) if (lost(&solved) || blocked(&solved)) && !drop_goes_on => {
                let previous = run
                    .samples
                    .last()
                    .map_or(0.0, |s| s.position - self.request.start);
                // The direct solve's failure, where it lost the branch: settling from
                // `near` below need not repeat its Newton starts.
                let direct_failure = solved.as_ref().err().filter(|_| lost(&solved)).cloned();
                let (approached, furthest) = approach(
                    &|at, near| self.solve_at(at, Some(near)),
                    near,
                    previous,
                    travel,
                    solved,
                );
                if lost(&approached) {
                    // The branch ends here: the vehicle settles into the next one, turning
                    // from where the branch was last followed, else from the last sample.
                    let settled = furthest.map(|f| self.settle_at(travel, &f, None));
                    match settled {
                        Some(settled) if !lost(&settled) => settled,
                        _ => self.settle_at(travel, near, direct_failure.as_ref()),
                    }
                } else {
                    approached
                }
            }
            _ => solved,
        };
        // Off its last equilibrium (sliding, or tipping over an edge) the vehicle is found
        // where it comes to rest, from a fresh start. A fresh start that finds a sprocket or
        // idler in a face has only the level pose to say so (not where the vehicle is): no
        // equilibrium yet, and the drop below goes on looking.
        let solved = if k > 0 && lost(&solved) {
            match self.solve_at(travel, None) {
                Err(TerrainSolveError::Blocked { .. }) => solved,
                other => other,
            }
        } else {
            solved
        };
        if k > 0 && lost(&solved) {
            let from = *run.dropping.get_or_insert(position);
            if position - from < MAX_DROP && k < self.steps {
                return ControlFlow::Continue(());
            }
        }
        if let (Some(from), Ok(_)) = (run.dropping, &solved) {
            run.drops.push((from, position));
            run.dropping = None;
        }
        match solved {
            Ok(attitude) => self.record(run, k, attitude),
            Err(error) => {
                let reason = match error {
                    TerrainSolveError::Solve(SolveError::CannotStand { .. }) => {
                        CrossFailureReason::TipsOver(error.to_string())
                    }
                    TerrainSolveError::Solve(SolveError::Stroke(_)) => {
                        CrossFailureReason::Stroke(error.to_string())
                    }
                    TerrainSolveError::Solve(SolveError::BelowGround {
                        ref point, height, ..
                    }) => CrossFailureReason::Interference {
                        part: point.clone(),
                        detail: format!("{:.2} mm below the ground", -height * 1e3),
                    },
                    TerrainSolveError::Blocked {
                        ref part, depth, ..
                    } => CrossFailureReason::Interference {
                        part: part.clone(),
                        detail: format!(
                            "runs into a face of the terrain (it would cut {:.2} mm into it)",
                            depth * 1e3
                        ),
                    },
                    other => CrossFailureReason::NoEquilibrium(other.to_string()),
                };
                run.failure = Some(fail(reason));
                ControlFlow::Break(())
            }
        }
    }
}

/// Whether two attitudes at the same place are the same equilibrium: the same contacts,
/// every unit's pitch and the frame's place within [`SAME_EQUILIBRIUM`].
fn same_equilibrium(a: &CrossSample, b: &CrossSample) -> bool {
    let near = |p: f64, q: f64| (p - q).abs() <= SAME_EQUILIBRIUM;
    let same_place = a.position.to_bits() == b.position.to_bits();
    let (a, b) = (&a.attitude, &b.attitude);
    same_place
        && a.contacts.len() == b.contacts.len()
        && a.contacts
            .iter()
            .zip(&b.contacts)
            .all(|(p, q)| p.part == q.part)
        && a.attitude.units.len() == b.attitude.units.len()
        && a.attitude
            .units
            .iter()
            .zip(&b.attitude.units)
            .all(|(p, q)| {
                near(p.pitch, q.pitch)
                    && near(p.sprocket.x, q.sprocket.x)
                    && near(p.sprocket.y, q.sprocket.y)
            })
        && near(a.origin_x, b.origin_x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall_replay(split: bool) -> Crossing {
        let vehicle = Vehicle::paper();
        let plan = crate::plan_wall_crossing(&vehicle, &crate::PlanRequest::paper(0.4))
            .expect("the paper's plan");
        let terrain = crate::replay::wall_terrain(&plan).expect("its wall");
        let request = CrossRequest {
            step: 0.001,
            ..CrossRequest::default()
        };
        let schedule = Schedule::Plan(Box::new(plan));
        simulate_with(&vehicle, &terrain, &schedule, &request, split).expect("a crossing")
    }

    /// The wall replay at 1 mm steps (5,039) splits at 0.585 (a fresh start stands there,
    /// front unit on the wall, rear on the ground): the same crossing as one run, the
    /// first part bit for bit and the second within the solvers' tolerance.
    #[test]
    fn a_long_crossing_in_two_parts_is_the_crossing_in_one() {
        let one = wall_replay(false);
        let two = wall_replay(true);
        assert!(one.crosses() && two.crosses());
        assert_eq!(one.samples.len(), 5039);
        assert_eq!(two.samples.len(), one.samples.len());
        assert_eq!(two.drops, one.drops);
        let split = ((one.samples.len() - 1) as f64 * SPLIT_CANDIDATES[0]) as usize;
        let mut differ = 0;
        for (k, (a, b)) in one.samples.iter().zip(&two.samples).enumerate() {
            assert_eq!(a.position.to_bits(), b.position.to_bits());
            if k <= split {
                assert_eq!(a, b, "step {k}, before the split");
                continue;
            }
            assert!(same_equilibrium(a, b), "step {k}");
            let (p, q) = (&a.attitude, &b.attitude);
            for (u, v) in p.attitude.units.iter().zip(&q.attitude.units) {
                assert!((u.pitch - v.pitch).abs() < 1e-11, "step {k}");
            }
            assert!((p.clearance.distance - q.clearance.distance).abs() < 1e-10);
            differ += usize::from(a != b);
        }
        // The second part is its own run (from the fresh start): not the same bits.
        assert!(differ > 0);
    }

    /// Which thread finds the split, and whether the second part's thread ever runs
    /// beside the first, does not change a bit of the answer.
    #[test]
    fn the_split_crossing_is_the_same_on_one_thread() {
        let pool = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool")
        };
        let alone = pool(1).install(|| wall_replay(true));
        let beside = pool(2).install(|| wall_replay(true));
        assert_eq!(alone, beside);
    }
}
