//! Dense linear solves that refuse to return garbage: the one place faer is called.
//!
//! [`solve_small`] runs faer's in-place partial-pivoting LU on stack buffers, so a Newton
//! loop over a few unknowns allocates nothing; [`solve_dense`] is the general form (heap
//! matrices) for larger systems. Both take plain row-major arrays, check that the answer
//! is finite and that it solves the system to a relative 1e-8 (an LU of a singular matrix
//! returns a finite but meaningless answer without complaint), and return
//! [`LinearError::Singular`] otherwise. No faer type appears in this module's interface.

use std::mem::MaybeUninit;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
use faer::linalg::lu::partial_pivoting::solve::{solve_in_place, solve_in_place_scratch};
use faer::prelude::*;
use faer::{Col, Mat, MatMut, MatRef, Par};
use thiserror::Error;

/// Largest system [`solve_small`] takes (and so the largest `M` of
/// [`crate::newton::damped_newton`]).
pub const MAX_DIM: usize = 17;

/// Bytes of stack scratch [`solve_small`] keeps for faer's LU and solve. faer states what
/// it needs ([`StackReq`]); if that ever exceeds this, the solve takes the scratch from the
/// heap instead of panicking (a test checks that it does not for any n ≤ [`MAX_DIM`]).
const SCRATCH_BYTES: usize = 1024;

/// Relative residual a solution must reach: ‖J dx − b‖∞ ≤ 1e-8 · max(‖b‖∞, 1).
const RESIDUAL_TOLERANCE: f64 = 1e-8;

/// Why a linear solve gave no answer.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum LinearError {
    /// The system is singular or too ill-conditioned: the solution was not finite, or it
    /// did not solve the system to a relative 1e-8.
    #[error("singular linear system (solve residual {residual:.3e})")]
    Singular {
        /// ‖J dx − b‖∞ of the attempted solution (NaN when it was not finite).
        residual: f64,
    },
    /// More unknowns than the stack buffers hold.
    #[error("a {n}-unknown system does not fit buffers for {capacity}")]
    TooLarge {
        /// Unknowns asked for.
        n: usize,
        /// Unknowns the buffers hold (the array size `M`).
        capacity: usize,
    },
    /// The matrix does not have n² entries for an n-entry right-hand side.
    #[error("a matrix of {entries} entries for a right-hand side of {n}: need n² entries")]
    Shape {
        /// Entries in the row-major matrix slice.
        entries: usize,
        /// Entries in the right-hand side.
        n: usize,
    },
}

/// The residual check both solves share: `Ok(())` when `residual` (‖J dx − b‖∞) is small
/// against the right-hand side's size `scale` (‖b‖∞).
fn check_residual(residual: f64, scale: f64) -> Result<(), LinearError> {
    if residual <= RESIDUAL_TOLERANCE * scale.max(1.0) {
        Ok(())
    } else {
        Err(LinearError::Singular { residual })
    }
}

/// Solves the n×n system `matrix · x = rhs`, n = `rhs.len()`, with `matrix` row-major
/// (`matrix[i * n + j]` is row i, column j), by faer's partial-pivoting LU on heap
/// matrices.
///
/// # Errors
///
/// [`LinearError::Shape`] when `matrix.len() != n²`; [`LinearError::Singular`] when the
/// solution is not finite or does not solve the system to a relative 1e-8.
pub fn solve_dense(matrix: &[f64], rhs: &[f64]) -> Result<Vec<f64>, LinearError> {
    let n = rhs.len();
    if n.checked_mul(n) != Some(matrix.len()) {
        return Err(LinearError::Shape {
            entries: matrix.len(),
            n,
        });
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let a = Mat::<f64>::from_fn(n, n, |i, j| matrix[i * n + j]);
    let b = Col::<f64>::from_fn(n, |i| rhs[i]);
    let dx = a.partial_piv_lu().solve(&b);
    let x: Vec<f64> = (0..n).map(|i| dx[i]).collect();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(LinearError::Singular { residual: f64::NAN });
    }
    let check = &a * &dx - &b;
    let residual = (0..n).map(|i| check[i].abs()).fold(0.0, f64::max);
    let scale = rhs
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    check_residual(residual, scale)?;
    Ok(x)
}

/// The scratch faer asks for to factor an n×n matrix and then solve for one right-hand
/// side with it (the two run one after the other, so the larger of the two).
fn scratch_for(n: usize) -> StackReq {
    lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
        .or(solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq))
}

/// Whether the stack scratch of [`solve_small`] holds what faer asks for at size `n`.
pub(crate) fn scratch_fits(n: usize) -> bool {
    scratch_for(n).unaligned_bytes_required() <= SCRATCH_BYTES
}

/// Solves the n×n system `matrix · x = rhs` (row-major `matrix[i][j]`, the leading n×n
/// block of the arrays; entries past n are ignored and returned as zero) with faer's
/// partial-pivoting LU in place on stack buffers: no allocation. Checks, as
/// [`solve_dense`] does, that `x` is finite and solves the system to a relative 1e-8.
///
/// `M` may be at most [`MAX_DIM`] (a compile-time check).
///
/// # Errors
///
/// [`LinearError::TooLarge`] when `n > M`; [`LinearError::Singular`] as [`solve_dense`].
pub fn solve_small<const M: usize>(
    matrix: &[[f64; M]; M],
    rhs: &[f64; M],
    n: usize,
) -> Result<[f64; M], LinearError> {
    const { assert!(M <= MAX_DIM, "solve_small takes at most MAX_DIM unknowns") };
    if n > M {
        return Err(LinearError::TooLarge { n, capacity: M });
    }
    let mut dx = [0.0; M];
    if n == 0 {
        return Ok(dx);
    }
    // Column-major n×n copy, as faer's factorisation wants it, in an M×M buffer (not
    // MAX_DIM², which would be zeroed on every call of a small system).
    let mut buffer = [[0.0; M]; M];
    let lu = buffer.as_flattened_mut();
    for j in 0..n {
        for i in 0..n {
            lu[j * n + i] = matrix[i][j];
        }
    }
    dx[..n].copy_from_slice(&rhs[..n]);
    let (mut perm, mut perm_inv) = ([0usize; MAX_DIM], [0usize; MAX_DIM]);
    let mut factor_and_solve = |stack: &mut MemStack| {
        let factors = MatMut::from_column_major_slice_mut(&mut lu[..n * n], n, n);
        let (_, permutation) = lu_in_place(
            factors,
            &mut perm[..n],
            &mut perm_inv[..n],
            Par::Seq,
            stack,
            Default::default(),
        );
        let factors = MatRef::from_column_major_slice(&lu[..n * n], n, n);
        let solution = MatMut::from_column_major_slice_mut(&mut dx[..n], n, 1);
        // L (unit lower) and U share the factored matrix, as in faer's own solver.
        solve_in_place(factors, factors, permutation, solution, Par::Seq, stack);
    };
    if scratch_fits(n) {
        let mut scratch = [MaybeUninit::<u8>::uninit(); SCRATCH_BYTES];
        factor_and_solve(MemStack::new(&mut scratch));
    } else {
        let mut scratch = MemBuffer::new(scratch_for(n));
        factor_and_solve(MemStack::new(&mut scratch));
    }
    if dx[..n].iter().any(|v| !v.is_finite()) {
        return Err(LinearError::Singular { residual: f64::NAN });
    }
    let mut residual: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for i in 0..n {
        let row: f64 = (0..n).map(|j| matrix[i][j] * dx[j]).sum();
        residual = residual.max((row - rhs[i]).abs());
        scale = scale.max(rhs[i].abs());
    }
    check_residual(residual, scale)?;
    Ok(dx)
}

/// Solves the tridiagonal system with sub-diagonal `lower` (`lower[i]` multiplies
/// x[i − 1] in row i; `lower[0]` unused), diagonal `diagonal` and super-diagonal `upper`
/// (`upper[i]` multiplies x[i + 1]; the last unused), by the Thomas algorithm: O(n), no
/// allocation beyond the answer, no pivoting — so, like the dense solves, the answer is
/// checked to solve the system to a relative 1e-8; a system that needs pivoting is
/// [`LinearError::Singular`] here (the caller may then use [`solve_dense`]).
///
/// # Errors
///
/// [`LinearError::Shape`] when the four slices differ in length; [`LinearError::Singular`]
/// for a zero pivot, a non-finite answer or one that does not solve the system.
pub fn solve_tridiagonal(
    lower: &[f64],
    diagonal: &[f64],
    upper: &[f64],
    rhs: &[f64],
) -> Result<Vec<f64>, LinearError> {
    let (mut factors, mut x) = (TridiagonalFactors::default(), Vec::new());
    solve_tridiagonal_into(lower, diagonal, upper, rhs, &mut factors, &mut x)?;
    Ok(x)
}

/// [`solve_tridiagonal`] into `x`, with `factors` for the elimination: both reused (a
/// solver in a hot loop allocates nothing).
///
/// # Errors
///
/// As [`solve_tridiagonal`].
pub fn solve_tridiagonal_into(
    lower: &[f64],
    diagonal: &[f64],
    upper: &[f64],
    rhs: &[f64],
    factors: &mut TridiagonalFactors,
    x: &mut Vec<f64>,
) -> Result<(), LinearError> {
    let n = rhs.len();
    if lower.len() != n || diagonal.len() != n || upper.len() != n {
        return Err(LinearError::Shape {
            entries: lower.len().max(diagonal.len()).max(upper.len()),
            n,
        });
    }
    factors.factor(lower, diagonal, upper)?;
    factors.solve_into(lower, diagonal, upper, rhs, x)
}

/// A tridiagonal matrix's Thomas elimination (its pivots and eliminated super-diagonal),
/// kept to solve several right-hand sides: each solve is then [`solve_tridiagonal`]'s,
/// bit for bit, without eliminating the matrix again.
#[derive(Debug, Clone, Default)]
pub struct TridiagonalFactors {
    pivots: Vec<f64>,
    eliminated_upper: Vec<f64>,
}

impl TridiagonalFactors {
    /// Eliminates the matrix of sub-diagonal `lower`, diagonal `diagonal` and
    /// super-diagonal `upper` (laid out as [`solve_tridiagonal`]'s), replacing the last.
    ///
    /// # Errors
    ///
    /// [`LinearError::Shape`] when the three slices differ in length;
    /// [`LinearError::Singular`] for a zero or non-finite pivot.
    pub fn factor(
        &mut self,
        lower: &[f64],
        diagonal: &[f64],
        upper: &[f64],
    ) -> Result<(), LinearError> {
        let n = diagonal.len();
        self.pivots.clear();
        self.eliminated_upper.clear();
        if lower.len() != n || upper.len() != n {
            return Err(LinearError::Shape {
                entries: lower.len().max(upper.len()),
                n,
            });
        }
        let mut previous_c = 0.0;
        for i in 0..n {
            let sub = if i > 0 { lower[i] } else { 0.0 };
            let pivot = diagonal[i] - sub * previous_c;
            if pivot.abs() <= f64::MIN_POSITIVE || !pivot.is_finite() {
                self.pivots.clear();
                self.eliminated_upper.clear();
                return Err(LinearError::Singular { residual: f64::NAN });
            }
            let c = if i + 1 < n { upper[i] / pivot } else { 0.0 };
            self.pivots.push(pivot);
            self.eliminated_upper.push(c);
            previous_c = c;
        }
        Ok(())
    }

    /// Solves the eliminated system for `rhs` into `x`, checked against the matrix it was
    /// made from (`lower`, `diagonal`, `upper`, as given to [`Self::factor`]).
    ///
    /// # Errors
    ///
    /// [`LinearError::Shape`] when `rhs` or the matrix is not the eliminated one's size;
    /// [`LinearError::Singular`] for a non-finite answer or one that does not solve the
    /// system.
    pub fn solve_into(
        &self,
        lower: &[f64],
        diagonal: &[f64],
        upper: &[f64],
        rhs: &[f64],
        x: &mut Vec<f64>,
    ) -> Result<(), LinearError> {
        let n = rhs.len();
        if self.pivots.len() != n || lower.len() != n || diagonal.len() != n || upper.len() != n {
            return Err(LinearError::Shape {
                entries: self.pivots.len(),
                n,
            });
        }
        if n == 0 {
            x.clear();
            return Ok(());
        }
        // The loops run over zipped slices (no index checks: this solve runs three times
        // an arm band at every step of the coupled Newton); the arithmetic, and its
        // order, are the indexed loops'.
        x.clear();
        let mut previous_x = 0.0;
        x.extend(
            rhs.iter()
                .zip(&self.pivots)
                .enumerate()
                .map(|(i, (&r, &pivot))| {
                    let sub = if i > 0 { lower[i] } else { 0.0 };
                    previous_x = (r - sub * previous_x) / pivot;
                    previous_x
                }),
        );
        let mut next = x[n - 1];
        for (value, &c) in x[..n - 1].iter_mut().zip(&self.eliminated_upper).rev() {
            *value -= c * next;
            next = *value;
        }
        // Row i: d_i x_i − r_i, then + l_i x_{i−1}, then + u_i x_{i+1}.
        let row = |i: usize| diagonal[i] * x[i] - rhs[i];
        let mut residual: f64 = 0.0;
        if n == 1 {
            residual = row(0).abs();
        } else {
            residual = residual.max((row(0) + upper[0] * x[1]).abs());
            for (i, window) in x.windows(3).enumerate() {
                let i = i + 1;
                let middle = diagonal[i] * window[1] - rhs[i] + lower[i] * window[0];
                residual = residual.max((middle + upper[i] * window[2]).abs());
            }
            let last = n - 1;
            residual = residual.max((row(last) + lower[last] * x[last - 1]).abs());
        }
        if !residual.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return Err(LinearError::Singular { residual: f64::NAN });
        }
        let scale = rhs.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        check_residual(residual, scale)
    }
}
