//! `atv plan --format json` (and the rows of its CSV): a wall-crossing plan's phases, key
//! states, checks and sampled trajectory.

use atv_planning::pchip::EndSlopes;
use atv_planning::plan::{Check, Plan, PlanPhase, Sample, TIMED_RULE, TIMING_RULE, Timing};
use atv_vehicle::Vehicle;
use serde::Serialize;

use crate::capability::TwoUnitPitches;
use crate::chain::{JointRecord, UnitRecord};
use crate::{MM, echo_mm};

/// One phase of a plan, with its end attitude.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PhaseRecord {
    /// 1-based.
    pub phase: usize,
    /// What happens in it.
    pub name: String,
    /// The point that must clear the wall top (None for the recovery).
    pub governing_point: Option<String>,
    /// The driving joint, 1-based (None for the recovery).
    pub joint: Option<usize>,
    /// The key state's stroke change of the driving joint (both cylinders), mm: the
    /// smallest whole millimetre that clears the phase's point (the paper's Table 7).
    pub stroke_change_mm: f64,
    /// A two-unit vehicle's pitches in the key state.
    #[serde(flatten)]
    pub two_unit: Option<TwoUnitPitches>,
    /// Every cylinder's stroke change the plan passes through at the phase's end, chain
    /// order, mm: the key state's, or the next phase's where that is a joint phase (held
    /// from here: its hitch is over the wall's far edge as soon as this idler has left it).
    pub stroke_changes_mm: Vec<f64>,
    /// The governing point's height, mm.
    pub governing_height_mm: Option<f64>,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// end − start, s.
    pub duration_s: f64,
    /// Path of the first unit's first pivot in the phase, mm.
    pub distance_mm: f64,
    /// distance / duration, m/s.
    pub mean_speed_m_s: f64,
    /// The limit holding the speed longest in the phase (timed plans only).
    pub limiting: Option<String>,
    /// Every unit at the phase's end, front to back.
    pub units: Vec<UnitRecord>,
    /// Every joint at the phase's end, front to back.
    pub joints: Vec<JointRecord>,
}

/// A two-unit vehicle's one joint's stroke and rate in a trajectory row.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TwoUnitStroke {
    /// Stroke change of the front cylinder, mm.
    pub stroke_change_mm: f64,
    /// Its rate, mm/s.
    pub stroke_rate_mm_s: f64,
}

/// A two-unit vehicle's pitches and one joint's moments in a trajectory row.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TwoUnitSample {
    /// Front unit's pitch, degrees.
    pub eta1_deg: f64,
    /// Rear unit's pitch, degrees.
    pub eta2_deg: f64,
    /// M_A1, N·m.
    pub pitch_moment_front_n_m: f64,
    /// M_A2, N·m.
    pub pitch_moment_rear_n_m: f64,
}

/// One trajectory sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct SampleRecord {
    /// Time, s (to a nanosecond).
    pub t_s: f64,
    /// A two-unit vehicle's stroke and rate.
    #[serde(flatten)]
    pub two_unit_stroke: Option<TwoUnitStroke>,
    /// The first unit's sprocket speed, rad/s.
    pub sprocket_speed_rad_s: f64,
    /// Its acceleration, rad/s².
    pub sprocket_accel_rad_s2: f64,
    /// A two-unit vehicle's pitches and moments.
    #[serde(flatten)]
    pub two_unit: Option<TwoUnitSample>,
    /// The largest |moment| / capacity over the cylinders.
    pub capacity_ratio: f64,
    /// Every cylinder, chain order, mm.
    pub stroke_changes_mm: Vec<f64>,
    /// Every unit, front to back, degrees.
    pub unit_pitches_deg: Vec<f64>,
    /// Path travelled by the first unit's first pivot, mm.
    pub position_mm: f64,
    /// Its speed, m/s.
    pub speed_m_s: f64,
    /// Its acceleration, m/s².
    pub acceleration_m_s2: f64,
    /// Every unit, each sprocket, N·m.
    pub sprocket_torques_n_m: Vec<f64>,
    /// Every unit, both sprockets, W.
    pub motor_powers_w: Vec<f64>,
}

/// One check of a plan, value and limit in the unit `unit` names.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CheckRecord {
    /// The check's name (`stroke_range`, `pitch_moment`, …).
    pub name: &'static str,
    /// What it checks.
    pub description: &'static str,
    /// The unit of `value` and `limit`: lengths in mm, speeds of length in mm/s, every
    /// other as the library gives it.
    pub unit: &'static str,
    /// The worst value over the samples.
    pub value: f64,
    /// The limit it is held to.
    pub limit: Option<f64>,
    /// Whether it passed.
    pub passed: bool,
    /// Time of the worst sample, s.
    pub worst_time_s: f64,
    /// `pass`, `fail` or `unchecked`.
    pub status: &'static str,
    /// The limit's field path, where the vehicle gives one.
    pub limiting: Option<String>,
}

impl CheckRecord {
    /// A check's value and limit in output units.
    pub fn new(check: &Check) -> Self {
        // Lengths go out in millimetres; every other unit as the library gives it.
        let (unit, scale) = match check.kind.si_unit() {
            "m" => ("mm", MM),
            "m/s" => ("mm/s", MM),
            unit => (unit, 1.0),
        };
        CheckRecord {
            name: check.name,
            description: check.description,
            unit,
            value: check.value * scale,
            limit: check.limit.map(|l| l * scale),
            passed: check.passed,
            worst_time_s: check.worst_time,
            status: check.status.name(),
            limiting: check.limiting.map(|l| l.describe()),
        }
    }
}

/// `atv plan --format json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PlanRecord {
    /// Wall height, mm, as asked.
    pub wall_height_mm: f64,
    /// Wall width, mm, as asked.
    pub wall_width_mm: f64,
    /// Start gap, mm, as asked.
    pub start_distance_mm: f64,
    /// Reference speed, m/s.
    pub speed_m_s: f64,
    /// `pchip` or `zero`.
    pub end_slopes: &'static str,
    /// How phase durations follow from the path.
    pub timing_rule: String,
    /// Every phase.
    pub phases: Vec<PhaseRecord>,
    /// Total duration, s.
    pub total_duration_s: f64,
    /// The key moments, s.
    pub key_times_s: Vec<f64>,
    /// A two-unit vehicle's joint's common stroke change at each key moment, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub key_stroke_changes_mm: Option<Vec<f64>>,
    /// Every cylinder at each key moment, chain order, mm.
    pub key_cylinder_stroke_changes_mm: Vec<Vec<f64>>,
    /// Sprocket speed at each key moment, rad/s.
    pub key_sprocket_speeds_rad_s: Vec<f64>,
    /// Every check passes.
    pub feasible: bool,
    /// Every check.
    pub checks: Vec<CheckRecord>,
    /// The sampled trajectory.
    pub trajectory: Vec<SampleRecord>,
    /// `reference`, `total_time` or `fastest`.
    pub timing: &'static str,
    /// `fail` if any check fails, else `unchecked` if any is, else `pass`.
    pub status: &'static str,
    /// The same crossing at the reference speed, s.
    pub reference_duration_s: f64,
    /// reference_duration_s − total_duration_s.
    pub time_saved_s: f64,
}

/// A stroke change in mm, rounded to 1e-6 mm: key strokes are whole millimetres, so this
/// only strips the round-off of the m → mm conversion.
fn key_mm(change: f64) -> f64 {
    (change * MM * 1e6).round() / 1e6
}

/// The name of an end-slope rule in output.
pub fn end_slopes_name(end_slopes: EndSlopes) -> &'static str {
    end_slopes.name()
}

impl PhaseRecord {
    /// Phase `p` of a plan for `vehicle`.
    pub fn new(vehicle: &Vehicle, p: &PlanPhase) -> Self {
        let a = &p.attitude;
        PhaseRecord {
            phase: p.number,
            name: p.name.clone(),
            governing_point: p.governing.map(|g| g.governing_point()),
            joint: p.governing.map(|g| g.joint + 1),
            stroke_change_mm: key_mm(p.stroke_change),
            two_unit: (vehicle.unit_count() == 2).then(|| TwoUnitPitches {
                eta1_deg: a.units[0].pitch.to_degrees(),
                eta2_deg: a.units[1].pitch.to_degrees(),
            }),
            stroke_changes_mm: p.stroke_changes.iter().map(|&c| key_mm(c)).collect(),
            governing_height_mm: p.governing_height.map(|h| h * MM),
            start_s: p.start,
            end_s: p.end,
            duration_s: p.end - p.start,
            distance_mm: p.distance * MM,
            mean_speed_m_s: p.distance / (p.end - p.start),
            limiting: p.limiting.map(|l| l.describe()),
            units: UnitRecord::all(vehicle, &a.units),
            joints: JointRecord::all(&a.joints),
        }
    }
}

impl SampleRecord {
    /// One sample of a plan for `vehicle`.
    pub fn new(vehicle: &Vehicle, s: &Sample) -> Self {
        let two_units = vehicle.unit_count() == 2;
        SampleRecord {
            t_s: (s.time * 1e9).round() / 1e9,
            two_unit_stroke: two_units.then(|| TwoUnitStroke {
                stroke_change_mm: s.stroke_changes[0] * MM,
                stroke_rate_mm_s: s.stroke_rates[0] * MM,
            }),
            sprocket_speed_rad_s: s.sprocket_speed,
            sprocket_accel_rad_s2: s.sprocket_acceleration,
            two_unit: two_units.then(|| TwoUnitSample {
                eta1_deg: s.unit_pitches[0].to_degrees(),
                eta2_deg: s.unit_pitches[1].to_degrees(),
                pitch_moment_front_n_m: s.pitch_moments[0].0,
                pitch_moment_rear_n_m: s.pitch_moments[0].1,
            }),
            capacity_ratio: s.capacity_ratio,
            stroke_changes_mm: s.stroke_changes.iter().map(|c| c * MM).collect(),
            unit_pitches_deg: s.unit_pitches.iter().map(|p| p.to_degrees()).collect(),
            position_mm: s.position * MM,
            speed_m_s: s.speed,
            acceleration_m_s2: s.acceleration,
            sprocket_torques_n_m: s.sprocket_torques.clone(),
            motor_powers_w: s.motor_powers.clone(),
        }
    }
}

impl PlanRecord {
    /// The record of a plan for `vehicle`.
    pub fn new(vehicle: &Vehicle, plan: &Plan) -> Self {
        let request = &plan.request;
        let key_cylinder_stroke_changes_mm: Vec<Vec<f64>> = plan
            .key_stroke_changes
            .iter()
            .map(|key| key.iter().map(|&c| key_mm(c)).collect())
            .collect();
        PlanRecord {
            wall_height_mm: echo_mm(request.wall_height),
            wall_width_mm: echo_mm(request.wall_width),
            start_distance_mm: echo_mm(request.start_distance),
            speed_m_s: request.speed,
            end_slopes: end_slopes_name(request.end_slopes),
            timing_rule: match request.timing {
                Timing::Reference => TIMING_RULE.to_string(),
                _ => format!("{TIMING_RULE}. Timed: {TIMED_RULE}"),
            },
            phases: plan
                .phases
                .iter()
                .map(|p| PhaseRecord::new(vehicle, p))
                .collect(),
            total_duration_s: plan.total_duration(),
            key_times_s: plan.key_times.to_vec(),
            key_stroke_changes_mm: (vehicle.unit_count() == 2).then(|| {
                key_cylinder_stroke_changes_mm
                    .iter()
                    .map(|key| key[0])
                    .collect()
            }),
            key_cylinder_stroke_changes_mm,
            key_sprocket_speeds_rad_s: plan.key_sprocket_speeds.to_vec(),
            feasible: plan.feasible(),
            checks: plan.checks.iter().map(CheckRecord::new).collect(),
            trajectory: plan
                .trajectory
                .iter()
                .map(|s| SampleRecord::new(vehicle, s))
                .collect(),
            timing: request.timing.name(),
            status: plan.status().name(),
            reference_duration_s: plan.reference_duration,
            time_saved_s: plan.time_saved(),
        }
    }
}
