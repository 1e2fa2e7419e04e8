//! The explicit layout of a compiled function: which value sits where in the state, input and parameter
//! vectors. Orders are those the user declared (or chose here); values reach a compiled function only
//! through [`Parameters`] bound by name or symbol, so no order can be fed wrongly.

use crate::Error;
use crate::dynamics::Eom;
use crate::symbolic::{Bindings, Expr, Symbol, SymbolKind};

/// The layout `x = [q; u]`, inputs `r`, parameters `p` and time `t` of a compiled function.
///
/// The state follows the [`Eom`]'s coordinates then speeds; inputs and parameters follow the model's
/// declared order (`ModelBuilder::inputs`, `ModelBuilder::constants`), with any undeclared ones after
/// them in the order the equations first use them. [`Layout::with_parameter_order`] and
/// [`Layout::with_input_order`] choose other orders.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::numeric::Layout;
/// let cp = symdyn::models::cart_pole();
/// let layout = Layout::of(&kane(&cp.model)?);
/// assert_eq!(layout.state_names(), ["x", "theta", "x'", "theta'"]);
/// assert_eq!(layout.input_names(), ["F_c"]);
/// let p = layout.bind().set("m_A", 10.0).set("m_B", 1.0).set("L", 0.5).set("I_zz", 0.08333).set("g", 9.81).finish()?;
/// assert_eq!(p.get("g")?, 9.81);
/// assert!(layout.bind().set("m_A", 10.0).finish().is_err()); // the others are missing
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Layout {
    coordinates: Vec<Expr>,
    speeds: Vec<Expr>,
    inputs: Vec<Symbol>,
    parameters: Vec<Symbol>,
    /// Parameters the equations never read (declared constants that cancelled out): binding them is
    /// optional.
    unused: Vec<Symbol>,
    /// The model's declared units.
    units: Vec<(Symbol, String)>,
}

/// The unit of a state entry: a symbol's declared unit; a rate `q^(k)` of a coordinate with a unit
/// takes that unit per second (`m/s`, `rad/s^2`).
fn unit_of_entry(e: &Expr, units: &[(Symbol, String)]) -> Option<String> {
    let (s, order) = e.as_symbol()?;
    let declared = |s: &Symbol| units.iter().find(|(t, _)| t == s).map(|(_, u)| u.clone());
    if order == 0 {
        return declared(s);
    }
    declared(s).map(|u| per_second(&u, order))
}

/// `unit` per second to the power `order` (`m/s`, `rad/s^2`); a compound unit is bracketed before it
/// is divided: `(kg m)/s`, not `kg m/s`.
pub(crate) fn per_second(unit: &str, order: u32) -> String {
    let base = if unit.contains([' ', '/', '*']) { format!("({unit})") } else { unit.to_string() };
    if order == 1 { format!("{base}/s") } else { format!("{base}/s^{order}") }
}

impl Layout {
    /// The layout of an [`Eom`].
    pub fn of(eom: &Eom) -> Layout {
        // What the equations read; a constrained system's projection reads its constraints too, so
        // there every parameter counts as read.
        let unused = if eom.constraints().is_some() {
            Vec::new()
        } else {
            let mut roots: Vec<Expr> = eom.mass_matrix().iter().cloned().collect();
            roots.extend(eom.forcing().iter().cloned());
            roots.extend(eom.kinematic_equations().iter().cloned());
            roots.extend(eom.auxiliary_equations().iter().cloned());
            let read = crate::symbolic::free_symbols_many(&roots);
            eom.constants().iter().filter(|s| !read.contains(&s.expr())).cloned().collect()
        };
        Layout {
            coordinates: eom.coordinates().to_vec(),
            speeds: eom.speeds().to_vec(),
            inputs: eom.inputs().to_vec(),
            parameters: eom.constants().to_vec(),
            unused,
            units: eom.units().to_vec(),
        }
    }

    /// The parameters the equations never read (binding them is optional).
    pub fn unused_parameters(&self) -> &[Symbol] {
        &self.unused
    }

    fn reordered(list: &[Symbol], order: &[Symbol], what: &'static str) -> Result<Vec<Symbol>, Error> {
        for s in order {
            if !list.contains(s) {
                return Err(Error::UnknownParameter { name: s.name().to_string(), known: names(list).join(", ") });
            }
        }
        let missing: Vec<String> = list.iter().filter(|s| !order.contains(s)).map(|s| s.name().to_string()).collect();
        if !missing.is_empty() {
            return Err(Error::MissingParameter { names: missing });
        }
        if order.len() != list.len() {
            return Err(Error::LengthMismatch { what, expected: list.len(), got: order.len() });
        }
        Ok(order.to_vec())
    }

    /// The same layout with the parameters in `order` (a permutation of them).
    ///
    /// # Errors
    /// [`Error::UnknownParameter`], [`Error::MissingParameter`], or [`Error::LengthMismatch`] for a
    /// repeated symbol.
    pub fn with_parameter_order(mut self, order: &[Symbol]) -> Result<Layout, Error> {
        self.parameters = Self::reordered(&self.parameters, order, "parameter order")?;
        Ok(self)
    }

    /// The same layout with the inputs in `order` (a permutation of them).
    ///
    /// # Errors
    /// As for [`Layout::with_parameter_order`].
    pub fn with_input_order(mut self, order: &[Symbol]) -> Result<Layout, Error> {
        self.inputs = Self::reordered(&self.inputs, order, "input order")?;
        Ok(self)
    }

    /// The number of coordinates `nq` (the speeds follow them in the state; a free joint's quaternion
    /// or a muscle's activation makes them more than the speeds).
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }
    /// The number of speeds `nu`.
    pub fn n_speeds(&self) -> usize {
        self.speeds.len()
    }
    /// Length of the state `x = [q; u]`.
    pub fn n_states(&self) -> usize {
        self.coordinates.len() + self.speeds.len()
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }
    /// Number of parameters.
    pub fn n_parameters(&self) -> usize {
        self.parameters.len()
    }
    /// The coordinates `q`.
    pub fn coordinates(&self) -> &[Expr] {
        &self.coordinates
    }
    /// The speeds `u`.
    pub fn speeds(&self) -> &[Expr] {
        &self.speeds
    }
    /// The inputs, in order.
    pub fn inputs(&self) -> &[Symbol] {
        &self.inputs
    }
    /// The parameters, in order.
    pub fn parameter_symbols(&self) -> &[Symbol] {
        &self.parameters
    }
    /// The state's names, as printed (`x`, `theta`, `x'`, `theta'` for the cart-pole by Lagrange).
    pub fn state_names(&self) -> Vec<String> {
        self.coordinates.iter().chain(&self.speeds).map(Expr::to_string).collect()
    }
    /// The state's units, where the model declares them ([`crate::dynamics::ModelBuilder::units`]); a
    /// speed that is a coordinate's rate has that coordinate's unit per second.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// let cp = symdyn::models::cart_pole();
    /// let layout = symdyn::numeric::Layout::of(&kane(&cp.model)?);
    /// let units: Vec<Option<String>> = layout.state_units();
    /// assert_eq!(units, [Some("m".into()), Some("rad".into()), Some("m/s".into()), Some("rad/s".into())]);
    /// assert_eq!(layout.input_units(), [Some("N".to_string())]);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    pub fn state_units(&self) -> Vec<Option<String>> {
        self.coordinates.iter().chain(&self.speeds).map(|e| unit_of_entry(e, &self.units)).collect()
    }
    /// The inputs' units, where declared.
    pub fn input_units(&self) -> Vec<Option<String>> {
        self.inputs.iter().map(|s| unit_of_entry(&s.expr(), &self.units)).collect()
    }
    /// The inputs' names.
    pub fn input_names(&self) -> Vec<String> {
        names(&self.inputs)
    }
    /// The parameters' names.
    pub fn parameter_names(&self) -> Vec<String> {
        names(&self.parameters)
    }
    /// The index in the state of the entry printed `name`.
    ///
    /// # Errors
    /// [`Error::UnknownName`] when no state has that name, [`Error::AmbiguousName`] when two do.
    pub fn state_index(&self, name: &str) -> Result<usize, Error> {
        let names = self.state_names();
        let hits: Vec<usize> = names.iter().enumerate().filter(|(_, n)| *n == name).map(|(i, _)| i).collect();
        match hits.as_slice() {
            [i] => Ok(*i),
            [] => Err(Error::UnknownName { what: "state", name: name.to_string(), known: names.join(", ") }),
            _ => Err(Error::AmbiguousName { name: name.to_string() }),
        }
    }

    /// Starts binding parameter values by name or symbol.
    pub fn bind(&self) -> ParameterBinder<'_> {
        ParameterBinder { layout: self, values: vec![None; self.parameters.len()], error: None }
    }

    /// Binds every parameter from `bindings` (extra bindings are ignored).
    ///
    /// # Errors
    /// [`Error::MissingParameter`] naming every parameter the equations use without a value.
    pub fn parameters_from(&self, bindings: &Bindings) -> Result<Parameters, Error> {
        let mut b = self.bind();
        for s in &self.parameters {
            if let Some(v) = bindings.get(s, 0) {
                b = b.set(s, v);
            }
        }
        b.finish()
    }

    /// The slot of a symbol leaf in the compiled input vector `[x; r; p; t]`.
    pub(crate) fn leaf_slot(&self, leaf: &Expr) -> Result<usize, Error> {
        if let Some(i) = self.coordinates.iter().chain(&self.speeds).position(|e| e == leaf) {
            return Ok(i);
        }
        let ns = self.n_states();
        if let Some((s, 0)) = leaf.as_symbol() {
            if let Some(i) = self.inputs.iter().position(|r| r == s) {
                return Ok(ns + i);
            }
            if let Some(i) = self.parameters.iter().position(|p| p == s) {
                return Ok(ns + self.inputs.len() + i);
            }
            if s.kind() == SymbolKind::Time {
                return Ok(self.n_compiled_inputs() - 1);
            }
        }
        Err(Error::UnboundSymbol { name: leaf.to_string() })
    }

    /// Length of the compiled input vector `[x; r; p; t]`.
    pub(crate) fn n_compiled_inputs(&self) -> usize {
        self.n_states() + self.inputs.len() + self.parameters.len() + 1
    }

    /// `name=value` pairs for a state, for error messages.
    pub(crate) fn describe_state(&self, x: &[f64]) -> String {
        let names = self.state_names();
        let pairs: Vec<String> = names.iter().zip(x).map(|(n, v)| format!("{n}={v}")).collect();
        format!("[{}]", pairs.join(", "))
    }

    /// Checks a state's length and finiteness.
    pub(crate) fn check_state(&self, x: &[f64]) -> Result<(), Error> {
        if x.len() != self.n_states() {
            return Err(Error::LengthMismatch { what: "state", expected: self.n_states(), got: x.len() });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteState { name: self.state_names()[i].clone(), value: x[i] });
        }
        Ok(())
    }
}

fn names(list: &[Symbol]) -> Vec<String> {
    list.iter().map(|s| s.name().to_string()).collect()
}

/// Something that names a parameter: a [`Symbol`] (exact) or its printed name.
pub trait ParameterKey {
    /// The parameter's index in `layout`.
    ///
    /// # Errors
    /// [`Error::UnknownParameter`] or [`Error::AmbiguousName`].
    fn index_in(&self, symbols: &[Symbol]) -> Result<usize, Error>;
}

impl ParameterKey for Symbol {
    fn index_in(&self, symbols: &[Symbol]) -> Result<usize, Error> {
        symbols
            .iter()
            .position(|s| s == self)
            .ok_or_else(|| Error::UnknownParameter { name: self.name().to_string(), known: names(symbols).join(", ") })
    }
}

impl ParameterKey for &Symbol {
    fn index_in(&self, symbols: &[Symbol]) -> Result<usize, Error> {
        (*self).index_in(symbols)
    }
}

impl ParameterKey for &str {
    fn index_in(&self, symbols: &[Symbol]) -> Result<usize, Error> {
        let hits: Vec<usize> = symbols.iter().enumerate().filter(|(_, s)| s.name() == *self).map(|(i, _)| i).collect();
        match hits.as_slice() {
            [i] => Ok(*i),
            [] => Err(Error::UnknownParameter { name: self.to_string(), known: names(symbols).join(", ") }),
            _ => Err(Error::AmbiguousName { name: self.to_string() }),
        }
    }
}

impl ParameterKey for String {
    fn index_in(&self, symbols: &[Symbol]) -> Result<usize, Error> {
        self.as_str().index_in(symbols)
    }
}

/// Collects parameter values for a [`Layout`]; errors are reported by [`ParameterBinder::finish`].
#[derive(Debug)]
pub struct ParameterBinder<'a> {
    layout: &'a Layout,
    values: Vec<Option<f64>>,
    error: Option<Error>,
}

impl ParameterBinder<'_> {
    /// Binds the parameter named by `key` to `value`.
    pub fn set(mut self, key: impl ParameterKey, value: f64) -> Self {
        if self.error.is_some() {
            return self;
        }
        match key.index_in(&self.layout.parameters) {
            Ok(i) if value.is_finite() => self.values[i] = Some(value),
            Ok(i) => {
                self.error =
                    Some(Error::NonFiniteParameter { name: self.layout.parameters[i].name().to_string(), value })
            }
            Err(e) => self.error = Some(e),
        }
        self
    }

    /// The bound vector.
    ///
    /// # Errors
    /// The first bad `set` ([`Error::UnknownParameter`], [`Error::AmbiguousName`],
    /// [`Error::NonFiniteParameter`]), else [`Error::MissingParameter`] naming every parameter left
    /// unbound that the equations use (one they never read, a declared constant that cancelled out,
    /// may be left: it is NaN in [`Parameters::values`]).
    pub fn finish(self) -> Result<Parameters, Error> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let l = self.layout;
        let missing: Vec<String> = (0..self.values.len())
            .filter(|&i| self.values[i].is_none() && !l.unused.contains(&l.parameters[i]))
            .map(|i| l.parameters[i].name().to_string())
            .collect();
        if !missing.is_empty() {
            return Err(Error::MissingParameter { names: missing });
        }
        // A parameter the equations never read may stay unbound: NaN marks it (it reaches nothing).
        let values = self.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
        Ok(Parameters { symbols: self.layout.parameters.clone(), values })
    }
}

/// Parameter values bound for a [`Layout`], in its order; they fit every layout with the same
/// parameters in the same order (the Kane and Lagrange equations of one model, say).
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    symbols: Vec<Symbol>,
    values: Vec<f64>,
}

impl Parameters {
    /// The values in the layout's parameter order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// The value of one parameter.
    ///
    /// # Errors
    /// [`Error::UnknownParameter`] or [`Error::AmbiguousName`].
    pub fn get(&self, key: impl ParameterKey) -> Result<f64, Error> {
        Ok(self.values[key.index_in(&self.symbols)?])
    }
    /// Changes one value (for sweeps).
    ///
    /// # Errors
    /// [`Error::UnknownParameter`], [`Error::AmbiguousName`] or [`Error::NonFiniteParameter`].
    pub fn set(&mut self, key: impl ParameterKey, value: f64) -> Result<(), Error> {
        let i = key.index_in(&self.symbols)?;
        if !value.is_finite() {
            return Err(Error::NonFiniteParameter { name: self.symbols[i].name().to_string(), value });
        }
        self.values[i] = value;
        Ok(())
    }
    pub(crate) fn check(&self, layout: &Layout) -> Result<&[f64], Error> {
        if self.symbols != layout.parameters {
            return Err(Error::LayoutMismatch);
        }
        Ok(&self.values)
    }
}

/// Puts each group of four state entries (a unit quaternion, by index) back to unit norm: the kinematic
/// equations keep the norm, an integrator's error does not. Shared by both evaluators' projections.
///
/// # Errors
/// [`Error::ZeroVector`] naming the quaternion's states when its norm is zero or not finite.
pub(crate) fn normalize_quaternions(groups: &[[usize; 4]], layout: &Layout, x: &mut [f64]) -> Result<(), Error> {
    for g in groups {
        let norm = g.iter().map(|&i| x[i] * x[i]).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            let names = layout.state_names();
            return Err(Error::ZeroVector {
                what: format!("the unit quaternion ({}) (norm {norm})", g.map(|i| names[i].clone()).join(", ")),
            });
        }
        g.iter().for_each(|&i| x[i] /= norm);
    }
    Ok(())
}
