//! What a crate outside the workspace writes with the `atv` facade as its only
//! dependency: the JSON of `atv attitude`, `atv plan` and `atv sweep --over`, through the
//! library's records, in a few lines each. `tests/golden.rs` compares them with
//! `fixtures/golden/*`, which `atv-cli`'s `tests/golden.rs` checks the command prints.

use std::error::Error;

use atv::dynamics::sweep::{DesignAxis, DesignSweep};
use atv::prelude::*;
use atv::records::sweep::json_prefix;

/// A result or any library error.
pub type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// `atv attitude --cylinder-stroke-changes-mm … --format json`: the attitude at
/// `stroke_changes` (m, chain order).
pub fn attitude_json(vehicle: &Vehicle, stroke_changes: &[f64]) -> Result<String> {
    let attitude = StaticSolver::new(vehicle).solve(stroke_changes)?;
    Ok(to_json(&AttitudeRecord::new(vehicle, &attitude))?)
}

/// `atv plan --format json` for `request`.
pub fn plan_json(vehicle: &Vehicle, request: &PlanRequest) -> Result<String> {
    let plan = plan_wall_crossing(vehicle, request)?;
    Ok(to_json(&PlanRecord::new(vehicle, &plan))?)
}

/// `atv sweep --over … --format jsonl`: every combination of `axes` at every common
/// stroke change of `strokes` (m), one JSON line per row.
pub fn design_sweep_jsonl(
    vehicle: &Vehicle,
    axes: Vec<DesignAxis>,
    strokes: &[f64],
    compact: bool,
) -> Result<String> {
    let sweep = DesignSweep::new(vehicle, axes, strokes)?;
    let columns = SweepColumns::of(&sweep.vehicle(0)?, compact)?;
    let paths: Vec<&str> = sweep.axes().iter().map(|axis| axis.path.as_str()).collect();
    let mut out = String::new();
    for chunk in sweep.solve_chunks(0..sweep.chunk_count(), |_| {}) {
        let chunk = chunk?;
        let values: Vec<(&str, f64)> = paths.iter().copied().zip(chunk.values).collect();
        let prefix = json_prefix(&values);
        for (stroke, result) in &chunk.results {
            SweepRow::of_result(&columns, *stroke, result).write_json(&columns, &prefix, &mut out);
        }
    }
    Ok(out)
}
