//! `atv report`: the main job — one screen on what the vehicle can do, and with `--out` the
//! tables (Markdown and CSV) and figures (SVG); for the paper's vehicle, the comparison
//! with every printed number of the paper.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use atv_planning::capability::CapabilityError;
use atv_report::ReportError;
use atv_report::summary::vehicle_report;
use clap::Args;

use crate::failure::{Failure, bad_input, internal};
use crate::files::write_atomically;
use crate::source::VehicleSource;

/// `atv report [--out DIR]`.
#[derive(Debug, Args)]
#[command(after_help = "\
Prints: the pitch mechanism's reach and capacity (of joint 1 for a chain of more than two
units), the climbable wall against the level first-unit sprocket height, and the plan for a
400 mm wall if the vehicle can climb it (each crossing phase's stroke change, on the joint
that drives it; for more than two units the driving joints are listed). For the paper's
vehicle (no --vehicle, no --set) it adds how many of the paper's printed numbers the model
reproduces.

With --out DIR (created if missing) it also writes: summary.md; mechanism.csv,
capability.csv, plan-phases.csv, plan-trajectory.csv; figures/*.svg (the paper's
Figures 7, 11-18, 20-27, 29-30 for this vehicle); and for the paper's vehicle
reproduction.md and reproduction.csv. Everything is computed before the first file is
written, and each file is written whole (through a temporary name), so a failure leaves
no half-written file.")]
pub struct ReportArgs {
    /// Directory for the tables and figures.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

fn write_all(directory: &Path, files: &[(String, String)]) -> Result<(), Failure> {
    if directory.exists() && !directory.is_dir() {
        return Err(bad_input(format!(
            "--out {}: exists and is not a directory",
            directory.display()
        )));
    }
    let fail = |what: &str, path: &Path, error: std::io::Error| {
        Failure::BadInput(anyhow!(
            "--out {}: cannot {what} {}: {error}",
            directory.display(),
            path.display()
        ))
    };
    for (name, text) in files {
        let path = directory.join(name);
        let parent = path.parent().unwrap_or(directory);
        std::fs::create_dir_all(parent).map_err(|e| fail("create", parent, e))?;
        write_atomically(&path, text).map_err(|(at, e)| fail("write", &at, e))?;
    }
    Ok(())
}

/// Runs `atv report`.
pub fn run(source: &VehicleSource, args: &ReportArgs) -> Result<String, Failure> {
    let loaded = source.load()?;
    let report =
        vehicle_report(&loaded.vehicle, args.out.is_some()).map_err(|error| match error {
            // A vehicle that stands at no stroke is the vehicle file's.
            ReportError::Capability(CapabilityError::NowhereStands { .. }) => bad_input(error),
            other => internal(other),
        })?;
    let mut out = report.summary;
    if let Some(directory) = &args.out {
        write_all(directory, &report.files)?;
        let _ = writeln!(
            out,
            "\nwrote {} files to {}",
            report.files.len(),
            directory.display()
        );
    }
    Ok(out)
}
