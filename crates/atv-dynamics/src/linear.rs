//! The one place faer is called: dense solves that refuse to return garbage.
//!
//! [`solve_small`] runs faer's in-place partial-pivoting LU on stack buffers, so the
//! static solver's Newton loop allocates nothing; [`solve_dense`] is the general form
//! (heap matrices) for the larger, finite-difference systems of the drive solver.

use std::mem::MaybeUninit;

use faer::dyn_stack::MemStack;
use faer::linalg::lu::partial_pivoting::{factor::lu_in_place, solve::solve_in_place};
use faer::prelude::*;
use faer::{Col, Mat, MatMut, MatRef, Par};

/// Largest system [`solve_small`] takes.
pub(crate) const SMALL: usize = 8;

/// A linear solve that produced no usable answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SingularSystem {
    /// ‖J dx − b‖∞ of the attempted solution (NaN when it was not finite).
    pub residual: f64,
}

/// Solves `jacobian · dx = rhs` by partial-pivoting LU, checking that `dx` is finite and
/// that it solves the system to a relative 1e-8 (an LU of a singular matrix returns a
/// finite but meaningless answer without complaint).
pub(crate) fn solve_dense(jacobian: &Mat<f64>, rhs: &Col<f64>) -> Result<Col<f64>, SingularSystem> {
    let dx = jacobian.partial_piv_lu().solve(rhs);
    let finite = (0..dx.nrows()).all(|i| dx[i].is_finite());
    if !finite {
        return Err(SingularSystem { residual: f64::NAN });
    }
    let check = jacobian * &dx - rhs;
    let residual = (0..check.nrows())
        .map(|i| check[i].abs())
        .fold(0.0, f64::max);
    let scale = (0..rhs.nrows())
        .map(|i| rhs[i].abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    if residual > 1e-8 * scale.max(1.0) {
        return Err(SingularSystem { residual });
    }
    Ok(dx)
}

/// Solves the n×n system `jacobian · dx = rhs` (row-major `jacobian[i][j]`, n ≤ [`SMALL`])
/// with faer's partial-pivoting LU in place on stack buffers, checking, as
/// [`solve_dense`] does, that `dx` is finite and solves the system to a relative 1e-8.
pub(crate) fn solve_small<const M: usize>(
    jacobian: &[[f64; M]; M],
    rhs: &[f64; M],
    n: usize,
) -> Result<[f64; M], SingularSystem> {
    debug_assert!(n <= M && M <= SMALL);
    let mut lu = [0.0; SMALL * SMALL];
    for j in 0..n {
        for i in 0..n {
            lu[j * n + i] = jacobian[i][j];
        }
    }
    let mut dx = [0.0; M];
    dx[..n].copy_from_slice(&rhs[..n]);
    let (mut perm, mut perm_inv) = ([0usize; SMALL], [0usize; SMALL]);
    // Scratch for the row permutation of one right-hand side: n indices and n values, with
    // room for alignment.
    let mut scratch = [MaybeUninit::<u8>::uninit(); 1024];
    let stack = MemStack::new(&mut scratch);
    {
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
    }
    if dx[..n].iter().any(|v| !v.is_finite()) {
        return Err(SingularSystem { residual: f64::NAN });
    }
    let mut residual: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for i in 0..n {
        let row: f64 = (0..n).map(|j| jacobian[i][j] * dx[j]).sum();
        residual = residual.max((row - rhs[i]).abs());
        scale = scale.max(rhs[i].abs());
    }
    if residual > 1e-8 * scale.max(1.0) {
        return Err(SingularSystem { residual });
    }
    Ok(dx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_regular_system() {
        let a = Mat::from_fn(2, 2, |i, j| [[2.0, 1.0], [1.0, 3.0]][i][j]);
        let b = Col::from_fn(2, |i| [3.0, 5.0][i]);
        let x = solve_dense(&a, &b).unwrap();
        assert!((x[0] - 0.8).abs() < 1e-14 && (x[1] - 1.4).abs() < 1e-14);
    }

    #[test]
    fn the_stack_solve_matches_the_heap_solve() {
        let jacobian = [
            [4.0, 1.0, 0.5, 0.0],
            [1.0, 3.0, 0.2, 1.0],
            [0.0, 2.0, 5.0, 1.0],
            [1.0, 0.0, 1.0, 2.0],
        ];
        let rhs = [1.0, -2.0, 0.5, 3.0];
        for n in 1..=4 {
            let small = solve_small(&jacobian, &rhs, n).unwrap();
            let a = Mat::from_fn(n, n, |i, j| jacobian[i][j]);
            let b = Col::from_fn(n, |i| rhs[i]);
            let dense = solve_dense(&a, &b).unwrap();
            for i in 0..n {
                assert!((small[i] - dense[i]).abs() < 1e-14, "n {n}, {i}");
            }
        }
        let singular = [
            [1.0, 2.0, 0.0, 0.0],
            [2.0, 4.0, 0.0, 0.0],
            [0.0; 4],
            [0.0; 4],
        ];
        assert!(solve_small(&singular, &[1.0, 1.0, 0.0, 0.0], 2).is_err());
    }

    #[test]
    fn refuses_a_singular_system() {
        let a = Mat::from_fn(2, 2, |i, j| [[1.0, 2.0], [2.0, 4.0]][i][j]);
        let b = Col::from_fn(2, |i| [1.0, 1.0][i]);
        assert!(solve_dense(&a, &b).is_err());
    }
}
