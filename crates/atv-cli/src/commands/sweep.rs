//! `atv sweep`: the static attitude over a range of stroke changes, one flat row each
//! (the data of the paper's Figures 13-18 and 20).

use std::fmt::Write as _;
use std::io::Write;

use atv_dynamics::{SolveError, StaticAttitude, StaticSolver, WheelState};
use clap::{Args, ValueEnum};

use crate::chain::state_name;
use crate::failure::{Failure, bad_input};
use crate::grid::{default_range_mm, round_mm, stroke_grid_mm, values_by_step};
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
for long sweeps. --compact drops the per-wheel columns. Rows are written as they are
solved, in order, in constant memory; --shard I/N splits a long sweep into parts for a
batch system (see the README).

The last column, status, is ok, or, for a stroke at which the vehicle has no physical
attitude: cannot-stand (the chain tips until a unit's road-wheel arms pass the vertical, as
a long chain bent far enough does), below-ground (it would rest with a rigid part in the
ground: interference) or no-equilibrium (the solver failed); such rows keep their stroke
and leave the other values empty (left out in JSON lines), and a note on stderr counts
them. `atv vehicle check FILE` lists the common strokes at which a vehicle stands.")]
pub struct SweepArgs {
    /// First stroke change, mm. Default: full retraction.
    #[arg(value_parser = crate::flags::STROKE_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    from_mm: Option<f64>,

    /// Last stroke change, mm. Default: full extension.
    #[arg(value_parser = crate::flags::STROKE_MM.parser(), long, value_name = "MM", allow_hyphen_values = true)]
    to_mm: Option<f64>,

    /// Step, mm.
    #[arg(value_parser = crate::flags::STEP_MM.parser(),
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    step_mm: f64,

    /// A single stroke change instead of a range, mm (for parameter sweeps).
    #[arg(value_parser = crate::flags::STROKE_MM.parser(), long, value_name = "MM", allow_hyphen_values = true, conflicts_with_all = ["from_mm", "to_mm"])]
    stroke_change_mm: Option<f64>,

    /// Sweep a vehicle-file field too: PATH=FROM:TO:STEP in the field's own unit, e.g.
    /// units[*].suspension.torsion_stiffness_n_m_per_rad=60:180:10. Twice for a 2-D grid.
    #[arg(long, value_name = "PATH=FROM:TO:STEP")]
    over: Vec<String>,

    /// Leave out the per-wheel columns.
    #[arg(long)]
    compact: bool,

    /// Only part I of N (1-based), e.g. 2/8: the N parts, run anywhere, concatenate in
    /// order into exactly the whole sweep (the CSV header comes with part 1).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,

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
        // Never written: JSON lines leave such keys out.
        Cell::Empty => Ok(()),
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

/// Rows solved together by one thread, warm-starting each from the one before: fixed, so
/// the output is the same on any number of threads and in any shard.
const CHUNK: usize = 256;

/// Chunks solved in parallel before their rows are written: bounds the memory a sweep
/// holds (a few megabytes) whatever its length.
const WINDOW: usize = 16;

/// Most rows a sweep (every `--over` combination times every stroke) may have.
const MAX_SWEEP_ROWS: usize = crate::grid::MAX_ROWS;

/// The formatted rows (newline-terminated) of one chunk and how many have no attitude.
type Block = (String, usize);

/// The column names of a vehicle's rows: they depend on the vehicle only, so they come
/// from its attitude at neutral.
fn columns(vehicle: &atv_vehicle::Vehicle, compact: bool) -> Result<Vec<String>, Failure> {
    let neutral = StaticSolver::new(vehicle)
        .solve_common(0.0)
        .map_err(|error| solve_failure(error, "--vehicle (at neutral strokes)"))?;
    let mut header = Vec::new();
    row(0.0, &neutral, compact, Some(&mut header));
    Ok(header)
}

/// One chunk of one vehicle's stroke sweep, formatted.
fn lines(
    vehicle: &atv_vehicle::Vehicle,
    header: &[String],
    prefix: &str,
    changes: &[f64],
    format: SweepFormat,
    compact: bool,
) -> Block {
    let points: Vec<Vec<f64>> = changes
        .iter()
        .map(|&d| vec![d / MM; vehicle.cylinder_count()])
        .collect();
    let results = atv_dynamics::sweep::sweep_strokes_serial(vehicle, &points);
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
                    SolveError::CannotStand { .. } => "cannot-stand",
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
                // A row without an attitude has its stroke and status only: no key stands
                // for a number that could not be computed.
                let mut first = true;
                for (i, cell) in cells.iter().enumerate() {
                    if matches!(cell, Cell::Empty) {
                        continue;
                    }
                    if !first {
                        out.push(',');
                    }
                    first = false;
                    let _ = write!(out, "\"{}\":", header.get(i).map_or("", String::as_str));
                    write_json_cell(&mut out, cell);
                }
                out.push('}');
            }
        }
        out.push('\n');
    }
    (out, failed)
}

/// `--shard I/N`: the I-th (1-based) of N parts.
fn shard(spec: &str) -> Result<(usize, usize), Failure> {
    let bad = || {
        bad_input(format!(
            "--shard {spec}: expected I/N with 1 ≤ I ≤ N, e.g. --shard 2/8"
        ))
    };
    let (index, count) = spec.split_once('/').ok_or_else(bad)?;
    let (Ok(index), Ok(count)) = (index.trim().parse::<usize>(), count.trim().parse::<usize>())
    else {
        return Err(bad());
    };
    if index == 0 || index > count {
        return Err(bad());
    }
    Ok((index, count))
}

/// The `--over` values of combination `index` (first axis slowest).
fn combination(axes: &[Axis], mut index: usize) -> Vec<(&str, &str)> {
    let mut values = vec![("", ""); axes.len()];
    for (slot, axis) in axes.iter().enumerate().rev() {
        let count = axis.values.len();
        values[slot] = (axis.path.as_str(), axis.values[index % count].as_str());
        index /= count;
    }
    values
}

/// The vehicle of one `--over` combination, validated like a file.
fn vehicle_of(
    source: &VehicleSource,
    values: &[(&str, &str)],
) -> Result<atv_vehicle::Vehicle, Failure> {
    let extra = values
        .iter()
        .map(|(path, value)| {
            format!("{path}={value}")
                .parse::<atv_vehicle::Override>()
                .map_err(|error| bad_input(format!("--over: {error}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let named = values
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
}

/// Runs `atv sweep`, writing rows to `out` as they are solved, in order, holding at most
/// [`WINDOW`] chunks at a time. Everything that can be wrong with the input (flags, every
/// `--over` combination, the strokes) is checked before the first byte is written.
pub fn run(source: &VehicleSource, args: &SweepArgs, out: &mut dyn Write) -> Result<(), Failure> {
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
    let (shard_index, shard_count) = match &args.shard {
        Some(spec) => shard(spec)?,
        None => (1, 1),
    };
    // Sized before anything is built: the product of the axes and the strokes.
    let combinations = axes
        .iter()
        .try_fold(1usize, |n, axis| n.checked_mul(axis.values.len()))
        .filter(|&n| n <= MAX_SWEEP_ROWS)
        .ok_or_else(|| {
            bad_input(format!(
                "--over: the combinations of {} values make more than {MAX_SWEEP_ROWS} rows",
                axes.iter()
                    .map(|a| a.values.len().to_string())
                    .collect::<Vec<_>>()
                    .join(" × ")
            ))
        })?;
    // Every combination validated like a file, and its stroke range checked, before any
    // output (the vehicles are rebuilt as they are solved, so memory stays flat).
    let mut changes_mm: Option<atv_numeric::Grid> = None;
    let mut header: Option<Vec<String>> = None;
    for index in 0..combinations {
        let values = combination(&axes, index);
        let vehicle = vehicle_of(source, &values)?;
        let (low, high) = default_range_mm(vehicle.joints());
        let from = args.stroke_change_mm.or(args.from_mm).unwrap_or(low);
        let to = args.stroke_change_mm.or(args.to_mm).unwrap_or(high);
        let flags = if args.stroke_change_mm.is_some() {
            ["--stroke-change-mm", "--stroke-change-mm"]
        } else {
            ["--from-mm", "--to-mm"]
        };
        for (flag, value) in flags.into_iter().zip([from, to]) {
            if !(value >= low - 1e-9 && value <= high + 1e-9) {
                return Err(bad_input(format!(
                    "{flag} {value}: outside the stroke-change range every cylinder takes, {low} to {high} mm"
                )));
            }
        }
        if changes_mm.is_none() {
            let changes = stroke_grid_mm(from, to, args.step_mm)?;
            if changes.len().saturating_mul(combinations) > MAX_SWEEP_ROWS {
                return Err(bad_input(format!(
                    "--over with --step-mm {}: {combinations} combinations × {} strokes make more than {MAX_SWEEP_ROWS} rows",
                    args.step_mm,
                    changes.len()
                )));
            }
            changes_mm = Some(changes);
        }
        if header.is_none() {
            header = Some(columns(&vehicle, args.compact)?);
        }
    }
    let Some(changes) = changes_mm else {
        return Ok(());
    };
    let header = header.unwrap_or_default();
    // The work: (combination, chunk of strokes), in output order, split into shards.
    let chunks_per_vehicle = changes.len().div_ceil(CHUNK);
    let items = combinations * chunks_per_vehicle;
    let first = items * (shard_index - 1) / shard_count;
    let last = items * shard_index / shard_count;
    let total = ((last - first) * CHUNK).min(changes.len() * combinations) as u64;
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
    let prefix_of = |values: &[(&str, &str)]| -> String {
        match args.format {
            SweepFormat::Csv => values
                .iter()
                .map(|(_, value)| format!("{value},"))
                .collect(),
            SweepFormat::Jsonl => values
                .iter()
                .map(|(path, value)| format!("\"{path}\":{value},"))
                .collect(),
        }
    };
    let write = |out: &mut dyn Write, text: &str| -> Result<(), Failure> {
        out.write_all(text.as_bytes()).map_err(Failure::Write)
    };
    if shard_index == 1 && args.format == SweepFormat::Csv {
        let mut names: Vec<String> = axes.iter().map(|a| a.path.clone()).collect();
        names.extend(header.iter().cloned());
        write(out, &(names.join(",") + "\n"))?;
    }
    let mut failed = 0;
    let mut start = first;
    while start < last {
        let end = (start + WINDOW * rayon::current_num_threads().max(1)).min(last);
        let blocks: Vec<Result<Block, Failure>> = (start..end)
            .into_par_iter()
            .map(|item| {
                let values = combination(&axes, item / chunks_per_vehicle);
                let chunk = item % chunks_per_vehicle;
                let rows: Vec<f64> = changes
                    .clone()
                    .skip(chunk * CHUNK)
                    .take(CHUNK)
                    .map(round_mm)
                    .collect();
                let vehicle = vehicle_of(source, &values)?;
                let block = lines(
                    &vehicle,
                    &header,
                    &prefix_of(&values),
                    &rows,
                    args.format,
                    args.compact,
                );
                progress.inc(rows.len() as u64);
                Ok(block)
            })
            .collect();
        for block in blocks {
            let (rows, block_failed) = block?;
            failed += block_failed;
            write(out, &rows)?;
        }
        start = end;
    }
    progress.finish_and_clear();
    if failed > 0 {
        crate::failure::note(format!(
            "atv sweep: {failed} rows have no attitude (status column: cannot-stand, below-ground or \
             no-equilibrium; their values are left empty)"
        ));
    }
    Ok(())
}
