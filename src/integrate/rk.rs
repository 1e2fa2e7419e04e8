//! Fixed-step explicit Runge-Kutta methods from their Butcher tableau.

use super::observe::{Event, Output, Stop, bisect, check_events, fail, non_finite, refuse};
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

/// Rows reserved for a trajectory up front: enough for most runs, and never the whole of a run of
/// 10^12 steps (the trajectory grows as steps are taken).
fn reservation(rows: usize) -> usize {
    rows.saturating_add(2).min(1 << 16)
}

/// Refuses a step that the times of the run cannot resolve: at `t0 = 1e17` a step of 1 leaves `t`
/// unchanged, so samples would repeat times while the state moved on. The spacing of doubles at the
/// run's largest time must be at most a thousandth of the step (samples then keep distinct times,
/// each within half a thousandth of a step of the exact one).
fn time_resolution(t0: f64, h: f64, steps: usize) -> Result<(), Error> {
    let t_end = t0 + h * steps as f64;
    let biggest = t0.abs().max(t_end.abs());
    let spacing = biggest * f64::EPSILON;
    if !t_end.is_finite() || spacing > 1e-3 * h.abs() {
        return Err(Error::InvalidOption {
            what: format!(
                "step size {h} from t0 = {t0} over {steps} steps: times near {biggest:e} are spaced {spacing:e} apart, \
                 too coarse to resolve the step (shift the time origin)"
            ),
        });
    }
    Ok(())
}

/// The highest claimed order whose conditions [`ExplicitRk::new`] verifies (1,205 rooted trees).
const MAX_CHECKED_ORDER: usize = 10;

/// The first order condition of a tableau that fails, up to `order`: for every rooted tree `τ` with
/// at most `order` nodes, `bᵀ Φ(τ) = 1/γ(τ)`, where `Φ(leaf) = 1`, `Φ([τ₁..τₘ]) = Π (A Φ(τⱼ))`
/// elementwise, and `γ(τ) = |τ| Π γ(τⱼ)` (Butcher's conditions). Trees are built order by order as
/// multisets of smaller ones. Returns the order and the tree in bracket notation.
fn first_failed_order_condition(a: &[Vec<f64>], b: &[f64], order: usize) -> Option<(usize, String)> {
    struct Tree {
        size: usize,
        phi: Vec<f64>,
        gamma: f64,
        text: String,
    }
    let s = b.len();
    let a_times = |v: &[f64]| -> Vec<f64> { (0..s).map(|i| a[i].iter().zip(v).map(|(x, y)| x * y).sum()).collect() };
    let mut trees: Vec<Tree> = vec![Tree { size: 1, phi: vec![1.0; s], gamma: 1.0, text: "•".into() }];
    let mut a_phi: Vec<Vec<f64>> = vec![a_times(&trees[0].phi)];
    let check = |t: &Tree| {
        let lhs: f64 = b.iter().zip(&t.phi).map(|(x, y)| x * y).sum();
        (lhs - 1.0 / t.gamma).abs() <= 1e-10 * (1.0 + 1.0 / t.gamma)
    };
    if !check(&trees[0]) {
        return Some((1, trees[0].text.clone()));
    }
    for size in 2..=order {
        // Children multisets: non-increasing tree indices whose sizes sum to size - 1.
        let mut found: Vec<Tree> = Vec::new();
        let mut stack: Vec<(Vec<usize>, usize)> = vec![(Vec::new(), 0)];
        while let Some((kids, total)) = stack.pop() {
            if total == size - 1 {
                let mut phi = vec![1.0; s];
                let mut gamma = size as f64;
                for &k in &kids {
                    for i in 0..s {
                        phi[i] *= a_phi[k][i];
                    }
                    gamma *= trees[k].gamma;
                }
                let text = format!("[{}]", kids.iter().map(|&k| trees[k].text.as_str()).collect::<Vec<_>>().join(","));
                found.push(Tree { size, phi, gamma, text });
                continue;
            }
            let max_index = kids.last().copied().unwrap_or(trees.len() - 1);
            for k in 0..=max_index {
                if total + trees[k].size < size {
                    let mut next = kids.clone();
                    next.push(k);
                    stack.push((next, total + trees[k].size));
                }
            }
        }
        if let Some(t) = found.iter().find(|t| !check(t)) {
            return Some((size, t.text.clone()));
        }
        for t in found {
            a_phi.push(a_times(&t.phi));
            trees.push(t);
        }
    }
    None
}

/// The most stages of a method the fixed-size path takes.
const MAX_FIXED_STAGES: usize = 8;

/// Scratch for one integration: the stages and two states.
struct Stages {
    k: Vec<f64>,
    y: Vec<f64>,
}

/// `n` steps of size `h`: what a fixed-step method is asked to take.
///
/// ```
/// use symdyn::integrate::FixedSteps;
/// let s = FixedSteps::new(1e-3, 1000);
/// assert_eq!((s.h, s.n), (1e-3, 1000));
/// assert_eq!(FixedSteps::covering(1.0, 1e-3), FixedSteps::new(1.0 / 1000.0, 1000));
/// ```
///
/// A step size where Dormand-Prince wants its final time does not compile (nor the other way round):
///
/// ```compile_fail
/// use symdyn::integrate::{DormandPrince, FixedSteps, FnSystem, Output};
/// let mut sys = FnSystem::new(1, |_t, x: &[f64], dx: &mut [f64]| {
///     dx[0] = -x[0];
///     Ok(())
/// });
/// let _ = DormandPrince::default().integrate(&mut sys, 0.0, &[1.0], FixedSteps::new(1e-3, 1000), &Output::every(1), &mut []);
/// ```
///
/// ```compile_fail
/// use symdyn::integrate::{ExplicitRk, FnSystem, Output};
/// let mut sys = FnSystem::new(1, |_t, x: &[f64], dx: &mut [f64]| {
///     dx[0] = -x[0];
///     Ok(())
/// });
/// let _ = ExplicitRk::rk4().integrate(&mut sys, 0.0, &[1.0], 1.0, &Output::every(1), &mut []);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedSteps {
    /// The step size (negative to integrate backwards).
    pub h: f64,
    /// How many steps.
    pub n: usize,
}

impl FixedSteps {
    /// `n` steps of size `h`.
    pub fn new(h: f64, n: usize) -> FixedSteps {
        FixedSteps { h, n }
    }
    /// Steps of size at most `max_h` (in magnitude) that end exactly at `duration`: `ceil(duration /
    /// max_h)` of them. A duration or step that is not finite or not positive gives zero steps of
    /// size NaN, which [`ExplicitRk::integrate`] refuses with its error.
    pub fn covering(duration: f64, max_h: f64) -> FixedSteps {
        let k = (duration / max_h).ceil();
        if !(duration > 0.0 && max_h > 0.0 && k.is_finite() && k >= 1.0 && k <= usize::MAX as f64) {
            return FixedSteps { h: f64::NAN, n: 0 };
        }
        FixedSteps { h: duration / k, n: k as usize }
    }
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
        // Each node is its row's sum (the stages are then evaluated at the times they approximate).
        for (i, row) in a.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            if (sum - c[i]).abs() > 1e-12 * (1.0 + c[i].abs()) {
                return bad(format!("c[{i}] = {} but row {i} of A sums to {sum}", c[i]));
            }
        }
        if order == 0 || order > MAX_CHECKED_ORDER {
            return bad(format!("claimed order {order} (orders 1 to {MAX_CHECKED_ORDER} are checked)"));
        }
        if let Some((p, tree)) = first_failed_order_condition(&a, &b, order) {
            return bad(format!("claimed order {order}, but the order-{p} condition of tree {tree} fails"));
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
        traj.reserve(reservation(steps / every));
        traj.record(t0, &x);
        for step in 0..steps {
            let t = t0 + h * step as f64;
            let t1 = t0 + h * (step + 1) as f64;
            if let Err(e) = self.step_fixed(sys, t, &x, h, &mut k, &mut xn) {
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
                traj.record(t1, &x);
            }
        }
        traj.set_stop(Stop::Finished);
        Ok(traj)
    }

    /// Integrates `steps.n` steps of size `steps.h` from `(t0, x0)`, recording as `output` asks and
    /// watching `events`; the trajectory's [`Trajectory::stop`] says how it ended.
    ///
    /// The steps are a [`FixedSteps`], not two numbers, so that this call and
    /// [`crate::integrate::DormandPrince::integrate`] (whose fourth argument is the final time) cannot
    /// be mistaken for one another.
    ///
    /// # Errors
    /// A [`SimulationFailure`] with the error (bad initial state or step, the system's own errors, a state
    /// that stops being finite), the time and state where it happened, and the trajectory before it.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        steps: FixedSteps,
        output: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let run = self.integrate_states(sys, t0, x0, steps, output, events);
        super::finish_run(sys, run)
    }

    fn integrate_states<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        x0: &[f64],
        steps: FixedSteps,
        output: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let FixedSteps { h, n: steps } = steps;
        let mut traj = super::start_trajectory(sys);
        let n = sys.dim();
        let pre = check_initial(n, t0, x0)
            .and_then(|_| {
                if h.is_finite() && h != 0.0 {
                    Ok(())
                } else {
                    Err(Error::InvalidOption { what: format!("step size {h}") })
                }
            })
            .and_then(|_| time_resolution(t0, h, steps))
            .and_then(|_| output.check(t0, t0 + h * steps as f64))
            .and_then(|_| check_events(events));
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
        traj.reserve(reservation(steps.checked_div(every).unwrap_or(times.len())));
        let mut next_time = output.record_start(&mut traj, t0, &x);
        let mut g_prev: Vec<f64> = events.iter_mut().map(|e| (e.g)(t0, &x)).collect();
        for step in 0..steps {
            let t = t0 + h * step as f64;
            let t1 = t0 + h * (step + 1) as f64;
            if let Err(e) = self.step(sys, t, &x, h, &mut st, &mut xn) {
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
                    let g0 = g_prev[k];
                    let tol = ev.tolerance.max(f64::EPSILON * t1.abs());
                    let located = bisect(
                        0.0,
                        h,
                        |lo, hi| (hi - lo).abs() > tol,
                        |mid| {
                            self.step(sys, t, &x, mid, &mut st, &mut part)?;
                            let gm = (ev.g)(t + mid, &part);
                            Ok(ev.crossed(g0, gm))
                        },
                    );
                    let hi = match located {
                        Ok(hi) => hi,
                        Err(e) => return Err(fail(e, t, &x, traj)),
                    };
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
                traj.record(t + s, &part);
                traj.set_stop(Stop::Event { index: k, t: t + s });
                return Ok(traj);
            }
            while next_time < times.len() && times[next_time] <= t1 && h > 0.0
                || next_time < times.len() && times[next_time] >= t1 && h < 0.0
            {
                let s = times[next_time] - t;
                if times[next_time] == t1 {
                    traj.record(t1, &xn);
                } else {
                    if let Err(e) = self.step(sys, t, &x, s, &mut st, &mut part) {
                        return Err(fail(e, t, &x, traj));
                    }
                    traj.record(times[next_time], &part);
                }
                next_time += 1;
            }
            std::mem::swap(&mut x, &mut xn);
            if every > 0 && ((step + 1) % every == 0 || step + 1 == steps) {
                traj.record(t1, &x);
            }
        }
        traj.set_stop(Stop::Finished);
        Ok(traj)
    }
}
