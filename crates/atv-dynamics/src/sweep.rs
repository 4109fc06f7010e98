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
///
/// ```
/// use atv_dynamics::sweep_strokes;
/// use atv_vehicle::Vehicle;
///
/// // The front cylinder alone retracted 0 to 20 mm, the rear held at mid-stroke.
/// let points: Vec<[f64; 2]> = (0..=20).map(|mm| [-f64::from(mm) * 1e-3, 0.0]).collect();
/// let attitudes = sweep_strokes(&Vehicle::paper(), &points);
/// assert_eq!(attitudes.len(), 21);
/// assert!(attitudes.iter().all(Result::is_ok));
/// ```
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

/// Strokes of one vehicle solved together in a design sweep, each warm-started from the
/// one before: fixed, so that a design sweep's results are the same on any number of
/// threads and in any part of it ([`DesignSweep::solve_chunk`]).
pub const DESIGN_CHUNK: usize = 256;

/// The common stroke changes of a design sweep, m, read by index (a sweep too long to
/// hold them computes each one, see `atv_numeric::Grid`).
pub trait Strokes: Sync {
    /// How many there are.
    fn stroke_count(&self) -> usize;
    /// Stroke change `index` (< `stroke_count()`), m, every cylinder.
    fn stroke_at(&self, index: usize) -> f64;
}

impl Strokes for [f64] {
    fn stroke_count(&self) -> usize {
        self.len()
    }
    fn stroke_at(&self, index: usize) -> f64 {
        self[index]
    }
}

/// A grid streamed by index (`nth` is O(1)): a sweep of millions of strokes is never held.
impl Strokes for atv_numeric::Grid {
    fn stroke_count(&self) -> usize {
        self.len()
    }
    fn stroke_at(&self, index: usize) -> f64 {
        self.clone().nth(index).unwrap_or(f64::NAN)
    }
}

/// Most points [`common_stroke_grid`] gives.
pub const MAX_STROKE_GRID_POINTS: usize = 10_000_000;

/// The common stroke changes (m) every cylinder of `vehicle` takes, from full retraction
/// by `step` (m) up to full extension (the last point within round-off of it): the grid of
/// a stroke sweep, for [`DesignSweep`] or [`sweep_common`].
///
/// ```
/// use atv_dynamics::sweep::{DesignSweep, Strokes, common_stroke_grid};
/// use atv_vehicle::Vehicle;
///
/// let vehicle = Vehicle::paper();
/// let strokes = common_stroke_grid(&vehicle, 0.005)?;
/// // The paper's cylinders take −50 to +50 mm: 21 points 5 mm apart.
/// assert_eq!(strokes.stroke_count(), 21);
/// assert!((strokes.stroke_at(0) + 0.050).abs() < 1e-12);
/// let sweep = DesignSweep::new(&vehicle, Vec::new(), &strokes).expect("one combination");
/// let rows = sweep.solve_chunks(0..sweep.chunk_count(), |_| {});
/// assert_eq!(rows[0].as_ref().map(|chunk| chunk.results.len()).ok(), Some(21));
/// # Ok::<(), atv_numeric::GridError>(())
/// ```
///
/// # Errors
///
/// [`atv_numeric::GridError`] for a step that is not a number > 0 or gives more than
/// [`MAX_STROKE_GRID_POINTS`] points.
pub fn common_stroke_grid(
    vehicle: &Vehicle,
    step: f64,
) -> Result<atv_numeric::Grid, atv_numeric::GridError> {
    let (low, high) = atv_kinematics::mechanism::common_stroke_change_range(vehicle.joints());
    atv_numeric::by_step(low, high, step, MAX_STROKE_GRID_POINTS)
}

impl Strokes for Vec<f64> {
    fn stroke_count(&self) -> usize {
        self.len()
    }
    fn stroke_at(&self, index: usize) -> f64 {
        self[index]
    }
}

/// One outer axis of a design sweep: a vehicle-file field (a path as `--set` takes it,
/// `[*]` for every element) and the values it takes, in the field's own file unit.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DesignAxis {
    /// The field path, e.g. `units[*].suspension.torsion_stiffness_n_m_per_rad`.
    pub path: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

impl DesignAxis {
    /// An axis over `path` taking `values`.
    pub fn new(path: impl Into<String>, values: Vec<f64>) -> Self {
        DesignAxis {
            path: path.into(),
            values,
        }
    }
}

/// Why a design sweep cannot be set up or a combination has no vehicle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DesignSweepError {
    /// The number of combinations overflows.
    #[error("the combinations of {} values are too many to count", counts.iter().map(ToString::to_string).collect::<Vec<_>>().join(" × "))]
    TooManyCombinations {
        /// The number of values of each axis.
        counts: Vec<usize>,
    },
    /// An axis path and value do not make an override.
    #[error(transparent)]
    Override(#[from] atv_vehicle::OverrideError),
    /// A combination makes a vehicle that cannot be read or is impossible.
    #[error("{combination}: {error}")]
    Vehicle {
        /// The combination, `PATH=VALUE` for each axis, space-separated.
        combination: String,
        /// Why.
        error: atv_vehicle::VehicleError,
    },
}

/// A design sweep: every combination of the axes' values (first axis slowest) applied
/// to a base vehicle, each vehicle solved at every common stroke change. The work comes
/// in items of at most [`DESIGN_CHUNK`] strokes of one combination, in output order, so
/// that a caller can stream a sweep of any length in bounded memory and split it into
/// parts; every combination's vehicle is validated when it is needed (or all at once by
/// [`DesignSweep::check`]).
///
/// ```
/// use atv_dynamics::sweep::{DesignAxis, DesignSweep};
/// use atv_vehicle::Vehicle;
///
/// let stiffness = DesignAxis::new("units[*].suspension.torsion_stiffness_n_m_per_rad", vec![60.0, 120.0]);
/// let strokes = vec![-0.01, 0.0, 0.01];
/// let sweep = DesignSweep::new(&Vehicle::paper(), vec![stiffness], &strokes)?;
/// sweep.check()?;
/// let chunks = sweep.solve_chunks(0..sweep.chunk_count(), |_| {});
/// let softer = chunks[0].as_ref().unwrap();
/// assert_eq!(softer.values, [60.0]);
/// assert_eq!(softer.results.len(), 3);
/// # Ok::<(), atv_dynamics::sweep::DesignSweepError>(())
/// ```
pub struct DesignSweep<'a, S: Strokes + ?Sized> {
    base: atv_vehicle::RawVehicle,
    axes: Vec<DesignAxis>,
    strokes: &'a S,
    combinations: usize,
}

/// One item of a design sweep, solved.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DesignChunk {
    /// The combination's index (first axis slowest).
    pub combination: usize,
    /// Each axis's value in it.
    pub values: Vec<f64>,
    /// Each stroke change (m) of the item with its result, in order.
    pub results: Vec<(f64, SweepResult)>,
}

impl<'a, S: Strokes + ?Sized> DesignSweep<'a, S> {
    /// A sweep of `base` over `axes` (none: `base` alone) at `strokes`.
    ///
    /// # Errors
    ///
    /// [`DesignSweepError::TooManyCombinations`] when their number overflows.
    pub fn new(
        base: &Vehicle,
        axes: Vec<DesignAxis>,
        strokes: &'a S,
    ) -> Result<Self, DesignSweepError> {
        let combinations = axes
            .iter()
            .try_fold(1usize, |n, axis| n.checked_mul(axis.values.len()))
            .ok_or_else(|| DesignSweepError::TooManyCombinations {
                counts: axes.iter().map(|a| a.values.len()).collect(),
            })?;
        Ok(DesignSweep {
            base: base.to_raw(),
            axes,
            strokes,
            combinations,
        })
    }

    /// The axes.
    pub fn axes(&self) -> &[DesignAxis] {
        &self.axes
    }

    /// How many combinations (vehicles) there are.
    pub fn combination_count(&self) -> usize {
        self.combinations
    }

    /// Items per combination: its strokes in chunks of [`DESIGN_CHUNK`].
    pub fn chunks_per_combination(&self) -> usize {
        self.strokes.stroke_count().div_ceil(DESIGN_CHUNK)
    }

    /// How many items the whole sweep has.
    pub fn chunk_count(&self) -> usize {
        self.combinations
            .saturating_mul(self.chunks_per_combination())
    }

    /// The axis values of combination `index` (first axis slowest).
    pub fn values(&self, mut index: usize) -> Vec<f64> {
        let mut values = vec![0.0; self.axes.len()];
        for (slot, axis) in self.axes.iter().enumerate().rev() {
            let count = axis.values.len();
            values[slot] = axis.values[index % count];
            index /= count;
        }
        values
    }

    /// The vehicle of combination `index`, validated like a file.
    ///
    /// # Errors
    ///
    /// [`DesignSweepError::Override`] for a path that is not one,
    /// [`DesignSweepError::Vehicle`] for a vehicle the values make impossible.
    pub fn vehicle(&self, index: usize) -> Result<Vehicle, DesignSweepError> {
        let values = self.values(index);
        let texts: Vec<String> = self
            .axes
            .iter()
            .zip(&values)
            .map(|(axis, value)| format!("{}={value}", axis.path.trim()))
            .collect();
        let overrides = texts
            .iter()
            .map(|text| text.parse::<atv_vehicle::Override>())
            .collect::<Result<Vec<_>, _>>()?;
        let fail = |error: atv_vehicle::VehicleError| DesignSweepError::Vehicle {
            combination: texts.join(" "),
            error,
        };
        let raw = atv_vehicle::apply_overrides(&self.base, &overrides).map_err(fail)?;
        Vehicle::try_from(&raw).map_err(|errors| fail(errors.into()))
    }

    /// Validates every combination's vehicle, in order.
    ///
    /// # Errors
    ///
    /// The first combination's that fails ([`DesignSweep::vehicle`]).
    pub fn check(&self) -> Result<(), DesignSweepError> {
        (0..self.combinations).try_for_each(|index| self.vehicle(index).map(drop))
    }

    /// Solves item `item` (< [`DesignSweep::chunk_count`]) on the calling thread.
    ///
    /// # Errors
    ///
    /// Its combination's vehicle's ([`DesignSweep::vehicle`]); a stroke with no attitude
    /// is a result, not an error.
    pub fn solve_chunk(&self, item: usize) -> Result<DesignChunk, DesignSweepError> {
        let per = self.chunks_per_combination().max(1);
        let combination = item / per;
        let first = (item % per) * DESIGN_CHUNK;
        let last = (first + DESIGN_CHUNK).min(self.strokes.stroke_count());
        let vehicle = self.vehicle(combination)?;
        let changes: Vec<f64> = (first..last).map(|i| self.strokes.stroke_at(i)).collect();
        let points: Vec<Vec<f64>> = changes
            .iter()
            .map(|&d| vec![d; vehicle.cylinder_count()])
            .collect();
        let results = sweep_strokes_serial(&vehicle, &points);
        Ok(DesignChunk {
            combination,
            values: self.values(combination),
            results: changes.into_iter().zip(results).collect(),
        })
    }

    /// Solves `items` in parallel (rayon), results in order; `done` is called with each
    /// item's number of strokes as it finishes (for a progress bar).
    pub fn solve_chunks(
        &self,
        items: std::ops::Range<usize>,
        done: impl Fn(usize) + Sync,
    ) -> Vec<Result<DesignChunk, DesignSweepError>> {
        items
            .into_par_iter()
            .map(|item| {
                let chunk = self.solve_chunk(item);
                if let Ok(chunk) = &chunk {
                    done(chunk.results.len());
                }
                chunk
            })
            .collect()
    }
}
