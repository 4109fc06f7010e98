//! `atv vehicle` and `atv vehicle check FILE`.

use std::path::PathBuf;

use anyhow::anyhow;
use atv_kinematics::{LevelAttitude, level_attitude};
use atv_vehicle::RawVehicle;
use clap::{Args, Subcommand};
use serde::Serialize;

use crate::failure::Failure;
use crate::render::{SummaryFormat, Table, fixed, json};
use crate::source::{VehicleSource, read_file};

const MM: f64 = 1e3;

/// `atv vehicle`: the validated vehicle plus its level geometry.
#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    after_help = "Derived values are for the vehicle standing level: both units at zero pitch, every \
                  arm at its static angle, cylinders at mid-stroke (the neutral strokes)."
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

#[derive(Serialize)]
struct DerivedUnit {
    name: String,
    theta0_deg: f64,
    static_wheel_load_n: f64,
    level_sprocket_height_mm: f64,
    level_idler_height_mm: f64,
    level_hitch_height_mm: f64,
    level_centre_of_mass_height_mm: f64,
    centre_of_mass_to_hitch_mm: f64,
    level_contact_length_mm: f64,
}

#[derive(Serialize)]
struct Derived {
    total_mass_kg: f64,
    /// The highest wall the vehicle can climb without pitching: the front sprocket.
    level_sprocket_height_mm: f64,
    front_cylinder_neutral_stroke_mm: f64,
    rear_cylinder_neutral_stroke_mm: f64,
    eta_a1_at_neutral_deg: f64,
    eta_a2_at_neutral_deg: f64,
    units: Vec<DerivedUnit>,
}

#[derive(Serialize)]
struct VehicleReport<'a> {
    vehicle: &'a RawVehicle,
    derived: Derived,
}

fn derive(names: [&str; 2], mass: f64, level: &LevelAttitude) -> Derived {
    Derived {
        total_mass_kg: mass,
        level_sprocket_height_mm: level.units[0].sprocket_height * MM,
        front_cylinder_neutral_stroke_mm: level.neutral_strokes[0] * MM,
        rear_cylinder_neutral_stroke_mm: level.neutral_strokes[1] * MM,
        eta_a1_at_neutral_deg: level.neutral_mechanism_angles[0].to_degrees(),
        eta_a2_at_neutral_deg: level.neutral_mechanism_angles[1].to_degrees(),
        units: level
            .units
            .iter()
            .zip(names)
            .map(|(unit, name)| DerivedUnit {
                name: name.to_string(),
                theta0_deg: unit.free_arm_angle.to_degrees(),
                static_wheel_load_n: unit.wheel_load,
                level_sprocket_height_mm: unit.sprocket_height * MM,
                level_idler_height_mm: unit.idler_height * MM,
                level_hitch_height_mm: unit.hitch_height * MM,
                level_centre_of_mass_height_mm: unit.centre_of_mass_height * MM,
                centre_of_mass_to_hitch_mm: unit.centre_of_mass_to_hitch * MM,
                level_contact_length_mm: unit.contact_length * MM,
            })
            .collect(),
    }
}

fn table(raw: &RawVehicle, derived: &Derived) -> String {
    let [front, rear] = [&raw.units[0], &raw.units[1]];
    let joint = &raw.joints[0];
    let mut out = format!("Vehicle: {}\n\n", raw.name);

    let mut units = Table::new(["unit", front.name.as_str(), rear.name.as_str()]);
    let both = |f: &dyn Fn(&atv_vehicle::RawUnit) -> f64, decimals: usize| {
        [fixed(f(front), decimals), fixed(f(rear), decimals)]
    };
    let rows: [(&str, [String; 2]); 7] = [
        ("mass_kg", both(&|u| u.mass_kg, 2)),
        ("pitch_inertia_kg_m2", both(&|u| u.pitch_inertia_kg_m2, 3)),
        (
            "road_wheels_per_side",
            both(&|u| f64::from(u.road_wheels_per_side), 0),
        ),
        ("pivot_span_mm", both(&|u| u.pivot_span_mm, 2)),
        ("arm_length_mm", both(&|u| u.suspension.arm_length_mm, 2)),
        (
            "torsion_stiffness_n_m_per_rad",
            both(&|u| u.suspension.torsion_stiffness_n_m_per_rad, 3),
        ),
        (
            "static_arm_angle_deg",
            both(&|u| u.suspension.static_arm_angle_deg, 3),
        ),
    ];
    for (name, [a, b]) in rows {
        units.row([name.to_string(), a, b]);
    }
    let [d1, d2] = [&derived.units[0], &derived.units[1]];
    let derived_rows = [
        ("theta0_deg (derived)", d1.theta0_deg, d2.theta0_deg, 3),
        (
            "static_wheel_load_n",
            d1.static_wheel_load_n,
            d2.static_wheel_load_n,
            3,
        ),
        (
            "level_sprocket_height_mm",
            d1.level_sprocket_height_mm,
            d2.level_sprocket_height_mm,
            2,
        ),
        (
            "level_idler_height_mm",
            d1.level_idler_height_mm,
            d2.level_idler_height_mm,
            2,
        ),
        (
            "level_hitch_height_mm",
            d1.level_hitch_height_mm,
            d2.level_hitch_height_mm,
            2,
        ),
        (
            "level_centre_of_mass_height_mm",
            d1.level_centre_of_mass_height_mm,
            d2.level_centre_of_mass_height_mm,
            2,
        ),
        (
            "centre_of_mass_to_hitch_mm",
            d1.centre_of_mass_to_hitch_mm,
            d2.centre_of_mass_to_hitch_mm,
            2,
        ),
        (
            "level_contact_length_mm",
            d1.level_contact_length_mm,
            d2.level_contact_length_mm,
            2,
        ),
    ];
    for (name, a, b, decimals) in derived_rows {
        units.row([name.to_string(), fixed(a, decimals), fixed(b, decimals)]);
    }
    out.push_str(&units.render());

    let mut cylinders = Table::new(["pitch cylinder", "front", "rear"]);
    let (c1, c2) = (&joint.front_cylinder, &joint.rear_cylinder);
    for (name, a, b) in [
        ("a_mm", c1.a_mm, c2.a_mm),
        ("b_mm", c1.b_mm, c2.b_mm),
        ("phi_deg", c1.phi_deg, c2.phi_deg),
        ("stroke_min_mm", c1.stroke_min_mm, c2.stroke_min_mm),
        ("stroke_max_mm", c1.stroke_max_mm, c2.stroke_max_mm),
        (
            "neutral_stroke_mm",
            derived.front_cylinder_neutral_stroke_mm,
            derived.rear_cylinder_neutral_stroke_mm,
        ),
        (
            "eta_a_at_neutral_deg",
            derived.eta_a1_at_neutral_deg,
            derived.eta_a2_at_neutral_deg,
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
    out.push_str(&format!(
        "total_mass_kg {:.2}; highest wall without pitching (level front sprocket) {:.2} mm\n",
        derived.total_mass_kg, derived.level_sprocket_height_mm
    ));
    out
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
        return Ok(format!(
            "{origin}: valid vehicle \"{}\" ({} units, {} joint)\n",
            loaded.vehicle.name(),
            loaded.raw.units.len(),
            loaded.raw.joints.len()
        ));
    }
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let level = level_attitude(vehicle);
    let names = [vehicle.front().name.as_str(), vehicle.rear().name.as_str()];
    let derived = derive(names, vehicle.mass(), &level);
    match args.format {
        SummaryFormat::Json => json(&VehicleReport {
            vehicle: &loaded.raw,
            derived,
        }),
        SummaryFormat::Table => Ok(table(&loaded.raw, &derived)),
    }
}
