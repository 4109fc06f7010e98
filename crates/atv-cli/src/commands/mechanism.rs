//! `atv mechanism`: what the pitch mechanism can reach and hold (paper Section 4.2).

use atv_kinematics::MechanismState;
use atv_records::mechanism::{CURVE_COLUMNS, MechanismCurveRecord, MechanismRecord};
use atv_vehicle::Joint;
use clap::Args;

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

fn curve(
    index: usize,
    joint: &Joint,
    args: &MechanismArgs,
) -> Result<Vec<MechanismCurveRecord>, Failure> {
    let (low, high) = crate::grid::default_range_mm(std::slice::from_ref(joint));
    let from = args.from_mm.unwrap_or(low);
    let to = args.to_mm.unwrap_or(high);
    crate::grid::stroke_changes_mm(from, to, args.step_mm)?
        .into_iter()
        .map(|change_mm| {
            let state = MechanismState::at(joint, index, change_mm / MM, change_mm / MM)
                .map_err(|error| anyhow::anyhow!("--from-mm/--to-mm: {error}"))
                .bad_input()?;
            Ok(MechanismCurveRecord::new(change_mm / MM, &state))
        })
        .collect()
}

fn summary_table(summary: &MechanismRecord) -> String {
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

/// A curve row's cells with the decimals of each column.
fn cells(row: &MechanismCurveRecord) -> Vec<String> {
    row.values()
        .iter()
        .zip(CURVE_DECIMALS)
        .map(|(value, decimals)| fixed(*value, decimals))
        .collect()
}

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
    let mut summary = MechanismRecord::new(args.joint, joint);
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
        (RowsFormat::Csv, Some(rows)) => Ok(csv(&CURVE_COLUMNS, rows.iter().map(cells))),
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
                let mut table = Table::new(CURVE_COLUMNS);
                for row in &rows {
                    table.row(cells(row));
                }
                out.push('\n');
                out.push_str(&table.render());
            }
            Ok(out)
        }
    }
}
