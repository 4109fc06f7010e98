//! Stroke-change flags and how solver failures reach the user.

use anyhow::anyhow;
use atv_dynamics::SolveError;
use atv_vehicle::Vehicle;
use clap::Args;

use crate::failure::{Failure, bad_input};

const MM: f64 = 1e-3;

/// `--stroke-change-mm D` (every cylinder), `--front-stroke-change-mm` with
/// `--rear-stroke-change-mm` (a two-unit vehicle's two cylinders), or
/// `--cylinder-stroke-changes-mm A,B,…` (every cylinder in chain order).
#[derive(Debug, Clone, Args)]
pub struct StrokeArgs {
    /// Stroke change of every cylinder from mid-stroke, mm: < 0 retracts (pitch-up), > 0
    /// extends (pitch-down). The paper vehicle takes -50 to 50.
    #[arg(value_parser = crate::flags::STROKE_MM.parser(), long, value_name = "MM", allow_hyphen_values = true,
          conflicts_with_all = ["front_stroke_change_mm", "rear_stroke_change_mm", "cylinder_stroke_changes_mm"])]
    stroke_change_mm: Option<f64>,

    /// Stroke change of the front cylinder alone, mm (two-unit vehicles; needs
    /// --rear-stroke-change-mm).
    #[arg(value_parser = crate::flags::STROKE_MM.parser(),
        long,
        value_name = "MM",
        allow_hyphen_values = true,
        requires = "rear_stroke_change_mm",
        conflicts_with = "cylinder_stroke_changes_mm"
    )]
    front_stroke_change_mm: Option<f64>,

    /// Stroke change of the rear cylinder alone, mm (two-unit vehicles; needs
    /// --front-stroke-change-mm).
    #[arg(value_parser = crate::flags::STROKE_MM.parser(),
        long,
        value_name = "MM",
        allow_hyphen_values = true,
        requires = "front_stroke_change_mm"
    )]
    rear_stroke_change_mm: Option<f64>,

    /// Stroke change of every cylinder in chain order, mm, comma-separated: joint 1 front,
    /// joint 1 rear, joint 2 front, … (2 per joint, 2(N − 1) in all).
    #[arg(value_parser = crate::flags::STROKE_MM.parser(),
        long,
        value_name = "MM,MM,…",
        allow_hyphen_values = true,
        value_delimiter = ','
    )]
    cylinder_stroke_changes_mm: Option<Vec<f64>>,
}

impl StrokeArgs {
    /// Every cylinder's stroke change in metres, chain order.
    pub fn changes(&self, vehicle: &Vehicle) -> Result<Vec<f64>, Failure> {
        Ok(self.changes_mm(vehicle)?.iter().map(|c| c * MM).collect())
    }

    /// Every cylinder's stroke change in millimetres, as given, chain order.
    pub fn changes_mm(&self, vehicle: &Vehicle) -> Result<Vec<f64>, Failure> {
        let cylinders = vehicle.cylinder_count();
        let changes = match (
            self.stroke_change_mm,
            self.front_stroke_change_mm,
            self.rear_stroke_change_mm,
            &self.cylinder_stroke_changes_mm,
        ) {
            (Some(every), _, _, _) => vec![every; cylinders],
            (None, Some(front), Some(rear), _) if cylinders == 2 => vec![front, rear],
            (None, Some(_), Some(_), _) => {
                return Err(bad_input(format!(
                    "--front-stroke-change-mm/--rear-stroke-change-mm name the two cylinders of a two-unit vehicle; this \
                     vehicle has {} units and {cylinders} cylinders: give --cylinder-stroke-changes-mm with {cylinders} values",
                    vehicle.unit_count()
                )));
            }
            (None, None, None, Some(list)) => {
                if list.len() != cylinders {
                    return Err(bad_input(format!(
                        "--cylinder-stroke-changes-mm: {} value(s) given; the vehicle has {cylinders} cylinders ({} joint(s), \
                         front and rear each, in chain order)",
                        list.len(),
                        vehicle.joints().len()
                    )));
                }
                list.clone()
            }
            _ => {
                return Err(bad_input(
                    "give --stroke-change-mm D, both --front-stroke-change-mm and --rear-stroke-change-mm, or \
                     --cylinder-stroke-changes-mm A,B,…",
                ));
            }
        };
        if let Some(value) = changes.iter().find(|v| !v.is_finite()) {
            return Err(bad_input(format!(
                "{} {value}: must be a finite number",
                self.flag()
            )));
        }
        Ok(changes)
    }

    /// The flag the user gave, for messages.
    pub fn flag(&self) -> &'static str {
        if self.stroke_change_mm.is_some() {
            "--stroke-change-mm"
        } else if self.cylinder_stroke_changes_mm.is_some() {
            "--cylinder-stroke-changes-mm"
        } else {
            "--front-stroke-change-mm/--rear-stroke-change-mm"
        }
    }
}

/// A stroke out of range is the user's; anything else is the model's.
pub fn solve_failure(error: SolveError, flag: &str) -> Failure {
    match error {
        SolveError::Stroke(error) => Failure::BadInput(anyhow!("{flag}: {error}")),
        // The strokes asked for put the vehicle through the ground: the user's to change.
        // …or beyond what its suspension can carry: the vehicle design's, at these strokes.
        error @ (SolveError::BelowGround { .. } | SolveError::CannotStand { .. }) => {
            Failure::BadInput(anyhow!("{flag}: {error}"))
        }
        other => Failure::Internal(anyhow!(other)),
    }
}
