//! The stroke arguments every solving method takes, as on the command line: one stroke
//! change for every cylinder, the two of a two-unit vehicle, or one per cylinder in chain
//! order (joint 1 front, joint 1 rear, joint 2 front, …). Millimetres here, metres after.

use atv::vehicle::Vehicle as RustVehicle;
use pyo3::prelude::*;

use crate::errors::bad_argument;

/// Metres per millimetre. Stroke arguments are converted by multiplying, as the command
/// line converts its stroke flags, so that the same stroke gives the same attitude to the
/// last bit (and the same JSON: -26 mm is -0.026000000000000002 m either way).
const M_PER_MM: f64 = 1e-3;

/// The stroke arguments of one call, mm.
pub struct Strokes {
    /// Every cylinder's change.
    pub every_mm: Option<f64>,
    /// One change per cylinder, chain order.
    pub each_mm: Option<Vec<f64>>,
    /// A two-unit vehicle's front cylinder.
    pub front_mm: Option<f64>,
    /// A two-unit vehicle's rear cylinder.
    pub rear_mm: Option<f64>,
}

impl Strokes {
    /// Whether any stroke argument was given.
    pub fn given(&self) -> bool {
        self.every_mm.is_some()
            || self.each_mm.is_some()
            || self.front_mm.is_some()
            || self.rear_mm.is_some()
    }

    /// Every cylinder's stroke change, m, chain order; nothing given is neutral (0 mm).
    pub fn changes(&self, vehicle: &RustVehicle) -> PyResult<Vec<f64>> {
        let cylinders = vehicle.cylinder_count();
        let (name, changes_mm) = match (self.every_mm, &self.each_mm, self.front_mm, self.rear_mm) {
            (Some(every), None, None, None) => ("stroke_change_mm", vec![every; cylinders]),
            (None, Some(each), None, None) => {
                if each.len() != cylinders {
                    return Err(bad_argument(
                        "cylinder_stroke_changes_mm",
                        format!(
                            "{} value(s) given; the vehicle has {cylinders} cylinders ({} joint(s), front and rear each, in chain order)",
                            each.len(),
                            vehicle.joints().len()
                        ),
                    ));
                }
                ("cylinder_stroke_changes_mm", each.clone())
            }
            (None, None, Some(front), Some(rear)) if cylinders == 2 => {
                ("front_stroke_change_mm", vec![front, rear])
            }
            (None, None, Some(_), Some(_)) => {
                return Err(bad_argument(
                    "front_stroke_change_mm",
                    format!(
                        "front_stroke_change_mm/rear_stroke_change_mm name the two cylinders of a two-unit vehicle; this vehicle has {} units: give cylinder_stroke_changes_mm with {cylinders} values",
                        vehicle.unit_count()
                    ),
                ));
            }
            (None, None, None, None) => ("stroke_change_mm", vec![0.0; cylinders]),
            _ => {
                return Err(bad_argument(
                    "stroke_change_mm",
                    "give stroke_change_mm, both front_stroke_change_mm and rear_stroke_change_mm, or cylinder_stroke_changes_mm, not several",
                ));
            }
        };
        if let Some(value) = changes_mm.iter().find(|v| !v.is_finite()) {
            return Err(bad_argument(
                name,
                format!("{value}: must be a finite number"),
            ));
        }
        Ok(changes_mm.iter().map(|mm| mm * M_PER_MM).collect())
    }
}
