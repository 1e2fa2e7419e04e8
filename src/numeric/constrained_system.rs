//! A constrained state derivative as an [`OdeSystem`], with drift control: after every accepted step
//! the state is projected back onto the constraints, and the residuals along a trajectory are reported.

use super::constrained::{ConstrainedStateDerivative, ConstrainedWorkspace, Residuals};
use super::layout::Parameters;
use super::system::InputFn;
use crate::Error;
use crate::integrate::{OdeSystem, Trajectory};

/// How a simulation keeps a constrained state on its constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriftControl {
    /// None: the constraints hold only as well as the integrator keeps them (they drift).
    None,
    /// After each accepted step, Newton's method on the dependent coordinates to `max |h| <= tol`, then
    /// the dependent speeds solved exactly: residuals stay at `tol` and round-off over any run.
    Projection {
        /// The configuration residual the projection drives below.
        tol: f64,
    },
}

/// `x' = f(t, x, r(t, x), p)` of a [`ConstrainedStateDerivative`] for an integrator, with drift control
/// ([`DriftControl::Projection`] at `1e-12` unless chosen otherwise).
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::integrate::{ExplicitRk, Output};
/// use symdyn::numeric::{ConstrainedStateDerivative, ConstrainedSystem};
/// let fb = symdyn::models::four_bar();
/// let rhs = ConstrainedStateDerivative::new(&kane(&fb.model)?)?;
/// let p = rhs.layout().parameters_from(&fb.parameters())?;
/// let x0 = rhs.make_consistent(0.0, &fb.initial_guess(), &p)?;
/// let mut sys = ConstrainedSystem::new(&rhs, &p);
/// let traj = ExplicitRk::rk4().integrate(&mut sys, 0.0, &x0, 1e-3, 2000, &Output::every(100), &mut []).unwrap();
/// let worst = sys.residuals_along(&traj)?.iter().map(|r| r.max()).fold(0.0, f64::max);
/// assert!(worst < 1e-11);
/// # Ok::<(), symdyn::Error>(())
/// ```
pub struct ConstrainedSystem<'a> {
    rhs: &'a ConstrainedStateDerivative,
    params: &'a Parameters,
    ws: ConstrainedWorkspace,
    r: Vec<f64>,
    inputs: Option<InputFn<'a>>,
    drift: DriftControl,
    projections: usize,
}

impl<'a> ConstrainedSystem<'a> {
    /// The system with every input zero, projected after each step to `1e-12`.
    pub fn new(rhs: &'a ConstrainedStateDerivative, params: &'a Parameters) -> ConstrainedSystem<'a> {
        ConstrainedSystem {
            rhs,
            params,
            ws: rhs.workspace(),
            r: vec![0.0; rhs.layout().n_inputs()],
            inputs: None,
            drift: DriftControl::Projection { tol: 1e-12 },
            projections: 0,
        }
    }
    /// The same with inputs `r = f(t, x)` (in the layout's input order).
    pub fn with_inputs(mut self, f: impl FnMut(f64, &[f64], &mut [f64]) + 'a) -> ConstrainedSystem<'a> {
        self.inputs = Some(Box::new(f));
        self
    }
    /// The same with another drift control.
    pub fn with_drift_control(mut self, d: DriftControl) -> ConstrainedSystem<'a> {
        self.drift = d;
        self
    }
    /// Newton iterations spent projecting so far.
    pub fn projection_iterations(&self) -> usize {
        self.projections
    }
    /// The constraint residuals at every sample of a trajectory of this system.
    ///
    /// # Errors
    /// A trajectory of another dimension.
    pub fn residuals_along(&self, traj: &Trajectory) -> Result<Vec<Residuals>, Error> {
        let mut ws = self.rhs.workspace();
        traj.samples().map(|(t, x)| self.rhs.residuals_in(&mut ws, t, x, self.params)).collect()
    }
}

impl OdeSystem for ConstrainedSystem<'_> {
    fn dim(&self) -> usize {
        self.rhs.layout().n_states()
    }
    #[inline]
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Error> {
        if let Some(f) = &mut self.inputs {
            f(t, x, &mut self.r);
        }
        self.rhs.eval(&mut self.ws, t, x, &self.r, self.params, dx)
    }
    fn state_names(&self) -> Vec<String> {
        self.rhs.layout().state_names()
    }
    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, Error> {
        match self.drift {
            DriftControl::None => Ok(false),
            DriftControl::Projection { tol } => {
                self.projections += self.rhs.project(&mut self.ws, t, x, self.params, tol)?;
                Ok(true)
            }
        }
    }
}
