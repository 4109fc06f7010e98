//! `atv attitude`: where the vehicle comes to rest for given strokes (Section 4.3).

use atv_dynamics::{StaticSolver, TerrainSolveError};
use atv_records::AttitudeRecord;
use clap::Args;

use crate::failure::{Failure, bad_input, internal};
use crate::placement::PlacementArgs;
use crate::render::{SummaryFormat, Table, fixed, json};
use crate::source::VehicleSource;
use crate::strokes::{StrokeArgs, solve_failure};

const MM: f64 = 1e3;

/// `atv attitude --stroke-change-mm D`.
#[derive(Debug, Args)]
#[command(after_help = "\
The vehicle stands on level ground with its cylinders held at the given strokes: with
every stroke set, the chain of units is one rigid body. The solver finds the first link's
angle and height at which the torsion bars carry the weight with no net pitch moment,
deciding which wheels hang free and which arms sit on their bump stops. Units are listed
front to back, joints too (joint k joins unit k to unit k + 1); wheels are numbered 1 to
n front to back in each unit; loads are per track side.

Strokes: --stroke-change-mm sets every cylinder; --cylinder-stroke-changes-mm A,B,… sets
each in chain order (joint 1 front, joint 1 rear, joint 2 front, …); a two-unit vehicle
also takes --front-stroke-change-mm with --rear-stroke-change-mm.

Signs: pitch angles nose-up positive; at each joint force_z_n > 0 when the units behind
transfer load to those ahead, force_x_n < 0 when the units ahead pull; M_A1
(pitch_moment_front_n_m) is nose-up on the unit ahead, M_A2 (pitch_moment_rear_n_m)
nose-down on the unit behind. Points are [x, z] in mm: x forward from the first joint's
front hitch, z up from the ground. wall_height_mm is the highest wall every crossing
phase could clear in this one attitude: the lowest sprocket, idler or hitch. A two-unit
vehicle also gets its one joint's keys at the top level (eta1_deg, eta2_deg,
coupling_force_z_n, pitch_moment_front_n_m, …).

On a terrain (--terrain FILE --position-mm X, see `atv terrain`): the vehicle stands on
the profile with the first unit's track leading edge (the foremost point of its sprocket
envelope, radius r + h_t) at terrain x = X. Each road wheel rests where its envelope meets
the ground; points keep the vehicle frame (x from the first joint's front hitch, z the
terrain's height) and origin_x_mm gives the terrain x of that frame's origin. min_clearance_mm is the smallest
gap between the terrain and a sprocket or idler envelope, a hanging wheel's envelope or a
rigid point of a unit (min_clearance_part names it). JSON adds
contacts[], per track side: part (units[0].wheels[5]), point_mm [x, z] (vehicle frame),
normal (out of the ground), normal_force_n, tangential_force_n (along the ground, forward
positive). On level ground the answer is the flat-ground one; on level ground raised by h
the same pose raised by h. Only road wheels on level ground are modelled so far: an
attitude that would rest a wheel on a corner or slope, cut a sprocket or idler envelope
into the terrain or press a corner on a track span is refused (exit 2) naming the part.

Examples:
  atv attitude --stroke-change-mm -26 --terrain fixtures/terrain/raised-flat.json --position-mm 0
  atv attitude --stroke-change-mm 0 --terrain fixtures/terrain/wall-400.json --position-mm 999 --format json")]
pub struct AttitudeArgs {
    #[command(flatten)]
    strokes: StrokeArgs,

    #[command(flatten)]
    placement: PlacementArgs,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SummaryFormat,
}

/// How a failure on a terrain reaches the user: a sprocket or idler into a face is the
/// position's (exit 2), like a stroke that puts the vehicle through the ground.
pub(crate) fn terrain_failure(error: TerrainSolveError, flag: &str) -> Failure {
    match error {
        TerrainSolveError::Solve(error) => solve_failure(error, flag),
        error @ TerrainSolveError::Blocked { .. } => bad_input(format!("--position-mm: {error}")),
        other => internal(other),
    }
}

fn table(r: &AttitudeRecord) -> String {
    let mut out = String::new();
    let mut joints = Table::new([
        "joint",
        "stroke changes mm",
        "eta_A1 / eta_A2",
        "link angle",
        "relative pitch",
        "F_Ax / F_Az N",
        "M_A1 N·m (capacity)",
        "M_A2 N·m (capacity)",
        "lowest hitch mm",
    ]);
    for (index, joint) in r.joints.iter().enumerate() {
        joints.row([
            (index + 1).to_string(),
            format!(
                "{:+.3} / {:+.3}",
                joint.chain.front_stroke_change_mm, joint.chain.rear_stroke_change_mm
            ),
            format!("{:.3}° / {:.3}°", joint.eta_a1_deg, joint.eta_a2_deg),
            format!("{:.3}°", joint.chain.link_angle_deg),
            format!("{:.3}°", joint.chain.relative_pitch_deg),
            format!(
                "{:.1} / {:.1}",
                joint.chain.force_x_n, joint.chain.force_z_n
            ),
            format!(
                "{:.1} ({:.0} %)",
                joint.chain.pitch_moment_front_n_m,
                100.0 * joint.capacity_ratio_front
            ),
            format!(
                "{:.1} ({:.0} %)",
                joint.chain.pitch_moment_rear_n_m,
                100.0 * joint.capacity_ratio_rear
            ),
            format!("{:.2}", joint.lowest_hitch_height_mm),
        ]);
    }
    out.push_str(&joints.render());
    out.push_str(&format!(
        "\nlowest hitch h_Amin {:.2} mm; wall height min(h_Amin, h_s, h_I) {:.2} mm\n",
        r.lowest_hitch_height_mm, r.wall_height_mm
    ));
    for unit in &r.units {
        out.push_str(&format!(
            "\n{} unit: pitch {:.3}°, {} unloaded, contact {:.2} mm, sprocket {:.2} mm, idler {:.2} mm, hitch {:.2} mm\n",
            unit.chain.head.name, unit.chain.head.pitch_deg, unit.unloaded_wheels, unit.contact_length_mm, unit.sprocket_height_mm,
            unit.idler_height_mm, unit.hitch_height_mm
        ));
        let mut wheels = Table::new([
            "wheel",
            "state",
            "arm_angle_deg",
            "load_n",
            "stop_reaction_n",
        ]);
        for (index, state) in unit.wheel_states.iter().enumerate() {
            wheels.row([
                (index + 1).to_string(),
                (*state).to_string(),
                fixed(unit.arm_angles_deg[index], 3),
                fixed(unit.wheel_loads_n[index], 1),
                fixed(unit.stop_reactions_n[index], 1),
            ]);
        }
        out.push_str(&wheels.render());
    }
    if let Some(terrain) = &r.on_terrain {
        out.push_str(&format!(
            "\non terrain {}: track leading edge at x = {:.1} mm, vehicle frame origin at x = {:.3} mm; \
             smallest clearance {:.2} mm ({})\n",
            terrain.terrain,
            terrain.position_mm,
            terrain.origin_x_mm,
            terrain.min_clearance_mm,
            terrain.min_clearance_part
        ));
        let mut contacts = Table::new([
            "contact",
            "x mm (frame)",
            "z mm",
            "normal",
            "normal_force_n",
            "tangential_force_n",
        ]);
        for contact in &terrain.contacts {
            contacts.row([
                contact.part.clone(),
                fixed(contact.point_mm[0], 2),
                fixed(contact.point_mm[1], 2),
                format!("({:.3}, {:.3})", contact.normal[0], contact.normal[1]),
                fixed(contact.normal_force_n, 1),
                fixed(contact.tangential_force_n, 1),
            ]);
        }
        out.push_str(&contacts.render());
    }
    out.push_str(&format!(
        "\nsolved by {} in {} iterations; residuals: force {:.1e} N, moment {:.1e} N·m, link balance {:.1e} N·m\n",
        r.method, r.iterations, r.residual_force_n, r.residual_moment_n_m, r.link_balance_n_m
    ));
    out
}

/// Runs `atv attitude`.
pub fn run(source: &VehicleSource, args: &AttitudeArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let changes = args.strokes.changes(vehicle)?;
    let report = match args
        .placement
        .solve(vehicle, &changes, args.strokes.flag())?
    {
        Some((on, profile)) => AttitudeRecord::on_terrain(
            vehicle,
            profile.name(),
            args.placement.position_mm.unwrap_or_default() / MM,
            &on,
        ),
        None => {
            let attitude = StaticSolver::new(vehicle)
                .solve(&changes)
                .map_err(|error| solve_failure(error, args.strokes.flag()))?;
            AttitudeRecord::new(vehicle, &attitude)
        }
    };
    match args.format {
        SummaryFormat::Json => json(&report),
        SummaryFormat::Table => Ok(table(&report)),
    }
}
