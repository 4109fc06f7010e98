//! The one place faer is called: a dense solve that refuses to return garbage.

use faer::prelude::*;
use faer::{Col, Mat};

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
    fn refuses_a_singular_system() {
        let a = Mat::from_fn(2, 2, |i, j| [[1.0, 2.0], [2.0, 4.0]][i][j]);
        let b = Col::from_fn(2, |i| [1.0, 1.0][i]);
        assert!(solve_dense(&a, &b).is_err());
    }
}
