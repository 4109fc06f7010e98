//! `atv mechanism`: what the pitch mechanism can reach and hold (paper Section 4.2).

use atv_kinematics::MechanismState;
use atv_kinematics::mechanism::{CapacityExtreme, mechanism_range};
use atv_vehicle::Joint;
use clap::Args;
use serde::Serialize;

use crate::failure::{BadInput, Failure, bad_input};
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::VehicleSource;

const MM: f64 = 1e3;

/// `atv mechanism [--curve]`.
#[derive(Debug, Args)]
#[command(after_help = "\
The summary gives magnitudes, direction in the name: full retraction pitches the units
nose-up relative to each other (pitch-up, rod-side area), full extension nose-down
(pitch-down, full bore). Capacity ranges run over both cylinders and the stroke half that
produces them, with the cylinder and stroke change where each extreme occurs.

--curve adds one row per stroke change (the same change on both cylinders, > 0 extends):
eta_a1_deg / eta_a2_deg (mechanism angles, nose-up positive), lever arms, and each
cylinder's capacity in the direction that stroke drives, signed nose-up positive
(positive when retracted, negative when extended), as in the paper's Figures 11-12.")]
pub struct MechanismArgs {
    /// Output format (csv prints the curve with --curve, else the summary as one row).
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,

    /// Add the stroke-change curve (Figures 11-12 data).
    #[arg(long)]
    curve: bool,

    /// First stroke change of the curve, mm. Default: full retraction of the shorter range.
    #[arg(value_parser = crate::flags::STROKE_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    from_mm: Option<f64>,

    /// Last stroke change of the curve, mm. Default: full extension of the shorter range.
    #[arg(value_parser = crate::flags::STROKE_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    to_mm: Option<f64>,

    /// Curve step, mm.
    #[arg(value_parser = crate::flags::STEP_MM.parser(),
        long,
        value_name = "MM",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    step_mm: f64,

    /// Which joint, 1-based front to back (joint k joins unit k to unit k + 1).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 1,
        allow_hyphen_values = true
    )]
    joint: usize,
}

#[derive(Serialize)]
struct CurveRow {
    stroke_change_mm: f64,
    front_stroke_mm: f64,
    rear_stroke_mm: f64,
    eta_a1_deg: f64,
    eta_a2_deg: f64,
    relative_pitch_deg: f64,
    lever_arm_front_mm: f64,
    lever_arm_rear_mm: f64,
    capacity_front_n_m: f64,
    capacity_rear_n_m: f64,
}

const CURVE_HEADER: [&str; 10] = [
    "stroke_change_mm",
    "front_stroke_mm",
    "rear_stroke_mm",
    "eta_a1_deg",
    "eta_a2_deg",
    "relative_pitch_deg",
    "lever_arm_front_mm",
    "lever_arm_rear_mm",
    "capacity_front_n_m",
    "capacity_rear_n_m",
];

impl CurveRow {
    fn cells(&self, decimals: [usize; 10]) -> Vec<String> {
        [
            self.stroke_change_mm,
            self.front_stroke_mm,
            self.rear_stroke_mm,
            self.eta_a1_deg,
            self.eta_a2_deg,
            self.relative_pitch_deg,
            self.lever_arm_front_mm,
            self.lever_arm_rear_mm,
            self.capacity_front_n_m,
            self.capacity_rear_n_m,
        ]
        .iter()
        .zip(decimals)
        .map(|(value, decimals)| fixed(*value, decimals))
        .collect()
    }
}

#[derive(Serialize)]
struct Summary {
    /// 1-based joint number.
    joint: usize,
    relative_pitch_full_retraction_deg: f64,
    relative_pitch_full_extension_deg: f64,
    pitch_up_capacity_min_n_m: f64,
    pitch_up_capacity_min_cylinder: String,
    pitch_up_capacity_min_stroke_change_mm: f64,
    pitch_up_capacity_max_n_m: f64,
    pitch_up_capacity_max_cylinder: String,
    pitch_up_capacity_max_stroke_change_mm: f64,
    pitch_down_capacity_min_n_m: f64,
    pitch_down_capacity_min_cylinder: String,
    pitch_down_capacity_min_stroke_change_mm: f64,
    pitch_down_capacity_max_n_m: f64,
    pitch_down_capacity_max_cylinder: String,
    pitch_down_capacity_max_stroke_change_mm: f64,
    pitch_up_cylinder_force_n: f64,
    pitch_down_cylinder_force_n: f64,
    front_stroke_min_mm: f64,
    front_stroke_max_mm: f64,
    rear_stroke_min_mm: f64,
    rear_stroke_max_mm: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    curve: Option<Vec<CurveRow>>,
}

fn summary(number: usize, joint: &Joint) -> Summary {
    let range = mechanism_range(joint);
    let parts = |extreme: CapacityExtreme| {
        (
            extreme.moment,
            extreme.cylinder.to_string(),
            extreme.stroke_change * MM,
        )
    };
    let (up_min, up_min_cyl, up_min_at) = parts(range.pitch_up.min);
    let (up_max, up_max_cyl, up_max_at) = parts(range.pitch_up.max);
    let (down_min, down_min_cyl, down_min_at) = parts(range.pitch_down.min);
    let (down_max, down_max_cyl, down_max_at) = parts(range.pitch_down.max);
    use atv_kinematics::PitchDirection;
    use atv_kinematics::mechanism::cylinder_force;
    Summary {
        joint: number,
        relative_pitch_full_retraction_deg: range.relative_pitch_full_retraction.to_degrees(),
        relative_pitch_full_extension_deg: range.relative_pitch_full_extension.to_degrees(),
        pitch_up_capacity_min_n_m: up_min,
        pitch_up_capacity_min_cylinder: up_min_cyl,
        pitch_up_capacity_min_stroke_change_mm: up_min_at,
        pitch_up_capacity_max_n_m: up_max,
        pitch_up_capacity_max_cylinder: up_max_cyl,
        pitch_up_capacity_max_stroke_change_mm: up_max_at,
        pitch_down_capacity_min_n_m: down_min,
        pitch_down_capacity_min_cylinder: down_min_cyl,
        pitch_down_capacity_min_stroke_change_mm: down_min_at,
        pitch_down_capacity_max_n_m: down_max,
        pitch_down_capacity_max_cylinder: down_max_cyl,
        pitch_down_capacity_max_stroke_change_mm: down_max_at,
        pitch_up_cylinder_force_n: cylinder_force(joint, PitchDirection::Up),
        pitch_down_cylinder_force_n: cylinder_force(joint, PitchDirection::Down),
        front_stroke_min_mm: joint.front_cylinder.stroke_min * MM,
        front_stroke_max_mm: joint.front_cylinder.stroke_max * MM,
        rear_stroke_min_mm: joint.rear_cylinder.stroke_min * MM,
        rear_stroke_max_mm: joint.rear_cylinder.stroke_max * MM,
        curve: None,
    }
}

fn curve(index: usize, joint: &Joint, args: &MechanismArgs) -> Result<Vec<CurveRow>, Failure> {
    let (low, high) = crate::grid::default_range_mm(std::slice::from_ref(joint));
    let from = args.from_mm.unwrap_or(low);
    let to = args.to_mm.unwrap_or(high);
    crate::grid::stroke_changes_mm(from, to, args.step_mm)?
        .into_iter()
        .map(|change_mm| {
            let state = MechanismState::at(joint, index, change_mm / MM, change_mm / MM)
                .map_err(|error| anyhow::anyhow!("--from-mm/--to-mm: {error}"))
                .bad_input()?;
            Ok(CurveRow {
                stroke_change_mm: change_mm,
                front_stroke_mm: state.front.stroke * MM,
                rear_stroke_mm: state.rear.stroke * MM,
                eta_a1_deg: state.front.mechanism_angle.to_degrees(),
                eta_a2_deg: state.rear.mechanism_angle.to_degrees(),
                relative_pitch_deg: state.relative_pitch().to_degrees(),
                lever_arm_front_mm: state.front.lever_arm * MM,
                lever_arm_rear_mm: state.rear.lever_arm * MM,
                capacity_front_n_m: state.front.driven_capacity(),
                capacity_rear_n_m: state.rear.driven_capacity(),
            })
        })
        .collect()
}

fn summary_table(summary: &Summary) -> String {
    let mut table = Table::new(["pitch mechanism", "value", "where"]);
    table.row([
        "relative pitch, full retraction (pitch-up)".to_string(),
        format!("{:.3}°", summary.relative_pitch_full_retraction_deg),
        "both cylinders at stroke_min".to_string(),
    ]);
    table.row([
        "relative pitch, full extension (pitch-down)".to_string(),
        format!("{:.3}°", summary.relative_pitch_full_extension_deg),
        "both cylinders at stroke_max".to_string(),
    ]);
    let at =
        |cylinder: &str, change: f64| format!("{cylinder} cylinder, stroke change {change:+.2} mm");
    for (name, value, cylinder, change) in [
        (
            "pitch-up capacity, min",
            summary.pitch_up_capacity_min_n_m,
            &summary.pitch_up_capacity_min_cylinder,
            summary.pitch_up_capacity_min_stroke_change_mm,
        ),
        (
            "pitch-up capacity, max",
            summary.pitch_up_capacity_max_n_m,
            &summary.pitch_up_capacity_max_cylinder,
            summary.pitch_up_capacity_max_stroke_change_mm,
        ),
        (
            "pitch-down capacity, min",
            summary.pitch_down_capacity_min_n_m,
            &summary.pitch_down_capacity_min_cylinder,
            summary.pitch_down_capacity_min_stroke_change_mm,
        ),
        (
            "pitch-down capacity, max",
            summary.pitch_down_capacity_max_n_m,
            &summary.pitch_down_capacity_max_cylinder,
            summary.pitch_down_capacity_max_stroke_change_mm,
        ),
    ] {
        table.row([
            name.to_string(),
            format!("{value:.2} N·m"),
            at(cylinder, change),
        ]);
    }
    table.row([
        "cylinder force, retracting / extending".to_string(),
        format!(
            "{:.1} / {:.1} N",
            summary.pitch_up_cylinder_force_n, summary.pitch_down_cylinder_force_n
        ),
        "rod-side annulus / full bore".to_string(),
    ]);
    table.render()
}

const CURVE_DECIMALS: [usize; 10] = [3, 3, 3, 4, 4, 4, 3, 3, 2, 2];

/// Runs `atv mechanism`.
pub fn run(source: &VehicleSource, args: &MechanismArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let joints = loaded.vehicle.joints();
    let index = args.joint.wrapping_sub(1);
    let Some(joint) = joints.get(index) else {
        return Err(bad_input(format!(
            "--joint {}: the vehicle has joints 1 to {}",
            args.joint,
            joints.len()
        )));
    };
    let mut summary = summary(args.joint, joint);
    let rows = if args.curve {
        Some(curve(index, joint, args)?)
    } else {
        None
    };
    match (args.format, rows) {
        (RowsFormat::Json, rows) => {
            summary.curve = rows;
            json(&summary)
        }
        (RowsFormat::Csv, Some(rows)) => Ok(csv(
            &CURVE_HEADER,
            rows.iter().map(|row| row.cells(CURVE_DECIMALS)),
        )),
        (RowsFormat::Csv, None) => {
            let value = serde_json::to_value(&summary).map_err(crate::failure::internal)?;
            let object = value.as_object().cloned().unwrap_or_default();
            let header: Vec<&str> = object.keys().map(String::as_str).collect();
            let cells = object
                .values()
                .map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string))
                .collect();
            Ok(csv(&header, [cells]))
        }
        (RowsFormat::Table, rows) => {
            let mut out = summary_table(&summary);
            if let Some(rows) = rows {
                let mut table = Table::new(CURVE_HEADER);
                for row in &rows {
                    table.row(row.cells(CURVE_DECIMALS));
                }
                out.push('\n');
                out.push_str(&table.render());
            }
            Ok(out)
        }
    }
}
