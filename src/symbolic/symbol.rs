//! Symbols: named scalar quantities with an identity of their own.
//!
//! Two symbols are the same symbol only when they are the same value (cloned from one another); two symbols
//! created separately with the same display name are different. Equality, hashing and ordering ties go through
//! a unique id, never through printed text.

use super::expr::Expr;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// What a symbol stands for; this decides its time derivative.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SymbolKind {
    /// A parameter, constant in time (m_A, L, g): its time derivative is zero.
    Constant,
    /// Time itself: its time derivative is one.
    Time,
    /// A generalized coordinate, a function of time (x, theta): derivatives x', x'', ...
    Coordinate,
    /// A generalized speed, a function of time (u_1): derivatives u_1', ...
    Speed,
    /// A specified input, a known function of time (F_c).
    Input,
    /// Any other function of time, e.g. an unknown constraint force (R_x) of a Newton-Euler analysis.
    Dynamic,
}

impl SymbolKind {
    /// True for the kinds that are functions of time (everything but constants and time itself).
    pub fn is_function_of_time(self) -> bool {
        !matches!(self, SymbolKind::Constant | SymbolKind::Time)
    }
}

#[derive(Debug)]
struct SymbolData {
    id: u64,
    name: String,
    /// The name in lower case: the first key of the canonical order.
    folded: String,
    latex: Option<String>,
    kind: SymbolKind,
}

/// The highest time derivative an expression may hold.
pub const MAX_DERIVATIVE_ORDER: u32 = 64;

/// A named scalar symbol of a given [`SymbolKind`].
///
/// ```
/// use symdyn::symbolic::{Symbol, SymbolKind};
/// let x = Symbol::coordinate("x");
/// let other_x = Symbol::coordinate("x");
/// assert_ne!(x, other_x); // same name, different symbols
/// assert_eq!(x, x.clone());
/// assert_eq!(x.kind(), SymbolKind::Coordinate);
/// assert_eq!(x.dt_n(2).to_string(), "x''");
/// ```
#[derive(Clone)]
pub struct Symbol(Arc<SymbolData>);

static NEXT_SYMBOL_ID: AtomicU64 = AtomicU64::new(1);

impl Symbol {
    /// A new symbol of the given kind.
    pub fn new(name: impl Into<String>, kind: SymbolKind) -> Symbol {
        let name = name.into();
        Symbol(Arc::new(SymbolData {
            id: NEXT_SYMBOL_ID.fetch_add(1, Ordering::Relaxed),
            folded: name.to_lowercase(),
            name,
            latex: None,
            kind,
        }))
    }

    /// A new symbol with an explicit LaTeX spelling (e.g. `m^A` for `m_A`).
    pub fn with_latex(name: impl Into<String>, latex: impl Into<String>, kind: SymbolKind) -> Symbol {
        let name = name.into();
        Symbol(Arc::new(SymbolData {
            id: NEXT_SYMBOL_ID.fetch_add(1, Ordering::Relaxed),
            folded: name.to_lowercase(),
            name,
            latex: Some(latex.into()),
            kind,
        }))
    }

    /// A constant parameter.
    pub fn constant(name: impl Into<String>) -> Symbol {
        Symbol::new(name, SymbolKind::Constant)
    }
    /// A generalized coordinate.
    pub fn coordinate(name: impl Into<String>) -> Symbol {
        Symbol::new(name, SymbolKind::Coordinate)
    }
    /// A generalized speed.
    pub fn speed(name: impl Into<String>) -> Symbol {
        Symbol::new(name, SymbolKind::Speed)
    }
    /// A specified input.
    pub fn input(name: impl Into<String>) -> Symbol {
        Symbol::new(name, SymbolKind::Input)
    }
    /// Another function of time (e.g. an unknown constraint force).
    pub fn dynamic(name: impl Into<String>) -> Symbol {
        Symbol::new(name, SymbolKind::Dynamic)
    }
    /// A time symbol: its time derivative is one.
    pub fn time(name: impl Into<String>) -> Symbol {
        Symbol::new(name, SymbolKind::Time)
    }

    /// The unique id (creation order).
    pub fn id(&self) -> u64 {
        self.0.id
    }
    /// The name in lower case (the first key of the canonical order).
    pub(crate) fn folded_name(&self) -> &str {
        &self.0.folded
    }

    /// The display name.
    pub fn name(&self) -> &str {
        &self.0.name
    }
    /// The kind.
    pub fn kind(&self) -> SymbolKind {
        self.0.kind
    }
    /// The LaTeX spelling: the explicit one, or one derived from the name (`theta` -> `\theta`, `I_zz` -> `I_{zz}`).
    pub fn latex(&self) -> String {
        match &self.0.latex {
            Some(l) => l.clone(),
            None => latex_of_name(&self.0.name),
        }
    }

    /// The symbol as an expression.
    pub fn expr(&self) -> Expr {
        Expr::symbol(self)
    }

    /// The `order`-th time derivative as an expression (zero for constants; for time, one at order 1).
    /// Orders beyond [`MAX_DERIVATIVE_ORDER`] give an undefined expression (an error wherever it is
    /// evaluated or compiled): no mechanism needs them, and an order of `2^31` printed as as many
    /// primes (a 2 GB string) or, at `u32::MAX`, wrapped to the coordinate itself.
    ///
    /// ```
    /// use symdyn::symbolic::{MAX_DERIVATIVE_ORDER, Symbol};
    /// let q = Symbol::coordinate("q");
    /// assert_eq!(q.dt_n(2).to_string(), "q''");
    /// assert!(q.dt_n(MAX_DERIVATIVE_ORDER).dt().is_undefined());
    /// assert!(q.dt_n(u32::MAX).is_undefined());
    /// ```
    pub fn dt_n(&self, order: u32) -> Expr {
        Expr::symbol_derivative(self, order)
    }
}

impl PartialEq for Symbol {
    fn eq(&self, other: &Symbol) -> bool {
        self.0.id == other.0.id
    }
}
impl Eq for Symbol {}
impl Hash for Symbol {
    fn hash<H: Hasher>(&self, h: &mut H) {
        self.0.id.hash(h)
    }
}

impl fmt::Debug for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}#{}:{:?}", self.0.name, self.0.id, self.0.kind)
    }
}

impl fmt::Display for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0.name)
    }
}

const GREEK: [&str; 24] = [
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu", "xi",
    "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega", "varphi",
];

fn latex_word(w: &str) -> String {
    let lower = w.to_ascii_lowercase();
    if GREEK.contains(&lower.as_str()) {
        let mut s = String::from("\\");
        if w.chars().next().is_some_and(|c| c.is_ascii_uppercase()) && lower != "varphi" {
            let mut cs = lower.chars();
            if let Some(c) = cs.next() {
                s.push(c.to_ascii_uppercase());
            }
            s.extend(cs);
        } else {
            s.push_str(w);
        }
        s
    } else {
        w.to_string()
    }
}

/// `theta` -> `\theta`; `I_zz` -> `I_{zz}`; `q_1` -> `q_{1}`; `omega_B` -> `\omega_{B}`.
pub(crate) fn latex_of_name(name: &str) -> String {
    match name.split_once('_') {
        Some((base, sub)) if !base.is_empty() && !sub.is_empty() => {
            let sub: Vec<String> = sub.split('_').map(latex_word).collect();
            format!("{}_{{{}}}", latex_word(base), sub.join(","))
        }
        _ => latex_word(name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latex_names() {
        assert_eq!(latex_of_name("theta"), "\\theta");
        assert_eq!(latex_of_name("I_zz"), "I_{zz}");
        assert_eq!(latex_of_name("q_1"), "q_{1}");
        assert_eq!(latex_of_name("Omega"), "\\Omega");
        assert_eq!(latex_of_name("omega_B"), "\\omega_{B}");
    }

    #[test]
    fn identity_is_not_the_name() {
        let a = Symbol::constant("a");
        let b = Symbol::constant("a");
        assert_ne!(a, b);
        assert_ne!(a.expr(), b.expr());
        assert_eq!(a.expr(), a.clone().expr());
    }
}
