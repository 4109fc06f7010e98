//! `atv sweep`: the static attitude over a range of stroke changes, one flat row each
//! (the data of the paper's Figures 13-18 and 20).

use std::fmt::Write as _;

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, WheelState};
use clap::{Args, ValueEnum};

use crate::chain::state_name;
use crate::failure::{Failure, bad_input};
use crate::grid::{default_range_mm, stroke_changes_mm, values_by_step};
use crate::source::VehicleSource;
use crate::strokes::solve_failure;
use atv_numeric::GridError;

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
The same stroke change on every cylinder at every row, solved in parallel, rows in
stroke order. Columns for a two-unit vehicle: stroke_change_mm, eta_a1_deg, eta_a2_deg,
eta1_deg, eta2_deg, link_angle_deg, relative_pitch_deg, coupling_force_z_n, pitch moments
and capacities, heights; for a longer chain the joint columns come per joint, prefixed
joint1_, joint2_, … front to back (force_z_n for coupling_force_z_n). Then per unit
(unit1 = front, … front to back) pitch, unloaded wheels, contact length, sprocket / idler
heights, the height of its lowest hitch, and per wheel (1 = front) load_n,
arm_angle_deg and state (free / spring / stop). Signs as in `atv attitude --help`.

Design sweeps: --over PATH=FROM:TO:STEP adds a vehicle-file field as an outer axis (its
values lead each row, in a column named by the path); give it twice for a 2-D grid. Every
combination is validated like a file (a value that makes the vehicle impossible exits 2
naming it), then all solves run in parallel; a progress bar shows on a terminal (stderr)
for long sweeps. --compact drops the per-wheel columns.

The last column, status, is ok, or no-equilibrium / below-ground for a stroke at which
the vehicle has no physical attitude (a long chain bent far enough needs an end unit's
arms past the vertical); such rows keep their stroke and leave the other values empty
(null in JSON lines), and a note on stderr counts them.")]
pub struct SweepArgs {
    /// First stroke change, mm. Default: full retraction.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    from_mm: Option<f64>,

    /// Last stroke change, mm. Default: full extension.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    to_mm: Option<f64>,

    /// Step, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    step_mm: f64,

    /// A single stroke change instead of a range, mm (for parameter sweeps).
    #[arg(long, value_name = "MM", allow_hyphen_values = true, conflicts_with_all = ["from_mm", "to_mm"])]
    stroke_change_mm: Option<f64>,

    /// Sweep a vehicle-file field too: PATH=FROM:TO:STEP in the field's own unit, e.g.
    /// units[*].suspension.torsion_stiffness_n_m_per_rad=60:180:10. Twice for a 2-D grid.
    #[arg(long, value_name = "PATH=FROM:TO:STEP")]
    over: Vec<String>,

    /// Leave out the per-wheel columns.
    #[arg(long)]
    compact: bool,

    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    format: SweepFormat,
}

enum Cell {
    Number(f64),
    Count(usize),
    Word(&'static str),
    /// No value: the row's attitude could not be found.
    Empty,
}

/// Collects one row's cells, and its column names only when asked (once per sweep: the
/// names are the same on every row, and building them per row would dominate a
/// million-row sweep).
struct Columns<'a> {
    names: Option<&'a mut Vec<String>>,
    cells: Vec<Cell>,
}

impl Columns<'_> {
    fn push(&mut self, name: impl FnOnce() -> String, cell: Cell) {
        if let Some(names) = self.names.as_deref_mut() {
            names.push(name());
        }
        self.cells.push(cell);
    }
}

/// The flat row of an attitude solved at `change_mm` on both cylinders; with `names`,
/// also the column names.
fn row(
    change_mm: f64,
    a: &StaticAttitude,
    compact: bool,
    names: Option<&mut Vec<String>>,
) -> Vec<Cell> {
    let mut c = Columns {
        names,
        cells: Vec::with_capacity(128),
    };
    c.push(|| "stroke_change_mm".to_string(), Cell::Number(change_mm));
    // A two-unit vehicle keeps its one joint's columns unprefixed, as scripts expect;
    // longer chains get them per joint, joint1_… front to back.
    let two_units = a.units.len() == 2;
    for (index, joint) in a.joints.iter().enumerate() {
        let k = index + 1;
        let (front, rear) = joint.capacities();
        let name = |column: &'static str| {
            move || {
                if two_units {
                    column.to_string()
                } else {
                    format!("joint{k}_{column}")
                }
            }
        };
        let mechanism = &joint.mechanism;
        c.push(
            name("eta_a1_deg"),
            Cell::Number(mechanism.front.mechanism_angle.to_degrees()),
        );
        c.push(
            name("eta_a2_deg"),
            Cell::Number(mechanism.rear.mechanism_angle.to_degrees()),
        );
        if two_units {
            c.push(
                name("eta1_deg"),
                Cell::Number(a.units[0].pitch.to_degrees()),
            );
            c.push(
                name("eta2_deg"),
                Cell::Number(a.units[1].pitch.to_degrees()),
            );
        }
        c.push(
            name("link_angle_deg"),
            Cell::Number(joint.link_angle.to_degrees()),
        );
        c.push(
            name("relative_pitch_deg"),
            Cell::Number(joint.relative_pitch().to_degrees()),
        );
        c.push(
            name(if two_units {
                "coupling_force_z_n"
            } else {
                "force_z_n"
            }),
            Cell::Number(joint.loads.force_z),
        );
        c.push(
            name("pitch_moment_front_n_m"),
            Cell::Number(joint.loads.pitch_moment_front),
        );
        c.push(
            name("pitch_moment_rear_n_m"),
            Cell::Number(joint.loads.pitch_moment_rear),
        );
        c.push(name("capacity_front_n_m"), Cell::Number(front));
        c.push(name("capacity_rear_n_m"), Cell::Number(rear));
    }
    c.push(
        || "lowest_hitch_height_mm".to_string(),
        Cell::Number(a.lowest_hitch_height() * MM),
    );
    c.push(
        || "wall_height_mm".to_string(),
        Cell::Number(a.wall_height() * MM),
    );
    for (index, unit) in a.units.iter().enumerate() {
        let u = index + 1;
        c.push(
            || format!("unit{u}_pitch_deg"),
            Cell::Number(unit.pitch.to_degrees()),
        );
        c.push(
            || format!("unit{u}_unloaded_wheels"),
            Cell::Count(unit.unloaded_wheels),
        );
        c.push(
            || format!("unit{u}_contact_length_mm"),
            Cell::Number(unit.contact_length * MM),
        );
        c.push(
            || format!("unit{u}_sprocket_height_mm"),
            Cell::Number(unit.sprocket_height() * MM),
        );
        c.push(
            || format!("unit{u}_idler_height_mm"),
            Cell::Number(unit.idler_height() * MM),
        );
        c.push(
            || format!("unit{u}_hitch_height_mm"),
            Cell::Number(unit.hitch_height() * MM),
        );
        if compact {
            continue;
        }
        for (wheel, w) in unit.wheels.iter().enumerate() {
            let k = wheel + 1;
            let reaction = match w.state {
                WheelState::OnStop { stop_reaction } => stop_reaction,
                _ => 0.0,
            };
            c.push(|| format!("unit{u}_wheel{k}_load_n"), Cell::Number(w.load));
            c.push(
                || format!("unit{u}_wheel{k}_arm_angle_deg"),
                Cell::Number(w.arm_angle.to_degrees()),
            );
            c.push(
                || format!("unit{u}_wheel{k}_state"),
                Cell::Word(state_name(w.state)),
            );
            c.push(
                || format!("unit{u}_wheel{k}_stop_reaction_n"),
                Cell::Number(reaction),
            );
        }
    }
    c.push(|| "status".to_string(), Cell::Word("ok"));
    c.cells
}

fn write_csv_cell(out: &mut String, cell: &Cell) {
    let _ = match cell {
        Cell::Number(value) => write!(out, "{value:.6}"),
        Cell::Count(count) => write!(out, "{count}"),
        Cell::Word(word) => write!(out, "{word}"),
        Cell::Empty => Ok(()),
    };
}

fn write_json_cell(out: &mut String, cell: &Cell) {
    let _ = match cell {
        Cell::Number(value) if value.is_finite() => write!(out, "{value}"),
        Cell::Number(_) => write!(out, "null"),
        Cell::Count(count) => write!(out, "{count}"),
        Cell::Word(word) => write!(out, "\"{word}\""),
        Cell::Empty => write!(out, "null"),
    };
}

/// One `--over PATH=FROM:TO:STEP` axis: the values it takes, as override texts.
struct Axis {
    path: String,
    values: Vec<String>,
}

fn axis(spec: &str) -> Result<Axis, Failure> {
    let bad = |why: &str| {
        bad_input(format!(
            "--over {spec}: {why} (expected PATH=FROM:TO:STEP, e.g. units[*].mass_kg=400:500:25)"
        ))
    };
    let (path, range) = spec.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let parts: Vec<&str> = range.split(':').collect();
    let [from, to, step] = parts.as_slice() else {
        return Err(bad("need three numbers FROM:TO:STEP"));
    };
    let number = |text: &str| text.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(from), Some(to), Some(step)) = (number(from), number(to), number(step)) else {
        return Err(bad("FROM, TO and STEP must be finite numbers"));
    };
    let values = values_by_step(from, to, step, 10_000_000)
        .map_err(|error| match error {
            GridError::TooManyPoints { .. } => bad("more than 10 million values"),
            _ => bad("need STEP > 0 and FROM ≤ TO"),
        })?
        .iter()
        .map(|value| format!("{value}"))
        .collect();
    Ok(Axis {
        path: path.trim().to_string(),
        values,
    })
}

/// The column names, the formatted rows (one text, newline-terminated) and the number of
/// rows without an attitude of one vehicle's stroke sweep.
type Block = (Vec<String>, String, usize);

/// One vehicle's stroke sweep, formatted.
fn lines(
    vehicle: &atv_vehicle::Vehicle,
    prefix: &str,
    changes: &[f64],
    format: SweepFormat,
    compact: bool,
    progress: &indicatif::ProgressBar,
) -> Result<Block, Failure> {
    let points: Vec<Vec<f64>> = changes
        .iter()
        .map(|&d| vec![d / MM; vehicle.cylinder_count()])
        .collect();
    let results = atv_dynamics::sweep::sweep_strokes_serial(vehicle, &points);
    // The column names depend on the vehicle only; take them from the attitude at neutral
    // so that a row without an attitude still has its columns.
    let mut header = Vec::new();
    let neutral = StaticSolver::new(vehicle)
        .solve_common(0.0)
        .map_err(|error| solve_failure(error, "--vehicle (at neutral strokes)"))?;
    row(0.0, &neutral, compact, Some(&mut header));
    let columns = header.len();
    let mut out = String::with_capacity(changes.len() * if compact { 400 } else { 1600 });
    let mut failed = 0;
    for (result, change_mm) in results.into_iter().zip(changes) {
        let cells = match result {
            Ok(attitude) => row(*change_mm, &attitude, compact, None),
            // A stroke at which this vehicle has no attitude (a long chain bent so far that
            // an end unit would need its arms past the vertical, or a part below the
            // ground): the row says so and the sweep goes on.
            Err(error) => {
                failed += 1;
                let mut cells = vec![Cell::Number(*change_mm)];
                cells.resize_with(columns - 1, || Cell::Empty);
                cells.push(Cell::Word(match error {
                    SolveError::BelowGround { .. } => "below-ground",
                    SolveError::Stroke(_) => "stroke-out-of-range",
                    _ => "no-equilibrium",
                }));
                cells
            }
        };
        match format {
            SweepFormat::Csv => {
                out.push_str(prefix);
                for (i, cell) in cells.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    write_csv_cell(&mut out, cell);
                }
            }
            SweepFormat::Jsonl => {
                out.push('{');
                out.push_str(prefix);
                for (i, cell) in cells.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    let _ = write!(out, "\"{}\":", header.get(i).map_or("", String::as_str));
                    write_json_cell(&mut out, cell);
                }
                out.push('}');
            }
        }
        out.push('\n');
    }
    progress.inc(changes.len() as u64);
    Ok((header, out, failed))
}

/// Runs `atv sweep`.
pub fn run(source: &VehicleSource, args: &SweepArgs) -> Result<String, Failure> {
    use rayon::prelude::*;

    let axes = args
        .over
        .iter()
        .map(|spec| axis(spec))
        .collect::<Result<Vec<_>, _>>()?;
    if axes.len() > 2 {
        return Err(bad_input(
            "--over: at most two parameters (a two-dimensional design sweep)",
        ));
    }
    // Every combination of the axes' values, first axis slowest.
    let mut combinations: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for axis in &axes {
        combinations = combinations
            .into_iter()
            .flat_map(|done| {
                axis.values.iter().map(move |value| {
                    let mut next = done.clone();
                    next.push((axis.path.clone(), value.clone()));
                    next
                })
            })
            .collect();
    }
    let vehicles = combinations
        .iter()
        .map(|combination| {
            let extra = combination
                .iter()
                .map(|(path, value)| {
                    format!("{path}={value}")
                        .parse::<atv_vehicle::Override>()
                        .map_err(|error| bad_input(format!("--over: {error}")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let named = combination
                .iter()
                .map(|(path, value)| format!("{path}={value}"))
                .collect::<Vec<_>>()
                .join(" ");
            source
                .load_with(&extra)
                .map(|loaded| loaded.vehicle)
                .map_err(|failure| match failure {
                    Failure::BadInput(error) => bad_input(format!("--over {named}: {error:#}")),
                    other => other,
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut changes_mm: Option<Vec<f64>> = None;
    for vehicle in &vehicles {
        let (low, high) = default_range_mm(vehicle.joints());
        let from = args.stroke_change_mm.or(args.from_mm).unwrap_or(low);
        let to = args.stroke_change_mm.or(args.to_mm).unwrap_or(high);
        for (flag, value) in [("--from-mm", from), ("--to-mm", to)] {
            if value < low - 1e-9 || value > high + 1e-9 {
                return Err(bad_input(format!(
                    "{flag} {value}: outside the stroke-change range every cylinder takes, {low} to {high} mm"
                )));
            }
        }
        if changes_mm.is_none() {
            changes_mm = Some(stroke_changes_mm(from, to, args.step_mm)?);
        }
    }
    let changes = changes_mm.unwrap_or_default();
    let total = (changes.len() * vehicles.len()) as u64;
    // A progress bar on a terminal only (indicatif hides it otherwise); stdout stays data.
    let progress = if total >= 20_000 {
        indicatif::ProgressBar::new(total).with_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} solves, {per_sec}, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    // What leads each row: the design values (CSV cells or JSON fields).
    let prefixes: Vec<String> = combinations
        .iter()
        .map(|combination| match args.format {
            SweepFormat::Csv => combination
                .iter()
                .map(|(_, value)| format!("{value},"))
                .collect(),
            SweepFormat::Jsonl => combination
                .iter()
                .map(|(path, value)| format!("\"{path}\":{value},"))
                .collect(),
        })
        .collect();
    let blocks: Vec<Result<Block, Failure>> = if vehicles.len() == 1 {
        // One vehicle: parallel over chunks of the stroke grid.
        let chunks: Vec<&[f64]> = changes.chunks(256).collect();
        chunks
            .par_iter()
            .map(|chunk| {
                lines(
                    &vehicles[0],
                    &prefixes[0],
                    chunk,
                    args.format,
                    args.compact,
                    &progress,
                )
            })
            .collect()
    } else {
        vehicles
            .par_iter()
            .zip(prefixes.par_iter())
            .map(|(vehicle, prefix)| {
                lines(
                    vehicle,
                    prefix,
                    &changes,
                    args.format,
                    args.compact,
                    &progress,
                )
            })
            .collect()
    };
    progress.finish_and_clear();
    let mut out = String::new();
    let mut failed = 0;
    for (index, block) in blocks.into_iter().enumerate() {
        let (header, rows, block_failed) = block?;
        failed += block_failed;
        if index == 0 && args.format == SweepFormat::Csv {
            let mut names: Vec<String> = axes.iter().map(|a| a.path.clone()).collect();
            names.extend(header);
            out.push_str(&names.join(","));
            out.push('\n');
        }
        out.push_str(&rows);
    }
    if failed > 0 {
        eprintln!(
            "atv sweep: {failed} of {total} rows have no attitude (status column: no-equilibrium or below-ground; \
             their values are left empty)"
        );
    }
    Ok(out)
}
