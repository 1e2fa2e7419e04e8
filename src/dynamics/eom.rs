//! The equations-of-motion value every formulation produces: `M(q, t) u' = f(q, u, r, t)` with the
//! kinematic differential equations `q' = k(q, u, t)` and the explicit orders of coordinates, speeds,
//! inputs and constants.

use crate::Error;
use crate::symbolic::{Evaluator, Expr, Symbol, SymbolKind, free_symbols_many};
use nalgebra::{DMatrix, DVector};
use std::fmt;

/// Which formulation produced an [`Eom`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Kane's method.
    Kane,
    /// Lagrange's method (speeds are the coordinate rates).
    Lagrange,
}

/// Equations of motion `M u' = f`, with `q' = kinematic`.
#[derive(Clone, Debug)]
pub struct Eom {
    method: Method,
    coordinates: Vec<Expr>,
    speeds: Vec<Expr>,
    speed_derivatives: Vec<Expr>,
    kinematic: Vec<Expr>,
    mass_matrix: DMatrix<Expr>,
    forcing: DVector<Expr>,
    inputs: Vec<Symbol>,
    constants: Vec<Symbol>,
}

/// Orders `found` symbols of a kind: declared ones first, in their order, then the rest canonically.
fn ordered(found: &[Expr], kind: SymbolKind, declared: &[Symbol]) -> Vec<Symbol> {
    let mut out: Vec<Symbol> = declared.iter().filter(|s| s.kind() == kind).cloned().collect();
    for e in found {
        if let Some((s, _)) = e.as_symbol()
            && s.kind() == kind
            && !out.contains(s)
        {
            out.push(s.clone());
        }
    }
    out
}

impl Eom {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        method: Method,
        coordinates: Vec<Expr>,
        speeds: Vec<Expr>,
        kinematic: Vec<Expr>,
        mass_matrix: DMatrix<Expr>,
        forcing: DVector<Expr>,
        declared_constants: &[Symbol],
        declared_inputs: &[Symbol],
    ) -> Eom {
        let mut all: Vec<Expr> = mass_matrix.iter().cloned().collect();
        all.extend(forcing.iter().cloned());
        all.extend(kinematic.iter().cloned());
        let found = free_symbols_many(&all);
        let speed_derivatives = speeds.iter().map(Expr::dt).collect();
        Eom {
            method,
            coordinates,
            speeds,
            speed_derivatives,
            kinematic,
            mass_matrix,
            forcing,
            inputs: ordered(&found, SymbolKind::Input, declared_inputs),
            constants: ordered(&found, SymbolKind::Constant, declared_constants),
        }
    }

    /// The formulation.
    pub fn method(&self) -> Method {
        self.method
    }
    /// The coordinates `q`, in order.
    pub fn coordinates(&self) -> &[Expr] {
        &self.coordinates
    }
    /// The speeds `u`, in order.
    pub fn speeds(&self) -> &[Expr] {
        &self.speeds
    }
    /// The speed derivatives `u'`.
    pub fn speed_derivatives(&self) -> &[Expr] {
        &self.speed_derivatives
    }
    /// `q'` in terms of `q`, `u` and time.
    pub fn kinematic_equations(&self) -> &[Expr] {
        &self.kinematic
    }
    /// The mass matrix `M`.
    pub fn mass_matrix(&self) -> &DMatrix<Expr> {
        &self.mass_matrix
    }
    /// The forcing vector `f`.
    pub fn forcing(&self) -> &DVector<Expr> {
        &self.forcing
    }
    /// The specified inputs, in order.
    pub fn inputs(&self) -> &[Symbol] {
        &self.inputs
    }
    /// The constants, in order.
    pub fn constants(&self) -> &[Symbol] {
        &self.constants
    }

    /// The residuals `M u' - f` (zero on solutions).
    pub fn residuals(&self) -> Vec<Expr> {
        (0..self.forcing.len())
            .map(|r| {
                let mut parts: Vec<Expr> =
                    (0..self.speeds.len()).map(|s| &self.mass_matrix[(r, s)] * &self.speed_derivatives[s]).collect();
                parts.push(-&self.forcing[r]);
                Expr::sum(&parts)
            })
            .collect()
    }

    /// A copy with every entry of `M` and `f` in trigonometric normal form.
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a simplification hits its limit.
    pub fn trig_reduce(&self) -> Result<Eom, Error> {
        let mut e = self.clone();
        for x in e.mass_matrix.iter_mut() {
            *x = x.trig_reduce()?;
        }
        for x in e.forcing.iter_mut() {
            *x = x.trig_reduce()?;
        }
        Ok(e)
    }

    /// Prepares fast numeric evaluation with the explicit layout `(q, u, inputs, constants, t)`.
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] when an expression depends on a symbol that is none of these.
    pub fn numeric(&self) -> Result<NumericEom, Error> {
        NumericEom::new(self)
    }

    /// The equations in LaTeX, one row of `M u' = f` per line.
    pub fn latex(&self) -> String {
        self.render(true)
    }

    fn render(&self, latex: bool) -> String {
        let mut s = String::new();
        for r in 0..self.forcing.len() {
            let mut lhs = Vec::new();
            for c in 0..self.speeds.len() {
                let m = &self.mass_matrix[(r, c)];
                if m.is_zero() {
                    continue;
                }
                let ud = &self.speed_derivatives[c];
                lhs.push(if latex {
                    if matches!(m.node(), crate::symbolic::Node::Add(..)) {
                        format!("\\left({}\\right) {}", m.latex(), ud.latex())
                    } else {
                        format!("{} {}", m.latex(), ud.latex())
                    }
                } else if m.is_one() {
                    ud.to_string()
                } else if matches!(m.node(), crate::symbolic::Node::Add(..)) {
                    format!("({m})*{ud}")
                } else {
                    format!("{m}*{ud}")
                });
            }
            let f = &self.forcing[r];
            if latex {
                s.push_str(&format!("{} &= {} \\\\\n", lhs.join(" + "), f.latex()));
            } else {
                s.push_str(&format!("{} = {}\n", lhs.join(" + "), f));
            }
        }
        s
    }
}

impl fmt::Display for Eom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(false))
    }
}

/// A numeric evaluation of an [`Eom`]: the mass matrix, the forcing vector and the coordinate rates.
pub type Evaluated = (DMatrix<f64>, DVector<f64>, DVector<f64>);

#[derive(Clone, Copy, Debug)]
enum Slot {
    Q(usize),
    U(usize),
    Input(usize),
    Constant(usize),
    Time,
}

/// An [`Eom`] prepared for repeated numeric evaluation: `M`, `f` and `q'` from one shared evaluator, and
/// `u'` by a Cholesky solve (LU when `M` is not positive definite).
#[derive(Clone, Debug)]
pub struct NumericEom {
    n: usize,
    nr: usize,
    np: usize,
    evaluator: Evaluator,
    slots: Vec<Slot>,
}

impl NumericEom {
    fn new(eom: &Eom) -> Result<NumericEom, Error> {
        let n = eom.speeds.len();
        let mut roots: Vec<Expr> = eom.mass_matrix.iter().cloned().collect();
        roots.extend(eom.forcing.iter().cloned());
        roots.extend(eom.kinematic.iter().cloned());
        let evaluator = Evaluator::new(&roots);
        let mut slots = Vec::new();
        for leaf in evaluator.leaves() {
            let (s, k) = leaf.as_symbol().expect("leaves are symbols");
            let slot = if let Some(i) = eom.coordinates.iter().position(|q| q == leaf) {
                Slot::Q(i)
            } else if let Some(i) = eom.speeds.iter().position(|u| u == leaf) {
                Slot::U(i)
            } else if let (Some(i), 0) = (eom.inputs.iter().position(|r| r == s), k) {
                Slot::Input(i)
            } else if let (Some(i), 0) = (eom.constants.iter().position(|p| p == s), k) {
                Slot::Constant(i)
            } else if s.kind() == SymbolKind::Time {
                Slot::Time
            } else {
                return Err(Error::UnboundSymbol { name: leaf.to_string() });
            };
            slots.push(slot);
        }
        Ok(NumericEom { n, nr: eom.inputs.len(), np: eom.constants.len(), evaluator, slots })
    }

    /// The number of coordinates (and speeds).
    pub fn dof(&self) -> usize {
        self.n
    }

    fn check(what: &'static str, v: &[f64], len: usize) -> Result<(), Error> {
        if v.len() != len {
            return Err(Error::LengthMismatch { what, expected: len, got: v.len() });
        }
        match v.iter().position(|x| !x.is_finite()) {
            Some(index) => Err(Error::NonFiniteValue { what, index, value: v[index] }),
            None => Ok(()),
        }
    }

    /// `(M, f, q')` at a state.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] and [`Error::NonFiniteValue`] for bad slices; evaluation errors.
    pub fn evaluate(&self, t: f64, q: &[f64], u: &[f64], r: &[f64], p: &[f64]) -> Result<Evaluated, Error> {
        Self::check("q", q, self.n)?;
        Self::check("u", u, self.n)?;
        Self::check("inputs", r, self.nr)?;
        Self::check("constants", p, self.np)?;
        Self::check("t", &[t], 1)?;
        let leaves: Vec<f64> = self
            .slots
            .iter()
            .map(|s| match s {
                Slot::Q(i) => q[*i],
                Slot::U(i) => u[*i],
                Slot::Input(i) => r[*i],
                Slot::Constant(i) => p[*i],
                Slot::Time => t,
            })
            .collect();
        let n = self.n;
        let mut out = vec![0.0; n * n + 2 * n];
        self.evaluator.eval_leaves(&leaves, &mut out)?;
        let m = DMatrix::from_column_slice(n, n, &out[..n * n]);
        let f = DVector::from_column_slice(&out[n * n..n * n + n]);
        let k = DVector::from_column_slice(&out[n * n + n..]);
        Ok((m, f, k))
    }

    /// `u'` at a state, solving `M u' = f`.
    ///
    /// # Errors
    /// As for [`NumericEom::evaluate`]; [`Error::Singular`] when `M` is singular.
    pub fn accelerations(&self, t: f64, q: &[f64], u: &[f64], r: &[f64], p: &[f64]) -> Result<DVector<f64>, Error> {
        let (m, f, _) = self.evaluate(t, q, u, r, p)?;
        solve_mass_matrix(m, f)
    }
}

/// Solves `M x = f` by Cholesky, or LU when `M` is not positive definite.
pub(crate) fn solve_mass_matrix(m: DMatrix<f64>, f: DVector<f64>) -> Result<DVector<f64>, Error> {
    if let Some(ch) = m.clone().cholesky() {
        return Ok(ch.solve(&f));
    }
    let x = m.lu().solve(&f).ok_or(Error::Singular { what: "mass matrix" })?;
    if x.iter().all(|v| v.is_finite()) { Ok(x) } else { Err(Error::Singular { what: "mass matrix" }) }
}
