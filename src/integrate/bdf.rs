//! Variable-order (1 to 5), variable-step backward differentiation formulas for stiff systems:
//! backward differences kept at the current point for the current step (rescaled exactly when the
//! step changes), simplified Newton on one LU of `I - (h / alpha_k) J` kept until the step or the order
//! changes, the Jacobian from the system ([`OdeSystem::jacobian`]) refreshed only when Newton fails,
//! the local error from the size of the corrector's correction, and the order chosen from the
//! neighbouring orders' estimates after `k + 1` steps at one step size (the quasi-constant step
//! formulation of Shampine and Reichelt's `ode15s`, with their numerical differentiation formulas).

use super::dopri::Tolerance;
use super::implicit::{ImplicitStats, check_tolerances, evaluate, first_step, jacobian, newton_tolerance};
use super::observe::{Event, Output, Served, Stop, check_events, fail, refuse, serve_step};
use super::trajectory::Trajectory;
use super::{OdeSystem, SimulationFailure, check_initial};
use crate::Error;
use nalgebra::{DMatrix, DVector};

const MAX_ORDER: usize = 5;
/// The most a step may shrink or grow at once.
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;

/// `gamma_k = sum_{i <= k} 1 / i`: the BDF of order `k` is `sum_{j <= k} (gamma_j / gamma_k) nabla^j x = (h / gamma_k) f`.
fn gamma(k: usize) -> f64 {
    (1..=k).map(|i| 1.0 / i as f64).sum()
}

/// The numerical differentiation formulas' coefficients (Shampine and Reichelt): each order's
/// formula is the BDF's with `kappa gamma_k (x_{n+1} - x_pred)` added, which cuts the error constant
/// (by 26 % at order 2) at a small cost in stability angle; order 5 is the plain BDF.
const KAPPA: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// The error constant of order `k`: the local error is this times the corrector's correction.
fn error_constant(k: usize) -> f64 {
    KAPPA[k] * gamma(k) + 1.0 / (k + 1) as f64
}

/// The matrix taking the differences of order `k` at step h to those at step `factor h`.
fn rescaling(k: usize, factor: f64) -> DMatrix<f64> {
    let r = |f: f64| {
        let mut m = DMatrix::<f64>::zeros(k + 1, k + 1);
        for j in 0..=k {
            m[(0, j)] = 1.0;
        }
        for i in 1..=k {
            for j in 0..=k {
                m[(i, j)] = m[(i - 1, j)] * (i as f64 - 1.0 - f * j as f64) / i as f64;
            }
        }
        m
    };
    (r(factor) * r(1.0)).transpose()
}

/// The adaptive variable-order BDF integrator (orders 1 to 5) and its settings.
///
/// BDF takes one Newton solve of the state's size per step where [`super::Radau5`] takes a real and a
/// complex one; its steps are cheaper and smaller. It suits large stiff systems at modest tolerances;
/// Radau suits tight tolerances and oscillatory stiff systems (BDF of orders above 2 is not stable near
/// the imaginary axis).
///
/// ```
/// use symdyn::integrate::{Bdf, FnSystem, Output};
/// // y' = -1000 (y - cos t): stiff, y follows cos t closely.
/// let mut sys = FnSystem::new(1, |t, y: &[f64], dy: &mut [f64]| { dy[0] = -1000.0 * (y[0] - t.cos()); Ok(()) });
/// let traj = Bdf::new(1e-8, 1e-10).integrate(&mut sys, 0.0, &[1.0], 10.0, &Output::at(&[10.0]), &mut [])?;
/// let y = traj.state(0).unwrap()[0];
/// assert!((y - (10f64.cos() + 10f64.sin() / 1000.0)).abs() < 1e-5);
/// // Well under the 3,000 steps an explicit method, held to |h lambda| < 3.3, needs.
/// assert!(traj.step_stats().0 < 1500, "{:?}", traj.step_stats());
/// # Ok::<(), Box<symdyn::integrate::SimulationFailure>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Bdf {
    /// Relative tolerance.
    pub rtol: Tolerance,
    /// Absolute tolerance.
    pub atol: Tolerance,
    /// The first step (chosen automatically when `None`).
    pub h0: Option<f64>,
    /// The largest step.
    pub h_max: f64,
    /// The most steps (accepted and rejected) a run may take.
    pub max_steps: usize,
    /// The most Newton iterations per step.
    pub max_newton: usize,
    /// The highest order (1 to 5).
    pub max_order: usize,
}

impl Default for Bdf {
    fn default() -> Bdf {
        Bdf::new(1e-6, 1e-9)
    }
}

impl Bdf {
    /// Relative and absolute tolerances for every component; up to order 5, four Newton iterations.
    pub fn new(rtol: f64, atol: f64) -> Bdf {
        Bdf {
            rtol: Tolerance::All(rtol),
            atol: Tolerance::All(atol),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            max_newton: 4,
            max_order: MAX_ORDER,
        }
    }
    /// Per-component tolerances.
    pub fn with_tolerances(mut self, rtol: Tolerance, atol: Tolerance) -> Bdf {
        self.rtol = rtol;
        self.atol = atol;
        self
    }
    /// A step limit.
    pub fn with_max_steps(mut self, n: usize) -> Bdf {
        self.max_steps = n;
        self
    }
    /// A largest step.
    pub fn with_max_step(mut self, h: f64) -> Bdf {
        self.h_max = h;
        self
    }
    /// A highest order (1 to 5; 2 keeps the method A-stable).
    pub fn with_max_order(mut self, k: usize) -> Bdf {
        self.max_order = k;
        self
    }

    fn scale(&self, i: usize, x: f64) -> f64 {
        self.atol.get(i) + self.rtol.get(i) * x.abs()
    }

    /// The scaled root-mean-square norm of `v`, scaled at `x`.
    fn norm(&self, v: &[f64], x: &[f64]) -> f64 {
        let n = v.len().max(1);
        (v.iter().enumerate().map(|(i, e)| (e / self.scale(i, x[i])).powi(2)).sum::<f64>() / n as f64).sqrt()
    }

    /// [`Bdf::integrate`], with the run's [`ImplicitStats`].
    ///
    /// # Errors
    /// As for [`Bdf::integrate`].
    pub fn integrate_with_stats<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        t1: f64,
        output: &Output,
        events: &mut [Event<'_>],
    ) -> Result<(Trajectory, ImplicitStats), Box<SimulationFailure>> {
        let mut stats = ImplicitStats::default();
        let run = self.run(sys, t0, x0, t1, output, events, &mut stats);
        super::finish_run(sys, run).map(|t| (t, stats))
    }

    /// Integrates from `(t0, x0)` to `t1 > t0`, recording as `output` asks and watching `events`
    /// (located on the interpolating polynomial); constraint projection as with the other methods.
    ///
    /// # Errors
    /// A [`SimulationFailure`]: bad settings or initial state, [`Error::StepSizeUnderflow`],
    /// [`Error::TooManySteps`], or the system's own errors, with the time, the last good state and the
    /// trajectory up to it.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        t1: f64,
        output: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        self.integrate_with_stats(sys, t0, x0, t1, output, events).map(|(t, _)| t)
    }

    #[allow(clippy::too_many_arguments)]
    fn run<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        t1: f64,
        output: &Output,
        events: &mut [Event<'_>],
        stats: &mut ImplicitStats,
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let n = sys.dim();
        let mut traj = super::start_trajectory(sys);
        let pre = check_initial(n, t0, x0)
            .and_then(|_| check_tolerances(&self.rtol, &self.atol, n))
            .and_then(|_| {
                if t1.is_finite() && t1 > t0 {
                    Ok(())
                } else {
                    Err(Error::InvalidOption { what: format!("final time {t1} (must be after t0 = {t0})") })
                }
            })
            .and_then(|_| {
                if (1..=MAX_ORDER).contains(&self.max_order) && self.max_newton >= 1 && self.h_max > 0.0 {
                    Ok(())
                } else {
                    Err(Error::InvalidOption { what: format!("BDF settings {self:?}") })
                }
            })
            .and_then(|_| output.check(t0, t1))
            .and_then(|_| check_events(events));
        if let Err(e) = pre {
            return Err(refuse(e, t0, x0, n, traj));
        }
        let names = traj.state_names().to_vec();
        let eval = |sys: &mut S, t: f64, x: &[f64], out: &mut [f64], stats: &mut ImplicitStats| {
            evaluate(sys, &names, t, x, out, stats)
        };
        let (every, times) = output.split();
        let mut next_time = output.record_start(&mut traj, t0, x0);
        let mut g_prev: Vec<f64> = events.iter_mut().map(|e| (e.g)(t0, x0)).collect();
        let mut f = vec![0.0; n];
        if let Err(e) = eval(sys, t0, x0, &mut f, stats) {
            return Err(fail(e, t0, x0, traj));
        }
        let newton_tol = newton_tolerance(&self.rtol, n);
        let mut h = self.h0.unwrap_or_else(|| first_step(self.norm(&f, x0), t1 - t0)).min(self.h_max).min(t1 - t0);
        // The backward differences at the current point, for the current step: d[0] = x, d[1] = h x'
        // to start; two more rows than the order hold the last correction and its difference.
        let mut d = vec![vec![0.0; n]; MAX_ORDER + 3];
        d[0].copy_from_slice(x0);
        for i in 0..n {
            d[1][i] = h * f[i];
        }
        let gammas: [f64; MAX_ORDER + 1] = std::array::from_fn(gamma);
        let mut order = 1usize;
        // Steps taken at this step size and order: both change only after order + 1 of them.
        let mut equal_steps = 0usize;
        let mut t = t0;
        let mut jac = vec![0.0; n * n];
        if let Err(e) = jacobian(sys, t, x0, &f, &self.atol, &mut jac, stats) {
            return Err(fail(e, t, x0, traj));
        }
        let mut jac_fresh = true;
        let mut lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>> = None;
        let mut dense = vec![0.0; n];
        let mut y = vec![0.0; n];
        let mut fy = vec![0.0; n];
        let mut pred = vec![0.0; n];
        let mut psi = vec![0.0; n];
        let mut dd = vec![0.0; n];
        let mut rhs = DVector::zeros(n);
        let mut xn = vec![0.0; n];
        while t < t1 {
            if stats.accepted + stats.rejected >= self.max_steps {
                return Err(fail(Error::TooManySteps { t, steps: self.max_steps }, t, &d[0], traj));
            }
            if h < 10.0 * f64::EPSILON * t.abs().max(1e-300) || !h.is_finite() {
                return Err(fail(Error::StepSizeUnderflow { t, h }, t, &d[0], traj));
            }
            let last = t + h >= t1;
            if last && t + h != t1 {
                rescale(&mut d, order, (t1 - t) / h);
                h = t1 - t;
                lu = None;
            }
            let tn = if last { t1 } else { t + h };
            // The predictor (the polynomial through the differences, extrapolated) and the
            // corrector's constant part.
            let alpha = (1.0 - KAPPA[order]) * gammas[order];
            let c = h / alpha;
            for i in 0..n {
                pred[i] = (0..=order).map(|j| d[j][i]).sum();
                psi[i] = (1..=order).map(|j| gammas[j] * d[j][i]).sum::<f64>() / alpha;
            }
            if lu.is_none() {
                let m = DMatrix::from_fn(n, n, |i, j| (if i == j { 1.0 } else { 0.0 }) - c * jac[i * n + j]);
                stats.factorizations += 1;
                lu = Some(m.lu());
            }
            // Simplified Newton on the correction dd = y - pred: dd - c f(tn, y) + psi = 0.
            dd.iter_mut().for_each(|v| *v = 0.0);
            y.copy_from_slice(&pred);
            let mut converged = false;
            let mut dy_prev: Option<f64> = None;
            let mut iters = 0;
            let mut failure: Option<Error> = None;
            for k in 0..self.max_newton {
                iters = k + 1;
                if let Err(e) = eval(sys, tn, &y, &mut fy, stats) {
                    failure = Some(e);
                    break;
                }
                for i in 0..n {
                    rhs[i] = c * fy[i] - psi[i] - dd[i];
                }
                if !lu.as_ref().expect("factored above").solve_mut(&mut rhs) {
                    break;
                }
                let norm = self.norm(rhs.as_slice(), &pred);
                if !norm.is_finite() {
                    break;
                }
                let rate = dy_prev.map(|p| norm / p);
                // Diverging, or hopeless within the iterations left.
                if let Some(r) = rate
                    && (r >= 1.0 || r.powi((self.max_newton - k) as i32) / (1.0 - r) * norm > newton_tol)
                {
                    break;
                }
                for i in 0..n {
                    y[i] += rhs[i];
                    dd[i] += rhs[i];
                }
                if norm == 0.0 || rate.is_some_and(|r| r / (1.0 - r) * norm < newton_tol) {
                    converged = true;
                    break;
                }
                dy_prev = Some(norm);
            }
            if let Some(e) = failure
                && !matches!(e, Error::NonFiniteDerivative { .. })
            {
                return Err(fail(e, t, &d[0], traj));
            }
            if !converged {
                // A fresh Jacobian first; then a smaller step.
                stats.rejected += 1;
                if jac_fresh {
                    rescale(&mut d, order, 0.5);
                    h *= 0.5;
                    equal_steps = 0;
                } else {
                    if let Err(e) = eval(sys, tn, &pred, &mut fy, stats)
                        .and_then(|_| jacobian(sys, tn, &pred, &fy, &self.atol, &mut jac, stats))
                    {
                        return Err(fail(e, t, &d[0], traj));
                    }
                    jac_fresh = true;
                }
                lu = None;
                continue;
            }
            // The local error: the correction times the order's error constant.
            let safety = 0.9 * (2 * self.max_newton + 1) as f64 / (2 * self.max_newton + iters) as f64;
            let e = self.norm(&dd, &y) * error_constant(order);
            if e.is_nan() || e > 1.0 {
                stats.rejected += 1;
                let factor = if e.is_finite() {
                    (safety * e.powf(-1.0 / (order + 1) as f64)).max(MIN_FACTOR)
                } else {
                    MIN_FACTOR
                };
                rescale(&mut d, order, factor);
                h *= factor;
                equal_steps = 0;
                lu = None;
                continue;
            }
            // Accepted: the differences move to tn.
            stats.accepted += 1;
            equal_steps += 1;
            jac_fresh = false;
            for i in 0..n {
                d[order + 2][i] = dd[i] - d[order + 1][i];
                d[order + 1][i] = dd[i];
            }
            for j in (0..=order).rev() {
                let (lo, hi) = d.split_at_mut(j + 1);
                for i in 0..n {
                    lo[j][i] += hi[0][i];
                }
            }
            xn.copy_from_slice(&d[0]);
            match sys.project(tn, &mut xn) {
                Ok(true) => {
                    // The projected point replaces the step's end: every backward difference at tn
                    // moves by the same correction (each holds x_n once), so the polynomial passes
                    // through the projected point and the past points as they were. d[0] (still the
                    // unprojected point) goes last.
                    let (first, rest) = d.split_at_mut(1);
                    for row in rest.iter_mut().take(order) {
                        for i in 0..n {
                            row[i] += xn[i] - first[0][i];
                        }
                    }
                    first[0].copy_from_slice(&xn);
                }
                Ok(false) => {}
                Err(e) => return Err(fail(e, tn, &xn, traj)),
            }
            // Dense output: the polynomial through the last order + 1 points, from the differences at
            // tn: x(tn + u h) = d0 + sum_j prod_{m < j} (u + m) / (m + 1) d_j.
            let stopped = {
                let d_ref = &d;
                let interp = |s: f64, out: &mut [f64]| {
                    let u = s - 1.0;
                    for i in 0..n {
                        let mut acc = d_ref[0][i];
                        let mut p = 1.0;
                        for j in 1..=order {
                            p *= (u + (j - 1) as f64) / j as f64;
                            acc += p * d_ref[j][i];
                        }
                        out[i] = acc;
                    }
                };
                serve_step(&mut traj, events, &mut g_prev, times, &mut next_time, (t, h), &xn, &mut dense, &interp)
            };
            match stopped {
                Served::Stopped => {
                    traj.set_stats(stats.accepted, stats.rejected, stats.evaluations);
                    return Ok(traj);
                }
                Served::Restart(te) => {
                    // Cut at the event: start afresh there at order 1 (the state already recorded),
                    // with a step no longer than the one that crossed.
                    t = te;
                    xn.copy_from_slice(&dense);
                    if let Err(e) = sys.project(t, &mut xn).and_then(|_| eval(sys, t, &xn, &mut f, stats)) {
                        return Err(fail(e, t, &xn, traj));
                    }
                    h = h.min(t1 - t);
                    order = 1;
                    equal_steps = 0;
                    for row in d.iter_mut() {
                        row.iter_mut().for_each(|v| *v = 0.0);
                    }
                    d[0].copy_from_slice(&xn);
                    for i in 0..n {
                        d[1][i] = h * f[i];
                    }
                    lu = None;
                    continue;
                }
                Served::Through => {}
            }
            t = tn;
            if every > 0 && (stats.accepted.is_multiple_of(every) || last) {
                traj.record(t, &xn);
            }
            if t >= t1 {
                break;
            }
            if equal_steps <= order {
                continue;
            }
            // After order + 1 equal steps, the neighbouring orders' error estimates choose the order
            // and the step: the one that allows the longest step.
            let est = |k: usize, v: &[f64]| self.norm(v, &xn) * error_constant(k);
            let down = if order > 1 { est(order - 1, &d[order]) } else { f64::INFINITY };
            let up = if order < self.max_order { est(order + 1, &d[order + 2]) } else { f64::INFINITY };
            let grow =
                |err: f64, k: usize| if err.is_finite() { err.max(1e-10).powf(-1.0 / (k + 1) as f64) } else { 0.0 };
            let factors = [grow(down, order - 1), grow(e, order), grow(up, order + 1)];
            let best = (0..3).fold(1, |b, i| if factors[i] > factors[b] { i } else { b });
            order = order + best - 1;
            let factor = (safety * factors[best]).min(MAX_FACTOR).min(self.h_max / h);
            rescale(&mut d, order, factor);
            h *= factor;
            equal_steps = 0;
            lu = None;
        }
        traj.set_stop(Stop::Finished);
        traj.set_stats(stats.accepted, stats.rejected, stats.evaluations);
        Ok(traj)
    }
}

/// The differences of order `k` rescaled from step h to `factor h`.
fn rescale(d: &mut [Vec<f64>], k: usize, factor: f64) {
    let m = rescaling(k, factor);
    let n = d[0].len();
    let old: Vec<Vec<f64>> = d[..=k].to_vec();
    for (j, row) in d.iter_mut().enumerate().take(k + 1) {
        for i in 0..n {
            row[i] = (0..=k).map(|l| m[(j, l)] * old[l][i]).sum();
        }
    }
}
