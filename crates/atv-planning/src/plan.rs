//! The vertical-wall crossing of the paper's Section 5.3, for a chain of N units: 2N
//! phases generated from the chain ([`crate::capability::phases`]) and a recovery, 2N + 1
//! in all (five for the paper's two units).
//!
//! 1. **Key states.** For each crossing phase the smallest whole-millimetre stroke change
//!    of its driving joint (both cylinders together, every other joint at neutral) that
//!    lifts the phase's governing point above the wall top
//!    ([`crate::capability::clearances`]); the last phase recovers to level.
//! 2. **Timing.** The first unit's first suspension pivot p_11 moves at the reference
//!    speed. Sprocket and idler are wrapped by envelopes of radius r + h_t (the track
//!    around the wheel); an envelope meets the wall where it crosses the wall-top height,
//!    dx = √((r + h_t)² − (h − h_w)²) ahead of (or behind) its centre at height h. Each
//!    phase ends at an event evaluated in that phase's end-state attitude: the first
//!    sprocket phase when that sprocket's envelope reaches the wall face (it starts
//!    `start_distance` away); an idler phase when the idler's envelope leaves the far edge
//!    (face + wall width); a joint phase when the sprocket envelope of the unit behind the
//!    joint reaches the face; the recovery lasts `recovery_duration`.
//! 3. **Sprocket speeds** at the key moments from the ground traction balance at the
//!    key attitude (common ω, v = reference speed, a = 0).
//! 4. **Trajectories.** PCHIP through the key (time, stroke) points of every cylinder and
//!    the key (time, ω) points.
//! 5. **Checks** along the sampled trajectory, each solving the static attitude: stroke
//!    range, stroke rate, pitch moment against mechanism capacity, sprocket acceleration.

use atv_contact::PressureModel;
use atv_dynamics::drive::solve_drive;
use atv_dynamics::{
    DriveCondition, DriveError, DriveMode, StaticAttitude, StaticSolver, sweep_strokes,
};
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_vehicle::Vehicle;
use thiserror::Error;

use crate::capability::{CapabilityError, Governing, Phase, clearances};
use atv_numeric::grid::by_step_with_slack;

/// Most trajectory samples a plan takes (a 10 ms step over a day).
const MAX_SAMPLES: usize = 10_000_000;
use crate::pchip::{EndSlopes, Pchip, PchipError};

/// The timing rule, as reported with every plan.
pub const TIMING_RULE: &str = "the first unit's first pivot p_11 moves at the reference speed; sprocket and idler \
envelopes of radius r + h_t meet the wall where they cross the wall-top height; phase 1 ends when the first unit's \
sprocket envelope reaches the wall face (start_distance after the start), each idler phase when that idler's envelope \
leaves the far edge, each joint phase when the sprocket envelope of the unit behind the joint reaches the face, each \
in that phase's end-state attitude; the last phase (recovery to level) lasts recovery_duration";

/// What to plan for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRequest {
    /// Wall height, m.
    pub wall_height: f64,
    /// Wall width (top, along the travel), m.
    pub wall_width: f64,
    /// Gap from the front sprocket envelope to the wall face at the start, m.
    pub start_distance: f64,
    /// Reference speed of the front unit, m/s.
    pub speed: f64,
    /// Duration of phase 5, the recovery to level, s.
    pub recovery_duration: f64,
    /// Trajectory sample spacing, s.
    pub sample_step: f64,
    /// End slopes of the PCHIP trajectories.
    pub end_slopes: EndSlopes,
    /// Largest allowed |stroke rate|, m/s (None: not checked against a limit).
    pub max_stroke_rate: Option<f64>,
    /// Largest allowed |sprocket acceleration|, rad/s² (None: not checked).
    pub max_sprocket_acceleration: Option<f64>,
    /// Pressure law for the traction balance.
    pub pressure: PressureModel,
    /// Stroke grid for the key-state search, m.
    pub search_step: f64,
}

impl PlanRequest {
    /// The paper's case for a wall of `wall_height` (m): 100 mm wide, 1 m away, 0.5 m/s,
    /// 1 s recovery, 10 ms samples, plain PCHIP, quadratic pressure.
    pub fn paper(wall_height: f64) -> PlanRequest {
        PlanRequest {
            wall_height,
            wall_width: 0.1,
            start_distance: 1.0,
            speed: 0.5,
            recovery_duration: 1.0,
            sample_step: 0.01,
            end_slopes: EndSlopes::Pchip,
            max_stroke_rate: None,
            max_sprocket_acceleration: None,
            pressure: PressureModel::Quadratic,
            search_step: 0.5e-3,
        }
    }
}

/// Why no plan can be given.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A request value out of its range.
    #[error("{what}")]
    BadRequest {
        /// What is wrong, naming the value.
        what: String,
    },
    /// The wall cannot be climbed, or an attitude failed.
    #[error(transparent)]
    Capability(#[from] CapabilityError),
    /// A traction balance failed.
    #[error(transparent)]
    Drive(#[from] DriveError),
    /// A trajectory sample could not be solved.
    #[error("trajectory sample at t = {time:.3} s: {source}")]
    Sample {
        /// Sample time, s.
        time: f64,
        /// The solver's error.
        source: atv_dynamics::SolveError,
    },
    /// The key times do not increase (a phase would end before it starts).
    #[error("phase {phase} would end {:.1} mm before it starts: {why}", -distance * 1e3)]
    PhaseOrder {
        /// The phase.
        phase: usize,
        /// Its (negative) travel, m.
        distance: f64,
        /// Hint.
        why: &'static str,
    },
    /// Internal: the interpolant could not be built.
    #[error(transparent)]
    Interpolation(#[from] PchipError),
}

/// One phase of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanPhase {
    /// 1 … 2N + 1.
    pub number: usize,
    /// What happens.
    pub name: String,
    /// The point that must clear the wall (None for the recovery).
    pub governing: Option<Phase>,
    /// The driving joint's stroke change held at the phase's end, m (0 for the recovery).
    pub stroke_change: f64,
    /// Every cylinder's stroke change at the phase's end, m, chain order.
    pub stroke_changes: Vec<f64>,
    /// The attitude at the phase's end.
    pub attitude: StaticAttitude,
    /// The governing point's height at the phase's end, m (None for the recovery).
    pub governing_height: Option<f64>,
    /// Start and end time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
    /// Distance p_11 travels in the phase, m.
    pub distance: f64,
}

/// One trajectory sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Every cylinder's stroke change, m, chain order.
    pub stroke_changes: Vec<f64>,
    /// Their rates, m/s.
    pub stroke_rates: Vec<f64>,
    /// Sprocket speed, rad/s.
    pub sprocket_speed: f64,
    /// Its rate, rad/s².
    pub sprocket_acceleration: f64,
    /// Every unit's pitch, rad, front to back.
    pub unit_pitches: Vec<f64>,
    /// Every joint's (M_A1, M_A2), N·m.
    pub pitch_moments: Vec<(f64, f64)>,
    /// The largest |M| / capacity over every cylinder, in the demanded directions.
    pub capacity_ratio: f64,
}

/// One feasibility check over the sampled trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Short identifier.
    pub name: &'static str,
    /// What it checks.
    pub description: &'static str,
    /// The worst value over the samples (SI: m, m/s, rad/s², ratio).
    pub value: f64,
    /// The limit it is held to, if any.
    pub limit: Option<f64>,
    /// Whether every sample is within the limit (true without a limit).
    pub passed: bool,
    /// Time of the worst sample, s.
    pub worst_time: f64,
}

/// A complete wall-crossing plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The request.
    pub request: PlanRequest,
    /// Phases 1 … 2N + 1.
    pub phases: Vec<PlanPhase>,
    /// Key moments t0 … t_{2N+1}, s.
    pub key_times: Vec<f64>,
    /// Every cylinder's stroke change at each key moment, m (chain order).
    pub key_stroke_changes: Vec<Vec<f64>>,
    /// Sprocket speeds at the key moments, rad/s.
    pub key_sprocket_speeds: Vec<f64>,
    /// The sampled trajectory.
    pub trajectory: Vec<Sample>,
    /// Feasibility checks.
    pub checks: Vec<Check>,
}

impl Plan {
    /// Total duration, s.
    pub fn total_duration(&self) -> f64 {
        self.key_times.last().copied().unwrap_or(0.0)
    }
    /// Whether every check passed.
    pub fn feasible(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
}

fn positive(name: &str, value: f64) -> Result<f64, PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PlanError::BadRequest {
            what: format!("{name} {value}: must be a number > 0"),
        })
    }
}

/// Horizontal reach of an envelope of radius `radius` around a centre at `height` where
/// it crosses the wall-top height (0 when it does not reach it).
fn envelope_reach(radius: f64, height: f64, wall: f64) -> f64 {
    (radius * radius - (height - wall).powi(2)).max(0.0).sqrt()
}

/// X of p_11 when an event point meets the wall, in the attitude `a` (X from the wall
/// face): `point` picks the event's centre from the attitude, `ahead` says whether the
/// envelope leads (meets the face) or trails (leaves the far edge).
fn p11_at_event(
    a: &StaticAttitude,
    point: atv_kinematics::Point,
    ahead: bool,
    request: &PlanRequest,
    radius: f64,
) -> f64 {
    let p11 = a.units[0].wheels[0].pivot.x;
    let reach = envelope_reach(radius, point.y, request.wall_height);
    let relative = point.x - p11;
    if ahead {
        -reach - relative
    } else {
        request.wall_width + reach - relative
    }
}

fn validate(request: &PlanRequest) -> Result<(), PlanError> {
    positive("wall height (m)", request.wall_height)?;
    positive("wall width (m)", request.wall_width)?;
    positive("speed (m/s)", request.speed)?;
    positive("sample step (s)", request.sample_step)?;
    positive("search step (m)", request.search_step)?;
    // Phase 1 is the approach: with no distance to the wall it would have no time to
    // reach its stroke (an infinite stroke rate).
    positive("start distance (m)", request.start_distance)?;
    // The stroke must return to level in some time: zero would be an infinite rate.
    positive("recovery duration (s)", request.recovery_duration)?;
    for (name, limit) in [
        ("stroke-rate limit (m/s)", request.max_stroke_rate),
        (
            "sprocket-acceleration limit (rad/s²)",
            request.max_sprocket_acceleration,
        ),
    ] {
        if let Some(limit) = limit {
            positive(name, limit)?;
        }
    }
    Ok(())
}

/// Plans the crossing of a vertical wall.
pub fn plan_wall_crossing(vehicle: &Vehicle, request: &PlanRequest) -> Result<Plan, PlanError> {
    validate(request)?;
    let radius = vehicle.track().wheel_centre_height();
    let key = clearances(vehicle, request.wall_height, request.search_step)?;
    let solver = StaticSolver::new(vehicle);
    let cylinders = vehicle.cylinder_count();
    let level = solver.solve_common(0.0).map_err(CapabilityError::from)?;
    let crossing = key.len();

    // Where p_11 is at the end of each phase, from the wall face: a sprocket phase ends
    // when the sprocket's envelope meets the face (leading), an idler phase when the
    // idler's leaves the far edge (trailing), a joint phase when the sprocket of the unit
    // behind the joint meets the face.
    let events: Vec<f64> = key
        .iter()
        .map(|k| {
            let attitude = &k.attitude;
            let (point, leading) = match k.phase.governing {
                Governing::Sprocket { unit } => (attitude.units[unit].sprocket, true),
                Governing::Idler { unit } => (attitude.units[unit].idler, false),
                Governing::Hitch { joint } => (attitude.units[joint + 1].sprocket, true),
            };
            p11_at_event(attitude, point, leading, request, radius)
        })
        .collect();
    let mut distances = vec![request.start_distance; crossing];
    for phase in 1..crossing {
        distances[phase] = events[phase] - events[phase - 1];
        if distances[phase] < 0.0 {
            return Err(PlanError::PhaseOrder {
                phase: phase + 1,
                distance: distances[phase],
                why: "the event that ends it comes before the one that ends the phase before (an unusually narrow or \
                      tall unit geometry)",
            });
        }
    }
    let mut key_times = vec![0.0; crossing + 2];
    for phase in 0..crossing {
        key_times[phase + 1] = key_times[phase] + distances[phase] / request.speed;
    }
    key_times[crossing + 1] = key_times[crossing] + request.recovery_duration;
    let neutral = vec![0.0; cylinders];
    let mut key_stroke_changes = vec![neutral.clone()];
    key_stroke_changes.extend(
        key.iter()
            .map(|k| k.phase.stroke_changes(cylinders, k.whole_mm_stroke_change)),
    );
    key_stroke_changes.push(neutral);

    // Sprocket speeds from the traction balance at each key attitude.
    let mut key_sprocket_speeds = Vec::with_capacity(key_stroke_changes.len());
    for changes in &key_stroke_changes {
        let state = solve_drive(
            vehicle,
            DriveMode::Active {
                stroke_changes: changes.clone(),
            },
            DriveCondition {
                speed: request.speed,
                acceleration: 0.0,
                pressure: request.pressure,
            },
        )?;
        key_sprocket_speeds.push(state.sprocket_speed);
    }

    let strokes: Vec<Pchip> = (0..cylinders)
        .map(|c| {
            let knots: Vec<f64> = key_stroke_changes.iter().map(|k| k[c]).collect();
            Pchip::new(&key_times, &knots, request.end_slopes)
        })
        .collect::<Result<_, _>>()?;
    let omega = Pchip::new(&key_times, &key_sprocket_speeds, request.end_slopes)?;
    let total = key_times[crossing + 1];
    let mut times: Vec<f64> = by_step_with_slack(0.0, total, request.sample_step, 0.0, MAX_SAMPLES)
        .map_err(|error| PlanError::BadRequest {
            what: format!("sample step {} s: {error}", request.sample_step),
        })?
        .collect();
    if total - times[times.len() - 1] > 1e-9 {
        times.push(total);
    }
    // PCHIP never leaves the range of its knots, but clamp against round-off at the ends.
    let (low, high) = common_stroke_change_range(vehicle.joints());
    let points: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| {
            strokes
                .iter()
                .map(|stroke| stroke.value(t).clamp(low, high))
                .collect()
        })
        .collect();
    let attitudes = sweep_strokes(vehicle, &points);
    let mut trajectory = Vec::with_capacity(times.len());
    for ((&time, changes), attitude) in times.iter().zip(points).zip(attitudes) {
        let a = attitude.map_err(|source| PlanError::Sample { time, source })?;
        let capacity_ratio = a
            .joints
            .iter()
            .map(|joint| {
                let (front, rear) = joint.capacities();
                (joint.loads.pitch_moment_front.abs() / front)
                    .max(joint.loads.pitch_moment_rear.abs() / rear)
            })
            .fold(0.0, f64::max);
        trajectory.push(Sample {
            time,
            stroke_changes: changes,
            stroke_rates: strokes.iter().map(|s| s.derivative(time)).collect(),
            sprocket_speed: omega.value(time),
            sprocket_acceleration: omega.derivative(time),
            unit_pitches: a.units.iter().map(|u| u.pitch).collect(),
            pitch_moments: a
                .joints
                .iter()
                .map(|j| (j.loads.pitch_moment_front, j.loads.pitch_moment_rear))
                .collect(),
            capacity_ratio,
        });
    }
    let checks = checks(&trajectory, &strokes, request, (low, high));

    let mut phases = Vec::with_capacity(crossing + 1);
    for index in 0..=crossing {
        let (name, governing, change, attitude) = match key.get(index) {
            Some(k) => (
                k.phase.description(),
                Some(k.phase),
                k.whole_mm_stroke_change,
                k.attitude.clone(),
            ),
            None => ("recovery to level".to_string(), None, 0.0, level.clone()),
        };
        phases.push(PlanPhase {
            number: index + 1,
            name,
            governing,
            governing_height: governing.map(|p| p.height(&attitude)),
            stroke_change: change,
            stroke_changes: key_stroke_changes[index + 1].clone(),
            attitude,
            start: key_times[index],
            end: key_times[index + 1],
            distance: if index < crossing {
                distances[index]
            } else {
                request.speed * request.recovery_duration
            },
        });
    }
    Ok(Plan {
        request: *request,
        phases,
        key_times,
        key_stroke_changes,
        key_sprocket_speeds,
        trajectory,
        checks,
    })
}

fn checks(
    samples: &[Sample],
    strokes: &[Pchip],
    request: &PlanRequest,
    (low, high): (f64, f64),
) -> Vec<Check> {
    let worst = |value: &dyn Fn(&Sample) -> f64| -> (f64, f64) {
        samples
            .iter()
            .map(|s| (value(s), s.time))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((0.0, 0.0))
    };
    // The stroke check looks at the interpolants themselves, before any clamping.
    let excursion_of = |v: f64| if v < 0.0 { v / low } else { v / high };
    let (excursion, excursion_time, raw) = samples
        .iter()
        .flat_map(|s| {
            strokes.iter().map(move |stroke| {
                let v = stroke.value(s.time);
                (excursion_of(v), s.time, v)
            })
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or((0.0, 0.0, 0.0));
    let (rate, rate_time) = worst(&|s| s.stroke_rates.iter().fold(0.0, |m: f64, r| m.max(r.abs())));
    let (ratio, ratio_time) = worst(&|s| s.capacity_ratio);
    let (accel, accel_time) = worst(&|s| s.sprocket_acceleration.abs());
    vec![
        Check {
            name: "stroke_range",
            description: "every cylinder's stroke change within the cylinders' common range",
            value: raw,
            limit: Some(if raw < 0.0 { low } else { high }),
            passed: excursion <= 1.0 + 1e-12,
            worst_time: excursion_time,
        },
        Check {
            name: "stroke_rate",
            description: "peak |stroke rate| over every cylinder",
            value: rate,
            limit: request.max_stroke_rate,
            passed: request.max_stroke_rate.is_none_or(|limit| rate <= limit),
            worst_time: rate_time,
        },
        Check {
            name: "pitch_moment",
            description: "peak pitch moment over mechanism capacity (each cylinder, demanded direction)",
            value: ratio,
            limit: Some(1.0),
            passed: ratio <= 1.0,
            worst_time: ratio_time,
        },
        Check {
            name: "sprocket_acceleration",
            description: "peak |sprocket acceleration|",
            value: accel,
            limit: request.max_sprocket_acceleration,
            passed: request
                .max_sprocket_acceleration
                .is_none_or(|limit| accel <= limit),
            worst_time: accel_time,
        },
    ]
}
