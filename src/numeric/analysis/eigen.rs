//! Eigenvalues of a real square matrix: balancing, reduction to upper Hessenberg form by stabilized
//! elementary similarity transformations, then the Francis double-shift QR iteration with exceptional
//! shifts and an iteration limit (so a hard matrix is an error, never a hang: nalgebra's Schur
//! iteration does not return on some matrices with many exact zeros, such as linearizations with
//! ignorable coordinates).

use crate::Error;
use nalgebra::{Complex, DMatrix};

/// Iterations allowed per eigenvalue before giving up.
const MAX_ITERATIONS: usize = 60;

/// The eigenvalues of `a`, sorted by real part then imaginary part.
///
/// ```
/// use nalgebra::DMatrix;
/// // x'' = -4 x: eigenvalues ±2i.
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, 0.0]);
/// let ev = symdyn::numeric::eigenvalues(&a)?;
/// assert!((ev[0].im + 2.0).abs() < 1e-12 && (ev[1].im - 2.0).abs() < 1e-12);
/// # Ok::<(), symdyn::Error>(())
/// ```
///
/// # Errors
/// [`Error::NotSquare`] for a matrix that is not square, [`Error::NonFiniteValue`] for a NaN or
/// infinite entry, [`Error::NonFinite`] for an eigenvalue beyond the largest double (`[[M, M], [M, 0]]`
/// with `M = f64::MAX`), [`Error::NoConvergence`] if the QR iteration does not converge.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, Error> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::NotSquare { equations: n, unknowns: a.ncols() });
    }
    if let Some(i) = a.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFiniteValue { what: "matrix", index: i, value: a[i] });
    }
    // Scale by a power of two (exact) so the largest entry is near one, and scale the eigenvalues
    // back: the iteration squares entries, so 1e155 overflowed to [NaN, inf] and 1e-200 underflowed
    // to [0, 0] (LAPACK's dgeev scales the same way).
    let amax = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if amax == 0.0 {
        return Ok(vec![Complex::new(0.0, 0.0); n]);
    }
    let k = -(amax.log2().round() as i32);
    let scaled = |flush: bool| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let v = scale2(a[(i, j)], k);
                        if flush && v.abs() < f64::EPSILON * f64::MIN_POSITIVE.sqrt() { 0.0 } else { v }
                    })
                    .collect()
            })
            .collect()
    };
    let solve = |mut h: Vec<Vec<f64>>| {
        balance(&mut h);
        hessenberg(&mut h);
        hqr(&mut h)
    };
    // Entries some 300 decades below the largest become subnormal when scaled, where the QR
    // iteration's convergence tests fail; flushing them to zero changes the matrix by far less than
    // its norm times the rounding unit, so the eigenvalues stay backward stable.
    let mut ev = match solve(scaled(false)) {
        Ok(ev) => ev,
        Err(e) => solve(scaled(true)).map_err(|_| e)?,
    };
    for z in &mut ev {
        *z = Complex::new(scale2(z.re, -k), scale2(z.im, -k));
        if !(z.re.is_finite() && z.im.is_finite()) {
            return Err(Error::NonFinite {
                value: z.re + z.im,
                expr: "an eigenvalue (beyond the largest double)".into(),
            });
        }
    }
    ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(ev)
}

/// `x * 2^k`, exact unless it leaves the normal range; in steps that never overflow the factor.
fn scale2(mut x: f64, mut k: i32) -> f64 {
    while k != 0 {
        let step = k.clamp(-1000, 1000);
        x *= 2f64.powi(step);
        k -= step;
    }
    x
}

/// Scales rows and columns by powers of two so that each row and its column have similar norms
/// (a similarity transformation: eigenvalues unchanged, rounding errors smaller).
fn balance(a: &mut [Vec<f64>]) {
    let n = a.len();
    let radix = 2.0f64;
    let sqrdx = radix * radix;
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[j][i].abs();
                    r += a[i][j].abs();
                }
            }
            if c != 0.0 && r != 0.0 {
                let mut g = r / radix;
                let mut f = 1.0;
                let s = c + r;
                while c < g {
                    f *= radix;
                    c *= sqrdx;
                }
                g = r * radix;
                while c > g {
                    f /= radix;
                    c /= sqrdx;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 0..n {
                        a[i][j] *= g;
                    }
                    for row in a.iter_mut() {
                        row[i] *= f;
                    }
                }
            }
        }
    }
}

/// Reduces to upper Hessenberg form by Gaussian elimination with pivoting, as similarity transforms.
fn hessenberg(a: &mut [Vec<f64>]) {
    let n = a.len();
    for m in 1..n.saturating_sub(1) {
        let mut x = 0.0f64;
        let mut i = m;
        for j in m..n {
            if a[j][m - 1].abs() > x.abs() {
                x = a[j][m - 1];
                i = j;
            }
        }
        if i != m {
            a.swap(i, m);
            for row in a.iter_mut() {
                row.swap(i, m);
            }
        }
        if x != 0.0 {
            for i in m + 1..n {
                let mut y = a[i][m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i][m - 1] = y;
                    for j in m..n {
                        a[i][j] -= y * a[m][j];
                    }
                    for row in a.iter_mut() {
                        row[m] += y * row[i];
                    }
                }
            }
        }
    }
    for i in 2..n {
        for j in 0..i - 1 {
            a[i][j] = 0.0;
        }
    }
}

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 { a.abs() } else { -a.abs() }
}

/// The eigenvalues of an upper Hessenberg matrix by the Francis double-shift QR iteration.
fn hqr(a: &mut [Vec<f64>]) -> Result<Vec<Complex<f64>>, Error> {
    let n = a.len();
    let mut out = Vec::with_capacity(n);
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += a[i][j].abs();
        }
    }
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let nu = nn as usize;
            // A negligible subdiagonal element splits the problem.
            let mut l = nu;
            while l >= 1 {
                let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[l][l - 1].abs() + s == s {
                    a[l][l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[nu][nu];
            if l == nu {
                out.push(Complex::new(x + t, 0.0));
                nn -= 1;
                break;
            }
            let mut y = a[nu - 1][nu - 1];
            let mut w = a[nu][nu - 1] * a[nu - 1][nu];
            if l == nu - 1 {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    out.push(Complex::new(x + z, 0.0));
                    out.push(Complex::new(if z != 0.0 { x - w / z } else { x + z }, 0.0));
                } else {
                    out.push(Complex::new(x + p, z));
                    out.push(Complex::new(x + p, -z));
                }
                nn -= 2;
                break;
            }
            if its == MAX_ITERATIONS {
                return Err(Error::NoConvergence { what: "eigenvalue QR iteration", iterations: its });
            }
            if its == 10 || its == 20 || its == 40 {
                // Exceptional shift.
                t += x;
                for (i, row) in a.iter_mut().enumerate().take(nu + 1) {
                    row[i] -= x;
                }
                let s = a[nu][nu - 1].abs() + a[nu - 1][nu - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Two consecutive small subdiagonal elements.
            let mut m = nu - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[m][m];
                let r0 = x - z;
                let s0 = y - z;
                p = (r0 * s0 - w) / a[m + 1][m] + a[m][m + 1];
                q = a[m + 1][m + 1] - z - r0 - s0;
                r = a[m + 2][m + 1];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[m][m - 1].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[m - 1][m - 1].abs() + z.abs() + a[m + 1][m + 1].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nu {
                a[i][i - 2] = 0.0;
                if i != m + 2 {
                    a[i][i - 3] = 0.0;
                }
            }
            // The double QR step on rows l..=nu and columns m..=nu.
            let mut k = m;
            while k < nu {
                let mut xk = 0.0;
                if k != m {
                    p = a[k][k - 1];
                    q = a[k + 1][k - 1];
                    r = if k != nu - 1 { a[k + 2][k - 1] } else { 0.0 };
                    xk = p.abs() + q.abs() + r.abs();
                    if xk != 0.0 {
                        p /= xk;
                        q /= xk;
                        r /= xk;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[k][k - 1] = -a[k][k - 1];
                        }
                    } else {
                        a[k][k - 1] = -s * xk;
                    }
                    p += s;
                    let (xx, yy, zz) = (p / s, q / s, r / s);
                    q /= p;
                    r /= p;
                    for j in k..=nu {
                        let mut pp = a[k][j] + q * a[k + 1][j];
                        if k != nu - 1 {
                            pp += r * a[k + 2][j];
                            a[k + 2][j] -= pp * zz;
                        }
                        a[k + 1][j] -= pp * yy;
                        a[k][j] -= pp * xx;
                    }
                    let mmin = if nu < k + 3 { nu } else { k + 3 };
                    for row in a.iter_mut().take(mmin + 1).skip(l) {
                        let mut pp = xx * row[k] + yy * row[k + 1];
                        if k != nu - 1 {
                            pp += zz * row[k + 2];
                            row[k + 2] -= pp * r;
                        }
                        row[k + 1] -= pp * q;
                        row[k] -= pp;
                    }
                }
                k += 1;
            }
            if l >= nu - 1 {
                continue;
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(ev: &[Complex<f64>], want: &[(f64, f64)], tol: f64) {
        assert_eq!(ev.len(), want.len());
        for (re, im) in want {
            assert!(ev.iter().any(|e| (e.re - re).abs() < tol && (e.im - im).abs() < tol), "{re}+{im}i not in {ev:?}");
        }
    }

    #[test]
    fn companion_matrix_of_a_known_polynomial() {
        // (s + 1)(s - 2)(s^2 + 2 s + 5) = s^4 + s^3 + s^2 - 9 s - 10: roots -1, 2, -1 ± 2i.
        let a = DMatrix::from_row_slice(4, 4, &[0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 10., 9., -1., -1.]);
        close(&eigenvalues(&a).unwrap(), &[(-1.0, -2.0), (-1.0, 0.0), (-1.0, 2.0), (2.0, 0.0)], 1e-12);
    }

    #[test]
    fn matrices_with_many_exact_zeros_converge() {
        // A nilpotent shift plus one oscillator block, and the zero matrix.
        let mut a = DMatrix::zeros(8, 8);
        for i in 0..4 {
            a[(i, i + 1)] = 1.0;
        }
        a[(6, 7)] = 1.0;
        a[(7, 6)] = -9.0;
        let ev = eigenvalues(&a).unwrap();
        assert!(ev.iter().filter(|e| e.norm() < 1e-3).count() == 6);
        assert!(ev.iter().any(|e| (e.im - 3.0).abs() < 1e-12));
        assert!(eigenvalues(&DMatrix::zeros(5, 5)).unwrap().iter().all(|e| e.norm() == 0.0));
        assert!(eigenvalues(&DMatrix::zeros(0, 0)).unwrap().is_empty());
    }

    #[test]
    fn random_matrices_match_trace_and_determinant() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for n in 1..9 {
            let a = DMatrix::from_fn(n, n, |_, _| next());
            let ev = eigenvalues(&a).unwrap();
            let tr: Complex<f64> = ev.iter().sum();
            let det: Complex<f64> = ev.iter().product();
            assert!((tr.re - a.trace()).abs() < 1e-12 && tr.im.abs() < 1e-12);
            assert!((det.re - a.determinant()).abs() < 1e-12 && det.im.abs() < 1e-12);
        }
    }

    #[test]
    fn huge_and_tiny_matrices_are_scaled() {
        // [[0, s], [s, 0]]: ±s; [[s, s], [s, s]]: 0 and 2s; [[0, e], [-e, 0]]: ±e i.
        for s in [1e155, 1e200, 1e300, 1e-200, 1e-300] {
            let ev = eigenvalues(&DMatrix::from_row_slice(2, 2, &[0.0, s, s, 0.0])).unwrap();
            assert!(((ev[0].re + s) / s).abs() < 1e-15 && ((ev[1].re - s) / s).abs() < 1e-15, "{s}: {ev:?}");
            let ev = eigenvalues(&DMatrix::from_row_slice(2, 2, &[s, s, s, s])).unwrap();
            assert!(ev[0].norm() <= 1e-15 * s && ((ev[1].re - 2.0 * s) / s).abs() < 1e-15, "{s}: {ev:?}");
            let ev = eigenvalues(&DMatrix::from_row_slice(2, 2, &[0.0, s, -s, 0.0])).unwrap();
            assert!(ev[0].re.abs() <= 1e-15 * s && ((ev[0].im + s) / s).abs() < 1e-15, "{s}: {ev:?}");
            assert!(((ev[1].im - s) / s).abs() < 1e-15, "{s}: {ev:?}");
        }
    }

    /// The exact eigenvalues of a 2x2 matrix, computed in scaled form (a reference independent of the
    /// QR iteration).
    fn two_by_two(a: f64, b: f64, c: f64, d: f64) -> [Complex<f64>; 2] {
        let s = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
        let (a, b, c, d) = (a / s, b / s, c / s, d / s);
        let (m, h) = ((a + d) / 2.0, (a - d) / 2.0);
        let disc = h * h + b * c;
        if disc >= 0.0 {
            let r = disc.sqrt();
            [Complex::new((m - r) * s, 0.0), Complex::new((m + r) * s, 0.0)]
        } else {
            let r = (-disc).sqrt();
            [Complex::new(m * s, -r * s), Complex::new(m * s, r * s)]
        }
    }

    #[test]
    fn fuzzed_wide_range_matrices_have_finite_eigenvalues_matching_references() {
        let mut seed = 11u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..4000 {
            // One scale for the whole matrix, from 1e-300 to 1e300, and entries within it.
            let e = (next() * 1990.0 - 995.0) as i32;
            let scale = scale2(1.0, e);
            let mut entry = || scale2((next() - 0.5) * 2.0 * scale, 0);
            let (a, b, c, d) = (entry(), entry(), entry(), entry());
            let ev = eigenvalues(&DMatrix::from_row_slice(2, 2, &[a, b, c, d])).unwrap();
            let want = two_by_two(a, b, c, d);
            let size = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
            for (z, w) in ev.iter().zip(&want) {
                assert!(z.re.is_finite() && z.im.is_finite(), "{a} {b} {c} {d}: {ev:?}");
                // Eigenvalues of a 2x2 are well conditioned away from a double root: loose where close.
                assert!((z - w).norm() <= 1e-6 * size, "{a} {b} {c} {d}: {ev:?} against {want:?}");
            }
            // Upper triangular 4x4 at the same scale: the diagonal.
            let mut t = DMatrix::zeros(4, 4);
            for i in 0..4 {
                for j in i..4 {
                    t[(i, j)] = entry();
                }
            }
            let mut diag: Vec<f64> = (0..4).map(|i| t[(i, i)]).collect();
            diag.sort_by(f64::total_cmp);
            let ev = eigenvalues(&t).unwrap();
            let tmax = t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (z, w) in ev.iter().zip(&diag) {
                assert!(
                    z.re.is_finite() && (z.re - w).abs() <= 1e-6 * tmax && z.im.abs() <= 1e-6 * tmax,
                    "{t}: {ev:?}"
                );
            }
        }
    }

    #[test]
    fn refuses_bad_input() {
        assert!(matches!(eigenvalues(&DMatrix::zeros(2, 3)), Err(Error::NotSquare { .. })));
        let mut a = DMatrix::zeros(2, 2);
        a[(0, 1)] = f64::NAN;
        assert!(matches!(eigenvalues(&a), Err(Error::NonFiniteValue { .. })));
    }
}
