//! Linearization of a constrained system in its independent states, exact: dual numbers through the
//! projection (one Newton step from a converged point carries the dependent coordinates' implicit
//! derivative exactly; the dependent speeds come from a linear solve on duals) and through the
//! constrained state derivative. Nothing is substituted symbolically, so no 0/0 can arise at the
//! operating point.

use super::constrained::ConstrainedStateDerivative;
use super::layout::Parameters;
use super::scalar::Dual;
use crate::Error;
use nalgebra::DMatrix;

/// `A` and `B` of a constrained system in its independent states `x_i` (independent coordinates then
/// independent speeds): `x_i' ≈ A (x_i - x_i0) + B (r - r0)`, the dependent states following the
/// constraints.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedLinearization {
    /// `∂x_i'/∂x_i`.
    pub a: DMatrix<f64>,
    /// `∂x_i'/∂r`.
    pub b: DMatrix<f64>,
    /// Where each independent state sits in the full state.
    pub states: Vec<usize>,
    /// Their names.
    pub names: Vec<String>,
    /// The (consistent) operating state, in full.
    pub x0: Vec<f64>,
    /// The full `x'` there.
    pub xdot0: Vec<f64>,
}

impl ConstrainedStateDerivative {
    /// Linearizes about `x0` (made consistent first, keeping its independent states) with inputs `r0`.
    ///
    /// # Errors
    /// As for [`ConstrainedStateDerivative::make_consistent`] and [`ConstrainedStateDerivative::eval`].
    pub fn linearize(&self, t: f64, x0: &[f64], r0: &[f64], p: &Parameters) -> Result<ConstrainedLinearization, Error> {
        let x = self.make_consistent(t, x0, p)?;
        let l = self.layout();
        if r0.len() != l.n_inputs() {
            return Err(Error::LengthMismatch { what: "inputs", expected: l.n_inputs(), got: r0.len() });
        }
        let mut xdot0 = vec![0.0; x.len()];
        self.eval(&mut self.workspace(), t, &x, r0, p, &mut xdot0)?;
        let pv = p.check(l)?;
        let states = self.independent_states();
        let ns = l.n_states();
        let nr = l.n_inputs();
        let base: Vec<Dual> =
            x.iter().chain(r0).chain(pv).chain(std::iter::once(&t)).map(|v| Dual::constant(*v)).collect();
        let mut ws = self.workspace_for::<Dual>();
        let mut dx = vec![Dual::default(); ns];
        let mut a = DMatrix::zeros(states.len(), states.len());
        let mut b = DMatrix::zeros(states.len(), nr);
        let mut column = |slot: usize, project: bool| -> Result<Vec<f64>, Error> {
            let mut input = base.clone();
            input[slot].du = 1.0;
            if project {
                self.project_inputs(&mut ws, &mut input, -1.0, 1).map_err(|e| with_x(e, &x))?;
            }
            self.solve_into(&mut ws, &input, &mut dx).map_err(|e| with_x(e, &x))?;
            Ok(states.iter().map(|&s| dx[s].du).collect())
        };
        for (j, &s) in states.iter().enumerate() {
            let c = column(s, true)?;
            for (i, v) in c.into_iter().enumerate() {
                a[(i, j)] = v;
            }
        }
        for k in 0..nr {
            let c = column(ns + k, false)?;
            for (i, v) in c.into_iter().enumerate() {
                b[(i, k)] = v;
            }
        }
        let all_names = l.state_names();
        let names: Vec<String> = states.iter().map(|&s| all_names[s].clone()).collect();
        super::linearize::check_finite_jacobians(&a, &b, &names, &l.describe_state(&x))?;
        Ok(ConstrainedLinearization { a, b, states, names, x0: x, xdot0 })
    }
}

fn with_x(e: Error, x: &[f64]) -> Error {
    match e {
        Error::ConstraintSingular { what, .. } => Error::ConstraintSingular { what, state: x.to_vec() },
        other => other,
    }
}
