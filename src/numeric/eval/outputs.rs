//! Any expressions of the state compiled with the same binding as `x'`: an end-effector's position, a
//! point's velocity, an energy, a constraint force, and the robotics set (inverse dynamics, the mass
//! matrix, the bias forces, a frame's pose and Jacobian). The inputs are the state derivative's
//! `[x; r; p; t]` (its [`Layout`]), then, for outputs that need them (inverse dynamics), the speeds'
//! derivatives `u'`.

use super::layout::{Layout, Parameters};
use super::recursive::{Form, Program, agree, recursive_tape};
use crate::Error;
use crate::dynamics::Eom;
use crate::kinematics::{Frame, Point, Vector};
use crate::numeric::compile::lower::{TapeOptions, lower};
use crate::numeric::compile::tape::{Tape, Workspace};
use crate::symbolic::Expr;

/// Named expressions of `t`, `x = [q; u]`, the inputs `r`, the parameters `p` (and, when asked for,
/// the speeds' derivatives `u'`), compiled to one [`Tape`] over the layout of the model's state
/// derivative: the same [`Parameters`] bind both.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::numeric::{Outputs, StateDerivative};
/// let cp = symdyn::models::cart_pole();
/// let eom = kane(&cp.model)?;
/// let rhs = StateDerivative::new(&eom)?;
/// // The pendulum tip's height above the cart, with the layout of x'.
/// let height = cp.model.coordinates()[1].cos() * cp.l.expr();
/// let out = Outputs::new(&eom, &[("height", height)])?;
/// let p = rhs.layout().parameters_from(&cp.parameters())?;
/// let mut y = [0.0];
/// out.eval(&mut out.workspace(), 0.0, &[0.0, 0.0, 0.0, 0.0], &[0.0], &p, &[], &mut y)?;
/// assert_eq!(y[0], cp.parameters().get(&cp.l, 0).unwrap());
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Outputs {
    layout: Layout,
    tape: Tape,
    names: Vec<String>,
    /// The speeds' derivatives when they are inputs (inverse dynamics), after `[x; r; p; t]`.
    accelerations: usize,
    form: Form,
}

/// Scratch for [`Outputs::eval`]: the tape's slots and its input vector.
#[derive(Clone, Debug)]
pub struct OutputsWorkspace {
    tape: Workspace<f64>,
    pub(crate) input: Vec<f64>,
}

/// The kinematic equations as substitutions `q_i' -> N(q) u + n`, so that outputs may use rates.
fn rate_pairs(eom: &Eom) -> Result<Vec<(Expr, Expr)>, Error> {
    eom.coordinates().iter().zip(eom.kinematic_equations()).map(|(q, k)| Ok((q.dt(), k.clone()))).collect()
}

impl Outputs {
    /// Compiles `outputs` (names and expressions of `t`, `q`, `u`, `q'`, `r`, `p`) over the layout of
    /// `eom`'s state derivative (`Layout::of(eom)`); coordinate rates are replaced by the kinematic
    /// equations.
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] for a symbol outside the layout (a `u'`: see
    /// [`Outputs::inverse_dynamics`]); [`Error::Undefined`] for an undefined expression.
    pub fn new<S: AsRef<str>>(eom: &Eom, outputs: &[(S, Expr)]) -> Result<Outputs, Error> {
        Outputs::with_layout(eom, Layout::of(eom), outputs)
    }

    /// [`Outputs::new`] over a chosen layout (that of a [`crate::numeric::StateDerivative`] made with
    /// [`Layout::with_parameter_order`], say).
    ///
    /// # Errors
    /// As for [`Outputs::new`].
    pub fn with_layout<S: AsRef<str>>(eom: &Eom, layout: Layout, outputs: &[(S, Expr)]) -> Result<Outputs, Error> {
        Outputs::compile(eom, layout, outputs, false)
    }

    fn compile<S: AsRef<str>>(
        eom: &Eom,
        layout: Layout,
        outputs: &[(S, Expr)],
        with_accelerations: bool,
    ) -> Result<Outputs, Error> {
        let pairs = rate_pairs(eom)?;
        let roots: Vec<Expr> = outputs.iter().map(|(_, e)| e.subs(&pairs)).collect();
        let base = layout.n_compiled_inputs();
        let speeds = eom.speeds();
        let accelerations = if with_accelerations { speeds.len() } else { 0 };
        let derivs: Vec<Expr> = speeds.iter().map(|u| u.dt()).collect();
        let resolve = |e: &Expr| match layout.leaf_slot(e) {
            Ok(k) => Ok(k),
            Err(err) => match derivs[..accelerations].iter().position(|d| d == e) {
                Some(k) => Ok(base + k),
                None => Err(err),
            },
        };
        let tape = lower(&roots, base + accelerations, &resolve, &TapeOptions::default())?;
        Ok(Outputs {
            layout,
            tape,
            names: outputs.iter().map(|(n, _)| n.as_ref().to_string()).collect(),
            accelerations,
            form: Form::Expanded,
        })
    }

    /// Inverse dynamics: the generalized forces `tau = M(q) u' - f(q, u, 0)` that give the speeds'
    /// derivatives `u'` with every input zero (for a robot with a torque per joint, the torques; for a
    /// floating base the first six are the wrench the base would need). Inputs `[x; r; p; t; u']`;
    /// outputs `tau_<speed>`. With a joint torque per speed and no other loads this is Pinocchio's RNEA.
    ///
    /// # Errors
    /// As for [`Outputs::new`].
    pub fn inverse_dynamics(eom: &Eom) -> Result<Outputs, Error> {
        let (m, f) = (eom.mass_matrix(), unforced(eom));
        let n = eom.speeds().len();
        let outputs: Vec<(String, Expr)> = (0..n)
            .map(|i| {
                let mut terms = vec![-f[i].clone()];
                for (j, u) in eom.speeds().iter().enumerate() {
                    if !m[(i, j)].is_zero() {
                        terms.push(&m[(i, j)] * &u.dt());
                    }
                }
                let s = Expr::sum(&terms);
                (format!("tau_{}", eom.speeds()[i]), s)
            })
            .collect();
        Outputs::compile(eom, Layout::of(eom), &outputs, true)?.by_recursion(eom, Program::InverseDynamics)
    }

    /// The same outputs computed by recursion over the model's tree form (recursive Newton-Euler, the
    /// composite-rigid-body algorithm) where it has one, the two agree at three points, and the
    /// recursion is shorter.
    fn by_recursion(mut self, eom: &Eom, program: Program) -> Result<Outputs, Error> {
        let Some(tree) = eom.tree_form() else { return Ok(self) };
        let recursive = recursive_tape(eom, tree, &self.layout, &TapeOptions::default(), program)?;
        if recursive.operation_count() < self.tape.operation_count() && agree(&self.tape, &recursive, eom, &self.layout)
        {
            self.tape = recursive;
            self.form = Form::Recursive;
        }
        Ok(self)
    }

    /// The mass matrix `M(q)`, row by row (`M_<i>_<j>`).
    ///
    /// # Errors
    /// As for [`Outputs::new`].
    pub fn mass_matrix(eom: &Eom) -> Result<Outputs, Error> {
        let n = eom.speeds().len();
        let m = eom.mass_matrix();
        let outputs: Vec<(String, Expr)> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| (format!("M_{i}_{j}"), m[(i, j)].clone()))
            .collect();
        Outputs::new(eom, &outputs)?.by_recursion(eom, Program::MassMatrix)
    }

    /// The bias forces `b(q, u) = -f(q, u, 0)`: what inverse dynamics gives at `u' = 0` (Coriolis,
    /// centrifugal, gravity and the other loads with every input zero), so that `M u' = tau - b`.
    ///
    /// # Errors
    /// As for [`Outputs::new`].
    pub fn bias_forces(eom: &Eom) -> Result<Outputs, Error> {
        let f = unforced(eom);
        let outputs: Vec<(String, Expr)> = eom.speeds().iter().zip(f).map(|(u, fi)| (format!("b_{u}"), -fi)).collect();
        Outputs::new(eom, &outputs)?.by_recursion(eom, Program::Bias)
    }

    /// Forward kinematics of `frame` with origin `point`, in the ground frame `ground` from its origin
    /// `origin`: the position `x, y, z`, then the rotation matrix whose columns are `frame`'s unit
    /// vectors in `ground` (`R_<i>_<j>`, rows first), twelve outputs.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] and [`Error::PointsNotConnected`]; as for [`Outputs::new`].
    pub fn pose(eom: &Eom, point: &Point, frame: &Frame, origin: &Point, ground: &Frame) -> Result<Outputs, Error> {
        let r = point.pos_from(origin)?.components_in(ground)?;
        let dcm = frame.dcm(ground)?;
        let mut outputs: Vec<(String, Expr)> = ["x", "y", "z"].iter().zip(r).map(|(n, e)| (n.to_string(), e)).collect();
        for i in 0..3 {
            for j in 0..3 {
                // dcm(ground) rows are the frame's unit vectors in the ground's: R = dcmᵀ.
                outputs.push((format!("R_{i}_{j}"), dcm[(j, i)].clone()));
            }
        }
        Outputs::new(eom, &outputs)
    }

    /// The frame Jacobian of `frame` at `point` in the ground frame: `6 x n`, rows first, the angular
    /// rows (`w_x, w_y, w_z`: `d omega / d u`) over the linear ones (`v_x, v_y, v_z`: `d v_point / d u`),
    /// every vector by its measure numbers in `ground`, so that `[omega; v] = J u` (plus the terms of a
    /// rheonomic joint, which `J` leaves out).
    ///
    /// # Errors
    /// As for [`Outputs::pose`]; [`Error::NotLinear`] when a velocity is not linear in the speeds.
    pub fn jacobian(eom: &Eom, point: &Point, frame: &Frame, ground: &Frame) -> Result<Outputs, Error> {
        let pairs = rate_pairs(eom)?;
        let w = frame.ang_vel_in(ground)?.subs(&pairs);
        let v = point.vel(ground)?.subs(&pairs);
        let speeds = eom.speeds();
        let mut outputs = Vec::with_capacity(6 * speeds.len());
        for (tag, vec) in [("w", &w), ("v", &v)] {
            let parts = crate::kinematics::partial_velocities(vec, speeds, ground)?;
            let comps: Vec<[Expr; 3]> =
                parts.iter().map(|p: &Vector| p.components_in(ground)).collect::<Result<_, _>>()?;
            for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                for (u, c) in speeds.iter().zip(&comps) {
                    outputs.push((format!("J{tag}{axis}_{u}"), c[i].clone()));
                }
            }
        }
        Outputs::new(eom, &outputs)
    }

    /// How the outputs are computed (inverse dynamics, the mass matrix and the bias forces by
    /// recursion where the model is a tree and that is shorter).
    pub fn form(&self) -> Form {
        self.form
    }
    /// The outputs' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// How many outputs.
    pub fn len(&self) -> usize {
        self.names.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
    /// The layout (that of the model's state derivative).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// The compiled program: inputs `[x; r; p; t]` (then `u'` for inverse dynamics), outputs in order.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }
    /// How many speed derivatives the outputs read after `[x; r; p; t]` (the speeds' count for
    /// inverse dynamics, zero otherwise).
    pub fn n_accelerations(&self) -> usize {
        self.accelerations
    }
    /// Scratch for [`Outputs::eval`].
    pub fn workspace(&self) -> OutputsWorkspace {
        OutputsWorkspace { tape: self.tape.workspace(), input: vec![0.0; self.tape.n_inputs()] }
    }

    /// The outputs at time `t`, state `x`, inputs `r`, parameters `p` and speed derivatives `a` (empty
    /// unless [`Outputs::n_accelerations`] says otherwise), into `out`; no allocation.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] naming the argument of the wrong length; [`Error::NonFiniteState`] and
    /// [`Error::NonFiniteValue`] for non-finite arguments; [`Error::LayoutMismatch`] for parameters of
    /// another layout.
    #[allow(clippy::too_many_arguments)]
    pub fn eval(
        &self,
        ws: &mut OutputsWorkspace,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        a: &[f64],
        out: &mut [f64],
    ) -> Result<(), Error> {
        if ws.input.len() != self.tape.n_inputs() || !ws.tape.belongs_to(&self.tape) {
            return Err(Error::ForeignWorkspace { what: "outputs workspace", maker: "Outputs::workspace" });
        }
        self.fill_input(&mut ws.input, t, x, r, p, a, out.len())?;
        self.tape.eval(&mut ws.tape, &ws.input, out)
    }

    /// The outputs at every sample of a run, one `Vec` per output: the inputs are read from the
    /// trajectory's columns of the same names (a [`crate::numeric::MechanicalSystem`] run records
    /// them).
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    /// use symdyn::numeric::{MechanicalSystem, Outputs, StateDerivative};
    /// let cp = symdyn::models::cart_pole();
    /// let eom = kane(&cp.model)?;
    /// let rhs = StateDerivative::new(&eom)?;
    /// let p = rhs.layout().parameters_from(&cp.parameters())?;
    /// let traj = ExplicitRk::rk4()
    ///     .integrate(&mut MechanicalSystem::new(&rhs, &p), 0.0, &[0.0, 0.1, 0.0, 0.0], FixedSteps::new(1e-3, 100), &Output::every(10), &mut [])
    ///     .unwrap();
    /// // The pole's mass centre in the plane, in N.
    /// let r = cp.bcm.pos_from(&cp.no)?;
    /// let out = Outputs::new(&eom, &[("B_cm x", r.dot(&cp.n.x())?), ("B_cm y", r.dot(&cp.n.y())?)])?;
    /// let path = out.along(&traj, &p)?;
    /// assert_eq!((path.len(), path[0].len()), (2, traj.len()));
    /// assert!((path[1][0] - 0.5 * 0.1f64.cos()).abs() < 1e-15);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::UnknownName`] for an input the trajectory has no column of; [`Error::InvalidOption`]
    /// for outputs that read speed derivatives (inverse dynamics); the errors of [`Outputs::eval`].
    pub fn along(&self, traj: &crate::integrate::Trajectory, p: &Parameters) -> Result<Vec<Vec<f64>>, Error> {
        if self.accelerations > 0 {
            return Err(Error::InvalidOption {
                what: "outputs that read speed derivatives cannot be evaluated along a trajectory of states".into(),
            });
        }
        let inputs: Vec<Vec<f64>> =
            self.layout.input_names().iter().map(|n| traj.column(n)).collect::<Result<_, _>>()?;
        let mut ws = self.workspace();
        let (mut r, mut y) = (vec![0.0; inputs.len()], vec![0.0; self.names.len()]);
        let mut out = vec![Vec::with_capacity(traj.len()); self.names.len()];
        for (i, (t, x)) in traj.samples().enumerate() {
            for (rk, col) in r.iter_mut().zip(&inputs) {
                *rk = col[i];
            }
            self.eval(&mut ws, t, x, &r, p, &[], &mut y)?;
            for (o, v) in out.iter_mut().zip(&y) {
                o.push(*v);
            }
        }
        Ok(out)
    }

    /// Checks the arguments of an evaluation and writes the tape's input vector `[x; r; p; t; a]`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn fill_input(
        &self,
        input: &mut [f64],
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        a: &[f64],
        out_len: usize,
    ) -> Result<(), Error> {
        let l = &self.layout;
        let check = |what: &'static str, expected: usize, got: usize| {
            if expected == got { Ok(()) } else { Err(Error::LengthMismatch { what, expected, got }) }
        };
        check("state", l.n_states(), x.len())?;
        check("inputs", l.n_inputs(), r.len())?;
        check("speed derivatives", self.accelerations, a.len())?;
        check("outputs", self.names.len(), out_len)?;
        l.check_state(x)?;
        let pv = p.check(l)?;
        for (what, v) in [("inputs", r), ("speed derivatives", a), ("time", std::slice::from_ref(&t))] {
            if let Some(i) = v.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFiniteValue { what, index: i, value: v[i] });
            }
        }
        let (nx, nr, np) = (x.len(), r.len(), pv.len());
        input[..nx].copy_from_slice(x);
        input[nx..nx + nr].copy_from_slice(r);
        input[nx + nr..nx + nr + np].copy_from_slice(pv);
        input[nx + nr + np] = t;
        input[nx + nr + np + 1..].copy_from_slice(a);
        Ok(())
    }
}

/// The forcing with every input zero.
fn unforced(eom: &Eom) -> Vec<Expr> {
    let zero: Vec<(Expr, Expr)> = eom.inputs().iter().map(|r| (r.expr(), Expr::zero())).collect();
    eom.forcing().iter().map(|f| f.subs(&zero)).collect()
}
