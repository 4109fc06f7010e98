//! `atv sweep`: the static attitude over a range of stroke changes, one flat row each
//! (the data of the paper's Figures 13-18 and 20).

use atv_dynamics::{StaticAttitude, WheelState, sweep_strokes};
use clap::{Args, ValueEnum};

use crate::commands::attitude::state_name;
use crate::failure::{Failure, bad_input};
use crate::grid::{default_range_mm, stroke_changes_mm};
use crate::source::VehicleSource;
use crate::strokes::solve_failure;

const MM: f64 = 1e3;

/// Output of `atv sweep`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum SweepFormat {
    /// Comma-separated values with a header line (6 decimals).
    #[default]
    Csv,
    /// One JSON object per line, full precision.
    Jsonl,
}

/// `atv sweep --from-mm -50 --to-mm 50 --step-mm 0.5`.
#[derive(Debug, Args)]
#[command(after_help = "\
The same stroke change on both cylinders at every row, solved in parallel, rows in
stroke order. Columns: stroke_change_mm, eta1_deg, eta2_deg, link_angle_deg,
relative_pitch_deg, coupling_force_z_n, pitch moments and capacities, heights, then per
unit (unit1 = front, unit2 = rear) pitch, unloaded wheels, contact length, sprocket /
idler / hitch heights and per wheel (1 = front) load_n, arm_angle_deg and state
(free / spring / stop). Signs as in `atv attitude --help`.")]
pub struct SweepArgs {
    /// First stroke change, mm. Default: full retraction.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    from_mm: Option<f64>,

    /// Last stroke change, mm. Default: full extension.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    to_mm: Option<f64>,

    /// Step, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    step_mm: f64,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SweepFormat,
}

enum Cell {
    Number(f64),
    Count(usize),
    Word(&'static str),
}

/// The flat row of an attitude solved at `change_mm` on both cylinders.
fn row(change_mm: f64, a: &StaticAttitude) -> Vec<(String, Cell)> {
    let capacities = a.capacities();
    let mut cells = vec![
        ("stroke_change_mm".to_string(), Cell::Number(change_mm)),
        (
            "eta_a1_deg".to_string(),
            Cell::Number(a.mechanism.front.mechanism_angle.to_degrees()),
        ),
        (
            "eta_a2_deg".to_string(),
            Cell::Number(a.mechanism.rear.mechanism_angle.to_degrees()),
        ),
        (
            "eta1_deg".to_string(),
            Cell::Number(a.front_pitch().to_degrees()),
        ),
        (
            "eta2_deg".to_string(),
            Cell::Number(a.rear_pitch().to_degrees()),
        ),
        (
            "link_angle_deg".to_string(),
            Cell::Number(a.link_angle.to_degrees()),
        ),
        (
            "relative_pitch_deg".to_string(),
            Cell::Number(a.relative_pitch().to_degrees()),
        ),
        (
            "coupling_force_z_n".to_string(),
            Cell::Number(a.coupling_force_z),
        ),
        (
            "pitch_moment_front_n_m".to_string(),
            Cell::Number(a.pitch_moment_front),
        ),
        (
            "pitch_moment_rear_n_m".to_string(),
            Cell::Number(a.pitch_moment_rear),
        ),
        (
            "capacity_front_n_m".to_string(),
            Cell::Number(capacities[0]),
        ),
        ("capacity_rear_n_m".to_string(), Cell::Number(capacities[1])),
        (
            "lowest_hitch_height_mm".to_string(),
            Cell::Number(a.lowest_hitch_height() * MM),
        ),
        (
            "wall_height_mm".to_string(),
            Cell::Number(a.wall_height() * MM),
        ),
    ];
    for (index, unit) in a.units.iter().enumerate() {
        let prefix = format!("unit{}", index + 1);
        cells.extend([
            (
                format!("{prefix}_pitch_deg"),
                Cell::Number(unit.pitch.to_degrees()),
            ),
            (
                format!("{prefix}_unloaded_wheels"),
                Cell::Count(unit.unloaded_wheels),
            ),
            (
                format!("{prefix}_contact_length_mm"),
                Cell::Number(unit.contact_length * MM),
            ),
            (
                format!("{prefix}_sprocket_height_mm"),
                Cell::Number(unit.sprocket_height() * MM),
            ),
            (
                format!("{prefix}_idler_height_mm"),
                Cell::Number(unit.idler_height() * MM),
            ),
            (
                format!("{prefix}_hitch_height_mm"),
                Cell::Number(unit.hitch_height() * MM),
            ),
        ]);
        for (wheel, w) in unit.wheels.iter().enumerate() {
            let name = format!("{prefix}_wheel{}", wheel + 1);
            let reaction = match w.state {
                WheelState::OnStop { stop_reaction } => stop_reaction,
                _ => 0.0,
            };
            cells.extend([
                (format!("{name}_load_n"), Cell::Number(w.load)),
                (
                    format!("{name}_arm_angle_deg"),
                    Cell::Number(w.arm_angle.to_degrees()),
                ),
                (format!("{name}_state"), Cell::Word(state_name(w.state))),
                (format!("{name}_stop_reaction_n"), Cell::Number(reaction)),
            ]);
        }
    }
    cells
}

fn csv_cell(cell: &Cell) -> String {
    match cell {
        Cell::Number(value) => format!("{value:.6}"),
        Cell::Count(count) => count.to_string(),
        Cell::Word(word) => (*word).to_string(),
    }
}

fn json_cell(cell: &Cell) -> String {
    match cell {
        Cell::Number(value) => serde_json::Value::from(*value).to_string(),
        Cell::Count(count) => count.to_string(),
        Cell::Word(word) => format!("\"{word}\""),
    }
}

/// Runs `atv sweep`.
pub fn run(source: &VehicleSource, args: &SweepArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let (low, high) = default_range_mm(vehicle.joint());
    let from = args.from_mm.unwrap_or(low);
    let to = args.to_mm.unwrap_or(high);
    let changes = stroke_changes_mm(from, to, args.step_mm)?;
    for (flag, value) in [("--from-mm", from), ("--to-mm", to)] {
        if value < low - 1e-9 || value > high + 1e-9 {
            return Err(bad_input(format!(
                "{flag} {value}: outside the stroke-change range both cylinders take, {low} to {high} mm"
            )));
        }
    }
    let points: Vec<(f64, f64)> = changes.iter().map(|&d| (d / MM, d / MM)).collect();
    let results = sweep_strokes(vehicle, &points);
    let mut out = String::new();
    for (index, (result, change_mm)) in results.into_iter().zip(&changes).enumerate() {
        let attitude = result.map_err(|error| solve_failure(error, "--from-mm/--to-mm"))?;
        let cells = row(*change_mm, &attitude);
        match args.format {
            SweepFormat::Csv => {
                if index == 0 {
                    let header: Vec<&str> = cells.iter().map(|(name, _)| name.as_str()).collect();
                    out.push_str(&header.join(","));
                    out.push('\n');
                }
                let values: Vec<String> = cells.iter().map(|(_, cell)| csv_cell(cell)).collect();
                out.push_str(&values.join(","));
                out.push('\n');
            }
            SweepFormat::Jsonl => {
                let fields: Vec<String> = cells
                    .iter()
                    .map(|(name, cell)| format!("\"{name}\":{}", json_cell(cell)))
                    .collect();
                out.push('{');
                out.push_str(&fields.join(","));
                out.push_str("}\n");
            }
        }
    }
    Ok(out)
}
