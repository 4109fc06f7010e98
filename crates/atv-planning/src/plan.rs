//! The vertical-wall crossing of the paper's Section 5.3, for a chain of N units: 2N
//! phases generated from the chain ([`crate::capability::phases`]) and a recovery, 2N + 1
//! in all (five for the paper's two units).
//!
//! 1. **Key states.** For each crossing phase the smallest whole-millimetre stroke change
//!    of its driving joint (both cylinders together, every other joint at neutral) that
//!    lifts the phase's governing point above the wall top
//!    ([`crate::capability::clearances`]); the last phase recovers to level.
//! 2. **Timing.** The path of the first unit's first suspension pivot p_11 is fixed by
//!    events; the time along it by [`Timing`]. With [`Timing::Reference`] p_11 moves at the
//!    reference speed. Sprocket and idler are wrapped by envelopes of radius r + h_t (the track
//!    around the wheel); an envelope meets the wall where it crosses the wall-top height,
//!    dx = √((r + h_t)² − (h − h_w)²) ahead of (or behind) its centre at height h. Each
//!    phase ends at an event evaluated in that phase's end-state attitude: the first
//!    sprocket phase when that sprocket's envelope reaches the wall face (it starts
//!    `start_distance` away); an idler phase when the idler's envelope leaves the far edge
//!    (face + wall width); a joint phase when the sprocket envelope of the unit behind the
//!    joint reaches the face; the recovery covers what the reference speed covers in
//!    `recovery_duration`. [`Timing::Fastest`] moves p_11 along that same path as fast as
//!    every actuator limit allows ([`crate::timing::fastest`]); [`Timing::TotalTime`]
//!    cruises at the one speed that makes the crossing take the time asked for, slowed
//!    wherever a limit binds.
//! 3. **Sprocket speeds** at the key moments from the ground traction balance at the
//!    key attitude (common ω, v = reference speed, a = 0). The slip does not depend on the
//!    speed, so ω / v at each key state holds at any speed.
//! 4. **Trajectories.** PCHIP through the key (path, stroke) points of every cylinder and
//!    the key (path, ω / v) points: at the reference speed, the same curves as PCHIP
//!    through the key (time, stroke) and (time, ω) points (PCHIP is unchanged by scaling its
//!    abscissa). A stroke's rate is its path slope times the speed; ω = v (ω / v) and
//!    ω̇ = a (ω / v) + v² d(ω / v)/dx.
//! 5. **Checks** along the sampled trajectory, each solving the static attitude and the
//!    driving equilibrium (at the sample's speed and acceleration): stroke range, stroke
//!    rate, pitch moment against mechanism capacity, sprocket acceleration, sprocket speed,
//!    sprocket torque, motor power. Each has a [`Status`]: a limit the vehicle does not
//!    give is [`Status::Unchecked`], never a pass.

use atv_contact::PressureModel;
use atv_dynamics::drive::{MAX_SPEED, solve_drive, solve_drive_at_rest, solve_drive_from};
use atv_dynamics::{
    DriveCondition, DriveError, DriveMode, DriveState, Hint, StaticAttitude, StaticSolver,
    sweep_strokes,
};
use atv_kinematics::mechanism::common_stroke_change_range;
use atv_numeric::grid::{by_count, by_step_with_slack, count_for_step};
use atv_numeric::{Stop, bisect_sign_change};
use atv_vehicle::Vehicle;
use rayon::prelude::*;
use thiserror::Error;

use crate::capability::{CapabilityError, Governing, Phase, clearances};
use crate::limits::{Bound, Limit, Limits};
use crate::pchip::{EndSlopes, Pchip, PchipError};
use crate::timing::{AccelerationBounds, Infeasible, SpeedProfile, fastest};

/// Most trajectory samples a plan takes (a 10 ms step over a day).
const MAX_SAMPLES: usize = 10_000_000;

/// Spacing of the speed-profile nodes along the path, m.
const PROFILE_STEP: f64 = 2e-3;

/// Spacing along the path of the driving equilibria the torque and power bounds are
/// linearised from (in between, linear interpolation), m.
const DRIVE_MODEL_STEP: f64 = 25e-3;

/// Acceleration (and braking) of the driving equilibria each torque linearisation is
/// taken from, m/s².
const PROBE_ACCELERATION: f64 = 0.5;

/// Most times a timed plan is built: the profile is built on nodes and the torque bound
/// on a linear model, so the plan is checked on its samples and, while a speed-dependent
/// check fails, built again with that limit planned for as far below it as it was
/// exceeded.
const MAX_ATTEMPTS: usize = 8;

/// The fraction of each limit the first profile is planned to.
const FIRST_KEEP: f64 = 0.999;

/// How much of each failing torque or power check's acceleration allowance the next
/// attempt keeps.
const ALLOWANCE_STEP: f64 = 0.7;

/// The fraction of each kind of limit a profile is planned to; for torque and power, the
/// fraction of the acceleration allowance (limit minus steady demand) it uses, since the
/// steady demand is what the linear model gets right and a discontinuity (a wheel
/// touching down) what it misses.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Keep {
    stroke: f64,
    sprocket_speed: f64,
    sprocket_acceleration: f64,
    torque: f64,
    power: f64,
}

impl Keep {
    fn first() -> Keep {
        Keep {
            stroke: FIRST_KEEP,
            sprocket_speed: FIRST_KEEP,
            sprocket_acceleration: FIRST_KEEP,
            torque: 1.0,
            power: 1.0,
        }
    }

    /// Tightens the kind of limit a failing check is held to: by how far it was exceeded
    /// (and 1 % more), or for torque and power by [`ALLOWANCE_STEP`]; false when no
    /// speed-dependent check failed.
    fn tighten(&mut self, checks: &[Check]) -> bool {
        let mut any = false;
        for check in checks.iter().filter(|c| c.status == Status::Fail) {
            let ratio = check.limit.map_or(0.5, |limit| {
                (limit / check.value).abs().min(FIRST_KEEP) * 0.99
            });
            let (kind, factor) = match check.name {
                "stroke_rate" => (&mut self.stroke, ratio),
                "sprocket_speed" => (&mut self.sprocket_speed, ratio),
                "sprocket_acceleration" => (&mut self.sprocket_acceleration, ratio),
                "sprocket_torque" => (&mut self.torque, ALLOWANCE_STEP),
                "motor_power" => (&mut self.power, ALLOWANCE_STEP),
                _ => continue,
            };
            *kind *= factor;
            any = true;
        }
        any
    }
}

/// A value within this fraction of its limit passes (round-off).
const PASS_TOLERANCE: f64 = 1e-9;

/// How the time along the path is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// p_11 moves at the reference speed throughout (the paper's Section 5.3).
    Reference,
    /// The crossing takes this long, s: the speed cruises at the one value that makes it
    /// so, lower wherever a limit binds (the paper's step (2), the trajectory parameterised
    /// by a crossing time T).
    TotalTime(f64),
    /// As fast as every limit allows.
    Fastest,
}

impl Timing {
    /// Short name for output.
    pub fn name(&self) -> &'static str {
        match self {
            Timing::Reference => "reference",
            Timing::TotalTime(_) => "total_time",
            Timing::Fastest => "fastest",
        }
    }
}

impl std::fmt::Display for Timing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every sample within every limit.
    Pass,
    /// Some sample beyond its limit.
    Fail,
    /// No sample beyond a limit, but some quantity has no limit to be held to.
    Unchecked,
}

impl Status {
    /// `pass`, `fail`, `unchecked`.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "fail",
            Status::Unchecked => "unchecked",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The timing rule, as reported with every plan.
pub const TIMING_RULE: &str = "the first unit's first pivot p_11 moves at the reference speed; sprocket and idler \
envelopes of radius r + h_t meet the wall where they cross the wall-top height; phase 1 ends when the first unit's \
sprocket envelope reaches the wall face (start_distance after the start), each idler phase when that idler's envelope \
leaves the far edge, each joint phase when the sprocket envelope of the unit behind the joint reaches the face, each \
in that phase's end-state attitude; the last phase (recovery to level) lasts recovery_duration";

/// How a timed plan ([`Timing::Fastest`], [`Timing::TotalTime`]) chooses its speed, as
/// reported with it after [`TIMING_RULE`].
pub const TIMED_RULE: &str = "the same path of p_11 (each phase ending at the same event; the recovery covers what \
the reference speed covers in recovery_duration), with the speed along it as high as every actuator limit allows: \
time-optimal, accelerating and braking as hard as the limits allow below each point's speed cap (stroke speeds over \
the strokes' path slopes, the sprocket speed), with sprocket torque and power from driving equilibria linearised in \
speed and acceleration; for a total time, capped at the one cruise speed that makes the crossing take that long";

/// What to plan for.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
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
    /// Largest allowed |stroke rate| of every cylinder, m/s, in place of the vehicle's
    /// limits (None: the vehicle's `max_speed_mm_s` / `pump_flow_l_min`).
    pub max_stroke_rate: Option<f64>,
    /// Largest allowed |sprocket acceleration|, rad/s², in place of the vehicle's (None:
    /// the vehicle's `max_sprocket_accel_rad_s2`).
    pub max_sprocket_acceleration: Option<f64>,
    /// Pressure law for the traction balance.
    pub pressure: PressureModel,
    /// Stroke grid for the key-state search, m.
    pub search_step: f64,
    /// How the time along the path is chosen.
    pub timing: Timing,
    /// Which strokes the trajectories pass through at the phase ends.
    pub knots: Knots,
}

/// The strokes the plan's trajectories pass through at each phase's end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Knots {
    /// Each phase's key stroke at its end, except that a joint phase's stroke is already
    /// reached at the end of the idler phase before it: the joint phase's constraint (the
    /// lowest hitch above the wall) holds from its start, when the hitch, just behind the
    /// idler, is over the wall's far edge. The plan `atv plan` gives, proven by the
    /// crossing simulation.
    #[default]
    HitchHeld,
    /// The paper's: every phase's key stroke (Table 7) at its own end, as Figures 29-30 and
    /// Table 8 show them. For the 400 mm wall the crossing simulation takes the hitch
    /// 4.2 mm into the wall's far edge just after t2, the stroke still short of phase 3's.
    Paper,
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
            timing: Timing::Reference,
            knots: Knots::HitchHeld,
        }
    }

    /// The request with other phase-end strokes ([`Knots`]).
    pub fn with_knots(mut self, knots: Knots) -> Self {
        self.knots = knots;
        self
    }
}

/// The paper's case for a 400 mm wall ([`PlanRequest::paper`]).
impl Default for PlanRequest {
    fn default() -> Self {
        PlanRequest::paper(0.4)
    }
}

/// Validated setters, each checking its value as [`plan_wall_crossing`] does
/// ([`PlanError::BadRequest`] naming the [`RequestField`]).
///
/// ```
/// use atv_planning::{PlanError, PlanRequest, RequestField, Timing};
///
/// let request = PlanRequest::default()
///     .with_wall_height(0.3)?
///     .with_sample_step(0.05)?
///     .with_timing(Timing::TotalTime(30.0))?;
/// assert_eq!(request.wall_height, 0.3);
/// let error = PlanRequest::default().with_speed(-1.0).unwrap_err();
/// assert!(matches!(error, PlanError::BadRequest { field: RequestField::Speed, .. }));
/// # Ok::<(), PlanError>(())
/// ```
impl PlanRequest {
    /// The wall height, m (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_wall_height(mut self, wall_height: f64) -> Result<Self, PlanError> {
        self.wall_height = positive(RequestField::WallHeight, wall_height)?;
        Ok(self)
    }

    /// The wall width along the travel, m (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_wall_width(mut self, wall_width: f64) -> Result<Self, PlanError> {
        self.wall_width = positive(RequestField::WallWidth, wall_width)?;
        Ok(self)
    }

    /// The gap from the first sprocket envelope to the wall face at the start, m (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_start_distance(mut self, start_distance: f64) -> Result<Self, PlanError> {
        self.start_distance = positive(RequestField::StartDistance, start_distance)?;
        Ok(self)
    }

    /// The reference speed of the first unit, m/s (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_speed(mut self, speed: f64) -> Result<Self, PlanError> {
        self.speed = positive(RequestField::Speed, speed)?;
        Ok(self)
    }

    /// The duration of the recovery phase, s (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_recovery_duration(mut self, duration: f64) -> Result<Self, PlanError> {
        self.recovery_duration = positive(RequestField::RecoveryDuration, duration)?;
        Ok(self)
    }

    /// The trajectory sample spacing, s (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_sample_step(mut self, step: f64) -> Result<Self, PlanError> {
        self.sample_step = positive(RequestField::SampleStep, step)?;
        Ok(self)
    }

    /// The stroke grid of the key-state search, m (> 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_search_step(mut self, step: f64) -> Result<Self, PlanError> {
        self.search_step = positive(RequestField::SearchStep, step)?;
        Ok(self)
    }

    /// A stroke-rate limit for every cylinder, m/s (> 0), in place of the vehicle's.
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_max_stroke_rate(mut self, rate: f64) -> Result<Self, PlanError> {
        self.max_stroke_rate = Some(positive(RequestField::MaxStrokeRate, rate)?);
        Ok(self)
    }

    /// A sprocket-acceleration limit, rad/s² (> 0), in place of the vehicle's.
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a value that is not a number > 0.
    pub fn with_max_sprocket_acceleration(mut self, limit: f64) -> Result<Self, PlanError> {
        self.max_sprocket_acceleration =
            Some(positive(RequestField::MaxSprocketAcceleration, limit)?);
        Ok(self)
    }

    /// How the time along the path is chosen (a total time must be > 0).
    ///
    /// # Errors
    ///
    /// [`PlanError::BadRequest`] for a total time that is not a number > 0.
    pub fn with_timing(mut self, timing: Timing) -> Result<Self, PlanError> {
        if let Timing::TotalTime(total) = timing {
            positive(RequestField::TotalTime, total)?;
        }
        self.timing = timing;
        Ok(self)
    }

    /// The end slopes of the PCHIP trajectories.
    pub fn with_end_slopes(mut self, end_slopes: EndSlopes) -> Self {
        self.end_slopes = end_slopes;
        self
    }

    /// The pressure law of the traction balance.
    pub fn with_pressure(mut self, pressure: PressureModel) -> Self {
        self.pressure = pressure;
        self
    }
}

/// Why no plan can be given.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A request value out of its range.
    #[error("{field} {value}: {reason}")]
    BadRequest {
        /// Which field of the [`PlanRequest`].
        field: RequestField,
        /// Its value, SI (m, m/s, s).
        value: f64,
        /// What it must be.
        reason: String,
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
    /// The driving equilibrium at a trajectory sample could not be solved.
    #[error("driving equilibrium at t = {time:.3} s: {error}")]
    SampleDrive {
        /// Sample time, s.
        time: f64,
        /// The drive solver's error.
        error: DriveError,
    },
    /// The crossing time asked for is shorter than the limits allow.
    #[error(
        "a crossing in {asked} s is impossible: {} binds, and the shortest crossing under every limit takes {shortest:.3} s",
        limit.map_or_else(|| "no single limit".to_string(), |l| l.describe())
    )]
    TooShort {
        /// The time asked for, s.
        asked: f64,
        /// The shortest feasible time, s.
        shortest: f64,
        /// The limit that holds the fastest crossing for the longest time.
        limit: Option<Limit>,
    },
    /// No speed satisfies a limit at some point of the path (a steady demand already
    /// beyond it).
    #[error(
        "no speed satisfies {} {position:.3} m into the crossing",
        limit.map_or_else(|| "the limits".to_string(), |l| l.describe())
    )]
    NoFeasibleSpeed {
        /// Path travelled by p_11, m.
        position: f64,
        /// The limit.
        limit: Option<Limit>,
    },
    /// Nothing bounds the speed somewhere on the path, or the acceleration anywhere, so
    /// there is no fastest crossing.
    #[error(
        "no limit bounds the {what} {position:.3} m into the crossing: give the vehicle {hint}"
    )]
    Unbounded {
        /// "speed" or "acceleration".
        what: &'static str,
        /// Path travelled by p_11, m.
        position: f64,
        /// Which fields would bound it.
        hint: &'static str,
    },
    /// Internal: the interpolant could not be built.
    #[error(transparent)]
    Interpolation(#[from] PchipError),
}

/// One phase of the plan.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PlanPhase {
    /// 1 … 2N + 1.
    pub number: usize,
    /// What happens.
    pub name: String,
    /// The point that must clear the wall (None for the recovery).
    pub governing: Option<Phase>,
    /// The phase's key stroke change (Table 7), m: the smallest whole-millimetre change of
    /// the driving joint at which its point clears the wall (0 for the recovery).
    pub stroke_change: f64,
    /// Every cylinder's stroke change the trajectory passes through at the phase's end, m,
    /// chain order: the key stroke, or under [`Knots::HitchHeld`] the next joint phase's
    /// where that comes next.
    pub stroke_changes: Vec<f64>,
    /// The key state: the attitude at the key stroke change.
    pub attitude: StaticAttitude,
    /// The governing point's height at the phase's end, m (None for the recovery).
    pub governing_height: Option<f64>,
    /// Start and end time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
    /// Distance p_11 travels in the phase, m.
    pub distance: f64,
    /// The limit that holds the speed for the longest time in the phase (None at the
    /// reference speed, or where nothing binds).
    pub limiting: Option<Limit>,
}

impl PlanPhase {
    /// How long the phase lasts, s.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// One trajectory sample.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Path travelled by p_11, m.
    pub position: f64,
    /// Speed of p_11, m/s.
    pub speed: f64,
    /// Acceleration of p_11, m/s².
    pub acceleration: f64,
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
    /// Every unit's torque on each of its sprockets, N·m, from the driving equilibrium at
    /// the sample's speed and acceleration.
    pub sprocket_torques: Vec<f64>,
    /// Every unit's drive power, both sprockets, W.
    pub motor_powers: Vec<f64>,
}

/// What a [`Check`] checks, with the SI unit of its `value` and `limit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CheckKind {
    /// Every cylinder's stroke change within the common range; m (signed: the worst
    /// excursion, against the end of the range on its side).
    StrokeRange,
    /// Peak |stroke rate| against each cylinder's limit in that direction; m/s.
    StrokeRate,
    /// Peak pitch moment over the mechanism's capacity in the demanded direction; a ratio
    /// (limit 1).
    PitchMoment,
    /// Peak |sprocket angular acceleration|; rad/s².
    SprocketAcceleration,
    /// Peak sprocket speed; rad/s.
    SprocketSpeed,
    /// Peak |sprocket torque| of every unit; N·m.
    SprocketTorque,
    /// Peak |drive power| of every unit, both sprockets; W.
    MotorPower,
}

impl CheckKind {
    /// The identifier in JSON and CSV: `stroke_range`, `stroke_rate`, ….
    pub fn name(self) -> &'static str {
        match self {
            CheckKind::StrokeRange => "stroke_range",
            CheckKind::StrokeRate => "stroke_rate",
            CheckKind::PitchMoment => "pitch_moment",
            CheckKind::SprocketAcceleration => "sprocket_acceleration",
            CheckKind::SprocketSpeed => "sprocket_speed",
            CheckKind::SprocketTorque => "sprocket_torque",
            CheckKind::MotorPower => "motor_power",
        }
    }

    /// What it checks, in words.
    pub fn description(self) -> &'static str {
        match self {
            CheckKind::StrokeRange => {
                "every cylinder's stroke change within the cylinders' common range"
            }
            CheckKind::StrokeRate => {
                "peak |stroke rate| over every cylinder (against its limit in that direction)"
            }
            CheckKind::PitchMoment => {
                "peak pitch moment over mechanism capacity (each cylinder, demanded direction)"
            }
            CheckKind::SprocketAcceleration => "peak |sprocket acceleration|",
            CheckKind::SprocketSpeed => "peak sprocket speed",
            CheckKind::SprocketTorque => {
                "peak |sprocket torque| of every unit (driving equilibrium at the plan's speed and acceleration)"
            }
            CheckKind::MotorPower => "peak |drive power| of every unit (both sprockets)",
        }
    }

    /// The SI unit of `value` and `limit`: `m`, `m/s`, `ratio`, `rad/s²`, `rad/s`, `N·m`,
    /// `W`.
    pub fn si_unit(self) -> &'static str {
        match self {
            CheckKind::StrokeRange => "m",
            CheckKind::StrokeRate => "m/s",
            CheckKind::PitchMoment => "ratio",
            CheckKind::SprocketAcceleration => "rad/s²",
            CheckKind::SprocketSpeed => "rad/s",
            CheckKind::SprocketTorque => "N·m",
            CheckKind::MotorPower => "W",
        }
    }
}

impl std::fmt::Display for CheckKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One feasibility check over the sampled trajectory.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Check {
    /// What it checks (and the unit of `value` and `limit`).
    pub kind: CheckKind,
    /// `kind.name()`, kept for matching by name.
    pub name: &'static str,
    /// `kind.description()`.
    pub description: &'static str,
    /// The worst value over the samples (SI: m, m/s, rad/s, rad/s², N·m, W, ratio): where
    /// the quantities have different limits, the one closest to (or furthest beyond) its
    /// own limit.
    pub value: f64,
    /// The limit it is held to, if any.
    pub limit: Option<f64>,
    /// Which limit (None for the geometric checks and where none is given).
    pub limiting: Option<Limit>,
    /// Pass, fail or unchecked (no limit given for some quantity).
    pub status: Status,
    /// Whether the check passed: `status == Status::Pass` (an unchecked quantity is not a
    /// pass).
    pub passed: bool,
    /// Time of the worst sample, s.
    pub worst_time: f64,
}

/// A complete wall-crossing plan.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Plan {
    /// The request.
    pub request: PlanRequest,
    /// Phases 1 … 2N + 1.
    pub phases: Vec<PlanPhase>,
    /// Key moments t0 … t_{2N+1}, s.
    pub key_times: Vec<f64>,
    /// Every cylinder's stroke change at each key moment, m (chain order).
    pub key_stroke_changes: Vec<Vec<f64>>,
    /// Sprocket speeds at the key moments, rad/s (at the speed the profile has there).
    pub key_sprocket_speeds: Vec<f64>,
    /// The sampled trajectory.
    pub trajectory: Vec<Sample>,
    /// Feasibility checks.
    pub checks: Vec<Check>,
    /// The limits the plan was held to.
    pub limits: Limits,
    /// The speed profile along the path.
    pub profile: SpeedProfile,
    /// Duration of the same crossing at the reference speed, s.
    pub reference_duration: f64,
}

impl Plan {
    /// Total duration, s.
    pub fn total_duration(&self) -> f64 {
        self.key_times.last().copied().unwrap_or(0.0)
    }
    /// Whether every check passed (an unchecked one is not a pass).
    pub fn feasible(&self) -> bool {
        self.checks.iter().all(|c| c.status == Status::Pass)
    }
    /// Fail if any check fails, else unchecked if any is, else pass.
    pub fn status(&self) -> Status {
        let any = |status| self.checks.iter().any(|c| c.status == status);
        if any(Status::Fail) {
            Status::Fail
        } else if any(Status::Unchecked) {
            Status::Unchecked
        } else {
            Status::Pass
        }
    }
    /// The check of `kind` (every plan has one of each).
    pub fn check(&self, kind: CheckKind) -> Option<&Check> {
        self.checks.iter().find(|check| check.kind == kind)
    }

    /// Time saved against the reference-speed plan, s (negative: slower).
    pub fn time_saved(&self) -> f64 {
        self.reference_duration - self.total_duration()
    }
}

/// A field of a [`PlanRequest`], as named in [`PlanError::BadRequest`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RequestField {
    /// [`PlanRequest::wall_height`], m.
    WallHeight,
    /// [`PlanRequest::wall_width`], m.
    WallWidth,
    /// [`PlanRequest::speed`], m/s.
    Speed,
    /// [`PlanRequest::sample_step`], s.
    SampleStep,
    /// [`PlanRequest::search_step`], m.
    SearchStep,
    /// [`PlanRequest::start_distance`], m.
    StartDistance,
    /// [`PlanRequest::recovery_duration`], s.
    RecoveryDuration,
    /// The total time of [`Timing::TotalTime`], s.
    TotalTime,
    /// The length of the path the first pivot travels, m (its sampling).
    PathLength,
    /// [`PlanRequest::max_stroke_rate`], m/s.
    MaxStrokeRate,
    /// [`PlanRequest::max_sprocket_acceleration`], rad/s².
    MaxSprocketAcceleration,
}

impl std::fmt::Display for RequestField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RequestField::WallHeight => "wall height (m)",
            RequestField::WallWidth => "wall width (m)",
            RequestField::Speed => "speed (m/s)",
            RequestField::SampleStep => "sample step (s)",
            RequestField::SearchStep => "search step (m)",
            RequestField::StartDistance => "start distance (m)",
            RequestField::RecoveryDuration => "recovery duration (s)",
            RequestField::TotalTime => "total time (s)",
            RequestField::PathLength => "path length (m)",
            RequestField::MaxStrokeRate => "stroke-rate limit (m/s)",
            RequestField::MaxSprocketAcceleration => "sprocket-acceleration limit (rad/s²)",
        })
    }
}

fn positive(field: RequestField, value: f64) -> Result<f64, PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PlanError::BadRequest {
            field,
            value,
            reason: "must be a number > 0".to_string(),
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
    positive(RequestField::WallHeight, request.wall_height)?;
    positive(RequestField::WallWidth, request.wall_width)?;
    positive(RequestField::Speed, request.speed)?;
    positive(RequestField::SampleStep, request.sample_step)?;
    positive(RequestField::SearchStep, request.search_step)?;
    // Phase 1 is the approach: with no distance to the wall it would have no time to
    // reach its stroke (an infinite stroke rate).
    positive(RequestField::StartDistance, request.start_distance)?;
    // The stroke must return to level in some time: zero would be an infinite rate.
    positive(RequestField::RecoveryDuration, request.recovery_duration)?;
    if let Timing::TotalTime(total) = request.timing {
        positive(RequestField::TotalTime, total)?;
    }
    for (name, limit) in [
        (RequestField::MaxStrokeRate, request.max_stroke_rate),
        (
            RequestField::MaxSprocketAcceleration,
            request.max_sprocket_acceleration,
        ),
    ] {
        if let Some(limit) = limit {
            positive(name, limit)?;
        }
    }
    Ok(())
}

/// The crossing's geometry and key states, before any timing: everything a speed profile
/// is chosen over.
struct Path {
    /// PCHIP abscissae: p_11's travel at each key moment, m (the recovery's length is
    /// what the reference speed covers in `recovery_duration`).
    knots: Vec<f64>,
    /// Phase lengths, m (the crossing phases; the recovery's last).
    distances: Vec<f64>,
    key_stroke_changes: Vec<Vec<f64>>,
    key_sprocket_speeds: Vec<f64>,
    /// One stroke change per cylinder over the path, m.
    strokes: Vec<Pchip>,
    /// ω / v over the path, rad/m.
    kappa: Pchip,
    key: Vec<crate::capability::PhaseClearance>,
    level: StaticAttitude,
}

impl Path {
    fn length(&self) -> f64 {
        self.knots.last().copied().unwrap_or(0.0)
    }
}

fn path(vehicle: &Vehicle, request: &PlanRequest) -> Result<Path, PlanError> {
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
    distances.push(request.speed * request.recovery_duration);
    let mut knots = vec![0.0; crossing + 2];
    for phase in 0..=crossing {
        knots[phase + 1] = knots[phase] + distances[phase];
    }
    let neutral = vec![0.0; cylinders];
    let mut key_stroke_changes = vec![neutral.clone()];
    key_stroke_changes.extend(
        key.iter()
            .map(|k| k.phase.stroke_changes(cylinders, k.whole_mm_stroke_change)),
    );
    key_stroke_changes.push(neutral);
    if request.knots == Knots::HitchHeld {
        hold_hitch_strokes(&key, &mut key_stroke_changes);
    }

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
            let values: Vec<f64> = key_stroke_changes.iter().map(|k| k[c]).collect();
            Pchip::new(&knots, &values, request.end_slopes)
        })
        .collect::<Result<_, _>>()?;
    let ratios: Vec<f64> = key_sprocket_speeds
        .iter()
        .map(|w| w / request.speed)
        .collect();
    let kappa = Pchip::new(&knots, &ratios, request.end_slopes)?;
    Ok(Path {
        knots,
        distances,
        key_stroke_changes,
        key_sprocket_speeds,
        strokes,
        kappa,
        key,
        level,
    })
}

/// [`Knots::HitchHeld`]: a joint phase's constraint (its lowest hitch above the wall top)
/// holds for the whole phase, which starts when the idler ahead of the joint leaves the
/// wall's far edge, the hitch just behind it. So the joint's stroke is already the joint
/// phase's at the end of the idler phase before it (`knots[k]` holds the strokes at the end
/// of phase k, 1-based; `knots[0]` the start): the larger of the two phases' strokes where
/// both drive the joint the same way, else the joint phase's. A hitch that clears at
/// neutral holds nothing.
fn hold_hitch_strokes(key: &[crate::capability::PhaseClearance], knots: &mut [Vec<f64>]) {
    for (index, clearance) in key.iter().enumerate().skip(1) {
        let Governing::Hitch { joint } = clearance.phase.governing else {
            continue;
        };
        let hitch = clearance.whole_mm_stroke_change;
        if hitch.abs() < 1e-12 {
            continue;
        }
        for cylinder in [2 * joint, 2 * joint + 1] {
            let held = &mut knots[index][cylinder];
            let same_way = *held * hitch > 0.0;
            if !same_way || hitch.abs() > held.abs() {
                *held = hitch;
            }
        }
    }
}

/// Every cylinder's stroke change at a path position, clamped to the common range
/// against round-off at the ends (PCHIP never leaves the range of its knots).
fn stroke_changes_at(path: &Path, x: f64, (low, high): (f64, f64)) -> Vec<f64> {
    path.strokes
        .iter()
        .map(|stroke| stroke.value(x).clamp(low, high))
        .collect()
}

/// Per unit, the sprocket torque (N·m, each sprocket) linearised about the reference
/// speed at a = 0: T ≈ t0 + t_v v + t_a a, with one slope t_a accelerating and another
/// braking (the inertia moment moves the load, and with it the traction, between units),
/// from four driving equilibria.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct TorqueModel {
    t0: f64,
    t_v: f64,
    t_accelerating: f64,
    t_braking: f64,
}

impl TorqueModel {
    fn lerp(a: &TorqueModel, b: &TorqueModel, f: f64) -> TorqueModel {
        let mix = |p: f64, q: f64| p + (q - p) * f;
        TorqueModel {
            t0: mix(a.t0, b.t0),
            t_v: mix(a.t_v, b.t_v),
            t_accelerating: mix(a.t_accelerating, b.t_accelerating),
            t_braking: mix(a.t_braking, b.t_braking),
        }
    }
}

/// The driving state with the cylinders at `changes`, its attitude started from `hint`
/// (the same strokes' attitude at another acceleration) where one is known.
fn drive_state(
    vehicle: &Vehicle,
    changes: &[f64],
    speed: f64,
    acceleration: f64,
    pressure: PressureModel,
    hint: Option<&Hint>,
) -> Result<DriveState, DriveError> {
    solve_drive_from(
        vehicle,
        DriveMode::Active {
            stroke_changes: changes.to_vec(),
        },
        DriveCondition {
            speed,
            acceleration,
            pressure,
        },
        hint,
    )
}

/// Every unit's sprocket torque (N·m) and the sprocket speed (rad/s), the attitude
/// started from `hint` ([`drive_state`]).
fn torques(
    vehicle: &Vehicle,
    changes: &[f64],
    speed: f64,
    acceleration: f64,
    pressure: PressureModel,
    hint: Option<&Hint>,
) -> Result<(Vec<f64>, f64), DriveError> {
    drive_state(vehicle, changes, speed, acceleration, pressure, hint).map(torques_of)
}

/// Every unit's sprocket torque (N·m) and the sprocket speed (rad/s) of a driving state.
fn torques_of(state: DriveState) -> (Vec<f64>, f64) {
    (
        state.tracks.iter().map(|t| t.sprocket_torque).collect(),
        state.sprocket_speed,
    )
}

/// The torque models at every profile node (one Vec of units per node).
fn torque_models(
    vehicle: &Vehicle,
    request: &PlanRequest,
    path: &Path,
    nodes: &[f64],
    range: (f64, f64),
) -> Result<Vec<Vec<TorqueModel>>, PlanError> {
    let length = path.length();
    let intervals =
        count_for_step(0.0, length, DRIVE_MODEL_STEP, MAX_SAMPLES).map_err(|error| {
            PlanError::BadRequest {
                field: RequestField::PathLength,
                value: length,
                reason: error.to_string(),
            }
        })?;
    let points: Vec<f64> = by_count(0.0, length, intervals).collect();
    let v = request.speed;
    let coarse: Vec<Vec<TorqueModel>> = points
        .par_iter()
        .map(|&x| {
            let changes = stroke_changes_at(path, x, range);
            // At twice the speed the state is the same but for the sprockets' speed-
            // dependent resistance: one solve for both.
            let steady = drive_state(vehicle, &changes, v, 0.0, request.pressure, None)?;
            let base: Vec<f64> = steady.tracks.iter().map(|t| t.sprocket_torque).collect();
            let fast = steady.sprocket_torques_at(vehicle, 2.0 * v);
            // The probes' attitudes lie a small acceleration from the steady one's.
            let hint = steady.hint();
            let probe = |a: f64| torques(vehicle, &changes, v, a, request.pressure, Some(&hint));
            let (push, _) = probe(PROBE_ACCELERATION)?;
            let (pull, _) = probe(-PROBE_ACCELERATION)?;
            Ok((0..base.len())
                .map(|u| {
                    let t_v = (fast[u] - base[u]) / v;
                    TorqueModel {
                        t0: base[u] - t_v * v,
                        t_v,
                        t_accelerating: (push[u] - base[u]) / PROBE_ACCELERATION,
                        t_braking: (base[u] - pull[u]) / PROBE_ACCELERATION,
                    }
                })
                .collect())
        })
        .collect::<Result<_, DriveError>>()?;
    Ok(nodes
        .iter()
        .map(|&x| {
            let at = (x / length * intervals as f64).clamp(0.0, intervals as f64);
            let i = (at.floor() as usize).min(intervals.saturating_sub(1));
            let f = at - i as f64;
            coarse[i]
                .iter()
                .zip(&coarse[(i + 1).min(intervals)])
                .map(|(a, b)| TorqueModel::lerp(a, b, f))
                .collect()
        })
        .collect())
}

/// What the speed profile is built from at each node: stroke slopes, ω / v and its slope,
/// the torque models.
struct NodeData {
    positions: Vec<f64>,
    stroke_slopes: Vec<Vec<f64>>,
    kappa: Vec<f64>,
    kappa_slope: Vec<f64>,
    torque: Option<Vec<Vec<TorqueModel>>>,
}

fn node_data(
    vehicle: &Vehicle,
    request: &PlanRequest,
    path: &Path,
    limits: &Limits,
    range: (f64, f64),
) -> Result<NodeData, PlanError> {
    let length = path.length();
    let intervals = count_for_step(0.0, length, PROFILE_STEP, MAX_SAMPLES).map_err(|error| {
        PlanError::BadRequest {
            field: RequestField::PathLength,
            value: length,
            reason: error.to_string(),
        }
    })?;
    let positions: Vec<f64> = by_count(0.0, length, intervals).collect();
    let torque = if limits.drive_limited() {
        Some(torque_models(vehicle, request, path, &positions, range)?)
    } else {
        None
    };
    Ok(NodeData {
        stroke_slopes: positions
            .iter()
            .map(|&x| path.strokes.iter().map(|s| s.derivative(x)).collect())
            .collect(),
        kappa: positions.iter().map(|&x| path.kappa.value(x)).collect(),
        kappa_slope: positions
            .iter()
            .map(|&x| path.kappa.derivative(x))
            .collect(),
        torque,
        positions,
    })
}

/// The fastest profile with every limit scaled by its `keep` fraction, cruising at most
/// at `cruise` (m/s) when given.
fn limited_profile(
    data: &NodeData,
    limits: &Limits,
    keep: Keep,
    cruise: Option<f64>,
) -> Result<SpeedProfile, PlanError> {
    // Without one the speed could jump between nodes: an acceleration the ground cannot give.
    if limits.sprocket_acceleration.is_none() && !limits.drive_limited() {
        return Err(PlanError::Unbounded {
            what: "acceleration",
            position: 0.0,
            hint: "a sprocket acceleration, torque or motor power limit (units[*].max_sprocket_accel_rad_s2, \
                   units[*].max_sprocket_torque_n_m, units[*].max_motor_power_w)",
        });
    }
    let cap = |j: usize| -> (f64, Limit) {
        let mut best = (MAX_SPEED, Limit::ModelSpeed);
        let mut lower = |speed: f64, limit: Limit| {
            if speed < best.0 {
                best = (speed, limit);
            }
        };
        for (c, &slope) in data.stroke_slopes[j].iter().enumerate() {
            if slope != 0.0
                && let Some(bound) = limits.stroke_speed(c, slope)
            {
                lower(keep.stroke * bound.value / slope.abs(), bound.limit);
            }
        }
        if let Some(bound) = limits.sprocket_speed {
            lower(
                keep.sprocket_speed * bound.value / data.kappa[j],
                bound.limit,
            );
        }
        if let Some(cruise) = cruise {
            lower(cruise, Limit::TimeTarget);
        }
        best
    };
    let bounds = |j: usize, v: f64| -> AccelerationBounds {
        let mut b = AccelerationBounds::free();
        let (k, slope) = (data.kappa[j], data.kappa_slope[j]);
        if let Some(bound) = limits.sprocket_acceleration {
            let alpha = keep.sprocket_acceleration * bound.value;
            b.narrow(
                (-alpha - v * v * slope) / k,
                (alpha - v * v * slope) / k,
                bound.limit,
            );
        }
        if let Some(models) = &data.torque {
            for (unit, model) in models[j].iter().enumerate() {
                let mut allowed: Option<(f64, Limit, f64)> = limits.sprocket_torques[unit]
                    .map(|b: Bound| (FIRST_KEEP * b.value, b.limit, keep.torque));
                if let Some(power) = limits.motor_powers[unit] {
                    let torque = FIRST_KEEP * power.value / (2.0 * v * k);
                    if allowed.is_none_or(|(t, ..)| torque < t) {
                        allowed = Some((torque, power.limit, keep.power));
                    }
                }
                let Some((torque, limit, allowance)) = allowed else {
                    continue;
                };
                let steady = model.t0 + model.t_v * v;
                if steady.abs() > torque {
                    b.narrow(f64::INFINITY, f64::NEG_INFINITY, limit);
                    continue;
                }
                // Torque grows with the acceleration (both slopes > 0 for a vehicle whose
                // tracks drive it); a slope ≤ 0 leaves that side unbounded.
                let high = if model.t_accelerating > 0.0 {
                    allowance * (torque - steady) / model.t_accelerating
                } else {
                    f64::INFINITY
                };
                let low = if model.t_braking > 0.0 {
                    allowance * (-torque - steady) / model.t_braking
                } else {
                    f64::NEG_INFINITY
                };
                b.narrow(low, high, limit);
            }
        }
        b
    };
    let profile = fastest(&data.positions, cap, bounds)
        .map_err(|Infeasible { position, limit }| PlanError::NoFeasibleSpeed { position, limit })?;
    if profile.binding_between(0.0, profile.length()) == Some(Limit::ModelSpeed)
        || profile.top_speed() >= MAX_SPEED * (1.0 - 1e-9)
    {
        let position = (0..data.positions.len())
            .find(|&j| cap(j).1 == Limit::ModelSpeed)
            .map_or(0.0, |j| data.positions[j]);
        return Err(PlanError::Unbounded {
            what: "speed",
            position,
            hint: "a sprocket speed, acceleration, torque or motor power limit (units[*].max_sprocket_speed_rad_s, …)",
        });
    }
    Ok(profile)
}

/// The cruise speed (m/s) at which the profile takes `total` (s), at least `shortest`
/// (the fastest profile's time, whose top speed is `top`).
fn cruise_for(
    data: &NodeData,
    limits: &Limits,
    keep: Keep,
    length: f64,
    total: f64,
    top: f64,
) -> Result<Option<f64>, PlanError> {
    // Cruising at c the crossing takes longer the lower c is: at the path's length over
    // the time asked for it takes at least that time, at the fastest profile's top speed
    // the shortest time.
    let slowest = length / total;
    if top <= slowest {
        return Ok(None);
    }
    let excess = |cruise: f64| -> Result<f64, PlanError> {
        Ok(limited_profile(data, limits, keep, Some(cruise))?.total_time() - total)
    };
    let at_slowest = excess(slowest)?;
    let found = bisect_sign_change(
        slowest,
        top,
        at_slowest,
        Stop::RelativeWidth(1e-12),
        true,
        excess,
    )
    .map_err(|stopped| stopped.error)?;
    // The slower end: never quicker than asked for.
    Ok(Some(found.a.min(found.b)))
}

/// Plans the crossing of a vertical wall.
///
/// ```
/// use atv_planning::{CheckKind, PlanRequest, Status, plan_wall_crossing};
/// use atv_vehicle::Vehicle;
///
/// // The paper's 400 mm wall at the reference speed (0.5 m/s): five phases.
/// let plan = plan_wall_crossing(&Vehicle::paper(), &PlanRequest::paper(0.400))?;
/// assert_eq!(plan.phases.len(), 5);
/// assert!((plan.total_duration() - 10.076).abs() < 1e-3);
/// let moment = plan.check(CheckKind::PitchMoment).expect("every plan checks it");
/// assert_eq!(moment.status, Status::Pass);
/// # Ok::<(), atv_planning::PlanError>(())
/// ```
pub fn plan_wall_crossing(vehicle: &Vehicle, request: &PlanRequest) -> Result<Plan, PlanError> {
    validate(request)?;
    let path = path(vehicle, request)?;
    let limits = Limits::of(
        vehicle,
        request.max_stroke_rate,
        request.max_sprocket_acceleration,
    );
    let range = common_stroke_change_range(vehicle.joints());
    let crossing = path.key.len();
    // The reference plan's key times, phase by phase.
    let mut reference_times = vec![0.0; crossing + 2];
    for phase in 0..crossing {
        reference_times[phase + 1] = reference_times[phase] + path.distances[phase] / request.speed;
    }
    reference_times[crossing + 1] = reference_times[crossing] + request.recovery_duration;
    let reference_duration = reference_times[crossing + 1];

    let data = match request.timing {
        Timing::Reference => None,
        _ => Some(node_data(vehicle, request, &path, &limits, range)?),
    };
    let assemble_with = |profile: SpeedProfile| {
        let key_times = match request.timing {
            Timing::Reference => reference_times.clone(),
            _ => path.knots.iter().map(|&x| profile.time_at(x)).collect(),
        };
        assemble(
            vehicle,
            request,
            &path,
            &limits,
            profile,
            key_times,
            reference_duration,
            range,
        )
    };
    let Some(data) = data else {
        return assemble_with(SpeedProfile::constant(path.length(), request.speed));
    };
    // The fastest plan, tightened until its speed-dependent checks pass.
    let quickest = |keep: Keep| limited_profile(&data, &limits, keep, None);
    let (fastest, keep) = attempts(Keep::first(), &quickest, &assemble_with)?;
    let Timing::TotalTime(total) = request.timing else {
        return Ok(fastest);
    };
    let shortest = fastest.total_duration();
    if total < shortest * (1.0 - PASS_TOLERANCE) {
        return Err(PlanError::TooShort {
            asked: total,
            shortest,
            limit: fastest.profile.binding_between(0.0, path.length()),
        });
    }
    let timed = |keep: Keep| {
        let top = limited_profile(&data, &limits, keep, None)?.top_speed();
        let cruise = cruise_for(&data, &limits, keep, path.length(), total, top)?;
        limited_profile(&data, &limits, keep, cruise)
    };
    Ok(attempts(keep, &timed, &assemble_with)?.0)
}

/// Builds the plan for the profile `profile(keep)`, and again with tightened limits
/// while a speed-dependent check fails ([`MAX_ATTEMPTS`] in all; the last is returned as
/// it is, its failing check shown).
fn attempts(
    mut keep: Keep,
    profile: &dyn Fn(Keep) -> Result<SpeedProfile, PlanError>,
    assemble_with: &dyn Fn(SpeedProfile) -> Result<Plan, PlanError>,
) -> Result<(Plan, Keep), PlanError> {
    let mut attempt = 1;
    loop {
        let plan = assemble_with(profile(keep)?)?;
        let used = keep;
        if attempt == MAX_ATTEMPTS || !keep.tighten(&plan.checks) {
            return Ok((plan, used));
        }
        attempt += 1;
    }
}

/// The plan for one speed profile: samples, checks, phases.
#[allow(clippy::too_many_arguments)]
fn assemble(
    vehicle: &Vehicle,
    request: &PlanRequest,
    path: &Path,
    limits: &Limits,
    profile: SpeedProfile,
    key_times: Vec<f64>,
    reference_duration: f64,
    range: (f64, f64),
) -> Result<Plan, PlanError> {
    let crossing = path.key.len();
    let total = key_times[crossing + 1];
    let mut times: Vec<f64> = by_step_with_slack(0.0, total, request.sample_step, 0.0, MAX_SAMPLES)
        .map_err(|error| PlanError::BadRequest {
            field: RequestField::SampleStep,
            value: request.sample_step,
            reason: error.to_string(),
        })?
        .collect();
    if total - times[times.len() - 1] > 1e-9 {
        times.push(total);
    }
    let motions: Vec<_> = times.iter().map(|&t| profile.at_time(t)).collect();
    let points: Vec<Vec<f64>> = motions
        .iter()
        .map(|m| stroke_changes_at(path, m.position, range))
        .collect();
    let attitudes = sweep_strokes(vehicle, &points);
    // Each sample's drive starts from its attitude at rest (the same strokes, no
    // acceleration), not from the static solver's cold start.
    let drives: Vec<(Vec<f64>, f64)> = motions
        .par_iter()
        .zip(&points)
        .zip(&times)
        .zip(&attitudes)
        .map(|(((m, changes), &time), at_rest)| {
            let speed = m.speed.max(crate::timing::MIN_SPEED);
            match at_rest {
                // At zero acceleration the drive stands in the attitude at rest.
                Ok(at_rest) => {
                    let condition = DriveCondition {
                        speed,
                        acceleration: m.acceleration,
                        pressure: request.pressure,
                    };
                    solve_drive_at_rest(vehicle, changes, at_rest, condition).map(torques_of)
                }
                Err(_) => torques(
                    vehicle,
                    changes,
                    speed,
                    m.acceleration,
                    request.pressure,
                    None,
                ),
            }
            .map_err(|error| PlanError::SampleDrive { time, error })
        })
        .collect::<Result<_, _>>()?;
    let mut trajectory = Vec::with_capacity(times.len());
    for ((((&time, changes), attitude), motion), (torques, omega)) in times
        .iter()
        .zip(points)
        .zip(attitudes)
        .zip(&motions)
        .zip(drives)
    {
        let a = attitude.map_err(|source| PlanError::Sample { time, source })?;
        let capacity_ratio = a
            .joints
            .iter()
            .map(|joint| {
                let (front, rear) = joint.capacity_ratios();
                front.max(rear)
            })
            .fold(0.0, f64::max);
        let x = motion.position;
        let (v, acc) = (motion.speed, motion.acceleration);
        let kappa = path.kappa.value(x);
        trajectory.push(Sample {
            time,
            position: x,
            speed: v,
            acceleration: acc,
            stroke_changes: changes,
            stroke_rates: path.strokes.iter().map(|s| s.derivative(x) * v).collect(),
            sprocket_speed: v * kappa,
            sprocket_acceleration: acc * kappa + v * v * path.kappa.derivative(x),
            unit_pitches: a.units.iter().map(|u| u.pitch).collect(),
            pitch_moments: a
                .joints
                .iter()
                .map(|j| (j.loads.pitch_moment_front, j.loads.pitch_moment_rear))
                .collect(),
            capacity_ratio,
            motor_powers: torques.iter().map(|t| 2.0 * t * omega).collect(),
            sprocket_torques: torques,
        });
    }
    let checks = checks(&trajectory, path, limits, range);

    let mut phases = Vec::with_capacity(crossing + 1);
    let timed = request.timing != Timing::Reference;
    for index in 0..=crossing {
        let (name, governing, change, attitude) = match path.key.get(index) {
            Some(k) => (
                k.phase.description(),
                Some(k.phase),
                k.whole_mm_stroke_change,
                k.attitude.clone(),
            ),
            None => (
                "recovery to level".to_string(),
                None,
                0.0,
                path.level.clone(),
            ),
        };
        phases.push(PlanPhase {
            number: index + 1,
            name,
            governing,
            governing_height: governing.map(|p| p.height(&attitude)),
            stroke_change: change,
            stroke_changes: path.key_stroke_changes[index + 1].clone(),
            attitude,
            start: key_times[index],
            end: key_times[index + 1],
            distance: path.distances[index],
            limiting: if timed {
                profile.binding_between(path.knots[index], path.knots[index + 1])
            } else {
                None
            },
        });
    }
    // At the key moments' speeds (the reference speed's ω scaled: ω / v is speed-free).
    let key_sprocket_speeds = key_times
        .iter()
        .zip(&path.key_sprocket_speeds)
        .map(|(&t, &omega)| {
            if timed {
                omega * profile.at_time(t).speed / request.speed
            } else {
                omega
            }
        })
        .collect();
    Ok(Plan {
        request: *request,
        phases,
        key_times,
        key_stroke_changes: path.key_stroke_changes.clone(),
        key_sprocket_speeds,
        trajectory,
        checks,
        limits: limits.clone(),
        profile,
        reference_duration,
    })
}

/// The worst element of a check over every sample: each sample gives (value, its bound)
/// per element (cylinder, unit); the worst is the one furthest towards (or past) its
/// bound, or without any bound the largest value.
fn worst_of<'a>(
    samples: &'a [Sample],
    elements: impl Fn(&'a Sample) -> Vec<(f64, Option<Bound>)>,
) -> (f64, Option<Bound>, Status, f64) {
    let mut unbounded = false;
    let mut bounded: Option<(f64, f64, Bound, f64)> = None; // (ratio, value, bound, time)
    let mut peak = (0.0, 0.0);
    for sample in samples {
        for (value, bound) in elements(sample) {
            let value = value.abs();
            if value > peak.0 {
                peak = (value, sample.time);
            }
            match bound {
                None => unbounded = true,
                Some(bound) => {
                    let ratio = value / bound.value;
                    if bounded.is_none_or(|(r, ..)| ratio > r) {
                        bounded = Some((ratio, value, bound, sample.time));
                    }
                }
            }
        }
    }
    match bounded {
        Some((ratio, value, bound, time)) => {
            let status = if ratio > 1.0 + PASS_TOLERANCE {
                Status::Fail
            } else if unbounded {
                Status::Unchecked
            } else {
                Status::Pass
            };
            (value, Some(bound), status, time)
        }
        None => (peak.0, None, Status::Unchecked, peak.1),
    }
}

fn check_of(
    kind: CheckKind,
    (value, bound, status, worst_time): (f64, Option<Bound>, Status, f64),
) -> Check {
    Check {
        kind,
        name: kind.name(),
        description: kind.description(),
        value,
        limit: bound.map(|b| b.value),
        limiting: bound.map(|b| b.limit),
        status,
        passed: status == Status::Pass,
        worst_time,
    }
}

fn checks(samples: &[Sample], path: &Path, limits: &Limits, (low, high): (f64, f64)) -> Vec<Check> {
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
            path.strokes.iter().map(move |stroke| {
                let v = stroke.value(s.position);
                (excursion_of(v), s.time, v)
            })
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or((0.0, 0.0, 0.0));
    let (ratio, ratio_time) = worst(&|s| s.capacity_ratio);
    let geometric = |passed: bool| if passed { Status::Pass } else { Status::Fail };
    let range_status = geometric(excursion <= 1.0 + 1e-12);
    let moment_status = geometric(ratio <= 1.0);
    let per_unit = |values: &[f64], bounds: &[Option<Bound>]| -> Vec<(f64, Option<Bound>)> {
        values.iter().zip(bounds).map(|(&v, &b)| (v, b)).collect()
    };
    vec![
        Check {
            kind: CheckKind::StrokeRange,
            name: CheckKind::StrokeRange.name(),
            description: CheckKind::StrokeRange.description(),
            value: raw,
            limit: Some(if raw < 0.0 { low } else { high }),
            limiting: None,
            status: range_status,
            passed: range_status == Status::Pass,
            worst_time: excursion_time,
        },
        check_of(
            CheckKind::StrokeRate,
            worst_of(samples, |s| {
                s.stroke_rates
                    .iter()
                    .enumerate()
                    .map(|(c, &rate)| (rate, limits.stroke_speed(c, rate)))
                    .collect()
            }),
        ),
        Check {
            kind: CheckKind::PitchMoment,
            name: CheckKind::PitchMoment.name(),
            description: CheckKind::PitchMoment.description(),
            value: ratio,
            limit: Some(1.0),
            limiting: None,
            status: moment_status,
            passed: moment_status == Status::Pass,
            worst_time: ratio_time,
        },
        check_of(
            CheckKind::SprocketAcceleration,
            worst_of(samples, |s| {
                vec![(s.sprocket_acceleration, limits.sprocket_acceleration)]
            }),
        ),
        check_of(
            CheckKind::SprocketSpeed,
            worst_of(samples, |s| vec![(s.sprocket_speed, limits.sprocket_speed)]),
        ),
        check_of(
            CheckKind::SprocketTorque,
            worst_of(samples, |s| {
                per_unit(&s.sprocket_torques, &limits.sprocket_torques)
            }),
        ),
        check_of(
            CheckKind::MotorPower,
            worst_of(samples, |s| per_unit(&s.motor_powers, &limits.motor_powers)),
        ),
    ]
}
