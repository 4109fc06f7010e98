//! `--terrain FILE --position-mm X`: where on which ground a command stands the vehicle.

use std::path::PathBuf;

use atv_dynamics::{TerrainAttitude, solve_on_terrain};
use atv_terrain::Profile;
use atv_vehicle::Vehicle;
use clap::Args;

use crate::commands::attitude::terrain_failure;
use crate::failure::Failure;
use crate::source::load_terrain;

const MM: f64 = 1e-3;

/// A terrain and the position on it (both or neither).
#[derive(Debug, Clone, Args)]
pub struct PlacementArgs {
    /// Terrain file to stand on (JSON, see `atv terrain`); needs --position-mm. Default:
    /// flat level ground.
    #[arg(long, value_name = "FILE", requires = "position_mm")]
    pub terrain: Option<PathBuf>,

    /// Terrain x of the first unit's track leading edge, mm (needs --terrain).
    #[arg(
        long,
        value_name = "MM",
        allow_hyphen_values = true,
        requires = "terrain",
        value_parser = crate::flags::Range::between(
            -atv_terrain::MAX_COORDINATE_MM,
            atv_terrain::MAX_COORDINATE_MM,
            "mm"
        )
        .parser()
    )]
    pub position_mm: Option<f64>,
}

impl PlacementArgs {
    /// The attitude on the terrain at the position, with the terrain; `None` without
    /// `--terrain` (level ground: the caller's plain solve). `flag` names the stroke flag
    /// for stroke errors.
    pub fn solve(
        &self,
        vehicle: &Vehicle,
        stroke_changes: &[f64],
        flag: &str,
    ) -> Result<Option<(TerrainAttitude, Profile)>, Failure> {
        let (Some(path), Some(position_mm)) = (&self.terrain, self.position_mm) else {
            return Ok(None);
        };
        let profile = load_terrain(path)?;
        let on = solve_on_terrain(vehicle, &profile, stroke_changes, position_mm * MM)
            .map_err(|error| terrain_failure(error, flag))?;
        Ok(Some((on, profile)))
    }
}
