//! Radau IIA of order 5: the three-stage implicit collocation method for stiff systems, with adaptive
//! steps, simplified Newton iterations on one LU of `I - h A (x) J` kept across steps while the step
//! size holds, the Jacobian `J = df/dx` from the system ([`OdeSystem::jacobian`]: exact from a
//! compiled tape for a mechanical system, finite differences otherwise) recomputed only when Newton
//! slows down, the embedded third-order error estimate filtered through `I - h gamma0 J` (so that it
//! stays bounded on stiff components), and the collocation polynomial as dense output (Hairer and
//! Wanner, Solving ODEs II, IV.8).

use super::dopri::Tolerance;
use super::implicit::{ImplicitStats, check_tolerances, evaluate, first_step, jacobian, newton_tolerance};
use super::observe::{Event, Output, Served, Stop, check_events, fail, refuse, serve_step};
use super::trajectory::Trajectory;
use super::{OdeSystem, SimulationFailure, check_initial};
use crate::Error;
use nalgebra::{DMatrix, DVector};
use std::sync::OnceLock;

/// The method's tableau and the constants of its error estimate.
struct Tableau {
    c: [f64; 3],
    /// The Butcher matrix (the Newton iteration works with its inverse; the order-condition test reads it).
    #[cfg_attr(not(test), allow(dead_code))]
    a: [[f64; 3]; 3],
    /// The real eigenvalue of `A` (the embedded method's weight on `f(x0)`).
    gamma0: f64,
    /// `(b_hat - b)^T A^-1`: the difference of the two solutions in terms of the stage increments.
    e: [f64; 3],
    /// `A^-1`.
    inv: [[f64; 3]; 3],
    /// `T` and `T^-1` with `T^-1 A^-1 T = [[gamma, 0, 0], [0, alpha, -beta], [0, beta, alpha]]`: the
    /// Newton system splits into one real and one complex system of the state's size.
    t: [[f64; 3]; 3],
    ti: [[f64; 3]; 3],
    gamma: f64,
    alpha: f64,
    beta: f64,
}

fn tableau() -> &'static Tableau {
    static T: OnceLock<Tableau> = OnceLock::new();
    T.get_or_init(|| {
        let s6 = 6f64.sqrt();
        let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
        let a = [
            [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
            [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ];
        let am = DMatrix::from_fn(3, 3, |i, j| a[i][j]);
        // The one real eigenvalue of A (the other two are a complex pair).
        let gamma0 = am
            .complex_eigenvalues()
            .iter()
            .filter(|z| z.im.abs() < 1e-12)
            .map(|z| z.re)
            .next()
            .expect("Radau IIA's A has a real eigenvalue");
        // The embedded method: gamma0 f(x0) + sum b_hat_i f(Y_i), of order 3 on the nodes 0, c.
        let m = DMatrix::from_fn(3, 3, |k, i| c[i].powi(k as i32));
        let rhs = DVector::from_vec(vec![1.0 - gamma0, 0.5, 1.0 / 3.0]);
        let b_hat = m.lu().solve(&rhs).expect("the nodes are distinct");
        let inv = am.clone().try_inverse().expect("A is invertible");
        let e: Vec<f64> = (0..3).map(|j| (0..3).map(|i| (b_hat[i] - a[2][i]) * inv[(i, j)]).sum()).collect();
        // Eigenvectors of A^-1: the real one for 1/gamma0, and p + iq for the complex pair; each the
        // cross product of two rows of A^-1 - lambda I (a rank-two 3 x 3 matrix).
        use nalgebra::Complex;
        let gamma = 1.0 / gamma0;
        let mu = inv.complex_eigenvalues().iter().copied().find(|z| z.im > 1e-12).expect("A^-1 has a complex pair");
        let row = |l: Complex<f64>, i: usize| -> [Complex<f64>; 3] {
            std::array::from_fn(|j| Complex::new(inv[(i, j)], 0.0) - if i == j { l } else { Complex::new(0.0, 0.0) })
        };
        let cross = |u: [Complex<f64>; 3], v: [Complex<f64>; 3]| {
            [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        };
        let vr = cross(row(Complex::new(gamma, 0.0), 0), row(Complex::new(gamma, 0.0), 1));
        let vc = cross(row(mu, 0), row(mu, 1));
        let tm = DMatrix::from_fn(3, 3, |i, j| match j {
            0 => vr[i].re,
            1 => vc[i].re,
            _ => vc[i].im,
        });
        let tim = tm.clone().try_inverse().expect("the eigenvectors are independent");
        let lam = &tim * &inv * &tm;
        let m3 = |m: &DMatrix<f64>| -> [[f64; 3]; 3] { std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])) };
        Tableau {
            c,
            a,
            gamma0,
            e: [e[0], e[1], e[2]],
            inv: m3(&inv),
            t: m3(&tm),
            ti: m3(&tim),
            gamma: lam[(0, 0)],
            alpha: lam[(1, 1)],
            beta: lam[(2, 1)],
        }
    })
}

/// The adaptive Radau IIA (order 5) integrator for stiff systems and its settings.
///
/// ```
/// use symdyn::integrate::{FnSystem, Output, Radau5};
/// // y' = -1000 (y - cos t): stiff, y follows cos t closely.
/// let mut sys = FnSystem::new(1, |t, y: &[f64], dy: &mut [f64]| { dy[0] = -1000.0 * (y[0] - t.cos()); Ok(()) });
/// let traj = Radau5::new(1e-8, 1e-10).integrate(&mut sys, 0.0, &[1.0], 10.0, &Output::at(&[10.0]), &mut [])?;
/// // y = cos t + sin t / 1000 + O(1e-6).
/// let y = traj.state(0).unwrap()[0];
/// assert!((y - (10f64.cos() + 10f64.sin() / 1000.0)).abs() < 1e-5);
/// // A few hundred steps where an explicit method, held to |h lambda| < 3.3, needs over 3,000.
/// assert!(traj.step_stats().0 < 300, "{:?}", traj.step_stats());
/// # Ok::<(), Box<symdyn::integrate::SimulationFailure>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Radau5 {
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
    /// Safety factor of the step-size controller.
    pub safety: f64,
}

impl Default for Radau5 {
    fn default() -> Radau5 {
        Radau5::new(1e-6, 1e-9)
    }
}

impl Radau5 {
    /// Relative and absolute tolerances for every component; the other settings Hairer's.
    pub fn new(rtol: f64, atol: f64) -> Radau5 {
        Radau5 {
            rtol: Tolerance::All(rtol),
            atol: Tolerance::All(atol),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            max_newton: 7,
            safety: 0.9,
        }
    }
    /// Per-component tolerances.
    pub fn with_tolerances(mut self, rtol: Tolerance, atol: Tolerance) -> Radau5 {
        self.rtol = rtol;
        self.atol = atol;
        self
    }
    /// A step limit.
    pub fn with_max_steps(mut self, n: usize) -> Radau5 {
        self.max_steps = n;
        self
    }
    /// A largest step.
    pub fn with_max_step(mut self, h: f64) -> Radau5 {
        self.h_max = h;
        self
    }

    fn scale(&self, i: usize, a: f64, b: f64) -> f64 {
        self.atol.get(i) + self.rtol.get(i) * a.abs().max(b.abs())
    }

    /// The scaled root-mean-square norm of `v`.
    fn norm(&self, v: &[f64], x: &[f64], y: &[f64]) -> f64 {
        let n = v.len().max(1);
        (v.iter().enumerate().map(|(i, e)| (e / self.scale(i, x[i], y[i])).powi(2)).sum::<f64>() / n as f64).sqrt()
    }

    /// Integrates from `(t0, x0)` to `t1 > t0`, recording as `output` asks and watching `events`; the
    /// trajectory's [`Trajectory::step_stats`] are the accepted steps, the rejected ones and the
    /// right-hand-side evaluations; [`Radau5::integrate_with_stats`] gives Jacobians and
    /// factorizations too.
    ///
    /// # Errors
    /// A [`SimulationFailure`]: bad settings or initial state, [`Error::StepSizeUnderflow`] (Newton
    /// failing to converge at ever smaller steps, or the error never met), [`Error::TooManySteps`],
    /// or the system's own errors, with the time, the last good state and the trajectory up to it.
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

    /// [`Radau5::integrate`], with the run's [`ImplicitStats`].
    ///
    /// # Errors
    /// As for [`Radau5::integrate`].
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
                if self.max_newton >= 1 && self.safety > 0.0 && self.safety <= 1.0 && self.h_max > 0.0 {
                    Ok(())
                } else {
                    Err(Error::InvalidOption { what: format!("Radau settings {self:?}") })
                }
            })
            .and_then(|_| output.check(t0, t1))
            .and_then(|_| check_events(events));
        if let Err(e) = pre {
            return Err(refuse(e, t0, x0, n, traj));
        }
        let tab = tableau();
        let (every, times) = output.split();
        let mut next_time = output.record_start(&mut traj, t0, x0);
        let mut t = t0;
        let mut x = x0.to_vec();
        let mut f0 = vec![0.0; n];
        let names = traj.state_names().to_vec();
        let eval = |sys: &mut S, t: f64, x: &[f64], out: &mut [f64], stats: &mut ImplicitStats| {
            evaluate(sys, &names, t, x, out, stats)
        };
        if let Err(e) = eval(sys, t, &x, &mut f0, stats) {
            return Err(fail(e, t, &x, traj));
        }
        let mut g_prev: Vec<f64> = events.iter_mut().map(|e| (e.g)(t0, &x)).collect();
        let newton_tol = newton_tolerance(&self.rtol, n);
        // A starting step from the size of f relative to the tolerances.
        let mut h = match self.h0 {
            Some(h) => h,
            None => first_step(self.norm(&f0, &x, &x), t1 - t0),
        }
        .min(self.h_max)
        .min(t1 - t0);
        let mut jac = vec![0.0; n * n];
        if let Err(e) = jacobian(sys, t, &x, &f0, &self.atol, &mut jac, stats) {
            return Err(fail(e, t, &x, traj));
        }
        let mut jac_fresh = true;
        type Lu<T> = nalgebra::LU<T, nalgebra::Dyn, nalgebra::Dyn>;
        let mut lu: Option<(f64, Lu<f64>, Lu<nalgebra::Complex<f64>>)> = None;
        let mut z = vec![0.0; 3 * n];
        // The last accepted step's size and stage increments, for the next starting guess.
        let mut zold: Option<f64> = None;
        let mut zo = vec![0.0; 3 * n];
        // The Newton iteration's buffers: the transformed residual's real and complex parts, and the
        // increment of Z.
        let mut r1 = DVector::zeros(n);
        let mut rc = DVector::from_element(n, nalgebra::Complex::new(0.0, 0.0));
        let mut dz = vec![0.0; 3 * n];
        let mut fz = vec![0.0; 3 * n];
        let mut y = vec![0.0; n];
        let mut dense = vec![0.0; n];
        let mut eta_prev: f64 = 1.0;
        let mut first = true;
        let mut accepted_before: Option<(f64, f64)> = None;
        // Whether the step being tried follows a rejection of the same step.
        let mut retrying = false;
        while t < t1 {
            if stats.accepted + stats.rejected >= self.max_steps {
                return Err(fail(Error::TooManySteps { t, steps: self.max_steps }, t, &x, traj));
            }
            if h < 10.0 * f64::EPSILON * t.abs().max(1e-300) || !h.is_finite() {
                return Err(fail(Error::StepSizeUnderflow { t, h }, t, &x, traj));
            }
            let last = t + h >= t1;
            if last {
                h = t1 - t;
            }
            // The Newton matrices gamma/h I - J and (alpha + i beta)/h I - J, factored when h or J
            // changed (the real one also filters the error estimate).
            if lu.as_ref().is_none_or(|(hl, _, _)| *hl != h) {
                let real = DMatrix::from_fn(n, n, |i, j| (if i == j { tab.gamma / h } else { 0.0 }) - jac[i * n + j]);
                let shift = nalgebra::Complex::new(tab.alpha / h, tab.beta / h);
                let complex = DMatrix::from_fn(n, n, |i, j| {
                    (if i == j { shift } else { nalgebra::Complex::new(0.0, 0.0) }) - jac[i * n + j]
                });
                stats.factorizations += 2;
                lu = Some((h, real.lu(), complex.lu()));
            }
            // The starting guess: the last step's collocation polynomial, extrapolated.
            match zold {
                Some(hold) => {
                    for k in 0..3 {
                        let s = 1.0 + tab.c[k] * h / hold;
                        let w = lagrange(&tab.c, s);
                        for i in 0..n {
                            z[k * n + i] = w[0] * zo[i] + w[1] * zo[n + i] + w[2] * zo[2 * n + i] - zo[2 * n + i];
                        }
                    }
                }
                None => z.iter_mut().for_each(|v| *v = 0.0),
            }
            // Simplified Newton.
            let mut converged = false;
            let mut theta = 0.0f64;
            let mut dz_prev = 0.0f64;
            let mut eta = eta_prev.max(f64::EPSILON).powf(0.8);
            let mut iters = 0;
            let mut newton_error: Option<Error> = None;
            for k in 0..self.max_newton {
                iters = k + 1;
                for s in 0..3 {
                    for i in 0..n {
                        y[i] = x[i] + z[s * n + i];
                    }
                    if let Err(e) = eval(sys, t + tab.c[s] * h, &y, &mut fz[s * n..(s + 1) * n], stats) {
                        newton_error = Some(e);
                        break;
                    }
                }
                if newton_error.is_some() {
                    break;
                }
                // The residual F - (A^-1 (x) I) Z / h, transformed by T^-1, solved block by block, and
                // transformed back.
                let (_, real, complex) = lu.as_ref().expect("factored above");
                for i in 0..n {
                    let res: [f64; 3] = std::array::from_fn(|s| {
                        fz[s * n + i] - (0..3).map(|j| tab.inv[s][j] * z[j * n + i]).sum::<f64>() / h
                    });
                    let w: [f64; 3] = std::array::from_fn(|s| (0..3).map(|j| tab.ti[s][j] * res[j]).sum());
                    r1[i] = w[0];
                    rc[i] = nalgebra::Complex::new(w[1], w[2]);
                }
                // A singular Newton matrix (at this h): a smaller step.
                if !(real.solve_mut(&mut r1) && complex.solve_mut(&mut rc)) {
                    break;
                }
                for i in 0..n {
                    let w = [r1[i], rc[i].re, rc[i].im];
                    for s in 0..3 {
                        dz[s * n + i] = (0..3).map(|j| tab.t[s][j] * w[j]).sum();
                    }
                }
                let mut sq = 0.0;
                for s in 0..3 {
                    for i in 0..n {
                        sq += (dz[s * n + i] / self.scale(i, x[i], x[i])).powi(2);
                    }
                }
                let dz_norm = (sq / (3 * n) as f64).sqrt();
                if !dz_norm.is_finite() {
                    break;
                }
                if k > 0 {
                    theta = dz_norm / dz_prev;
                    if theta >= 0.99 {
                        break;
                    }
                    eta = theta / (1.0 - theta);
                    // Hopeless: it would not converge within the iterations left.
                    let left = (self.max_newton - 1 - k) as i32;
                    if theta.powi(left) / (1.0 - theta) * dz_norm > newton_tol {
                        for (zi, d) in z.iter_mut().zip(dz.iter()) {
                            *zi += d;
                        }
                        break;
                    }
                }
                dz_prev = dz_norm;
                for (zi, d) in z.iter_mut().zip(dz.iter()) {
                    *zi += d;
                }
                if eta * dz_norm <= newton_tol || dz_norm == 0.0 {
                    converged = true;
                    break;
                }
            }
            if !converged {
                if let Some(e) = newton_error.take()
                    && !matches!(e, Error::NonFiniteDerivative { .. })
                {
                    return Err(fail(e, t, &x, traj));
                }
                // Smaller steps, and a Jacobian at this point if the one held is older.
                stats.rejected += 1;
                retrying = true;
                h *= 0.5;
                if !jac_fresh {
                    if let Err(e) = jacobian(sys, t, &x, &f0, &self.atol, &mut jac, stats) {
                        return Err(fail(e, t, &x, traj));
                    }
                    jac_fresh = true;
                }
                lu = None;
                continue;
            }
            eta_prev = eta;
            // The error estimate, filtered by (I - h gamma0 J)^-1.
            let mut raw = DVector::zeros(n);
            for i in 0..n {
                raw[i] = tab.gamma0 * h * f0[i] + (0..3).map(|j| tab.e[j] * z[j * n + i]).sum::<f64>();
            }
            // (I - h gamma0 J)^-1 = (gamma / h) (gamma/h I - J)^-1: the real Newton matrix's factors.
            let (_, real, _) = lu.as_ref().expect("factored above");
            let filter = |v: &DVector<f64>| real.solve(v).map(|w| w * (tab.gamma / h));
            let mut err = filter(&raw).unwrap_or_else(|| DVector::from_element(n, f64::INFINITY));
            let xn: Vec<f64> = (0..n).map(|i| x[i] + z[2 * n + i]).collect();
            let mut e = self.norm(err.as_slice(), &x, &xn);
            if e > 1.0 && (first || retrying) {
                // Hairer's second estimate on a first step or one tried again after a rejection: the
                // filter applied once more through f, which tames a poor first guess of the error on
                // very stiff components.
                for i in 0..n {
                    y[i] = x[i] + err[i];
                }
                let mut fe = vec![0.0; n];
                if eval(sys, t, &y, &mut fe, stats).is_ok() {
                    let raw2 = DVector::from_fn(n, |i, _| tab.gamma0 * h * fe[i] + (raw[i] - tab.gamma0 * h * f0[i]));
                    if let Some(e2) = filter(&raw2) {
                        err = e2;
                        e = self.norm(err.as_slice(), &x, &xn);
                    }
                }
            }
            let e = if e.is_finite() && xn.iter().all(|v| v.is_finite()) { e } else { f64::INFINITY };
            // Hairer's controller: the Newton iterations' count lowers the safety factor.
            let fac =
                self.safety.min(self.safety * (2 * self.max_newton + 1) as f64 / (2 * self.max_newton + iters) as f64);
            let mut quot = (e.max(1e-10).powf(0.25) / fac).clamp(1.0 / 8.0, 5.0);
            if e <= 1.0 {
                // Gustafsson's predictive controller (as Hairer's code by default): the last two
                // accepted steps' errors temper the growth of the next.
                if let Some((h_acc, err_acc)) = accepted_before {
                    let gus = (h_acc / h) * (e.max(1e-10).powi(2) / err_acc).powf(0.25) / self.safety;
                    quot = quot.max(gus.clamp(1.0 / 8.0, 5.0));
                }
                accepted_before = Some((h, e.max(1e-2)));
            }
            let mut h_new = (h / quot).min(self.h_max);
            if e <= 1.0 {
                first = false;
                retrying = false;
                stats.accepted += 1;
                let tn = t + h;
                let mut xn = xn;
                let projected = match sys.project(tn, &mut xn) {
                    Ok(p) => p,
                    Err(e) => return Err(fail(e, tn, &xn, traj)),
                };
                // Dense output on [t, tn]: x + sum_k z_k L_k(s).
                let interp = |s: f64, out: &mut [f64], z: &[f64]| {
                    let w = lagrange(&tab.c, s);
                    for i in 0..n {
                        out[i] = x[i] + w[0] * z[i] + w[1] * z[n + i] + w[2] * z[2 * n + i];
                    }
                };
                let stopped = serve_step(
                    &mut traj,
                    events,
                    &mut g_prev,
                    times,
                    &mut next_time,
                    (t, h),
                    &xn,
                    &mut dense,
                    &|s, out| interp(s, out, &z),
                );
                match stopped {
                    Served::Stopped => {
                        traj.set_stats(stats.accepted, stats.rejected, stats.evaluations);
                        return Ok(traj);
                    }
                    Served::Restart(te) => {
                        // Cut at the event: the next step starts there with no starting guess from
                        // this one (the state already recorded).
                        zold = None;
                        t = te;
                        x.copy_from_slice(&dense);
                        if let Err(e) = sys.project(t, &mut x) {
                            return Err(fail(e, t, &x, traj));
                        }
                    }
                    Served::Through => {
                        zold = if projected { None } else { Some(h) };
                        zo.copy_from_slice(&z);
                        t = if last { t1 } else { tn };
                        x = xn;
                        if every > 0 && (stats.accepted.is_multiple_of(every) || last) {
                            traj.record(t, &x);
                        }
                    }
                }
                if t >= t1 {
                    break;
                }
                if let Err(e) = eval(sys, t, &x, &mut f0, stats) {
                    return Err(fail(e, t, &x, traj));
                }
                // A Jacobian kept while Newton converged fast; a step size kept while the change is
                // small, so that the factorization is kept too.
                jac_fresh = false;
                if theta > 1e-3 {
                    if let Err(e) = jacobian(sys, t, &x, &f0, &self.atol, &mut jac, stats) {
                        return Err(fail(e, t, &x, traj));
                    }
                    jac_fresh = true;
                    lu = None;
                }
                if (1.0..1.2).contains(&(h_new / h)) && lu.is_some() {
                    h_new = h;
                }
                h = h_new;
            } else {
                stats.rejected += 1;
                retrying = true;
                if first {
                    h_new = h * 0.1;
                }
                h = h_new.min(h);
            }
        }
        traj.set_stop(Stop::Finished);
        traj.set_stats(stats.accepted, stats.rejected, stats.evaluations);
        Ok(traj)
    }
}

/// The Lagrange weights at `s` of the nodes `c` (with the node 0, whose value is 0, left out).
fn lagrange(c: &[f64; 3], s: f64) -> [f64; 3] {
    let nodes = [0.0, c[0], c[1], c[2]];
    let mut w = [0.0; 3];
    for (k, wk) in w.iter_mut().enumerate() {
        let ck = nodes[k + 1];
        let mut p = 1.0;
        for (m, &cm) in nodes.iter().enumerate() {
            if m != k + 1 {
                p *= (s - cm) / (ck - cm);
            }
        }
        *wk = p;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tableau_meets_its_order_conditions() {
        let t = tableau();
        // Collocation: sum_j a_ij c_j^(k-1) = c_i^k / k for k = 1..3; the weights are of order 5.
        for i in 0..3 {
            for k in 1..=3 {
                let lhs: f64 = (0..3).map(|j| t.a[i][j] * t.c[j].powi(k - 1)).sum();
                assert!((lhs - t.c[i].powi(k) / k as f64).abs() < 1e-15, "row {i}, k = {k}");
            }
        }
        for k in 1..=5 {
            let lhs: f64 = (0..3).map(|j| t.a[2][j] * t.c[j].powi(k - 1)).sum();
            assert!((lhs - 1.0 / k as f64).abs() < 1e-15, "b, k = {k}");
        }
        // The real eigenvalue of A: det(A - gamma0 I) = 0.
        let m = DMatrix::from_fn(3, 3, |i, j| t.a[i][j] - if i == j { t.gamma0 } else { 0.0 });
        assert!(m.determinant().abs() < 1e-15 && t.gamma0 > 0.0);
    }

    #[test]
    fn the_transformation_splits_a_inverse_into_a_real_and_a_complex_block() {
        let t = tableau();
        let m = |a: &[[f64; 3]; 3]| DMatrix::from_fn(3, 3, |i, j| a[i][j]);
        let lam = m(&t.ti) * m(&t.inv) * m(&t.t);
        let want = DMatrix::from_row_slice(3, 3, &[t.gamma, 0.0, 0.0, 0.0, t.alpha, -t.beta, 0.0, t.beta, t.alpha]);
        assert!((lam - want).abs().max() < 1e-12);
        assert!((t.gamma * t.gamma0 - 1.0).abs() < 1e-14 && t.beta != 0.0);
        assert!((m(&t.t) * m(&t.ti) - DMatrix::identity(3, 3)).abs().max() < 1e-13);
    }

    #[test]
    fn the_dense_output_weights_interpolate_the_nodes() {
        let t = tableau();
        for (k, &ck) in t.c.iter().enumerate() {
            let w = lagrange(&t.c, ck);
            for (m, wm) in w.iter().enumerate() {
                assert!((wm - if m == k { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
        assert!(lagrange(&t.c, 0.0).iter().all(|w| w.abs() < 1e-15));
    }
}
