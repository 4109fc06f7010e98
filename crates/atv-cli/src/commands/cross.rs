//! `atv cross`: drive the vehicle over a terrain under a stroke schedule and solve the
//! quasi-static attitude at every step of travel; the verdict is whether it crosses.

use std::path::PathBuf;

use atv_planning::replay::{ReplayError, terrain_wall_plan};
use atv_planning::{CrossRequest, Crossing, Schedule, simulate_crossing};
use atv_records::CrossRecord;
use atv_terrain::Profile;
use atv_vehicle::Vehicle;
use clap::Args;

use crate::failure::{Failure, bad_input};
use crate::files::write_atomically;
use crate::render::{RowsFormat, Table, csv, fixed, json};
use crate::source::{VehicleSource, load_terrain, read_file};

const MM: f64 = 1e-3;

/// `atv cross --terrain FILE [--plan | --strokes-csv FILE]`.
#[derive(Debug, Args)]
#[command(after_help = "\
The vehicle starts with its front track's leading edge at --start-mm (terrain x) and
travels forward at --speed-m-s; its first suspension pivot p_11 moves by the travel, as in
the wall planner. Every --step-mm (at most 5) the quasi-static attitude on the terrain is
solved from the last one: road wheels on their torsion-bar arms on any ground, terrain
corners pressing on the straight spans of the track's lower run (shared between the span's
ends by the lever rule), sprocket and idler envelopes resting on the terrain; every
contact uses the same fraction of the friction it offers (its tangential force over its
normal force, the required friction coefficient, against the vehicle's
ground.friction_coefficient on straight ground and its ground.edge_friction_coefficient,
or --edge-friction, on terrain corners and faces): the traction fails where that fraction
passes 1 (docs/model.md, \"Contact on a profile\").

The strokes: --plan, the wall planner's schedule for a wall of the terrain's greatest
height and top width (its face --start-mm + the gap ahead); --strokes-csv FILE, a table of
time_s and one stroke_change_mm column per cylinder (chain order), linear between rows;
neither: every cylinder at neutral.

Contacts are compliant (each sinks by its force over k = weight / 1 mm), so wheels roll
over corners without a jump. Where the pose the vehicle is in stops existing (it tips over
an edge) it settles into the nearest stable one; where none is found it is dropping
forward, followed for up to 500 mm (`drops_mm`, a 'Drops forward' line).

The verdict: crosses, or the first instant it fails and why — interference (a rigid part
or an envelope into the terrain), not enough traction to pull, tips over, a stroke limit,
or no equilibrium the model can continue from. Needing more braking than the ground
offers is not a failure: the vehicle slides forward, the way it is going (`slides`).

Examples:
  atv cross --terrain fixtures/terrain/raised-flat.json
  atv cross --terrain fixtures/terrain/wall-400.json --plan --format json
  atv cross --terrain fixtures/terrain/trench-300.json --format csv > trench.csv
  atv cross --terrain fixtures/terrain/stairs.json --svg stairs.svg --animate stairs.html")]
pub struct CrossArgs {
    /// Terrain file (JSON, see `atv terrain`).
    #[arg(long, value_name = "FILE")]
    terrain: PathBuf,

    /// Use the wall planner's stroke schedule for the terrain's wall.
    #[arg(long, conflicts_with = "strokes_csv")]
    plan: bool,

    /// A stroke schedule: CSV with time_s and one stroke column per cylinder, mm.
    #[arg(long, value_name = "FILE")]
    strokes_csv: Option<PathBuf>,

    /// Terrain x of the front track's leading edge at the start, mm.
    #[arg(long, value_name = "MM", default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = crate::flags::Range::between(-atv_terrain::MAX_COORDINATE_MM, atv_terrain::MAX_COORDINATE_MM, "mm").parser())]
    start_mm: f64,

    /// Reference speed, m/s (the plan's own timing with --plan).
    #[arg(long, value_name = "M_S", default_value_t = 0.5,
          value_parser = crate::flags::Range::between(1e-6, 100.0, "m/s").parser())]
    speed_m_s: f64,

    /// Step of travel, mm (≤ 5).
    #[arg(long, value_name = "MM", default_value_t = 5.0,
          value_parser = crate::flags::Range::between(0.01, 5.0, "mm").parser())]
    step_mm: f64,

    /// Travel to simulate, mm (default: until the vehicle's rear is past the terrain's
    /// last point, or the plan's end).
    #[arg(long, value_name = "MM",
          value_parser = crate::flags::Range::between(0.0, atv_terrain::MAX_COORDINATE_MM, "mm").parser())]
    distance_mm: Option<f64>,

    /// Coulomb friction coefficient on terrain corners and vertical faces, in place of the
    /// vehicle file's ground.edge_friction_coefficient (0.8 for the paper's vehicle)
    #[arg(long, value_name = "MU",
          value_parser = crate::flags::Range::between(0.0, 10.0, "").parser())]
    edge_friction: Option<f64>,

    /// Also write an animated crossing here: a self-contained HTML page with the vehicle
    /// drawn at every sample on the terrain, a time slider, play/pause and the histories.
    #[arg(long, value_name = "FILE")]
    animate: Option<PathBuf>,

    /// Also write the histories (unit pitches, clearance, friction) as an SVG here.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,

    /// Output format: table (every 100 mm and the last sample), json or csv (every sample).
    #[arg(long, value_enum, default_value_t = RowsFormat::Table)]
    format: RowsFormat,
}

/// Reads a stroke schedule: a header `time_s,<one column per cylinder>` (mm), then rows.
fn read_schedule(path: &std::path::Path, cylinders: usize) -> Result<Schedule, Failure> {
    let text = read_file(path)?;
    let name = path.display();
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .ok_or_else(|| bad_input(format!("{name}: empty stroke schedule")))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    if columns.first() != Some(&"time_s") || columns.len() != cylinders + 1 {
        return Err(bad_input(format!(
            "{name}: the header must be time_s and {cylinders} stroke column(s) in mm (chain order), got `{header}`"
        )));
    }
    let (mut times, mut strokes) = (Vec::new(), Vec::new());
    for (index, line) in lines.enumerate() {
        let values: Result<Vec<f64>, _> =
            line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        let row = index + 2;
        let values = values
            .map_err(|_| bad_input(format!("{name}: line {row} is not numbers: `{line}`")))?;
        if values.len() != cylinders + 1 || !values.iter().all(|v| v.is_finite()) {
            return Err(bad_input(format!(
                "{name}: line {row} needs {} finite numbers",
                cylinders + 1
            )));
        }
        if times.last().is_some_and(|&t| values[0] <= t) {
            return Err(bad_input(format!(
                "{name}: line {row}: time_s must increase"
            )));
        }
        times.push(values[0]);
        strokes.push(values[1..].iter().map(|mm| mm * MM).collect());
    }
    if times.is_empty() {
        return Err(bad_input(format!("{name}: no rows")));
    }
    Ok(Schedule::Timed { times, strokes })
}

/// The wall planner's schedule for the terrain's highest stretch (the library's
/// [`terrain_wall_plan`], shared with `atv capability --obstacle`).
fn plan_schedule(vehicle: &Vehicle, terrain: &Profile, start: f64) -> Result<Schedule, Failure> {
    match terrain_wall_plan(vehicle, terrain, start) {
        Ok(plan) => Ok(Schedule::Plan(Box::new(plan))),
        Err(ReplayError::NoWall { name }) => Err(bad_input(format!(
            "--plan needs a wall: terrain `{name}` never rises above its start"
        ))),
        Err(error) => Err(bad_input(format!("--plan: {error}"))),
    }
}

/// Runs `atv cross`.
pub fn run(source: &VehicleSource, args: &CrossArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let vehicle = &loaded.vehicle;
    let terrain = load_terrain(&args.terrain)?;
    let start = args.start_mm * MM;
    let schedule = if args.plan {
        plan_schedule(vehicle, &terrain, start)?
    } else if let Some(path) = &args.strokes_csv {
        read_schedule(path, vehicle.cylinder_count())?
    } else {
        Schedule::Fixed(vec![0.0; vehicle.cylinder_count()])
    };
    let request = CrossRequest {
        start,
        speed: args.speed_m_s,
        step: args.step_mm * MM,
        distance: args.distance_mm.map(|d| d * MM),
        edge_friction: args.edge_friction,
    };
    let crossing = simulate_crossing(vehicle, &terrain, &schedule, &request)
        .map_err(|error| bad_input(error.to_string()))?;
    let text = render(&terrain, &crossing, args.format)?;
    if let Some(path) = &args.animate {
        let animation = atv_report::animation::crossing_animation(vehicle, &terrain, &crossing);
        crate::files::write_animation(path, "--animate", vehicle, &animation)?;
    }
    if let Some(path) = &args.svg {
        let svg = atv_report::figures::crossing_histories(&crossing, terrain.name())
            .map_err(|error| bad_input(format!("--svg: {error}")))?;
        write_atomically(path, &svg).map_err(|(path, error)| {
            bad_input(format!("--svg: cannot write {}: {error}", path.display()))
        })?;
    }
    Ok(text)
}

fn render(terrain: &Profile, crossing: &Crossing, format: RowsFormat) -> Result<String, Failure> {
    match format {
        RowsFormat::Json => json(&CrossRecord::new(terrain.name(), crossing)),
        RowsFormat::Csv => {
            let units = crossing
                .samples
                .first()
                .map_or(0, |s| s.attitude.attitude.units.len());
            let mut header: Vec<String> = vec!["time_s".into(), "position_mm".into()];
            header.extend((0..units).map(|i| format!("units[{i}].pitch_deg")));
            header.extend(
                [
                    "min_clearance_mm",
                    "required_friction",
                    "available_friction",
                    "slides",
                    "contacts",
                ]
                .map(String::from),
            );
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            let rows = crossing.samples.iter().map(|s| {
                let mut row = vec![fixed(s.time, 4), fixed(s.position / MM, 2)];
                row.extend(
                    s.attitude
                        .attitude
                        .units
                        .iter()
                        .map(|u| fixed(u.pitch.to_degrees(), 4)),
                );
                row.push(fixed(s.attitude.clearance.distance / MM, 3));
                row.push(fixed(s.required_friction, 4));
                row.push(fixed(s.available_friction, 3));
                row.push(u8::from(s.slides).to_string());
                row.push(s.attitude.contacts.len().to_string());
                row
            });
            Ok(csv(&header, rows))
        }
        RowsFormat::Table => {
            let mut out = format!("Crossing `{}`\n\n", terrain.name());
            let units = crossing
                .samples
                .first()
                .map_or(0, |s| s.attitude.attitude.units.len());
            let mut header: Vec<String> = vec!["time s".into(), "position mm".into()];
            header.extend((0..units).map(|i| format!("η{} °", i + 1)));
            header.extend(["clearance mm", "part", "μ needed", "μ there"].map(String::from));
            let mut table = Table::new(header);
            let last = crossing.samples.len().saturating_sub(1);
            let mut next_mark = f64::NEG_INFINITY;
            for (index, s) in crossing.samples.iter().enumerate() {
                if s.position + 1e-9 < next_mark && index != last {
                    continue;
                }
                next_mark = s.position + 0.1;
                let mut row = vec![fixed(s.time, 2), fixed(s.position / MM, 0)];
                row.extend(
                    s.attitude
                        .attitude
                        .units
                        .iter()
                        .map(|u| fixed(u.pitch.to_degrees(), 2)),
                );
                row.push(fixed(s.attitude.clearance.distance / MM, 1));
                row.push(s.attitude.clearance.part.clone());
                row.push(fixed(s.required_friction, 3));
                row.push(fixed(s.available_friction, 2));
                table.row(row);
            }
            out.push_str(&table.render());
            out.push('\n');
            let sliding: Vec<f64> = crossing
                .samples
                .iter()
                .filter(|s| s.slides)
                .map(|s| s.position / MM)
                .collect();
            if let (Some(first), Some(last)) = (sliding.first(), sliding.last()) {
                out.push_str(&format!(
                    "Slides forward at {} instants between {first:.0} and {last:.0} mm: holding the vehicle there needs more braking than the ground allows.\n",
                    sliding.len()
                ));
            }
            for (from, to) in &crossing.drops {
                out.push_str(&format!(
                    "Drops forward between {:.0} and {:.0} mm: off its last equilibrium (over an edge) with none to follow until there.\n",
                    from / MM,
                    to / MM
                ));
            }
            match &crossing.failure {
                None => out.push_str("Verdict: crosses.\n"),
                Some(f) => out.push_str(&format!(
                    "Verdict: fails at {:.2} s, position {:.0} mm: {}\n",
                    f.time,
                    f.position / MM,
                    f.reason
                )),
            }
            Ok(out)
        }
    }
}
