//! Stroke-change flags and how solver failures reach the user.

use anyhow::anyhow;
use atv_dynamics::SolveError;
use clap::Args;

use crate::failure::{Failure, bad_input};

const MM: f64 = 1e-3;

/// `--stroke-change-mm D`, or `--front-stroke-change-mm` with `--rear-stroke-change-mm`.
#[derive(Debug, Clone, Args)]
pub struct StrokeArgs {
    /// Stroke change of both cylinders from mid-stroke, mm: < 0 retracts (pitch-up), > 0
    /// extends (pitch-down). The paper vehicle takes -50 to 50.
    #[arg(long, value_name = "MM", allow_negative_numbers = true,
          conflicts_with_all = ["front_stroke_change_mm", "rear_stroke_change_mm"])]
    stroke_change_mm: Option<f64>,

    /// Stroke change of the front cylinder alone, mm (needs --rear-stroke-change-mm).
    #[arg(
        long,
        value_name = "MM",
        allow_negative_numbers = true,
        requires = "rear_stroke_change_mm"
    )]
    front_stroke_change_mm: Option<f64>,

    /// Stroke change of the rear cylinder alone, mm (needs --front-stroke-change-mm).
    #[arg(
        long,
        value_name = "MM",
        allow_negative_numbers = true,
        requires = "front_stroke_change_mm"
    )]
    rear_stroke_change_mm: Option<f64>,
}

impl StrokeArgs {
    /// (front, rear) stroke changes in metres.
    pub fn changes(&self) -> Result<(f64, f64), Failure> {
        let (front, rear) = self.changes_mm()?;
        Ok((front * MM, rear * MM))
    }

    /// (front, rear) stroke changes in millimetres, as given.
    pub fn changes_mm(&self) -> Result<(f64, f64), Failure> {
        let (front, rear) = match (
            self.stroke_change_mm,
            self.front_stroke_change_mm,
            self.rear_stroke_change_mm,
        ) {
            (Some(both), _, _) => (both, both),
            (None, Some(front), Some(rear)) => (front, rear),
            _ => {
                return Err(bad_input(
                    "give --stroke-change-mm D, or both --front-stroke-change-mm and --rear-stroke-change-mm",
                ));
            }
        };
        for value in [front, rear] {
            if !value.is_finite() {
                return Err(bad_input(format!(
                    "{} {value}: must be a finite number",
                    self.flag()
                )));
            }
        }
        Ok((front, rear))
    }

    /// The flag the user gave, for messages.
    pub fn flag(&self) -> &'static str {
        if self.stroke_change_mm.is_some() {
            "--stroke-change-mm"
        } else {
            "--front-stroke-change-mm/--rear-stroke-change-mm"
        }
    }
}

/// A stroke out of range is the user's; anything else is the model's.
pub fn solve_failure(error: SolveError, flag: &str) -> Failure {
    match error {
        SolveError::Stroke(error) => Failure::BadInput(anyhow!("{flag}: {error}")),
        other => Failure::Internal(anyhow!(other)),
    }
}
