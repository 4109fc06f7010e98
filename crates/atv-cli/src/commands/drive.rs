//! `atv drive`: traction split and joint forces at a steady speed and acceleration
//! (Sections 5.1–5.2, Figures 22–27).

use atv_contact::PressureModel;
use atv_dynamics::drive::{
    acceleration_sweep, coupling_sign_changes, stroke_change_for_front_pitch,
    stroke_change_for_relative_pitch,
};
use atv_dynamics::{DriveCondition, DriveError, DriveMode, DriveState, SolveError, solve_drive};
use atv_vehicle::Vehicle;
use clap::{Args, ValueEnum};
use serde::Serialize;

use crate::failure::{Failure, bad_input, internal};
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::VehicleSource;

const MM: f64 = 1e3;
const KPA: f64 = 1e-3;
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
Both sprockets turn at the same speed, so both tracks share one slip i = 1 - v/(r_d w);
the ground balance (traction = external resistance + m a) fixes it. Each track's
Janosi-Wong traction comes from its pressure distribution; what one unit's traction cannot
do, the joint carries: coupling_force_x_n < 0 means the front unit pulls the rear, > 0 the
rear pushes the front. load_nonuniformity is log10(q_1 / q_n), first over last wheel.

Active mode takes one of --stroke-change-mm D, --eta1-deg X (the stroke that gives front-unit
pitch X at rest, as the paper's Section 5.1 reads it) or --relative-pitch-deg X (the stroke
that gives inter-unit angle eta1 - eta2 = X, as Section 5.2 reads it); default stroke 0.

With --accel-from/--accel-to/--accel-step, one row per acceleration, and where
coupling_force_x_n changes sign (refined to 1e-4 m/s2): in the JSON and table output, and
on stderr for CSV.")]
pub struct DriveArgs {
    /// Front-unit speed, m/s.
    #[arg(
        long,
        value_name = "M_S",
        default_value_t = 3.0,
        allow_negative_numbers = true
    )]
    speed_m_s: f64,

    /// Longitudinal acceleration, m/s² (< 0 brakes).
    #[arg(
        long = "accel-m-s2",
        value_name = "M_S2",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    accel_m_s2: f64,

    /// Pitch-mechanism mode.
    #[arg(long, value_enum, default_value_t)]
    mode: ModeChoice,

    /// Active mode: stroke change of both cylinders, mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true, conflicts_with_all = ["eta1_deg", "relative_pitch_deg"])]
    stroke_change_mm: Option<f64>,

    /// Active mode: the stroke giving this front-unit pitch at rest, degrees.
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        conflicts_with = "relative_pitch_deg"
    )]
    eta1_deg: Option<f64>,

    /// Active mode: the stroke giving this inter-unit angle eta1 - eta2, degrees.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    relative_pitch_deg: Option<f64>,

    /// Pressure law under the tracks.
    #[arg(long, value_enum, default_value_t)]
    pressure: PressureChoice,

    /// Sweep accelerations from this value, m/s² (with --accel-to and --accel-step).
    #[arg(long, value_name = "M_S2", allow_negative_numbers = true, requires_all = ["accel_to", "accel_step"])]
    accel_from: Option<f64>,

    /// Sweep accelerations up to this value, m/s².
    #[arg(long, value_name = "M_S2", allow_negative_numbers = true, requires_all = ["accel_from", "accel_step"])]
    accel_to: Option<f64>,

    /// Sweep step, m/s².
    #[arg(long, value_name = "M_S2", allow_negative_numbers = true, requires_all = ["accel_from", "accel_to"])]
    accel_step: Option<f64>,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,
}

#[derive(Serialize)]
struct PerTrack {
    front: f64,
    rear: f64,
}

#[derive(Serialize)]
struct Nonuniformity {
    front_log10: Option<f64>,
    rear_log10: Option<f64>,
}

#[derive(Serialize)]
struct DriveReport {
    mode: &'static str,
    pressure: &'static str,
    speed_m_s: f64,
    accel_m_s2: f64,
    front_stroke_change_mm: f64,
    rear_stroke_change_mm: f64,
    eta_a1_deg: f64,
    eta_a2_deg: f64,
    eta1_deg: f64,
    eta2_deg: f64,
    link_angle_deg: f64,
    slip: f64,
    slip_percent: f64,
    sprocket_speed_rad_s: f64,
    sprocket_accel_rad_s2: f64,
    traction_n: PerTrack,
    external_resistance_n: PerTrack,
    track_load_n: PerTrack,
    coupling_force_x_n: f64,
    coupling_force_z_n: f64,
    pitch_moment_front_n_m: f64,
    pitch_moment_rear_n_m: f64,
    load_nonuniformity: Nonuniformity,
    sprocket_torque_n_m: PerTrack,
    min_pressure_kpa: PerTrack,
    wheel_loads_front_n: Vec<f64>,
    wheel_loads_rear_n: Vec<f64>,
    link_balance_n_m: f64,
    ground_balance_n: f64,
}

#[derive(Serialize)]
struct SweepReport {
    mode: &'static str,
    pressure: &'static str,
    speed_m_s: f64,
    coupling_force_x_sign_changes_m_s2: Vec<f64>,
    rows: Vec<DriveReport>,
}

fn pressure_name(model: PressureModel) -> &'static str {
    match model {
        PressureModel::Linear => "linear",
        PressureModel::Quadratic => "quadratic",
    }
}

fn report(state: &DriveState) -> DriveReport {
    let track = |f: &dyn Fn(usize) -> f64| PerTrack {
        front: f(0),
        rear: f(1),
    };
    DriveReport {
        mode: state.mode.name(),
        pressure: pressure_name(state.condition.pressure),
        speed_m_s: state.condition.speed,
        accel_m_s2: state.condition.acceleration,
        front_stroke_change_mm: state.stroke_changes[0] * MM,
        rear_stroke_change_mm: state.stroke_changes[1] * MM,
        eta_a1_deg: state.mechanism_angles[0].to_degrees(),
        eta_a2_deg: state.mechanism_angles[1].to_degrees(),
        eta1_deg: state.front_pitch().to_degrees(),
        eta2_deg: state.rear_pitch().to_degrees(),
        link_angle_deg: state.link_angle.to_degrees(),
        slip: state.slip,
        slip_percent: 100.0 * state.slip,
        sprocket_speed_rad_s: state.sprocket_speed,
        sprocket_accel_rad_s2: state.sprocket_acceleration,
        traction_n: track(&|u| state.tracks[u].traction),
        external_resistance_n: track(&|u| state.tracks[u].external_resistance),
        track_load_n: track(&|u| state.tracks[u].wheel_force),
        coupling_force_x_n: state.coupling_force_x,
        coupling_force_z_n: state.coupling_force_z,
        pitch_moment_front_n_m: state.pitch_moment_front,
        pitch_moment_rear_n_m: state.pitch_moment_rear,
        load_nonuniformity: Nonuniformity {
            front_log10: state.tracks[0].load_nonuniformity,
            rear_log10: state.tracks[1].load_nonuniformity,
        },
        sprocket_torque_n_m: track(&|u| state.tracks[u].sprocket_torque),
        min_pressure_kpa: track(&|u| {
            state.tracks[u]
                .pressure
                .map_or(f64::NAN, |p| p.minimum().1 * KPA)
        }),
        wheel_loads_front_n: state.units[0].wheels.iter().map(|w| w.load).collect(),
        wheel_loads_rear_n: state.units[1].wheels.iter().map(|w| w.load).collect(),
        link_balance_n_m: state.link_balance,
        ground_balance_n: state.ground_balance,
    }
}

const CSV_HEADER: [&str; 19] = [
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

fn csv_row(r: &DriveReport) -> Vec<String> {
    let optional = |v: Option<f64>| v.map_or_else(String::new, |v| fixed(v, 6));
    let finite = |v: f64| {
        if v.is_finite() {
            fixed(v, 6)
        } else {
            String::new()
        }
    };
    vec![
        fixed(r.accel_m_s2, 6),
        fixed(r.slip, 8),
        fixed(r.sprocket_speed_rad_s, 6),
        fixed(r.eta1_deg, 6),
        fixed(r.eta2_deg, 6),
        fixed(r.link_angle_deg, 6),
        fixed(r.traction_n.front, 6),
        fixed(r.traction_n.rear, 6),
        fixed(r.coupling_force_x_n, 6),
        fixed(r.coupling_force_z_n, 6),
        fixed(r.pitch_moment_front_n_m, 6),
        fixed(r.pitch_moment_rear_n_m, 6),
        optional(r.load_nonuniformity.front_log10),
        optional(r.load_nonuniformity.rear_log10),
        fixed(r.sprocket_torque_n_m.front, 6),
        fixed(r.sprocket_torque_n_m.rear, 6),
        finite(r.min_pressure_kpa.front),
        finite(r.min_pressure_kpa.rear),
        fixed(
            2.0 * (r.external_resistance_n.front + r.external_resistance_n.rear),
            6,
        ),
    ]
}

fn table(r: &DriveReport) -> String {
    let mut out = format!(
        "{} mode, {} pressure, v = {:.3} m/s, a = {:+.3} m/s², stroke change {:+.3} / {:+.3} mm\n\n",
        r.mode,
        r.pressure,
        r.speed_m_s,
        r.accel_m_s2,
        r.front_stroke_change_mm,
        r.rear_stroke_change_mm
    );
    let mut main = Table::new(["quantity", "value"]);
    let q = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:+.3}"));
    for (name, value) in [
        (
            "eta1 / eta2",
            format!("{:.3}° / {:.3}°", r.eta1_deg, r.eta2_deg),
        ),
        ("slip", format!("{:.4} %", r.slip_percent)),
        (
            "sprocket speed",
            format!("{:.4} rad/s", r.sprocket_speed_rad_s),
        ),
        (
            "traction per track, front / rear",
            format!("{:.2} / {:.2} N", r.traction_n.front, r.traction_n.rear),
        ),
        (
            "coupling force F_A1x",
            format!(
                "{:+.2} N ({})",
                r.coupling_force_x_n,
                pull_or_push(r.coupling_force_x_n)
            ),
        ),
        (
            "coupling force F_A1z",
            format!("{:+.2} N", r.coupling_force_z_n),
        ),
        (
            "pitch moments M_A1 / M_A2",
            format!(
                "{:.1} / {:.1} N·m",
                r.pitch_moment_front_n_m, r.pitch_moment_rear_n_m
            ),
        ),
        (
            "load non-uniformity Q1 / Q2 (log10)",
            format!(
                "{} / {}",
                q(r.load_nonuniformity.front_log10),
                q(r.load_nonuniformity.rear_log10)
            ),
        ),
        (
            "sprocket torque front / rear",
            format!(
                "{:.2} / {:.2} N·m",
                r.sprocket_torque_n_m.front, r.sprocket_torque_n_m.rear
            ),
        ),
        (
            "min pressure front / rear",
            format!(
                "{:.2} / {:.2} kPa",
                r.min_pressure_kpa.front, r.min_pressure_kpa.rear
            ),
        ),
    ] {
        main.row([name.to_string(), value]);
    }
    out.push_str(&main.render());
    out
}

fn pull_or_push(force: f64) -> &'static str {
    if force < 0.0 {
        "front pulls"
    } else if force > 0.0 {
        "rear pushes"
    } else {
        "no longitudinal force"
    }
}

fn failure(error: DriveError, at: &str) -> Failure {
    match error {
        DriveError::BadCondition { .. }
        | DriveError::Stroke(_)
        | DriveError::TractionLimit { .. } => bad_input(format!("{at}{error}")),
        DriveError::Attitude(SolveError::Stroke(inner)) => bad_input(format!("{at}{inner}")),
        other => internal(anyhow::anyhow!("{at}{other}")),
    }
}

/// The flag behind a drive error, as a message prefix.
fn flag_of(error: &DriveError, args: &DriveArgs) -> &'static str {
    match error {
        DriveError::BadCondition { what } if what.starts_with("speed") => "--speed-m-s: ",
        DriveError::BadCondition { .. } | DriveError::TractionLimit { .. } => "--accel-m-s2: ",
        DriveError::Stroke(_) | DriveError::Attitude(SolveError::Stroke(_))
            if args.stroke_change_mm.is_some() =>
        {
            "--stroke-change-mm: "
        }
        DriveError::Stroke(_) | DriveError::Attitude(SolveError::Stroke(_)) => "--mode: ",
        _ => "",
    }
}

fn mode(vehicle: &Vehicle, args: &DriveArgs) -> Result<DriveMode, Failure> {
    let set = args.stroke_change_mm.is_some()
        || args.eta1_deg.is_some()
        || args.relative_pitch_deg.is_some();
    match args.mode {
        ModeChoice::Locked | ModeChoice::Compliant if set => Err(bad_input(
            "--stroke-change-mm, --eta1-deg and --relative-pitch-deg set the active mode's strokes; \
             drop them or use --mode active",
        )),
        ModeChoice::Locked => Ok(DriveMode::Locked),
        ModeChoice::Compliant => Ok(DriveMode::Compliant),
        ModeChoice::Active => {
            let finite = |flag: &str, v: f64| {
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(bad_input(format!("{flag} {v}: must be a finite number")))
                }
            };
            let change = if let Some(d) = args.stroke_change_mm {
                finite("--stroke-change-mm", d)? / MM
            } else if let Some(eta) = args.eta1_deg {
                stroke_change_for_front_pitch(vehicle, finite("--eta1-deg", eta)?.to_radians())
                    .map_err(|e| failure(e, "--eta1-deg: "))?
            } else if let Some(eta) = args.relative_pitch_deg {
                stroke_change_for_relative_pitch(
                    vehicle,
                    finite("--relative-pitch-deg", eta)?.to_radians(),
                )
                .map_err(|e| failure(e, "--relative-pitch-deg: "))?
            } else {
                0.0
            };
            Ok(DriveMode::Active {
                front_stroke_change: change,
                rear_stroke_change: change,
            })
        }
    }
}

fn accelerations(from: f64, to: f64, step: f64) -> Result<Vec<f64>, Failure> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) || step <= 0.0 || from > to {
        return Err(bad_input(format!(
            "--accel-from {from} --accel-to {to} --accel-step {step}: need finite numbers, from ≤ to, step > 0"
        )));
    }
    let intervals = ((to - from) / step + 1e-9).floor();
    if intervals >= MAX_ACCELERATIONS as f64 {
        return Err(bad_input(format!(
            "--accel-step {step}: {intervals} rows; at most {MAX_ACCELERATIONS}"
        )));
    }
    Ok((0..=intervals as usize)
        .map(|i| ((from + i as f64 * step) * 1e9).round() / 1e9)
        .collect())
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
    let (Some(from), Some(to), Some(step)) = (args.accel_from, args.accel_to, args.accel_step)
    else {
        let condition = DriveCondition {
            speed: args.speed_m_s,
            acceleration: args.accel_m_s2,
            pressure,
        };
        let state = solve_drive(vehicle, mode, condition).map_err(|e| {
            let flag = flag_of(&e, args);
            failure(e, flag)
        })?;
        let report = report(&state);
        return match args.format {
            RowsFormat::Json => json(&report),
            RowsFormat::Csv => Ok(csv(&CSV_HEADER, [csv_row(&report)])),
            RowsFormat::Table => Ok(table(&report)),
        };
    };
    let values = accelerations(from, to, step)?;
    let results = acceleration_sweep(vehicle, mode, args.speed_m_s, pressure, &values);
    let mut sweep = Vec::with_capacity(values.len());
    for (a, result) in values.iter().zip(results) {
        let state = result.map_err(|e| failure(e, &format!("at {a} m/s²: ")))?;
        sweep.push((*a, Ok(state)));
    }
    let changes = coupling_sign_changes(vehicle, mode, args.speed_m_s, pressure, &sweep, 1e-4);
    let rows: Vec<DriveReport> = sweep
        .iter()
        .filter_map(|(_, s)| s.as_ref().ok())
        .map(report)
        .collect();
    let changes_text = if changes.is_empty() {
        "F_A1x keeps its sign over the sweep".to_string()
    } else {
        format!(
            "F_A1x changes sign at a = {} m/s²",
            changes
                .iter()
                .map(|a| format!("{a:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    match args.format {
        RowsFormat::Csv => {
            eprintln!("note: {changes_text}");
            Ok(csv(&CSV_HEADER, rows.iter().map(csv_row)))
        }
        RowsFormat::Json => json(&SweepReport {
            mode: mode.name(),
            pressure: pressure_name(pressure),
            speed_m_s: args.speed_m_s,
            coupling_force_x_sign_changes_m_s2: changes,
            rows,
        }),
        RowsFormat::Table => {
            let mut table = Table::new([
                "accel_m_s2",
                "eta1_deg",
                "eta2_deg",
                "traction_front_n",
                "traction_rear_n",
                "coupling_force_x_n",
                "coupling_force_z_n",
            ]);
            for r in &rows {
                table.row([
                    fixed(r.accel_m_s2, 3),
                    fixed(r.eta1_deg, 3),
                    fixed(r.eta2_deg, 3),
                    fixed(r.traction_n.front, 2),
                    fixed(r.traction_n.rear, 2),
                    fixed(r.coupling_force_x_n, 2),
                    fixed(r.coupling_force_z_n, 2),
                ]);
            }
            Ok(format!("{}\n{changes_text}\n", table.render()))
        }
    }
}
