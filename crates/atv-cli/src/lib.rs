//! The `atv` command: everything a vehicle engineer asks of the model, from a shell.
//!
//! This crate owns argument parsing, unit conversion at the boundary (mm, degrees in
//! flags and output; SI inside), and formatting as tables, JSON and CSV. The model lives
//! in the library crates; `src/main.rs` only calls [`main`].
//!
//! Exit codes: 0 success, 2 bad input (message on stderr, nothing on stdout), 1 internal
//! failure.
//!
//! ```
//! use atv_cli::run_to_string;
//!
//! let json = run_to_string(["atv", "mechanism", "--format", "json"]).unwrap();
//! assert!(json.contains("\"relative_pitch_full_retraction_deg\""));
//! ```

mod chain;
mod commands;
mod failure;
mod files;
mod flags;
mod grid;
mod placement;
mod render;
mod source;
mod strokes;

use std::ffi::OsString;
use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use failure::Failure;

const ABOUT: &str =
    "Pitch attitude, mechanism capacity and obstacle capability of articulated tracked vehicles";

const LONG_ABOUT: &str = "\
atv models the pitch motion of an articulated tracked vehicle: a chain of 2 to 8 tracked
units, each on torsion-bar road wheels, joined by links whose two hydraulic cylinders pitch
each unit about its hitch. It began as the two-unit model of Li et al., Biomimetics 2026,
11, 121, which it reproduces (atv report).

Every command reads a vehicle file (--vehicle FILE, JSON; without it, the paper's vehicle)
and takes --set PATH=VALUE to change one field for a parameter study. Quantities carry their
unit in their name, in flags and in output: stroke_change_mm, eta1_deg, load_n.";

const AFTER_HELP: &str = "\
Examples:
  atv report                             what the vehicle can do, and the paper comparison
  atv report --out results               ... plus tables (Markdown, CSV) and figures (SVG)
  atv mechanism                          reach and moment capacity of the pitch mechanism
  atv attitude --stroke-change-mm -26    attitude, wheel loads and moments at a stroke
  atv sweep --step-mm 0.5 > sweep.csv    Figures 13-18 and 20 data, one row per stroke
  atv capability --wall-height-mm 400    highest climbable wall; strokes for a 400 mm wall
  atv pressure --stroke-change-mm 10     track pressure, linear and quadratic
  atv drive --eta1-deg 3                 traction split and joint forces at 3 m/s
  atv drive --relative-pitch-deg 3 --accel-from -5 --accel-to 5 --accel-step 0.05 --format csv
  atv plan --wall-height-mm 400          five-phase plan to climb a 400 mm wall
  atv mechanism --curve --format csv     Figures 11-12 data, one row per mm of stroke
  atv vehicle --format json              the vehicle and its level geometry
  atv vehicle check my-vehicle.json      list every problem in a vehicle file
  atv draw --stroke-change-mm -26 --out pose.svg   the pose, drawn to scale
  atv plan --wall-height-mm 400 --animate crossing.html   the plan animated (HTML)
  atv fit --data measured.csv --free 'units[*].suspension.torsion_stiffness_n_m_per_rad=60:250'
                                         calibrate a field to measurements, with its interval
  atv terrain wall --height-mm 400 --width-mm 100 > wall.json   a terrain file for a wall
  atv terrain check wall.json            list every problem in a terrain file
  atv attitude --stroke-change-mm 10 --set units[*].suspension.torsion_stiffness_n_m_per_rad=61.5

Exit status: 0 success, 2 bad input (message on stderr), 1 internal failure.";

/// The `atv` command line.
#[derive(Debug, Parser)]
#[command(name = "atv", version, about = ABOUT, long_about = LONG_ABOUT, after_help = AFTER_HELP)]
pub struct Cli {
    #[command(flatten)]
    source: source::VehicleSource,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Show the validated vehicle and what follows from it standing level; `check` a file.
    Vehicle(commands::vehicle::VehicleArgs),
    /// Reach and moment capacity of the pitch mechanism over its stroke range (Section 4.2).
    Mechanism(commands::mechanism::MechanismArgs),
    /// Where the vehicle comes to rest for given cylinder strokes (Section 4.3).
    Attitude(commands::attitude::AttitudeArgs),
    /// The static attitude over a range of stroke changes, one row each (Figures 13-18, 20).
    Sweep(commands::sweep::SweepArgs),
    /// The highest wall the vehicle can climb by pitching; what a given wall needs (4.3.4).
    Capability(commands::capability::CapabilityArgs),
    /// Track-ground pressure under each unit at rest, linear and quadratic (Figures 7, 21).
    Pressure(commands::pressure::PressureArgs),
    /// Traction split and joint forces at a steady speed and acceleration (5.1-5.2).
    Drive(commands::drive::DriveArgs),
    /// A feasible cylinder and sprocket plan for climbing a vertical wall (5.3).
    Plan(commands::plan::PlanArgs),
    /// The main job: one screen on what the vehicle can do; tables and figures with --out.
    Report(commands::report::ReportArgs),
    /// Calibrate vehicle-file fields to measured attitudes (least squares, with intervals).
    Fit(commands::fit::FitArgs),
    /// Draw the vehicle in the pose `atv attitude` solves: an SVG side view.
    Draw(commands::draw::DrawArgs),
    /// A terrain file for a common obstacle (step, wall, trench, stairs, slope); `check` a file.
    Terrain(commands::terrain::TerrainArgs),
    /// Drive over a terrain under a stroke schedule: the attitude at every step and a verdict.
    Cross(commands::cross::CrossArgs),
}

/// Runs a parsed command line, writing what it prints to `out`. Commands build their
/// whole output before writing it (a failure leaves `out` untouched); `atv sweep` streams
/// its rows after checking all of its input.
pub fn run(cli: &Cli, out: &mut dyn Write) -> Result<(), Failure> {
    let text = match &cli.command {
        Command::Vehicle(args) => commands::vehicle::run(&cli.source, args),
        Command::Mechanism(args) => commands::mechanism::run(&cli.source, args),
        Command::Attitude(args) => commands::attitude::run(&cli.source, args),
        Command::Sweep(args) => return commands::sweep::run(&cli.source, args, out),
        Command::Capability(args) => commands::capability::run(&cli.source, args),
        Command::Pressure(args) => commands::pressure::run(&cli.source, args),
        Command::Drive(args) => commands::drive::run(&cli.source, args),
        Command::Plan(args) => commands::plan::run(&cli.source, args),
        Command::Report(args) => commands::report::run(&cli.source, args),
        Command::Fit(args) => commands::fit::run(&cli.source, args),
        Command::Draw(args) => commands::draw::run(&cli.source, args),
        Command::Terrain(args) => commands::terrain::run(args),
        Command::Cross(args) => commands::cross::run(&cli.source, args),
    }?;
    out.write_all(text.as_bytes()).map_err(Failure::Write)
}

/// Parses `args` and runs them; for tests and embedding. Usage errors become
/// [`Failure::BadInput`] with clap's message.
pub fn run_to_string<I, T>(args: I) -> Result<String, Failure>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = Cli::try_parse_from(args).map_err(|error| Failure::BadInput(error.into()))?;
    let mut out = Vec::new();
    run(&cli, &mut out)?;
    String::from_utf8(out).map_err(|error| Failure::Internal(error.into()))
}

/// The `atv` process: parse, run, print, exit.
pub fn main() -> ExitCode {
    // clap prints help and version to stdout with exit 0, and usage errors to stderr with
    // exit 2, which is the convention here too.
    let cli = Cli::parse();
    let stdout = std::io::stdout();
    // Rows leave in blocks, not line by line (stdout is line-buffered on a terminal).
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let result = run(&cli, &mut out).and_then(|()| out.flush().map_err(Failure::Write));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`atv ... | head`) is the reader's choice, not a failure.
        Err(Failure::Write(error)) if error.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::SUCCESS
        }
        Err(failure) => {
            // Nothing more goes to stdout after a failure; what was written stays written.
            let _ = out.flush();
            failure::note(&failure);
            failure.exit_code()
        }
    }
}
