//! The Dormand-Prince 5(4) pair: adaptive steps with per-component tolerances, a PI step-size
//! controller, first-same-as-last stages and the free fourth-order dense output (Hairer, Norsett and
//! Wanner, Solving ODEs I, II.5 and II.6).

use super::observe::{Event, Output, Served, Stop, check_events, fail, non_finite, refuse, serve_step};
use super::trajectory::Trajectory;
use super::{OdeSystem, SimulationFailure, check_initial};
use crate::Error;

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// Fifth-order weights minus the embedded fourth-order ones.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
/// The dense-output coefficients of the free fourth-order interpolant.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// A tolerance for every component alike, or one per component.
#[derive(Clone, Debug, PartialEq)]
pub enum Tolerance {
    /// The same for all.
    All(f64),
    /// One per component.
    Each(Vec<f64>),
}

impl Tolerance {
    pub(crate) fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::All(v) => *v,
            Tolerance::Each(v) => v[i],
        }
    }
    pub(crate) fn check(&self, n: usize, what: &str) -> Result<(), Error> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        match self {
            Tolerance::All(v) if ok(*v) => Ok(()),
            Tolerance::Each(v) if v.len() == n && v.iter().all(|x| ok(*x)) => Ok(()),
            _ => Err(Error::InvalidOption { what: format!("{what}: {self:?} for {n} components") }),
        }
    }
}

/// The adaptive Dormand-Prince 5(4) integrator and its settings.
///
/// ```
/// use symdyn::integrate::{DormandPrince, FnSystem, Output};
/// // y' = -2 t y, y(0) = 1: y = exp(-t^2).
/// let mut sys = FnSystem::new(1, |t, y: &[f64], dy: &mut [f64]| { dy[0] = -2.0 * t * y[0]; Ok(()) });
/// let traj = DormandPrince::new(1e-10, 1e-12).integrate(&mut sys, 0.0, &[1.0], 2.0, &Output::at(&[0.5, 2.0]), &mut [])?;
/// assert!((traj.state(0).unwrap()[0] - (-0.25f64).exp()).abs() < 1e-9);
/// assert!((traj.state(1).unwrap()[0] - (-4.0f64).exp()).abs() < 1e-9);
/// # Ok::<(), Box<symdyn::integrate::SimulationFailure>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct DormandPrince {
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
    /// Safety factor of the controller.
    pub safety: f64,
    /// Smallest and largest step-size ratios of one step.
    pub factors: (f64, f64),
    /// The PI controller's `beta` (0 gives the plain controller).
    pub beta: f64,
}

impl Default for DormandPrince {
    fn default() -> DormandPrince {
        DormandPrince::new(1e-6, 1e-9)
    }
}

impl DormandPrince {
    /// Relative and absolute tolerances for every component; the other settings Hairer's.
    pub fn new(rtol: f64, atol: f64) -> DormandPrince {
        DormandPrince {
            rtol: Tolerance::All(rtol),
            atol: Tolerance::All(atol),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            safety: 0.9,
            factors: (0.2, 10.0),
            beta: 0.04,
        }
    }
    /// Per-component tolerances.
    pub fn with_tolerances(mut self, rtol: Tolerance, atol: Tolerance) -> DormandPrince {
        self.rtol = rtol;
        self.atol = atol;
        self
    }
    /// A step limit.
    pub fn with_max_steps(mut self, n: usize) -> DormandPrince {
        self.max_steps = n;
        self
    }
    /// A largest step.
    pub fn with_max_step(mut self, h: f64) -> DormandPrince {
        self.h_max = h;
        self
    }

    /// The controller's settings, each in the range where it means something; the tolerances of each
    /// component not both zero (no error could ever be accepted there).
    fn check_settings(&self, n: usize, names: &[String]) -> Result<(), Error> {
        let bad = |what: String| Err(Error::InvalidOption { what });
        for i in 0..n {
            if self.rtol.get(i) == 0.0 && self.atol.get(i) == 0.0 {
                let name = names.get(i).map(String::as_str).unwrap_or("?");
                return bad(format!("rtol and atol are both 0 for `{name}`: no step's error could be accepted"));
            }
        }
        if let Some(h0) = self.h0
            && !(h0.is_finite() && h0 > 0.0)
        {
            return bad(format!("first step h0 = {h0} (must be finite and positive)"));
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad(format!("largest step h_max = {} (must be positive)", self.h_max));
        }
        let (lo, hi) = self.factors;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= 1.0 && 1.0 <= hi) {
            return bad(format!("step factors ({lo}, {hi}) (need 0 < min <= 1 <= max, both finite)"));
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return bad(format!("safety factor {} (must be in (0, 1])", self.safety));
        }
        if !(self.beta.is_finite() && (0.0..=0.2).contains(&self.beta)) {
            return bad(format!("PI controller beta {} (must be in [0, 0.2])", self.beta));
        }
        if self.max_steps == 0 {
            return bad("max_steps = 0".into());
        }
        Ok(())
    }

    /// The scaled RMS norm of `err`. A component whose scale is zero (atol = 0 at a state of exactly
    /// zero) counts as zero error if its error is zero and as infinite otherwise, never as 0/0.
    fn norm(&self, err: &[f64], x: &[f64], xn: &[f64]) -> f64 {
        let n = err.len();
        let s: f64 = (0..n)
            .map(|i| {
                let sc = self.atol.get(i) + self.rtol.get(i) * x[i].abs().max(xn[i].abs());
                let r = if sc == 0.0 { if err[i] == 0.0 { 0.0 } else { f64::INFINITY } } else { err[i] / sc };
                r * r
            })
            .sum();
        (s / n.max(1) as f64).sqrt()
    }

    /// Why a step's error norm could not be accepted, when the reason is not the step size: a stage
    /// that left the finite numbers, or a component with no tolerance to spare.
    fn rejection_cause(
        &self,
        names: &[String],
        t: f64,
        k: &[Vec<f64>],
        x: &[f64],
        xn: &[f64],
        err: &[f64],
    ) -> Option<Error> {
        for ks in k {
            if let Some(i) = ks.iter().position(|v| !v.is_finite()) {
                return Some(Error::NonFiniteDerivative { name: names[i].clone(), t, value: ks[i] });
            }
        }
        if let Some(e) = non_finite(names, xn) {
            return Some(e);
        }
        (0..x.len())
            .find(|&i| self.atol.get(i) + self.rtol.get(i) * x[i].abs().max(xn[i].abs()) == 0.0 && err[i] != 0.0)
            .map(|i| Error::InvalidOption {
                what: format!("atol = 0 for `{}`, which is exactly 0 here: give it an absolute tolerance", names[i]),
            })
    }

    /// Integrates from `(t0, x0)` to `t1 > t0`, recording as `output` asks and watching `events`.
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
        let run = self.integrate_states(sys, t0, x0, t1, output, events);
        super::finish_run(sys, run)
    }

    fn integrate_states<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        t1: f64,
        output: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let n = sys.dim();
        let mut traj = super::start_trajectory(sys);
        let pre = check_initial(n, t0, x0)
            .and_then(|_| self.rtol.check(n, "rtol"))
            .and_then(|_| self.atol.check(n, "atol"))
            .and_then(|_| {
                if t1.is_finite() && t1 > t0 {
                    Ok(())
                } else {
                    Err(Error::InvalidOption { what: format!("final time {t1} (must be after t0 = {t0})") })
                }
            })
            .and_then(|_| self.check_settings(n, &sys.state_names()))
            .and_then(|_| output.check(t0, t1))
            .and_then(|_| check_events(events));
        if let Err(e) = pre {
            return Err(refuse(e, t0, x0, n, traj));
        }
        let mut k = vec![vec![0.0; n]; 7];
        let (mut x, mut xn, mut y, mut err) = (x0.to_vec(), vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut rcont = vec![vec![0.0; n]; 5];
        let mut dense = vec![0.0; n];
        let (every, times) = output.split();
        let mut next_time = output.record_start(&mut traj, t0, &x);
        let mut t = t0;
        if let Err(e) = sys.rhs(t, &x, &mut k[0]) {
            return Err(fail(e, t, &x, traj));
        }
        if let Some(i) = k[0].iter().position(|v| !v.is_finite()) {
            let e = Error::NonFiniteDerivative { name: traj.state_names()[i].clone(), t, value: k[0][i] };
            return Err(fail(e, t, &x, traj));
        }
        let mut evals = 1usize;
        let mut g_prev: Vec<f64> = events.iter_mut().map(|e| (e.g)(t0, &x)).collect();
        // Hairer's starting step.
        let mut h = match self.h0 {
            Some(h) => h,
            None => {
                let zeros = vec![0.0; n];
                let d0 = self.norm(&x, &zeros, &x);
                let d1 = self.norm(&k[0], &zeros, &x);
                let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
                for i in 0..n {
                    y[i] = x[i] + h0 * k[0][i];
                }
                if let Err(e) = sys.rhs(t + h0, &y, &mut k[1]) {
                    return Err(fail(e, t, &x, traj));
                }
                evals += 1;
                for i in 0..n {
                    err[i] = (k[1][i] - k[0][i]) / h0;
                }
                let d2 = self.norm(&err, &zeros, &x);
                let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
                (100.0 * h0).min(h1)
            }
        }
        .min(self.h_max)
        .min(t1 - t0);
        let alpha = 0.2 - 0.75 * self.beta;
        let mut err_prev: f64 = 1e-4;
        let mut rejected = false;
        let (mut steps, mut accepted, mut rejects) = (0usize, 0usize, 0usize);
        let need_dense = !times.is_empty() || !events.is_empty();
        let mut cause: Option<Error> = None;
        while t < t1 {
            if steps >= self.max_steps {
                let e = Error::TooManySteps { t, steps: self.max_steps };
                return Err(fail(e, t, &x, traj));
            }
            if h < 10.0 * f64::EPSILON * t.abs().max(1e-300) || !h.is_finite() {
                // Name the real cause when the steps were refused for something smaller steps cannot mend.
                let zero_scale =
                    (0..n).find(|&i| self.atol.get(i) + self.rtol.get(i) * x[i].abs() == 0.0 && k[0][i] != 0.0);
                let e = cause.take().or_else(|| {
                    zero_scale.map(|i| Error::InvalidOption {
                        what: format!(
                            "atol = 0 for `{}`, which is exactly 0 here: give it an absolute tolerance",
                            traj.state_names()[i]
                        ),
                    })
                });
                let e = e.unwrap_or(Error::StepSizeUnderflow { t, h });
                return Err(fail(e, t, &x, traj));
            }
            let last = t + h >= t1;
            if last {
                h = t1 - t;
            }
            steps += 1;
            for s in 1..7 {
                for i in 0..n {
                    let mut acc = x[i];
                    for j in 0..s {
                        acc += h * A[s][j] * k[j][i];
                    }
                    y[i] = acc;
                }
                if let Err(e) = sys.rhs(t + C[s] * h, &y, &mut k[s]) {
                    return Err(fail(e, t, &x, traj));
                }
                evals += 1;
                if s == 6 {
                    xn.copy_from_slice(&y);
                }
            }
            // k[6] = f(t + h, xn): first same as last.
            for i in 0..n {
                err[i] = h * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
            }
            let e = self.norm(&err, &x, &xn);
            let e = if e.is_finite() && xn.iter().all(|v| v.is_finite()) { e } else { f64::INFINITY };
            if e <= 1.0 {
                accepted += 1;
                let tn = t + h;
                // A projected state starts the next step: its derivative replaces first-same-as-last.
                match sys.project(tn, &mut xn) {
                    Ok(false) => {}
                    Ok(true) => {
                        if let Err(e) = sys.rhs(tn, &xn, &mut k[6]) {
                            return Err(fail(e, tn, &xn, traj));
                        }
                        evals += 1;
                    }
                    Err(e) => return Err(fail(e, tn, &xn, traj)),
                }
                if need_dense {
                    for i in 0..n {
                        let dx = xn[i] - x[i];
                        let b = h * k[0][i] - dx;
                        rcont[0][i] = x[i];
                        rcont[1][i] = dx;
                        rcont[2][i] = b;
                        rcont[3][i] = dx - h * k[6][i] - b;
                        rcont[4][i] = h * (0..7).map(|j| D[j] * k[j][i]).sum::<f64>();
                    }
                }
                let interp = |theta: f64, out: &mut [f64], rc: &[Vec<f64>]| {
                    let th1 = 1.0 - theta;
                    for i in 0..out.len() {
                        out[i] = rc[0][i] + theta * (rc[1][i] + th1 * (rc[2][i] + theta * (rc[3][i] + th1 * rc[4][i])));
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
                    &|s, out| interp(s, out, &rcont),
                );
                match stopped {
                    Served::Stopped => {
                        traj.set_stats(accepted, rejects, evals);
                        return Ok(traj);
                    }
                    Served::Restart(te) => {
                        // Cut at the event: the next step starts there, from a fresh derivative (the
                        // state already recorded).
                        t = te;
                        x.copy_from_slice(&dense);
                        if let Err(e) = sys.project(t, &mut x).and_then(|_| sys.rhs(t, &x, &mut k[0])) {
                            return Err(fail(e, t, &x, traj));
                        }
                        evals += 1;
                    }
                    Served::Through => {
                        t = if last { t1 } else { tn };
                        std::mem::swap(&mut x, &mut xn);
                        k.swap(0, 6);
                        if every > 0 && (accepted % every == 0 || last) {
                            traj.record(t, &x);
                        }
                    }
                }
                let fac = e.max(1e-10).powf(-alpha) * err_prev.powf(self.beta);
                let mut h_new = h * (self.safety * fac).clamp(self.factors.0, self.factors.1);
                if rejected {
                    h_new = h_new.min(h);
                }
                err_prev = e.max(1e-4);
                rejected = false;
                h = h_new.min(self.h_max);
            } else {
                cause =
                    if e.is_finite() { None } else { self.rejection_cause(traj.state_names(), t, &k, &x, &xn, &err) };
                rejects += 1;
                let fac = if e.is_finite() { (self.safety * e.powf(-0.2)).max(self.factors.0) } else { 0.1 };
                h *= fac;
                rejected = true;
            }
        }
        traj.set_stop(Stop::Finished);
        traj.set_stats(accepted, rejects, evals);
        Ok(traj)
    }
}
