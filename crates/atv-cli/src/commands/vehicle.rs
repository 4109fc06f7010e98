//! `atv vehicle` and `atv vehicle check FILE`.

use std::path::PathBuf;

use anyhow::anyhow;
use atv_dynamics::{DesignSpace, StandOutcome, check_design};
use atv_kinematics::level_attitude;
use atv_records::vehicle::{LevelRecord, LevelUnitRecord, VehicleRecord};
use atv_vehicle::RawVehicle;
use clap::{Args, Subcommand};

use crate::failure::Failure;
use crate::render::{SummaryFormat, Table, fixed, json};
use crate::source::{VehicleSource, read_file};

/// `atv vehicle`: the validated vehicle plus its level geometry.
#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    after_help = "Derived values are for the vehicle standing level: every unit at zero pitch, every \
                  arm at its static angle, cylinders at mid-stroke (the neutral strokes). Units are listed \
                  front to back; a middle unit of a longer chain has a front and a rear hitch."
)]
pub struct VehicleArgs {
    #[command(subcommand)]
    action: Option<VehicleAction>,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SummaryFormat,
}

#[derive(Debug, Subcommand)]
enum VehicleAction {
    /// Validate a vehicle file and list every problem found; exit 0 if valid, 2 if not.
    ///
    /// Schema problems (JSON syntax, unknown, missing or mistyped fields) stop the reading,
    /// so only the first is reported, with its field path and line and column; every
    /// physical problem (negative mass, impossible cylinder, too soft a torsion bar, ...)
    /// is listed, each with its field path, value and what was expected.
    Check {
        /// The vehicle file to check.
        file: PathBuf,
    },
}

/// A cell for an optional value ("—" where the unit has no such hitch).
fn maybe(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "—".to_string(), |v| fixed(v, decimals))
}

fn table(raw: &RawVehicle, derived: &LevelRecord) -> String {
    let mut out = format!("Vehicle: {}\n\n", raw.name);

    let mut header = vec!["unit".to_string()];
    header.extend(derived.units.iter().map(|u| u.name.clone()));
    let mut units = Table::new(header);
    let each = |f: &dyn Fn(&atv_vehicle::RawUnit) -> f64, decimals: usize| -> Vec<String> {
        raw.units.iter().map(|u| fixed(f(u), decimals)).collect()
    };
    let rows: [(&str, Vec<String>); 7] = [
        ("mass_kg", each(&|u| u.mass_kg, 2)),
        ("pitch_inertia_kg_m2", each(&|u| u.pitch_inertia_kg_m2, 3)),
        (
            "road_wheels_per_side",
            each(&|u| f64::from(u.road_wheels_per_side), 0),
        ),
        ("pivot_span_mm", each(&|u| u.pivot_span_mm, 2)),
        ("arm_length_mm", each(&|u| u.suspension.arm_length_mm, 2)),
        (
            "torsion_stiffness_n_m_per_rad",
            each(&|u| u.suspension.torsion_stiffness_n_m_per_rad, 3),
        ),
        (
            "static_arm_angle_deg",
            each(&|u| u.suspension.static_arm_angle_deg, 3),
        ),
    ];
    for (name, cells) in rows {
        let mut row = vec![name.to_string()];
        row.extend(cells);
        units.row(row);
    }
    let two_units = derived.units.len() == 2;
    type Pick = fn(&LevelUnitRecord) -> Option<f64>;
    let mut derived_rows: Vec<(&str, Pick, usize)> = vec![
        ("theta0_deg (derived)", |d| Some(d.theta0_deg), 3),
        ("static_wheel_load_n", |d| Some(d.static_wheel_load_n), 3),
        (
            "level_sprocket_height_mm",
            |d| Some(d.level_sprocket_height_mm),
            2,
        ),
        (
            "level_idler_height_mm",
            |d| Some(d.level_idler_height_mm),
            2,
        ),
    ];
    if two_units {
        derived_rows.push(("level_hitch_height_mm", |d| d.level_hitch_height_mm, 2));
    } else {
        derived_rows.push((
            "level_front_hitch_height_mm",
            |d| d.level_front_hitch_height_mm,
            2,
        ));
        derived_rows.push((
            "level_rear_hitch_height_mm",
            |d| d.level_rear_hitch_height_mm,
            2,
        ));
    }
    derived_rows.push((
        "level_centre_of_mass_height_mm",
        |d| Some(d.level_centre_of_mass_height_mm),
        2,
    ));
    if two_units {
        derived_rows.push((
            "centre_of_mass_to_hitch_mm",
            |d| d.centre_of_mass_to_hitch_mm,
            2,
        ));
    } else {
        derived_rows.push((
            "centre_of_mass_to_front_hitch_mm",
            |d| d.centre_of_mass_to_front_hitch_mm,
            2,
        ));
        derived_rows.push((
            "centre_of_mass_to_rear_hitch_mm",
            |d| d.centre_of_mass_to_rear_hitch_mm,
            2,
        ));
    }
    derived_rows.push((
        "level_contact_length_mm",
        |d| Some(d.level_contact_length_mm),
        2,
    ));
    for (name, pick, decimals) in derived_rows {
        let mut row = vec![name.to_string()];
        row.extend(derived.units.iter().map(|d| maybe(pick(d), decimals)));
        units.row(row);
    }
    out.push_str(&units.render());

    for (index, (joint, neutral)) in raw.joints.iter().zip(&derived.joints).enumerate() {
        let title = if two_units {
            "pitch cylinder".to_string()
        } else {
            format!("joint {} pitch cylinder", index + 1)
        };
        let mut cylinders = Table::new([title.as_str(), "front", "rear"]);
        let (c1, c2) = (&joint.front_cylinder, &joint.rear_cylinder);
        for (name, a, b) in [
            ("a_mm", c1.a_mm, c2.a_mm),
            ("b_mm", c1.b_mm, c2.b_mm),
            ("phi_deg", c1.phi_deg, c2.phi_deg),
            ("stroke_min_mm", c1.stroke_min_mm, c2.stroke_min_mm),
            ("stroke_max_mm", c1.stroke_max_mm, c2.stroke_max_mm),
            (
                "neutral_stroke_mm",
                neutral.front_cylinder_neutral_stroke_mm,
                neutral.rear_cylinder_neutral_stroke_mm,
            ),
            (
                "eta_a_at_neutral_deg",
                neutral.eta_a1_at_neutral_deg,
                neutral.eta_a2_at_neutral_deg,
            ),
        ] {
            cylinders.row([name.to_string(), fixed(a, 3), fixed(b, 3)]);
        }
        out.push('\n');
        out.push_str(&cylinders.render());
        out.push_str(&format!(
            "\nlink_length_mm {:.2}, bore_mm {:.1}, rod_mm {:.1}, max_pressure_mpa {:.1}, efficiency {:.3}\n",
            joint.link_length_mm, joint.bore_mm, joint.rod_mm, joint.max_pressure_mpa, joint.efficiency
        ));
    }
    out.push_str(&format!(
        "total_mass_kg {:.2}; highest wall without pitching (level front sprocket) {:.2} mm\n",
        derived.total_mass_kg, derived.level_sprocket_height_mm
    ));
    out
}

/// The common strokes at which the vehicle stands, in runs of one outcome.
fn design_summary(space: &DesignSpace) -> String {
    let what = |outcome: StandOutcome| outcome.to_string();
    let mut runs: Vec<(f64, f64, StandOutcome)> = Vec::new();
    for &(change, outcome) in &space.samples {
        match runs.last_mut() {
            Some(run) if run.2 == outcome => run.1 = change,
            _ => runs.push((change, change, outcome)),
        }
    }
    runs.iter()
        .map(|(from, to, outcome)| {
            format!(
                "  common stroke changes {:.2} to {:.2} mm: {}\n",
                from * 1e3,
                to * 1e3,
                what(*outcome)
            )
        })
        .collect()
}

/// Runs `atv vehicle [check FILE]`.
pub fn run(source: &VehicleSource, args: &VehicleArgs) -> Result<String, Failure> {
    if let Some(VehicleAction::Check { file }) = &args.action {
        let origin = file.display().to_string();
        let loaded =
            source
                .load_text(&origin, &read_file(file)?)
                .map_err(|failure| match failure {
                    Failure::BadInput(error) => Failure::BadInput(anyhow!(
                        "{error:#}\n{origin} is not a valid vehicle file"
                    )),
                    other => other,
                })?;
        let space = check_design(&loaded.vehicle).map_err(|error| {
            Failure::BadInput(anyhow!(
                "{origin}: {error}\n{origin} is outside the model's design space"
            ))
        })?;
        return Ok(format!(
            "{origin}: valid vehicle \"{}\" ({} units, {} joint{})\n{}",
            loaded.vehicle.name(),
            loaded.raw.units.len(),
            loaded.raw.joints.len(),
            if loaded.raw.joints.len() == 1 {
                ""
            } else {
                "s"
            },
            design_summary(&space)
        ));
    }
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let level = level_attitude(vehicle);
    let record = VehicleRecord::new(&loaded.raw, vehicle, &level);
    match args.format {
        SummaryFormat::Json => json(&record),
        SummaryFormat::Table => Ok(table(&loaded.raw, &record.derived)),
    }
}
