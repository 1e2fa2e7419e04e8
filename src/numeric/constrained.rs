//! The compiled state derivative of a constrained [`Eom`]: Kane's equations in the independent speeds,
//! the dependent speeds' derivatives from the acceleration constraints, and the projection that keeps a
//! state on its constraint manifold.

use super::layout::{Layout, Parameters};
use super::scalar::Scalar;
use super::solve::{lu_factor, lu_solve};
use super::tape::{Tape, Workspace};
use crate::Error;
use crate::dynamics::Eom;
use crate::symbolic::Expr;
use nalgebra::{DMatrix, DVector};

/// The state derivative `x' = [q'; u']` of a constrained [`Eom`] (Kane's or Lagrange's), compiled.
///
/// With the constraints `A u + b = 0` split into dependent speeds `u_d` and independent `u_i`, the
/// motions they allow are `u = N u_i + c` with `N = [I; C]`, `C = -A_d⁻¹ A_i`. Each evaluation forms
/// `C` and the acceleration constraints' particular solution numerically (one LU of `A_d`, no symbolic
/// inverse), then Kane's equations in the independent speeds, `Nᵀ M N u_i' = Nᵀ (f - M u0')`, and
/// `u_d' = C u_i' + u0'_d`. The state carries every coordinate and speed; [`Self::project`] puts the
/// dependent ones back on the constraints (a Newton solve for the dependent coordinates, a linear one
/// for the dependent speeds).
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::numeric::ConstrainedStateDerivative;
/// let fb = symdyn::models::four_bar();
/// let rhs = ConstrainedStateDerivative::new(&kane(&fb.model)?)?;
/// let p = rhs.layout().parameters_from(&fb.parameters())?;
/// // A consistent state from a guess: the crank angle and rate are kept, the others solved for.
/// let x = rhs.make_consistent(0.0, &fb.initial_guess(), &p)?;
/// let r = rhs.residuals(0.0, &x, &p)?;
/// assert!(r.configuration < 1e-12 && r.velocity < 1e-12);
/// let mut dx = vec![0.0; x.len()];
/// rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx)?;
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct ConstrainedStateDerivative {
    layout: Layout,
    nq: usize,
    nu: usize,
    /// Velocity constraints (rows of `A`), configuration constraints first.
    m: usize,
    /// Configuration constraints.
    mh: usize,
    dep_q: Vec<usize>,
    ind_q: Vec<usize>,
    dep_u: Vec<usize>,
    ind_u: Vec<usize>,
    /// `M` (nu x nu), `f` (nu), `q'` (nq), `A` (m x nu), `a` (m).
    dynamics: Tape,
    /// `h` (mh), `dh/dq_d` (mh x mh), `A` (m x nu), `b` (m).
    constraint: Tape,
    condition_limit: f64,
    /// Coordinates that are unit quaternions, normalized by [`Self::project`].
    quaternions: Vec<[usize; 4]>,
    /// The dynamics program as machine code, when asked for.
    #[cfg(feature = "jit")]
    jit: Option<std::sync::Arc<super::jit::JitFunction>>,
}

/// Storage for evaluating a [`ConstrainedStateDerivative`] without allocating; one per thread.
#[derive(Clone, Debug)]
pub struct ConstrainedWorkspace<S = f64> {
    dynamics: Workspace<S>,
    constraint: Workspace<S>,
    /// The dynamics program's outputs: `M`, `f`, `q'`, `A`, `a`.
    out: Vec<S>,
    input: Vec<S>,
    ad: Vec<S>,
    piv: Vec<usize>,
    /// `[C | u0'_d]`, m x (ni + 1).
    cw: Vec<S>,
    /// `M N`, nu x ni.
    mn: Vec<S>,
    /// `Nᵀ M N`, ni x ni.
    mt: Vec<S>,
    ft: Vec<S>,
    g: Vec<S>,
    pivm: Vec<usize>,
    h: Vec<S>,
}

/// Largest constraint residuals at a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residuals {
    /// `max |h(q, t)|` over the configuration constraints.
    pub configuration: f64,
    /// `max |A u + b|` over the velocity constraints (configuration constraints' derivatives included).
    pub velocity: f64,
}

impl Residuals {
    /// The larger of the two.
    pub fn max(&self) -> f64 {
        self.configuration.max(self.velocity)
    }
}

/// Pivot ratios of a constraint Jacobian's dependent block above this are a singular split at the
/// state (a four-bar's coupler and rocker in line): the dependent quantities are no longer determined.
const CONSTRAINT_CONDITION_LIMIT: f64 = 1e12;

fn well_conditioned(c: Option<f64>) -> bool {
    c.is_some_and(|c| c.is_finite() && c <= CONSTRAINT_CONDITION_LIMIT)
}

/// Expression DAGs up to this many nodes also go through the polynomial sharing pass (its tape is kept
/// when shorter); larger ones are only lowered directly, in time linear in their size. The pass expands
/// products of sums: on the bicycle's 1846-node equations it took 260 ms and gave 12610 operations,
/// where direct lowering takes 2.6 ms and gives 2665 (the four-bar's 51 and the disc's 120 nodes are
/// far below the limit).
const SHARING_PASS_LIMIT: usize = 600;

fn compile(
    roots: &[Expr],
    n_inputs: usize,
    slot: &dyn Fn(&Expr) -> Result<usize, Error>,
    opts: &super::lower::TapeOptions,
) -> Result<Tape, Error> {
    let direct = super::direct::lower_direct(roots, n_inputs, slot)?;
    let refs: Vec<&Expr> = roots.iter().collect();
    let size = crate::symbolic::postorder(&refs, |_| true).len();
    let best = if size <= SHARING_PASS_LIMIT {
        let shared = super::lower::lower(roots, n_inputs, slot, opts)?;
        if shared.operation_count() < direct.operation_count() { shared } else { direct }
    } else {
        direct
    };
    Ok(best.for_interpreter())
}

impl ConstrainedStateDerivative {
    /// Compiles the constrained state derivative of `eom` with its own [`Layout`] (an unconstrained
    /// `eom` compiles too, with no constraints).
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] when the equations use a symbol outside the layout.
    pub fn new(eom: &Eom) -> Result<ConstrainedStateDerivative, Error> {
        ConstrainedStateDerivative::with_layout(eom, Layout::of(eom))
    }

    /// Compiles with a chosen layout.
    ///
    /// # Errors
    /// As for [`ConstrainedStateDerivative::new`]; [`Error::LengthMismatch`] for a layout of another system.
    pub fn with_layout(eom: &Eom, layout: Layout) -> Result<ConstrainedStateDerivative, Error> {
        let nq = eom.coordinates().len();
        let nu = eom.speeds().len();
        if layout.coordinates() != eom.coordinates() || layout.speeds() != eom.speeds() {
            return Err(Error::LengthMismatch { what: "layout states", expected: nq + nu, got: layout.n_states() });
        }
        let (h, dep_q, a, b, acc, dep_u) = match eom.constraints() {
            Some(c) => (
                c.configuration().to_vec(),
                c.dependent_coordinates().to_vec(),
                c.matrix().clone(),
                c.bias().to_vec(),
                c.acceleration_bias().to_vec(),
                c.dependent_speeds().to_vec(),
            ),
            None => {
                (Vec::new(), Vec::new(), DMatrix::from_element(0, nu, Expr::zero()), Vec::new(), Vec::new(), Vec::new())
            }
        };
        let m = a.nrows();
        let mh = h.len();
        let ind_q = (0..nq).filter(|i| !dep_q.contains(i)).collect();
        let ind_u = (0..nu).filter(|i| !dep_u.contains(i)).collect();
        let a_rows: Vec<Expr> =
            (0..m).flat_map(|r| (0..nu).map(move |c| (r, c))).map(|(r, c)| a[(r, c)].clone()).collect();
        let mut roots: Vec<Expr> = (0..nu)
            .flat_map(|r| (0..nu).map(move |c| (r, c)))
            .map(|(r, c)| eom.mass_matrix()[(r, c)].clone())
            .collect();
        roots.extend(eom.forcing().iter().cloned());
        roots.extend(eom.kinematic_equations().iter().cloned());
        roots.extend(a_rows.iter().cloned());
        roots.extend(acc);
        let slot = |e: &Expr| layout.leaf_slot(e);
        let opts = super::lower::TapeOptions::default();
        let dynamics = compile(&roots, layout.n_compiled_inputs(), &slot, &opts)?;
        let mut croots = h.clone();
        for hr in &h {
            for &d in &dep_q {
                let (s, o) = eom.coordinates()[d].as_symbol().expect("coordinates are leaves");
                croots.push(hr.diff_symbol(s, o));
            }
        }
        croots.extend(a_rows);
        croots.extend(b);
        let constraint = compile(&croots, layout.n_compiled_inputs(), &slot, &opts)?;
        Ok(ConstrainedStateDerivative {
            layout,
            nq,
            nu,
            m,
            mh,
            dep_q,
            ind_q,
            dep_u,
            ind_u,
            dynamics,
            constraint,
            condition_limit: super::rhs::DEFAULT_CONDITION_LIMIT,
            quaternions: eom.unit_quaternions().to_vec(),
            #[cfg(feature = "jit")]
            jit: None,
        })
    }

    /// The same with the dynamics program (`M`, `f`, `q'`, `A`, `a`) compiled to machine code by
    /// Cranelift (feature `jit`): [`Self::eval`] runs it instead of the interpreter; linearization on
    /// dual numbers still interprets.
    ///
    /// # Errors
    /// [`Error::Jit`] when code generation fails.
    #[cfg(feature = "jit")]
    pub fn with_jit(mut self) -> Result<ConstrainedStateDerivative, Error> {
        self.jit = Some(std::sync::Arc::new(super::jit::JitFunction::compile(&self.dynamics)?));
        Ok(self)
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// Indices in the state of the independent coordinates then the independent speeds: the states a
    /// constrained linearization is in.
    pub fn independent_states(&self) -> Vec<usize> {
        self.ind_q.iter().copied().chain(self.ind_u.iter().map(|i| self.nq + i)).collect()
    }
    /// Indices of the dependent coordinates among the coordinates.
    pub fn dependent_coordinates(&self) -> &[usize] {
        &self.dep_q
    }
    /// Indices of the dependent speeds among the speeds.
    pub fn dependent_speeds(&self) -> &[usize] {
        &self.dep_u
    }
    /// Indices of the independent speeds among the speeds.
    pub fn independent_speeds(&self) -> &[usize] {
        &self.ind_u
    }
    /// Operation counts of the dynamics and constraint programs.
    pub fn operation_counts(&self) -> (usize, usize) {
        (self.dynamics.operation_count(), self.constraint.operation_count())
    }

    /// Fresh storage on the scalar `S`.
    pub fn workspace_for<S: Scalar>(&self) -> ConstrainedWorkspace<S> {
        let z = S::from_f64(0.0);
        let (m, nu, ni) = (self.m, self.nu, self.ind_u.len());
        ConstrainedWorkspace {
            dynamics: self.dynamics.workspace(),
            constraint: self.constraint.workspace(),
            out: vec![z; self.dynamics.n_outputs()],
            input: vec![z; self.layout.n_compiled_inputs()],
            ad: vec![z; m.max(self.mh) * m.max(self.mh)],
            piv: vec![0; m.max(self.mh)],
            cw: vec![z; m.max(self.mh) * (ni + 1)],
            mn: vec![z; nu * ni],
            mt: vec![z; ni * ni],
            ft: vec![z; ni],
            g: vec![z; nu],
            pivm: vec![0; ni],
            h: vec![z; m.max(self.mh)],
        }
    }
    /// Fresh `f64` storage.
    pub fn workspace(&self) -> ConstrainedWorkspace<f64> {
        self.workspace_for()
    }

    /// The state, time and parameters checked; the parameter values.
    fn check_base<'p>(&self, t: f64, x: &[f64], p: &'p Parameters) -> Result<&'p [f64], Error> {
        self.layout.check_state(x)?;
        if !t.is_finite() {
            return Err(Error::NonFiniteValue { what: "t", index: 0, value: t });
        }
        p.check(&self.layout)
    }

    /// [`Self::check_base`] and the inputs.
    fn check_call<'p>(&self, t: f64, x: &[f64], r: &[f64], p: &'p Parameters) -> Result<&'p [f64], Error> {
        let pv = self.check_base(t, x, p)?;
        if r.len() != self.layout.n_inputs() {
            return Err(Error::LengthMismatch { what: "inputs", expected: self.layout.n_inputs(), got: r.len() });
        }
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteValue { what: "inputs", index: i, value: r[i] });
        }
        Ok(pv)
    }

    /// The compiled inputs `[x; r; p; t]` into `ws`; `r = None` leaves the inputs zero (for the
    /// constraints, which use none).
    fn fill_input<S: Scalar>(
        &self,
        ws: &mut ConstrainedWorkspace<S>,
        t: f64,
        x: &[f64],
        r: Option<&[f64]>,
        pv: &[f64],
    ) {
        let zeros = std::iter::repeat_n(&0.0, if r.is_some() { 0 } else { self.layout.n_inputs() });
        let r = r.unwrap_or(&[]).iter().chain(zeros);
        for (s, v) in ws.input.iter_mut().zip(x.iter().chain(r).chain(pv).chain(std::iter::once(&t))) {
            *s = S::from_f64(*v);
        }
    }

    /// `x' = [q'; u']` at time `t`, state `x`, inputs `r` and parameters `p`, into `dx`; no allocation.
    /// The state should satisfy the constraints ([`Self::project`]); the result is the motion that
    /// keeps satisfying them.
    ///
    /// This form does not check that assumption (an integrator calls it at stage states that are off
    /// the constraints by the local error, and checking costs a second program): at a state that
    /// violates them it answers for the dependent speeds it solves from the independent ones, a
    /// motion of another, inconsistent state. [`Self::eval_checked`] refuses such states.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], [`Error::NonFiniteState`], [`Error::LayoutMismatch`];
    /// [`Error::ConstraintSingular`] where the dependent speeds cannot be solved for;
    /// [`Error::SingularMassMatrix`] and [`Error::IllConditioned`] for the reduced mass matrix.
    pub fn eval(
        &self,
        ws: &mut ConstrainedWorkspace<f64>,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        dx: &mut [f64],
    ) -> Result<(), Error> {
        if dx.len() != self.layout.n_states() {
            return Err(Error::LengthMismatch {
                what: "state derivative",
                expected: self.layout.n_states(),
                got: dx.len(),
            });
        }
        self.check_workspace(ws)?;
        let pv = self.check_call(t, x, r, p)?;
        self.fill_input(ws, t, x, Some(r), pv);
        let input = std::mem::take(&mut ws.input);
        #[cfg(feature = "jit")]
        let res = match &self.jit {
            Some(j) => j.call(&input, &mut ws.out).and_then(|_| self.solve_from_outputs(ws, dx)),
            None => self.solve_into(ws, &input, dx),
        };
        #[cfg(not(feature = "jit"))]
        let res = self.solve_into(ws, &input, dx);
        ws.input = input;
        res.map_err(|e| self.with_state(e, x))?;
        if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: dx[i],
                expr: format!("d/dt {} at {}", self.layout.state_names()[i], self.layout.describe_state(x)),
            });
        }
        Ok(())
    }

    fn check_workspace<S>(&self, ws: &ConstrainedWorkspace<S>) -> Result<(), Error> {
        if !ws.dynamics.belongs_to(&self.dynamics) || !ws.constraint.belongs_to(&self.constraint) {
            return Err(Error::ForeignWorkspace { what: "constrained state derivative" });
        }
        let want = self.dynamics.n_slots();
        if ws.dynamics.len() != want
            || ws.constraint.len() != self.constraint.n_slots()
            || ws.mt.len() != self.ind_u.len() * self.ind_u.len()
        {
            return Err(Error::LengthMismatch {
                what: "workspace (made by another function)",
                expected: want,
                got: ws.dynamics.len(),
            });
        }
        Ok(())
    }

    fn with_state(&self, e: Error, x: &[f64]) -> Error {
        match e {
            Error::SingularMassMatrix { .. } => Error::SingularMassMatrix { state: self.layout.describe_state(x) },
            Error::IllConditioned { estimate, limit, .. } => {
                Error::IllConditioned { estimate, limit, state: self.layout.describe_state(x) }
            }
            Error::ConstraintSingular { what, .. } => Error::ConstraintSingular { what, state: x.to_vec() },
            other => other,
        }
    }

    /// The state derivative on any scalar from the compiled inputs `[x; r; p; t]` (for dual numbers:
    /// seed their derivative parts). `input` and `dx` lengths are the caller's to get right.
    pub(crate) fn solve_into<S: Scalar>(
        &self,
        ws: &mut ConstrainedWorkspace<S>,
        input: &[S],
        dx: &mut [S],
    ) -> Result<(), Error> {
        let tape = &self.dynamics;
        tape.run(&mut ws.dynamics, input);
        for k in 0..ws.out.len() {
            ws.out[k] = tape.output(&ws.dynamics, k);
        }
        self.solve_from_outputs(ws, dx)
    }

    /// The elimination and Kane's equations in the independent speeds from the dynamics program's
    /// outputs in `ws.out` (however they were computed: interpreted, or by machine code).
    fn solve_from_outputs<S: Scalar>(&self, ws: &mut ConstrainedWorkspace<S>, dx: &mut [S]) -> Result<(), Error> {
        let (nq, nu, m) = (self.nq, self.nu, self.m);
        let ni = self.ind_u.len();
        let (om, of, ok, oa, oacc) = (0, nu * nu, nu * nu + nu, nu * nu + nu + nq, nu * nu + nu + nq + m * nu);
        dx[..nq].copy_from_slice(&ws.out[ok..ok + nq]);
        // [C | u0'_d] from A_d [C | u0'_d] = -[A_i | a].
        for r in 0..m {
            for (k, &d) in self.dep_u.iter().enumerate() {
                ws.ad[r * m + k] = ws.out[oa + r * nu + d];
            }
            for (k, &i) in self.ind_u.iter().enumerate() {
                ws.cw[r * (ni + 1) + k] = -ws.out[oa + r * nu + i];
            }
            ws.cw[r * (ni + 1) + ni] = -ws.out[oacc + r];
        }
        if m > 0 {
            if !well_conditioned(lu_factor(&mut ws.ad[..m * m], m, &mut ws.piv[..m])) {
                return Err(Error::ConstraintSingular { what: "speeds", state: Vec::new() });
            }
            lu_solve(&ws.ad[..m * m], m, &ws.piv[..m], &mut ws.cw[..m * (ni + 1)], ni + 1);
        }
        // M N, column by column: M[:, i_j] + sum_k M[:, d_k] C[k][j].
        for row in 0..nu {
            for (j, &ij) in self.ind_u.iter().enumerate() {
                let mut acc = ws.out[om + row * nu + ij];
                for (k, &d) in self.dep_u.iter().enumerate() {
                    acc = acc + ws.out[om + row * nu + d] * ws.cw[k * (ni + 1) + j];
                }
                ws.mn[row * ni + j] = acc;
            }
            // g = f - M u0', u0' nonzero in the dependent entries only.
            let mut g = ws.out[of + row];
            for (k, &d) in self.dep_u.iter().enumerate() {
                g = g - ws.out[om + row * nu + d] * ws.cw[k * (ni + 1) + ni];
            }
            ws.g[row] = g;
        }
        // Nᵀ (M N) and Nᵀ g.
        for (a, &ia) in self.ind_u.iter().enumerate() {
            for b in 0..ni {
                let mut acc = ws.mn[ia * ni + b];
                for (k, &d) in self.dep_u.iter().enumerate() {
                    acc = acc + ws.cw[k * (ni + 1) + a] * ws.mn[d * ni + b];
                }
                ws.mt[a * ni + b] = acc;
            }
            let mut acc = ws.g[ia];
            for (k, &d) in self.dep_u.iter().enumerate() {
                acc = acc + ws.cw[k * (ni + 1) + a] * ws.g[d];
            }
            ws.ft[a] = acc;
        }
        let cond = match lu_factor(&mut ws.mt, ni, &mut ws.pivm) {
            Some(c) => c,
            None => return Err(Error::SingularMassMatrix { state: String::new() }),
        };
        if cond.is_nan() || cond > self.condition_limit {
            return Err(Error::IllConditioned { estimate: cond, limit: self.condition_limit, state: String::new() });
        }
        lu_solve(&ws.mt, ni, &ws.pivm, &mut ws.ft, 1);
        for (a, &ia) in self.ind_u.iter().enumerate() {
            dx[nq + ia] = ws.ft[a];
        }
        for (k, &d) in self.dep_u.iter().enumerate() {
            let mut acc = ws.cw[k * (ni + 1) + ni];
            for a in 0..ni {
                acc = acc + ws.cw[k * (ni + 1) + a] * ws.ft[a];
            }
            dx[nq + d] = acc;
        }
        Ok(())
    }

    /// The reduced mass matrix `Nᵀ M N` and forcing `Nᵀ (f - M u0')` of Kane's equations in the
    /// independent speeds at a state (for reading off linearized mass, damping and stiffness).
    ///
    /// # Errors
    /// As for [`ConstrainedStateDerivative::eval`].
    pub fn reduced(&self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<(DMatrix<f64>, DVector<f64>), Error> {
        let pv = self.check_call(t, x, r, p)?;
        let mut ws = self.workspace();
        self.fill_input(&mut ws, t, x, Some(r), pv);
        let mut dx = vec![0.0; self.layout.n_states()];
        let input = ws.input.clone();
        self.solve_into(&mut ws, &input, &mut dx).map_err(|e| self.with_state(e, x))?;
        // The solve overwrote mt and ft: rebuild them from the dynamics' outputs.
        let ni = self.ind_u.len();
        let mt = DMatrix::from_fn(ni, ni, |a, b| {
            let ia = self.ind_u[a];
            let mut acc = ws.mn[ia * ni + b];
            for (k, &d) in self.dep_u.iter().enumerate() {
                acc += ws.cw[k * (ni + 1) + a] * ws.mn[d * ni + b];
            }
            acc
        });
        let ft = DVector::from_fn(ni, |a, _| {
            let ia = self.ind_u[a];
            let mut acc = ws.g[ia];
            for (k, &d) in self.dep_u.iter().enumerate() {
                acc += ws.cw[k * (ni + 1) + a] * ws.g[d];
            }
            acc
        });
        Ok((mt, ft))
    }

    /// The constraint multipliers `λ` at a state: with `u'` the motion [`Self::eval`] gives, the
    /// equations in all speeds hold as `M u' - f = Aᵀ λ`. They are the generalized constraint forces:
    /// for a velocity constraint written as a contact point's velocity along a direction, `λ` is the
    /// contact force along it (Lagrange's multipliers when the equations are Lagrange's).
    ///
    /// # Errors
    /// As for [`Self::eval`]; [`Error::ConstraintSingular`] when `A Aᵀ` is singular.
    pub fn multipliers(&self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<Vec<f64>, Error> {
        let mut ws = self.workspace();
        let mut dx = vec![0.0; self.layout.n_states()];
        self.eval(&mut ws, t, x, r, p, &mut dx)?;
        let (nq, nu, m) = (self.nq, self.nu, self.m);
        let out = |k: usize| ws.out[k];
        let oa = nu * nu + nu + nq;
        let rho: Vec<f64> =
            (0..nu).map(|i| (0..nu).map(|j| out(i * nu + j) * dx[nq + j]).sum::<f64>() - out(nu * nu + i)).collect();
        let mut aat = vec![0.0; m * m];
        let mut rhs = vec![0.0; m];
        for i in 0..m {
            for j in 0..m {
                aat[i * m + j] = (0..nu).map(|s| out(oa + i * nu + s) * out(oa + j * nu + s)).sum();
            }
            rhs[i] = (0..nu).map(|s| out(oa + i * nu + s) * rho[s]).sum();
        }
        let mut piv = vec![0; m];
        if !well_conditioned(lu_factor(&mut aat, m, &mut piv)) {
            return Err(Error::ConstraintSingular { what: "constraints (A Aᵀ)", state: x.to_vec() });
        }
        lu_solve(&aat, m, &piv, &mut rhs, 1);
        Ok(rhs)
    }

    /// The largest configuration and velocity constraint residuals at a state.
    ///
    /// # Errors
    /// Bad lengths, non-finite values, parameters of another layout.
    pub fn residuals(&self, t: f64, x: &[f64], p: &Parameters) -> Result<Residuals, Error> {
        self.residuals_in(&mut self.workspace(), t, x, p)
    }

    /// [`Self::eval`] after checking that `x` satisfies the constraints to `tol` (both the
    /// configuration and the velocity residuals of [`Self::residuals`]).
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::ConstrainedStateDerivative;
    /// let fb = symdyn::models::four_bar();
    /// let rhs = ConstrainedStateDerivative::new(&kane(&fb.model)?)?;
    /// let p = rhs.layout().parameters_from(&fb.parameters())?;
    /// let (mut ws, mut dx) = (rhs.workspace(), vec![0.0; rhs.layout().n_states()]);
    /// let guess = fb.initial_guess(); // not on the loop
    /// assert!(rhs.eval_checked(&mut ws, 0.0, &guess, &[], &p, &mut dx, 1e-9).is_err());
    /// let x = rhs.make_consistent(0.0, &guess, &p)?;
    /// rhs.eval_checked(&mut ws, 0.0, &x, &[], &p, &mut dx, 1e-9)?;
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InconsistentConstraints`] (with no iterations) when a residual exceeds `tol`;
    /// [`Error::InvalidOption`] for a `tol` that is NaN or negative; then as for [`Self::eval`].
    #[allow(clippy::too_many_arguments)]
    pub fn eval_checked(
        &self,
        ws: &mut ConstrainedWorkspace<f64>,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        dx: &mut [f64],
        tol: f64,
    ) -> Result<(), Error> {
        check_tolerance(tol)?;
        let res = self.residuals_in(ws, t, x, p)?.max();
        if res.is_nan() || res > tol {
            return Err(Error::InconsistentConstraints { residual: res, iterations: 0 });
        }
        self.eval(ws, t, x, r, p, dx)
    }

    /// [`Self::residuals`] in the caller's workspace.
    pub(crate) fn residuals_in(
        &self,
        ws: &mut ConstrainedWorkspace<f64>,
        t: f64,
        x: &[f64],
        p: &Parameters,
    ) -> Result<Residuals, Error> {
        self.check_workspace(ws)?;
        let pv = self.check_base(t, x, p)?;
        self.fill_input(ws, t, x, None, pv);
        self.constraint.run(&mut ws.constraint, &ws.input);
        Ok(self.residuals_from(ws, x))
    }

    fn residuals_from(&self, ws: &ConstrainedWorkspace<f64>, x: &[f64]) -> Residuals {
        let (mh, m, nu) = (self.mh, self.m, self.nu);
        let c = &self.constraint;
        let configuration = (0..mh).map(|k| c.output(&ws.constraint, k).abs()).fold(0.0, f64::max);
        let oa = mh + mh * mh;
        let ob = oa + m * nu;
        let velocity = (0..m)
            .map(|r| {
                let mut acc = c.output(&ws.constraint, ob + r);
                for s in 0..nu {
                    acc += c.output(&ws.constraint, oa + r * nu + s) * x[self.nq + s];
                }
                acc.abs()
            })
            .fold(0.0, f64::max);
        Residuals { configuration, velocity }
    }

    /// Moves `x` onto the constraints, keeping its independent coordinates and speeds: Newton's method
    /// on the dependent coordinates until `max |h| <= tol` (at most 50 iterations), then the dependent
    /// speeds from `A_d u_d = -(A_i u_i + b)`. Returns the Newton iterations taken.
    ///
    /// # Errors
    /// [`Error::InconsistentConstraints`] when Newton's method does not converge;
    /// [`Error::ConstraintSingular`] at a configuration where the dependent block is singular; bad
    /// lengths, non-finite values, parameters of another layout; [`Error::InvalidOption`] for a `tol`
    /// that is NaN or negative (NaN compared false and the projection reported success at any
    /// residual). A `tol` of 0 asks for the residual to round-off.
    pub fn project(
        &self,
        ws: &mut ConstrainedWorkspace<f64>,
        t: f64,
        x: &mut [f64],
        p: &Parameters,
        tol: f64,
    ) -> Result<usize, Error> {
        check_tolerance(tol)?;
        self.check_workspace(ws)?;
        let pv = self.check_base(t, x, p)?;
        super::layout::normalize_quaternions(&self.quaternions, &self.layout, x)?;
        self.fill_input(ws, t, x, None, pv);
        let mut input = std::mem::take(&mut ws.input);
        let res = self.project_inputs(ws, &mut input, tol, 50);
        for (xi, v) in x.iter_mut().zip(&input) {
            *xi = *v;
        }
        ws.input = input;
        let iterations = res.map_err(|e| self.with_state(e, x))?;
        // Dependent speeds solved from huge independent ones can overflow: never a success then.
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: x[i],
                expr: format!("the projected state `{}`", self.layout.state_names()[i]),
            });
        }
        Ok(iterations)
    }

    /// Projection on any scalar, on the compiled inputs: `newton` iterations at most, stopping early
    /// below `tol` (for `f64`); then the dependent speeds.
    pub(crate) fn project_inputs<S: Scalar>(
        &self,
        ws: &mut ConstrainedWorkspace<S>,
        input: &mut [S],
        tol: f64,
        newton: usize,
    ) -> Result<usize, Error> {
        let (mh, m, nu, nq) = (self.mh, self.m, self.nu, self.nq);
        let c = &self.constraint;
        let mut iterations = 0;
        if mh > 0 {
            // `tol < 0` asks for exactly `newton` steps (dual numbers, from a converged point: one step
            // carries the implicit derivative exactly); otherwise steps until `max |h| <= tol`.
            // A step below round-off of the coordinates also ends it: `tol` may be out of reach in the
            // model's units, and nothing better than round-off exists.
            let mut worst = f64::INFINITY;
            let mut at_round_off = false;
            loop {
                c.run(&mut ws.constraint, input);
                let res = (0..mh).map(|k| c.output(&ws.constraint, k).value().abs()).fold(0.0, f64::max);
                if !res.is_finite() {
                    return Err(Error::InconsistentConstraints { residual: res, iterations });
                }
                worst = worst.min(res);
                if tol >= 0.0 && (res <= tol || (at_round_off && res <= 1e-6)) {
                    break;
                }
                if iterations == newton {
                    if tol >= 0.0 {
                        return Err(Error::InconsistentConstraints { residual: worst, iterations });
                    }
                    break;
                }
                for k in 0..mh {
                    ws.h[k] = c.output(&ws.constraint, k);
                    for j in 0..mh {
                        ws.ad[k * mh + j] = c.output(&ws.constraint, mh + k * mh + j);
                    }
                }
                if !well_conditioned(lu_factor(&mut ws.ad[..mh * mh], mh, &mut ws.piv[..mh])) {
                    return Err(Error::ConstraintSingular { what: "coordinates", state: Vec::new() });
                }
                lu_solve(&ws.ad[..mh * mh], mh, &ws.piv[..mh], &mut ws.h[..mh], 1);
                let mut largest_step = 0.0f64;
                let mut largest_q = 0.0f64;
                for (k, &d) in self.dep_q.iter().enumerate() {
                    largest_step = largest_step.max(ws.h[k].value().abs());
                    largest_q = largest_q.max(input[d].value().abs());
                    input[d] = input[d] - ws.h[k];
                }
                at_round_off = largest_step <= 4.0 * f64::EPSILON * (1.0 + largest_q);
                iterations += 1;
            }
        } else {
            c.run(&mut ws.constraint, input);
        }
        if m == 0 {
            return Ok(iterations);
        }
        // Dependent speeds at the projected configuration (the tape above ran there).
        let oa = mh + mh * mh;
        let ob = oa + m * nu;
        for r in 0..m {
            let mut rhs = -c.output(&ws.constraint, ob + r);
            for &i in &self.ind_u {
                rhs = rhs - c.output(&ws.constraint, oa + r * nu + i) * input[nq + i];
            }
            ws.h[r] = rhs;
            for (k, &d) in self.dep_u.iter().enumerate() {
                ws.ad[r * m + k] = c.output(&ws.constraint, oa + r * nu + d);
            }
        }
        if !well_conditioned(lu_factor(&mut ws.ad[..m * m], m, &mut ws.piv[..m])) {
            return Err(Error::ConstraintSingular { what: "speeds", state: Vec::new() });
        }
        lu_solve(&ws.ad[..m * m], m, &ws.piv[..m], &mut ws.h[..m], 1);
        for (k, &d) in self.dep_u.iter().enumerate() {
            input[nq + d] = ws.h[k];
        }
        Ok(iterations)
    }

    /// A consistent state from a guess: its independent coordinates and speeds kept, the dependent ones
    /// solved for to round-off (`max |h| <= 1e-13`).
    ///
    /// # Errors
    /// As for [`ConstrainedStateDerivative::project`].
    pub fn make_consistent(&self, t: f64, guess: &[f64], p: &Parameters) -> Result<Vec<f64>, Error> {
        let mut x = guess.to_vec();
        self.project(&mut self.workspace(), t, &mut x, p, 1e-13)?;
        Ok(x)
    }
}

/// A residual tolerance: finite or infinite, but not NaN and not negative.
fn check_tolerance(tol: f64) -> Result<(), Error> {
    if tol >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidOption { what: format!("constraint tolerance {tol} (must be a number, not negative)") })
    }
}
