//! Dense solves of `M x = b` in place on preallocated storage, generic over the scalar: Cholesky for
//! the symmetric positive definite mass matrices every physical model gives, LU with partial pivoting
//! as the fallback. Both report a cheap condition estimate from their pivots.

use super::scalar::Scalar;

/// How a solve went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Factorization {
    /// Cholesky `M = L Lᵀ`.
    Cholesky,
    /// LU with partial pivoting (M was not positive definite).
    Lu,
}

/// The outcome of a successful solve: which factorization and the pivot-ratio condition estimate
/// (`(max L_jj / min L_jj)^2` for Cholesky, `max |U_jj| / min |U_jj|` for LU). It is a lower bound on
/// the 2-norm condition number, cheap and usually within a small factor of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveInfo {
    /// The factorization used.
    pub factorization: Factorization,
    /// The condition estimate.
    pub condition: f64,
}

/// Solves `a x = b` for a symmetric positive definite `a` (row-major `n x n`, overwritten by its
/// factor); `b` becomes `x`. `None` when a pivot is not positive (not positive definite, or singular).
pub(crate) fn cholesky_in_place<S: Scalar>(a: &mut [S], n: usize, b: &mut [S]) -> Option<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            let l = a[j * n + k];
            d = d - l * l;
        }
        let dv = d.value();
        if dv.is_nan() || dv <= 0.0 || !dv.is_finite() {
            return None;
        }
        let ljj = d.sqrt();
        a[j * n + j] = ljj;
        let lv = ljj.value();
        lo = lo.min(lv);
        hi = hi.max(lv);
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s = s - a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / ljj;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s = s - a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s = s - a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Some((hi / lo) * (hi / lo))
}

/// Solves `a x = b` by LU with partial pivoting (row-major `a`, overwritten); `b` becomes `x`.
/// `None` when a pivot is exactly zero or not finite.
pub(crate) fn lu_in_place<S: Scalar>(a: &mut [S], n: usize, b: &mut [S]) -> Option<f64> {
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
            b.swap(j, p);
        }
        let piv = a[j * n + j];
        let pv = piv.value().abs();
        if pv.is_nan() || pv <= 0.0 || !pv.is_finite() {
            return None;
        }
        lo = lo.min(pv);
        hi = hi.max(pv);
        for i in j + 1..n {
            let f = a[i * n + j] / piv;
            a[i * n + j] = f;
            for k in j + 1..n {
                a[i * n + k] = a[i * n + k] - f * a[j * n + k];
            }
            b[i] = b[i] - f * b[j];
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s = s - a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Some(hi / lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual(m: &[f64], n: usize, x: &[f64], b: &[f64]) -> f64 {
        (0..n).map(|i| ((0..n).map(|k| m[i * n + k] * x[k]).sum::<f64>() - b[i]).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn cholesky_solves_spd_and_refuses_indefinite() {
        let m = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let b = [1.0, -2.0, 0.5];
        let (mut a, mut x) = (m, b);
        let cond = cholesky_in_place(&mut a, 3, &mut x).expect("SPD");
        assert!(residual(&m, 3, &x, &b) < 1e-14);
        assert!((1.0..10.0).contains(&cond));
        let mut ind = [1.0, 2.0, 2.0, 1.0];
        assert!(cholesky_in_place(&mut ind, 2, &mut [1.0, 1.0]).is_none());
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
