//! What the implicit integrators ([`super::Radau5`], [`super::Bdf`]) share: their statistics, the
//! checks of their tolerances, the Newton tolerance, the first step and the Jacobian (the system's own,
//! or forward differences sized to each component's tolerance).

use super::OdeSystem;
use super::dopri::Tolerance;
use crate::Error;

/// How far a run got, for its statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImplicitStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Steps rejected by the error estimate or by Newton's failure to converge.
    pub rejected: usize,
    /// Evaluations of the right-hand side (finite-difference Jacobians included).
    pub evaluations: usize,
    /// Jacobians computed.
    pub jacobians: usize,
    /// LU factorizations of the Newton matrix.
    pub factorizations: usize,
}

/// Both tolerances of the right length, finite and non-negative, and not both zero for a component.
pub(crate) fn check_tolerances(rtol: &Tolerance, atol: &Tolerance, n: usize) -> Result<(), Error> {
    rtol.check(n, "rtol")?;
    atol.check(n, "atol")?;
    if (0..n).all(|i| atol.get(i) + rtol.get(i) > 0.0) {
        Ok(())
    } else {
        Err(Error::InvalidOption { what: "rtol and atol both 0 for a component".into() })
    }
}

/// The tolerance on Newton's increments, relative to the error tolerance (Hairer's choice).
pub(crate) fn newton_tolerance(rtol: &Tolerance, n: usize) -> f64 {
    let rtol_min = (0..n).map(|i| rtol.get(i)).fold(f64::INFINITY, f64::min).max(1e-300);
    (10.0 * f64::EPSILON / rtol_min).max(0.03f64.min(rtol_min.sqrt()))
}

/// A first step from the size of `f` against the tolerances (`f_norm` is its scaled norm).
pub(crate) fn first_step(f_norm: f64, span: f64) -> f64 {
    if f_norm > 1e-10 { (0.01 / f_norm).min(1e-2 * span) } else { 1e-6 * span.max(1.0) }
}

/// The Jacobian `df/dx` at `(t, x)` into `jac` (row-major): the system's own when it has one, else
/// forward differences, a column per component, each step sized to the component's own scale (its
/// absolute tolerance where it is near zero: Robertson's y2 lives at 1e-14). `f0` is `f(t, x)`.
pub(crate) fn jacobian<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    x: &[f64],
    f0: &[f64],
    atol: &Tolerance,
    jac: &mut [f64],
    stats: &mut ImplicitStats,
) -> Result<(), Error> {
    stats.jacobians += 1;
    if sys.jacobian(t, x, jac)? {
        return Ok(());
    }
    let n = x.len();
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; n];
    for j in 0..n {
        let floor = atol.get(j).max(f64::MIN_POSITIVE.sqrt());
        let d = f64::EPSILON.sqrt() * x[j].abs().max(floor);
        xp[j] = x[j] + d;
        stats.evaluations += 1;
        sys.rhs(t, &xp, &mut fp)?;
        for i in 0..n {
            jac[i * n + j] = (fp[i] - f0[i]) / d;
        }
        xp[j] = x[j];
    }
    Ok(())
}

/// `f(t, x)` into `out`, counted, with a non-finite component an error naming it.
pub(crate) fn evaluate<S: OdeSystem + ?Sized>(
    sys: &mut S,
    names: &[String],
    t: f64,
    x: &[f64],
    out: &mut [f64],
    stats: &mut ImplicitStats,
) -> Result<(), Error> {
    stats.evaluations += 1;
    sys.rhs(t, x, out)?;
    match out.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::NonFiniteDerivative { name: names[i].clone(), t, value: out[i] }),
        None => Ok(()),
    }
}
