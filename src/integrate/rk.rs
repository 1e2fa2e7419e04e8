//! Fixed-step explicit Runge-Kutta methods from their Butcher tableau.

use super::observe::{Event, Output, Stop, fail, non_finite, refuse};
use super::trajectory::Trajectory;
use super::{OdeSystem, SimulationFailure, check_initial};
use crate::Error;

/// An explicit Runge-Kutta method: `c`, the strictly lower triangular `a` and the weights `b`.
///
/// ```
/// use symdyn::integrate::ExplicitRk;
/// let rk4 = ExplicitRk::rk4();
/// assert_eq!(rk4.stages(), 4);
/// assert_eq!(rk4.order(), 4);
/// // Another method is one table away.
/// let heun = ExplicitRk::new("Heun", vec![0.0, 1.0], vec![vec![], vec![1.0]], vec![0.5, 0.5], 2)?;
/// assert_eq!(heun.stages(), 2);
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitRk {
    name: String,
    c: Vec<f64>,
    /// Non-zero `a[i][j]` as `(i, j, a)`, in stage order.
    a: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    order: usize,
}

/// The most stages of a method the fixed-size path takes.
const MAX_FIXED_STAGES: usize = 8;

/// Scratch for one integration: the stages and two states.
struct Stages {
    k: Vec<f64>,
    y: Vec<f64>,
}

impl ExplicitRk {
    /// A method from its tableau: `a[i]` holds the `i` coefficients of stage `i` (row 0 empty).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] when the lengths do not fit, a coefficient is not finite, or the weights do
    /// not sum to one (the method would not even be consistent).
    pub fn new(name: &str, c: Vec<f64>, a: Vec<Vec<f64>>, b: Vec<f64>, order: usize) -> Result<ExplicitRk, Error> {
        let s = b.len();
        let bad = |what: String| Err(Error::InvalidOption { what: format!("tableau {name}: {what}") });
        if s == 0 || c.len() != s || a.len() != s {
            return bad(format!("{} weights, {} nodes, {} rows", s, c.len(), a.len()));
        }
        let mut nz = Vec::new();
        for (i, row) in a.iter().enumerate() {
            if row.len() != i {
                return bad(format!("row {i} has {} entries, an explicit method needs {i}", row.len()));
            }
            for (j, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return bad(format!("a[{i}][{j}] = {v}"));
                }
                if *v != 0.0 {
                    nz.push((i, j, *v));
                }
            }
        }
        if c.iter().chain(&b).any(|v| !v.is_finite()) || (b.iter().sum::<f64>() - 1.0).abs() > 1e-12 {
            return bad("weights must be finite and sum to 1".into());
        }
        Ok(ExplicitRk { name: name.to_string(), c, a: nz, b, order })
    }

    /// The classic fourth-order method.
    pub fn rk4() -> ExplicitRk {
        ExplicitRk::new(
            "RK4",
            vec![0.0, 0.5, 0.5, 1.0],
            vec![vec![], vec![0.5], vec![0.0, 0.5], vec![0.0, 0.0, 1.0]],
            vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
            4,
        )
        .expect("a valid tableau")
    }
    /// Forward Euler (first order).
    pub fn euler() -> ExplicitRk {
        ExplicitRk::new("Euler", vec![0.0], vec![vec![]], vec![1.0], 1).expect("a valid tableau")
    }
    /// The explicit midpoint rule (second order).
    pub fn midpoint() -> ExplicitRk {
        ExplicitRk::new("midpoint", vec![0.0, 0.5], vec![vec![], vec![0.5]], vec![0.0, 1.0], 2)
            .expect("a valid tableau")
    }
    /// Heun's method (second order).
    pub fn heun() -> ExplicitRk {
        ExplicitRk::new("Heun", vec![0.0, 1.0], vec![vec![], vec![1.0]], vec![0.5, 0.5], 2).expect("a valid tableau")
    }
    /// Ralston's third-order method.
    pub fn ralston3() -> ExplicitRk {
        ExplicitRk::new(
            "Ralston3",
            vec![0.0, 0.5, 0.75],
            vec![vec![], vec![0.5], vec![0.0, 0.75]],
            vec![2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0],
            3,
        )
        .expect("a valid tableau")
    }

    /// The method's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of stages.
    pub fn stages(&self) -> usize {
        self.b.len()
    }
    /// Order of accuracy.
    pub fn order(&self) -> usize {
        self.order
    }

    /// One step of size `h` from `(t, x)` into `out`: each stage's state and the update in one pass over
    /// the components (no copies: on a four-state system a copy is a library call that costs as much as
    /// the arithmetic).
    #[inline]
    fn step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        h: f64,
        st: &mut Stages,
        out: &mut [f64],
    ) -> Result<(), Error> {
        let n = x.len();
        let s = self.b.len();
        let mut next = 0;
        for i in 0..s {
            let first = next;
            while next < self.a.len() && self.a[next].0 == i {
                next += 1;
            }
            let row = &self.a[first..next];
            let (done, rest) = st.k.split_at_mut(i * n);
            for e in 0..n {
                let mut acc = 0.0;
                for &(_, j, aij) in row {
                    acc += aij * done[j * n + e];
                }
                st.y[e] = x[e] + h * acc;
            }
            sys.rhs(t + self.c[i] * h, &st.y, &mut rest[..n])?;
        }
        for e in 0..n {
            let mut acc = 0.0;
            for (i, bi) in self.b.iter().enumerate() {
                acc += bi * st.k[i * n + e];
            }
            out[e] = x[e] + h * acc;
        }
        Ok(())
    }

    /// One step of a system of dimension `N` on arrays.
    #[inline(always)]
    fn step_fixed<S: OdeSystem + ?Sized, const N: usize>(
        &self,
        sys: &mut S,
        t: f64,
        x: &[f64; N],
        h: f64,
        k: &mut [[f64; N]; MAX_FIXED_STAGES],
        out: &mut [f64; N],
    ) -> Result<(), Error> {
        let mut next = 0;
        for i in 0..self.b.len() {
            let mut y = *x;
            while next < self.a.len() && self.a[next].0 == i {
                let (_, j, aij) = self.a[next];
                let ha = h * aij;
                for e in 0..N {
                    y[e] += ha * k[j][e];
                }
                next += 1;
            }
            sys.rhs(t + self.c[i] * h, &y, &mut k[i])?;
        }
        let mut o = *x;
        for (i, bi) in self.b.iter().enumerate() {
            let hb = h * bi;
            for e in 0..N {
                o[e] += hb * k[i][e];
            }
        }
        *out = o;
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn run_fixed<S: OdeSystem + ?Sized, const N: usize>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        h: f64,
        steps: usize,
        every: usize,
        mut traj: Trajectory,
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let mut x: [f64; N] = x0.try_into().expect("the dimension was checked");
        let mut xn = [0.0; N];
        let mut k = [[0.0; N]; MAX_FIXED_STAGES];
        traj.reserve(steps / every + 2);
        traj.push(t0, &x);
        for step in 0..steps {
            let t = t0 + h * step as f64;
            let t1 = t0 + h * (step + 1) as f64;
            if let Err(e) = self.step_fixed(sys, t, &x, t1 - t, &mut k, &mut xn) {
                return Err(fail(e, t, &x, traj));
            }
            if let Some(e) = non_finite(traj.state_names(), &xn) {
                return Err(fail(e, t, &x, traj));
            }
            if let Err(e) = sys.project(t1, &mut xn) {
                return Err(fail(e, t1, &xn, traj));
            }
            x = xn;
            if (step + 1) % every == 0 || step + 1 == steps {
                traj.push(t1, &x);
            }
        }
        traj.set_stop(Stop::Finished);
        Ok(traj)
    }

    /// Integrates `steps` steps of size `h` from `(t0, x0)`, recording as `output` asks and watching
    /// `events`; the trajectory's [`Trajectory::stop`] says how it ended.
    ///
    /// # Errors
    /// A [`SimulationFailure`] with the error (bad initial state or step, the system's own errors, a state
    /// that stops being finite), the time and state where it happened, and the trajectory before it.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        h: f64,
        steps: usize,
        output: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let names = sys.state_names();
        let mut traj = Trajectory::new(names);
        let n = sys.dim();
        let pre = check_initial(n, t0, x0)
            .and_then(|_| {
                if h.is_finite() && h != 0.0 {
                    Ok(())
                } else {
                    Err(Error::InvalidOption { what: format!("step size {h}") })
                }
            })
            .and_then(|_| output.check(t0, t0 + h * steps as f64));
        if let Err(e) = pre {
            return Err(refuse(e, t0, x0, n, traj));
        }
        // Small systems recording every k-th step with no events: states in fixed-size arrays, so the
        // stage loops unroll and nothing goes through a length-unknown copy (measured on the cart-pole:
        // 1.10 ms -> the hand-written loop's 0.75 ms for the 10 s run).
        let (every, times) = output.split();
        if events.is_empty() && every > 0 && self.b.len() <= MAX_FIXED_STAGES {
            macro_rules! fixed {
                ($($n:literal)*) => {
                    match n {
                        $($n => return self.run_fixed::<S, $n>(sys, t0, x0, h, steps, every, traj),)*
                        _ => {}
                    }
                };
            }
            fixed!(1 2 3 4 5 6 7 8);
        }
        let mut st = Stages { k: vec![0.0; n * self.b.len()], y: vec![0.0; n] };
        let (mut x, mut xn, mut part) = (x0.to_vec(), vec![0.0; n], vec![0.0; n]);
        traj.reserve(steps.checked_div(every).map(|k| k + 2).unwrap_or(times.len()));
        let mut next_time = output.record_start(&mut traj, t0, &x);
        let mut g_prev: Vec<f64> = events.iter_mut().map(|e| (e.g)(t0, &x)).collect();
        for step in 0..steps {
            let t = t0 + h * step as f64;
            let t1 = t0 + h * (step + 1) as f64;
            if let Err(e) = self.step(sys, t, &x, t1 - t, &mut st, &mut xn) {
                return Err(fail(e, t, &x, traj));
            }
            if let Some(e) = non_finite(traj.state_names(), &xn) {
                return Err(fail(e, t, &x, traj));
            }
            if let Err(e) = sys.project(t1, &mut xn) {
                return Err(fail(e, t1, &xn, traj));
            }
            // Events: a sign change over the step is located by bisection on partial steps from `t`.
            let mut hit: Option<(usize, f64)> = None;
            for (k, ev) in events.iter_mut().enumerate() {
                let g1 = (ev.g)(t1, &xn);
                if ev.crossed(g_prev[k], g1) {
                    let (mut lo, mut hi) = (0.0, t1 - t);
                    let g0 = g_prev[k];
                    while (hi - lo).abs() > ev.tolerance.max(f64::EPSILON * t1.abs()) {
                        let mid = 0.5 * (lo + hi);
                        if let Err(e) = self.step(sys, t, &x, mid, &mut st, &mut part) {
                            return Err(fail(e, t, &x, traj));
                        }
                        let gm = (ev.g)(t + mid, &part);
                        if ev.crossed(g0, gm) {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    if hit.is_none_or(|(_, s)| hi < s) {
                        hit = Some((k, hi));
                    }
                    traj.record_event(k, t + hi);
                }
                g_prev[k] = g1;
            }
            if let Some((k, s)) = hit
                && events[k].terminal
            {
                if let Err(e) = self.step(sys, t, &x, s, &mut st, &mut part) {
                    return Err(fail(e, t, &x, traj));
                }
                traj.retain_events_before(t + s);
                traj.push(t + s, &part);
                traj.set_stop(Stop::Event { index: k, t: t + s });
                return Ok(traj);
            }
            while next_time < times.len() && times[next_time] <= t1 && (t1 - t) > 0.0
                || next_time < times.len() && times[next_time] >= t1 && (t1 - t) < 0.0
            {
                let s = times[next_time] - t;
                if s == t1 - t {
                    traj.push(t1, &xn);
                } else {
                    if let Err(e) = self.step(sys, t, &x, s, &mut st, &mut part) {
                        return Err(fail(e, t, &x, traj));
                    }
                    traj.push(times[next_time], &part);
                }
                next_time += 1;
            }
            std::mem::swap(&mut x, &mut xn);
            if every > 0 && ((step + 1) % every == 0 || step + 1 == steps) {
                traj.push(t1, &x);
            }
        }
        traj.set_stop(Stop::Finished);
        Ok(traj)
    }
}
