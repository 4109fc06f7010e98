//! Many static solves at once: rayon over chunks, each chunk warm-starting every solve
//! from its neighbour's solution, results in input order.

use atv_vehicle::Vehicle;
use rayon::prelude::*;

use crate::statics::{Hint, SolveError, StaticAttitude, StaticSolver};

/// Fewest points per parallel chunk: every chunk starts cold, so chunks are as long as
/// keeping every thread busy (four chunks each) allows.
const MIN_CHUNK: usize = 32;

/// Solves the attitude at every (front, rear) stroke change (m), in parallel; the result
/// for each point is at its index.
pub fn sweep_strokes(
    vehicle: &Vehicle,
    changes: &[(f64, f64)],
) -> Vec<Result<StaticAttitude, SolveError>> {
    let solver = StaticSolver::new(vehicle);
    let blocks: Vec<Vec<Result<StaticAttitude, SolveError>>> = changes
        .par_chunks(chunk_size(changes.len()))
        .map(|chunk| warm_started(&solver, chunk))
        .collect();
    blocks.into_iter().flatten().collect()
}

/// One chunk in order, each solve warm-started from the one before.
fn warm_started(
    solver: &StaticSolver<'_>,
    changes: &[(f64, f64)],
) -> Vec<Result<StaticAttitude, SolveError>> {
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

/// Solves every point in order on the calling thread, each warm-started from the one
/// before: for callers that parallelise over something else (design sweeps).
pub fn sweep_strokes_serial(
    vehicle: &Vehicle,
    changes: &[(f64, f64)],
) -> Vec<Result<StaticAttitude, SolveError>> {
    warm_started(&StaticSolver::new(vehicle), changes)
}

/// Chunk length for `points` points: four chunks per thread, at least [`MIN_CHUNK`].
fn chunk_size(points: usize) -> usize {
    points
        .div_ceil(4 * rayon::current_num_threads())
        .max(MIN_CHUNK)
}
