//! `atv plan`: a feasible cylinder and sprocket plan for climbing a vertical wall
//! (Section 5.3, Figures 29-30).

use atv_contact::PressureModel;
use atv_planning::capability::CapabilityError;
use atv_planning::pchip::EndSlopes;
use atv_planning::plan::{Check, Plan, PlanError, PlanRequest, TIMING_RULE, plan_wall_crossing};
use clap::{Args, ValueEnum};
use serde::Serialize;

use crate::commands::drive::PressureChoice;
use crate::failure::{Failure, bad_input, internal};
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::VehicleSource;

const MM: f64 = 1e3;

/// End slopes of the PCHIP trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum EndSlopeChoice {
    /// Plain PCHIP: the cylinder starts and ends moving.
    #[default]
    Pchip,
    /// Zero end slopes: the cylinder starts and stops at rest.
    Zero,
}

/// `atv plan --wall-height-mm 400`.
#[derive(Debug, Args)]
#[command(after_help = "\
Five phases: 1 front sprocket onto the wall, 2 front idler over the edge, 3 joint over the
edge, 4 rear idler over the edge, 5 recovery to level. Each of phases 1-4 holds the
smallest whole-millimetre stroke change that lifts its governing point above the wall top;
phase durations follow from the timing rule printed with the plan (the front unit's first
pivot moves at the reference speed; sprocket and idler envelopes of radius r + h_t meet the
wall where they cross the wall-top height). Sprocket speeds at the six key moments come
from the traction balance at each key attitude; stroke and sprocket speed are PCHIP
trajectories through the key points, sampled every --sample-s and checked: stroke range,
stroke rate (against --max-stroke-rate-mm-s if given), pitch moment against the
mechanism's capacity, sprocket acceleration (against --max-sprocket-accel-rad-s2).

A wall the vehicle cannot climb is refused (exit 2) naming the phase that limits and the
best height it reaches. A plan that fails a check is still printed, with the check marked
failed (exit 0).")]
pub struct PlanArgs {
    /// Wall height, mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    wall_height_mm: f64,

    /// Wall width along the travel, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 100.0,
        allow_negative_numbers = true
    )]
    wall_width_mm: f64,

    /// Gap from the front sprocket envelope to the wall face at the start, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    start_distance_mm: f64,

    /// Reference speed of the front unit, m/s.
    #[arg(
        long,
        value_name = "M_S",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    speed_m_s: f64,

    /// Duration of phase 5, the recovery to level, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    recovery_s: f64,

    /// Trajectory sample spacing, s.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.01,
        allow_negative_numbers = true
    )]
    sample_s: f64,

    /// End slopes of the PCHIP trajectories.
    #[arg(long, value_enum, default_value_t)]
    end_slopes: EndSlopeChoice,

    /// Largest allowed |stroke rate|, mm/s.
    #[arg(long, value_name = "MM_S", allow_negative_numbers = true)]
    max_stroke_rate_mm_s: Option<f64>,

    /// Largest allowed |sprocket acceleration|, rad/s².
    #[arg(long, value_name = "RAD_S2", allow_negative_numbers = true)]
    max_sprocket_accel_rad_s2: Option<f64>,

    /// Pressure law for the traction balance.
    #[arg(long, value_enum, default_value_t)]
    pressure: PressureChoice,

    /// Output format (csv prints the trajectory).
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,
}

#[derive(Serialize)]
struct PhaseReport {
    phase: usize,
    name: &'static str,
    governing_point: Option<&'static str>,
    stroke_change_mm: f64,
    eta1_deg: f64,
    eta2_deg: f64,
    governing_height_mm: Option<f64>,
    start_s: f64,
    end_s: f64,
    duration_s: f64,
    distance_mm: f64,
}

#[derive(Serialize)]
struct SampleReport {
    t_s: f64,
    stroke_change_mm: f64,
    stroke_rate_mm_s: f64,
    sprocket_speed_rad_s: f64,
    sprocket_accel_rad_s2: f64,
    eta1_deg: f64,
    eta2_deg: f64,
    pitch_moment_front_n_m: f64,
    pitch_moment_rear_n_m: f64,
    capacity_ratio: f64,
}

#[derive(Serialize)]
struct CheckReport {
    name: &'static str,
    description: &'static str,
    unit: &'static str,
    value: f64,
    limit: Option<f64>,
    passed: bool,
    worst_time_s: f64,
}

#[derive(Serialize)]
struct PlanReport {
    wall_height_mm: f64,
    wall_width_mm: f64,
    start_distance_mm: f64,
    speed_m_s: f64,
    end_slopes: &'static str,
    timing_rule: &'static str,
    phases: Vec<PhaseReport>,
    total_duration_s: f64,
    key_times_s: Vec<f64>,
    key_stroke_changes_mm: Vec<f64>,
    key_sprocket_speeds_rad_s: Vec<f64>,
    feasible: bool,
    checks: Vec<CheckReport>,
    trajectory: Vec<SampleReport>,
}

/// A check's value and limit in output units.
fn check_report(check: &Check) -> CheckReport {
    let (unit, scale) = match check.name {
        "stroke_range" => ("mm", MM),
        "stroke_rate" => ("mm/s", MM),
        "sprocket_acceleration" => ("rad/s²", 1.0),
        _ => ("ratio", 1.0),
    };
    CheckReport {
        name: check.name,
        description: check.description,
        unit,
        value: check.value * scale,
        limit: check.limit.map(|l| l * scale),
        passed: check.passed,
        worst_time_s: check.worst_time,
    }
}

fn report(plan: &Plan, args: &PlanArgs) -> PlanReport {
    PlanReport {
        wall_height_mm: args.wall_height_mm,
        wall_width_mm: args.wall_width_mm,
        start_distance_mm: args.start_distance_mm,
        speed_m_s: args.speed_m_s,
        end_slopes: match args.end_slopes {
            EndSlopeChoice::Pchip => "pchip",
            EndSlopeChoice::Zero => "zero",
        },
        timing_rule: TIMING_RULE,
        phases: plan
            .phases
            .iter()
            .map(|p| PhaseReport {
                phase: p.number,
                name: p.name,
                governing_point: p.governing.map(|g| g.governing_point()),
                stroke_change_mm: (p.stroke_change * MM * 1e6).round() / 1e6,
                eta1_deg: p.attitude.front_pitch().to_degrees(),
                eta2_deg: p.attitude.rear_pitch().to_degrees(),
                governing_height_mm: p.governing_height.map(|h| h * MM),
                start_s: p.start,
                end_s: p.end,
                duration_s: p.end - p.start,
                distance_mm: p.distance * MM,
            })
            .collect(),
        total_duration_s: plan.total_duration(),
        key_times_s: plan.key_times.to_vec(),
        key_stroke_changes_mm: plan
            .key_stroke_changes
            .iter()
            .map(|s| (s * MM * 1e6).round() / 1e6)
            .collect(),
        key_sprocket_speeds_rad_s: plan.key_sprocket_speeds.to_vec(),
        feasible: plan.feasible(),
        checks: plan.checks.iter().map(check_report).collect(),
        trajectory: plan
            .trajectory
            .iter()
            .map(|s| SampleReport {
                t_s: (s.time * 1e9).round() / 1e9,
                stroke_change_mm: s.stroke_change * MM,
                stroke_rate_mm_s: s.stroke_rate * MM,
                sprocket_speed_rad_s: s.sprocket_speed,
                sprocket_accel_rad_s2: s.sprocket_acceleration,
                eta1_deg: s.front_pitch.to_degrees(),
                eta2_deg: s.rear_pitch.to_degrees(),
                pitch_moment_front_n_m: s.pitch_moment_front,
                pitch_moment_rear_n_m: s.pitch_moment_rear,
                capacity_ratio: s.capacity_ratio,
            })
            .collect(),
    }
}

const CSV_HEADER: [&str; 10] = [
    "t_s",
    "stroke_change_mm",
    "stroke_rate_mm_s",
    "sprocket_speed_rad_s",
    "sprocket_accel_rad_s2",
    "eta1_deg",
    "eta2_deg",
    "pitch_moment_front_n_m",
    "pitch_moment_rear_n_m",
    "capacity_ratio",
];

fn csv_rows(report: &PlanReport) -> String {
    csv(
        &CSV_HEADER,
        report.trajectory.iter().map(|s| {
            vec![
                fixed(s.t_s, 4),
                fixed(s.stroke_change_mm, 6),
                fixed(s.stroke_rate_mm_s, 6),
                fixed(s.sprocket_speed_rad_s, 6),
                fixed(s.sprocket_accel_rad_s2, 6),
                fixed(s.eta1_deg, 6),
                fixed(s.eta2_deg, 6),
                fixed(s.pitch_moment_front_n_m, 4),
                fixed(s.pitch_moment_rear_n_m, 4),
                fixed(s.capacity_ratio, 6),
            ]
        }),
    )
}

fn table(report: &PlanReport) -> String {
    let mut out = format!(
        "Plan for a {:.1} mm wall, {:.1} mm wide, starting {:.1} mm away at {:.3} m/s: {:.3} s in all, {}\n\n",
        report.wall_height_mm,
        report.wall_width_mm,
        report.start_distance_mm,
        report.speed_m_s,
        report.total_duration_s,
        if report.feasible {
            "every check passes"
        } else {
            "SOME CHECKS FAIL"
        }
    );
    let mut phases = Table::new([
        "phase",
        "what",
        "stroke mm",
        "eta1 deg",
        "eta2 deg",
        "height mm",
        "start s",
        "end s",
        "duration s",
    ]);
    for p in &report.phases {
        phases.row([
            p.phase.to_string(),
            p.name.to_string(),
            format!("{:+.0}", p.stroke_change_mm),
            fixed(p.eta1_deg, 3),
            fixed(p.eta2_deg, 3),
            p.governing_height_mm
                .map_or_else(|| "—".to_string(), |h| fixed(h, 2)),
            fixed(p.start_s, 3),
            fixed(p.end_s, 3),
            fixed(p.duration_s, 3),
        ]);
    }
    out.push_str(&phases.render());
    out.push_str(&format!(
        "\nsprocket speed at t0..t5: {} rad/s\n\n",
        report
            .key_sprocket_speeds_rad_s
            .iter()
            .map(|w| format!("{w:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let mut checks = Table::new(["check", "value", "limit", "result", "worst at s"]);
    for c in &report.checks {
        checks.row([
            c.description.to_string(),
            format!("{:.3} {}", c.value, c.unit),
            c.limit
                .map_or_else(|| "—".to_string(), |l| format!("{l:.3} {}", c.unit)),
            if c.passed { "pass" } else { "FAIL" }.to_string(),
            fixed(c.worst_time_s, 2),
        ]);
    }
    out.push_str(&checks.render());
    out.push_str(&format!("\ntiming: {}\n", report.timing_rule));
    out
}

fn failure(error: PlanError, wall_mm: f64) -> Failure {
    match error {
        PlanError::Capability(CapabilityError::NotClimbable { .. }) => {
            bad_input(format!("--wall-height-mm {wall_mm}: {error}"))
        }
        PlanError::BadRequest { .. } => bad_input(error),
        other => internal(other),
    }
}

/// Runs `atv plan`.
pub fn run(source: &VehicleSource, args: &PlanArgs) -> Result<String, Failure> {
    for (flag, value) in [
        ("--wall-height-mm", args.wall_height_mm),
        ("--wall-width-mm", args.wall_width_mm),
        ("--speed-m-s", args.speed_m_s),
        ("--recovery-s", args.recovery_s),
        ("--sample-s", args.sample_s),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(bad_input(format!("{flag} {value}: must be a number > 0")));
        }
    }
    if !(args.start_distance_mm.is_finite() && args.start_distance_mm >= 0.0) {
        return Err(bad_input(format!(
            "--start-distance-mm {}: must be a number ≥ 0",
            args.start_distance_mm
        )));
    }
    for (flag, value) in [
        ("--max-stroke-rate-mm-s", args.max_stroke_rate_mm_s),
        (
            "--max-sprocket-accel-rad-s2",
            args.max_sprocket_accel_rad_s2,
        ),
    ] {
        if let Some(value) = value
            && !(value.is_finite() && value > 0.0)
        {
            return Err(bad_input(format!("{flag} {value}: must be a number > 0")));
        }
    }
    let samples = 1.0 + (args.start_distance_mm / MM / args.speed_m_s + 10.0) / args.sample_s;
    if samples > 2e6 {
        return Err(bad_input(format!(
            "--sample-s {}: about {samples:.0} samples; use a coarser step",
            args.sample_s
        )));
    }
    let loaded = source.load()?;
    let request = PlanRequest {
        wall_height: args.wall_height_mm / MM,
        wall_width: args.wall_width_mm / MM,
        start_distance: args.start_distance_mm / MM,
        speed: args.speed_m_s,
        recovery_duration: args.recovery_s,
        sample_step: args.sample_s,
        end_slopes: match args.end_slopes {
            EndSlopeChoice::Pchip => EndSlopes::Pchip,
            EndSlopeChoice::Zero => EndSlopes::Zero,
        },
        max_stroke_rate: args.max_stroke_rate_mm_s.map(|v| v / MM),
        max_sprocket_acceleration: args.max_sprocket_accel_rad_s2,
        pressure: match args.pressure {
            PressureChoice::Linear => PressureModel::Linear,
            PressureChoice::Quadratic => PressureModel::Quadratic,
        },
        search_step: 0.5e-3,
    };
    let plan = plan_wall_crossing(&loaded.vehicle, &request)
        .map_err(|e| failure(e, args.wall_height_mm))?;
    let report = report(&plan, args);
    match args.format {
        RowsFormat::Json => json(&report),
        RowsFormat::Csv => Ok(csv_rows(&report)),
        RowsFormat::Table => Ok(table(&report)),
    }
}
