//! What a run records and what stops it: output requests, events, and the failure that keeps the
//! trajectory computed before it.

use super::trajectory::Trajectory;
use crate::Error;

/// Which samples a run records.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// The initial state, every `k`-th step, and the final state.
    Every(usize),
    /// The states at exactly these times (sorted, within the run), computed by partial steps (fixed-step
    /// methods) or the dense output (adaptive ones).
    Times(Vec<f64>),
}

impl Output {
    /// Every `k`-th step (`k = 0` is taken as 1).
    pub fn every(k: usize) -> Output {
        Output::Every(k.max(1))
    }
    /// At the given times.
    pub fn at(times: &[f64]) -> Output {
        Output::Times(times.to_vec())
    }
    pub(crate) fn check(&self, t0: f64, t1: f64) -> Result<(), Error> {
        if let Output::Times(ts) = self {
            let (lo, hi) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
            for (i, t) in ts.iter().enumerate() {
                if !t.is_finite() || *t < lo || *t > hi || (i > 0 && (*t - ts[i - 1]) * (t1 - t0) < 0.0) {
                    return Err(Error::InvalidOption {
                        what: format!("output time {t} (times must be sorted and within [{t0}, {t1}])"),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Which zero crossings of an event function count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either way.
    Both,
}

/// An event function `g(t, x)`.
pub type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;

/// An event: a function `g(t, x)` whose zero crossing is located (to `tolerance` in time) and recorded,
/// and, when `terminal`, stops the run there; when `restart`, the adaptive methods cut their step at
/// the crossing and start afresh from it.
pub struct Event<'a> {
    /// The event function.
    pub g: EventFn<'a>,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether the run stops at the first crossing.
    pub terminal: bool,
    /// Whether an adaptive method steps exactly onto each crossing and restarts there (its step
    /// history dropped), so that no step straddles the discontinuity the crossing marks.
    pub restart: bool,
    /// Time tolerance of the location.
    pub tolerance: f64,
}

impl<'a> Event<'a> {
    /// A terminal event on any crossing of `g`, located to 1e-12 s.
    pub fn stop_when(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Event<'a> {
        Event { g: Box::new(g), direction: Direction::Both, terminal: true, restart: false, tolerance: 1e-12 }
    }
    /// A recorded, non-terminal event on any crossing of `g`.
    pub fn record_when(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Event<'a> {
        Event { g: Box::new(g), direction: Direction::Both, terminal: false, restart: false, tolerance: 1e-12 }
    }
    /// A recorded event on any crossing of `g` that the adaptive methods step exactly onto, restarting
    /// there: for the onsets and releases of contacts and joint limits ([`crate::system::System::gaps`]),
    /// where the forces change law. A fixed-step method records it only.
    ///
    /// ```
    /// use symdyn::integrate::{DormandPrince, Event, FnSystem, Output};
    /// // A ball on a stiff floor: x'' = -g, plus 1e6 (-x) below x = 0.
    /// let mut ball = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
    ///     dx[0] = x[1];
    ///     dx[1] = -9.81 + 1e6 * (-x[0]).max(0.0);
    ///     Ok(())
    /// });
    /// let mut floor = [Event::step_onto(|_t, x: &[f64]| x[0])];
    /// let traj = DormandPrince::new(1e-9, 1e-12).integrate(&mut ball, 0.0, &[1.0, 0.0], 1.0, &Output::every(1), &mut floor)?;
    /// // It lands at t = sqrt(2 / g), and a sample sits exactly there.
    /// let landing = traj.events()[0].1;
    /// assert!((landing - (2.0f64 / 9.81).sqrt()).abs() < 1e-9);
    /// assert!(traj.samples().any(|(t, _)| t == landing));
    /// # Ok::<(), Box<symdyn::integrate::SimulationFailure>>(())
    /// ```
    pub fn step_onto(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Event<'a> {
        Event { g: Box::new(g), direction: Direction::Both, terminal: false, restart: true, tolerance: 1e-12 }
    }
    /// The same with a direction.
    pub fn direction(mut self, d: Direction) -> Event<'a> {
        self.direction = d;
        self
    }
    /// A tolerance that bisection can work to: finite and not negative (zero asks for the time to the
    /// resolution of the numbers).
    pub(crate) fn check(&self, index: usize) -> Result<(), Error> {
        if self.tolerance.is_finite() && self.tolerance >= 0.0 {
            Ok(())
        } else {
            Err(Error::InvalidOption {
                what: format!("event {index}: tolerance {} (must be finite and not negative)", self.tolerance),
            })
        }
    }

    pub(crate) fn crossed(&self, before: f64, after: f64) -> bool {
        match self.direction {
            Direction::Rising => before < 0.0 && after >= 0.0,
            Direction::Falling => before > 0.0 && after <= 0.0,
            Direction::Both => (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0),
        }
    }
}

impl std::fmt::Debug for Event<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Event({:?}, terminal: {}, restart: {}, tolerance: {})",
            self.direction, self.terminal, self.restart, self.tolerance
        )
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// It reached its final time.
    Finished,
    /// Terminal event `index` fired at time `t`.
    Event {
        /// Index of the event in the list given.
        index: usize,
        /// The located time.
        t: f64,
    },
}

/// A run that failed: the error, where it happened, and everything computed before.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationFailure {
    /// What went wrong.
    pub error: Error,
    /// The time of the last good state.
    pub t: f64,
    /// The last good state.
    pub state: Vec<f64>,
    /// The trajectory up to that point (the last good state included).
    pub trajectory: Trajectory,
}

impl std::fmt::Display for SimulationFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names = self.trajectory.state_names();
        let pairs: Vec<String> = names.iter().zip(&self.state).map(|(n, v)| format!("{n}={v}")).collect();
        write!(f, "simulation failed at t = {} from [{}]: {}", self.t, pairs.join(", "), self.error)
    }
}

impl std::error::Error for SimulationFailure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

impl Output {
    /// `(every, times)`: the step stride (0 when output is at given times) and the times.
    pub(crate) fn split(&self) -> (usize, &[f64]) {
        match self {
            Output::Every(k) => ((*k).max(1), &[][..]),
            Output::Times(ts) => (0, &ts[..]),
        }
    }

    /// Records the initial sample(s) this output asks for; returns the index of the next requested time.
    pub(crate) fn record_start(&self, traj: &mut Trajectory, t0: f64, x0: &[f64]) -> usize {
        let (every, times) = self.split();
        if every > 0 {
            traj.record(t0, x0);
        }
        let mut next = 0;
        while next < times.len() && times[next] == t0 {
            traj.record(t0, x0);
            next += 1;
        }
        next
    }
}

/// The failure of a run refused before its first step (bad settings or initial state).
pub(crate) fn refuse(error: Error, t0: f64, x0: &[f64], n: usize, trajectory: Trajectory) -> Box<SimulationFailure> {
    let state = if x0.len() == n { x0.to_vec() } else { vec![f64::NAN; n] };
    Box::new(SimulationFailure { error, t: t0, state, trajectory })
}

/// Checks every event's settings.
pub(crate) fn check_events(events: &[Event<'_>]) -> Result<(), Error> {
    events.iter().enumerate().try_for_each(|(i, e)| e.check(i))
}

/// Bisects `[lo, hi]` (a sign change of `crossed_at` between them) until it is narrower than `width`
/// or the midpoint no longer differs from an end (the resolution of the numbers): always finite, even
/// for a zero tolerance at t = 0. Returns the upper end, the first point known to be past the crossing.
pub(crate) fn bisect(
    mut lo: f64,
    mut hi: f64,
    width: impl Fn(f64, f64) -> bool,
    mut crossed_at: impl FnMut(f64) -> Result<bool, Error>,
) -> Result<f64, Error> {
    // 2100 halvings take any pair of doubles to adjacent ones; the midpoint test stops sooner.
    for _ in 0..2100 {
        let mid = 0.5 * (lo + hi);
        if !width(lo, hi) || mid <= lo.min(hi) || mid >= lo.max(hi) {
            break;
        }
        if crossed_at(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// How an adaptive step ended for its observers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Served {
    /// Nothing cut it.
    Through,
    /// A terminal event stopped the run.
    Stopped,
    /// A restarting event cut it at `t`; the state there is in the `dense` buffer, already recorded.
    Restart(f64),
}

/// What an adaptive step from `t` to `t + h` (new state `xn`) owes its observers, from its dense output
/// `interp(theta, out)` (`theta` in `[0, 1]`): each event that crossed is located on it and recorded;
/// the requested output times up to the earliest terminal or restarting crossing are recorded; and at
/// that crossing, if there is one, the step is cut: its state recorded, later events dropped, and
/// either the run stopped or the event functions' last values taken there for the restart.
#[allow(clippy::too_many_arguments)]
pub(crate) fn serve_step(
    traj: &mut Trajectory,
    events: &mut [Event<'_>],
    g_prev: &mut [f64],
    times: &[f64],
    next_time: &mut usize,
    (t, h): (f64, f64),
    xn: &[f64],
    dense: &mut [f64],
    interp: &dyn Fn(f64, &mut [f64]),
) -> Served {
    let tn = t + h;
    // The event functions' values at the step's start, for a restart (no allocation without events).
    let starts: Vec<f64> = if events.iter().any(|e| e.restart) { g_prev.to_vec() } else { Vec::new() };
    // The earliest cutting crossing: its event, time, place in the step (the dense output is taken
    // there again, not at (te - t) / h, which rounds to a point that may lie before the crossing),
    // and whether it stops the run.
    let mut cut_at: Option<(usize, f64, f64, bool)> = None;
    for (ke, ev) in events.iter_mut().enumerate() {
        let g1 = (ev.g)(tn, xn);
        if ev.crossed(g_prev[ke], g1) {
            let g0 = g_prev[ke];
            let tol = ev.tolerance.max(f64::EPSILON * tn.abs());
            let hi = bisect(
                0.0,
                1.0,
                |lo, hi| (hi - lo) * h > tol,
                |mid| {
                    interp(mid, dense);
                    let gm = (ev.g)(t + mid * h, dense);
                    Ok(ev.crossed(g0, gm))
                },
            )
            .unwrap_or(1.0);
            let te = t + hi * h;
            traj.record_event(ke, te);
            // The earliest terminal or restarting crossing cuts the step (a recorded one before it
            // does not).
            if (ev.terminal || ev.restart) && cut_at.is_none_or(|(_, s, _, _)| te < s) {
                cut_at = Some((ke, te, hi, ev.terminal));
            }
        }
        g_prev[ke] = g1;
    }
    let horizon = cut_at.map(|(_, te, _, _)| te).unwrap_or(tn);
    while *next_time < times.len() && times[*next_time] <= horizon {
        let tt = times[*next_time];
        if tt == tn {
            traj.record(tn, xn);
        } else {
            interp((tt - t) / h, dense);
            traj.record(tt, dense);
        }
        *next_time += 1;
    }
    let Some((ke, te, theta, terminal)) = cut_at else { return Served::Through };
    interp(theta, dense);
    traj.retain_events_before(te);
    if traj.last().map(|(tl, _)| tl) != Some(te) {
        traj.record(te, dense);
    }
    if terminal {
        traj.set_stop(Stop::Event { index: ke, t: te });
        return Served::Stopped;
    }
    // The run goes on from te: each event's last value is its value there. One that is exactly zero
    // there (the cutting event's function, or another event on the same function, as onset and
    // release are) is put just past zero on the side away from its value at the step's start, so
    // that its next crossing counts.
    for (k, ev) in events.iter_mut().enumerate() {
        let g = (ev.g)(te, dense);
        g_prev[k] = if g == 0.0 && starts[k] != 0.0 { -starts[k].signum() * f64::MIN_POSITIVE } else { g };
    }
    Served::Restart(te)
}

/// A step that left the finite numbers: the error naming the first such component.
pub(crate) fn non_finite(names: &[String], xn: &[f64]) -> Option<Error> {
    let i = xn.iter().position(|v| !v.is_finite())?;
    Some(Error::NonFiniteState { name: names[i].clone(), value: xn[i] })
}

/// Builds the boxed failure, recording the last good state in the trajectory if it is not there yet.
pub(crate) fn fail(error: Error, t: f64, x: &[f64], mut trajectory: Trajectory) -> Box<SimulationFailure> {
    if trajectory.last().map(|(tl, _)| tl) != Some(t) {
        trajectory.record(t, x);
    }
    Box::new(SimulationFailure { error, t, state: x.to_vec(), trajectory })
}
