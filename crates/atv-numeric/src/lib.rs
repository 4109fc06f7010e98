//! The workspace's one numeric toolbox: the small solvers the model crates share, so that
//! each method exists once, with one stopping rule and a result that says why it stopped.
//!
//! - [`linear`]: dense solves that refuse to return garbage ([`solve_small`] on stack
//!   buffers for up to [`MAX_DIM`] unknowns, [`solve_dense`] on the heap); the only faer
//!   calls.
//! - [`newton`]: one damped Newton method ([`damped_newton`]) for a few unknowns, with one
//!   merit function, an Armijo line search, a per-component step limit and a
//!   [`Termination`] (converged, stalled, singular, diverged, out of iterations,
//!   interrupted); [`central_difference_jacobian`] and, for tests of analytic
//!   Jacobians, [`jacobian_mismatch`].
//! - [`mod@bisect`]: bisection on a predicate, on a sign change or on the caller's own
//!   classification, and a safeguarded 1-D Newton method; every loop has a hard cap.
//! - [`golden`]: golden-section maximisation and minimisation.
//! - [`grid`]: evenly spaced values by a number of intervals or by a step, streamed.
//!
//! What it must not know: vehicles, physics, units and file formats. It takes numbers and
//! closures and returns numbers; no file or terminal I/O, no allocation in the Newton
//! loop, and no faer type in its interface (matrices are row-major arrays or slices).
//!
//! ```
//! use atv_numeric::{
//!     Evaluation, NewtonOptions, Termination, central_difference_jacobian, damped_newton,
//! };
//!
//! // x² + y² = 4 and x = y: the root (√2, √2).
//! let residual = |x: &[f64; 2]| Some([x[0] * x[0] + x[1] * x[1] - 4.0, x[0] - x[1]]);
//! let options = NewtonOptions::new(2, [1.0, 1.0]);
//! let outcome = damped_newton(
//!     [1.0, 2.0],
//!     &options,
//!     |x| residual(x).map(|residual| Evaluation { residual, extra: () }),
//!     |x, _| central_difference_jacobian(x, 2, &[1e-6, 1e-6], residual),
//!     |_, _, _| false,
//! )?;
//! assert_eq!(outcome.termination, Termination::Converged);
//! assert!((outcome.x[0] - 2f64.sqrt()).abs() < 1e-12);
//! # Ok::<(), atv_numeric::NewtonError>(())
//! ```

pub mod bisect;
pub mod golden;
pub mod grid;
pub mod linear;
pub mod newton;

pub use bisect::{
    Bracket, Interrupted, Root1d, SafeguardedOptions, Sample, Side, Stop, Stopped, bisect,
    bisect_predicate, bisect_sign_change, safeguarded_newton_1d,
};
pub use golden::{GoldenSection, maximise_golden, minimise_golden};
pub use grid::{Grid, GridError, by_count, by_step, count_for_step};
pub use linear::{
    LinearError, MAX_DIM, TridiagonalFactors, solve_dense, solve_small, solve_tridiagonal,
    solve_tridiagonal_into,
};
pub use newton::{
    Evaluation, NewtonError, NewtonOptions, NewtonOutcome, Termination, broyden_update,
    central_difference_jacobian, damped_newton, forward_difference_jacobian, jacobian_mismatch,
};

#[cfg(test)]
mod tests;
