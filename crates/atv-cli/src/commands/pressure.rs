//! `atv pressure`: track–ground pressure under each unit at rest (Figures 7 and 21).

use atv_contact::{Pressure, PressureModel};
use atv_dynamics::{StaticAttitude, StaticSolver, UnitAttitude};
use atv_vehicle::Vehicle;
use clap::{Args, ValueEnum};
use serde::Serialize;

use crate::chain::{self, ChainJoint, ChainUnitHead, ChainWheel, display_name};
use crate::failure::{Failure, bad_input};
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::VehicleSource;
use crate::strokes::{StrokeArgs, solve_failure};

const MM: f64 = 1e3;
const KPA: f64 = 1e-3;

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

#[derive(Serialize)]
struct WheelReport {
    wheel: usize,
    /// From the contact midpoint, forward positive.
    x_mm: f64,
    /// The chain's keys: `centre_mm` [x, z] in the ground frame of the solve, `load_n`,
    /// `state`.
    #[serde(flatten)]
    chain: ChainWheel,
}

#[derive(Serialize)]
struct SampleReport {
    x_mm: f64,
    pressure_kpa: f64,
}

#[derive(Serialize)]
struct DistributionReport {
    model: &'static str,
    min_pressure_kpa: f64,
    min_at_x_mm: f64,
    goes_negative: bool,
    force_n: f64,
    moment_n_m: f64,
    samples: Vec<SampleReport>,
}

/// One unit: the chain's unit keys (`name`, `mass_kg`, `pitch_deg`, `centre_of_mass_mm`, and
/// per wheel `centre_mm`, `load_n`, `state`; see [`crate::chain`]) and its track's pressure.
#[derive(Serialize)]
struct UnitReport {
    unit: String,
    #[serde(flatten)]
    head: ChainUnitHead,
    contact_length_mm: f64,
    wheel_force_n: f64,
    wheels: Vec<WheelReport>,
    /// Empty when no wheel is on the ground (a lone wheel spreads its load over one wheel
    /// spacing).
    distributions: Vec<DistributionReport>,
}

/// A two-unit vehicle's strokes and pitches at the top level (scripts read them).
#[derive(Serialize)]
struct TwoUnitKeys {
    front_stroke_change_mm: f64,
    rear_stroke_change_mm: f64,
    eta1_deg: f64,
    eta2_deg: f64,
}

#[derive(Serialize)]
struct PressureReport {
    #[serde(flatten)]
    two_unit: Option<TwoUnitKeys>,
    /// Every cylinder, chain order, as given.
    stroke_changes_mm: Vec<f64>,
    units: Vec<UnitReport>,
    joints: Vec<ChainJoint>,
}

fn model_name(model: PressureModel) -> &'static str {
    match model {
        PressureModel::Linear => "linear",
        PressureModel::Quadratic => "quadratic",
    }
}

fn unit_report(
    vehicle: &Vehicle,
    index: usize,
    unit: &UnitAttitude,
    width: f64,
    models: &[PressureModel],
    points: usize,
) -> UnitReport {
    let grounded = unit.grounded_wheels();
    let middle = match (grounded.first(), grounded.last()) {
        (Some(first), Some(last)) => 0.5 * (first.0 + last.0),
        _ => 0.0,
    };
    let distributions = models
        .iter()
        .filter_map(|&model| {
            let patch = vehicle.units()[index].pivot_pitch();
            Pressure::from_grounded(model, width, &grounded, patch).ok()
        })
        .map(|p| {
            let (x, minimum) = p.minimum();
            DistributionReport {
                model: model_name(p.model),
                min_pressure_kpa: minimum * KPA,
                min_at_x_mm: x * MM,
                goes_negative: p.goes_negative(),
                force_n: p.force(),
                moment_n_m: p.moment(),
                samples: p
                    .samples(points)
                    .into_iter()
                    .map(|(x, value)| SampleReport {
                        x_mm: x * MM,
                        pressure_kpa: value * KPA,
                    })
                    .collect(),
            }
        })
        .collect();
    UnitReport {
        unit: display_name(vehicle, index),
        head: chain::unit_head(vehicle, index, unit),
        contact_length_mm: unit.contact_length * MM,
        wheel_force_n: unit.track_load,
        wheels: unit
            .wheels
            .iter()
            .enumerate()
            .map(|(index, w)| WheelReport {
                wheel: index + 1,
                x_mm: (w.centre.x - middle) * MM,
                chain: chain::wheel(w),
            })
            .collect(),
        distributions,
    }
}

fn table(report: &PressureReport) -> String {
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

fn csv_rows(report: &PressureReport) -> String {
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

/// The report for an attitude solved at `changes_mm` (echoed as given).
fn report(
    vehicle: &Vehicle,
    changes_mm: &[f64],
    attitude: &StaticAttitude,
    models: &[PressureModel],
    points: usize,
) -> PressureReport {
    let width = vehicle.track().width;
    PressureReport {
        two_unit: (vehicle.unit_count() == 2).then(|| TwoUnitKeys {
            front_stroke_change_mm: changes_mm[0],
            rear_stroke_change_mm: changes_mm[1],
            eta1_deg: attitude.units[0].pitch.to_degrees(),
            eta2_deg: attitude.units[1].pitch.to_degrees(),
        }),
        stroke_changes_mm: changes_mm.to_vec(),
        units: attitude
            .units
            .iter()
            .enumerate()
            .map(|(index, unit)| unit_report(vehicle, index, unit, width, models, points))
            .collect(),
        joints: chain::joints(&attitude.joints),
    }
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
    let changes_mm = args.strokes.changes_mm(vehicle)?;
    let attitude = StaticSolver::new(vehicle)
        .solve(&args.strokes.changes(vehicle)?)
        .map_err(|error| solve_failure(error, args.strokes.flag()))?;
    let models: &[PressureModel] = match args.model {
        ModelChoice::Linear => &[PressureModel::Linear],
        ModelChoice::Quadratic => &[PressureModel::Quadratic],
        ModelChoice::Both => &[PressureModel::Linear, PressureModel::Quadratic],
    };
    let report = report(vehicle, &changes_mm, &attitude, models, args.points);
    match args.format {
        RowsFormat::Json => json(&report),
        RowsFormat::Csv => Ok(csv_rows(&report)),
        RowsFormat::Table => Ok(table(&report)),
    }
}
