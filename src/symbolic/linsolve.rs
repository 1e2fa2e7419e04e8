//! Solving square linear systems of expressions exactly, by Gaussian elimination with pivots that are
//! not identically zero (tested with the simplifier, so a pivot is never a disguised zero).

use super::expr::Expr;
use crate::Error;
use nalgebra::DMatrix;

fn is_identically_zero(e: &Expr) -> Result<bool, Error> {
    if e.is_zero() {
        return Ok(true);
    }
    if e.is_number() {
        return Ok(false);
    }
    e.is_equivalent(&Expr::zero())
}

/// Solves `a x = b` for `x`, exactly. Returns the index of the unknown without a pivot on failure.
///
/// ```
/// use nalgebra::DMatrix;
/// use symdyn::symbolic::{Expr, Symbol, solve_linear};
/// let (m, k) = (Symbol::constant("m").expr(), Symbol::constant("k").expr());
/// let a = DMatrix::from_row_slice(2, 2, &[m.clone(), Expr::zero(), Expr::one(), m.clone()]);
/// let x = solve_linear(&a, &[k.clone(), Expr::zero()]).unwrap();
/// assert_eq!(x[0], &k / &m);
/// assert_eq!(x[1], -&k / m.powi(2));
/// ```
///
/// # Errors
/// [`Error::NotSquare`] for mismatched shapes; [`Error::Singular`] when no pivot exists for some unknown;
/// simplification limits.
pub fn solve_linear(a: &DMatrix<Expr>, b: &[Expr]) -> Result<Vec<Expr>, Error> {
    solve_linear_detailed(a, b).map_err(|(e, _)| e)
}

/// [`solve_linear`], with the index of the unknown that has no pivot when the system is singular, for
/// callers that name it.
pub(crate) fn solve_linear_detailed(a: &DMatrix<Expr>, b: &[Expr]) -> Result<Vec<Expr>, (Error, Option<usize>)> {
    let n = a.ncols();
    if a.nrows() != n || b.len() != n {
        return Err((Error::NotSquare { equations: a.nrows(), unknowns: n }, None));
    }
    let mut m: Vec<Vec<Expr>> =
        (0..n).map(|i| (0..n).map(|j| a[(i, j)].clone()).chain([b[i].clone()]).collect()).collect();
    for col in 0..n {
        let mut pivot = None;
        for row in col..n {
            if !is_identically_zero(&m[row][col]).map_err(|e| (e, None))? {
                pivot = Some(row);
                break;
            }
        }
        let Some(p) = pivot else {
            return Err((Error::Singular { what: "linear system" }, Some(col)));
        };
        m.swap(col, p);
        let inv = m[col][col].powi(-1);
        for j in col..=n {
            m[col][j] = &m[col][j] * &inv;
        }
        for row in 0..n {
            if row == col || m[row][col].is_zero() {
                continue;
            }
            let factor = m[row][col].clone();
            for j in col..=n {
                let t = &m[row][j] - &factor * &m[col][j];
                m[row][j] = t;
            }
        }
    }
    Ok(m.into_iter().map(|r| r[n].clone()).collect())
}
