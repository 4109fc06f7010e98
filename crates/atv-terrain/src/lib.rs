//! Terrain for `atv`: the ground a vehicle stands on and crosses, as a 2-D profile.
//!
//! A terrain file is JSON, `{"name": "...", "points_mm": [[x, z], ...]}`: a polyline of
//! points in mm, left to right (x forward, z up), flat beyond its ends, a vertical face
//! where two consecutive points share an x. This crate reads such a file the way
//! `atv-vehicle` reads vehicle files (byte-order mark skipped, syntax errors with line and
//! column, schema errors with the field path, every validation problem listed with its
//! path), into a [`Profile`] in SI units; [`Obstacle`] makes the file for a step up or
//! down, a wall, a trench, stairs or a slope.
//!
//! The contact model asks a [`Ground`] for heights, for the lowest centre of a wheel
//! envelope resting on it ([`Ground::centre_height`]: the profile dilated by the circle),
//! whether a stretch is level ([`Ground::level_centre_height`]) and for the nearest point
//! to a circle ([`Ground::nearest`]). [`Flat`] is the paper's level ground and gives
//! today's numbers exactly; [`Shifted`] places a ground under a vehicle frame.
//!
//! This crate knows nothing of vehicles beyond the file conventions it shares with them
//! and does no file or terminal I/O: callers pass text.
//!
//! ```
//! use atv_terrain::{Ground, Obstacle, Profile, load};
//!
//! let file = Obstacle::StepUp { height_mm: 200.0 }.terrain(1000.0)?;
//! let step = Profile::try_from(&file)?;
//! assert_eq!(step.height_at(0.5), 0.0);
//! assert!((step.height_at(1.5) - 0.2).abs() < 1e-15);
//! // A wheel envelope of 108 mm resting on the step's edge, 50 mm short of the face.
//! let centre = step.centre_height(0.95, 0.108);
//! assert!((centre - (0.2 + (0.108_f64.powi(2) - 0.05_f64.powi(2)).sqrt())).abs() < 1e-12);
//! let text = r#"{"name": "kerb", "points_mm": [[0, 0], [500, 0], [500, 150]]}"#;
//! assert_eq!(load(text)?.points().len(), 3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod profile;
mod raw;
mod shorthand;

pub use profile::{
    Face, Flat, Ground, MAX_COORDINATE_MM, MAX_POINTS, Nearest, Point, Profile, Shifted,
};
pub use raw::RawTerrain;
pub use shorthand::{DEFAULT_AT_MM, MAX_SIZE_MM, MAX_STAIRS, MIN_SIZE_MM, Obstacle};

use atv_vehicle::{ValidationErrors, VehicleError};
use thiserror::Error;

/// Why a terrain could not be loaded.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// The text is not JSON, or does not fit the schema (the same messages as a vehicle
    /// file's: line and column, or the field path).
    #[error(transparent)]
    Parse(VehicleError),
    /// The file fits the schema but is not a profile.
    #[error(transparent)]
    Invalid(#[from] ValidationErrors),
}

/// Reads terrain-file text into its raw form: JSON syntax and schema only.
pub fn parse_raw(text: &str) -> Result<RawTerrain, TerrainError> {
    atv_vehicle::parse_document(text, "terrain").map_err(TerrainError::Parse)
}

/// Reads and validates a terrain file.
pub fn load(text: &str) -> Result<Profile, TerrainError> {
    Ok(Profile::try_from(&parse_raw(text)?)?)
}

#[cfg(test)]
mod tests;
