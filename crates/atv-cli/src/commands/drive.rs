//! `atv drive`: traction split and joint forces at a steady speed and acceleration
//! (Sections 5.1–5.2, Figures 22–27).

use atv_contact::PressureModel;
use atv_dynamics::drive::{
    Condition, acceleration_sweep, coupling_sign_changes, stroke_change_for_relative_pitch,
    stroke_change_for_unit_pitch,
};
use atv_dynamics::{DriveCondition, DriveError, DriveMode, SolveError, solve_drive};
use atv_vehicle::Vehicle;
use clap::{Args, ValueEnum};

use crate::chain::display_name;
use crate::failure::{Failure, bad_input, internal};
use crate::grid::values_by_step;
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::VehicleSource;
use crate::strokes::StrokeArgs;
use atv_numeric::GridError;
use atv_records::drive::{DriveRecord, DriveSweepRecord, DriveTwoUnitAttitude, DriveTwoUnitTracks};

/// More accelerations than this is a mistake in the step.
const MAX_ACCELERATIONS: usize = 100_000;

/// Pitch-mechanism mode while driving.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum ModeChoice {
    /// Cylinders held (set with --stroke-change-mm, --eta1-deg or --relative-pitch-deg).
    #[default]
    Active,
    /// Mechanism locked with no inter-unit angle.
    Locked,
    /// Cylinders floating: no pitch moment at the hitches.
    Compliant,
}

/// Pressure law under the tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum PressureChoice {
    /// Linear (eq 38-39).
    Linear,
    /// The paper's quadratic (eq 40-41).
    #[default]
    Quadratic,
}

/// `atv drive --speed-m-s 3 --accel-m-s2 0 --mode active --eta1-deg 3`.
#[derive(Debug, Args)]
#[command(after_help = "\
Every unit's sprockets turn at the same speed, so every track shares one slip
i = 1 - v/(r_d w); the ground balance (traction = external resistance + m a) fixes it. Each
track's Janosi-Wong traction comes from its pressure distribution; what the traction of the
units ahead of a joint cannot do, the joint carries: its force_x_n < 0 means the units ahead
pull those behind, > 0 those behind push. load_nonuniformity is log10(q_1 / q_n), first over
last wheel of a unit; when an end wheel hangs free it is unbounded and left out of the JSON,
and the unit's not_computed list says why (as for min_pressure_kpa of a unit in the air).

Active mode takes the strokes (--stroke-change-mm D sets every cylinder;
--cylinder-stroke-changes-mm A,B,… each in chain order, joint 1 front, joint 1 rear, …; a
two-unit vehicle also takes --front-stroke-change-mm with --rear-stroke-change-mm), or
--eta1-deg X (the common stroke, every cylinder, that gives the first unit pitch X at rest,
as the paper's Section 5.1 reads it) or --relative-pitch-deg X (the common stroke, every
cylinder, that gives joint 1 the inter-unit angle eta_A1 + eta_A2 = eta1 - eta2 = X, as
Section 5.2 reads it); default stroke 0.

Units are listed front to back, joints too (joint k joins unit k to unit k + 1), in units
and joints; a two-unit vehicle also gets its one joint's and two tracks' keys at the top
level (coupling_force_x_n, traction_n.front, …).

With --accel-from/--accel-to/--accel-step, one row per acceleration, and where each joint's
force_x_n changes sign (refined to 1e-4 m/s2): in the JSON and table output, and on stderr
for CSV.")]
pub struct DriveArgs {
    /// First-unit speed, m/s (> 0, at most 50).
    #[arg(value_parser = crate::flags::SPEED_M_S.parser(),
        long,
        value_name = "M_S",
        default_value_t = 3.0,
        allow_hyphen_values = true
    )]
    speed_m_s: f64,

    /// Longitudinal acceleration, m/s² (< 0 brakes).
    #[arg(value_parser = crate::flags::ACCEL_M_S2.parser(),
        long = "accel-m-s2",
        value_name = "M_S2",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    accel_m_s2: f64,

    /// Pitch-mechanism mode.
    #[arg(long, value_enum, default_value_t)]
    mode: ModeChoice,

    /// Active mode: the cylinders' strokes.
    #[command(flatten)]
    strokes: Option<StrokeArgs>,

    /// Active mode: the common stroke (every cylinder) giving the first unit this pitch at
    /// rest, degrees.
    #[arg(value_parser = crate::flags::PITCH_DEG.parser(),
        long,
        value_name = "DEG",
        allow_hyphen_values = true,
        conflicts_with_all = ["StrokeArgs", "relative_pitch_deg"]
    )]
    eta1_deg: Option<f64>,

    /// Active mode: the common stroke (every cylinder) giving joint 1 this inter-unit angle
    /// eta_A1 + eta_A2 (eta1 - eta2 for two units), degrees.
    #[arg(value_parser = crate::flags::RELATIVE_PITCH_DEG.parser(),
        long,
        value_name = "DEG",
        allow_hyphen_values = true,
        conflicts_with = "StrokeArgs"
    )]
    relative_pitch_deg: Option<f64>,

    /// Pressure law under the tracks.
    #[arg(long, value_enum, default_value_t)]
    pressure: PressureChoice,

    /// Sweep accelerations from this value, m/s² (with --accel-to and --accel-step).
    #[arg(value_parser = crate::flags::ACCEL_M_S2.parser(), long, value_name = "M_S2", allow_hyphen_values = true, requires_all = ["accel_to", "accel_step"])]
    accel_from: Option<f64>,

    /// Sweep accelerations up to this value, m/s².
    #[arg(value_parser = crate::flags::ACCEL_M_S2.parser(), long, value_name = "M_S2", allow_hyphen_values = true, requires_all = ["accel_from", "accel_step"])]
    accel_to: Option<f64>,

    /// Sweep step, m/s².
    #[arg(value_parser = crate::flags::ACCEL_STEP_M_S2.parser(), long, value_name = "M_S2", allow_hyphen_values = true, requires_all = ["accel_from", "accel_to"])]
    accel_step: Option<f64>,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,
}

/// The CSV columns of a two-unit vehicle (today's contract), before the chain columns.
const TWO_UNIT_HEADER: [&str; 19] = [
    "accel_m_s2",
    "slip",
    "sprocket_speed_rad_s",
    "eta1_deg",
    "eta2_deg",
    "link_angle_deg",
    "traction_front_n",
    "traction_rear_n",
    "coupling_force_x_n",
    "coupling_force_z_n",
    "pitch_moment_front_n_m",
    "pitch_moment_rear_n_m",
    "q1_log10",
    "q2_log10",
    "sprocket_torque_front_n_m",
    "sprocket_torque_rear_n_m",
    "min_pressure_front_kpa",
    "min_pressure_rear_kpa",
    "external_resistance_total_n",
];

/// The CSV columns of any other chain, before the chain columns.
const COMMON_HEADER: [&str; 4] = [
    "accel_m_s2",
    "slip",
    "sprocket_speed_rad_s",
    "external_resistance_total_n",
];

/// Per unit u and joint k (1-based), after the leading columns, for every vehicle.
const UNIT_COLUMNS: [&str; 5] = [
    "pitch_deg",
    "traction_n",
    "load_nonuniformity_log10",
    "sprocket_torque_n_m",
    "min_pressure_kpa",
];
const JOINT_COLUMNS: [&str; 5] = [
    "link_angle_deg",
    "force_x_n",
    "force_z_n",
    "pitch_moment_front_n_m",
    "pitch_moment_rear_n_m",
];

fn csv_header(vehicle: &Vehicle) -> Vec<String> {
    let leading: &[&str] = if vehicle.unit_count() == 2 {
        &TWO_UNIT_HEADER
    } else {
        &COMMON_HEADER
    };
    let mut header: Vec<String> = leading.iter().map(|h| h.to_string()).collect();
    for u in 1..=vehicle.unit_count() {
        header.extend(UNIT_COLUMNS.iter().map(|c| format!("unit{u}_{c}")));
    }
    for k in 1..=vehicle.joints().len() {
        header.extend(JOINT_COLUMNS.iter().map(|c| format!("joint{k}_{c}")));
    }
    header
}

fn csv_row(r: &DriveRecord) -> Vec<String> {
    let optional = |v: Option<f64>| v.map_or_else(String::new, |v| fixed(v, 6));
    let external_total = r.total_external_resistance_n;
    let mut row = match (&r.two_unit_attitude, &r.two_unit_tracks) {
        (Some(a), Some(t)) => vec![
            fixed(r.accel_m_s2, 6),
            fixed(r.slip, 8),
            fixed(r.sprocket_speed_rad_s, 6),
            fixed(a.eta1_deg, 6),
            fixed(a.eta2_deg, 6),
            fixed(a.link_angle_deg, 6),
            fixed(t.traction_n.front, 6),
            fixed(t.traction_n.rear, 6),
            fixed(t.coupling_force_x_n, 6),
            fixed(t.coupling_force_z_n, 6),
            fixed(t.pitch_moment_front_n_m, 6),
            fixed(t.pitch_moment_rear_n_m, 6),
            optional(t.load_nonuniformity.front_log10),
            optional(t.load_nonuniformity.rear_log10),
            fixed(t.sprocket_torque_n_m.front, 6),
            fixed(t.sprocket_torque_n_m.rear, 6),
            optional(t.min_pressure_kpa.front),
            optional(t.min_pressure_kpa.rear),
            fixed(external_total, 6),
        ],
        _ => vec![
            fixed(r.accel_m_s2, 6),
            fixed(r.slip, 8),
            fixed(r.sprocket_speed_rad_s, 6),
            fixed(external_total, 6),
        ],
    };
    for u in &r.units {
        row.extend([
            fixed(u.chain.head.pitch_deg, 6),
            fixed(u.traction_n, 6),
            optional(u.load_nonuniformity_log10),
            fixed(u.sprocket_torque_n_m, 6),
            optional(u.min_pressure_kpa),
        ]);
    }
    for j in &r.joints {
        row.extend([
            fixed(j.chain.link_angle_deg, 6),
            fixed(j.chain.force_x_n, 6),
            fixed(j.chain.force_z_n, 6),
            fixed(j.chain.pitch_moment_front_n_m, 6),
            fixed(j.chain.pitch_moment_rear_n_m, 6),
        ]);
    }
    row
}

fn two_unit_table(r: &DriveRecord, a: &DriveTwoUnitAttitude, t: &DriveTwoUnitTracks) -> String {
    let mut out = format!(
        "{} mode, {} pressure, v = {:.3} m/s, a = {:+.3} m/s², stroke change {:+.3} / {:+.3} mm\n\n",
        r.mode,
        r.pressure,
        r.speed_m_s,
        r.accel_m_s2,
        a.front_stroke_change_mm,
        a.rear_stroke_change_mm
    );
    let mut main = Table::new(["quantity", "value"]);
    let q = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:+.3}"));
    for (name, value) in [
        (
            "eta1 / eta2",
            format!("{:.3}° / {:.3}°", a.eta1_deg, a.eta2_deg),
        ),
        ("slip", format!("{:.4} %", r.slip_percent)),
        (
            "sprocket speed",
            format!("{:.4} rad/s", r.sprocket_speed_rad_s),
        ),
        (
            "traction per track, front / rear",
            format!("{:.2} / {:.2} N", t.traction_n.front, t.traction_n.rear),
        ),
        (
            "coupling force F_A1x",
            format!(
                "{:+.2} N ({})",
                t.coupling_force_x_n,
                pull_or_push(t.coupling_force_x_n, "front pulls", "rear pushes")
            ),
        ),
        (
            "coupling force F_A1z",
            format!("{:+.2} N", t.coupling_force_z_n),
        ),
        (
            "pitch moments M_A1 / M_A2",
            format!(
                "{:.1} / {:.1} N·m",
                t.pitch_moment_front_n_m, t.pitch_moment_rear_n_m
            ),
        ),
        (
            "load non-uniformity Q1 / Q2 (log10)",
            format!(
                "{} / {}",
                q(t.load_nonuniformity.front_log10),
                q(t.load_nonuniformity.rear_log10)
            ),
        ),
        (
            "sprocket torque front / rear",
            format!(
                "{:.2} / {:.2} N·m",
                t.sprocket_torque_n_m.front, t.sprocket_torque_n_m.rear
            ),
        ),
        ("min pressure front / rear", {
            let kpa = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.2}"));
            format!(
                "{} / {} kPa",
                kpa(t.min_pressure_kpa.front),
                kpa(t.min_pressure_kpa.rear)
            )
        }),
    ] {
        main.row([name.to_string(), value]);
    }
    out.push_str(&main.render());
    out
}

/// Signed values joined with " / ", for table cells and headlines.
fn joined(values: &[f64], decimals: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:+.decimals$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The table of a chain other than two units: every unit, then every joint, front to back.
fn chain_table(vehicle: &Vehicle, r: &DriveRecord) -> String {
    let mut out = format!(
        "{} mode, {} pressure, v = {:.3} m/s, a = {:+.3} m/s², stroke changes {} mm (chain order)\n\n",
        r.mode,
        r.pressure,
        r.speed_m_s,
        r.accel_m_s2,
        joined(&r.stroke_changes_mm, 3)
    );
    let mut main = Table::new(["quantity", "value"]);
    main.row(["slip".to_string(), format!("{:.4} %", r.slip_percent)]);
    main.row([
        "sprocket speed".to_string(),
        format!("{:.4} rad/s", r.sprocket_speed_rad_s),
    ]);
    out.push_str(&main.render());
    let q = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:+.3}"));
    let mut units = Table::new([
        "unit",
        "pitch",
        "traction N",
        "Q (log10)",
        "sprocket torque N·m",
        "min pressure kPa",
    ]);
    for (index, u) in r.units.iter().enumerate() {
        units.row([
            display_name(vehicle, index),
            format!("{:.3}°", u.chain.head.pitch_deg),
            fixed(u.traction_n, 2),
            q(u.load_nonuniformity_log10),
            fixed(u.sprocket_torque_n_m, 2),
            u.min_pressure_kpa
                .map_or_else(|| "—".to_string(), |p| fixed(p, 2)),
        ]);
    }
    out.push('\n');
    out.push_str(&units.render());
    let mut joints = Table::new([
        "joint",
        "stroke changes mm",
        "relative pitch",
        "F_Ax N",
        "F_Az N",
        "M_A1 / M_A2 N·m",
    ]);
    for (index, j) in r.joints.iter().enumerate() {
        joints.row([
            (index + 1).to_string(),
            format!(
                "{:+.3} / {:+.3}",
                j.chain.front_stroke_change_mm, j.chain.rear_stroke_change_mm
            ),
            format!("{:.3}°", j.chain.relative_pitch_deg),
            format!(
                "{:+.2} ({})",
                j.chain.force_x_n,
                pull_or_push(
                    negligible_as_zero(j.chain.force_x_n),
                    "ahead pull",
                    "behind push"
                )
            ),
            format!("{:+.2}", j.chain.force_z_n),
            format!(
                "{:.1} / {:.1}",
                j.chain.pitch_moment_front_n_m, j.chain.pitch_moment_rear_n_m
            ),
        ]);
    }
    out.push('\n');
    out.push_str(&joints.render());
    out
}

fn table(vehicle: &Vehicle, r: &DriveRecord) -> String {
    match (&r.two_unit_attitude, &r.two_unit_tracks) {
        (Some(a), Some(t)) => two_unit_table(r, a, t),
        _ => chain_table(vehicle, r),
    }
}

/// A joint force within round-off of zero (N) as zero, so that a locked or floating
/// joint's -1e-12 N is not read as a pull.
fn negligible_as_zero(force: f64) -> f64 {
    if force.abs() < 1e-6 { 0.0 } else { force }
}

fn pull_or_push(force: f64, pull: &'static str, push: &'static str) -> &'static str {
    if force < 0.0 {
        pull
    } else if force > 0.0 {
        push
    } else {
        "no longitudinal force"
    }
}

fn failure(error: DriveError, at: &str) -> Failure {
    match error {
        DriveError::BadCondition { .. }
        | DriveError::Stroke(_)
        | DriveError::TractionLimit { .. }
        | DriveError::Overturns { .. } => bad_input(format!("{at}{error}")),
        DriveError::Attitude(SolveError::Stroke(inner)) => bad_input(format!("{at}{inner}")),
        // The strokes put the vehicle through the ground or beyond what its suspension
        // can carry: the user's to change, as in `atv attitude`.
        DriveError::Attitude(
            inner @ (SolveError::BelowGround { .. } | SolveError::CannotStand { .. }),
        ) => bad_input(format!("{at}{inner}")),
        other => internal(anyhow::anyhow!("{at}{other}")),
    }
}

/// The flag behind a drive error, as a message prefix.
fn flag_of(error: &DriveError, args: &DriveArgs) -> String {
    match error {
        DriveError::BadCondition { condition, .. } => match condition {
            Condition::Speed => "--speed-m-s: ",
            Condition::UnitPitch => "--eta1-deg: ",
            Condition::RelativePitch => "--relative-pitch-deg: ",
            _ => "--accel-m-s2: ",
        }
        .to_string(),
        DriveError::TractionLimit { .. } | DriveError::Overturns { .. } => {
            "--accel-m-s2: ".to_string()
        }
        DriveError::Stroke(_)
        | DriveError::Attitude(
            SolveError::Stroke(_) | SolveError::BelowGround { .. } | SolveError::CannotStand { .. },
        ) => match &args.strokes {
            Some(strokes) => format!("{}: ", strokes.flag()),
            None => "--mode: ".to_string(),
        },
        _ => String::new(),
    }
}

fn mode(vehicle: &Vehicle, args: &DriveArgs) -> Result<DriveMode, Failure> {
    let given = match (&args.strokes, args.eta1_deg, args.relative_pitch_deg) {
        (Some(strokes), _, _) => Some(strokes.flag()),
        (None, Some(_), _) => Some("--eta1-deg"),
        (None, None, Some(_)) => Some("--relative-pitch-deg"),
        (None, None, None) => None,
    };
    match (args.mode, given) {
        (ModeChoice::Locked | ModeChoice::Compliant, Some(flag)) => Err(bad_input(format!(
            "{flag}: only the active mode takes strokes (the stroke flags, --eta1-deg, \
             --relative-pitch-deg); drop it or use --mode active"
        ))),
        (ModeChoice::Locked, None) => Ok(DriveMode::Locked),
        (ModeChoice::Compliant, None) => Ok(DriveMode::Compliant),
        (ModeChoice::Active, _) => {
            let finite = |flag: &str, v: f64| {
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(bad_input(format!("{flag} {v}: must be a finite number")))
                }
            };
            if let Some(strokes) = &args.strokes {
                return Ok(DriveMode::Active {
                    stroke_changes: strokes.changes(vehicle)?,
                });
            }
            let change = if let Some(eta) = args.eta1_deg {
                stroke_change_for_unit_pitch(vehicle, 0, finite("--eta1-deg", eta)?.to_radians())
                    .map_err(|e| failure(e, "--eta1-deg: "))?
            } else if let Some(eta) = args.relative_pitch_deg {
                stroke_change_for_relative_pitch(
                    vehicle,
                    0,
                    finite("--relative-pitch-deg", eta)?.to_radians(),
                )
                .map_err(|e| failure(e, "--relative-pitch-deg: "))?
            } else {
                0.0
            };
            Ok(DriveMode::active_common(vehicle, change))
        }
    }
}

/// from, from + step, … up to `to` (m/s²), on the workspace's one grid.
fn accelerations(from: f64, to: f64, step: f64) -> Result<Vec<f64>, Failure> {
    values_by_step(from, to, step, MAX_ACCELERATIONS).map_err(|error| match error {
        GridError::TooManyPoints { intervals, .. } => bad_input(format!(
            "--accel-step {step}: {intervals} rows; at most {MAX_ACCELERATIONS}"
        )),
        _ => bad_input(format!(
            "--accel-from {from} --accel-to {to} --accel-step {step}: need finite numbers, from ≤ to, step > 0"
        )),
    })
}

/// Where each joint's F_Ax changes sign, in words.
fn sign_change_text(changes: &[Vec<f64>]) -> String {
    let list = |changes: &[f64]| {
        changes
            .iter()
            .map(|a| format!("{a:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let [only] = changes {
        return if only.is_empty() {
            "F_A1x keeps its sign over the sweep".to_string()
        } else {
            format!("F_A1x changes sign at a = {} m/s²", list(only))
        };
    }
    changes
        .iter()
        .enumerate()
        .map(|(index, changes)| {
            if changes.is_empty() {
                format!("joint {} F_Ax keeps its sign over the sweep", index + 1)
            } else {
                format!(
                    "joint {} F_Ax changes sign at a = {} m/s²",
                    index + 1,
                    list(changes)
                )
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Runs `atv drive`.
pub fn run(source: &VehicleSource, args: &DriveArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let mode = mode(vehicle, args)?;
    let pressure = match args.pressure {
        PressureChoice::Linear => PressureModel::Linear,
        PressureChoice::Quadratic => PressureModel::Quadratic,
    };
    let header = csv_header(vehicle);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let (Some(from), Some(to), Some(step)) = (args.accel_from, args.accel_to, args.accel_step)
    else {
        let condition = DriveCondition {
            speed: args.speed_m_s,
            acceleration: args.accel_m_s2,
            pressure,
        };
        let state = solve_drive(vehicle, mode, condition).map_err(|e| {
            let flag = flag_of(&e, args);
            failure(e, &flag)
        })?;
        let report = DriveRecord::new(vehicle, &state);
        return match args.format {
            RowsFormat::Json => json(&report),
            RowsFormat::Csv => Ok(csv(&header, [csv_row(&report)])),
            RowsFormat::Table => Ok(table(vehicle, &report)),
        };
    };
    let values = accelerations(from, to, step)?;
    let results = acceleration_sweep(vehicle, &mode, args.speed_m_s, pressure, &values);
    let mut sweep = Vec::with_capacity(values.len());
    for (a, result) in values.iter().zip(results) {
        let state = result.map_err(|e| failure(e, &format!("at {a} m/s²: ")))?;
        sweep.push((*a, Ok(state)));
    }
    let changes: Vec<Vec<f64>> = (0..vehicle.joints().len())
        .map(|joint| {
            coupling_sign_changes(
                vehicle,
                &mode,
                joint,
                args.speed_m_s,
                pressure,
                &sweep,
                1e-4,
            )
        })
        .collect();
    let rows: Vec<DriveRecord> = sweep
        .iter()
        .filter_map(|(_, s)| s.as_ref().ok())
        .map(|s| DriveRecord::new(vehicle, s))
        .collect();
    let changes_text = sign_change_text(&changes);
    match args.format {
        RowsFormat::Csv => {
            crate::failure::note(format!("note: {changes_text}"));
            Ok(csv(&header, rows.iter().map(csv_row)))
        }
        RowsFormat::Json => json(&DriveSweepRecord::new(
            vehicle,
            &mode,
            pressure,
            args.speed_m_s,
            changes,
            rows,
        )),
        RowsFormat::Table => Ok(format!(
            "{}\n{changes_text}\n",
            sweep_table(vehicle, &rows).render()
        )),
    }
}

/// The sweep's rows for people: today's columns for two units, every unit's pitch and
/// traction and every joint's forces otherwise.
fn sweep_table(vehicle: &Vehicle, rows: &[DriveRecord]) -> Table {
    if vehicle.unit_count() == 2 {
        let mut table = Table::new([
            "accel_m_s2",
            "eta1_deg",
            "eta2_deg",
            "traction_front_n",
            "traction_rear_n",
            "coupling_force_x_n",
            "coupling_force_z_n",
        ]);
        for r in rows {
            if let (Some(a), Some(t)) = (&r.two_unit_attitude, &r.two_unit_tracks) {
                table.row([
                    fixed(r.accel_m_s2, 3),
                    fixed(a.eta1_deg, 3),
                    fixed(a.eta2_deg, 3),
                    fixed(t.traction_n.front, 2),
                    fixed(t.traction_n.rear, 2),
                    fixed(t.coupling_force_x_n, 2),
                    fixed(t.coupling_force_z_n, 2),
                ]);
            }
        }
        return table;
    }
    let mut header = vec!["accel_m_s2".to_string()];
    let units = 1..=vehicle.unit_count();
    let joints = 1..=vehicle.joints().len();
    header.extend(units.clone().map(|u| format!("unit{u}_pitch_deg")));
    header.extend(units.map(|u| format!("unit{u}_traction_n")));
    header.extend(joints.clone().map(|k| format!("joint{k}_force_x_n")));
    header.extend(joints.map(|k| format!("joint{k}_force_z_n")));
    let mut table = Table::new(header);
    for r in rows {
        let mut row = vec![fixed(r.accel_m_s2, 3)];
        row.extend(r.units.iter().map(|u| fixed(u.chain.head.pitch_deg, 3)));
        row.extend(r.units.iter().map(|u| fixed(u.traction_n, 2)));
        row.extend(r.joints.iter().map(|j| fixed(j.chain.force_x_n, 2)));
        row.extend(r.joints.iter().map(|j| fixed(j.chain.force_z_n, 2)));
        table.row(row);
    }
    table
}
