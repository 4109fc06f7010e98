//! `atv pressure`: track–ground pressure under each unit at rest (Figures 7 and 21).

use atv_contact::PressureModel;
use atv_dynamics::StaticSolver;
use atv_records::PressureRecord;
use clap::{Args, ValueEnum};

use crate::failure::{Failure, bad_input};
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::VehicleSource;
use crate::strokes::{StrokeArgs, solve_failure};

/// Which pressure laws to print.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum ModelChoice {
    /// Linear distribution (eq 38-39).
    Linear,
    /// The paper's quadratic distribution (eq 40-41).
    Quadratic,
    /// Both.
    #[default]
    Both,
}

/// `atv pressure --stroke-change-mm D`.
#[derive(Debug, Args)]
#[command(after_help = "\
The vehicle at rest at the given strokes; for each unit's track (one side), the grounded
wheels' positions and loads and the pressure p(x) along the contact, x from the contact
midpoint (positive forward), in kPa. Both laws carry the side's force and moment exactly;
either can go below zero where the load is very uneven (the quadratic one just before a
wheel lifts off): the minimum and where it is are reported, negative values are printed
as they are, never clipped.

Units are listed front to back, joints too (joint k joins unit k to unit k + 1). Each unit
carries the chain's keys (name, mass_kg, pitch_deg, centre_of_mass_mm; each wheel's
centre_mm, load_n, state; points [x, z] in mm in the ground frame of the solve) with its
pressure; joints carry the chain's joint keys. A two-unit vehicle also gets its strokes and
pitches at the top level (front_stroke_change_mm, eta1_deg, …).

Strokes: --stroke-change-mm sets every cylinder; --cylinder-stroke-changes-mm A,B,… sets
each in chain order (joint 1 front, joint 1 rear, joint 2 front, …); a two-unit vehicle
also takes --front-stroke-change-mm with --rear-stroke-change-mm.")]
pub struct PressureArgs {
    #[command(flatten)]
    strokes: StrokeArgs,

    /// Pressure law(s).
    #[arg(long, value_enum, default_value_t)]
    model: ModelChoice,

    /// Samples along each contact.
    #[arg(long, default_value_t = 201, allow_hyphen_values = true)]
    points: usize,

    /// Output format (csv: one row per sample and per wheel).
    #[arg(long, value_enum, default_value_t)]
    format: RowsFormat,
}

fn table(report: &PressureRecord) -> String {
    let mut out = match &report.two_unit {
        Some(two) => format!(
            "Pressure at rest, stroke change {:+.3} / {:+.3} mm: eta1 {:.3}°, eta2 {:.3}°\n",
            two.front_stroke_change_mm, two.rear_stroke_change_mm, two.eta1_deg, two.eta2_deg
        ),
        None => format!(
            "Pressure at rest, stroke changes {} mm (chain order): pitch {}\n",
            report
                .stroke_changes_mm
                .iter()
                .map(|c| format!("{c:+.3}"))
                .collect::<Vec<_>>()
                .join(" / "),
            report
                .units
                .iter()
                .map(|u| format!("{} {:.3}°", u.unit, u.head.pitch_deg))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    for unit in &report.units {
        out.push_str(&format!(
            "\n{} track: contact {:.2} mm, {:.1} N\n",
            unit.unit, unit.contact_length_mm, unit.wheel_force_n
        ));
        let mut wheels = Table::new(["wheel", "state", "x_mm", "load_n"]);
        for w in &unit.wheels {
            wheels.row([
                w.wheel.to_string(),
                w.chain.state.to_string(),
                fixed(w.x_mm, 2),
                fixed(w.chain.load_n, 1),
            ]);
        }
        out.push_str(&wheels.render());
        if unit.distributions.is_empty() {
            out.push_str("  no wheel on the ground: the unit is carried by its joints\n");
            continue;
        }
        let mut summary = Table::new(["law", "min kPa", "at x mm", "negative"]);
        for d in &unit.distributions {
            summary.row([
                d.model.to_string(),
                fixed(d.min_pressure_kpa, 3),
                fixed(d.min_at_x_mm, 2),
                if d.goes_negative { "yes" } else { "no" }.to_string(),
            ]);
        }
        out.push_str(&summary.render());
        let mut header = vec!["x_mm".to_string()];
        header.extend(
            unit.distributions
                .iter()
                .map(|d| format!("{}_kpa", d.model)),
        );
        let mut samples = Table::new(header);
        let count = unit.distributions[0].samples.len();
        let stride = (count / 10).max(1);
        for i in (0..count).step_by(stride) {
            let mut row = vec![fixed(unit.distributions[0].samples[i].x_mm, 2)];
            row.extend(
                unit.distributions
                    .iter()
                    .map(|d| fixed(d.samples[i].pressure_kpa, 3)),
            );
            samples.row(row);
        }
        out.push_str(&samples.render());
    }
    out
}

fn csv_rows(report: &PressureRecord) -> String {
    let mut rows = Vec::new();
    for unit in &report.units {
        for w in &unit.wheels {
            rows.push(vec![
                unit.unit.clone(),
                "wheel".into(),
                fixed(w.x_mm, 4),
                String::new(),
                fixed(w.chain.load_n, 4),
            ]);
        }
        for d in &unit.distributions {
            for s in &d.samples {
                rows.push(vec![
                    unit.unit.clone(),
                    d.model.into(),
                    fixed(s.x_mm, 4),
                    fixed(s.pressure_kpa, 6),
                    String::new(),
                ]);
            }
        }
    }
    csv(&["unit", "series", "x_mm", "pressure_kpa", "load_n"], rows)
}

/// Runs `atv pressure`.
pub fn run(source: &VehicleSource, args: &PressureArgs) -> Result<String, Failure> {
    if !(2..=100_000).contains(&args.points) {
        return Err(bad_input(format!(
            "--points {}: must be between 2 and 100000",
            args.points
        )));
    }
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let attitude = StaticSolver::new(vehicle)
        .solve(&args.strokes.changes(vehicle)?)
        .map_err(|error| solve_failure(error, args.strokes.flag()))?;
    let models: &[PressureModel] = match args.model {
        ModelChoice::Linear => &[PressureModel::Linear],
        ModelChoice::Quadratic => &[PressureModel::Quadratic],
        ModelChoice::Both => &[PressureModel::Linear, PressureModel::Quadratic],
    };
    let report = PressureRecord::new(vehicle, &attitude, models, args.points);
    match args.format {
        RowsFormat::Json => json(&report),
        RowsFormat::Csv => Ok(csv_rows(&report)),
        RowsFormat::Table => Ok(table(&report)),
    }
}
