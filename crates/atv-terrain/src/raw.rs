//! The terrain file exactly as written: millimetres in the field name, nothing checked
//! beyond JSON types. [`crate::Profile`] is made from it by validation.

use serde::{Deserialize, Serialize};

/// A terrain file: a 2-D ground profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTerrain {
    /// Free-text name, shown in reports.
    pub name: String,
    /// The profile's points `[x, z]`, mm, left to right (x forward, z up): a polyline,
    /// flat beyond its ends; two points with equal x make a vertical face.
    pub points_mm: Vec<[f64; 2]>,
}
