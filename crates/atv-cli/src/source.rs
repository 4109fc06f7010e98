//! Where the vehicle comes from: `--vehicle FILE` (or the embedded paper vehicle) and
//! `--set PATH=VALUE` overrides. Shared by every command.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use atv_terrain::Profile;
use atv_vehicle::{Override, PAPER_VEHICLE_JSON, RawVehicle, Vehicle, VehicleError};
use clap::Args;

use crate::failure::Failure;

/// The vehicle options every command takes.
#[derive(Debug, Clone, Args)]
pub struct VehicleSource {
    /// Vehicle file (JSON, see fixtures/vehicles/paper.json). Default: the paper's vehicle.
    #[arg(long, global = true, value_name = "FILE")]
    vehicle: Option<PathBuf>,

    /// Override one vehicle-file field, e.g. units[*].suspension.torsion_stiffness_n_m_per_rad=61.5
    /// (`[*]` = every element). Repeatable; applied in order, then validated like a file.
    #[arg(long = "set", global = true, value_name = "PATH=VALUE")]
    overrides: Vec<Override>,
}

/// A loaded vehicle with the file form it came from (after overrides).
pub struct Loaded {
    /// The file as read, with overrides applied.
    pub raw: RawVehicle,
    /// The validated vehicle.
    pub vehicle: Vehicle,
}

/// Largest vehicle or terrain file read, bytes: a real vehicle file is a few kilobytes,
/// a terrain of 40,000 points fits.
pub const MAX_VEHICLE_FILE_BYTES: u64 = 1 << 20;

/// Reads a vehicle file's text, at most [`MAX_VEHICLE_FILE_BYTES`]; a missing, unreadable
/// or oversized file is bad input naming the path.
pub fn read_file(path: &Path) -> Result<String, Failure> {
    read_text(path, "vehicle file", MAX_VEHICLE_FILE_BYTES)
}

/// Reads the text of `what` (for messages, e.g. "measurements file") at `path`, at most
/// `max_bytes`; a missing, unreadable or oversized file is bad input naming the path.
pub fn read_text(path: &Path, what: &str, max_bytes: u64) -> Result<String, Failure> {
    use std::io::Read as _;
    let fail =
        |why: String| Failure::BadInput(anyhow!("cannot read {what} {}: {why}", path.display()));
    let file = std::fs::File::open(path).map_err(|error| fail(error.to_string()))?;
    let mut text = String::new();
    // One byte past the cap tells an oversized file from one exactly at it.
    file.take(max_bytes + 1)
        .read_to_string(&mut text)
        .map_err(|error| fail(error.to_string()))?;
    if text.len() as u64 > max_bytes {
        return Err(fail(format!(
            "larger than {max_bytes} bytes, far beyond any {what}"
        )));
    }
    Ok(text)
}

/// The message for a vehicle that cannot be loaded, naming the file.
pub fn describe(origin: &str, error: &VehicleError) -> String {
    match error {
        VehicleError::Override(error) => format!("--set: {error}"),
        VehicleError::Invalid(errors) => format!("{origin}: {errors}"),
        other => format!("{origin}: {other}"),
    }
}

/// Reads and validates a terrain file (`--terrain FILE`); every problem is bad input
/// naming the file.
pub fn load_terrain(path: &Path) -> Result<Profile, Failure> {
    let text = read_text(path, "terrain file", MAX_VEHICLE_FILE_BYTES)?;
    atv_terrain::load(&text)
        .map_err(|error| Failure::BadInput(anyhow!("terrain file {}: {error}", path.display())))
}

impl VehicleSource {
    /// Human name of the source, for messages.
    pub fn origin(&self) -> String {
        match &self.vehicle {
            Some(path) => format!("vehicle file {}", path.display()),
            None => "embedded paper vehicle".to_string(),
        }
    }

    /// Loads `text` (from `origin`) with this source's overrides.
    pub fn load_text(&self, origin: &str, text: &str) -> Result<Loaded, Failure> {
        let fail = |error: VehicleError| Failure::BadInput(anyhow!(describe(origin, &error)));
        let raw = atv_vehicle::parse_raw(text).map_err(fail)?;
        let raw = atv_vehicle::apply_overrides(&raw, &self.overrides).map_err(fail)?;
        let vehicle = Vehicle::try_from(&raw).map_err(|errors| fail(errors.into()))?;
        Ok(Loaded { raw, vehicle })
    }

    /// Loads the chosen vehicle.
    pub fn load(&self) -> Result<Loaded, Failure> {
        match &self.vehicle {
            Some(path) => self.load_text(&self.origin(), &read_file(path)?),
            None => self.load_text(&self.origin(), PAPER_VEHICLE_JSON),
        }
    }
}
