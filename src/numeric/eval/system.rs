//! A compiled state derivative as an [`OdeSystem`], with inputs given as functions of time and state,
//! and the model's energy compiled beside it for trajectories.

use super::constrained::Residuals;
use super::layout::{Layout, Parameters};
use super::rhs::{RhsWorkspace, StateDerivative};
use crate::Error;
use crate::dynamics::Model;
use crate::integrate::{OdeSystem, Trajectory};
use crate::numeric::compile::tape::{Tape, Workspace};

/// Inputs as a function of time and state: `r = inputs(t, x)`, written into `r`.
pub type InputFn<'a> = Box<dyn FnMut(f64, &[f64], &mut [f64]) + 'a>;

/// How a simulation keeps a constrained state on its constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriftControl {
    /// None: the constraints hold only as well as the integrator keeps them (they drift). Unit
    /// quaternions are still put back to unit norm.
    None,
    /// After each accepted step, Newton's method on the dependent coordinates to `max |h| <= tol`, then
    /// the dependent speeds solved exactly: residuals stay at `tol` and round-off over any run.
    Projection {
        /// The configuration residual the projection drives below.
        tol: f64,
    },
}

/// `x' = f(t, x, r(t, x), p)` for an integrator: a [`StateDerivative`] with bound parameters and inputs,
/// and for a constrained system drift control ([`DriftControl::Projection`] at `1e-12` unless chosen
/// otherwise). After each accepted step the state's unit quaternions are put back to unit norm and, with
/// constraints, the state is projected back onto them.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
/// use symdyn::numeric::{MechanicalSystem, StateDerivative};
/// let cp = symdyn::models::cart_pole();
/// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
/// let p = rhs.layout().parameters_from(&cp.parameters())?;
/// // Feedback F_c = -K x on the cart-pole (gains for illustration only).
/// let mut sys = MechanicalSystem::new(&rhs, &p).with_inputs(|_t, x, r| r[0] = 2.0 * x[0] + 120.0 * x[1] + 4.0 * x[2] + 20.0 * x[3]);
/// let traj = ExplicitRk::rk4().integrate(&mut sys, 0.0, &[0.0, 0.1, 0.0, 0.0], FixedSteps::new(1e-3, 1000), &Output::every(10), &mut []).unwrap();
/// assert_eq!(traj.state_names(), ["x", "theta", "x'", "theta'"]);
///
/// // A closed loop: the same type, the state kept on the constraints.
/// let fb = symdyn::models::four_bar();
/// let rhs = StateDerivative::new(&kane(&fb.model)?)?;
/// let p = rhs.layout().parameters_from(&fb.parameters())?;
/// let x0 = rhs.make_consistent(0.0, &fb.initial_guess(), &p)?;
/// let mut sys = MechanicalSystem::new(&rhs, &p);
/// let traj = ExplicitRk::rk4().integrate(&mut sys, 0.0, &x0, FixedSteps::new(1e-3, 2000), &Output::every(100), &mut []).unwrap();
/// let worst = sys.residuals_along(&traj)?.iter().map(|r| r.max()).fold(0.0, f64::max);
/// assert!(worst < 1e-11);
/// # Ok::<(), symdyn::Error>(())
/// ```
pub struct MechanicalSystem<'a> {
    rhs: &'a StateDerivative,
    params: &'a Parameters,
    ws: RhsWorkspace,
    r: Vec<f64>,
    inputs: Option<InputFn<'a>>,
    drift: DriftControl,
    projections: usize,
    /// For the implicit integrators' Jacobians, made on first use.
    jacobians: Option<JacobianScratch<'a>>,
    /// Whether `x'` comes from the fused tape (an unconstrained system with parameters of its layout).
    use_fused: bool,
    /// The fused tape's workspace and buffers (made on first use).
    fused: Option<FusedScratch<'a>>,
}

/// The fused tape (`x'` with `M`'s `L D Lᵀ` unrolled, then its pivots) and its buffers: a quarter of
/// the interpreter's time on a chain of twenty masses, whose mass matrix folds away.
struct FusedScratch<'a> {
    tape: &'a Tape,
    ws: Workspace<f64>,
    input: Vec<f64>,
    out: Vec<f64>,
}

struct JacobianScratch<'a> {
    lin: crate::numeric::Linearizer<'a>,
    jr: Vec<f64>,
    r0: Vec<f64>,
    r1: Vec<f64>,
    x1: Vec<f64>,
}

impl<'a> MechanicalSystem<'a> {
    /// The system with every input zero (projected after each step to `1e-12` when constrained).
    pub fn new(rhs: &'a StateDerivative, params: &'a Parameters) -> MechanicalSystem<'a> {
        MechanicalSystem {
            rhs,
            params,
            ws: rhs.workspace(),
            r: vec![0.0; rhs.layout().n_inputs()],
            inputs: None,
            drift: DriftControl::Projection { tol: 1e-12 },
            projections: 0,
            jacobians: None,
            use_fused: rhs.prefers_fused() && params.check(rhs.layout()).is_ok(),
            fused: None,
        }
    }
    /// The same with inputs `r = f(t, x)` (in the layout's input order).
    pub fn with_inputs(mut self, f: impl FnMut(f64, &[f64], &mut [f64]) + 'a) -> MechanicalSystem<'a> {
        self.inputs = Some(Box::new(f));
        self
    }
    /// The same with another drift control (it matters only for a constrained system).
    pub fn with_drift_control(mut self, d: DriftControl) -> MechanicalSystem<'a> {
        self.drift = d;
        self
    }
    /// The inputs at `(t, x)`.
    pub fn inputs_at(&mut self, t: f64, x: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; self.r.len()];
        if let Some(f) = &mut self.inputs {
            f(t, x, &mut r);
        }
        r
    }
    /// Newton iterations spent projecting so far.
    pub fn projection_iterations(&self) -> usize {
        self.projections
    }
    /// The constraint residuals at every sample of a trajectory of this system (zero without
    /// constraints).
    ///
    /// # Errors
    /// A trajectory of another dimension.
    pub fn residuals_along(&self, traj: &Trajectory) -> Result<Vec<Residuals>, Error> {
        let mut ws = self.rhs.workspace();
        traj.samples().map(|(t, x)| self.rhs.residuals_in(&mut ws, t, x, self.params)).collect()
    }
}

impl OdeSystem for MechanicalSystem<'_> {
    fn dim(&self) -> usize {
        self.rhs.layout().n_states()
    }
    #[inline]
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Error> {
        if let Some(f) = &mut self.inputs {
            f(t, x, &mut self.r);
        }
        if self.use_fused && dx.len() == x.len() && x.len() == self.rhs.layout().n_states() && t.is_finite() {
            let (rhs, params) = (self.rhs, self.params);
            let f = self.fused.get_or_insert_with(|| {
                let tape = rhs.fused_for_interpreter();
                let mut input = vec![0.0; tape.n_inputs()];
                let (ns, nr) = (rhs.layout().n_states(), rhs.layout().n_inputs());
                let pv = params.values();
                input[ns + nr..ns + nr + pv.len()].copy_from_slice(pv);
                FusedScratch { tape, ws: tape.workspace(), input, out: vec![0.0; tape.n_outputs()] }
            });
            let ns = x.len();
            let nr = self.r.len();
            f.input[..ns].copy_from_slice(x);
            f.input[ns..ns + nr].copy_from_slice(&self.r);
            let last = f.input.len() - 1;
            f.input[last] = t;
            // Where the pivots or the result fail (a singular or ill-conditioned mass matrix, a
            // non-finite state), the checked path below gives the pivoted solve or the typed error.
            if x.iter().all(|v| v.is_finite())
                && f.tape.eval(&mut f.ws, &f.input, &mut f.out).is_ok()
                && f.out[..ns].iter().all(|v| v.is_finite())
                && self.rhs.check_pivots(&f.out[ns..], x).is_ok()
            {
                dx.copy_from_slice(&f.out[..ns]);
                return Ok(());
            }
        }
        self.rhs.eval(&mut self.ws, t, x, &self.r, self.params, dx)
    }
    fn state_names(&self) -> Vec<String> {
        self.rhs.layout().state_names()
    }
    fn state_units(&self) -> Vec<Option<String>> {
        self.rhs.layout().state_units()
    }
    /// Exact `dx'/dx` from the compiled tape (dual numbers), for an unconstrained system; with an
    /// input function of the state, `dx'/dr dr/dx` is added, `dr/dx` by forward differences of that
    /// function (what it is, symdyn cannot see). A constrained system writes none (the integrator
    /// takes differences).
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<bool, Error> {
        if self.rhs.is_constrained() {
            return Ok(false);
        }
        let (ns, nr) = (self.rhs.layout().n_states(), self.rhs.layout().n_inputs());
        let rhs = self.rhs;
        let scratch = self.jacobians.get_or_insert_with(|| JacobianScratch {
            lin: crate::numeric::Linearizer::new(rhs),
            jr: vec![0.0; ns * nr],
            r0: vec![0.0; nr],
            r1: vec![0.0; nr],
            x1: vec![0.0; ns],
        });
        scratch.r0.iter_mut().for_each(|v| *v = 0.0);
        if let Some(f) = &mut self.inputs {
            f(t, x, &mut scratch.r0);
        }
        scratch.lin.jacobians_into(t, x, &scratch.r0, self.params, jac, &mut scratch.jr)?;
        if let (Some(f), true) = (&mut self.inputs, nr > 0) {
            scratch.x1.copy_from_slice(x);
            for j in 0..ns {
                let d = (f64::EPSILON.sqrt() * x[j].abs().max(1.0)).max(1e-10);
                scratch.x1[j] = x[j] + d;
                f(t, &scratch.x1, &mut scratch.r1);
                scratch.x1[j] = x[j];
                for k in 0..nr {
                    let drdx = (scratch.r1[k] - scratch.r0[k]) / d;
                    if drdx != 0.0 {
                        for i in 0..ns {
                            jac[i * ns + j] += scratch.jr[i * nr + k] * drdx;
                        }
                    }
                }
            }
        }
        Ok(true)
    }
    /// The inputs, one column each under its name and unit, evaluated again at every recorded sample
    /// (so an input function that keeps its own state sees those calls too). A column whose name is
    /// taken already is left out.
    fn record_columns(&mut self, traj: &mut Trajectory) -> Result<(), Error> {
        let layout = self.rhs.layout();
        let (names, units) = (layout.input_names(), layout.input_units());
        if names.is_empty() {
            return Ok(());
        }
        let mut columns = vec![Vec::with_capacity(traj.len()); names.len()];
        let mut r = vec![0.0; names.len()];
        for (t, x) in traj.samples() {
            if let Some(f) = &mut self.inputs {
                f(t, x, &mut r);
            }
            for (c, v) in columns.iter_mut().zip(&r) {
                c.push(*v);
            }
        }
        let taken = traj.column_names();
        for ((name, unit), values) in names.iter().zip(units).zip(columns) {
            if taken.contains(name) {
                continue;
            }
            traj.add_column(name, values)?;
            if let Some(u) = unit {
                traj.set_unit(name, &u)?;
            }
        }
        Ok(())
    }
    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, Error> {
        let constrained = self.rhs.is_constrained();
        match self.drift {
            DriftControl::Projection { tol } if constrained => {
                self.projections += self.rhs.project(&mut self.ws, t, x, self.params, tol)?;
                Ok(true)
            }
            _ => {
                super::layout::normalize_quaternions(self.rhs.quaternions(), self.rhs.layout(), x)?;
                Ok(!self.rhs.quaternions().is_empty())
            }
        }
    }
}

/// The total mechanical energy `K + V` of a model compiled over a layout's `[x; r; p; t]`.
#[derive(Clone, Debug)]
pub struct Energy {
    layout: Layout,
    tape: Tape,
}

impl Energy {
    /// Compiles `model`'s kinetic plus potential energy for `layout` (the speeds of a Lagrange layout are
    /// the coordinate rates, and the energy is taken in those).
    ///
    /// # Errors
    /// [`Error::NoOrigin`] for a model with gravity and no origin; [`Error::UnboundSymbol`] when the
    /// energy needs a symbol outside the layout.
    pub fn new(model: &Model, layout: &Layout) -> Result<Energy, Error> {
        let leaf = |e: &crate::symbolic::Expr| layout.leaf_slot(e);
        let opts = crate::numeric::compile::lower::TapeOptions::default();
        let v = model.potential_energy()?;
        let try_with = |k: crate::symbolic::Expr| {
            crate::numeric::compile::lower::lower(&[k + &v], layout.n_compiled_inputs(), &leaf, &opts)
        };
        let tape = match try_with(model.kinetic_energy()?) {
            Ok(t) => t,
            Err(Error::UnboundSymbol { .. }) => try_with(model.kinetic_energy_in_rates()?)?,
            Err(e) => return Err(e),
        };
        Ok(Energy { layout: layout.clone(), tape })
    }

    /// The energy at one state.
    ///
    /// # Errors
    /// Bad lengths, non-finite values or parameters of another layout.
    pub fn at(&self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<f64, Error> {
        self.eval(&mut self.tape.workspace(), &mut Vec::new(), t, x, r, p)
    }

    /// [`Energy::at`] with the caller's workspace and input buffer.
    fn eval(
        &self,
        ws: &mut Workspace<f64>,
        input: &mut Vec<f64>,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
    ) -> Result<f64, Error> {
        self.layout.check_state(x)?;
        if r.len() != self.layout.n_inputs() {
            return Err(Error::LengthMismatch { what: "inputs", expected: self.layout.n_inputs(), got: r.len() });
        }
        input.clear();
        input.extend_from_slice(x);
        input.extend_from_slice(r);
        input.extend_from_slice(p.check(&self.layout)?);
        input.push(t);
        let mut out = [0.0];
        self.tape.eval(ws, input, &mut out)?;
        Ok(out[0])
    }

    /// The energy at every sample of a trajectory, the inputs taken from `inputs(t, x)`; as a column
    /// `energy` it can be added with [`Trajectory::add_column`].
    ///
    /// # Errors
    /// As for [`Energy::at`].
    pub fn along(
        &self,
        traj: &Trajectory,
        p: &Parameters,
        mut inputs: impl FnMut(f64, &[f64]) -> Vec<f64>,
    ) -> Result<Vec<f64>, Error> {
        let mut ws = self.tape.workspace();
        let mut input = Vec::with_capacity(self.layout.n_compiled_inputs());
        traj.samples().map(|(t, x)| self.eval(&mut ws, &mut input, t, x, &inputs(t, x), p)).collect()
    }
}
