//! `atv plan`: a feasible cylinder and sprocket plan for climbing a vertical wall
//! (Section 5.3, Figures 29-30).

use atv_contact::PressureModel;
use atv_planning::capability::CapabilityError;
use atv_planning::pchip::EndSlopes;
use atv_planning::plan::{PlanError, PlanRequest, Timing, plan_wall_crossing};
use atv_records::{PhaseRecord, PlanRecord};
use atv_vehicle::Vehicle;
use clap::{Args, ValueEnum};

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
A chain of N units crosses in 2N + 1 phases: the first unit's sprocket onto the wall, its
idler over the edge, then for each joint k the joint over the edge and unit k + 1's idler
over the edge, and the recovery to level. For two units these are the paper's five: 1 front
sprocket onto the wall, 2 front idler over the edge, 3 joint over the edge, 4 rear idler
over the edge, 5 recovery to level. Each crossing phase is driven by one joint (`joint`,
1-based: joint 1 for the first unit's two phases, joint k for its own phase and for unit
k + 1's idler), both of its cylinders held at the smallest whole-millimetre stroke change
that lifts the governing point above the wall top, every other joint at neutral. Phase
durations follow from the timing rule printed with the plan (the first unit's first pivot
moves at the reference speed; sprocket and idler envelopes of radius r + h_t meet the wall
where they cross the wall-top height). Sprocket speeds at the 2N + 2 key moments come from
the traction balance at each key attitude; every cylinder's stroke and the sprocket speed
are PCHIP trajectories through the key points, sampled every --sample-s and checked: stroke
range, stroke rate, pitch moment against the mechanism's capacity, sprocket acceleration,
sprocket speed, sprocket torque and drive power (from the driving equilibrium at each
sample's speed and acceleration).

Limits come from the vehicle file, each optional: per cylinder max_speed_mm_s and
pump_flow_l_min (flow over the piston area extending, over the annulus retracting), per unit
max_sprocket_accel_rad_s2, max_sprocket_speed_rad_s, max_sprocket_torque_n_m and
max_motor_power_w; set them with --set, e.g.
  --set 'joints[*].front_cylinder.max_speed_mm_s=12'
Every check has a status: pass, fail, or unchecked when the vehicle gives no limit for
something it measures (never a pass); `feasible` is true only when every check passes.

Timing. Without a timing flag the first unit moves at --speed-m-s throughout (the paper's
plan). The path and the key states stay the same with
  --total-time-s T  the crossing takes T s: the speed cruises at the one value that makes it
                    so, slowed wherever a limit binds; a T shorter than every limit allows is
                    refused (exit 2) naming the binding limit and the shortest T;
  --fastest         the minimum-time crossing under every limit, with each phase's limiting
                    actuator and the time saved against the reference-speed plan.
Both print the speed along the path (trajectory speed_m_s, acceleration_m_s2) and, per phase,
mean_speed_m_s and limiting. The recovery covers what --speed-m-s covers in --recovery-s.

Every phase carries its key state's units and joints (front to back) and every
cylinder's stroke change (stroke_changes_mm, chain order: joint 1 front, joint 1 rear, …);
key_cylinder_stroke_changes_mm lists every cylinder at each key moment, and every
trajectory row has stroke_changes_mm and unit_pitches_deg (CSV: cylinder{c}_stroke_change_mm,
unit{u}_pitch_deg, 1-based). A two-unit vehicle also gets its one joint's keys:
key_stroke_changes_mm, and per phase and row eta1_deg, eta2_deg, stroke_change_mm, …

Key states and knots. Each phase's row is its key state: the smallest whole-mm stroke
change of its driving joint at which its point clears the wall (the paper's Table 7). The
trajectory passes through those strokes at the phase ends, except that a joint phase's
stroke is reached already at the end of the idler phase before it: the joint's hitch is
over the wall's far edge as soon as that idler has left it (a line under the table says
where; stroke_changes_mm per phase in JSON).

Proof. Every plan is then replayed through the crossing simulation on its wall (atv cross
--plan): the tracks on the wall's edges, every rigid part's clearance, the traction. A
plan the vehicle does not cross under is refused (exit 2) naming the first failing instant
and why; --no-replay prints it unproved.

A wall the vehicle cannot climb is refused (exit 2) naming the phase that limits and the
best height it reaches. A plan that fails a check is still printed, with the check marked
failed (exit 0).")]
pub struct PlanArgs {
    /// Wall height, mm.
    #[arg(value_parser = crate::flags::HEIGHT_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    wall_height_mm: f64,

    /// Wall width along the travel, mm.
    #[arg(value_parser = crate::flags::LENGTH_MM.parser(),
        long,
        value_name = "MM",
        default_value_t = 100.0,
        allow_hyphen_values = true
    )]
    wall_width_mm: f64,

    /// Gap from the first unit's sprocket envelope to the wall face at the start, mm (> 0).
    #[arg(value_parser = crate::flags::LENGTH_MM.parser(),
        long,
        value_name = "MM",
        default_value_t = 1000.0,
        allow_hyphen_values = true
    )]
    start_distance_mm: f64,

    /// Reference speed of the first unit, m/s.
    #[arg(value_parser = crate::flags::SPEED_M_S.parser(),
        long,
        value_name = "M_S",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    speed_m_s: f64,

    /// Duration of the last phase, the recovery to level (phase 5 for two units), s.
    #[arg(value_parser = crate::flags::RECOVERY_S.parser(),
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    recovery_s: f64,

    /// Trajectory sample spacing, s.
    #[arg(value_parser = crate::flags::SAMPLE_S.parser(),
        long,
        value_name = "S",
        default_value_t = 0.01,
        allow_hyphen_values = true
    )]
    sample_s: f64,

    /// End slopes of the PCHIP trajectories.
    #[arg(long, value_enum, default_value_t)]
    end_slopes: EndSlopeChoice,

    /// Largest allowed |stroke rate| of every cylinder, mm/s, in place of the vehicle
    /// file's limits (a what-if; `--set` changes one cylinder).
    #[arg(value_parser = crate::flags::STROKE_RATE_MM_S.parser(), long, value_name = "MM_S", allow_hyphen_values = true)]
    max_stroke_rate_mm_s: Option<f64>,

    /// Largest allowed |sprocket acceleration|, rad/s², in place of the vehicle file's.
    #[arg(value_parser = crate::flags::SPROCKET_ACCEL_RAD_S2.parser(), long, value_name = "RAD_S2", allow_hyphen_values = true)]
    max_sprocket_accel_rad_s2: Option<f64>,

    /// Make the crossing take this long, s, every limit held (exit 2 naming the binding
    /// limit and the shortest time when it cannot).
    #[arg(value_parser = crate::flags::DURATION_S.parser(),
        long,
        value_name = "S",
        allow_hyphen_values = true,
        conflicts_with = "fastest"
    )]
    total_time_s: Option<f64>,

    /// The fastest crossing every limit allows.
    #[arg(long)]
    fastest: bool,

    /// Pressure law for the traction balance.
    #[arg(long, value_enum, default_value_t)]
    pressure: PressureChoice,

    /// Output format (csv prints the trajectory).
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,

    /// Also write the crossing animated to FILE: one self-contained HTML page, a side
    /// view at every sample over the wall, a time slider, play / pause, and the histories
    /// of unit pitches, stroke changes and the governing point's clearance above the
    /// wall top beside it (written whole or not at all; the plan still goes to stdout).
    #[arg(long, value_name = "FILE")]
    animate: Option<std::path::PathBuf>,

    /// Also write the plan replayed by the crossing simulation (`atv cross --plan` on the
    /// plan's wall) to FILE as an SVG chart: the front unit's pitch against the travel of
    /// p11, replayed and as planned (Figure 32's model curve). A replay that fails on the
    /// way is drawn up to the failure, named in the title; the plan's output and exit
    /// status are the same with or without it.
    #[arg(long, value_name = "FILE")]
    replay_svg: Option<std::path::PathBuf>,

    /// Skip the proof. By default every plan is replayed through the crossing simulation
    /// (`atv cross --plan` on the plan's wall, 5 mm steps: the tracks on the wall's edges,
    /// every rigid part's clearance, the traction) and `atv plan` exits 2, naming the
    /// first failing instant and why, if the vehicle does not cross under it; the plan is
    /// printed only if it does
    #[arg(long)]
    no_replay: bool,
}

/// Today's columns of a two-unit vehicle, before the chain columns.
const TWO_UNIT_HEADER: [&str; 10] = [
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

/// Any other chain's leading columns.
const COMMON_HEADER: [&str; 4] = [
    "t_s",
    "sprocket_speed_rad_s",
    "sprocket_accel_rad_s2",
    "capacity_ratio",
];

fn csv_rows(vehicle: &Vehicle, report: &PlanRecord) -> String {
    let leading: &[&str] = if vehicle.unit_count() == 2 {
        &TWO_UNIT_HEADER
    } else {
        &COMMON_HEADER
    };
    let mut header: Vec<String> = leading.iter().map(|h| h.to_string()).collect();
    header.extend((1..=vehicle.cylinder_count()).map(|c| format!("cylinder{c}_stroke_change_mm")));
    header.extend((1..=vehicle.unit_count()).map(|u| format!("unit{u}_pitch_deg")));
    header.extend(["speed_m_s".to_string(), "acceleration_m_s2".to_string()]);
    header.extend((1..=vehicle.unit_count()).map(|u| format!("unit{u}_sprocket_torque_n_m")));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    csv(
        &header,
        report.trajectory.iter().map(|s| {
            let mut row = match (&s.two_unit_stroke, &s.two_unit) {
                (Some(stroke), Some(two)) => vec![
                    fixed(s.t_s, 4),
                    fixed(stroke.stroke_change_mm, 6),
                    fixed(stroke.stroke_rate_mm_s, 6),
                    fixed(s.sprocket_speed_rad_s, 6),
                    fixed(s.sprocket_accel_rad_s2, 6),
                    fixed(two.eta1_deg, 6),
                    fixed(two.eta2_deg, 6),
                    fixed(two.pitch_moment_front_n_m, 4),
                    fixed(two.pitch_moment_rear_n_m, 4),
                    fixed(s.capacity_ratio, 6),
                ],
                _ => vec![
                    fixed(s.t_s, 4),
                    fixed(s.sprocket_speed_rad_s, 6),
                    fixed(s.sprocket_accel_rad_s2, 6),
                    fixed(s.capacity_ratio, 6),
                ],
            };
            row.extend(s.stroke_changes_mm.iter().map(|c| fixed(*c, 6)));
            row.extend(s.unit_pitches_deg.iter().map(|p| fixed(*p, 6)));
            row.extend([fixed(s.speed_m_s, 6), fixed(s.acceleration_m_s2, 6)]);
            row.extend(s.sprocket_torques_n_m.iter().map(|t| fixed(*t, 4)));
            row
        }),
    )
}

/// A line for each phase whose end the plan passes at other strokes than its key state's
/// (the next joint phase's, held from there).
fn held_strokes(report: &PlanRecord) -> Vec<String> {
    report
        .phases
        .iter()
        .zip(report.phases.iter().skip(1))
        .filter_map(|(phase, next)| {
            let joint = phase.joint?.checked_sub(1)?;
            let key = |c: usize| {
                if c / 2 == joint {
                    phase.stroke_change_mm
                } else {
                    0.0
                }
            };
            let differs = phase
                .stroke_changes_mm
                .iter()
                .enumerate()
                .any(|(c, &s)| (s - key(c)).abs() > 1e-9);
            differs.then(|| {
                let strokes: Vec<String> = phase
                    .stroke_changes_mm
                    .iter()
                    .map(|s| format!("{s:+.0}"))
                    .collect();
                format!(
                    "phase {} ends at stroke changes {} mm, phase {}'s ({}): held from there, as its hitch is over \
                     the wall's far edge as soon as the idler ahead of it has left it\n",
                    phase.phase,
                    strokes.join(", "),
                    next.phase,
                    next.name
                )
            })
        })
        .collect()
}

fn table(report: &PlanRecord) -> String {
    let mut out = format!(
        "Plan for a {:.1} mm wall, {:.1} mm wide, starting {:.1} mm away at {:.3} m/s: {:.3} s in all, {}\n\n",
        report.wall_height_mm,
        report.wall_width_mm,
        report.start_distance_mm,
        report.speed_m_s,
        report.total_duration_s,
        match report.status {
            "pass" => "every check passes",
            "fail" => "SOME CHECKS FAIL",
            _ => "no check fails, but some are unchecked (the vehicle gives no limit)",
        }
    );
    match report.timing {
        "fastest" => out.push_str(&format!(
            "fastest crossing under every limit: {:.3} s, {:.3} s {} than at the reference speed ({:.3} s)\n\n",
            report.total_duration_s,
            report.time_saved_s.abs(),
            if report.time_saved_s >= 0.0 { "quicker" } else { "slower" },
            report.reference_duration_s
        )),
        "total_time" => out.push_str(&format!(
            "timed to {:.3} s under every limit ({:.3} s at the reference speed)\n\n",
            report.total_duration_s, report.reference_duration_s
        )),
        _ => {}
    }
    out.push_str(&phase_table(report).render());
    for held in held_strokes(report) {
        out.push_str(&held);
    }
    if report.timing != "reference" {
        let mut speeds = Table::new(["phase", "mean speed m/s", "limited by"]);
        for p in &report.phases {
            speeds.row([
                p.phase.to_string(),
                fixed(p.mean_speed_m_s, 3),
                p.limiting.clone().unwrap_or_else(|| "—".to_string()),
            ]);
        }
        out.push('\n');
        out.push_str(&speeds.render());
    }
    out.push_str(&format!(
        "\nsprocket speed at t0..t{}: {} rad/s\n\n",
        report.key_sprocket_speeds_rad_s.len().saturating_sub(1),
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
            match c.status {
                "fail" => "FAIL",
                other => other,
            }
            .to_string(),
            fixed(c.worst_time_s, 2),
        ]);
    }
    out.push_str(&checks.render());
    out.push_str(&format!("\ntiming: {}\n", report.timing_rule));
    out
}

/// The phases for people: today's columns for two units; the driving joint and every
/// unit's pitch for longer chains.
fn phase_table(report: &PlanRecord) -> Table {
    let height = |p: &PhaseRecord| {
        p.governing_height_mm
            .map_or_else(|| "—".to_string(), |h| fixed(h, 2))
    };
    let two_units = report.phases.iter().all(|p| p.two_unit.is_some());
    if two_units {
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
            if let Some(two) = &p.two_unit {
                phases.row([
                    p.phase.to_string(),
                    p.name.clone(),
                    format!("{:+.0}", p.stroke_change_mm),
                    fixed(two.eta1_deg, 3),
                    fixed(two.eta2_deg, 3),
                    height(p),
                    fixed(p.start_s, 3),
                    fixed(p.end_s, 3),
                    fixed(p.duration_s, 3),
                ]);
            }
        }
        return phases;
    }
    let mut phases = Table::new([
        "phase",
        "what",
        "joint",
        "stroke mm",
        "unit pitches deg (front to back)",
        "height mm",
        "start s",
        "end s",
        "duration s",
    ]);
    for p in &report.phases {
        phases.row([
            p.phase.to_string(),
            p.name.clone(),
            p.joint.map_or_else(|| "—".to_string(), |j| j.to_string()),
            format!("{:+.0}", p.stroke_change_mm),
            p.units
                .iter()
                .map(|u| format!("{:.3}", u.head.pitch_deg))
                .collect::<Vec<_>>()
                .join(" / "),
            height(p),
            fixed(p.start_s, 3),
            fixed(p.end_s, 3),
            fixed(p.duration_s, 3),
        ]);
    }
    phases
}

fn failure(error: PlanError, args: &PlanArgs) -> Failure {
    match error {
        PlanError::Capability(CapabilityError::NotClimbable { .. }) => {
            bad_input(format!("--wall-height-mm {}: {error}", args.wall_height_mm))
        }
        PlanError::TooShort { asked, .. } => bad_input(format!("--total-time-s {asked}: {error}")),
        PlanError::Unbounded { .. } | PlanError::NoFeasibleSpeed { .. } => {
            let flag = if args.fastest {
                "--fastest"
            } else {
                "--total-time-s"
            };
            bad_input(format!("{flag}: {error}"))
        }
        PlanError::BadRequest { .. }
        | PlanError::Capability(CapabilityError::NowhereStands { .. }) => bad_input(error),
        // The wall plan's phases assume each unit is over the far edge before the next
        // reaches the face; a wider wall is a step up and a step down.
        PlanError::PhaseOrder { .. } => bad_input(format!(
            "--wall-width-mm {}: {error}; a wall this wide (or a vehicle this short) is a step up followed by a \
             step down, which the wall-crossing plan's phase order does not cover",
            args.wall_width_mm
        )),
        other => internal(other),
    }
}

/// The proof's line under the table: the replay crossed, how close it came.
fn replay_line(replay: &atv_planning::Crossing) -> String {
    let closest = replay
        .samples
        .iter()
        .min_by(|a, b| {
            a.attitude
                .clearance
                .distance
                .total_cmp(&b.attitude.clearance.distance)
        })
        .map(|s| (s.position, &s.attitude.clearance));
    let utilisation = replay
        .samples
        .iter()
        .filter(|s| !s.slides && s.available_friction > 0.0)
        .map(|s| (s.required_friction / s.available_friction, s.position))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let mut line = format!(
        "\nproved: the vehicle crosses the wall under this plan in the crossing simulation ({} instants, {} mm apart)",
        replay.samples.len(),
        atv_planning::CrossRequest::default().step * MM
    );
    if let Some((position, clearance)) = closest {
        line.push_str(&format!(
            "; least clearance {:.2} mm ({}) at {:.0} mm",
            clearance.distance * MM,
            clearance.part,
            position * MM
        ));
    }
    if let Some((fraction, position)) = utilisation {
        line.push_str(&format!(
            "; most friction used {:.0} % of what the ground offers, at {:.0} mm",
            fraction * 100.0,
            position * MM
        ));
    }
    let slides: Vec<f64> = replay
        .samples
        .iter()
        .filter(|s| s.slides)
        .map(|s| s.position * MM)
        .collect();
    if let (Some(first), Some(last)) = (slides.first(), slides.last()) {
        line.push_str(&format!(
            "; it slides forward (holding it would need more braking than the ground gives) at {} instants \
             between {first:.0} and {last:.0} mm",
            slides.len()
        ));
    }
    line.push('\n');
    line
}

/// Writes the replay's front-unit pitch chart to `path`.
fn write_replay_svg(
    path: &std::path::Path,
    plan: &atv_planning::Plan,
    replay: &atv_planning::Crossing,
    wall_height_mm: f64,
) -> Result<(), Failure> {
    let title = format!("{} mm wall, the plan replayed", wall_height_mm);
    let svg = atv_report::figures::plan_replay_pitch(plan, replay, &title)
        .map_err(|error| bad_input(format!("--replay-svg: {error}")))?;
    crate::files::write_atomically(path, &svg).map_err(|(path, error)| {
        bad_input(format!(
            "--replay-svg: cannot write {}: {error}",
            path.display()
        ))
    })
}

/// Runs `atv plan`.
pub fn run(source: &VehicleSource, args: &PlanArgs) -> Result<String, Failure> {
    // Every numeric flag was range-checked by clap (crate::flags); what is left depends
    // on several flags at once.
    let duration = args
        .total_time_s
        .unwrap_or(args.start_distance_mm / MM / args.speed_m_s + 10.0);
    let samples = 1.0 + duration / args.sample_s;
    if samples > 2e6 {
        return Err(bad_input(format!(
            "--sample-s {}: about {samples:.0} samples; use a coarser step",
            args.sample_s
        )));
    }
    let loaded = source.load()?;
    // Field by field on the default request: PlanRequest may grow (`#[non_exhaustive]`).
    let mut request = PlanRequest::default();
    request.wall_height = args.wall_height_mm / MM;
    request.wall_width = args.wall_width_mm / MM;
    request.start_distance = args.start_distance_mm / MM;
    request.speed = args.speed_m_s;
    request.recovery_duration = args.recovery_s;
    request.sample_step = args.sample_s;
    request.end_slopes = match args.end_slopes {
        EndSlopeChoice::Pchip => EndSlopes::Pchip,
        EndSlopeChoice::Zero => EndSlopes::Zero,
    };
    request.max_stroke_rate = args.max_stroke_rate_mm_s.map(|v| v / MM);
    request.max_sprocket_acceleration = args.max_sprocket_accel_rad_s2;
    request.pressure = match args.pressure {
        PressureChoice::Linear => PressureModel::Linear,
        PressureChoice::Quadratic => PressureModel::Quadratic,
    };
    request.search_step = 0.5e-3;
    request.timing = match (args.total_time_s, args.fastest) {
        (Some(total), _) => Timing::TotalTime(total),
        (None, true) => Timing::Fastest,
        (None, false) => Timing::Reference,
    };
    let plan = plan_wall_crossing(&loaded.vehicle, &request).map_err(|e| failure(e, args))?;
    if let Some(path) = &args.animate {
        crate::files::write_plan_animation(path, &loaded.vehicle, &plan)?;
    }
    // One replay for the proof and the chart.
    let replay = if args.no_replay && args.replay_svg.is_none() {
        None
    } else {
        Some(
            atv_planning::replay_wall_plan(
                &loaded.vehicle,
                &plan,
                &atv_planning::CrossRequest::default(),
            )
            .map_err(|error| bad_input(format!("the plan's replay: {error}")))?,
        )
    };
    if let (Some(path), Some(replay)) = (&args.replay_svg, &replay) {
        write_replay_svg(path, &plan, replay, args.wall_height_mm)?;
    }
    let proof = if args.no_replay {
        None
    } else {
        replay.as_ref()
    };
    if let Some(replay) = proof {
        atv_planning::proof_of(&plan, replay)
            .map_err(|error| bad_input(format!("{error} (--no-replay skips the proof)")))?;
    }
    let report = PlanRecord::new(&loaded.vehicle, &plan);
    match args.format {
        RowsFormat::Json => json(&report),
        RowsFormat::Csv => Ok(csv_rows(&loaded.vehicle, &report)),
        RowsFormat::Table => {
            let mut text = table(&report);
            if let Some(replay) = proof {
                text.push_str(&replay_line(replay));
            }
            Ok(text)
        }
    }
}
