//! Evenly spaced values, streamed: by a number of intervals ([`by_count`]) or by a step
//! ([`by_step`]). Both are iterators computing each point from its index, so round-off
//! does not accumulate and a long sweep keeps memory flat (`.collect()` when a `Vec` is
//! wanted).
//!
//! No rounding is applied: a caller printing values in file units rounds them itself,
//! e.g. `.map(|x| (x * 1e9).round() / 1e9)` so that −49.7 does not print as
//! −49.699999999999996.

use thiserror::Error;

/// The slack [`by_step`] adds to (to − from)/step before taking the floor, so that a
/// range meant to be a whole number of steps (0 to 0.3 by 0.1: 2.9999999999999996
/// intervals in floats) keeps its last point.
pub const STEP_SLACK: f64 = 1e-9;

/// Why a grid cannot be made.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum GridError {
    /// The step is not a positive finite number.
    #[error("step {step}: must be a finite number > 0")]
    BadStep {
        /// The step given.
        step: f64,
    },
    /// The ends are not finite, or `from > to`.
    #[error("from {from} to {to}: need finite numbers with from ≤ to")]
    BadRange {
        /// The lower end given.
        from: f64,
        /// The upper end given.
        to: f64,
    },
    /// More points than allowed (computed in floats, before anything is allocated).
    #[error("{intervals} intervals: more than {max_points} points")]
    TooManyPoints {
        /// The number of intervals the grid would have (possibly infinite).
        intervals: f64,
        /// The most points allowed.
        max_points: usize,
    },
}

/// How the points of a [`Grid`] are spaced.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Spacing {
    /// from + (to − from)·i/n, the ends exactly `from` and `to`.
    Count { to: f64, intervals: usize },
    /// from + i·step.
    Step { step: f64 },
}

/// Evenly spaced points, streamed front to back (or back to front): made by [`by_count`]
/// or [`by_step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    from: f64,
    spacing: Spacing,
    front: usize,
    back: usize,
}

/// The grid of [`by_count`].
pub type CountGrid = Grid;
/// The grid of [`by_step`].
pub type StepGrid = Grid;

impl Grid {
    fn point(&self, i: usize) -> f64 {
        match self.spacing {
            Spacing::Count { to, intervals } if i == intervals && i > 0 => to,
            Spacing::Count { .. } if i == 0 => self.from,
            Spacing::Count { to, intervals } => {
                self.from + (to - self.from) * i as f64 / intervals as f64
            }
            Spacing::Step { step } => self.from + i as f64 * step,
        }
    }
}

impl Iterator for Grid {
    type Item = f64;
    fn next(&mut self) -> Option<f64> {
        (self.front < self.back).then(|| {
            self.front += 1;
            self.point(self.front - 1)
        })
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.back - self.front;
        (n, Some(n))
    }
    /// O(1): any point of a grid is computed from its index, so skipping costs nothing
    /// (a long sweep reads its strokes chunk by chunk).
    fn nth(&mut self, n: usize) -> Option<f64> {
        self.front = self.front.saturating_add(n).min(self.back);
        self.next()
    }
}

impl DoubleEndedIterator for Grid {
    fn next_back(&mut self) -> Option<f64> {
        (self.front < self.back).then(|| {
            self.back -= 1;
            self.point(self.back)
        })
    }
}

impl ExactSizeIterator for Grid {}

/// A number of intervals, computed in f64, refused before anything is allocated when it
/// is not a number or gives more than `max_points` points.
fn checked_intervals(intervals: f64, max_points: usize) -> Result<usize, GridError> {
    if intervals.is_nan() || intervals >= max_points as f64 {
        return Err(GridError::TooManyPoints {
            intervals,
            max_points,
        });
    }
    Ok(intervals as usize)
}

/// `intervals + 1` evenly spaced points from `from` to `to`: exactly `from`, then
/// `from + (to - from) * i as f64 / intervals as f64` (in that order of operations), then
/// exactly `to`. `intervals == 0` gives the one point `from`. The ends need not be
/// ordered; no input is checked (non-finite ends give non-finite points).
pub fn by_count(from: f64, to: f64, intervals: usize) -> CountGrid {
    Grid {
        from,
        spacing: Spacing::Count { to, intervals },
        front: 0,
        back: intervals.saturating_add(1),
    }
}

/// The number of intervals of at most `step` that cover [from, to]:
/// `((to - from) / step).ceil().max(1.0)`, for [`by_count`] (which then includes both
/// ends whatever the step). A reversed range gives 1.
///
/// # Errors
///
/// [`GridError::BadStep`] unless the step is a positive finite number,
/// [`GridError::BadRange`] for a non-finite end, [`GridError::TooManyPoints`] when the
/// grid would have more than `max_points` points.
pub fn count_for_step(
    from: f64,
    to: f64,
    step: f64,
    max_points: usize,
) -> Result<usize, GridError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(GridError::BadStep { step });
    }
    if !(from.is_finite() && to.is_finite()) {
        return Err(GridError::BadRange { from, to });
    }
    checked_intervals(((to - from) / step).ceil().max(1.0), max_points)
}

/// Points `from + i as f64 * step` for i = 0..=n, n = floor((to − from)/step +
/// [`STEP_SLACK`]): `from` exactly, then steps that do not accumulate round-off; the last
/// point is the last step not past `to` (within the slack), not `to` itself.
///
/// # Errors
///
/// [`GridError::BadStep`] unless the step is a positive finite number (checked first),
/// [`GridError::BadRange`] unless both ends are finite with from ≤ to,
/// [`GridError::TooManyPoints`] when n + 1 > `max_points` (a step of 1e-300 over a
/// millimetre is refused, not allocated).
pub fn by_step(from: f64, to: f64, step: f64, max_points: usize) -> Result<StepGrid, GridError> {
    by_step_with_slack(from, to, step, STEP_SLACK, max_points)
}

/// [`by_step`] with another slack in n = floor((to − from)/step + slack) (0 for a plain
/// floor). The slack should be a small non-negative number.
///
/// # Errors
///
/// As [`by_step`].
pub fn by_step_with_slack(
    from: f64,
    to: f64,
    step: f64,
    slack: f64,
    max_points: usize,
) -> Result<StepGrid, GridError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(GridError::BadStep { step });
    }
    if !(from.is_finite() && to.is_finite()) || from > to {
        return Err(GridError::BadRange { from, to });
    }
    let intervals = checked_intervals(((to - from) / step + slack).floor(), max_points)?;
    Ok(Grid {
        from,
        spacing: Spacing::Step { step },
        front: 0,
        back: intervals + 1,
    })
}
