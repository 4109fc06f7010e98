//! `atv sweep`: the static attitude over a range of stroke changes, one flat row each
//! (the data of the paper's Figures 13-18 and 20).

use std::io::Write;

use atv_dynamics::sweep::{DESIGN_CHUNK, DesignAxis, DesignSweep, DesignSweepError, Strokes};
use atv_numeric::GridError;
use atv_records::SweepColumns;
use atv_records::sweep::{SweepRow, csv_header, csv_prefix, json_prefix};
use clap::{Args, ValueEnum};

use crate::failure::{Failure, bad_input};
use crate::grid::{default_range_mm, round_mm, stroke_grid_mm, values_by_step};
use crate::source::{VehicleSource, describe};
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

/// One `--over PATH=FROM:TO:STEP` axis: the field and the values it takes.
fn axis(spec: &str) -> Result<DesignAxis, Failure> {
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
    let values = values_by_step(from, to, step, 10_000_000).map_err(|error| match error {
        GridError::TooManyPoints { .. } => bad("more than 10 million values"),
        _ => bad("need STEP > 0 and FROM ≤ TO"),
    })?;
    Ok(DesignAxis::new(path.trim(), values))
}

/// Chunks solved in parallel before their rows are written: bounds the memory a sweep
/// holds (a few megabytes) whatever its length.
const WINDOW: usize = 16;

/// Most rows a sweep (every `--over` combination times every stroke) may have.
const MAX_SWEEP_ROWS: usize = crate::grid::MAX_ROWS;

/// The strokes of a sweep, from its millimetre grid: each point rounded by
/// [`round_mm`] and converted to metres, computed when asked (a sweep may be too long to
/// hold them).
struct GridStrokes(atv_numeric::Grid);

impl Strokes for GridStrokes {
    fn stroke_count(&self) -> usize {
        self.0.len()
    }
    fn stroke_at(&self, index: usize) -> f64 {
        self.0.clone().nth(index).map_or(f64::NAN, round_mm) / MM
    }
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

/// How a design sweep's failure reaches the user: every one is the input's.
fn design_failure(source: &VehicleSource, error: DesignSweepError) -> Failure {
    match error {
        DesignSweepError::Vehicle { combination, error } => bad_input(format!(
            "--over {combination}: {}",
            describe(&source.origin(), &error)
        )),
        other => bad_input(format!("--over: {other}")),
    }
}

/// Runs `atv sweep`, writing rows to `out` as they are solved, in order, holding at most
/// [`WINDOW`] chunks at a time. Everything that can be wrong with the input (flags, every
/// `--over` combination, the strokes) is checked before the first byte is written.
pub fn run(source: &VehicleSource, args: &SweepArgs, out: &mut dyn Write) -> Result<(), Failure> {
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
    let loaded = source.load()?;
    let probe = DesignSweep::new(&loaded.vehicle, axes.clone(), &[][..])
        .map_err(|error| design_failure(source, error))?;
    // Every combination validated like a file, and its stroke range checked, before any
    // output (the vehicles are rebuilt as they are solved, so memory stays flat).
    let mut changes_mm: Option<atv_numeric::Grid> = None;
    let mut columns: Option<SweepColumns> = None;
    for index in 0..combinations {
        let vehicle = probe
            .vehicle(index)
            .map_err(|error| design_failure(source, error))?;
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
        if columns.is_none() {
            columns = Some(
                SweepColumns::of(&vehicle, args.compact)
                    .map_err(|error| solve_failure(error, "--vehicle (at neutral strokes)"))?,
            );
        }
    }
    let (Some(changes), Some(columns)) = (changes_mm, columns) else {
        return Ok(());
    };
    let strokes = GridStrokes(changes);
    let sweep = DesignSweep::new(&loaded.vehicle, axes, &strokes)
        .map_err(|error| design_failure(source, error))?;
    // The work: (combination, chunk of strokes), in output order, split into shards.
    let items = sweep.chunk_count();
    let first = items * (shard_index - 1) / shard_count;
    let last = items * shard_index / shard_count;
    let total = ((last - first) * DESIGN_CHUNK).min(strokes.stroke_count() * combinations) as u64;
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
    let paths: Vec<&str> = sweep.axes().iter().map(|a| a.path.as_str()).collect();
    let write = |out: &mut dyn Write, text: &str| -> Result<(), Failure> {
        out.write_all(text.as_bytes()).map_err(Failure::Write)
    };
    if shard_index == 1 && args.format == SweepFormat::Csv {
        write(out, &csv_header(&paths, &columns))?;
    }
    let mut failed = 0;
    let mut start = first;
    while start < last {
        let end = (start + WINDOW * rayon::current_num_threads().max(1)).min(last);
        let chunks = sweep.solve_chunks(start..end, |solved| progress.inc(solved as u64));
        for chunk in chunks {
            let chunk = chunk.map_err(|error| design_failure(source, error))?;
            let values: Vec<(&str, f64)> = paths.iter().copied().zip(chunk.values).collect();
            let mut text =
                String::with_capacity(chunk.results.len() * if args.compact { 400 } else { 1600 });
            let prefix = match args.format {
                SweepFormat::Csv => csv_prefix(&values),
                SweepFormat::Jsonl => json_prefix(&values),
            };
            for (stroke, result) in &chunk.results {
                // A stroke at which this vehicle has no attitude (a long chain bent so far
                // that an end unit would need its arms past the vertical, or a part below
                // the ground): the row says so and the sweep goes on.
                let row = SweepRow::of_result(&columns, *stroke, result);
                failed += usize::from(!row.is_solved());
                match args.format {
                    SweepFormat::Csv => row.write_csv(&prefix, &mut text),
                    SweepFormat::Jsonl => row.write_json(&columns, &prefix, &mut text),
                }
            }
            write(out, &text)?;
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
