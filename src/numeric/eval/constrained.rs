//! A constrained system's part of a [`StateDerivative`]: the elimination of the dependent speeds in
//! every evaluation (Kane's equations in the independent speeds), the same elimination unrolled into
//! the fused tape that emitted code and the JIT run, and the projection that keeps a state on its
//! constraint manifold, with the residuals and multipliers.
//!
//! With the constraints `A u + b = 0` split into dependent speeds `u_d` and independent `u_i`, the
//! motions they allow are `u = N u_i + c` with `N = [I; C]`, `C = -A_d⁻¹ A_i`. Each evaluation forms
//! `C` and the acceleration constraints' particular solution numerically (one LU of `A_d`, no symbolic
//! inverse), then `Nᵀ M N u_i' = Nᵀ (f - M u0')` and `u_d' = C u_i' + u0'_d`.

use super::layout::{Layout, Parameters};
use super::rhs::{RhsWorkspace, StateDerivative, ldlt_unrolled};
use super::solve::{ldlt_in_place, lu_factor, lu_solve};
use crate::Error;
use crate::dynamics::Eom;
use crate::numeric::compile::lower::TapeOptions;
use crate::numeric::compile::scalar::Scalar;
use crate::numeric::compile::tape::{Builder, Tape, Val, Workspace};
use crate::symbolic::{Expr, Func};
use nalgebra::{DMatrix, DVector};

/// What a [`StateDerivative`] keeps of a constrained [`Eom`]'s constraints.
#[derive(Clone, Debug)]
pub(crate) struct Constraints {
    /// Velocity constraints (rows of `A`), configuration constraints' derivatives first.
    m: usize,
    /// Configuration constraints.
    mh: usize,
    dep_q: Vec<usize>,
    ind_q: Vec<usize>,
    dep_u: Vec<usize>,
    ind_u: Vec<usize>,
    /// `h` (mh), `dh/dq_d` (mh x mh), `A` (m x nu), `b` (m), scheduled for the interpreter.
    constraint: Tape,
}

/// The elimination's storage in a [`RhsWorkspace`] of a constrained system.
#[derive(Clone, Debug)]
pub(crate) struct ConstrainedScratch<S> {
    constraint: Workspace<S>,
    /// The dynamics program's outputs: `M`, `f`, `q'`, `A`, `a`.
    out: Vec<S>,
    /// The compiled inputs, for the constraint program.
    input: Vec<S>,
    /// `A_d` (m x m; `dh/dq_d`, mh x mh, in the projection), factored in place.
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
    /// The QR's `|R_kk|`.
    norms: Vec<S>,
    /// `L D Lᵀ` scratch: `ni x ni` and `ni`.
    lw: Vec<S>,
    ld: Vec<S>,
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

/// Ratios of the `|R_kk|` of `A_d`'s Householder QR above this are a singular split at the state.
pub(crate) const QR_CONDITION_LIMIT: f64 = CONSTRAINT_CONDITION_LIMIT;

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
    opts: &TapeOptions,
) -> Result<Tape, Error> {
    let direct = crate::numeric::compile::direct::lower_direct(roots, n_inputs, slot)?;
    let refs: Vec<&Expr> = roots.iter().collect();
    let size = crate::symbolic::postorder(&refs, |_| true).len();
    if size <= SHARING_PASS_LIMIT {
        let shared = crate::numeric::compile::lower::lower(roots, n_inputs, slot, opts)?;
        if shared.operation_count() < direct.operation_count() {
            return Ok(shared);
        }
    }
    Ok(direct)
}

impl Constraints {
    /// The dynamics program (`roots` = `M`, `f`, `q'`, then `A` and `a` appended) and the constraints.
    pub(crate) fn compile(
        eom: &Eom,
        layout: &Layout,
        mut roots: Vec<Expr>,
        opts: &TapeOptions,
    ) -> Result<(Tape, Constraints), Error> {
        let nq = eom.coordinates().len();
        let nu = eom.speeds().len();
        let c = eom.constraints().expect("called for constrained equations");
        let (h, dep_q, a, b, acc, dep_u) = (
            c.configuration().to_vec(),
            c.dependent_coordinates().to_vec(),
            c.matrix().clone(),
            c.bias().to_vec(),
            c.acceleration_bias().to_vec(),
            c.dependent_speeds().to_vec(),
        );
        let m = a.nrows();
        let mh = h.len();
        let ind_q = (0..nq).filter(|i| !dep_q.contains(i)).collect();
        let ind_u: Vec<usize> = (0..nu).filter(|i| !dep_u.contains(i)).collect();
        let a_rows: Vec<Expr> =
            (0..m).flat_map(|r| (0..nu).map(move |c| (r, c))).map(|(r, c)| a[(r, c)].clone()).collect();
        roots.extend(a_rows.iter().cloned());
        roots.extend(acc);
        let slot = |e: &Expr| layout.leaf_slot(e);
        let dynamics = compile(&roots, layout.n_compiled_inputs(), &slot, opts)?;
        let mut croots = h.clone();
        for hr in &h {
            for &d in &dep_q {
                let (s, o) = eom.coordinates()[d].as_symbol().expect("coordinates are leaves");
                croots.push(hr.diff_symbol(s, o));
            }
        }
        croots.extend(a_rows);
        croots.extend(b);
        let constraint = compile(&croots, layout.n_compiled_inputs(), &slot, opts)?.for_interpreter();
        let c = Constraints { m, mh, dep_q, ind_q, dep_u, ind_u, constraint };
        Ok((dynamics, c))
    }

    /// Fresh elimination storage (`dynamics`: the state derivative's tape).
    pub(crate) fn scratch<S: Scalar>(&self, dynamics: &Tape, nu: usize, n_inputs: usize) -> ConstrainedScratch<S> {
        let z = S::from_f64(0.0);
        let (m, ni) = (self.m, self.ind_u.len());
        let k = m.max(self.mh);
        ConstrainedScratch {
            constraint: self.constraint.workspace(),
            out: vec![z; dynamics.n_outputs()],
            input: vec![z; n_inputs],
            ad: vec![z; k * k],
            piv: vec![0; k],
            cw: vec![z; k * (ni + 1)],
            mn: vec![z; nu * ni],
            mt: vec![z; ni * ni],
            ft: vec![z; ni],
            g: vec![z; nu],
            pivm: vec![0; ni],
            norms: vec![z; m],
            lw: vec![z; ni * ni],
            ld: vec![z; ni],
            h: vec![z; k],
        }
    }

    /// Whether `w` was made for these constraints.
    pub(crate) fn owns<S>(&self, w: &ConstrainedScratch<S>) -> bool {
        w.constraint.belongs_to(&self.constraint) && w.mt.len() == self.ind_u.len() * self.ind_u.len()
    }

    /// Pivots the fused tape outputs after `x'`: the reduced mass matrix's, then `A_d`'s.
    pub(crate) fn n_pivots(&self) -> (usize, usize) {
        (self.ind_u.len(), self.m)
    }

    /// `x'` from the dynamics program's outputs (the program has run in `ws`'s tape workspace).
    pub(crate) fn solve<S: Scalar>(
        &self,
        tape: &Tape,
        ws: &mut RhsWorkspace<S>,
        nu: usize,
        nq: usize,
        condition_limit: f64,
        dx: &mut [S],
    ) -> Result<(), Error> {
        let w =
            ws.constrained.as_mut().ok_or(Error::ForeignWorkspace { what: "state derivative", maker: "workspace" })?;
        for k in 0..w.out.len() {
            w.out[k] = tape.output(&ws.tape, k);
        }
        self.solve_from_outputs(w, nu, nq, condition_limit, dx)
    }

    fn solve_from_outputs<S: Scalar>(
        &self,
        w: &mut ConstrainedScratch<S>,
        nu: usize,
        nq: usize,
        condition_limit: f64,
        dx: &mut [S],
    ) -> Result<(), Error> {
        let m = self.m;
        let ni = self.ind_u.len();
        let (om, of, ok, oa, oacc) = (0, nu * nu, nu * nu + nu, nu * nu + nu + nq, nu * nu + nu + nq + m * nu);
        dx[..nq].copy_from_slice(&w.out[ok..ok + nq]);
        // [C | u0'_d] from A_d [C | u0'_d] = -[A_i | a].
        for r in 0..m {
            for (k, &d) in self.dep_u.iter().enumerate() {
                w.ad[r * m + k] = w.out[oa + r * nu + d];
            }
            for (k, &i) in self.ind_u.iter().enumerate() {
                w.cw[r * (ni + 1) + k] = -w.out[oa + r * nu + i];
            }
            w.cw[r * (ni + 1) + ni] = -w.out[oacc + r];
        }
        if m > 0 {
            // The fused tape's own elimination, the same operations in the same order (every back-end
            // computes the same numbers): Householder QR of A_d, stable without pivoting.
            // In place: `ad` becomes R, `cw` the solution.
            householder_solve(&mut Direct, &mut w.ad[..m * m], m, &mut w.cw[..m * (ni + 1)], ni + 1, &mut w.norms);
            if !qr_well_conditioned(w.norms.iter().map(|v| v.value())) {
                return Err(Error::ConstraintSingular { what: "speeds", state: Vec::new() });
            }
        }
        // M N, column by column: M[:, i_j] + sum_k M[:, d_k] C[k][j].
        for row in 0..nu {
            for (j, &ij) in self.ind_u.iter().enumerate() {
                let mut acc = w.out[om + row * nu + ij];
                for (k, &d) in self.dep_u.iter().enumerate() {
                    acc = acc + w.out[om + row * nu + d] * w.cw[k * (ni + 1) + j];
                }
                w.mn[row * ni + j] = acc;
            }
            // g = f - M u0', u0' nonzero in the dependent entries only.
            let mut g = w.out[of + row];
            for (k, &d) in self.dep_u.iter().enumerate() {
                g = g - w.out[om + row * nu + d] * w.cw[k * (ni + 1) + ni];
            }
            w.g[row] = g;
        }
        // Nᵀ M N is symmetric positive definite where M is: L D Lᵀ (the fused tape's algorithm), LU
        // with pivoting where a pivot is not positive.
        self.reduce(w);
        let cond = match ldlt_in_place(&mut w.mt, ni, &mut w.ft, &mut w.lw, &mut w.ld) {
            Some(c) => c,
            None => {
                self.reduce(w);
                let Some(c) = lu_factor(&mut w.mt, ni, &mut w.pivm) else {
                    return Err(Error::SingularMassMatrix { state: String::new() });
                };
                lu_solve(&w.mt, ni, &w.pivm, &mut w.ft, 1);
                c
            }
        };
        if cond.is_nan() || cond > condition_limit {
            return Err(Error::IllConditioned { estimate: cond, limit: condition_limit, state: String::new() });
        }
        for (a, &ia) in self.ind_u.iter().enumerate() {
            dx[nq + ia] = w.ft[a];
        }
        for (k, &d) in self.dep_u.iter().enumerate() {
            let mut acc = w.cw[k * (ni + 1) + ni];
            for a in 0..ni {
                acc = acc + w.cw[k * (ni + 1) + a] * w.ft[a];
            }
            dx[nq + d] = acc;
        }
        Ok(())
    }

    /// `Nᵀ (M N)` into `mt` and `Nᵀ g` into `ft`, from `mn`, `g` and `C` in `cw`.
    fn reduce<S: Scalar>(&self, w: &mut ConstrainedScratch<S>) {
        let ni = self.ind_u.len();
        for (a, &ia) in self.ind_u.iter().enumerate() {
            for b in 0..ni {
                let mut acc = w.mn[ia * ni + b];
                for (k, &d) in self.dep_u.iter().enumerate() {
                    acc = acc + w.cw[k * (ni + 1) + a] * w.mn[d * ni + b];
                }
                w.mt[a * ni + b] = acc;
            }
            let mut acc = w.g[ia];
            for (k, &d) in self.dep_u.iter().enumerate() {
                acc = acc + w.cw[k * (ni + 1) + a] * w.g[d];
            }
            w.ft[a] = acc;
        }
    }

    /// The elimination unrolled on the fused tape's builder, from the dynamics program's outputs
    /// `outs`: `u'` in the speeds' order, the reduced mass matrix's `L D Lᵀ` pivots and the `|R_kk|`
    /// of `A_d`'s Householder QR ([`householder_solve`]).
    pub(crate) fn fused_solve(
        &self,
        b: &mut Builder,
        outs: &[Val],
        nu: usize,
        nq: usize,
    ) -> (Vec<Val>, Vec<Val>, Vec<Val>) {
        let m = self.m;
        let ni = self.ind_u.len();
        let (oa, oacc) = (nu * nu + nu + nq, nu * nu + nu + nq + m * nu);
        let mat = |i: usize, j: usize| outs[i * nu + j];
        // A_d [C | u0'_d] = -[A_i | a] by Householder QR, as the interpreter solves it.
        let k1 = ni + 1;
        let mut lu: Vec<Val> = (0..m).flat_map(|r| self.dep_u.iter().map(move |&d| outs[oa + r * nu + d])).collect();
        let mut flat: Vec<Val> = Vec::with_capacity(m * k1);
        for r in 0..m {
            for &i in &self.ind_u {
                flat.push(b.neg(outs[oa + r * nu + i]));
            }
            flat.push(b.neg(outs[oacc + r]));
        }
        let mut abs_pivots = vec![b.constant(0.0); m];
        householder_solve(&mut *b, &mut lu, m, &mut flat, k1, &mut abs_pivots);
        // Row k: dependent speed k's [C_k | u0'_dk].
        let cw: Vec<Vec<Val>> = flat.chunks(k1).map(|c| c.to_vec()).collect();
        // M N and g = f - M u0'.
        let mut mn = vec![vec![b.constant(0.0); ni]; nu];
        let mut g = Vec::with_capacity(nu);
        for row in 0..nu {
            for (j, &ij) in self.ind_u.iter().enumerate() {
                let mut acc = mat(row, ij);
                for (k, &d) in self.dep_u.iter().enumerate() {
                    let t = b.mul(mat(row, d), cw[k][j]);
                    acc = b.add(acc, t);
                }
                mn[row][j] = acc;
            }
            let mut acc = outs[nu * nu + row];
            for (k, &d) in self.dep_u.iter().enumerate() {
                let t = b.mul(mat(row, d), cw[k][ni]);
                acc = b.sub(acc, t);
            }
            g.push(acc);
        }
        // Nᵀ M N (lower triangle: all the factorization reads) and Nᵀ g.
        let zero = b.constant(0.0);
        let mut mt = vec![zero; ni * ni];
        let mut ft = Vec::with_capacity(ni);
        for (a, &ia) in self.ind_u.iter().enumerate() {
            for c in 0..=a {
                let mut acc = mn[ia][c];
                for (k, &d) in self.dep_u.iter().enumerate() {
                    let t = b.mul(cw[k][a], mn[d][c]);
                    acc = b.add(acc, t);
                }
                mt[a * ni + c] = acc;
            }
            let mut acc = g[ia];
            for (k, &d) in self.dep_u.iter().enumerate() {
                let t = b.mul(cw[k][a], g[d]);
                acc = b.add(acc, t);
            }
            ft.push(acc);
        }
        let (ui, d) = ldlt_unrolled(b, ni, &mt, ft);
        let mut u = vec![zero; nu];
        for (a, &ia) in self.ind_u.iter().enumerate() {
            u[ia] = ui[a];
        }
        for (k, &dk) in self.dep_u.iter().enumerate() {
            let mut acc = cw[k][ni];
            for a in 0..ni {
                let t = b.mul(cw[k][a], ui[a]);
                acc = b.add(acc, t);
            }
            u[dk] = acc;
        }
        (u, d, abs_pivots)
    }
}

/// The arithmetic [`householder_solve`] is written in: numbers directly, or instructions on a tape
/// builder, so that the interpreter and the fused tape run one algorithm, operation for operation.
pub(crate) trait Arith<V: Copy> {
    fn add(&mut self, a: V, b: V) -> V;
    fn sub(&mut self, a: V, b: V) -> V;
    fn mul(&mut self, a: V, b: V) -> V;
    fn div(&mut self, a: V, b: V) -> V;
    fn neg(&mut self, a: V) -> V;
    fn sqrt(&mut self, a: V) -> V;
    fn sign(&mut self, a: V) -> V;
    fn abs(&mut self, a: V) -> V;
    fn one(&mut self) -> V;
}

/// Arithmetic on numbers.
pub(crate) struct Direct;

impl<S: Scalar> Arith<S> for Direct {
    fn add(&mut self, a: S, b: S) -> S {
        a + b
    }
    fn sub(&mut self, a: S, b: S) -> S {
        a - b
    }
    fn mul(&mut self, a: S, b: S) -> S {
        a * b
    }
    fn div(&mut self, a: S, b: S) -> S {
        a / b
    }
    fn neg(&mut self, a: S) -> S {
        -a
    }
    fn sqrt(&mut self, a: S) -> S {
        a.sqrt()
    }
    fn sign(&mut self, a: S) -> S {
        a.sign()
    }
    fn abs(&mut self, a: S) -> S {
        a.abs()
    }
    fn one(&mut self) -> S {
        S::from_f64(1.0)
    }
}

impl Arith<Val> for Builder {
    fn add(&mut self, a: Val, b: Val) -> Val {
        Builder::add(self, a, b)
    }
    fn sub(&mut self, a: Val, b: Val) -> Val {
        Builder::sub(self, a, b)
    }
    fn mul(&mut self, a: Val, b: Val) -> Val {
        Builder::mul(self, a, b)
    }
    fn div(&mut self, a: Val, b: Val) -> Val {
        Builder::div(self, a, b)
    }
    fn neg(&mut self, a: Val) -> Val {
        Builder::neg(self, a)
    }
    fn sqrt(&mut self, a: Val) -> Val {
        Builder::sqrt(self, a)
    }
    fn sign(&mut self, a: Val) -> Val {
        self.call(Func::Sign, a)
    }
    fn abs(&mut self, a: Val) -> Val {
        self.call(Func::Abs, a)
    }
    fn one(&mut self) -> Val {
        self.constant(1.0)
    }
}

/// Solves `a X = b` (`a` row-major `m x m`, `b` row-major `m x k`, overwritten by `X`) by Householder
/// QR: stable for any regular `a` without pivoting, so it unrolls into straight-line code. `norms`
/// receives the `|R_kk|` (the column norms the reflections meet), whose ratio says how close to
/// singular `a` is.
/// Each reflection is `I - τ v vᵀ` with `v = x - α e_1`, `α = -s ‖x‖` and `s = ±1` the sign of `x_1`
/// (`+1` at zero), `τ = 1 / (‖x‖ (‖x‖ + s x_1))`.
pub(crate) fn householder_solve<V: Copy, A: Arith<V>>(
    ar: &mut A,
    a: &mut [V],
    m: usize,
    b: &mut [V],
    k: usize,
    norms: &mut [V],
) {
    for c in 0..m {
        let mut n2 = ar.mul(a[c * m + c], a[c * m + c]);
        for i in c + 1..m {
            let t = ar.mul(a[i * m + c], a[i * m + c]);
            n2 = ar.add(n2, t);
        }
        let norm = ar.sqrt(n2);
        let x1 = a[c * m + c];
        // s = sign(x1), and 1 where x1 = 0: sign + 1 - |sign|.
        let sg = ar.sign(x1);
        let one = ar.one();
        let sg1 = ar.add(sg, one);
        let asg = ar.abs(sg);
        let s = ar.sub(sg1, asg);
        let sn = ar.mul(s, norm);
        let alpha = ar.neg(sn);
        let v1 = ar.sub(x1, alpha);
        // s x1 = |x1|, written so that its derivative is that of the reflection with s held (|x1|'s
        // would vanish at x1 = 0, where the derivative of the solve does not).
        let ax1 = ar.mul(s, x1);
        let na = ar.add(norm, ax1);
        let den = ar.mul(norm, na);
        let tau = ar.div(one, den);
        // Each later column of `a`, then each column of `b`: y -= τ (vᵀ y) v.
        for j in c + 1..m {
            let mut w = ar.mul(v1, a[c * m + j]);
            for i in c + 1..m {
                let t = ar.mul(a[i * m + c], a[i * m + j]);
                w = ar.add(w, t);
            }
            let f = ar.mul(tau, w);
            let t = ar.mul(f, v1);
            a[c * m + j] = ar.sub(a[c * m + j], t);
            for i in c + 1..m {
                let t = ar.mul(f, a[i * m + c]);
                a[i * m + j] = ar.sub(a[i * m + j], t);
            }
        }
        for j in 0..k {
            let mut w = ar.mul(v1, b[c * k + j]);
            for i in c + 1..m {
                let t = ar.mul(a[i * m + c], b[i * k + j]);
                w = ar.add(w, t);
            }
            let f = ar.mul(tau, w);
            let t = ar.mul(f, v1);
            b[c * k + j] = ar.sub(b[c * k + j], t);
            for i in c + 1..m {
                let t = ar.mul(f, a[i * m + c]);
                b[i * k + j] = ar.sub(b[i * k + j], t);
            }
        }
        a[c * m + c] = alpha;
        norms[c] = norm;
    }
    // Back substitution on R.
    for c in (0..m).rev() {
        for j in 0..k {
            let mut s = b[c * k + j];
            for i in c + 1..m {
                let t = ar.mul(a[c * m + i], b[i * k + j]);
                s = ar.sub(s, t);
            }
            b[c * k + j] = ar.div(s, a[c * m + c]);
        }
    }
}

/// `|R_kk|` all positive and finite, their ratio within [`QR_CONDITION_LIMIT`].
pub(crate) fn qr_well_conditioned(norms: impl Iterator<Item = f64>) -> bool {
    let (lo, hi) = super::solve::min_max(norms);
    lo > 0.0 && hi.is_finite() && hi <= QR_CONDITION_LIMIT * lo
}

impl StateDerivative {
    /// Whether the system has constraints (its `x'` is Kane's equations in the independent speeds).
    pub fn is_constrained(&self) -> bool {
        self.constraints().is_some()
    }

    /// Indices in the state of the independent coordinates then the independent speeds: the states a
    /// linearization is in (every state when there are no constraints).
    pub fn independent_states(&self) -> Vec<usize> {
        let nq = self.layout().n_states() - self.dof();
        match self.constraints() {
            Some(c) => c.ind_q.iter().copied().chain(c.ind_u.iter().map(|i| nq + i)).collect(),
            None => (0..self.layout().n_states()).collect(),
        }
    }
    /// Indices of the dependent coordinates among the coordinates (none without constraints).
    pub fn dependent_coordinates(&self) -> &[usize] {
        self.constraints().map_or(&[], |c| &c.dep_q)
    }
    /// Indices of the dependent speeds among the speeds (none without constraints).
    pub fn dependent_speeds(&self) -> &[usize] {
        self.constraints().map_or(&[], |c| &c.dep_u)
    }
    /// Indices of the independent speeds among the speeds.
    pub fn independent_speeds(&self) -> Vec<usize> {
        match self.constraints() {
            Some(c) => c.ind_u.clone(),
            None => (0..self.dof()).collect(),
        }
    }
    /// The constraint program (`h`, `dh/dq_d`, `A`, `b`), for a constrained system.
    pub fn constraint_tape(&self) -> Option<&Tape> {
        self.constraints().map(|c| &c.constraint)
    }

    /// The state, time and parameters checked; the parameter values.
    fn check_base<'p>(&self, t: f64, x: &[f64], p: &'p Parameters) -> Result<&'p [f64], Error> {
        self.layout().check_state(x)?;
        if !t.is_finite() {
            return Err(Error::NonFiniteValue { what: "t", index: 0, value: t });
        }
        p.check(self.layout())
    }

    /// The compiled inputs `[x; 0; p; t]` (the constraints use no inputs).
    fn constraint_input<S: Scalar>(&self, input: &mut [S], t: f64, x: &[f64], pv: &[f64]) {
        let zeros = std::iter::repeat_n(&0.0, self.layout().n_inputs());
        for (s, v) in input.iter_mut().zip(x.iter().chain(zeros).chain(pv).chain(std::iter::once(&t))) {
            *s = S::from_f64(*v);
        }
    }

    /// The mass matrix and forcing of Kane's equations in the independent speeds at a state,
    /// `Nᵀ M N` and `Nᵀ (f - M u0')` (for reading off linearized mass, damping and stiffness); `M`
    /// and `f` themselves without constraints.
    ///
    /// # Errors
    /// As for [`StateDerivative::eval`].
    pub fn reduced(&self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<(DMatrix<f64>, DVector<f64>), Error> {
        let Some(c) = self.constraints() else {
            let (m, f, _) = self.mass_matrix_and_forcing(t, x, r, p)?;
            let n = self.dof();
            return Ok((DMatrix::from_row_slice(n, n, &m), DVector::from_vec(f)));
        };
        let mut ws = self.workspace();
        let mut dx = vec![0.0; self.layout().n_states()];
        self.eval(&mut ws, t, x, r, p, &mut dx)?;
        // The solve overwrote mt and ft: form them again from M N, g and C.
        let w = ws.constrained.as_mut().expect("a constrained workspace");
        c.reduce(w);
        let ni = c.ind_u.len();
        Ok((DMatrix::from_row_slice(ni, ni, &w.mt), DVector::from_column_slice(&w.ft)))
    }

    /// The constraint multipliers `λ` at a state: with `u'` the motion [`Self::eval`] gives, the
    /// equations in all speeds hold as `M u' - f = Aᵀ λ`. They are the generalized constraint forces:
    /// for a velocity constraint written as a contact point's velocity along a direction, `λ` is the
    /// contact force along it (Lagrange's multipliers when the equations are Lagrange's). Empty
    /// without constraints.
    ///
    /// # Errors
    /// As for [`Self::eval`]; [`Error::ConstraintSingular`] when `A Aᵀ` is singular.
    pub fn multipliers(&self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<Vec<f64>, Error> {
        let mut ws = self.workspace();
        let mut dx = vec![0.0; self.layout().n_states()];
        self.eval(&mut ws, t, x, r, p, &mut dx)?;
        let Some(c) = self.constraints() else { return Ok(Vec::new()) };
        let w = ws.constrained.as_ref().expect("a constrained workspace");
        let (nu, m) = (self.dof(), c.m);
        let nq = self.layout().n_states() - nu;
        let out = |k: usize| w.out[k];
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

    /// The largest configuration and velocity constraint residuals at a state (zero without
    /// constraints).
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
    /// use symdyn::numeric::StateDerivative;
    /// let fb = symdyn::models::four_bar();
    /// let rhs = StateDerivative::new(&kane(&fb.model)?)?;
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
        ws: &mut RhsWorkspace<f64>,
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
        ws: &mut RhsWorkspace<f64>,
        t: f64,
        x: &[f64],
        p: &Parameters,
    ) -> Result<Residuals, Error> {
        self.check_workspace(ws)?;
        let pv = self.check_base(t, x, p)?;
        let (Some(c), Some(w)) = (self.constraints(), ws.constrained.as_mut()) else {
            return Ok(Residuals { configuration: 0.0, velocity: 0.0 });
        };
        self.constraint_input(&mut w.input, t, x, pv);
        c.constraint.run(&mut w.constraint, &w.input);
        let (mh, m, nu) = (c.mh, c.m, self.dof());
        let nq = self.layout().n_states() - nu;
        let tape = &c.constraint;
        let configuration = (0..mh).map(|k| tape.output(&w.constraint, k).abs()).fold(0.0, f64::max);
        let oa = mh + mh * mh;
        let ob = oa + m * nu;
        let velocity = (0..m)
            .map(|r| {
                let mut acc = tape.output(&w.constraint, ob + r);
                for s in 0..nu {
                    acc += tape.output(&w.constraint, oa + r * nu + s) * x[nq + s];
                }
                acc.abs()
            })
            .fold(0.0, f64::max);
        Ok(Residuals { configuration, velocity })
    }

    /// Moves `x` onto the constraints, keeping its independent coordinates and speeds: every unit
    /// quaternion back to unit norm, Newton's method on the dependent coordinates until `max |h| <=
    /// tol` (at most 50 iterations), then the dependent speeds from `A_d u_d = -(A_i u_i + b)`.
    /// Returns the Newton iterations taken (0 without constraints: then only the quaternions move).
    /// Integrators call this after each step through [`crate::numeric::MechanicalSystem`].
    ///
    /// # Errors
    /// [`Error::InconsistentConstraints`] when Newton's method does not converge;
    /// [`Error::ConstraintSingular`] at a configuration where the dependent block is singular; bad
    /// lengths, non-finite values, parameters of another layout; [`Error::ZeroVector`] for a
    /// quaternion of zero norm; [`Error::InvalidOption`] for a `tol` that is NaN or negative (NaN
    /// compared false and the projection reported success at any residual). A `tol` of 0 asks for the
    /// residual to round-off.
    pub fn project(
        &self,
        ws: &mut RhsWorkspace<f64>,
        t: f64,
        x: &mut [f64],
        p: &Parameters,
        tol: f64,
    ) -> Result<usize, Error> {
        check_tolerance(tol)?;
        self.check_workspace(ws)?;
        let pv = self.check_base(t, x, p)?;
        super::layout::normalize_quaternions(self.quaternions(), self.layout(), x)?;
        let Some(w) = ws.constrained.as_mut() else { return Ok(0) };
        self.constraint_input(&mut w.input, t, x, pv);
        let mut input = std::mem::take(&mut w.input);
        let res = self.project_inputs(ws, &mut input, tol, 50);
        for (xi, v) in x.iter_mut().zip(&input) {
            *xi = *v;
        }
        if let Some(w) = ws.constrained.as_mut() {
            w.input = input;
        }
        let iterations = res.map_err(|e| self.with_state(e, x))?;
        // Dependent speeds solved from huge independent ones can overflow: never a success then.
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: x[i],
                expr: format!("the projected state `{}`", self.layout().state_names()[i]),
            });
        }
        Ok(iterations)
    }

    /// Projection on any scalar, on the compiled inputs: `newton` iterations at most, stopping early
    /// below `tol` (for `f64`); then the dependent speeds. Nothing without constraints.
    pub(crate) fn project_inputs<S: Scalar>(
        &self,
        ws: &mut RhsWorkspace<S>,
        input: &mut [S],
        tol: f64,
        newton: usize,
    ) -> Result<usize, Error> {
        let (Some(c), Some(w)) = (self.constraints(), ws.constrained.as_mut()) else { return Ok(0) };
        let (mh, m, nu) = (c.mh, c.m, self.dof());
        let nq = self.layout().n_states() - nu;
        let tape = &c.constraint;
        let mut iterations = 0;
        if mh > 0 {
            // `tol < 0` asks for exactly `newton` steps (dual numbers, from a converged point: one step
            // carries the implicit derivative exactly); otherwise steps until `max |h| <= tol`.
            // A step below round-off of the coordinates also ends it: `tol` may be out of reach in the
            // model's units, and nothing better than round-off exists.
            let mut worst = f64::INFINITY;
            let mut at_round_off = false;
            loop {
                tape.run(&mut w.constraint, input);
                let res = (0..mh).map(|k| tape.output(&w.constraint, k).value().abs()).fold(0.0, f64::max);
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
                    w.h[k] = tape.output(&w.constraint, k);
                    for j in 0..mh {
                        w.ad[k * mh + j] = tape.output(&w.constraint, mh + k * mh + j);
                    }
                }
                if !well_conditioned(lu_factor(&mut w.ad[..mh * mh], mh, &mut w.piv[..mh])) {
                    return Err(Error::ConstraintSingular { what: "coordinates", state: Vec::new() });
                }
                lu_solve(&w.ad[..mh * mh], mh, &w.piv[..mh], &mut w.h[..mh], 1);
                let mut largest_step = 0.0f64;
                let mut largest_q = 0.0f64;
                for (k, &d) in c.dep_q.iter().enumerate() {
                    largest_step = largest_step.max(w.h[k].value().abs());
                    largest_q = largest_q.max(input[d].value().abs());
                    input[d] = input[d] - w.h[k];
                }
                at_round_off = largest_step <= 4.0 * f64::EPSILON * (1.0 + largest_q);
                iterations += 1;
            }
        } else {
            tape.run(&mut w.constraint, input);
        }
        if m == 0 {
            return Ok(iterations);
        }
        // Dependent speeds at the projected configuration (the tape above ran there).
        let oa = mh + mh * mh;
        let ob = oa + m * nu;
        for r in 0..m {
            let mut rhs = -tape.output(&w.constraint, ob + r);
            for &i in &c.ind_u {
                rhs = rhs - tape.output(&w.constraint, oa + r * nu + i) * input[nq + i];
            }
            w.h[r] = rhs;
            for (k, &d) in c.dep_u.iter().enumerate() {
                w.ad[r * m + k] = tape.output(&w.constraint, oa + r * nu + d);
            }
        }
        if !well_conditioned(lu_factor(&mut w.ad[..m * m], m, &mut w.piv[..m])) {
            return Err(Error::ConstraintSingular { what: "speeds", state: Vec::new() });
        }
        lu_solve(&w.ad[..m * m], m, &w.piv[..m], &mut w.h[..m], 1);
        for (k, &d) in c.dep_u.iter().enumerate() {
            input[nq + d] = w.h[k];
        }
        Ok(iterations)
    }

    /// A consistent state from a guess: its independent coordinates and speeds kept, the dependent ones
    /// solved for to round-off (`max |h| <= 1e-13`), its quaternions of unit norm.
    ///
    /// # Errors
    /// As for [`StateDerivative::project`].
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
