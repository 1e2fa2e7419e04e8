//! The compiled state derivative `x' = [q'; u']` of an [`Eom`], with `M u' = f` solved in place (any
//! numbers of coordinates and speeds).

use super::constrained::{ConstrainedScratch, Constraints};
use super::layout::{Layout, Parameters};
use super::recursive::Form;
use super::solve::{Factorization, SolveInfo, ldlt_in_place, lu_in_place};
use crate::Error;
use crate::dynamics::Eom;
use crate::numeric::compile::lower::TapeOptions;
use crate::numeric::compile::scalar::Scalar;
use crate::numeric::compile::tape::{Builder, Tape, Val, Workspace};
use crate::symbolic::Expr;

/// Condition estimates above this are [`Error::IllConditioned`] unless the limit is changed with
/// [`StateDerivative::with_condition_limit`]: past it, fewer than four significant digits of `u'` can
/// be trusted in `f64`.
pub const DEFAULT_CONDITION_LIMIT: f64 = 1e12;

/// The state derivative of an [`Eom`], compiled: one tape computes `M`, `f` and `q'` (every shared
/// subexpression once), then `u'` comes from an `L D Lᵀ` solve on preallocated storage (LU when `M` is
/// not positive definite).
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::numeric::StateDerivative;
/// let cp = symdyn::models::cart_pole();
/// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
/// let p = rhs.layout().parameters_from(&cp.parameters())?;
/// let mut ws = rhs.workspace();
/// let mut dx = [0.0; 4];
/// rhs.eval(&mut ws, 0.0, &[0.0, 0.1, 0.0, 0.0], &[0.0], &p, &mut dx)?;
/// assert_eq!(dx[0], 0.0);   // x' = u
/// assert!(dx[3] > 0.0);     // the pole falls away from upright
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct StateDerivative {
    layout: Layout,
    /// Speeds (the size of `M`).
    n: usize,
    /// Coordinates (a unit quaternion's four, a muscle's activation among them).
    nq: usize,
    /// Outputs: `M` row-major (n*n), `f` (n), `q'` (nq).
    tape: Tape,
    /// How the tape computes `M` and `f`.
    form: Form,
    /// The same, scheduled for the interpreter.
    interpreted: Tape,
    condition_limit: f64,
    mass_matrix: Vec<Expr>,
    forcing: Vec<Expr>,
    kinematic: Vec<Expr>,
    /// Coordinates that are unit quaternions (normalized by [`StateDerivative::project`]).
    quaternions: Vec<[usize; 4]>,
    /// A constrained system's constraints; its tape then computes `A` (m x nu) and the acceleration
    /// constraints' bias `a` (m) after `q'`.
    constraints: Option<Box<Constraints>>,
    /// The fused tape as machine code ([`StateDerivative::with_jit`]).
    #[cfg(feature = "jit")]
    jit: Option<std::sync::Arc<crate::numeric::emit::jit::JitFunction>>,
    /// The fused tape scheduled for the interpreter, made on first use by a simulation.
    fused: std::sync::OnceLock<Tape>,
}

/// `M` (row-major), `f` and `q'` as numbers.
pub type Evaluated = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Storage for evaluating a [`StateDerivative`] without allocating; one per thread.
#[derive(Clone, Debug)]
pub struct RhsWorkspace<S = f64> {
    pub(crate) tape: Workspace<S>,
    a: Vec<S>,
    b: Vec<S>,
    w: Vec<S>,
    d: Vec<S>,
    last: Option<SolveInfo>,
    /// The elimination's storage, for a constrained system.
    pub(crate) constrained: Option<ConstrainedScratch<S>>,
    /// The machine code's inputs and outputs (empty without it).
    #[cfg(feature = "jit")]
    pub(crate) jit_in: Vec<f64>,
    #[cfg(feature = "jit")]
    pub(crate) jit_out: Vec<f64>,
}

impl<S> RhsWorkspace<S> {
    /// How the last solve went (factorization and condition estimate).
    pub fn last_solve(&self) -> Option<SolveInfo> {
        self.last
    }
    #[cfg(feature = "jit")]
    pub(crate) fn set_last(&mut self, info: SolveInfo) {
        self.last = Some(info);
    }
}

impl StateDerivative {
    /// Compiles the state derivative of `eom` with its own [`Layout`].
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] when the equations use a symbol outside the layout (a `q''`, an undeclared
    /// function of time); [`Error::Undefined`] for an undefined expression.
    pub fn new(eom: &Eom) -> Result<StateDerivative, Error> {
        StateDerivative::with_layout(eom, Layout::of(eom))
    }

    /// Compiles with a chosen layout (for example [`Layout::with_parameter_order`]).
    ///
    /// # Errors
    /// As for [`StateDerivative::new`]; [`Error::LengthMismatch`] when the layout is of another system.
    pub fn with_layout(eom: &Eom, layout: Layout) -> Result<StateDerivative, Error> {
        StateDerivative::with_options(eom, layout, &TapeOptions::default())
    }

    /// Compiles with a chosen layout and lowering options.
    ///
    /// # Errors
    /// As for [`StateDerivative::with_layout`]. Coordinates and speeds need not be as many (a free
    /// joint's quaternion, a muscle's activation state): `x = [q; u]` with `q' = N(q) u + n` from the
    /// kinematic equations. Equations with constraints compile to Kane's equations in the independent
    /// speeds (see [`StateDerivative`]).
    pub fn with_options(eom: &Eom, layout: Layout, options: &TapeOptions) -> Result<StateDerivative, Error> {
        let n = eom.speeds().len();
        let nq = eom.coordinates().len();
        if layout.coordinates() != eom.coordinates() || layout.speeds() != eom.speeds() {
            return Err(Error::LengthMismatch { what: "layout states", expected: nq + n, got: layout.n_states() });
        }
        let mass_matrix: Vec<Expr> =
            (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| eom.mass_matrix()[(i, j)].clone()).collect();
        let forcing: Vec<Expr> = eom.forcing().iter().cloned().collect();
        let kinematic = eom.kinematic_equations().to_vec();
        let mut roots = mass_matrix.clone();
        roots.extend(forcing.iter().cloned());
        roots.extend(kinematic.iter().cloned());
        let (tape, form, constraints) = match eom.constraints() {
            None => {
                let (tape, form) = match recursion_first(eom, &layout, options, &roots)? {
                    Some(tape) => (tape, Form::Recursive),
                    None => {
                        let expanded = crate::numeric::compile::lower::lower(
                            &roots,
                            layout.n_compiled_inputs(),
                            &|e| layout.leaf_slot(e),
                            options,
                        )?;
                        prefer_recursion(eom, &layout, options, expanded)?
                    }
                };
                (tape, form, None)
            }
            Some(_) => {
                let (tape, c) = Constraints::compile(eom, &layout, roots, options)?;
                (tape, Form::Expanded, Some(Box::new(c)))
            }
        };
        let interpreted = tape.for_interpreter();
        Ok(StateDerivative {
            layout,
            n,
            nq,
            tape,
            form,
            interpreted,
            condition_limit: DEFAULT_CONDITION_LIMIT,
            mass_matrix,
            forcing,
            kinematic,
            quaternions: eom.unit_quaternions().to_vec(),
            constraints,
            #[cfg(feature = "jit")]
            jit: None,
            fused: std::sync::OnceLock::new(),
        })
    }

    /// The same function with another condition limit (`f64::INFINITY` turns the check off; a singular
    /// matrix is still an error).
    pub fn with_condition_limit(mut self, limit: f64) -> StateDerivative {
        self.condition_limit = limit;
        self
    }

    /// How `M` and `f` are computed: from the expanded expressions, or by recursion over the
    /// model's tree (a branched robot's is shorter; see [`Form`]).
    pub fn form(&self) -> Form {
        self.form
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// Degrees of freedom: the number of speeds (the size of `M`).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The tape of `M` (row-major), `f` and `q'` (then, for a constrained system, `A` row-major and
    /// the acceleration constraints' bias `a`, with `A u' + a = 0`).
    pub fn tape(&self) -> &Tape {
        &self.tape
    }
    /// The symbolic entries the tape computes: `M` row-major, `f`, `q'`.
    pub fn expressions(&self) -> Vec<Expr> {
        let mut v = self.mass_matrix.clone();
        v.extend(self.forcing.iter().cloned());
        v.extend(self.kinematic.iter().cloned());
        v
    }
    /// The condition limit in force.
    pub fn condition_limit(&self) -> f64 {
        self.condition_limit
    }

    /// Fresh storage for evaluation on the scalar `S` (`f64`, or [`crate::numeric::Dual`] for derivatives).
    pub fn workspace_for<S: Scalar>(&self) -> RhsWorkspace<S> {
        let n = self.n;
        RhsWorkspace {
            tape: self.interpreted.workspace(),
            a: vec![S::from_f64(0.0); n * n],
            b: vec![S::from_f64(0.0); n],
            w: vec![S::from_f64(0.0); n * n],
            d: vec![S::from_f64(0.0); n],
            last: None,
            constrained: self.constraints.as_ref().map(|c| c.scratch(&self.tape, n, self.layout.n_compiled_inputs())),
            #[cfg(feature = "jit")]
            jit_in: Vec::with_capacity(if self.jit.is_some() { self.layout.n_compiled_inputs() } else { 0 }),
            #[cfg(feature = "jit")]
            jit_out: vec![0.0; self.jit.as_ref().map_or(0, |f| f.n_outputs())],
        }
    }

    /// Fresh `f64` storage.
    pub fn workspace(&self) -> RhsWorkspace<f64> {
        self.workspace_for()
    }

    /// Every check of a call's arguments, in the order the errors are reported; returns the parameter
    /// values. Shared by every back-end's entry point.
    pub(crate) fn check_call<'p>(
        &self,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &'p Parameters,
        dx_len: usize,
    ) -> Result<&'p [f64], Error> {
        self.check_lengths(x.len(), r, dx_len)?;
        self.layout.check_state(x)?;
        if !t.is_finite() {
            return Err(Error::NonFiniteValue { what: "t", index: 0, value: t });
        }
        p.check(&self.layout)
    }

    fn check_lengths(&self, x: usize, r: &[f64], dx: usize) -> Result<(), Error> {
        let ns = self.layout.n_states();
        if x != ns {
            return Err(Error::LengthMismatch { what: "state", expected: ns, got: x });
        }
        if dx != ns {
            return Err(Error::LengthMismatch { what: "state derivative", expected: ns, got: dx });
        }
        if r.len() != self.layout.n_inputs() {
            return Err(Error::LengthMismatch { what: "inputs", expected: self.layout.n_inputs(), got: r.len() });
        }
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteValue { what: "inputs", index: i, value: r[i] });
        }
        Ok(())
    }

    /// `x' = [q'; u']` at time `t`, state `x`, inputs `r` and parameters `p`, into `dx`; no allocation.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`]; [`Error::NonFiniteState`] naming a NaN or infinite state, and
    /// [`Error::NonFiniteValue`] for inputs or time; [`Error::LayoutMismatch`] for parameters of another
    /// layout; [`Error::SingularMassMatrix`] and [`Error::IllConditioned`] naming the state; and
    /// [`Error::NonFinite`] when a result overflows.
    pub fn eval(
        &self,
        ws: &mut RhsWorkspace<f64>,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        dx: &mut [f64],
    ) -> Result<(), Error> {
        self.check_workspace(ws)?;
        let pv = self.check_call(t, x, r, p, dx.len())?;
        #[cfg(feature = "jit")]
        if let Some(f) = &self.jit {
            self.eval_jit(f, ws, t, x, r, pv, dx)?;
            return self.check_result(x, dx);
        }
        self.eval_interpreted(ws, t, x, r, pv, dx)?;
        self.check_result(x, dx)
    }

    /// `x'` by the interpreter, the arguments checked.
    pub(crate) fn eval_interpreted(
        &self,
        ws: &mut RhsWorkspace<f64>,
        t: f64,
        x: &[f64],
        r: &[f64],
        pv: &[f64],
        dx: &mut [f64],
    ) -> Result<(), Error> {
        let slots = ws.tape.inputs_mut(self.layout.n_compiled_inputs());
        for (s, v) in slots.iter_mut().zip(x.iter().chain(r).chain(pv).chain(std::iter::once(&t))) {
            *s = *v;
        }
        self.solve_into(ws, dx).map_err(|e| self.with_state(e, x))
    }

    fn check_result(&self, x: &[f64], dx: &[f64]) -> Result<(), Error> {
        if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: dx[i],
                expr: format!("d/dt {} at {}", self.layout.state_names()[i], self.layout.describe_state(x)),
            });
        }
        Ok(())
    }

    #[cfg(feature = "jit")]
    pub(crate) fn set_jit(&mut self, f: Option<std::sync::Arc<crate::numeric::emit::jit::JitFunction>>) {
        self.jit = f;
    }
    #[cfg(feature = "jit")]
    pub(crate) fn jit(&self) -> Option<&crate::numeric::emit::jit::JitFunction> {
        self.jit.as_deref()
    }

    /// The same on any scalar, with the compiled inputs `[x; r; p; t]` already in place: for dual
    /// numbers, seed the derivative parts of `input` and read them off `dx`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], and singular or ill-conditioned mass matrices as for
    /// [`StateDerivative::eval`] (with the state as given).
    pub fn eval_inputs<S: Scalar>(&self, ws: &mut RhsWorkspace<S>, input: &[S], dx: &mut [S]) -> Result<(), Error> {
        let ni = self.layout.n_compiled_inputs();
        if input.len() != ni {
            return Err(Error::LengthMismatch { what: "compiled inputs", expected: ni, got: input.len() });
        }
        let ns = self.nq + self.n;
        if dx.len() != ns {
            return Err(Error::LengthMismatch { what: "state derivative", expected: ns, got: dx.len() });
        }
        self.check_workspace(ws)?;
        ws.tape.inputs_mut(ni).copy_from_slice(input);
        self.solve_into(ws, dx).map_err(|e| {
            let x: Vec<f64> = input[..ns].iter().map(|v| v.value()).collect();
            self.with_state(e, &x)
        })
    }

    pub(crate) fn with_state(&self, e: Error, x: &[f64]) -> Error {
        match e {
            Error::SingularMassMatrix { .. } => Error::SingularMassMatrix { state: self.layout.describe_state(x) },
            Error::IllConditioned { estimate, limit, .. } => {
                Error::IllConditioned { estimate, limit, state: self.layout.describe_state(x) }
            }
            Error::ConstraintSingular { what, .. } => Error::ConstraintSingular { what, state: x.to_vec() },
            other => other,
        }
    }

    pub(crate) fn check_workspace<S>(&self, ws: &RhsWorkspace<S>) -> Result<(), Error> {
        let n = self.n;
        let want = self.interpreted.n_slots();
        let constraints_match = match (&self.constraints, &ws.constrained) {
            (None, None) => true,
            (Some(c), Some(w)) => c.owns(w),
            _ => false,
        };
        if !ws.tape.belongs_to(&self.interpreted) || !constraints_match {
            return Err(Error::ForeignWorkspace { what: "state derivative", maker: "workspace" });
        }
        if ws.tape.len() != want || ws.a.len() != n * n || ws.b.len() != n || ws.w.len() != n * n || ws.d.len() != n {
            return Err(Error::LengthMismatch {
                what: "workspace (made by another function)",
                expected: want,
                got: ws.tape.len(),
            });
        }
        Ok(())
    }

    /// The state derivative from the compiled inputs already in `ws`'s tape workspace.
    pub(crate) fn solve_into<S: Scalar>(&self, ws: &mut RhsWorkspace<S>, dx: &mut [S]) -> Result<(), Error> {
        let n = self.n;
        let tape = &self.interpreted;
        tape.run_in_place(&mut ws.tape);
        if let Some(c) = &self.constraints {
            return c.solve(tape, ws, n, self.nq, self.condition_limit, dx);
        }
        // M and f from the tape's outputs into the solve's storage (again for LU, after L D Lᵀ overwrote it).
        let load = |ws: &mut RhsWorkspace<S>| {
            for k in 0..n * n {
                ws.a[k] = tape.output(&ws.tape, k);
            }
            for k in 0..n {
                ws.b[k] = tape.output(&ws.tape, n * n + k);
            }
        };
        load(ws);
        let nq = self.nq;
        for k in 0..nq {
            dx[k] = tape.output(&ws.tape, n * n + n + k);
        }
        let info = match ldlt_in_place(&mut ws.a, n, &mut ws.b, &mut ws.w, &mut ws.d) {
            Some(c) => SolveInfo { factorization: Factorization::Ldlt, condition: c },
            None => {
                load(ws);
                match lu_in_place(&mut ws.a, n, &mut ws.b) {
                    Some(c) => SolveInfo { factorization: Factorization::Lu, condition: c },
                    None => return Err(Error::SingularMassMatrix { state: String::new() }),
                }
            }
        };
        ws.last = Some(info);
        if info.condition.is_nan() || info.condition > self.condition_limit {
            return Err(Error::IllConditioned {
                estimate: info.condition,
                limit: self.condition_limit,
                state: String::new(),
            });
        }
        dx[nq..nq + n].copy_from_slice(&ws.b);
        Ok(())
    }

    /// `M` (row-major), `f` and `q'` at a state, without solving.
    ///
    /// # Errors
    /// As for [`StateDerivative::eval`], less the solve's.
    pub fn mass_matrix_and_forcing(&self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<Evaluated, Error> {
        self.check_lengths(x.len(), r, x.len())?;
        self.layout.check_state(x)?;
        let pv = p.check(&self.layout)?;
        let mut input = x.to_vec();
        input.extend_from_slice(r);
        input.extend_from_slice(pv);
        input.push(t);
        let mut ws = self.tape.workspace::<f64>();
        let mut out = vec![0.0; self.tape.n_outputs()];
        self.tape.eval(&mut ws, &input, &mut out)?;
        let n = self.n;
        Ok((out[..n * n].to_vec(), out[n * n..n * n + n].to_vec(), out[n * n + n..n * n + n + self.nq].to_vec()))
    }

    /// One tape computing `[q'; u'; d]` from `[x; r; p; t]`, with `M u' = f` solved by an unrolled
    /// `L D Lᵀ` factorization whose pivots `d` are the last outputs: what the emitted Rust and C, the
    /// batches and the JIT run. For a constrained system the elimination is unrolled too: `A_d` solved
    /// by Householder QR (stable without pivoting; its `|R_kk|` are the last outputs, after the `L D Lᵀ`
    /// pivots of `Nᵀ M N`), then Kane's equations in the independent speeds; the interpreter runs the
    /// same operations. A caller checks the pivots with [`StateDerivative::check_pivots`]; where `M`'s
    /// fail, [`StateDerivative::eval`] (LU with pivoting) is the way.
    pub fn fused_tape(&self) -> Tape {
        let (n, nq) = (self.n, self.nq);
        let (mut b, outs) = self.tape.to_builder();
        let mut out: Vec<Val> = outs[n * n + n..n * n + n + nq].to_vec();
        match self.constraints() {
            None => {
                let (u, d) = ldlt_unrolled(&mut b, n, &outs[..n * n], outs[n * n..n * n + n].to_vec());
                out.extend(u);
                out.extend(d);
            }
            Some(c) => {
                let (u, d, da) = c.fused_solve(&mut b, &outs, n, nq);
                out.extend(u);
                out.extend(d);
                out.extend(da);
            }
        }
        b.finish(&out)
    }

    /// The fused tape for the interpreter, made once and kept: what [`crate::numeric::MechanicalSystem`]
    /// runs (checking its pivots, and falling back to [`StateDerivative::eval`] where they fail).
    pub(crate) fn fused_for_interpreter(&self) -> &Tape {
        self.fused.get_or_init(|| self.fused_tape().for_interpreter())
    }

    /// Whether a simulation should run the fused tape: an unconstrained system evaluated by the
    /// interpreter (machine code, when there is some, is the fused tape already).
    pub(crate) fn prefers_fused(&self) -> bool {
        #[cfg(feature = "jit")]
        if self.jit.is_some() {
            return false;
        }
        self.constraints.is_none()
    }

    /// How many pivots [`StateDerivative::fused_tape`] outputs after `x'`: those of the (reduced)
    /// mass matrix, then those of the constraints' dependent block (none without constraints).
    pub fn n_pivots(&self) -> (usize, usize) {
        self.constraints().map_or((self.n, 0), |c| c.n_pivots())
    }

    pub(crate) fn constraints(&self) -> Option<&Constraints> {
        self.constraints.as_deref()
    }

    pub(crate) fn quaternions(&self) -> &[[usize; 4]] {
        &self.quaternions
    }

    /// Checks the pivots of [`StateDerivative::fused_tape`] (all of them, in its order): the condition
    /// estimate `max d / min d` of the mass matrix, or the error for a non-positive pivot or an
    /// estimate over the limit; for a constrained system also the `|R_kk|` of `A_d`'s QR, whose ratio
    /// must stay below `1e12` (past it the split into dependent and independent speeds is singular).
    ///
    /// # Errors
    /// [`Error::SingularMassMatrix`], [`Error::IllConditioned`]; [`Error::ConstraintSingular`] for
    /// `A_d`'s pivots.
    pub fn check_pivots(&self, d: &[f64], x: &[f64]) -> Result<f64, Error> {
        let (nm, na) = self.n_pivots();
        if na > 0 && !super::constrained::qr_well_conditioned(d[nm..nm + na].iter().copied()) {
            return Err(Error::ConstraintSingular { what: "speeds", state: x.to_vec() });
        }
        let (lo, hi) = super::solve::min_max(d[..nm].iter().copied());
        if lo.is_nan() || lo <= 0.0 || !hi.is_finite() {
            return Err(Error::SingularMassMatrix { state: self.layout.describe_state(x) });
        }
        let c = hi / lo;
        if c.is_nan() || c > self.condition_limit {
            return Err(Error::IllConditioned {
                estimate: c,
                limit: self.condition_limit,
                state: self.layout.describe_state(x),
            });
        }
        Ok(c)
    }
}

/// The recursive tape without lowering the expanded `M` and `f` at all, where the recursion is
/// plainly the shorter (the expressions lowered directly more than 1.2 times its fused operations: lowering
/// a URDF arm's decimals took 120 ms where the recursion takes 2) and gives the same values as the
/// expressions at three points.
fn recursion_first(eom: &Eom, layout: &Layout, options: &TapeOptions, roots: &[Expr]) -> Result<Option<Tape>, Error> {
    let Some(tree) = eom.tree_form() else { return Ok(None) };
    let n = eom.speeds().len();
    let recursive =
        super::recursive::recursive_tape(eom, tree, layout, options, super::recursive::Program::StateDerivative)?;
    // The expressions lowered directly (linear in their size, no sharing pass) bound what the sharing
    // pass would give from above; where that bound is well beyond the recursion, skip the pass (on the
    // published robots the pass then always chose the recursion anyway: UR5 1.24, ANYmal 1.31, Z1 1.61,
    // a floating quadruped 1.39 times; its cost was 40-560 ms).
    let direct =
        crate::numeric::compile::direct::lower_direct(roots, layout.n_compiled_inputs(), &|e| layout.leaf_slot(e))?;
    let (direct_ops, recursive_ops) =
        (super::recursive::fused_operations(&direct, n), super::recursive::fused_operations(&recursive, n));
    if 5 * direct_ops <= 6 * recursive_ops {
        return Ok(None);
    }
    Ok(super::recursive::agrees_with(roots, &recursive, eom, layout).then_some(recursive))
}

/// The tape of `[M; f; q']` to run: the expanded one, or where the model is a tree
/// ([`Eom`]'s tree form) the recursive one when it is the same function and its fused program is
/// shorter (a branched robot's is; a planar chain's expanded `M` and `f` are often shorter still).
fn prefer_recursion(eom: &Eom, layout: &Layout, options: &TapeOptions, expanded: Tape) -> Result<(Tape, Form), Error> {
    let Some(tree) = eom.tree_form() else { return Ok((expanded, Form::Expanded)) };
    let n = eom.speeds().len();
    let recursive =
        super::recursive::recursive_tape(eom, tree, layout, options, super::recursive::Program::StateDerivative)?;
    if !super::recursive::agree(&expanded, &recursive, eom, layout) {
        return Ok((expanded, Form::Expanded));
    }
    let (e, r) = (super::recursive::fused_operations(&expanded, n), super::recursive::fused_operations(&recursive, n));
    Ok(if r < e { (recursive, Form::Recursive) } else { (expanded, Form::Expanded) })
}

/// The order in which to eliminate the unknowns of `M x = f` (`m` row-major, lower triangle read):
/// the given one, or the reverse where that fills fewer entries of `L`. For a tree whose speeds come
/// parents first (as a system's joints do) `M_ij` vanishes unless one speed's body is an ancestor of
/// the other's, and eliminating from the leaves up fills nothing (Featherstone's `Lᵀ D L`): the cost
/// goes by depth instead of `n³`. Structural zeros are the builder's constant zeros.
fn elimination_order(b: &Builder, n: usize, m: &[Val]) -> Vec<usize> {
    let zero = |i: usize, j: usize| {
        let (a, c) = if i >= j { (i, j) } else { (j, i) };
        b.const_value(m[a * n + c]) == Some(0.0)
    };
    let fill = |order: &[usize]| -> usize {
        // The pattern of L for this order by symbolic elimination.
        let mut nz: Vec<Vec<bool>> =
            (0..n).map(|i| (0..n).map(|j| j < i && !zero(order[i], order[j])).collect()).collect();
        let mut count = 0;
        for j in 0..n {
            let col: Vec<usize> = (j + 1..n).filter(|&i| nz[i][j]).collect();
            count += col.len();
            for (a, &i) in col.iter().enumerate() {
                for &k in &col[..a] {
                    nz[i][k] = true;
                }
            }
        }
        count
    };
    let forward: Vec<usize> = (0..n).collect();
    let reverse: Vec<usize> = (0..n).rev().collect();
    if n > 2 && fill(&reverse) < fill(&forward) { reverse } else { forward }
}

/// `M x = f` solved by an unrolled `L D Lᵀ` on a tape builder (`m` row-major `n x n`, only its lower
/// triangle read): the solution and the pivots `d` (in elimination order, see `elimination_order`).
/// Products with a structural zero fold away on the builder, so a sparse `M` costs what its factor's
/// entries cost.
pub(crate) fn ldlt_unrolled(b: &mut Builder, n: usize, m: &[Val], f: Vec<Val>) -> (Vec<Val>, Vec<Val>) {
    let order = elimination_order(b, n, m);
    let m = |i: usize, j: usize| {
        let (a, c) = (order[i], order[j]);
        if a >= c { m[a * n + c] } else { m[c * n + a] }
    };
    let f: Vec<Val> = order.iter().map(|&k| f[k]).collect();
    // W[i][j] = L[i][j] d[j], kept unscaled so that no product L d is formed twice.
    let mut w = vec![vec![None::<Val>; n]; n];
    let mut l = vec![vec![None::<Val>; n]; n];
    let mut d: Vec<Val> = Vec::with_capacity(n);
    let mut inv_d: Vec<Val> = Vec::with_capacity(n);
    for j in 0..n {
        let mut s = m(j, j);
        for k in 0..j {
            let t = b.mul(w[j][k].expect("set"), l[j][k].expect("set"));
            s = b.sub(s, t);
        }
        d.push(s);
        let one = b.constant(1.0);
        inv_d.push(b.div(one, s));
        for i in j + 1..n {
            let mut s = m(i, j);
            for k in 0..j {
                let t = b.mul(w[i][k].expect("set"), l[j][k].expect("set"));
                s = b.sub(s, t);
            }
            w[i][j] = Some(s);
            l[i][j] = Some(b.mul(s, inv_d[j]));
        }
    }
    let mut y: Vec<Val> = Vec::with_capacity(n);
    for (i, fi) in f.iter().enumerate() {
        let mut s = *fi;
        for k in 0..i {
            let t = b.mul(l[i][k].expect("set"), y[k]);
            s = b.sub(s, t);
        }
        y.push(s);
    }
    let mut xs: Vec<Val> = y.iter().zip(&inv_d).map(|(y, i)| b.mul(*y, *i)).collect();
    for i in (0..n).rev() {
        let mut s = xs[i];
        for k in i + 1..n {
            let t = b.mul(l[k][i].expect("set"), xs[k]);
            s = b.sub(s, t);
        }
        xs[i] = s;
    }
    let mut x = xs.clone();
    for (k, v) in order.iter().zip(&xs) {
        x[*k] = *v;
    }
    (x, d)
}
