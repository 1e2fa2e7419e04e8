//! The continuous algebraic Riccati equation `AᵀP + PA - P B R⁻¹ Bᵀ P + Q = 0` and the LQR gain
//! `K = R⁻¹ Bᵀ P` (the control `r = -K x` minimizes `∫ xᵀQx + rᵀRr dt`).
//!
//! The stabilizing solution comes from the Hamiltonian `H = [A, -G; -Q, -Aᵀ]` (`G = B R⁻¹ Bᵀ`): the
//! matrix sign function of `H` (Newton's iteration with determinant scaling) gives its stable invariant
//! subspace, from which `P` is read by least squares; two Newton-Kleinman steps (Lyapunov solves) then
//! polish it, and the relative residual and the closed-loop eigenvalues are checked.

use super::eigen::eigenvalues;
use crate::Error;
use nalgebra::{Complex, DMatrix};

/// An LQR design.
#[derive(Clone, Debug)]
pub struct Lqr {
    /// The gain, `n_inputs x n_states`: `r = -K x`.
    pub k: DMatrix<f64>,
    /// The Riccati solution.
    pub p: DMatrix<f64>,
    /// The eigenvalues of `A - B K`.
    pub closed_loop: Vec<Complex<f64>>,
    /// `||AᵀP + PA - PGP + Q|| / (||AᵀP|| + ||PA|| + ||PGP|| + ||Q||)` (Frobenius norms).
    pub relative_residual: f64,
}

fn frob(m: &DMatrix<f64>) -> f64 {
    m.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn check_weights(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<(), Error> {
    let (n, m) = (a.nrows(), b.ncols());
    if a.ncols() != n {
        return Err(Error::LengthMismatch { what: "A columns", expected: n, got: a.ncols() });
    }
    if b.nrows() != n {
        return Err(Error::LengthMismatch { what: "B rows", expected: n, got: b.nrows() });
    }
    if q.nrows() != n || q.ncols() != n {
        return Err(Error::LengthMismatch { what: "Q size", expected: n, got: q.nrows().max(q.ncols()) });
    }
    if r.nrows() != m || r.ncols() != m {
        return Err(Error::LengthMismatch { what: "R size", expected: m, got: r.nrows().max(r.ncols()) });
    }
    let finite = |x: &DMatrix<f64>| x.iter().all(|v| v.is_finite());
    if !(finite(a) && finite(b) && finite(q) && finite(r)) {
        return Err(Error::InvalidWeight { what: "matrices must be finite".into() });
    }
    let sym = |x: &DMatrix<f64>| frob(&(x - x.transpose())) <= 1e-12 * (1.0 + frob(x));
    if !sym(q) {
        return Err(Error::InvalidWeight { what: "Q must be symmetric".into() });
    }
    if !sym(r) {
        return Err(Error::InvalidWeight { what: "R must be symmetric".into() });
    }
    let qmin = q.clone().symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min);
    if n > 0 && qmin < -1e-12 * (1.0 + frob(q)) {
        return Err(Error::InvalidWeight { what: format!("Q must be positive semidefinite (eigenvalue {qmin:e})") });
    }
    if m > 0 && r.clone().cholesky().is_none() {
        return Err(Error::InvalidWeight { what: "R must be positive definite".into() });
    }
    Ok(())
}

/// Solves `Aclᵀ X + X Acl = -C` for symmetric `C` by the Kronecker form (sizes up to a few tens).
fn lyapunov(acl: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = acl.nrows();
    let mut big = DMatrix::zeros(n * n, n * n);
    // vec(Aᵀ X) = (I ⊗ Aᵀ) vec X, vec(X A) = (Aᵀ ⊗ I) vec X, column-major vec.
    for i in 0..n {
        for j in 0..n {
            let row = i + j * n;
            for k in 0..n {
                big[(row, k + j * n)] += acl[(k, i)];
                big[(row, i + k * n)] += acl[(k, j)];
            }
        }
    }
    let rhs = DMatrix::from_iterator(n * n, 1, c.iter().map(|v| -v));
    let x = big.lu().solve(&rhs)?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    Some((&x + x.transpose()) * 0.5)
}

/// The stabilizing solution `P` of the continuous algebraic Riccati equation.
///
/// ```
/// use nalgebra::DMatrix;
/// // The double integrator with Q = I, R = 1: P = [[sqrt 3, 1], [1, sqrt 3]] (closed form).
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
/// let p = symdyn::numeric::care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1))?;
/// let s3 = 3f64.sqrt();
/// assert!((p[(0, 0)] - s3).abs() < 1e-12 && (p[(0, 1)] - 1.0).abs() < 1e-12 && (p[(1, 1)] - s3).abs() < 1e-12);
/// # Ok::<(), symdyn::Error>(())
/// ```
///
/// # Errors
/// [`Error::LengthMismatch`] for sizes that do not fit; [`Error::InvalidWeight`] for `Q` not symmetric
/// positive semidefinite or `R` not symmetric positive definite; [`Error::NotStabilizable`] when no
/// stabilizing solution exists (or the computed one fails its residual or stability check).
pub fn care(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    Ok(lqr(a, b, q, r)?.p)
}

/// The LQR design: `P`, `K = R⁻¹ Bᵀ P`, the closed-loop eigenvalues and the residual.
///
/// # Errors
/// As for [`care`].
pub fn lqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Lqr, Error> {
    check_weights(a, b, q, r)?;
    let n = a.nrows();
    let rinv = r.clone().try_inverse().ok_or_else(|| Error::InvalidWeight { what: "R must be invertible".into() })?;
    let g = b * &rinv * b.transpose();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    // Matrix sign function by the scaled Newton iteration.
    let mut z = h.clone();
    let mut converged = false;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let zinv = lu.try_inverse().ok_or_else(|| Error::NotStabilizable {
            reason: "the Hamiltonian has eigenvalues on the imaginary axis".into(),
        })?;
        let c = if det.is_finite() && det != 0.0 { det.abs().powf(-1.0 / (2 * n) as f64) } else { 1.0 };
        let next = (&z * c + zinv / c) * 0.5;
        let change = frob(&(&next - &z)) / frob(&z).max(1e-300);
        z = next;
        if !z.iter().all(|v| v.is_finite()) {
            break;
        }
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::NotStabilizable { reason: "the sign iteration of the Hamiltonian did not converge".into() });
    }
    // [W12; W22 + I] P = -[W11 + I; W21].
    let id = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(z.view((n, n), (n, n)) + &id));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(z.view((0, 0), (n, n)) + &id)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-z.view((n, 0), (n, n))));
    let mut p = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| Error::NotStabilizable { reason: format!("no solution from the stable subspace ({e})") })?;
    p = (&p + p.transpose()) * 0.5;
    // Newton-Kleinman polish.
    for _ in 0..2 {
        let k = &rinv * b.transpose() * &p;
        let acl = a - b * &k;
        let c = q + k.transpose() * r * &k;
        match lyapunov(&acl, &c) {
            Some(next) if next.iter().all(|v| v.is_finite()) => p = next,
            _ => break,
        }
    }
    let k = &rinv * b.transpose() * &p;
    let atp = a.transpose() * &p;
    let pa = &p * a;
    let pgp = &p * &g * &p;
    let res = &atp + &pa - &pgp + q;
    let relative_residual = frob(&res) / (frob(&atp) + frob(&pa) + frob(&pgp) + frob(q)).max(1e-300);
    let closed_loop = eigenvalues(&(a - b * &k))?;
    if relative_residual > 1e-8 || closed_loop.iter().any(|z| z.re >= 0.0) {
        return Err(Error::NotStabilizable {
            reason: format!("residual {relative_residual:.1e}, closed-loop eigenvalues {closed_loop:?}"),
        });
    }
    Ok(Lqr { k, p, closed_loop, relative_residual })
}
