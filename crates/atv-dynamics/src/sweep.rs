//! Many static solves at once: rayon over chunks, each chunk warm-starting every solve
//! from its neighbour's solution, results in input order.

use atv_vehicle::Vehicle;
use rayon::prelude::*;

use crate::statics::{Hint, SolveError, StaticAttitude, StaticSolver};

/// Points per parallel chunk: long enough for warm starts to pay, short enough to keep
/// both cores busy on a 101-point sweep.
const CHUNK: usize = 32;

/// Solves the attitude at every (front, rear) stroke change (m), in parallel; the result
/// for each point is at its index.
pub fn sweep_strokes(
    vehicle: &Vehicle,
    changes: &[(f64, f64)],
) -> Vec<Result<StaticAttitude, SolveError>> {
    let solver = StaticSolver::new(vehicle);
    changes
        .par_chunks(CHUNK)
        .flat_map_iter(|chunk| {
            let mut hint: Option<Hint> = None;
            chunk
                .iter()
                .map(|&(front, rear)| {
                    let result = solver.solve_from(front, rear, hint.as_ref());
                    hint = result.as_ref().ok().map(StaticAttitude::hint);
                    result
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Solves every point in order on the calling thread, each warm-started from the one
/// before: for callers that parallelise over something else (design sweeps).
pub fn sweep_strokes_serial(
    vehicle: &Vehicle,
    changes: &[(f64, f64)],
) -> Vec<Result<StaticAttitude, SolveError>> {
    let solver = StaticSolver::new(vehicle);
    let mut hint: Option<Hint> = None;
    changes
        .iter()
        .map(|&(front, rear)| {
            let result = solver.solve_from(front, rear, hint.as_ref());
            hint = result.as_ref().ok().map(StaticAttitude::hint);
            result
        })
        .collect()
}
