//! Golden-section search for the extremum of a unimodal function on an interval.
//!
//! The sequence is fixed, so results repeat bit for bit: c = b − G(b − a) and
//! d = a + G(b − a) with G = [`GOLDEN`], f(c) and f(d) evaluated in that order; then,
//! while b − a > tolerance and fewer than `max_iterations` rounds have run, the better of
//! the two (f(c) > f(d) for a maximum, f(c) < f(d) for a minimum; ties and NaN go to the
//! second branch) keeps its side: either b = d, d = c, c = b − G(b − a), evaluate f(c), or
//! a = c, c = d, d = a + G(b − a), evaluate f(d). The answer is the final bracket; its
//! [`GoldenSection::midpoint`] `0.5 * (a + b)` is not evaluated (the caller usually wants
//! more than f there).

/// The golden ratio's conjugate (√5 − 1)/2, as the workspace has always written it.
pub const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// The bracket a golden-section search ended with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoldenSection {
    /// Lower end.
    pub a: f64,
    /// Upper end.
    pub b: f64,
    /// Rounds run (one evaluation each, after the first two).
    pub iterations: usize,
}

impl GoldenSection {
    /// `0.5 * (a + b)`: the estimate of the extremum.
    pub fn midpoint(&self) -> f64 {
        0.5 * (self.a + self.b)
    }
}

fn golden<E>(
    mut a: f64,
    mut b: f64,
    tolerance: f64,
    max_iterations: usize,
    mut f: impl FnMut(f64) -> Result<f64, E>,
    better: impl Fn(f64, f64) -> bool,
) -> Result<GoldenSection, E> {
    let mut c = b - GOLDEN * (b - a);
    let mut d = a + GOLDEN * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    let mut iterations = 0;
    while b - a > tolerance && iterations < max_iterations {
        if better(fc, fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - GOLDEN * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + GOLDEN * (b - a);
            fd = f(d)?;
        }
        iterations += 1;
    }
    Ok(GoldenSection { a, b, iterations })
}

/// Golden-section search for the maximum of `f` on [a, b] (a < b), until the bracket is
/// at most `tolerance` wide or after `max_iterations` rounds.
///
/// # Errors
///
/// The closure's error, at once.
pub fn maximise_golden<E>(
    a: f64,
    b: f64,
    tolerance: f64,
    max_iterations: usize,
    f: impl FnMut(f64) -> Result<f64, E>,
) -> Result<GoldenSection, E> {
    golden(a, b, tolerance, max_iterations, f, |c, d| c > d)
}

/// Golden-section search for the minimum of `f` on [a, b] (a < b), until the bracket is
/// at most `tolerance` wide or after `max_iterations` rounds.
///
/// # Errors
///
/// The closure's error, at once.
pub fn minimise_golden<E>(
    a: f64,
    b: f64,
    tolerance: f64,
    max_iterations: usize,
    f: impl FnMut(f64) -> Result<f64, E>,
) -> Result<GoldenSection, E> {
    golden(a, b, tolerance, max_iterations, f, |c, d| c < d)
}
