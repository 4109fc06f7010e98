//! Evenly spaced stroke changes for curves and sweeps, from flags in millimetres.

use atv_kinematics::mechanism::common_stroke_change_range;
use atv_vehicle::Joint;

use atv_numeric::{Grid, GridError, by_step};

use crate::failure::{Failure, bad_input};

/// More rows than this is a mistake in the step, not a study.
pub const MAX_ROWS: usize = 10_000_000;

/// The stroke changes every cylinder of `joints` can take, mm, rounded to a nanometre so
/// that the paper vehicle's default runs from -50 to 50 mm, not from -50.000000000000014.
pub fn default_range_mm(joints: &[Joint]) -> (f64, f64) {
    let to_mm = |metres: f64| (metres * 1e3 * 1e6).round() / 1e6;
    let (low, high) = common_stroke_change_range(joints);
    (to_mm(low), to_mm(high))
}

/// Evenly spaced values from `from` to `to` (both mm) by `step`, computed as
/// from + i·step so that round-off does not accumulate, and rounded to a picometre so
/// that -49.7 does not print as -49.699999999999996.
pub fn stroke_changes_mm(from: f64, to: f64, step: f64) -> Result<Vec<f64>, Failure> {
    Ok(stroke_grid_mm(from, to, step)?.map(round_mm).collect())
}

/// The values of [`stroke_changes_mm`] as a grid, not yet rounded (map them through
/// [`round_mm`]): for a sweep too long to hold its strokes.
pub fn stroke_grid_mm(from: f64, to: f64, step: f64) -> Result<Grid, Failure> {
    by_step(from, to, step, MAX_ROWS).map_err(|error| match error {
        GridError::BadStep { .. } => bad_input(format!("--step-mm {step}: must be a number > 0")),
        GridError::TooManyPoints { intervals, .. } => bad_input(format!(
            "--step-mm {step}: {intervals} rows from {from} to {to} mm; at most {MAX_ROWS}"
        )),
        _ => bad_input(format!(
            "--from-mm {from} --to-mm {to}: need finite numbers with from ≤ to"
        )),
    })
}

/// A grid value rounded to 1e-9 of its unit, so that -49.7 does not print as
/// -49.699999999999996.
pub fn round_mm(value: f64) -> f64 {
    (value * 1e9).round() / 1e9
}

/// from, from + step, … up to `to`, rounded by [`round_mm`] (at most `max_points`): the
/// one grid every flag of the form FROM/TO/STEP uses.
pub fn values_by_step(
    from: f64,
    to: f64,
    step: f64,
    max_points: usize,
) -> Result<Vec<f64>, GridError> {
    Ok(by_step(from, to, step, max_points)?.map(round_mm).collect())
}
