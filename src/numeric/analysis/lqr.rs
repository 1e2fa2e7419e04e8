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
    /// `||AᵀP + PA - PGP + Q|| / (||AᵀP|| + ||PA|| + ||PGP|| + ||Q||)` (Frobenius norms): at
    /// round-off for well-conditioned problems, at most 1e-6 for any design returned.
    pub relative_residual: f64,
}

/// The largest relative Riccati residual a design is returned with. Well-conditioned problems reach
/// round-off (1e-16 to 1e-14); badly conditioned ones stop above it (a chain of 40 integrators, whose
/// closed loop is a companion matrix with coefficients to 1e11, at a few 1e-7), and a stabilizing gain
/// is still worth having there: [`Lqr::relative_residual`] says how well `P` solves the equation.
const RESIDUAL_LIMIT: f64 = 1e-6;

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
    let qmin =
        if n > 0 { q.clone().symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min) } else { 0.0 };
    if qmin < -1e-12 * (1.0 + frob(q)) {
        return Err(Error::InvalidWeight { what: format!("Q must be positive semidefinite (eigenvalue {qmin:e})") });
    }
    if m > 0 && r.clone().cholesky().is_none() {
        return Err(Error::InvalidWeight { what: "R must be positive definite".into() });
    }
    Ok(())
}

/// Solves `Aclᵀ X + X Acl = -C` for a stable `Acl` and symmetric `C` by the matrix sign function
/// (Newton's iteration `A ← (A/c + c A⁻¹)/2`, `C ← (C/c + c A⁻ᵀ C A⁻¹)/2` with determinant scaling, `A`
/// tending to `-I` and `C` to `2X`): `O(n³)` per step and a few tens of steps, where the Kronecker
/// form was an `n² x n²` solve (`n = 60`: 37 s). `None` when `Acl` is singular or the iteration does
/// not settle (an `Acl` that is not stable).
fn lyapunov(acl: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    // Bartels-Stewart on the real Schur form first (backward stable however far from normal the
    // closed loop is); the sign iteration where the Schur iteration does not return.
    let solve = |rhs: &DMatrix<f64>| lyapunov_schur(acl, rhs).or_else(|| lyapunov_sign(acl, rhs));
    let mut x = solve(c)?;
    // Iterative refinement: the closed loops of LQR are far from normal (a chain of integrators),
    // where the sign iteration alone stalls with a residual well above round-off.
    let mut res = frob(&(acl.transpose() * &x + &x * acl + c));
    for _ in 0..3 {
        let r = acl.transpose() * &x + &x * acl + c;
        let Some(dx) = solve(&r) else { break };
        let next = &x + dx;
        let next_res = frob(&(acl.transpose() * &next + &next * acl + c));
        if next_res.is_nan() || next_res >= res {
            break;
        }
        (x, res) = (next, next_res);
    }
    Some(x)
}

/// `Aᵀ X + X A = -C` by Bartels and Stewart: `A = U T Uᵀ` (real Schur form, `T` quasi-triangular),
/// `Tᵀ Y + Y T = -Uᵀ C U` solved block by block (1x1 and 2x2 diagonal blocks, each a Kronecker system
/// of at most 4 unknowns), `X = U Y Uᵀ`. `None` when the Schur iteration does not converge or a block
/// system is singular (eigenvalues `λ_i + λ_j = 0`).
fn lyapunov_schur(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let (u, t) = a.clone().try_schur(1e-15, 100 * n.max(10))?.unpack();
    let f = -(u.transpose() * c * &u);
    // Diagonal blocks of T: (start, size).
    let mut blocks = Vec::new();
    let mut k = 0;
    while k < n {
        let size = if k + 1 < n && t[(k + 1, k)].abs() > 0.0 { 2 } else { 1 };
        blocks.push((k, size));
        k += size;
    }
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(i0, p) in &blocks {
        for &(j0, q) in &blocks {
            // R = F_ij - sum_{k < i0} T_ki^T Y_kj - sum_{k < j0} Y_ik T_kj.
            let mut r = f.view((i0, j0), (p, q)).into_owned();
            if i0 > 0 {
                r -= t.view((0, i0), (i0, p)).transpose() * y.view((0, j0), (i0, q));
            }
            if j0 > 0 {
                r -= y.view((i0, 0), (p, j0)) * t.view((0, j0), (j0, q));
            }
            // T_ii^T Y + Y T_jj = R, column-major vec: (I_q ⊗ T_iiᵀ + T_jjᵀ ⊗ I_p) vec Y = vec R.
            let (tii, tjj) = (t.view((i0, i0), (p, p)), t.view((j0, j0), (q, q)));
            let mut k = DMatrix::<f64>::zeros(p * q, p * q);
            for col in 0..q {
                for row in 0..p {
                    let eq = row + col * p;
                    for m in 0..p {
                        k[(eq, m + col * p)] += tii[(m, row)];
                    }
                    for m in 0..q {
                        k[(eq, row + m * p)] += tjj[(m, col)];
                    }
                }
            }
            let rhs = DMatrix::from_column_slice(p * q, 1, r.as_slice());
            let sol = k.lu().solve(&rhs)?;
            for col in 0..q {
                for row in 0..p {
                    y[(i0 + row, j0 + col)] = sol[row + col * p];
                }
            }
        }
    }
    let x = &u * y * u.transpose();
    let x = (&x + x.transpose()) * 0.5;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

fn lyapunov_sign(acl: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = acl.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let (mut a, mut q) = (acl.clone(), c.clone());
    let mut last = f64::INFINITY;
    for _ in 0..100 {
        let lu = a.clone().lu();
        let det = lu.determinant();
        let inv = lu.try_inverse()?;
        let s = if det.is_finite() && det != 0.0 { det.abs().powf(-1.0 / n as f64) } else { 1.0 };
        let next = (&a * s + &inv / s) * 0.5;
        q = (&q * s + inv.transpose() * &q * &inv / s) * 0.5;
        a = next;
        if !a.iter().chain(q.iter()).all(|v| v.is_finite()) {
            return None;
        }
        // Converged to round-off, or stopped improving once close.
        let off = frob(&(&a + &id)) / (n as f64).sqrt();
        if off <= 1e-14 || (off < 1e-3 && off >= last) {
            let x = q * 0.5;
            return Some((&x + x.transpose()) * 0.5);
        }
        last = off;
    }
    None
}

/// `||AᵀP + PA - PGP + Q|| / (||AᵀP|| + ||PA|| + ||PGP|| + ||Q||)` (Frobenius norms).
fn riccati_residual(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    let atp = a.transpose() * p;
    let pa = p * a;
    let pgp = p * g * p;
    let res = &atp + &pa - &pgp + q;
    frob(&res) / (frob(&atp) + frob(&pa) + frob(&pgp) + frob(q)).max(1e-300)
}

/// The Riccati solution by the balanced Hamiltonian's sign function polished by Newton-Kleinman, with
/// its relative residual.
fn riccati(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    rinv: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, f64), Error> {
    let n = a.nrows();
    let g = b * rinv * b.transpose();
    // Balance the Hamiltonian: with `P = s P'`, P' solves the equation with `Q/s` and `s G`; the `s`
    // that makes their norms equal keeps the sign iteration well conditioned when the weights differ
    // by orders of magnitude (R = 1e10 on the cart-pole).
    let (nq, ng) = (frob(q), frob(&g));
    let s = if nq > 0.0 && ng > 0.0 { (nq / ng).sqrt() } else { 1.0 };
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g * s));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q / s));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    // Matrix sign function by the scaled Newton iteration. It converges quadratically to round-off;
    // on ill-conditioned problems (a chain of integrators, a heavy input weight) that floor lies above
    // any fixed threshold, so the iteration also stops where the change stops falling, and
    // Newton-Kleinman below takes the result the rest of the way.
    let mut z = h.clone();
    let mut converged = false;
    let mut last_change = f64::INFINITY;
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
        if change < 1e-13 || (change < 1e-6 && change >= last_change) {
            converged = true;
            break;
        }
        last_change = change;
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
    p = (&p + p.transpose()) * (0.5 * s);
    // Newton-Kleinman: each step solves a Lyapunov equation for the closed loop of the last gain and
    // converges quadratically from a stabilizing start; the best iterate by residual is kept.
    // Newton-Kleinman makes P decrease monotonically from a stabilizing start, not the residual: it
    // may rise for steps before the quadratic phase, so the iteration runs on past rises (six at most
    // in a row) and the best iterate is kept.
    let mut best = riccati_residual(a, &g, q, &p);
    let (mut current, mut rises) = (p.clone(), 0);
    for _ in 0..60 {
        if best < 1e-15 {
            break;
        }
        let k = rinv * b.transpose() * &current;
        let acl = a - b * &k;
        let c = q + k.transpose() * r * &k;
        let Some(next) = lyapunov(&acl, &c).filter(|x| x.iter().all(|v| v.is_finite())) else { break };
        let res = riccati_residual(a, &g, q, &next);
        let change = frob(&(&next - &current)) / frob(&next).max(1e-300);
        current = next;
        if res < best {
            (p, best, rises) = (current.clone(), res, 0);
        } else {
            rises += 1;
            if rises > 6 {
                break;
            }
        }
        if change < 1e-15 {
            break;
        }
    }
    Ok((p, best))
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
    if n == 0 {
        // No state: nothing to weigh or to feed back.
        return Ok(Lqr {
            k: DMatrix::zeros(b.ncols(), 0),
            p: DMatrix::zeros(0, 0),
            closed_loop: Vec::new(),
            relative_residual: 0.0,
        });
    }
    let rinv = r.clone().try_inverse().ok_or_else(|| Error::InvalidWeight { what: "R must be invertible".into() })?;
    let g = b * &rinv * b.transpose();
    let (mut p, mut best) = riccati(a, b, q, r, &rinv)?;
    // A badly scaled state (a chain of integrators: P's diagonal spans many decades) leaves the sign
    // iteration short of round-off. Solving again in the state `x = T x'` with `T = diag(P_ii^-1/2)`
    // from the last solution (so `P' = T P T` has a unit diagonal) and mapping back recovers it.
    for _ in 0..4 {
        if best <= 1e-12 || !p.diagonal().iter().all(|d| d.is_finite() && *d > 0.0) {
            break;
        }
        let t: Vec<f64> = p.diagonal().iter().map(|d| d.powf(-0.5)).collect();
        let scaled = |m: &DMatrix<f64>, left: bool, right: bool| {
            DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
                m[(i, j)] * if left { 1.0 / t[i] } else { 1.0 } * if right { t[j] } else { 1.0 }
            })
        };
        // A' = T⁻¹ A T, B' = T⁻¹ B, Q' = T Q T.
        let a2 = scaled(a, true, true);
        let b2 = DMatrix::from_fn(n, b.ncols(), |i, j| b[(i, j)] / t[i]);
        let q2 = DMatrix::from_fn(n, n, |i, j| q[(i, j)] * t[i] * t[j]);
        let Ok((p2, _)) = riccati(&a2, &b2, &q2, r, &rinv) else { break };
        let back = DMatrix::from_fn(n, n, |i, j| p2[(i, j)] / (t[i] * t[j]));
        let res = riccati_residual(a, &g, q, &back);
        if res.is_nan() || res >= best {
            break;
        }
        (p, best) = (back, res);
    }
    let k = &rinv * b.transpose() * &p;
    let relative_residual = best;
    let closed_loop = eigenvalues(&(a - b * &k))?;
    // Stability certified twice: every eigenvalue in the left half-plane, and the closed loop's
    // Lyapunov equation with `C = I` solved by a positive definite `X` (eigenvalues of a closed loop
    // far from normal are themselves uncertain).
    let acl = a - b * &k;
    let certified = lyapunov(&acl, &DMatrix::identity(n, n)).is_some_and(|x| x.cholesky().is_some());
    if relative_residual > RESIDUAL_LIMIT || closed_loop.iter().any(|z| z.re >= 0.0) || !certified {
        return Err(Error::NotStabilizable {
            reason: format!("residual {relative_residual:.1e}, closed-loop eigenvalues {closed_loop:?}"),
        });
    }
    Ok(Lqr { k, p, closed_loop, relative_residual })
}
