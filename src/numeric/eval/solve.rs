//! Dense solves of `M x = b` in place on preallocated storage, generic over the scalar: `L D Lᵀ` (the
//! square-root-free Cholesky) for the symmetric positive definite mass matrices every physical model
//! gives, LU with partial pivoting as the fallback. Both report a cheap condition estimate from their
//! pivots.

use crate::numeric::compile::scalar::Scalar;

/// How a solve went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Factorization {
    /// `M = L D Lᵀ` (Cholesky without square roots).
    Ldlt,
    /// LU with partial pivoting (M was not positive definite).
    Lu,
}

/// The outcome of a successful solve: which factorization and the pivot-ratio condition estimate
/// (`max d_j / min d_j` for `L D Lᵀ`, `max |U_jj| / min |U_jj|` for LU). It is a lower bound on
/// the 2-norm condition number, cheap and usually within a small factor of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveInfo {
    /// The factorization used.
    pub factorization: Factorization,
    /// The condition estimate.
    pub condition: f64,
}

/// The least and greatest of `values` (`f64::min`/`max`: a NaN is skipped), from `(inf, 0)`.
pub(crate) fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

/// Solves `a x = b` for a symmetric positive definite `a` by `L D Lᵀ` (row-major `n x n`; its lower
/// triangle is read and overwritten by `L`, and `D` goes on the diagonal); `b` becomes `x`; `w`
/// (`n x n`) and `inv_d` (`n`) are scratch. `None` when a pivot is not positive (not positive definite,
/// or singular). No square roots, one division per pivot, and every inner loop a contiguous dot
/// product or update.
pub(crate) fn ldlt_in_place<S: Scalar>(
    a: &mut [S],
    n: usize,
    b: &mut [S],
    w: &mut [S],
    inv_d: &mut [S],
) -> Option<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    let dot = |x: &[S], y: &[S]| x.iter().zip(y).fold(S::from_f64(0.0), |acc, (p, q)| acc + *p * *q);
    for j in 0..n {
        // W[j][k] = L[j][k] d[k] for k < j, kept in its own row-major buffer.
        let d = a[j * n + j] - dot(&w[j * n..j * n + j], &a[j * n..j * n + j]);
        let dv = d.value();
        if dv.is_nan() || dv <= 0.0 || !dv.is_finite() {
            return None;
        }
        lo = lo.min(dv);
        hi = hi.max(dv);
        a[j * n + j] = d;
        let inv = S::from_f64(1.0) / d;
        inv_d[j] = inv;
        for i in j + 1..n {
            let s = a[i * n + j] - dot(&w[i * n..i * n + j], &a[j * n..j * n + j]);
            w[i * n + j] = s;
            a[i * n + j] = s * inv;
        }
    }
    for i in 0..n {
        b[i] = b[i] - dot(&a[i * n..i * n + i], &b[..i]);
    }
    for i in 0..n {
        b[i] = b[i] * inv_d[i];
    }
    for i in (0..n).rev() {
        let xi = b[i];
        for (bk, l) in b[..i].iter_mut().zip(&a[i * n..i * n + i]) {
            *bk = *bk - *l * xi;
        }
    }
    Some(hi / lo)
}

/// Solves `a x = b` by LU with partial pivoting (row-major `a`, overwritten); `b` becomes `x`.
/// `None` when a pivot is exactly zero or not finite.
pub(crate) fn lu_in_place<S: Scalar>(a: &mut [S], n: usize, b: &mut [S]) -> Option<f64> {
    let c = factor(a, n, |j, p| b.swap(j, p))?;
    substitute(a, n, b, 1);
    Some(c)
}

/// LU with partial pivoting of the row-major `n x n` matrix `a` in place, the row permutation in
/// `piv`; `None` when a pivot is exactly zero or not finite, else the pivot-ratio condition estimate.
/// Pair with [`lu_solve`] for several right-hand sides.
pub(crate) fn lu_factor<S: Scalar>(a: &mut [S], n: usize, piv: &mut [usize]) -> Option<f64> {
    factor(a, n, |j, p| piv[j] = p)
}

/// Solves with the factors of [`lu_factor`]: `b` (row-major `n x k`, `k` right-hand sides as columns)
/// becomes the solution.
pub(crate) fn lu_solve<S: Scalar>(a: &[S], n: usize, piv: &[usize], b: &mut [S], k: usize) {
    for (j, &p) in piv.iter().enumerate().take(n) {
        if p != j {
            for c in 0..k {
                b.swap(j * k + c, p * k + c);
            }
        }
    }
    substitute(a, n, b, k);
}

/// The factorization: `L` (unit diagonal, below) and `U` in `a`; `on_pivot(j, p)` is told of each
/// pivot row `p` chosen for column `j` (also when `p == j`), before the elimination below it.
fn factor<S: Scalar>(a: &mut [S], n: usize, mut on_pivot: impl FnMut(usize, usize)) -> Option<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for j in 0..n {
        let mut p = j;
        for i in j + 1..n {
            if a[i * n + j].value().abs() > a[p * n + j].value().abs() {
                p = i;
            }
        }
        if p != j {
            for k in 0..n {
                a.swap(j * n + k, p * n + k);
            }
        }
        on_pivot(j, p);
        let pivot = a[j * n + j];
        let pv = pivot.value().abs();
        if pv.is_nan() || pv <= 0.0 || !pv.is_finite() {
            return None;
        }
        lo = lo.min(pv);
        hi = hi.max(pv);
        for i in j + 1..n {
            let f = a[i * n + j] / pivot;
            a[i * n + j] = f;
            for k in j + 1..n {
                a[i * n + k] = a[i * n + k] - f * a[j * n + k];
            }
        }
    }
    Some(if n == 0 { 1.0 } else { hi / lo })
}

/// Forward substitution with the unit lower triangle, back substitution with the upper one, on `k`
/// right-hand sides already permuted.
fn substitute<S: Scalar>(a: &[S], n: usize, b: &mut [S], k: usize) {
    for i in 0..n {
        for j in 0..i {
            let f = a[i * n + j];
            for c in 0..k {
                b[i * k + c] = b[i * k + c] - f * b[j * k + c];
            }
        }
    }
    for i in (0..n).rev() {
        for j in i + 1..n {
            let f = a[i * n + j];
            for c in 0..k {
                b[i * k + c] = b[i * k + c] - f * b[j * k + c];
            }
        }
        let d = a[i * n + i];
        for c in 0..k {
            b[i * k + c] = b[i * k + c] / d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual(m: &[f64], n: usize, x: &[f64], b: &[f64]) -> f64 {
        (0..n).map(|i| ((0..n).map(|k| m[i * n + k] * x[k]).sum::<f64>() - b[i]).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn ldlt_solves_spd_and_refuses_indefinite() {
        let m = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let b = [1.0, -2.0, 0.5];
        let (mut a, mut x) = (m, b);
        let cond = ldlt_in_place(&mut a, 3, &mut x, &mut [0.0; 9], &mut [0.0; 3]).expect("SPD");
        assert!(residual(&m, 3, &x, &b) < 1e-14);
        assert!((1.0..10.0).contains(&cond));
        let mut ind = [1.0, 2.0, 2.0, 1.0];
        assert!(ldlt_in_place(&mut ind, 2, &mut [1.0, 1.0], &mut [0.0; 4], &mut [0.0; 2]).is_none());
    }

    #[test]
    fn lu_factor_solves_several_right_hand_sides() {
        let m = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let mut a = m;
        let mut piv = [0; 3];
        assert!(lu_factor(&mut a, 3, &mut piv).is_some());
        // Two right-hand sides as columns: b = M [1 2 3; -1 0 1]ᵀ.
        let x = [[1.0, 2.0, 3.0], [-1.0, 0.0, 1.0]];
        let mut b = [0.0; 6];
        for i in 0..3 {
            for (c, xc) in x.iter().enumerate() {
                b[i * 2 + c] = (0..3).map(|j| m[i * 3 + j] * xc[j]).sum();
            }
        }
        lu_solve(&a, 3, &piv, &mut b, 2);
        for i in 0..3 {
            for (c, xc) in x.iter().enumerate() {
                assert!((b[i * 2 + c] - xc[i]).abs() < 1e-14);
            }
        }
        let mut s = [1.0, 2.0, 2.0, 4.0];
        assert!(lu_factor(&mut s, 2, &mut [0; 2]).is_none());
    }

    #[test]
    fn lu_solves_indefinite_and_nonsymmetric_and_detects_singular() {
        // Indefinite, needs a row swap (zero in the first pivot).
        let m = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, -1.0];
        let b = [1.0, 2.0, 3.0];
        let (mut a, mut x) = (m, b);
        lu_in_place(&mut a, 3, &mut x).expect("non-singular");
        assert!(residual(&m, 3, &x, &b) < 1e-14);
        let mut sing = [1.0, 2.0, 2.0, 4.0];
        assert!(lu_in_place(&mut sing, 2, &mut [1.0, 1.0]).is_none());
    }
}
