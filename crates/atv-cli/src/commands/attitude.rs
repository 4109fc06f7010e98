//! `atv attitude`: where the vehicle comes to rest for given strokes (Section 4.3).

use atv_dynamics::{SolveMethod, StaticAttitude, StaticSolver, UnitAttitude, WheelState};
use atv_vehicle::Vehicle;
use clap::Args;
use serde::Serialize;

use crate::failure::Failure;
use crate::render::{SummaryFormat, Table, fixed, json};
use crate::source::VehicleSource;
use crate::strokes::{StrokeArgs, solve_failure};

const MM: f64 = 1e3;

/// `atv attitude --stroke-change-mm D`.
#[derive(Debug, Args)]
#[command(after_help = "\
The vehicle stands on level ground with its cylinders held at the given strokes. The
solver finds the link angle and height at which the torsion bars carry the weight with
no net pitch moment, deciding which wheels hang free and which arms sit on their bump
stops. Wheels are numbered 1 to n front to back in each unit; loads are per track side.

Signs: pitch angles nose-up positive (eta1 front unit, eta2 rear unit, link_angle the
link o_A1-o_A2); coupling_force_z_n > 0 when the rear unit transfers load to the front;
pitch_moment_front_n_m is nose-up on the front unit, pitch_moment_rear_n_m nose-down on
the rear unit. wall_height_mm is the highest wall every crossing phase could clear in
this one attitude: min(h_Amin, h_s1, h_s2, h_I1, h_I2).")]
pub struct AttitudeArgs {
    #[command(flatten)]
    strokes: StrokeArgs,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SummaryFormat,
}

#[derive(Serialize)]
struct UnitReport {
    name: String,
    pitch_deg: f64,
    wheel_loads_n: Vec<f64>,
    arm_angles_deg: Vec<f64>,
    wheel_states: Vec<&'static str>,
    stop_reactions_n: Vec<f64>,
    unloaded_wheels: usize,
    wheels_on_bump_stop: Vec<usize>,
    contact_length_mm: f64,
    track_load_n: f64,
    sprocket_height_mm: f64,
    idler_height_mm: f64,
    hitch_height_mm: f64,
    centre_of_mass_height_mm: f64,
}

#[derive(Serialize)]
struct AttitudeReport {
    front_stroke_change_mm: f64,
    rear_stroke_change_mm: f64,
    front_stroke_mm: f64,
    rear_stroke_mm: f64,
    eta_a1_deg: f64,
    eta_a2_deg: f64,
    eta1_deg: f64,
    eta2_deg: f64,
    link_angle_deg: f64,
    relative_pitch_deg: f64,
    coupling_force_z_n: f64,
    pitch_moment_front_n_m: f64,
    pitch_moment_rear_n_m: f64,
    capacity_front_n_m: f64,
    capacity_rear_n_m: f64,
    capacity_ratio_front: f64,
    capacity_ratio_rear: f64,
    lowest_hitch_height_mm: f64,
    wall_height_mm: f64,
    units: Vec<UnitReport>,
    residual_force_n: f64,
    residual_moment_n_m: f64,
    residual_contact_mm: f64,
    link_balance_n_m: f64,
    iterations: usize,
    method: &'static str,
}

/// The name of a wheel state in output.
pub fn state_name(state: WheelState) -> &'static str {
    match state {
        WheelState::Free => "free",
        WheelState::Spring => "spring",
        WheelState::OnStop { .. } => "stop",
    }
}

fn method_name(method: SolveMethod) -> &'static str {
    match method {
        SolveMethod::Newton => "newton",
        SolveMethod::StopSetSearch => "stop-set-search",
        SolveMethod::Bracketed => "bracketed",
    }
}

fn unit_report(name: &str, unit: &UnitAttitude) -> UnitReport {
    UnitReport {
        name: name.to_string(),
        pitch_deg: unit.pitch.to_degrees(),
        wheel_loads_n: unit.wheels.iter().map(|w| w.load).collect(),
        arm_angles_deg: unit
            .wheels
            .iter()
            .map(|w| w.arm_angle.to_degrees())
            .collect(),
        wheel_states: unit.wheels.iter().map(|w| state_name(w.state)).collect(),
        stop_reactions_n: unit
            .wheels
            .iter()
            .map(|w| match w.state {
                WheelState::OnStop { stop_reaction } => stop_reaction,
                _ => 0.0,
            })
            .collect(),
        unloaded_wheels: unit.unloaded_wheels,
        wheels_on_bump_stop: unit.wheels_on_stop.iter().map(|w| w + 1).collect(),
        contact_length_mm: unit.contact_length * MM,
        track_load_n: unit.track_load,
        sprocket_height_mm: unit.sprocket_height() * MM,
        idler_height_mm: unit.idler_height() * MM,
        hitch_height_mm: unit.hitch_height() * MM,
        centre_of_mass_height_mm: unit.centre_of_mass.y * MM,
    }
}

/// The report for an attitude solved at `changes_mm` (echoed as given, not re-converted).
fn report(vehicle: &Vehicle, changes_mm: (f64, f64), a: &StaticAttitude) -> AttitudeReport {
    let capacities = a.capacities();
    AttitudeReport {
        front_stroke_change_mm: changes_mm.0,
        rear_stroke_change_mm: changes_mm.1,
        front_stroke_mm: a.mechanism.front.stroke * MM,
        rear_stroke_mm: a.mechanism.rear.stroke * MM,
        eta_a1_deg: a.mechanism.front.mechanism_angle.to_degrees(),
        eta_a2_deg: a.mechanism.rear.mechanism_angle.to_degrees(),
        eta1_deg: a.front_pitch().to_degrees(),
        eta2_deg: a.rear_pitch().to_degrees(),
        link_angle_deg: a.link_angle.to_degrees(),
        relative_pitch_deg: a.relative_pitch().to_degrees(),
        coupling_force_z_n: a.coupling_force_z,
        pitch_moment_front_n_m: a.pitch_moment_front,
        pitch_moment_rear_n_m: a.pitch_moment_rear,
        capacity_front_n_m: capacities[0],
        capacity_rear_n_m: capacities[1],
        capacity_ratio_front: a.pitch_moment_front.abs() / capacities[0],
        capacity_ratio_rear: a.pitch_moment_rear.abs() / capacities[1],
        lowest_hitch_height_mm: a.lowest_hitch_height() * MM,
        wall_height_mm: a.wall_height() * MM,
        units: vec![
            unit_report(&vehicle.front().name, &a.units[0]),
            unit_report(&vehicle.rear().name, &a.units[1]),
        ],
        residual_force_n: a.residuals.force,
        residual_moment_n_m: a.residuals.moment,
        residual_contact_mm: a.residuals.contact * MM,
        link_balance_n_m: a.link_balance(vehicle),
        iterations: a.iterations,
        method: method_name(a.method),
    }
}

fn table(r: &AttitudeReport) -> String {
    let mut out = format!(
        "Stroke change {:+.3} mm (front) / {:+.3} mm (rear): strokes {:.3} / {:.3} mm, eta_A1 {:.3}°, eta_A2 {:.3}°\n\n",
        r.front_stroke_change_mm,
        r.rear_stroke_change_mm,
        r.front_stroke_mm,
        r.rear_stroke_mm,
        r.eta_a1_deg,
        r.eta_a2_deg
    );
    let mut attitude = Table::new(["attitude", "value"]);
    for (name, value) in [
        ("eta1 (front unit pitch)", format!("{:.3}°", r.eta1_deg)),
        ("eta2 (rear unit pitch)", format!("{:.3}°", r.eta2_deg)),
        ("link angle eta_A", format!("{:.3}°", r.link_angle_deg)),
        (
            "relative pitch eta1 - eta2",
            format!("{:.3}°", r.relative_pitch_deg),
        ),
        (
            "coupling force F_Az",
            format!("{:.1} N", r.coupling_force_z_n),
        ),
        (
            "pitch moment M_A1 / capacity",
            format!(
                "{:.1} / {:.1} N·m ({:.0} %)",
                r.pitch_moment_front_n_m,
                r.capacity_front_n_m,
                100.0 * r.capacity_ratio_front
            ),
        ),
        (
            "pitch moment M_A2 / capacity",
            format!(
                "{:.1} / {:.1} N·m ({:.0} %)",
                r.pitch_moment_rear_n_m,
                r.capacity_rear_n_m,
                100.0 * r.capacity_ratio_rear
            ),
        ),
        (
            "lowest hitch h_Amin",
            format!("{:.2} mm", r.lowest_hitch_height_mm),
        ),
        (
            "wall height min(h_Amin, h_s, h_I)",
            format!("{:.2} mm", r.wall_height_mm),
        ),
    ] {
        attitude.row([name.to_string(), value]);
    }
    out.push_str(&attitude.render());
    for unit in &r.units {
        out.push_str(&format!(
            "\n{} unit: pitch {:.3}°, {} unloaded, contact {:.2} mm, sprocket {:.2} mm, idler {:.2} mm, hitch {:.2} mm\n",
            unit.name, unit.pitch_deg, unit.unloaded_wheels, unit.contact_length_mm, unit.sprocket_height_mm,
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
    out.push_str(&format!(
        "\nsolved by {} in {} iterations; residuals: force {:.1e} N, moment {:.1e} N·m, link balance {:.1e} N·m\n",
        r.method, r.iterations, r.residual_force_n, r.residual_moment_n_m, r.link_balance_n_m
    ));
    out
}

/// Runs `atv attitude`.
pub fn run(source: &VehicleSource, args: &AttitudeArgs) -> Result<String, Failure> {
    let (front, rear) = args.strokes.changes()?;
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let attitude = StaticSolver::new(vehicle)
        .solve(front, rear)
        .map_err(|error| solve_failure(error, args.strokes.flag()))?;
    let report = report(vehicle, args.strokes.changes_mm()?, &attitude);
    match args.format {
        SummaryFormat::Json => json(&report),
        SummaryFormat::Table => Ok(table(&report)),
    }
}
