//! `atv capability`: the highest vertical wall the vehicle can climb by pitching
//! (Section 4.3.4), and with `--wall-height-mm` what each phase needs for a given wall;
//! with `--obstacle KIND`, the largest obstacle of that kind the crossing simulation gets
//! the vehicle over, with and without pitch adjustment.

use atv_planning::capability::{CapabilityError, capability, clearances};
use atv_planning::obstacle_capability::{
    DEFAULT_SLOPE_LENGTH, DEFAULT_STAIR_COUNT, DEFAULT_STAIR_RUN, DEFAULT_TRENCH_DEPTH,
    DEFAULT_WALL_WIDTH, ObstacleCapabilityError, ObstacleKind, SearchRequest, obstacle_capability,
};
use atv_records::capability::PhaseAttitudeRecord;
use atv_records::{CapabilityRecord, ObstacleCapabilityRecord, ObstacleReachRecord};
use clap::{Args, ValueEnum};

use crate::failure::{Failure, bad_input, internal};
use crate::render::{RowsFormat, Table, csv, json};
use crate::source::VehicleSource;

const MM: f64 = 1e3;

/// `atv capability [--wall-height-mm H]`.
#[derive(Debug, Args)]
#[command(after_help = "\
A chain of N units crosses a wall in 2N phases, each governed by one point that must clear
the wall top: the first unit's sprocket (h_s1) and idler (h_I1), then for each joint k its
lower hitch (h_Amin<k>) and unit k + 1's idler (h_I<k+1>). For two units these are the
paper's four: 1 front sprocket (h_s1), 2 front idler (h_I1), 3 lowest hitch (h_Amin),
4 rear idler (h_I2). Each phase is driven by one joint (`joint`, 1-based: joint 1 for the
first unit's two phases, joint k for its own hitch and unit k + 1's idler), the same stroke
change on both of its cylinders, every other joint at neutral. Done the paper's way, each
point's best height over its joint's stroke range is found, and the climbable wall is the
smallest of those bests, compared with the level first-unit sprocket height (what a
vehicle that cannot pitch climbs). In JSON each phase also has the units and joints (front
to back) of its attitude; a two-unit vehicle's phases also have eta1_deg and eta2_deg.

With --wall-height-mm H, also the smallest stroke change per phase that lifts its point
to H, exact and rounded out to whole millimetres. A wall higher than some phase can reach
is refused (exit 2) with the phase and its best height.

With --obstacle KIND the answer comes from the crossing simulation (`atv cross`) instead:
the largest obstacle of that kind the vehicle gets over, the obstacle at 1000 mm and the
leading edge starting at 0 (as `atv terrain KIND` and `atv cross` place them), 5 mm steps
of travel. The size searched: step-up, step-down and wall their height (height_mm),
trench its width (width_mm, at --depth-mm), slope its angle (angle_deg, --length-mm
long), stairs each step's rise (rise_mm, --count steps of --run-mm). Every size tried
is a whole number of --resolution-mm (--resolution-deg), from one up to --max-mm
(--max-deg): a coarse scan, then bisection, assuming that a larger obstacle never
crosses where a smaller one fails. The answer is the largest size that crosses; at the
first failing size, one resolution above, the crossing's failure is the limiting event,
with where the leading edge was. If even the smallest size fails, or the largest crosses,
the output says so (outcome none_crosses / all_cross) instead of a number.

Without pitch adjustment every cylinder stays at neutral. With it, the best of: the wall
planner's schedule for each size (`atv cross --plan`; a wall and a step up only), neutral,
and 5 fixed common strokes across the cylinders' range (`schedule` names the one that won;
every one is listed under with_pitch_candidates). The plan and neutral are searched
first; each other schedule is tried at one resolution above the most their scans
crossed (no more than it must cross to win): where it fails there it is outdone (one
crossing; --every-schedule searches each to its own answer). Checks: `atv terrain KIND --SIZE X >
t.json && atv cross --terrain t.json [--plan]` crosses at the answer and fails one
resolution above. A search simulates up to a few dozen crossings, each up to a few
seconds: a coarser --resolution-mm or a lower --max-mm makes it quicker.

Examples:
  atv capability --obstacle step-up --format json
  atv capability --obstacle trench --depth-mm 500 --max-mm 800
  atv capability --obstacle stairs --run-mm 290 --count 3 --resolution-mm 5
  atv capability --obstacle slope --length-mm 2000 --max-deg 40")]
pub struct CapabilityArgs {
    /// A wall to plan for, mm.
    #[arg(value_parser = crate::flags::HEIGHT_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    wall_height_mm: Option<f64>,

    /// The largest obstacle of this kind the crossing simulation gets the vehicle over.
    #[arg(
        long,
        value_enum,
        value_name = "KIND",
        conflicts_with = "wall_height_mm"
    )]
    obstacle: Option<ObstacleArg>,

    /// With --obstacle wall: its thickness along the travel, mm [default: 100].
    #[arg(long, value_name = "MM", value_parser = crate::flags::OBSTACLE_MM.parser())]
    width_mm: Option<f64>,

    /// With --obstacle trench: its depth, mm [default: 1000].
    #[arg(long, value_name = "MM", value_parser = crate::flags::OBSTACLE_MM.parser())]
    depth_mm: Option<f64>,

    /// With --obstacle stairs: each tread's depth, mm [default: 290].
    #[arg(long, value_name = "MM", value_parser = crate::flags::OBSTACLE_MM.parser())]
    run_mm: Option<f64>,

    /// With --obstacle stairs: the number of steps [default: 4].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=i64::from(atv_terrain::MAX_STAIRS)))]
    count: Option<u32>,

    /// With --obstacle slope: its length along the slope, mm [default: 2000].
    #[arg(long, value_name = "MM", value_parser = crate::flags::OBSTACLE_MM.parser())]
    length_mm: Option<f64>,

    /// With --obstacle (not slope): the largest size tried, mm [default: 1000; trench 2000].
    #[arg(long, value_name = "MM", value_parser = crate::flags::OBSTACLE_MM.parser())]
    max_mm: Option<f64>,

    /// With --obstacle slope: the largest angle tried, degrees [default: 60].
    #[arg(long, value_name = "DEG", value_parser = crate::flags::Range::between(0.01, 89.0, "°").parser())]
    max_deg: Option<f64>,

    /// With --obstacle (not slope): the search's resolution and smallest size, mm [default: 1].
    #[arg(long, value_name = "MM", value_parser = crate::flags::Range::between(atv_terrain::MIN_SIZE_MM, 1_000.0, "mm").parser())]
    resolution_mm: Option<f64>,

    /// With --obstacle slope: the search's resolution and smallest angle, degrees [default: 0.1].
    #[arg(long, value_name = "DEG", value_parser = crate::flags::Range::between(0.01, 10.0, "°").parser())]
    resolution_deg: Option<f64>,

    /// With --obstacle: search every fixed-stroke schedule to its own answer (by default
    /// one after the plan and neutral is tried once, where it could beat them, and listed
    /// as outdone when it fails there).
    #[arg(long)]
    every_schedule: bool,

    /// Search grid over the stroke range, mm (each best is then refined between grid points).
    #[arg(value_parser = crate::flags::STEP_MM.parser(),
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    step_mm: f64,

    /// Output format (csv with --obstacle only).
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,
}

/// The kinds `--obstacle` takes, named as `atv terrain` names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ObstacleArg {
    /// The ground steps up; the height is searched.
    StepUp,
    /// The ground steps down; the drop is searched.
    StepDown,
    /// A trench --depth-mm deep; its width is searched.
    Trench,
    /// A ramp --length-mm long; its angle is searched.
    Slope,
    /// --count steps of --run-mm treads; each step's rise is searched.
    Stairs,
    /// A wall --width-mm thick; its height is searched.
    Wall,
}

/// Every unit's pitch, degrees, joined for a table cell.
fn pitches(attitude: &PhaseAttitudeRecord) -> String {
    attitude
        .pitches_deg()
        .iter()
        .map(|pitch| format!("{pitch:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn failure(error: CapabilityError) -> Failure {
    match error {
        CapabilityError::BadStep(step) | CapabilityError::TooFine { step, .. } => {
            bad_input(format!("--step-mm {}: {error}", step * 1e3))
        }
        CapabilityError::NotClimbable { .. } | CapabilityError::NowhereStands { .. } => {
            bad_input(error)
        }
        other => internal(other),
    }
}

fn table(report: &CapabilityRecord) -> String {
    // A two-unit vehicle prints today's columns; longer chains the driving joint and every
    // unit's pitch.
    let two_units = report.phases.iter().all(|p| p.attitude.two_unit.is_some());
    let mut out = String::new();
    let mut phases = if two_units {
        Table::new([
            "phase",
            "governing point",
            "best height mm",
            "at stroke change mm",
            "eta1 deg",
            "eta2 deg",
        ])
    } else {
        Table::new([
            "phase",
            "governing point",
            "joint",
            "best height mm",
            "at stroke change mm",
            "unit pitches deg (front to back)",
        ])
    };
    for p in &report.phases {
        let point = format!("{} {}", p.governing_point, p.symbol);
        let height = format!("{:.2}", p.best_height_mm);
        let stroke = format!("{:+.2}", p.best_stroke_change_mm);
        phases.row(phase_row(
            &p.attitude,
            two_units,
            [p.phase.to_string(), point],
            p.joint,
            [height, stroke],
        ));
    }
    out.push_str(&phases.render());
    out.push_str(&format!(
        "\nclimbable wall {:.2} mm (limited by phase {}, {}) vs {:.2} mm standing level: {:+.1} %\n",
        report.climbable_wall_height_mm,
        report.limiting_phase,
        report.limiting_point,
        report.level_sprocket_height_mm,
        report.improvement_percent
    ));
    if let (Some(wall), Some(clearances)) = (report.wall_height_mm, &report.clearances) {
        out.push_str(&format!("\nfor a {wall:.2} mm wall:\n"));
        let mut table = if two_units {
            Table::new([
                "phase",
                "governing point",
                "stroke change mm",
                "whole mm",
                "height mm",
                "eta1 deg",
                "eta2 deg",
            ])
        } else {
            Table::new([
                "phase",
                "governing point",
                "joint",
                "stroke change mm",
                "whole mm",
                "height mm",
                "unit pitches deg (front to back)",
            ])
        };
        for c in clearances {
            let stroke = format!("{:+.3}", c.stroke_change_mm);
            let whole = format!("{:+.0}", c.whole_mm_stroke_change_mm);
            let height = format!("{:.2}", c.governing_height_mm);
            table.row(phase_row(
                &c.attitude,
                two_units,
                [c.phase.to_string(), c.governing_point.clone()],
                c.joint,
                [stroke, whole, height],
            ));
        }
        out.push_str(&table.render());
    }
    out
}

/// One table row: the phase and its point, the driving joint for a chain (a two-unit
/// vehicle has one), the phase's own values, then the unit pitches (eta1, eta2 for two units).
fn phase_row<const N: usize>(
    attitude: &PhaseAttitudeRecord,
    two_units: bool,
    lead: [String; 2],
    joint: usize,
    values: [String; N],
) -> Vec<String> {
    let mut row = lead.to_vec();
    match &attitude.two_unit {
        Some(two) if two_units => {
            row.extend(values);
            row.extend([
                format!("{:.3}", two.eta1_deg),
                format!("{:.3}", two.eta2_deg),
            ]);
        }
        _ => {
            row.push(joint.to_string());
            row.extend(values);
            row.push(pitches(attitude));
        }
    }
    row
}

/// Runs `atv capability`.
pub fn run(source: &VehicleSource, args: &CapabilityArgs) -> Result<String, Failure> {
    if let Some(kind) = args.obstacle {
        return run_obstacle(source, args, kind);
    }
    let obstacle_only = [
        ("--width-mm", args.width_mm.is_some()),
        ("--depth-mm", args.depth_mm.is_some()),
        ("--run-mm", args.run_mm.is_some()),
        ("--count", args.count.is_some()),
        ("--length-mm", args.length_mm.is_some()),
        ("--max-mm", args.max_mm.is_some()),
        ("--max-deg", args.max_deg.is_some()),
        ("--resolution-mm", args.resolution_mm.is_some()),
        ("--resolution-deg", args.resolution_deg.is_some()),
        ("--every-schedule", args.every_schedule),
        ("--format csv", args.format == RowsFormat::Csv),
    ];
    if let Some((flag, _)) = obstacle_only.iter().find(|(_, given)| *given) {
        return Err(bad_input(format!("{flag} needs --obstacle KIND")));
    }
    if let Some(wall) = args.wall_height_mm
        && !(wall.is_finite() && wall > 0.0)
    {
        return Err(bad_input(format!(
            "--wall-height-mm {wall}: must be a number > 0"
        )));
    }
    if !(args.step_mm.is_finite() && args.step_mm > 0.0) {
        return Err(bad_input(format!(
            "--step-mm {}: must be a number > 0",
            args.step_mm
        )));
    }
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let step = args.step_mm / MM;
    let reach = capability(vehicle, step).map_err(failure)?;
    let clearances = match args.wall_height_mm {
        Some(wall) => Some((
            wall / MM,
            clearances(vehicle, wall / MM, step)
                .map_err(|error| bad_input_or_internal(error, wall))?,
        )),
        None => None,
    };
    let report = CapabilityRecord::new(
        vehicle,
        &reach,
        clearances
            .as_ref()
            .map(|(wall, clearances)| (*wall, clearances.as_slice())),
    );
    match args.format {
        RowsFormat::Json => json(&report),
        _ => Ok(table(&report)),
    }
}

/// The obstacle kind and search of `--obstacle`, every flag that does not apply to the
/// kind refused by name.
fn obstacle_request(
    args: &CapabilityArgs,
    kind: ObstacleArg,
) -> Result<(ObstacleKind, SearchRequest), Failure> {
    let mm = |value: Option<f64>, default: f64| value.map_or(default, |v| v / MM);
    let kind_name = kind
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_string());
    let allowed: &[&str] = match kind {
        ObstacleArg::StepUp | ObstacleArg::StepDown => &[],
        ObstacleArg::Wall => &["--width-mm"],
        ObstacleArg::Trench => &["--depth-mm"],
        ObstacleArg::Stairs => &["--run-mm", "--count"],
        ObstacleArg::Slope => &["--length-mm"],
    };
    let is_slope = kind == ObstacleArg::Slope;
    for (flag, given, applies) in [
        (
            "--width-mm",
            args.width_mm.is_some(),
            allowed.contains(&"--width-mm"),
        ),
        (
            "--depth-mm",
            args.depth_mm.is_some(),
            allowed.contains(&"--depth-mm"),
        ),
        (
            "--run-mm",
            args.run_mm.is_some(),
            allowed.contains(&"--run-mm"),
        ),
        (
            "--count",
            args.count.is_some(),
            allowed.contains(&"--count"),
        ),
        (
            "--length-mm",
            args.length_mm.is_some(),
            allowed.contains(&"--length-mm"),
        ),
        ("--max-mm", args.max_mm.is_some(), !is_slope),
        ("--resolution-mm", args.resolution_mm.is_some(), !is_slope),
        ("--max-deg", args.max_deg.is_some(), is_slope),
        ("--resolution-deg", args.resolution_deg.is_some(), is_slope),
    ] {
        if given && !applies {
            let hint = match (flag, kind) {
                ("--width-mm", ObstacleArg::Trench) => {
                    " (a trench's width is what is searched: bound it with --max-mm)"
                }
                _ => "",
            };
            return Err(bad_input(format!(
                "{flag} does not apply to --obstacle {kind_name}{hint}"
            )));
        }
    }
    let kind = match kind {
        ObstacleArg::StepUp => ObstacleKind::StepUp,
        ObstacleArg::StepDown => ObstacleKind::StepDown,
        ObstacleArg::Wall => ObstacleKind::Wall {
            width: mm(args.width_mm, DEFAULT_WALL_WIDTH),
        },
        ObstacleArg::Trench => ObstacleKind::Trench {
            depth: mm(args.depth_mm, DEFAULT_TRENCH_DEPTH),
        },
        ObstacleArg::Stairs => ObstacleKind::Stairs {
            run: mm(args.run_mm, DEFAULT_STAIR_RUN),
            count: args.count.unwrap_or(DEFAULT_STAIR_COUNT),
        },
        ObstacleArg::Slope => ObstacleKind::Slope {
            length: mm(args.length_mm, DEFAULT_SLOPE_LENGTH),
        },
    };
    let mut request = SearchRequest::for_kind(&kind);
    if is_slope {
        if let Some(max) = args.max_deg {
            request.max = max.to_radians();
        }
        if let Some(resolution) = args.resolution_deg {
            request.resolution = resolution.to_radians();
        }
    } else {
        if let Some(max) = args.max_mm {
            request.max = max / MM;
        }
        if let Some(resolution) = args.resolution_mm {
            request.resolution = resolution / MM;
        }
    }
    request.every_schedule = args.every_schedule;
    if request.max < request.resolution {
        let (max, resolution) = if is_slope {
            ("--max-deg", "--resolution-deg")
        } else {
            ("--max-mm", "--resolution-mm")
        };
        return Err(bad_input(format!(
            "{max} must be at least {resolution} (the smallest size tried)"
        )));
    }
    Ok((kind, request))
}

/// `atv capability --obstacle KIND`.
fn run_obstacle(
    source: &VehicleSource,
    args: &CapabilityArgs,
    kind: ObstacleArg,
) -> Result<String, Failure> {
    let (kind, request) = obstacle_request(args, kind)?;
    let loaded = source.load()?;
    let found =
        obstacle_capability(&loaded.vehicle, &kind, &request).map_err(|error| match error {
            ObstacleCapabilityError::BadRequest { .. }
            | ObstacleCapabilityError::Terrain { .. } => bad_input(error),
            other => internal(other),
        })?;
    let record = ObstacleCapabilityRecord::new(&found);
    match args.format {
        RowsFormat::Json => json(&record),
        RowsFormat::Csv => Ok(obstacle_csv(&record)),
        RowsFormat::Table => Ok(obstacle_table(&record)),
    }
}

/// A number in file units as typed: up to 9 decimals, trailing zeros dropped.
fn typed(value: f64) -> String {
    let text = format!("{value:.9}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn obstacle_table(record: &ObstacleCapabilityRecord) -> String {
    let unit = record.unit;
    let mut fixed: Vec<String> = record
        .fixed
        .iter()
        .map(|(key, value)| format!("{key} {}", typed(*value)))
        .collect();
    if let Some(count) = record.count {
        fixed.push(format!("count {count}"));
    }
    let mut out = format!(
        "Largest {} the crossing simulation gets the vehicle over{}: the obstacle at 1000 mm, \
         {} mm steps of travel, sizes every {} {unit} up to {} {unit}\n\n",
        record.obstacle,
        if fixed.is_empty() {
            String::new()
        } else {
            format!(" ({})", fixed.join(", "))
        },
        typed(record.step_mm),
        typed(record.resolution),
        typed(record.max),
    );
    let size_key = record.with_pitch.size_key;
    let mut table = Table::new([
        "pitch adjustment".to_string(),
        "schedule".to_string(),
        format!("crosses {}", size_key.replace('_', " ")),
        format!("fails {unit}"),
        "limiting event (leading edge at mm)".to_string(),
    ]);
    let row = |label: &str, r: &ObstacleReachRecord| {
        let crosses = match (r.outcome, r.size) {
            ("all_cross", Some(size)) => format!("≥ {} (the largest tried)", typed(size)),
            (_, Some(size)) => typed(size),
            ("outdone", _) => match r.first_failing {
                Some(needed) => format!("< {} (not the best)", typed(needed)),
                None => "not tried (the best crosses the largest)".to_string(),
            },
            _ => "none (the smallest tried fails)".to_string(),
        };
        let event = match (&r.limiting_event, r.limiting_position_mm) {
            (Some(event), Some(at)) => format!("{event} (at {at:.0})"),
            (Some(event), None) => event.clone(),
            _ => "-".to_string(),
        };
        vec![
            label.to_string(),
            r.schedule.clone(),
            crosses,
            r.first_failing.map_or_else(|| "-".to_string(), typed),
            event,
        ]
    };
    table.row(row("with", &record.with_pitch));
    table.row(row("without", &record.without_pitch));
    out.push_str(&table.render());
    out.push_str("\nwith pitch adjustment, every schedule tried:\n");
    let mut candidates = Table::new([
        "schedule".to_string(),
        format!("crosses {}", size_key.replace('_', " ")),
        format!("fails {unit}"),
        "crossings simulated".to_string(),
    ]);
    for c in &record.with_pitch_candidates {
        let cells = row("", c);
        candidates.row([
            cells[1].clone(),
            cells[2].clone(),
            cells[3].clone(),
            c.simulations.to_string(),
        ]);
    }
    out.push_str(&candidates.render());
    if let Some(again) = [&record.with_pitch, &record.without_pitch]
        .iter()
        .find_map(|r| r.crosses_again)
    {
        out.push_str(&format!(
            "\nnote: the scan crossed again at {} {unit} above a failing size: crossing is not \
             monotone in the size there, and the answer is the lower bracket\n",
            typed(again)
        ));
    }
    out
}

/// A CSV cell: quoted when it holds a comma, a quote or a line break.
fn cell(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

fn obstacle_csv(record: &ObstacleCapabilityRecord) -> String {
    let key = record.with_pitch.size_key;
    let failing = format!("first_failing_{key}");
    let header = [
        "pitch_adjustment",
        "schedule",
        "outcome",
        key,
        failing.as_str(),
        "limiting_position_mm",
        "limiting_event",
    ];
    let number = |value: Option<f64>| value.map_or_else(String::new, typed);
    let row = |label: &str, r: &ObstacleReachRecord| {
        vec![
            label.to_string(),
            cell(&r.schedule),
            r.outcome.to_string(),
            number(r.size),
            number(r.first_failing),
            number(r.limiting_position_mm),
            cell(r.limiting_event.as_deref().unwrap_or("")),
        ]
    };
    let mut rows = vec![
        row("with", &record.with_pitch),
        row("without", &record.without_pitch),
    ];
    rows.extend(
        record
            .with_pitch_candidates
            .iter()
            .map(|c| row("candidate", c)),
    );
    csv(&header, rows)
}

fn bad_input_or_internal(error: CapabilityError, wall_mm: f64) -> Failure {
    match error {
        CapabilityError::NotClimbable { .. } => {
            bad_input(format!("--wall-height-mm {wall_mm}: {error}"))
        }
        other => failure(other),
    }
}
