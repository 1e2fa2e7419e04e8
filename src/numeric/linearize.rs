//! Linearization about an operating point: `x' ≈ A (x - x0) + B (r - r0)` in the layout's order, by
//! exact derivatives (dual numbers through the compiled state derivative, or symbolic Jacobians), never
//! finite differences; eigenvalues and a stable / unstable split of the modes.

use super::eigen::eigenvalues;
use super::layout::Parameters;
use super::rhs::{RhsWorkspace, StateDerivative};
use super::scalar::Dual;
use crate::Error;
use crate::dynamics::Eom;
use crate::symbolic::{Expr, solve_linear};
use nalgebra::{Complex, DMatrix};

/// `A` and `B` of a linearization, with the operating point they were taken at.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// `∂x'/∂x`, `n_states x n_states`.
    pub a: DMatrix<f64>,
    /// `∂x'/∂r`, `n_states x n_inputs`.
    pub b: DMatrix<f64>,
    /// The operating state.
    pub x0: Vec<f64>,
    /// The operating inputs.
    pub r0: Vec<f64>,
    /// `x'` at the operating point (zero at an equilibrium).
    pub xdot0: Vec<f64>,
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
            out: vec![Dual::default(); l.n_states()],
        }
    }

    /// `A` and `B` at time `t`, state `x0`, inputs `r0` and parameters `p`.
    ///
    /// # Errors
    /// Bad lengths, non-finite values, parameters of another layout; a singular or ill-conditioned mass
    /// matrix at the operating point, naming it.
    pub fn linearize(&mut self, t: f64, x0: &[f64], r0: &[f64], p: &Parameters) -> Result<Linearization, Error> {
        let l = self.rhs.layout();
        let (ns, nr) = (l.n_states(), l.n_inputs());
        // The checks `eval` makes (time included: t = NaN gave A full of NaN with `Ok`).
        let pv = self.rhs.check_call(t, x0, r0, p, ns)?;
        for (slot, v) in self.input.iter_mut().zip(x0.iter().chain(r0).chain(pv).chain(std::iter::once(&t))) {
            *slot = Dual::constant(*v);
        }
        let mut a = DMatrix::zeros(ns, ns);
        let mut b = DMatrix::zeros(ns, nr);
        let mut xdot0 = vec![0.0; ns];
        for j in 0..ns + nr {
            self.input[j].du = 1.0;
            let res = self.rhs.eval_inputs(&mut self.ws, &self.input, &mut self.out);
            self.input[j].du = 0.0;
            res?;
            for i in 0..ns {
                if j < ns {
                    a[(i, j)] = self.out[i].du;
                } else {
                    b[(i, j - ns)] = self.out[i].du;
                }
                xdot0[i] = self.out[i].re;
            }
        }
        if let Some(i) = xdot0.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                value: xdot0[i],
                expr: format!("d/dt {} at {}", l.state_names()[i], l.describe_state(x0)),
            });
        }
        check_finite_jacobians(&a, &b, &l.state_names(), &l.describe_state(x0))?;
        Ok(Linearization { a, b, x0: x0.to_vec(), r0: r0.to_vec(), xdot0 })
    }
}

impl Linearizer<'_> {
    /// The parameter sensitivities `dx'/dp` at time `t`, state `x`, inputs `r` and parameters `p`:
    /// `n_states x n_parameters`, column `j` the derivative along parameter `j` of the layout (in the
    /// order of [`super::Layout::parameter_names`]), exact to rounding (one dual-number pass per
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
        let l = self.rhs.layout();
        let (ns, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
        let pv = self.rhs.check_call(t, x, r, p, ns)?;
        for (slot, v) in self.input.iter_mut().zip(x.iter().chain(r).chain(pv).chain(std::iter::once(&t))) {
            *slot = Dual::constant(*v);
        }
        let mut s = DMatrix::zeros(ns, np);
        for j in 0..np {
            let k = ns + nr + j;
            self.input[k].du = 1.0;
            let res = self.rhs.eval_inputs(&mut self.ws, &self.input, &mut self.out);
            self.input[k].du = 0.0;
            res?;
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
/// [`super::ConstrainedStateDerivative::linearize`], in the independent states).
pub fn symbolic_linearization(eom: &Eom) -> Result<(DMatrix<Expr>, DMatrix<Expr>), Error> {
    if eom.constraints().is_some() {
        return Err(Error::ConstrainedEquations { instead: "numeric::ConstrainedStateDerivative::linearize" });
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
