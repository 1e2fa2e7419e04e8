//! Integrators of ordinary differential equations `x' = f(t, x)`: they know an [`OdeSystem`] and nothing
//! of mechanics.
//!
//! - [`ExplicitRk`]: fixed-step explicit Runge-Kutta methods given by their Butcher tableau ([`ExplicitRk::rk4`],
//!   Heun, the midpoint rule, Ralston, Euler), allocation-free per step.
//! - [`DormandPrince`]: the adaptive 5(4) pair with per-component tolerances, a PI step-size controller, a
//!   step limit and its free fourth-order dense output.
//! - [`Output`] and [`Event`]: record every k-th step or at given times; stop when a function of `t` and `x`
//!   crosses zero, located to a tolerance.
//! - [`Trajectory`]: times, states and named columns, with CSV out and back.
//!
//! A failed run returns a [`SimulationFailure`]: the typed error, the time and state where it happened, and
//! the trajectory computed up to there.
//!
//! ```
//! use symdyn::integrate::{ExplicitRk, FixedSteps, FnSystem, Output};
//! // x'' = -x from x = 1, x' = 0: x(t) = cos t.
//! let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
//!     dx[0] = x[1];
//!     dx[1] = -x[0];
//!     Ok(())
//! });
//! let traj = ExplicitRk::rk4().integrate(&mut sys, 0.0, &[1.0, 0.0], FixedSteps::new(1e-3, 1000), &Output::every(100), &mut [])?;
//! let (_, last) = traj.last().expect("a finished run has samples");
//! assert!((last[0] - 1f64.cos()).abs() < 1e-12);
//! # Ok::<(), Box<symdyn::integrate::SimulationFailure>>(())
//! ```

mod bdf;
mod dopri;
mod implicit;
mod observe;
mod radau;
mod rk;
mod trajectory;

pub use bdf::Bdf;
pub use dopri::{DormandPrince, Tolerance};
pub use implicit::ImplicitStats;
pub use observe::{Direction, Event, EventFn, Output, SimulationFailure, Stop};
pub use radau::Radau5;
pub use rk::{ExplicitRk, FixedSteps};
pub use trajectory::Trajectory;

use crate::Error;

/// A run's empty trajectory: the system's state names and units.
fn start_trajectory<S: OdeSystem + ?Sized>(sys: &S) -> Trajectory {
    let mut traj = Trajectory::new(sys.state_names());
    traj.set_state_units(sys.state_units());
    traj
}

/// Lets the system add its columns to a run's trajectory, finished or failed; a failure to add them
/// fails a finished run (with the trajectory as it was).
fn finish_run<S: OdeSystem + ?Sized>(
    sys: &mut S,
    run: Result<Trajectory, Box<SimulationFailure>>,
) -> Result<Trajectory, Box<SimulationFailure>> {
    match run {
        Ok(mut traj) => match sys.record_columns(&mut traj) {
            Ok(()) => Ok(traj),
            Err(error) => {
                let (t, state) = traj.last().map_or((f64::NAN, Vec::new()), |(t, x)| (t, x.to_vec()));
                Err(Box::new(SimulationFailure { error, t, state, trajectory: traj }))
            }
        },
        Err(mut failure) => {
            // The failure is what is reported; columns that cannot be added are left out.
            let _ = sys.record_columns(&mut failure.trajectory);
            Err(failure)
        }
    }
}

/// A system of ordinary differential equations `x' = f(t, x)` of fixed dimension.
pub trait OdeSystem {
    /// The dimension of `x`.
    fn dim(&self) -> usize;
    /// `f(t, x)` into `dx` (of length [`OdeSystem::dim`]).
    ///
    /// # Errors
    /// Whatever the system cannot evaluate (a singular mass matrix, a non-finite state, ...).
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Error>;
    /// Names of the state's components, for trajectories (`x0, x1, ...` unless the system knows better).
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }
    /// The Jacobian `df/dx` at `(t, x)` into `jac` (row-major, `dim` x `dim`), for the implicit
    /// integrators; returns whether it wrote one. The default writes none, and the integrator takes
    /// forward differences of [`OdeSystem::rhs`] instead.
    ///
    /// # Errors
    /// Whatever keeps the system from evaluating it.
    fn jacobian(&mut self, _t: f64, _x: &[f64], _jac: &mut [f64]) -> Result<bool, Error> {
        Ok(false)
    }
    /// The units of the state's components, where known (they label the trajectory's columns; `None`
    /// by default).
    fn state_units(&self) -> Vec<Option<String>> {
        vec![None; self.dim()]
    }
    /// Called once on a finished run's trajectory (and on a failed run's, up to the failure), to add
    /// the columns the system knows beside its state: a mechanical system's inputs. The default adds
    /// none.
    ///
    /// # Errors
    /// Whatever keeps the system from evaluating them.
    fn record_columns(&mut self, _traj: &mut Trajectory) -> Result<(), Error> {
        Ok(())
    }
    /// Called with each accepted step's new state: a system with invariants (constraints) may move `x`
    /// back onto them, returning whether it changed it. The default does nothing.
    ///
    /// # Errors
    /// Whatever keeps the system from projecting (a projection that does not converge).
    #[inline]
    fn project(&mut self, _t: f64, _x: &mut [f64]) -> Result<bool, Error> {
        Ok(false)
    }
}

/// A Jacobian `df/dx` as a closure: `jac(t, x, J)` writes `J` row-major.
pub type JacobianFn = Box<dyn FnMut(f64, &[f64], &mut [f64]) -> Result<(), Error>>;

/// An [`OdeSystem`] from a closure, with its Jacobian if one is given.
pub struct FnSystem<F> {
    dim: usize,
    f: F,
    names: Option<Vec<String>>,
    jac: Option<JacobianFn>,
}

impl<F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), Error>> FnSystem<F> {
    /// The system `x' = f(t, x)` of dimension `dim`.
    pub fn new(dim: usize, f: F) -> FnSystem<F> {
        FnSystem { dim, f, names: None, jac: None }
    }
    /// The same with its Jacobian `df/dx` (`jac(t, x, J)` writes `J` row-major, `dim` x `dim`), for
    /// the implicit integrators, which otherwise take forward differences.
    ///
    /// ```
    /// use symdyn::integrate::{FnSystem, Output, Radau5};
    /// let mut sys = FnSystem::new(1, |_t, y: &[f64], dy: &mut [f64]| { dy[0] = -50.0 * y[0] * y[0]; Ok(()) })
    ///     .with_jacobian(|_t, y: &[f64], j: &mut [f64]| { j[0] = -100.0 * y[0]; Ok(()) });
    /// let traj = Radau5::new(1e-9, 1e-12).integrate(&mut sys, 0.0, &[1.0], 1.0, &Output::at(&[1.0]), &mut [])?;
    /// assert!((traj.state(0).unwrap()[0] - 1.0 / 51.0).abs() < 1e-8);
    /// # Ok::<(), Box<symdyn::integrate::SimulationFailure>>(())
    /// ```
    pub fn with_jacobian(
        mut self,
        jac: impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), Error> + 'static,
    ) -> FnSystem<F> {
        self.jac = Some(Box::new(jac));
        self
    }
    /// The same with names for the state's components.
    pub fn with_names(mut self, names: &[&str]) -> FnSystem<F> {
        self.names = Some(names.iter().map(|s| s.to_string()).collect());
        self
    }
}

impl<F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), Error>> OdeSystem for FnSystem<F> {
    fn dim(&self) -> usize {
        self.dim
    }
    #[inline]
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Error> {
        (self.f)(t, x, dx)
    }
    fn state_names(&self) -> Vec<String> {
        match &self.names {
            Some(n) if n.len() == self.dim => n.clone(),
            _ => (0..self.dim).map(|i| format!("x{i}")).collect(),
        }
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<bool, Error> {
        match &mut self.jac {
            Some(j) => j(t, x, jac).map(|_| true),
            None => Ok(false),
        }
    }
}

/// Checks an initial state against a system's dimension.
pub(crate) fn check_initial(dim: usize, t0: f64, x0: &[f64]) -> Result<(), Error> {
    if x0.len() != dim {
        return Err(Error::LengthMismatch { what: "initial state", expected: dim, got: x0.len() });
    }
    if !t0.is_finite() {
        return Err(Error::NonFiniteValue { what: "t0", index: 0, value: t0 });
    }
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFiniteValue { what: "initial state", index: i, value: x0[i] });
    }
    Ok(())
}
