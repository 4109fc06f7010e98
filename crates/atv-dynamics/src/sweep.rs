//! Many static solves at once: rayon over chunks, each chunk warm-starting every solve
//! from its neighbour's solution, results in input order.

use atv_vehicle::Vehicle;
use rayon::prelude::*;

use crate::statics::{Hint, SolveError, StaticAttitude, StaticSolver};

/// Chunk lengths: every chunk starts cold and warm-starts the rest, so the chunk length
/// decides the results' last digits. It depends on the number of points only, never on the
/// thread count, so that a sweep gives the same bytes on any number of threads: about 16
/// chunks, between 32 and 256 points each (a 201-point capability grid runs in 7 chunks,
/// the 10,001-point sweep in 40).
const MIN_CHUNK: usize = 32;
const MAX_CHUNK: usize = 256;

/// The chunk length for a sweep of `points` points.
fn chunk_size(points: usize) -> usize {
    points.div_ceil(16).clamp(MIN_CHUNK, MAX_CHUNK)
}

/// One sweep point's result.
pub type SweepResult = Result<StaticAttitude, SolveError>;

/// Solves the attitude at every point, each a list of stroke changes (m, one per cylinder
/// in chain order), in parallel; the result for each point is at its index.
pub fn sweep_strokes<P: AsRef<[f64]> + Sync>(vehicle: &Vehicle, points: &[P]) -> Vec<SweepResult> {
    let solver = StaticSolver::new(vehicle);
    parallel(points, |point, hint| {
        solver.solve_from(point.as_ref(), hint)
    })
}

/// Solves the attitude with every cylinder at each of `changes` (m), in parallel; the
/// results in the order of `changes`.
///
/// ```
/// use atv_dynamics::sweep_common;
/// use atv_vehicle::Vehicle;
///
/// let changes: Vec<f64> = (-50..=50).map(|mm| f64::from(mm) * 1e-3).collect();
/// let attitudes = sweep_common(&Vehicle::paper(), &changes);
/// // The front unit noses up as the cylinders retract, at every stroke of the range.
/// let pitches: Vec<f64> = attitudes.iter().map(|a| a.as_ref().unwrap().units[0].pitch).collect();
/// assert!(pitches.windows(2).all(|w| w[1] <= w[0]));
/// ```
pub fn sweep_common(vehicle: &Vehicle, changes: &[f64]) -> Vec<SweepResult> {
    let solver = StaticSolver::new(vehicle);
    parallel(changes, |&change, hint| {
        solver.solve_common_from(change, hint)
    })
}

fn parallel<T: Sync>(
    points: &[T],
    solve: impl Fn(&T, Option<&Hint>) -> SweepResult + Sync,
) -> Vec<SweepResult> {
    let blocks: Vec<Vec<SweepResult>> = points
        .par_chunks(chunk_size(points.len()))
        .map(|chunk| warm_started(chunk, &solve))
        .collect();
    blocks.into_iter().flatten().collect()
}

/// One chunk in order, each solve warm-started from the one before.
fn warm_started<T>(
    points: &[T],
    solve: &impl Fn(&T, Option<&Hint>) -> SweepResult,
) -> Vec<SweepResult> {
    let mut hint: Option<Hint> = None;
    points
        .iter()
        .map(|point| {
            let result = solve(point, hint.as_ref());
            hint = result.as_ref().ok().map(StaticAttitude::hint);
            result
        })
        .collect()
}

/// Solves every point in order on the calling thread, each warm-started from the one
/// before: for callers that parallelise over something else (design sweeps).
pub fn sweep_strokes_serial<P: AsRef<[f64]>>(vehicle: &Vehicle, points: &[P]) -> Vec<SweepResult> {
    let solver = StaticSolver::new(vehicle);
    warm_started(points, &|point: &P, hint: Option<&Hint>| {
        solver.solve_from(point.as_ref(), hint)
    })
}
