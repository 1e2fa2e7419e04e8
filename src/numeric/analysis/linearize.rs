//! Linearization about an operating point: `x' ≈ A (x - x0) + B (r - r0)` in the layout's order, by
//! exact derivatives (dual numbers through the compiled state derivative, or symbolic Jacobians), never
//! finite differences; eigenvalues and a stable / unstable split of the modes.

use super::eigen::eigenvalues;
use crate::Error;
use crate::dynamics::Eom;
use crate::numeric::compile::hyperdual::HyperDual;
use crate::numeric::compile::scalar::Dual;
use crate::numeric::eval::layout::Parameters;
use crate::numeric::eval::rhs::{RhsWorkspace, StateDerivative};
use crate::symbolic::{Expr, solve_linear};
use nalgebra::{Complex, DMatrix};

/// `A` and `B` of a linearization, with the operating point they were taken at. They are in the
/// independent states [`Linearization::states`]: every state without constraints; for a constrained
/// system the independent coordinates then the independent speeds, the dependent states following the
/// constraints.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// `∂x_i'/∂x_i`, square in the independent states.
    pub a: DMatrix<f64>,
    /// `∂x_i'/∂r`, independent states x inputs.
    pub b: DMatrix<f64>,
    /// Where each independent state sits in the full state.
    pub states: Vec<usize>,
    /// Their names.
    pub names: Vec<String>,
    /// The operating state, in full (made consistent with the constraints, keeping its independent
    /// states).
    pub x0: Vec<f64>,
    /// The operating inputs.
    pub r0: Vec<f64>,
    /// The full `x'` at the operating point (zero at an equilibrium).
    pub xdot0: Vec<f64>,
}

/// `A` and `B` as a terminal shows them: each row named by its state, no `-0`, entry by entry when
/// wider than 100 characters.
impl std::fmt::Display for Linearization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let cells = |m: &DMatrix<f64>| -> Vec<Vec<String>> {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| crate::symbolic::format_number(m[(i, j)])).collect())
                .collect()
        };
        writeln!(f, "states: {}", self.names.join(", "))?;
        writeln!(f, "A =")?;
        f.write_str(&crate::symbolic::print::format_cells(&cells(&self.a), 100))?;
        writeln!(f, "B =")?;
        f.write_str(&crate::symbolic::print::format_cells(&cells(&self.b), 100))
    }
}

/// Linearizes a compiled state derivative by forward-mode dual numbers: one pass per state and input,
/// each exact to rounding. Holds its workspace, so repeated linearizations allocate nothing but the
/// result.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::numeric::{Linearizer, StateDerivative};
/// let cp = symdyn::models::cart_pole();
/// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
/// let p = rhs.layout().parameters_from(&cp.parameters())?;
/// let mut lin = Linearizer::new(&rhs);
/// let l = lin.linearize(0.0, &[0.0; 4], &[0.0], &p)?;
/// // Upright: theta'' = (m_A + m_B) m_B g L / det * theta + ..., an unstable mode.
/// let (stable, unstable) = symdyn::numeric::split_modes(&l.a)?;
/// assert_eq!((stable.len(), unstable.len()), (1, 3)); // one stable, one unstable, two at zero
/// # Ok::<(), symdyn::Error>(())
/// ```
pub struct Linearizer<'a> {
    rhs: &'a StateDerivative,
    ws: RhsWorkspace<Dual>,
    input: Vec<Dual>,
    seeded: Vec<Dual>,
    out: Vec<Dual>,
}

impl<'a> Linearizer<'a> {
    /// A linearizer of `rhs`.
    pub fn new(rhs: &'a StateDerivative) -> Linearizer<'a> {
        let l = rhs.layout();
        Linearizer {
            rhs,
            ws: rhs.workspace_for(),
            input: vec![Dual::default(); l.n_compiled_inputs()],
            seeded: vec![Dual::default(); l.n_compiled_inputs()],
            out: vec![Dual::default(); l.n_states()],
        }
    }

    /// `A` and `B` at time `t`, state `x0`, inputs `r0` and parameters `p`. A constrained system's
    /// `x0` is made consistent first, keeping its independent states; `A` and `B` are then in the
    /// independent states, with dual numbers carried through the projection (one Newton step from a
    /// converged point carries the dependent coordinates' implicit derivative exactly) and the
    /// elimination: nothing is substituted symbolically, so no 0/0 can arise at the operating point.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::{Linearizer, StateDerivative};
    /// let fb = symdyn::models::four_bar();
    /// let rhs = StateDerivative::new(&kane(&fb.model)?)?;
    /// let p = rhs.layout().parameters_from(&fb.parameters())?;
    /// let l = Linearizer::new(&rhs).linearize(0.0, &fb.initial_guess(), &[], &p)?;
    /// assert_eq!(l.a.shape(), (2, 2)); // one degree of freedom: the crank angle and rate
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// Bad lengths, non-finite values, parameters of another layout; a singular or ill-conditioned mass
    /// matrix at the operating point, naming it; for a constrained system as for
    /// [`StateDerivative::make_consistent`].
    pub fn linearize(&mut self, t: f64, x0: &[f64], r0: &[f64], p: &Parameters) -> Result<Linearization, Error> {
        let rhs = self.rhs;
        let l = rhs.layout();
        let (ns, nr) = (l.n_states(), l.n_inputs());
        // The checks `eval` makes (time included: t = NaN gave A full of NaN with `Ok`).
        rhs.check_call(t, x0, r0, p, ns)?;
        let x = if rhs.is_constrained() { rhs.make_consistent(t, x0, p)? } else { x0.to_vec() };
        self.set_point(t, &x, r0, p)?;
        let states = rhs.independent_states();
        let mut a = DMatrix::zeros(states.len(), states.len());
        let mut b = DMatrix::zeros(states.len(), nr);
        let mut xdot0 = vec![0.0; ns];
        let columns: Vec<usize> = states.iter().copied().chain(ns..ns + nr).collect();
        for (j, &slot) in columns.iter().enumerate() {
            self.tangent(slot, &x)?;
            for (i, &s) in states.iter().enumerate() {
                if j < states.len() {
                    a[(i, j)] = self.out[s].du;
                } else {
                    b[(i, j - states.len())] = self.out[s].du;
                }
            }
            for (v, o) in xdot0.iter_mut().zip(&self.out) {
                *v = o.re;
            }
        }
        if let Some(i) = xdot0.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: xdot0[i],
                expr: format!("d/dt {} at {}", l.state_names()[i], l.describe_state(&x)),
            });
        }
        let all_names = l.state_names();
        let names: Vec<String> = states.iter().map(|&s| all_names[s].clone()).collect();
        check_finite_jacobians(&a, &b, &names, &l.describe_state(&x))?;
        Ok(Linearization { a, b, states, names, x0: x, r0: r0.to_vec(), xdot0 })
    }

    /// `dx'/dx` (row-major, states x states) into `jx` and `dx'/dr` (states x inputs) into `jr` at
    /// `(t, x, r)`, without allocating: the implicit integrators' Jacobian. An unconstrained system
    /// only (a constrained one's state is not free: see [`Linearizer::linearize`]).
    ///
    /// # Errors
    /// As for [`Linearizer::linearize`]; [`Error::InvalidOption`] for a constrained system or buffers
    /// of the wrong length.
    pub fn jacobians_into(
        &mut self,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        jx: &mut [f64],
        jr: &mut [f64],
    ) -> Result<(), Error> {
        let l = self.rhs.layout();
        let (ns, nr) = (l.n_states(), l.n_inputs());
        if self.rhs.is_constrained() || jx.len() != ns * ns || jr.len() != ns * nr {
            return Err(Error::InvalidOption {
                what: "state Jacobians of an unconstrained system into buffers of states x states and states x inputs"
                    .into(),
            });
        }
        self.set_point(t, x, r, p)?;
        for j in 0..ns + nr {
            self.tangent(j, x)?;
            for i in 0..ns {
                let d = self.out[i].du;
                if j < ns {
                    jx[i * ns + j] = d;
                } else {
                    jr[i * nr + (j - ns)] = d;
                }
            }
        }
        Ok(())
    }

    /// The operating point as constant dual numbers in `input`.
    fn set_point(&mut self, t: f64, x: &[f64], r: &[f64], p: &Parameters) -> Result<(), Error> {
        let pv = self.rhs.check_call(t, x, r, p, x.len())?;
        for (slot, v) in self.input.iter_mut().zip(x.iter().chain(r).chain(pv).chain(std::iter::once(&t))) {
            *slot = Dual::constant(*v);
        }
        Ok(())
    }

    /// `x'` with its derivative along compiled input `slot` into `out`: through the projection onto
    /// the constraints first, for a constrained system.
    fn tangent(&mut self, slot: usize, x: &[f64]) -> Result<(), Error> {
        self.seeded.copy_from_slice(&self.input);
        self.seeded[slot].du = 1.0;
        if self.rhs.is_constrained() {
            self.rhs.project_inputs(&mut self.ws, &mut self.seeded, -1.0, 1).map_err(|e| self.rhs.with_state(e, x))?;
        }
        self.rhs.eval_inputs(&mut self.ws, &self.seeded, &mut self.out)
    }
}

impl Linearizer<'_> {
    /// The parameter sensitivities `dx'/dp` at time `t`, state `x`, inputs `r` and parameters `p`:
    /// `n_states x n_parameters`, column `j` the derivative along parameter `j` of the layout (in the
    /// order of [`crate::numeric::Layout::parameter_names`]), exact to rounding (one dual-number pass per
    /// parameter through the same tape).
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::{Linearizer, StateDerivative};
    /// let cp = symdyn::models::cart_pole();
    /// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    /// let p = rhs.layout().parameters_from(&cp.parameters())?;
    /// let s = Linearizer::new(&rhs).parameter_sensitivity(0.0, &[0.0; 4], &[1.0], &p)?;
    /// // At rest and upright, pushing the cart: x'' = F / (m_A + m_B I_zz / (I_zz + m_B L^2)) grows
    /// // smaller with a heavier cart.
    /// let m_a = rhs.layout().parameter_names().iter().position(|n| n == "m_A").unwrap();
    /// assert!(s[(2, m_a)] < 0.0);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// As for [`Linearizer::linearize`].
    pub fn parameter_sensitivity(
        &mut self,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
    ) -> Result<DMatrix<f64>, Error> {
        let rhs = self.rhs;
        let l = rhs.layout();
        let (ns, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
        rhs.check_call(t, x, r, p, ns)?;
        let owned;
        let x = if rhs.is_constrained() {
            owned = rhs.make_consistent(t, x, p)?;
            &owned[..]
        } else {
            x
        };
        self.set_point(t, x, r, p)?;
        let mut s = DMatrix::zeros(ns, np);
        for j in 0..np {
            self.tangent(ns + nr + j, x)?;
            for i in 0..ns {
                s[(i, j)] = self.out[i].du;
            }
        }
        if let Some(k) = s.iter().position(|v| !v.is_finite()) {
            let (i, j) = (k % ns, k / ns);
            return Err(Error::NonFinite {
                value: s[(i, j)],
                expr: format!("d({}')/d{} at {}", l.state_names()[i], l.parameter_names()[j], l.describe_state(x)),
            });
        }
        Ok(s)
    }
}

impl StateDerivative {
    /// [`Linearizer::linearize`] once: `A` and `B` about `x0` with inputs `r0` (in the independent
    /// states of a constrained system).
    ///
    /// # Errors
    /// As for [`Linearizer::linearize`].
    pub fn linearize(&self, t: f64, x0: &[f64], r0: &[f64], p: &Parameters) -> Result<Linearization, Error> {
        Linearizer::new(self).linearize(t, x0, r0, p)
    }
}

impl Linearizer<'_> {
    /// The Jacobians of `A` and `B` in the parameters at time `t`, state `x`, inputs `r` and
    /// parameters `p`: one `(dA/dp_k, dB/dp_k)` per parameter of the layout, in its order, each the
    /// shape of [`Linearization::a`] and [`Linearization::b`] (in the independent states of a
    /// constrained system, whose state is made consistent first). Exact to rounding: one hyper-dual
    /// pass ([`crate::numeric::HyperDual`]) per state or input column and parameter through the same tape, the
    /// projection onto the constraints included (two Newton steps carry the mixed derivative exactly).
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::{Linearizer, StateDerivative};
    /// let cp = symdyn::models::cart_pole();
    /// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    /// let p = rhs.layout().parameters_from(&cp.parameters())?;
    /// let mut lin = Linearizer::new(&rhs);
    /// let d = lin.linearization_sensitivity(0.0, &[0.0; 4], &[0.0], &p)?;
    /// let g = rhs.layout().parameter_names().iter().position(|n| n == "g").unwrap();
    /// // Upright, theta'' = c g theta + ...: dA[3][1]/dg = c = A[3][1] / g.
    /// let a = lin.linearize(0.0, &[0.0; 4], &[0.0], &p)?.a;
    /// assert!((d[g].0[(3, 1)] - a[(3, 1)] / p.get("g")?).abs() < 1e-12);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// As for [`Linearizer::linearize`].
    pub fn linearization_sensitivity(
        &mut self,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
    ) -> Result<Vec<ParameterJacobians>, Error> {
        let rhs = self.rhs;
        let l = rhs.layout();
        let (ns, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
        rhs.check_call(t, x, r, p, ns)?;
        let x = if rhs.is_constrained() { rhs.make_consistent(t, x, p)? } else { x.to_vec() };
        let pv = rhs.check_call(t, &x, r, p, ns)?;
        let base: Vec<HyperDual> =
            x.iter().chain(r).chain(pv).chain(std::iter::once(&t)).map(|v| HyperDual::constant(*v)).collect();
        let mut ws = rhs.workspace_for::<HyperDual>();
        let states = rhs.independent_states();
        let columns: Vec<usize> = states.iter().copied().chain(ns..ns + nr).collect();
        let mut out = vec![HyperDual::default(); ns];
        let mut input = base.clone();
        let mut result = Vec::with_capacity(np);
        let names = l.state_names();
        for k in 0..np {
            let mut da = DMatrix::zeros(states.len(), states.len());
            let mut db = DMatrix::zeros(states.len(), nr);
            for (j, &slot) in columns.iter().enumerate() {
                input.copy_from_slice(&base);
                input[slot].e1 = 1.0;
                input[ns + nr + k].e2 = 1.0;
                if rhs.is_constrained() {
                    rhs.project_inputs(&mut ws, &mut input, -1.0, 2).map_err(|e| rhs.with_state(e, &x))?;
                }
                rhs.eval_inputs(&mut ws, &input, &mut out)?;
                for (i, &s) in states.iter().enumerate() {
                    if j < states.len() {
                        da[(i, j)] = out[s].e12;
                    } else {
                        db[(i, j - states.len())] = out[s].e12;
                    }
                }
            }
            let rows: Vec<String> =
                states.iter().map(|&s| format!("{} (d/d{})", names[s], l.parameter_names()[k])).collect();
            check_finite_jacobians(&da, &db, &rows, &l.describe_state(&x))?;
            result.push((da, db));
        }
        Ok(result)
    }
}

/// `A` and `B` finite, or the first entry that is not, named by its row state and column.
pub(crate) fn check_finite_jacobians(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    row_names: &[String],
    at: &str,
) -> Result<(), Error> {
    for (m, which) in [(a, "A"), (b, "B")] {
        if let Some(k) = m.iter().position(|v| !v.is_finite()) {
            let (i, j) = (k % m.nrows(), k / m.nrows());
            return Err(Error::NonFinite {
                value: m[(i, j)],
                expr: format!("{which}[{i}, {j}] (the derivative of {}') at {at}", row_names[i]),
            });
        }
    }
    Ok(())
}

/// `(dA/dp_k, dB/dp_k)` for one parameter `p_k`: [`Linearizer::linearization_sensitivity`].
pub type ParameterJacobians = (DMatrix<f64>, DMatrix<f64>);

/// Stable eigenvalues, then the others.
pub type Modes = (Vec<Complex<f64>>, Vec<Complex<f64>>);

/// The eigenvalues of `a` (complex), split into stable (real part below `-1e-9` times the largest
/// magnitude) and the rest (unstable or marginal).
///
/// # Errors
/// As for [`eigenvalues`].
pub fn split_modes(a: &DMatrix<f64>) -> Result<Modes, Error> {
    let ev = eigenvalues(a)?;
    let scale = ev.iter().map(|z| z.norm()).fold(1.0f64, f64::max);
    Ok(ev.into_iter().partition(|z| z.re < -1e-9 * scale))
}

/// Symbolic `A` and `B` of an [`Eom`], as expressions in the states, inputs and parameters (substitute
/// an operating point into them, or evaluate them). `A = [∂q'/∂x; M⁻¹ (∂f/∂x - Σ_s ∂M_s/∂x u'_s)]` with
/// `u' = M⁻¹ f` solved exactly, `B` likewise for the inputs: no operating point is substituted before the
/// derivatives are taken, so no 0/0 appears.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::numeric::symbolic_linearization;
/// let cp = symdyn::models::cart_pole();
/// let (a, b) = symbolic_linearization(&kane(&cp.model)?)?;
/// assert_eq!(a[(0, 2)].to_string(), "1"); // x'' row aside, q' = u
/// assert_eq!(b.nrows(), 4);
/// # Ok::<(), symdyn::Error>(())
/// ```
///
/// # Errors
/// [`Error::Singular`] when `M` is singular symbolically; [`Error::LimitExceeded`] from the exact solve;
/// [`Error::ConstrainedEquations`] for equations with constraints (linearize those with
/// [`Linearizer`], in the independent states).
pub fn symbolic_linearization(eom: &Eom) -> Result<(DMatrix<Expr>, DMatrix<Expr>), Error> {
    if eom.constraints().is_some() {
        return Err(Error::ConstrainedEquations { instead: "numeric::Linearizer" });
    }
    let n = eom.speeds().len();
    let ns = eom.coordinates().len() + n;
    let m = eom.mass_matrix();
    let f = eom.forcing();
    let states: Vec<Expr> = eom.coordinates().iter().chain(eom.speeds()).cloned().collect();
    let inputs: Vec<Expr> = eom.inputs().iter().map(|s| s.expr()).collect();
    let fv: Vec<Expr> = f.iter().cloned().collect();
    let udot = solve_linear(m, &fv)?;
    let column = |v: &Expr| -> Result<Vec<Expr>, Error> {
        // ∂f/∂v - (∂M/∂v) u'
        let rhs: Vec<Expr> = (0..n)
            .map(|i| {
                let mut parts = vec![f[i].diff(v)?];
                for s in 0..n {
                    let dm = m[(i, s)].diff(v)?;
                    if !dm.is_zero() {
                        parts.push(-(dm * &udot[s]));
                    }
                }
                Ok(Expr::sum(&parts))
            })
            .collect::<Result<_, Error>>()?;
        let mut col: Vec<Expr> = eom.kinematic_equations().iter().map(|k| k.diff(v)).collect::<Result<_, _>>()?;
        col.extend(solve_linear(m, &rhs)?);
        Ok(col)
    };
    let mut a = DMatrix::from_element(ns, states.len(), Expr::zero());
    for (j, v) in states.iter().enumerate() {
        for (i, e) in column(v)?.into_iter().enumerate() {
            a[(i, j)] = e;
        }
    }
    let mut b = DMatrix::from_element(ns, inputs.len(), Expr::zero());
    for (j, v) in inputs.iter().enumerate() {
        for (i, e) in column(v)?.into_iter().enumerate() {
            b[(i, j)] = e;
        }
    }
    Ok((a, b))
}
