//! The equations-of-motion value every formulation produces: `M(q, t) u' = f(q, u, r, t)` with the
//! kinematic differential equations `q' = k(q, u, t)` and the explicit orders of coordinates, speeds,
//! inputs and constants.

use super::constraints::Constraints;
use crate::Error;
use crate::symbolic::{Expr, Symbol, SymbolKind, free_symbols_many};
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
    constraints: Option<Constraints>,
    auxiliary: Vec<Expr>,
    unit_quaternions: Vec<[usize; 4]>,
    /// The model's declared units (labels for plots and tables).
    units: Vec<(Symbol, String)>,
    /// The model as a tree for a recursive program, where it is one (Kane's method sets it).
    tree: Option<std::sync::Arc<super::tree_form::TreeForm>>,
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
            constraints: None,
            auxiliary: Vec::new(),
            unit_quaternions: Vec::new(),
            units: Vec::new(),
            tree: None,
        }
    }

    /// Takes the model's declared units.
    pub(crate) fn set_units(&mut self, units: &[(Symbol, String)]) {
        self.units = units.to_vec();
    }

    /// The units declared for the model's symbols ([`crate::dynamics::ModelBuilder::units`]).
    pub fn units(&self) -> &[(Symbol, String)] {
        &self.units
    }

    /// Marks groups of four coordinates (by index) as unit quaternions.
    pub(crate) fn set_unit_quaternions(&mut self, groups: Vec<[usize; 4]>) {
        self.unit_quaternions = groups;
    }

    /// The groups of four coordinates (indices into [`Eom::coordinates`]) that are unit quaternions (a
    /// free joint's orientation): simulation projects each back to unit norm after every step.
    pub fn unit_quaternions(&self) -> &[[usize; 4]] {
        &self.unit_quaternions
    }

    /// Appends the model's constants that the equations do not mention (they stay parameters).
    pub(crate) fn add_constants(&mut self, extra: &[Symbol]) {
        for c in extra {
            if !self.constants.contains(c) {
                self.constants.push(c.clone());
            }
        }
    }

    /// Attaches constraints (their constants join the equations' constants) and auxiliary equations.
    pub(crate) fn set_constraints(&mut self, constraints: Option<Constraints>, auxiliary: Vec<Expr>) {
        if let Some(c) = &constraints {
            let mut all: Vec<Expr> = c.matrix().iter().cloned().collect();
            all.extend(c.bias().iter().cloned());
            all.extend(c.acceleration_bias().iter().cloned());
            all.extend(c.configuration().iter().cloned());
            for s in free_symbols_many(&all) {
                if let Some((sym, _)) = s.as_symbol()
                    && sym.kind() == SymbolKind::Constant
                    && !self.constants.contains(sym)
                {
                    self.constants.push(sym.clone());
                }
            }
        }
        self.constraints = constraints;
        self.auxiliary = auxiliary;
    }

    /// The same equations with `pairs` substituted everywhere (mass matrix, forcing, kinematic
    /// equations, constraints, auxiliary equations), like sympy's `msubs` over a whole system: for
    /// instance parameters replaced by their values, as float constants or exact rationals. The
    /// constants are found again, so a substituted parameter is no longer one.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::symbolic::Expr;
    /// let cp = symdyn::models::cart_pole();
    /// let eom = kane(&cp.model)?;
    /// let on_earth = eom.subs(&[(cp.g.expr(), Expr::float(9.81))]);
    /// assert!(eom.constants().contains(&cp.g) && !on_earth.constants().contains(&cp.g));
    /// assert_eq!(on_earth.constants().len(), eom.constants().len() - 1);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    pub fn subs(&self, pairs: &[(Expr, Expr)]) -> Eom {
        let kinematic = crate::symbolic::subs_many(&self.kinematic, pairs);
        let mass_matrix = self.mass_matrix.map(|e| e.subs(pairs));
        let forcing = self.forcing.map(|e| e.subs(pairs));
        let constraints = self.constraints.as_ref().map(|c| c.subs(pairs));
        let auxiliary = crate::symbolic::subs_many(&self.auxiliary, pairs);
        // The old order of the constants that still occur (`new` keeps declared ones even if absent).
        let mut all: Vec<Expr> = mass_matrix.iter().chain(forcing.iter()).chain(&kinematic).cloned().collect();
        if let Some(c) = &constraints {
            all.extend(c.matrix().iter().chain(c.bias()).chain(c.configuration()).cloned());
        }
        let found = free_symbols_many(&all);
        // Constants substituted away are gone; the others stay, used or not.
        let substituted = |s: &Symbol| pairs.iter().any(|(k, _)| k.as_symbol().is_some_and(|(t, _)| t == s));
        let occurs = |s: &Symbol| found.iter().any(|e| e.as_symbol().is_some_and(|(t, _)| t == s));
        let still: Vec<Symbol> = self.constants.iter().filter(|s| occurs(s) || !substituted(s)).cloned().collect();
        let mut out = Eom::new(
            self.method,
            self.coordinates.clone(),
            self.speeds.clone(),
            kinematic,
            mass_matrix,
            forcing,
            &still,
            &self.inputs,
        );
        out.set_constraints(constraints, auxiliary);
        out.unit_quaternions = self.unit_quaternions.clone();
        out.units = self.units.clone();
        // The tree form follows a substitution of constants; one of the state leaves it behind.
        let of_constants =
            pairs.iter().all(|(k, _)| k.as_symbol().is_some_and(|(s, _)| s.kind() == SymbolKind::Constant));
        if of_constants {
            out.tree = self.tree.as_ref().map(|t| std::sync::Arc::new(t.subs(pairs)));
        }
        out
    }

    /// The model as a tree, for a recursive program (see `tree_form`).
    pub(crate) fn tree_form(&self) -> Option<&super::tree_form::TreeForm> {
        self.tree.as_deref()
    }

    pub(crate) fn set_tree_form(&mut self, tree: Option<super::tree_form::TreeForm>) {
        self.tree = tree.map(std::sync::Arc::new);
    }

    /// The constraints, in this formulation's speeds (`None` for an unconstrained model). With them,
    /// `M u' = f` holds only with constraint forces added: see [`Constraints`].
    pub fn constraints(&self) -> Option<&Constraints> {
        self.constraints.as_ref()
    }

    /// Kane's equations for the auxiliary speeds, `F_r* - F_r = 0`, one per auxiliary speed, in the
    /// state, the speed derivatives and the non-contributing forces brought into evidence (empty
    /// without auxiliary speeds).
    pub fn auxiliary_equations(&self) -> &[Expr] {
        &self.auxiliary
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
            let lhs = join_signed(&lhs);
            if latex {
                s.push_str(&format!("{lhs} &= {} \\\\\n", f.latex()));
            } else {
                s.push_str(&format!("{lhs} = {f}\n"));
            }
        }
        if let (Some(c), false) = (&self.constraints, latex) {
            s.push_str("subject to, with constraint forces A^T lambda added above:\n");
            for h in c.configuration() {
                s.push_str(&format!("0 = {h}\n"));
            }
            for r in 0..c.len() {
                let mut parts: Vec<Expr> =
                    (0..self.speeds.len()).map(|k| &c.matrix()[(r, k)] * &self.speeds[k]).collect();
                parts.push(c.bias()[r].clone());
                s.push_str(&format!("0 = {}\n", Expr::sum(&parts)));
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

/// Terms joined as a sum, a term printed with a leading minus written as a subtraction
/// (`a - b*c`, never `a + -b*c`).
fn join_signed(terms: &[String]) -> String {
    let mut out = String::new();
    for (i, t) in terms.iter().enumerate() {
        match (i, t.strip_prefix('-')) {
            (0, _) => out.push_str(t),
            (_, Some(rest)) => {
                out.push_str(" - ");
                out.push_str(rest.trim_start());
            }
            (_, None) => {
                out.push_str(" + ");
                out.push_str(t);
            }
        }
    }
    if out.is_empty() { "0".into() } else { out }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_equations_subtract_rather_than_add_negatives() {
        let chain = crate::models::n_pendulum_cart(2);
        let text = crate::dynamics::kane(&chain.model).unwrap().to_string();
        assert!(!text.contains("+ -"), "{text}");
        assert!(text.contains(" - "), "{text}");
        assert_eq!(join_signed(&["a".into(), "-b*c".into(), "d".into()]), "a - b*c + d");
        assert_eq!(join_signed(&["-a".into(), "-b".into()]), "-a - b");
    }
}
