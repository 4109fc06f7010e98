//! `atv terrain check --format json`: what a valid terrain file describes.

use atv_terrain::Profile;
use serde::Serialize;

use crate::MM;

/// A valid terrain profile: its name, extent and vertical faces.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TerrainCheckRecord {
    /// Always true: only a valid file has a profile.
    pub valid: bool,
    /// The terrain's name.
    pub name: String,
    /// Points of the profile.
    pub points: usize,
    /// First and last x, mm.
    pub x_range_mm: [f64; 2],
    /// Lowest and highest z, mm.
    pub z_range_mm: [f64; 2],
    /// Vertical faces (two points at one x).
    pub vertical_faces: usize,
}

impl TerrainCheckRecord {
    /// The record of a validated profile.
    pub fn new(profile: &Profile) -> Self {
        let points = profile.points();
        let (low, high) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), p| {
                (low.min(p.y), high.max(p.y))
            });
        let first_x = points.first().map_or(0.0, |p| p.x);
        let last_x = points.last().map_or(0.0, |p| p.x);
        TerrainCheckRecord {
            valid: true,
            name: profile.name().to_string(),
            points: points.len(),
            x_range_mm: [first_x * MM, last_x * MM],
            z_range_mm: [low * MM, high * MM],
            vertical_faces: profile.vertical_faces().count(),
        }
    }
}
