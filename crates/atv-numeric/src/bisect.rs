//! Bracketing searches on one variable: bisection (on a predicate, on a sign change, or
//! on the caller's own classification of the midpoint) and a safeguarded Newton method
//! that bisects whenever a Newton step would leave its bracket.
//!
//! Every midpoint is `0.5 * (a + b)`, and a bracket is kept as its two ends `a` (the
//! side the search started on: predicate false, or the sign of f(a)) and `b` (the other
//! side), so a caller's own loop written that way gives the same points. Every loop ends:
//! at the requested [`Stop`], at float resolution (no float left strictly between the
//! ends, where a loop on the width alone would spin for ever), or after at most
//! [`MAX_BISECTIONS`] halvings.

use thiserror::Error;

/// Most halvings any bisection here does: more than the 2 098 it takes to shrink the
/// widest finite bracket to adjacent floats, so it only ends loops on non-finite ends.
pub const MAX_BISECTIONS: usize = 2_200;

/// When a bisection stops (besides float resolution and an exact root).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// When |b − a| ≤ the width. For a strict "< w", pass `w.next_down()`.
    Width(f64),
    /// When |b − a| ≤ tolerance · (1 + |midpoint|).
    RelativeWidth(f64),
    /// After exactly this many halvings (fewer only at float resolution or a root).
    Halvings(usize),
}

/// Which end of the bracket a midpoint replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The midpoint is on `a`'s side: it becomes the new `a`.
    A,
    /// The midpoint is on `b`'s side: it becomes the new `b`.
    B,
    /// The midpoint is a root: both ends become it and the search stops.
    Root,
}

/// Why a search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stopped {
    /// The bracket reached the requested width ([`Stop::Width`],
    /// [`Stop::RelativeWidth`], or the width of [`safeguarded_newton_1d`]).
    Width,
    /// The halving count ran out ([`Stop::Halvings`], [`MAX_BISECTIONS`], or the
    /// iteration cap of [`safeguarded_newton_1d`]).
    Halvings,
    /// No float lies strictly between the ends (or an end is not finite).
    Resolution,
    /// An exact root ([`Side::Root`], a zero value in [`bisect_sign_change`]) or, in
    /// [`safeguarded_newton_1d`], a value within the tolerance.
    Root,
}

/// The bracket a bisection ended with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// The end on the starting side (predicate false; the sign of f(a)).
    pub a: f64,
    /// The end on the other side (predicate true; the other sign).
    pub b: f64,
    /// Midpoints evaluated.
    pub iterations: usize,
    /// Why it stopped.
    pub stopped: Stopped,
}

impl Bracket {
    /// `0.5 * (a + b)`.
    pub fn midpoint(&self) -> f64 {
        0.5 * (self.a + self.b)
    }

    /// |b − a|.
    pub fn width(&self) -> f64 {
        (self.b - self.a).abs()
    }
}

/// The caller's closure failed at a midpoint; the bracket reached so far is kept.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("bisection stopped at {at}: {error}")]
#[non_exhaustive]
pub struct Interrupted<E> {
    /// Where the closure failed: the midpoint `0.5 * (a + b)`.
    pub at: f64,
    /// The bracket's `a` end before that midpoint.
    pub a: f64,
    /// The bracket's `b` end before that midpoint.
    pub b: f64,
    /// The closure's error.
    #[source]
    pub error: E,
}

/// Bisection on the caller's classification of each midpoint: `classify(m)` says which
/// end m replaces (or that it is a root). `a` and `b` need not be ordered.
///
/// # Errors
///
/// [`Interrupted`] with the closure's error and the bracket reached so far.
pub fn bisect<E>(
    mut a: f64,
    mut b: f64,
    stop: Stop,
    mut classify: impl FnMut(f64) -> Result<Side, E>,
) -> Result<Bracket, Interrupted<E>> {
    let cap = match stop {
        Stop::Halvings(n) => n.min(MAX_BISECTIONS),
        _ => MAX_BISECTIONS,
    };
    let mut iterations = 0;
    let bracket = |a, b, iterations, stopped| Bracket {
        a,
        b,
        iterations,
        stopped,
    };
    loop {
        let mid = 0.5 * (a + b);
        let width = (b - a).abs();
        let wide_enough = match stop {
            Stop::Width(limit) => width > limit,
            Stop::RelativeWidth(tolerance) => width > tolerance * (1.0 + mid.abs()),
            Stop::Halvings(_) => width > 0.0,
        };
        if !wide_enough {
            return Ok(bracket(a, b, iterations, Stopped::Width));
        }
        if !(mid > a.min(b) && mid < a.max(b)) {
            return Ok(bracket(a, b, iterations, Stopped::Resolution));
        }
        if iterations >= cap {
            return Ok(bracket(a, b, iterations, Stopped::Halvings));
        }
        let side = classify(mid).map_err(|error| Interrupted {
            at: mid,
            a,
            b,
            error,
        })?;
        iterations += 1;
        match side {
            Side::A => a = mid,
            Side::B => b = mid,
            Side::Root => return Ok(bracket(mid, mid, iterations, Stopped::Root)),
        }
    }
}

/// Bisection on a predicate that is false at `a` and true at `b` (neither is
/// evaluated): each midpoint replaces the end whose predicate value it shares. The
/// returned `b` is the closest point found where the predicate holds.
///
/// # Errors
///
/// [`Interrupted`] with the closure's error and the bracket reached so far.
pub fn bisect_predicate<E>(
    a: f64,
    b: f64,
    stop: Stop,
    mut predicate: impl FnMut(f64) -> Result<bool, E>,
) -> Result<Bracket, Interrupted<E>> {
    bisect(a, b, stop, |x| {
        predicate(x).map(|holds| if holds { Side::B } else { Side::A })
    })
}

/// Bisection for a sign change of f between `a` and `b`, given `f_a` = f(a) (f(b) is
/// neither needed nor evaluated): a midpoint with f < 0 exactly when f(a) < 0 replaces
/// `a`, any other replaces `b` (so zero and NaN count as non-negative, and f may jump).
/// With `stop_at_zero`, a midpoint where f is exactly zero ends the search as
/// [`Stopped::Root`] with both ends at it.
///
/// # Errors
///
/// [`Interrupted`] with the closure's error and the bracket reached so far.
pub fn bisect_sign_change<E>(
    a: f64,
    b: f64,
    f_a: f64,
    stop: Stop,
    stop_at_zero: bool,
    mut f: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Bracket, Interrupted<E>> {
    let negative_at_a = f_a < 0.0;
    bisect(a, b, stop, |x| {
        f(x).map(|value| {
            if stop_at_zero && value == 0.0 {
                Side::Root
            } else if (value < 0.0) == negative_at_a {
                Side::A
            } else {
                Side::B
            }
        })
    })
}

/// A point of a one-variable function with its slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Where.
    pub x: f64,
    /// g(x).
    pub value: f64,
    /// g′(x).
    pub slope: f64,
}

/// Settings of [`safeguarded_newton_1d`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeguardedOptions {
    /// Stop when |g| ≤ this.
    pub value_tolerance: f64,
    /// Stop when the bracket is at most this wide.
    pub width: f64,
    /// Most evaluations.
    pub max_iterations: usize,
}

/// Where [`safeguarded_newton_1d`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root1d {
    /// The last point evaluated, with its value and slope.
    pub last: Sample,
    /// Evaluations made (the start not counted).
    pub iterations: usize,
    /// [`Stopped::Root`] (|g| within the tolerance), [`Stopped::Width`] or
    /// [`Stopped::Halvings`] (out of iterations).
    pub stopped: Stopped,
}

/// Newton's method on g inside a bracket with g > 0 at `positive` and g ≤ 0 at
/// `non_positive`, from `start` (inside it, with its value and slope). Each round first
/// moves the end on the start's side to it, then takes the Newton step if the slope
/// points the right way (g falling from `positive` towards `non_positive`) and the step
/// lands strictly inside the bracket, else the bracket's midpoint `0.5 * (a + b)`; it
/// stops after evaluating a point with |g| ≤ `value_tolerance` or once the bracket is at
/// most `width` wide, and returns the last point evaluated. For a function only piecewise
/// smooth (a force that changes law where a wheel lifts off), the bracket keeps it safe.
///
/// # Errors
///
/// The closure's error, at once.
pub fn safeguarded_newton_1d<E>(
    positive: f64,
    non_positive: f64,
    start: Sample,
    options: &SafeguardedOptions,
    mut g: impl FnMut(f64) -> Result<(f64, f64), E>,
) -> Result<Root1d, E> {
    let (mut a, mut b) = (positive, non_positive);
    let falling = a < b;
    let mut point = start;
    for iteration in 0..options.max_iterations {
        if point.value > 0.0 {
            a = point.x;
        } else {
            b = point.x;
        }
        let newton = point.x - point.value / point.slope;
        let usable = if falling {
            point.slope < 0.0 && newton > a && newton < b
        } else {
            point.slope > 0.0 && newton < a && newton > b
        };
        let next = if usable { newton } else { 0.5 * (a + b) };
        let (value, slope) = g(next)?;
        point = Sample {
            x: next,
            value,
            slope,
        };
        let stopped = if value.abs() <= options.value_tolerance {
            Some(Stopped::Root)
        } else if (b - a).abs() <= options.width {
            Some(Stopped::Width)
        } else {
            None
        };
        if let Some(stopped) = stopped {
            return Ok(Root1d {
                last: point,
                iterations: iteration + 1,
                stopped,
            });
        }
    }
    Ok(Root1d {
        last: point,
        iterations: options.max_iterations,
        stopped: Stopped::Halvings,
    })
}
