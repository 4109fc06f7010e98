//! One damped Newton method for small square systems, with one merit function, one
//! Armijo line search and a termination reason that says why it stopped.
//!
//! The unknowns live in a stack array `[f64; M]` of which the first `dim` are used (so a
//! solver whose unknown count changes at run time, such as an active-set search, keeps
//! one array type). Each evaluation of the equations returns the residual and a payload
//! `S` the caller attaches (say, the wheel furthest past its stop); the Jacobian is asked
//! for separately, and only at accepted iterates that need a step, so a finite-difference
//! Jacobian ([`central_difference_jacobian`]) costs nothing on rejected line-search
//! trials or at the converged point.
//!
//! The method, with scaled residuals ρ_i = r_i / scale_i:
//!
//! - converged when the max-norm ‖ρ‖∞ ≤ `tolerance`;
//! - Newton direction d from J d = −r ([`crate::linear::solve_small`]);
//! - merit φ = ½ Σ ρ_i², whose derivative along d is −2φ;
//! - first step length α0 = min(1, min_i max_step_i / |d_i|) (a per-component largest
//!   step), then Armijo backtracking: accept the first α = α0, α0/2, … with
//!   φ(x + α d) < φ(x) and φ(x + α d) ≤ (1 − 2·armijo·α) φ(x).

use thiserror::Error;

use crate::linear::{LinearError, MAX_DIM, solve_small};

/// The equations at one point: the residual (first `dim` entries used) and whatever the
/// caller attaches to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation<const M: usize, S> {
    /// The residual r(x); entries past `dim` are ignored.
    pub residual: [f64; M],
    /// The caller's payload for this point, handed back with the outcome and to the
    /// interrupt test.
    pub extra: S,
}

/// Settings of [`damped_newton`]. [`NewtonOptions::new`] gives the defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions<const M: usize> {
    /// Number of unknowns and equations used, 1 ≤ dim ≤ M.
    pub dim: usize,
    /// Residual scales: equation i is measured as r_i / scale_i (positive, finite).
    pub scales: [f64; M],
    /// Converged when every scaled residual is at most this (max-norm). Default 1e-12.
    pub tolerance: f64,
    /// A run that stops without converging (stalled, out of iterations, unable to
    /// evaluate further, interrupted) whose scaled max-norm is at most this still counts
    /// as [`NewtonOutcome::accepted`] (round-off in the residual sums). At least
    /// `tolerance`; default equal to it.
    pub acceptable: f64,
    /// Most Newton steps taken. Default 50.
    pub max_iterations: usize,
    /// Largest change of each unknown in one step (positive; `f64::INFINITY` for no
    /// limit, the default). The whole step is shortened, keeping its direction.
    pub max_step: [f64; M],
    /// Most halvings of the step length in one line search: it tries
    /// α0, α0/2, …, α0/2^max_backtracks. Default 30.
    pub max_backtracks: usize,
    /// Armijo constant c in φ(x + α d) ≤ (1 − 2cα) φ(x), 0 ≤ c < 0.5. Default 1e-4.
    pub armijo: f64,
}

impl<const M: usize> NewtonOptions<M> {
    /// The defaults for `dim` unknowns with residual `scales`.
    pub fn new(dim: usize, scales: [f64; M]) -> Self {
        NewtonOptions {
            dim,
            scales,
            tolerance: 1e-12,
            acceptable: 1e-12,
            max_iterations: 50,
            max_step: [f64::INFINITY; M],
            max_backtracks: 30,
            armijo: 1e-4,
        }
    }

    fn check(&self) -> Result<(), NewtonError> {
        let bad = |reason| Err(NewtonError::InvalidOptions { reason });
        if self.dim == 0 || self.dim > M {
            return bad("dim must be between 1 and the array size M");
        }
        if !self.scales[..self.dim]
            .iter()
            .all(|s| s.is_finite() && *s > 0.0)
        {
            return bad("every residual scale must be a positive finite number");
        }
        if !(self.tolerance >= 0.0 && self.acceptable >= self.tolerance) {
            return bad("need 0 ≤ tolerance ≤ acceptable");
        }
        if !self.max_step[..self.dim].iter().all(|s| *s > 0.0) {
            return bad("every largest step must be > 0 (f64::INFINITY for none)");
        }
        if !(0.0..0.5).contains(&self.armijo) {
            return bad("the Armijo constant must be in [0, 0.5)");
        }
        Ok(())
    }

    /// ‖r / scale‖∞ over the first `dim` entries.
    pub fn norm(&self, residual: &[f64; M]) -> f64 {
        (0..self.dim)
            .map(|i| (residual[i] / self.scales[i]).abs())
            .fold(0.0, f64::max)
    }

    /// φ = ½ Σ (r_i / scale_i)², the one merit function.
    fn merit(&self, residual: &[f64; M]) -> f64 {
        0.5 * (0..self.dim)
            .map(|i| (residual[i] / self.scales[i]).powi(2))
            .sum::<f64>()
    }
}

/// Why [`damped_newton`] stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Termination {
    /// The scaled max-norm reached `tolerance`.
    Converged,
    /// The line search found no step length that decreases the merit enough: the
    /// residual stayed above `tolerance` (a local minimum of φ that is not a root, or
    /// round-off).
    Stalled,
    /// The Newton system could not be solved at the last iterate.
    Singular {
        /// ‖J d + r‖∞ of the attempted solve (NaN when it was not finite).
        residual: f64,
    },
    /// The equations could not be evaluated where needed: the Jacobian was unavailable
    /// or not finite at the last iterate, or no trial point of the last line search
    /// could be evaluated (or had a finite residual).
    Diverged,
    /// `max_iterations` steps were taken without converging.
    MaxIterations,
    /// The caller's interrupt test fired at the last iterate.
    Interrupted,
}

/// Where [`damped_newton`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOutcome<const M: usize, S> {
    /// The last accepted iterate.
    pub x: [f64; M],
    /// The evaluation at `x` (with the caller's payload).
    pub evaluation: Evaluation<M, S>,
    /// Newton steps actually taken (accepted line searches).
    pub iterations: usize,
    /// Scaled max-norm ‖r / scale‖∞ at `x`.
    pub norm: f64,
    /// Why it stopped.
    pub termination: Termination,
    acceptable: f64,
}

impl<const M: usize, S> NewtonOutcome<M, S> {
    /// Whether `x` is a solution: converged, or stopped for another reason with the
    /// scaled max-norm at most `acceptable`.
    pub fn accepted(&self) -> bool {
        self.termination == Termination::Converged || self.norm <= self.acceptable
    }
}

/// Why [`damped_newton`] could not start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum NewtonError {
    /// The options are inconsistent.
    #[error("invalid Newton options: {reason}")]
    InvalidOptions {
        /// Which rule they break.
        reason: &'static str,
    },
    /// The equations cannot be evaluated at the start, or give a non-finite residual.
    #[error("the equations cannot be evaluated at the starting point")]
    BadStart,
}

fn finite<const M: usize>(values: &[f64; M], dim: usize) -> bool {
    values[..dim].iter().all(|v| v.is_finite())
}

/// Damped Newton from `x0` (entries past `dim` are carried through unchanged).
///
/// - `evaluate(x)`: the residual at x with the caller's payload, or `None` where the
///   equations are not defined (a rejected line-search trial, or [`Termination::Diverged`]
///   if no trial can be evaluated).
/// - `jacobian(x, evaluation)`: J_ij = ∂r_i/∂x_j at an accepted iterate (from the
///   payload for an analytic Jacobian, or [`central_difference_jacobian`]); `None` ends
///   the run as [`Termination::Diverged`].
/// - `interrupt(x, evaluation, iterations)`: asked at every iterate that has not
///   converged (iteration 0 is the start); `true` ends the run as
///   [`Termination::Interrupted`].
///
/// M is at most [`MAX_DIM`] (a compile-time check).
///
/// # Errors
///
/// [`NewtonError::InvalidOptions`] for inconsistent options and [`NewtonError::BadStart`]
/// when the start cannot be evaluated; every other end is an [`NewtonOutcome`] whose
/// [`Termination`] says why.
pub fn damped_newton<const M: usize, S>(
    x0: [f64; M],
    options: &NewtonOptions<M>,
    mut evaluate: impl FnMut(&[f64; M]) -> Option<Evaluation<M, S>>,
    mut jacobian: impl FnMut(&[f64; M], &Evaluation<M, S>) -> Option<[[f64; M]; M]>,
    mut interrupt: impl FnMut(&[f64; M], &Evaluation<M, S>, usize) -> bool,
) -> Result<NewtonOutcome<M, S>, NewtonError> {
    const { assert!(M <= MAX_DIM, "damped_newton takes at most MAX_DIM unknowns") };
    options.check()?;
    let dim = options.dim;
    let start = evaluate(&x0).ok_or(NewtonError::BadStart)?;
    if !finite(&start.residual, dim) {
        return Err(NewtonError::BadStart);
    }
    let mut x = x0;
    let mut current = start;
    let mut iterations = 0;
    let termination = loop {
        let norm = options.norm(&current.residual);
        if norm <= options.tolerance {
            break Termination::Converged;
        }
        if interrupt(&x, &current, iterations) {
            break Termination::Interrupted;
        }
        if iterations >= options.max_iterations {
            break Termination::MaxIterations;
        }
        let Some(matrix) = jacobian(&x, &current) else {
            break Termination::Diverged;
        };
        if !matrix[..dim].iter().all(|row| finite(row, dim)) {
            break Termination::Diverged;
        }
        let rhs: [f64; M] = std::array::from_fn(|i| -current.residual[i]);
        let direction = match solve_small(&matrix, &rhs, dim) {
            Ok(direction) => direction,
            Err(LinearError::Singular { residual }) => break Termination::Singular { residual },
            Err(_) => break Termination::Singular { residual: f64::NAN },
        };
        let phi = options.merit(&current.residual);
        let mut alpha: f64 = 1.0;
        for (d, limit) in direction[..dim].iter().zip(&options.max_step[..dim]) {
            if *d != 0.0 {
                alpha = alpha.min(limit / d.abs());
            }
        }
        let mut evaluated_any = false;
        let mut accepted = None;
        for _ in 0..=options.max_backtracks {
            let mut trial = x;
            for i in 0..dim {
                trial[i] += alpha * direction[i];
            }
            if let Some(candidate) = evaluate(&trial)
                && finite(&candidate.residual, dim)
            {
                evaluated_any = true;
                let phi_trial = options.merit(&candidate.residual);
                if phi_trial < phi && phi_trial <= (1.0 - 2.0 * options.armijo * alpha) * phi {
                    accepted = Some((trial, candidate));
                    break;
                }
            }
            alpha *= 0.5;
        }
        match accepted {
            Some((trial, candidate)) => {
                x = trial;
                current = candidate;
                iterations += 1;
            }
            None if evaluated_any => break Termination::Stalled,
            None => break Termination::Diverged,
        }
    };
    Ok(NewtonOutcome {
        x,
        norm: options.norm(&current.residual),
        evaluation: current,
        iterations,
        termination,
        acceptable: options.acceptable,
    })
}

/// The Jacobian J_ij = ∂r_i/∂x_j at `x` by central differences,
/// (r_i(x + h_j e_j) − r_i(x − h_j e_j)) / (2 h_j) with h_j = `steps[j]`, over the first
/// `dim` unknowns and equations (the rest of the matrix is zero). `None` when `dim > M`
/// or the residual cannot be evaluated at one of the 2·dim points.
pub fn central_difference_jacobian<const M: usize>(
    x: &[f64; M],
    dim: usize,
    steps: &[f64; M],
    mut residual: impl FnMut(&[f64; M]) -> Option<[f64; M]>,
) -> Option<[[f64; M]; M]> {
    jacobian_by_columns(dim, |j| {
        let (mut plus, mut minus) = (*x, *x);
        plus[j] += steps[j];
        minus[j] -= steps[j];
        let (forward, backward) = (residual(&plus)?, residual(&minus)?);
        Some(std::array::from_fn(|i| {
            (forward[i] - backward[i]) / (2.0 * steps[j])
        }))
    })
}

/// The matrix whose column j is `column(j)` (∂r/∂x_j), over the first `dim` unknowns and
/// equations (the rest zero); `None` when `dim > M` or a column cannot be had.
fn jacobian_by_columns<const M: usize>(
    dim: usize,
    mut column: impl FnMut(usize) -> Option<[f64; M]>,
) -> Option<[[f64; M]; M]> {
    if dim > M {
        return None;
    }
    let mut jacobian = [[0.0; M]; M];
    for j in 0..dim {
        let derivative = column(j)?;
        for (i, row) in jacobian.iter_mut().enumerate().take(dim) {
            row[j] = derivative[i];
        }
    }
    Some(jacobian)
}

/// Broyden's ("good") rank-one update of a Jacobian after a step: J ← J + (Δr − J Δx)
/// Δxᵀ D² / (Δxᵀ D² Δx), with D = diag(1 / `scales`) so that unknowns of different units
/// weigh alike, over the first `dim` unknowns. The updated matrix maps the last step
/// exactly (J Δx = Δr), so a Newton that carries it from step to step (instead of
/// differencing afresh) converges superlinearly. Nothing changes for a zero step.
pub fn broyden_update<const M: usize>(
    jacobian: &mut [[f64; M]; M],
    dim: usize,
    step: &[f64; M],
    change: &[f64; M],
    scales: &[f64; M],
) {
    let dim = dim.min(M);
    let weighted: [f64; M] = std::array::from_fn(|j| {
        if j < dim && scales[j] > 0.0 {
            step[j] / (scales[j] * scales[j])
        } else {
            0.0
        }
    });
    let denominator: f64 = (0..dim).map(|j| weighted[j] * step[j]).sum();
    if !(denominator > 0.0 && denominator.is_finite()) {
        return;
    }
    for (i, row) in jacobian.iter_mut().enumerate().take(dim) {
        let predicted: f64 = (0..dim).map(|j| row[j] * step[j]).sum();
        let miss = (change[i] - predicted) / denominator;
        for j in 0..dim {
            row[j] += miss * weighted[j];
        }
    }
}

/// The Jacobian J_ij = ∂r_i/∂x_j at `x` by forward differences from the residual `r`
/// there, (r_i(x + h_j e_j) − r_i) / h_j with h_j = `steps[j]`: half the evaluations of
/// [`central_difference_jacobian`], first-order accurate. `None` as for it.
pub fn forward_difference_jacobian<const M: usize>(
    x: &[f64; M],
    r: &[f64; M],
    dim: usize,
    steps: &[f64; M],
    mut residual: impl FnMut(&[f64; M]) -> Option<[f64; M]>,
) -> Option<[[f64; M]; M]> {
    jacobian_by_columns(dim, |j| {
        let mut plus = *x;
        plus[j] += steps[j];
        let forward = residual(&plus)?;
        Some(std::array::from_fn(|i| (forward[i] - r[i]) / steps[j]))
    })
}

/// For tests of an analytic Jacobian: the largest difference between `analytic` and the
/// central-difference Jacobian at `x` (steps `steps`, first `dim` unknowns), each entry
/// relative to the largest magnitude in its row of either matrix (so a tiny entry beside
/// large ones is not held to a relative accuracy finite differences cannot give).
/// Infinite when the residual cannot be evaluated or a difference is not finite; zero for
/// two zero rows.
pub fn jacobian_mismatch<const M: usize>(
    analytic: &[[f64; M]; M],
    x: &[f64; M],
    dim: usize,
    steps: &[f64; M],
    residual: impl FnMut(&[f64; M]) -> Option<[f64; M]>,
) -> f64 {
    let Some(numeric) = central_difference_jacobian(x, dim, steps, residual) else {
        return f64::INFINITY;
    };
    let mut worst: f64 = 0.0;
    for i in 0..dim {
        let size = (0..dim)
            .map(|j| analytic[i][j].abs().max(numeric[i][j].abs()))
            .fold(0.0, f64::max);
        for j in 0..dim {
            let difference = (analytic[i][j] - numeric[i][j]).abs();
            if !difference.is_finite() {
                return f64::INFINITY;
            }
            if difference > 0.0 {
                worst = worst.max(difference / size);
            }
        }
    }
    worst
}
